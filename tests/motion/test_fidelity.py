"""Pose fidelity: zero for a sequence against itself, the angle of a turn
put on every joint, refusals of sequences that do not fit."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.segmentation import tree_regions
from seqmorph.skeleton.frames import axis_angle_rotation


def test_a_sequence_against_itself_is_faithful(pair):
    c, b = pair["tabby"]
    frames, _ = synthetic.animate(c, "gallop", 6)
    fidelity = seqmorph.pose_fidelity(b, frames, b, frames)
    assert fidelity.angles.shape == (6, len(b.rig))
    assert fidelity.max < 1e-5


def test_a_whole_body_turn_shows_on_every_joint(pair):
    """The output standing still, turned 30 degrees about the up axis,
    against a source standing still: every joint is 30 degrees off."""
    c, b = pair["hound"]
    still = np.repeat(c.vertices[None], 2, axis=0)
    turned = still @ axis_angle_rotation(np.array([0.0, 1.0, 0.0]), np.radians(30)).T
    fidelity = seqmorph.pose_fidelity(b, still, b, turned)
    assert np.allclose(fidelity.angles, 30.0, atol=0.05)
    assert fidelity.per_joint()["head"] == pytest.approx((30.0, 30.0), abs=0.05)


def test_an_output_facing_another_way_is_measured_about_its_own_body(pair):
    """The hound turned 120 degrees about up, moved and made 50 times bigger
    performs the tabby's walk as the hound does where it stands: its bones
    turn about its own body's axes, so it reads as faithful as the hound
    standing with the tabby (in the world its turns are about other axes)."""
    (ct, _), (ch, _) = pair["tabby"], pair["hound"]
    frames, _ = synthetic.animate(ct, "walk", 4)
    turn = axis_angle_rotation(np.array([0.0, 1.0, 0.0]), np.radians(120))
    moved = 50 * ch.vertices @ turn.T + [4.0, 0.0, -9.0]
    fidelity = []
    for vertices in (ch.vertices, moved):
        source, target = seqmorph.bind_pair((ct.vertices, ct.faces, ct.rig),
                                            (vertices, ch.faces, ch.rig))
        fidelity.append(seqmorph.pose_fidelity(source, frames, target,
                                               seqmorph.transfer(source, target, frames)))
    assert fidelity[0].mean < 2.0
    assert np.allclose(fidelity[1].angles, fidelity[0].angles, atol=0.05)


def test_a_bent_head_is_seen_on_the_head(pair):
    """The same gait twice, the output's head (the regions beyond the neck's
    cross-section) turned 20 degrees more about the neck joint: the head's
    joints show it, the legs and tail do not."""
    c, b = pair["tabby"]
    frames, _ = synthetic.animate(c, "walk", 2)
    rig = b.rig
    tree = tree_regions(rig, b.skeleton.sections)
    neck, head, end = (rig.index(n) for n in ("neck", "head", "head_end"))
    ahead = np.isin(b.labels, [tree.region_of(neck, head, rig), tree.region_of(head, end, rig)])
    ahead = b.weld.spread(ahead[None, :, None])[0, :, 0]
    pivot = b.joints(frames)[:, neck]
    turn = axis_angle_rotation(np.array([0.0, 0.0, 1.0]), np.radians(-20))
    bent = frames.copy()
    bent[:, ahead] = np.einsum("ij,fkj->fki", turn, frames[:, ahead] - pivot[:, None]) + \
        pivot[:, None]
    per_joint = seqmorph.pose_fidelity(b, frames, b, bent).per_joint()
    assert 17.0 < per_joint["head"][0] < 23.0 and 17.0 < per_joint["head_end"][0] < 23.0
    assert per_joint["knee_l"][1] < 1.0 and per_joint["tail_2"][1] < 1.0


def test_sequences_that_do_not_fit_are_refused(pair):
    (ca, a), (cb, b) = pair["tabby"], pair["walker"]
    frames, _ = synthetic.animate(ca, "walk", 3)
    with pytest.raises(ValueError, match="output_frames: 2 frames for 3 source frames"):
        seqmorph.pose_fidelity(a, frames, a, frames[:2])
    with pytest.raises(ValueError, match=r"output_frames: expected shape \(\*, \d+, 3\)"):
        seqmorph.pose_fidelity(a, frames, a, frames[:, :10])
    with pytest.raises(ValueError, match="rigs differ"):
        seqmorph.pose_fidelity(a, frames, b, np.repeat(cb.vertices[None], 3, axis=0))
