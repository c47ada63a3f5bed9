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


def test_a_skeleton_posed_as_the_transfer_poses_it_reads_faithful(pair, monkeypatch):
    """A motion whose shoulder bones swing in the chest (as a horse's
    shoulder blade swings its leg), performed by a skeleton of other
    proportions exactly as pose_of poses it (the branches' meeting left
    out, which moves bones on purpose): every joint reads 0, though the
    shoulder bones, which have no piece of the mesh of their own, point
    elsewhere at rest, and read frame to frame they would be degrees off."""
    from seqmorph.motion import motion as motion_module
    from seqmorph.motion.fidelity import _angles, turn_angles
    from seqmorph.skeleton.frames import joint_axes, minimal_rotation
    monkeypatch.setattr(motion_module, "_meet_at_branches", lambda binding, bones: bones)
    tabby, hound = pair["tabby"][0], pair["hound"][0]
    source, target = seqmorph.bind_pair((tabby.vertices, tabby.faces, tabby.rig),
                                        (hound.vertices * [1.6, 0.7, 1.0], hound.faces, hound.rig))
    frames, _ = synthetic.animate(tabby, "gallop", 6)
    motion = motion_module.motion_of(source, frames)
    rig = target.rig
    shoulders = [rig.index("shoulder_l"), rig.index("shoulder_r")]
    assert not target.own_pieces[shoulders].any() and target.own_pieces[rig.index("elbow_r")]
    swing = axis_angle_rotation(np.array([1.0, 0.0, 0.0]), np.radians(np.linspace(0, 35, 6)))
    motion.turns[:, shoulders] = swing[:, None] @ motion.turns[:, shoulders]
    posed = motion_module.pose_of(target, motion)
    # the frames a mesh shows for bones without a piece: the parent's turn,
    # then the least swing onto the bone (seqmorph.skeleton.frames.region_frames)
    shown, rest = posed.frames.copy(), target.rest_pose[1]
    axes = joint_axes(posed.positions, rig)
    for j in np.flatnonzero(~target.own_pieces):
        parent = rig.parents[j]
        turn = np.swapaxes(shown[:, parent], -1, -2) @ rest[parent]
        turn = minimal_rotation(turn @ rest[j, 0], axes[:, j]) @ turn
        shown[:, j] = np.swapaxes(turn @ rest[j].T, -1, -2)
    source_frames = motion_module.pose_of(source, motion).frames
    angles = turn_angles(source, source_frames, target, (posed.positions, shown))
    assert angles.max() < 1e-5
    frame_to_frame = _angles(motion_module.ground_turns(source, source_frames),
                             motion_module.ground_turns(target, shown))
    assert frame_to_frame[:, shoulders].max() > 3.0


def test_sequences_that_do_not_fit_are_refused(pair):
    (ca, a), (cb, b) = pair["tabby"], pair["walker"]
    frames, _ = synthetic.animate(ca, "walk", 3)
    with pytest.raises(ValueError, match="output_frames: 2 frames for 3 source frames"):
        seqmorph.pose_fidelity(a, frames, a, frames[:2])
    with pytest.raises(ValueError, match=r"output_frames: expected shape \(\*, \d+, 3\)"):
        seqmorph.pose_fidelity(a, frames, a, frames[:, :10])
    with pytest.raises(ValueError, match="rigs differ"):
        seqmorph.pose_fidelity(a, frames, b, np.repeat(cb.vertices[None], 3, axis=0))
