"""Deformation transfer (Strategy I): self-transfer, ground truth on the
synthetic pair, turned targets, bad input, the CLI, and the real meshes."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cli import main as cli_main
from seqmorph.motion import motion
from seqmorph.motion.motion import ground_frames
from seqmorph.skeleton.frames import axis_angle_rotation
from seqmorph.synthetic.gaits import pose_mesh
from seqmorph.skeleton.joints import BRANCH
from seqmorph.transfer import transfer_skeleton
from seqmorph.skeleton.rig import rig_from_dict
from conftest import REPO, shared_data


def diagonal(v):
    return np.linalg.norm(np.ptp(v, axis=0))


def test_transfer_onto_its_own_rest_mesh_gives_its_representation(pair):
    c, b = pair["tabby"]
    frames, _ = synthetic.animate(c, "gallop", 12)
    result = seqmorph.transfer(b, b, frames)
    represented = b.reconstruct(seqmorph.extract_cages(b, frames))
    assert np.abs(result - represented).max() < 1e-9 * diagonal(c.vertices)
    assert (np.linalg.norm(result - frames, axis=2) / diagonal(c.vertices)).mean() < 0.003
    # another binding of the same mesh plays it as another character would: the cage
    # changes bounded and the joints seated on the frames' own (not on those of the
    # representation), close to the frames, not equal to the representation
    other = seqmorph.bind(c.vertices, c.faces, c.rig)
    bounded = seqmorph.transfer(b, other, frames)
    assert 1e-6 < np.abs(bounded - represented).max() < 0.01 * diagonal(c.vertices)
    assert (np.linalg.norm(bounded - frames, axis=2) / diagonal(c.vertices)).mean() < 0.0015


def test_a_raised_arm_tilts_the_shoulder_ring_on_another_character(pair, monkeypatch):
    """The walker raises its left arm 90 degrees; on the brawler the arm
    follows at least as close with the shoulder ring's turn carried as a
    turn as read as a change of offset, which the bound on changes cuts.
    The turn lies between none and the upper arm's turn relative to the
    shoulder. (Seated on the posed joints and twists, both keep the elbow
    within hundredths of a degree: 0.028 and 0.036 now, 0.041 and 0.055
    before the stretch guard and its seating on the mesh.)"""
    (cs, bs), bt = pair["walker"], pair["brawler"][1]
    frames_count = 6
    local = np.broadcast_to(np.eye(3), (frames_count, len(cs.rig), 3, 3)).copy()
    shoulder = cs.rig.index("shoulder_l")
    local[:, shoulder] = axis_angle_rotation(np.array([0.0, 0.0, 1.0]),
                                             np.radians(np.linspace(0, 90, frames_count)))
    frames, _ = pose_mesh(cs, local, np.zeros((frames_count, 3)))
    read = motion.motion_of(bs, frames)
    shoulder = bs.rig.index("shoulder_l")
    ring_angle = np.degrees(np.arccos(np.clip((np.trace(read.ring_turns[:, shoulder], axis1=1,
                                                        axis2=2) - 1) / 2, -1, 1)))
    assert 15.0 < ring_angle[-1] < 90.0
    assert np.allclose(read.ring_turns[:, bs.rig.index("elbow_l")], np.eye(3))  # has its piece
    carried = seqmorph.pose_fidelity(bs, frames, bt, seqmorph.transfer(bs, bt, frames))
    monkeypatch.setattr(motion, "_ring_turns",
                        lambda binding, joint_frames, *offsets: np.broadcast_to(
                            np.eye(3), joint_frames.shape).copy())
    as_offsets = seqmorph.pose_fidelity(bs, frames, bt, seqmorph.transfer(bs, bt, frames))
    elbow = bs.rig.index("elbow_l")
    assert carried.angles[:, elbow].max() < as_offsets.angles[:, elbow].max() < 0.1


def test_cage_changes_are_bounded():
    change = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.0, 3.0, 4.0], [1e6, 0.0, 0.0]])
    bounded = motion._bounded(change, 0.5)
    length = np.linalg.norm(bounded, axis=1)
    assert np.allclose(bounded[:2], change[:2], atol=1e-5)           # small ones kept
    assert (length <= 0.5 + 1e-12).all() and length[3] > 0.499      # none past the limit
    assert np.allclose(np.cross(bounded[2], change[2]), 0)            # directions kept


@pytest.mark.parametrize("gait", ["walk", "gallop"])
@pytest.mark.parametrize("source, target", [("tabby", "hound"), ("hound", "tabby")])
def test_transfer_matches_the_ground_truth_of_the_same_gait(pair, gait, source, target):
    # Both characters share the skeleton and the gait (the same joint turns,
    # root travel scaled by skeleton size): the target's own animation is the truth.
    (cs, bs), (ct, bt) = pair[source], pair[target]
    frames, _ = synthetic.animate(cs, gait, 24)
    truth, _ = synthetic.animate(ct, gait, 24)
    error = np.linalg.norm(seqmorph.transfer(bs, bt, frames) - truth, axis=2) / diagonal(ct.vertices)
    assert error.mean() < 0.012
    assert error.max() < 0.08


def test_transferred_skeleton_keeps_target_proportions_and_source_turns(pair):
    (cs, bs), (_, bt) = pair["tabby"], pair["hound"]
    frames, _ = synthetic.animate(cs, "walk", 8)
    positions, joint_frames = bs.pose(frames)
    pose = transfer_skeleton(bs, bt, frames)
    rig = bt.rig
    child = np.flatnonzero(rig.parents >= 0)
    target_rest = bt.skeleton.rest
    source_rest = bs.skeleton.rest

    def lengths(x, rest):
        return (np.linalg.norm(x[..., child, :] - x[..., rig.parents[child], :], axis=-1) /
                np.linalg.norm(rest[child] - rest[rig.parents[child]], axis=-1))
    # every target bone stretches as its source bone does; a bone at a branch
    # joint a little more or less, so that the branch meets at the mean of
    # its neighbours (seqmorph.motion.motion._meet_at_branches)
    kinds = bt.skeleton.kinds
    at_branch = np.array([BRANCH in (kinds[j], kinds[rig.parents[j]]) for j in child])
    target_stretch, source_stretch = lengths(pose.positions, target_rest), lengths(positions,
                                                                                   source_rest)
    assert np.allclose(target_stretch[:, ~at_branch], source_stretch[:, ~at_branch])
    assert np.allclose(target_stretch[:, at_branch], source_stretch[:, at_branch], rtol=1e-3)
    # and every target joint turns from its rest frame as the source joint
    # does, in the world of each one's ground frame: G_t D^T C G_t^T = G_s B^T A G_s^T
    _, a = bs.pose(bs.vertices)
    _, c = bt.pose(bt.vertices)
    g_s = ground_frames(a[bs.rig.root], bs.rig.up)
    g_t = ground_frames(c[rig.root], rig.up)
    source_turns = g_s @ np.swapaxes(joint_frames, -1, -2) @ a @ g_s.T
    target_turns = g_t @ np.swapaxes(pose.frames, -1, -2) @ c @ g_t.T
    assert np.allclose(target_turns, source_turns)
    assert not np.allclose(pose.frames, np.einsum("fjab,jcb,jcd->fjad", joint_frames, a, c))


def test_a_target_turned_about_up_performs_the_turned_motion(pair):
    (cs, bs), (ct, _) = pair["tabby"], pair["hound"]
    frames, _ = synthetic.animate(cs, "walk", 6)
    turn = axis_angle_rotation(np.array([0.0, 1.0, 0.0]), np.radians(70.0))
    straight = seqmorph.bind(ct.vertices, ct.faces, ct.rig)
    turned = seqmorph.bind(ct.vertices @ turn.T, ct.faces, ct.rig)
    a = seqmorph.transfer(bs, straight, frames)
    b = seqmorph.transfer(bs, turned, frames)
    # The turned mesh's binding labels 3 border vertices of its 3,000 otherwise (float
    # noise on a cross-section's plane), and the pieces whose twists the cages are seated
    # on (seqmorph.motion.seating) move with them: 4e-5 of the size; all else is exact.
    assert np.abs(b - a @ turn.T).max() < 1e-4 * diagonal(ct.vertices)


def test_rigs_with_different_trees_are_refused_naming_the_joint(pair):
    (cs, bs), (ct, _) = pair["tabby"], pair["hound"]
    data = ct.rig.to_dict()
    for joint in data["joints"]:
        if joint["name"] == "tail_2":
            joint["name"] = "tail_mid"
        if joint["parent"] == "tail_2":
            joint["parent"] = "tail_mid"
    renamed = seqmorph.bind(ct.vertices, ct.faces, rig_from_dict(data))
    with pytest.raises(seqmorph.RigError, match="tail_2|tail_mid"):
        seqmorph.transfer(bs, renamed, cs.vertices[None])


def test_bad_frames_are_refused(pair):
    (cs, bs), (_, bt) = pair["tabby"], pair["hound"]
    with pytest.raises(ValueError, match="frames"):
        seqmorph.transfer(bs, bt, cs.vertices[None, :-1])
    with pytest.raises(ValueError, match="frames"):
        seqmorph.transfer(bs, bt, cs.vertices)
    with pytest.raises(seqmorph.MeshError, match="no frames"):
        seqmorph.transfer(bs, bt, np.empty((0, len(cs.vertices), 3)))
    broken = np.repeat(cs.vertices[None], 2, axis=0)
    broken[1, 5, 0] = np.nan
    with pytest.raises(seqmorph.MeshError, match="frame 1"):
        seqmorph.transfer(bs, bt, broken)
    with pytest.raises(seqmorph.MeshError, match="frame 1"):  # read before the cages
        motion.motion_of(bs, broken)


def test_cli_transfer_writes_pc2_and_obj_frames(pair, tmp_path, capsys):
    for name, (c, _) in pair.items():
        seqmorph.io.write_obj(tmp_path / f"{name}.obj", c.vertices, c.faces)
        seqmorph.save_rig(tmp_path / f"{name}.json", c.rig)
    frames, _ = synthetic.animate(pair["tabby"][0], "walk", 5)
    seqmorph.io.write_pc2(tmp_path / "walk.pc2", frames)
    common = ["transfer", "--source-rest", str(tmp_path / "tabby.obj"),
              "--source-rig", str(tmp_path / "tabby.json"),
              "--source-frames", str(tmp_path / "walk.pc2"),
              "--target-rest", str(tmp_path / "hound.obj"),
              "--target-rig", str(tmp_path / "hound.json")]
    assert cli_main(common + ["--out", str(tmp_path / "out.pc2")]) == 0
    written = seqmorph.io.read_pc2(tmp_path / "out.pc2").frames
    expected = seqmorph.transfer(pair["tabby"][1], pair["hound"][1], frames)
    assert np.abs(written - expected).max() < 1e-5 * diagonal(expected[0])  # PC2 is float32
    assert cli_main(common + ["--out", str(tmp_path / "frames")]) == 0
    sequence = seqmorph.io.read_sequence(tmp_path / "frames")
    assert sequence.frames.shape == expected.shape
    assert np.array_equal(sequence.faces, pair["hound"][0].faces)
    assert "per frame" in capsys.readouterr().out
    # refined, with the pose fidelity per joint
    assert cli_main(common + ["--refine", "--stats", "--out", str(tmp_path / "refined.pc2")]) == 0
    printed = capsys.readouterr().out
    assert "refined by the source's triangles" in printed
    assert "refinement:" in printed and "ms per frame" in printed
    assert "pose fidelity" in printed and "head" in printed
    written = seqmorph.io.read_pc2(tmp_path / "refined.pc2").frames
    expected = seqmorph.transfer(pair["tabby"][1], pair["hound"][1], frames, refine=True)
    assert np.abs(written - expected).max() < 1e-5 * diagonal(expected[0])
    # a rig of another tree is named, nothing is written
    biped = {"format": "seqmorph-rig", "version": 1, "joints": [
        {"name": "pelvis", "parent": None, "marker": 0}, {"name": "spine", "parent": "pelvis",
                                                           "marker": 1}]}
    (tmp_path / "biped.json").write_text(__import__("json").dumps(biped))
    wrong = list(common)
    wrong[wrong.index(str(tmp_path / "hound.json"))] = str(tmp_path / "biped.json")
    assert cli_main(wrong + ["--out", str(tmp_path / "never.pc2")]) == 1
    assert "joint" in capsys.readouterr().err
    assert not (tmp_path / "never.pc2").exists()


# Real meshes (skipped without ../shared/data).

def _bind_real(folder, mesh, rig):
    vertices, faces = seqmorph.io.read_obj(shared_data(folder, mesh))
    return seqmorph.bind(vertices, faces, seqmorph.load_rig(REPO / "examples" / "rigs" / rig, len(vertices)))


def test_horse_gallop_onto_its_own_rest_mesh_reproduces_it():
    sequence = seqmorph.io.read_sequence(shared_data("horse-gallop"))
    horse = _bind_real("horse-gallop", "horse-gallop-01.obj", "horse-gallop-01.json")
    result = seqmorph.transfer(horse, horse, sequence.frames)
    error = np.linalg.norm(result - sequence.frames, axis=2) / diagonal(sequence.frames[0])
    assert error.mean() < 0.01


def test_cat_poses_on_the_lion_put_head_tail_and_feet_where_the_cat_has_them():
    cat = _bind_real("cat-poses", "cat-reference.obj", "cat-reference.json")
    lion = _bind_real("lion-reference", "lion-reference.obj", "lion-reference.json")
    poses = seqmorph.io.read_sequence(str(shared_data("cat-poses") / "cat-0*.obj")).frames
    result = seqmorph.transfer(cat, lion, poses)
    rig = cat.rig
    root = rig.index("pelvis")
    tips = [rig.index(n) for n in ("head_end", "tail_end", "front_foot_l", "front_foot_r",
                                   "hind_foot_l", "hind_foot_r")]

    def tips_from_root(binding, frames):
        d = binding.skeleton.markers(frames)[..., tips, :] - \
            binding.skeleton.positions(frames)[..., [root], :]
        return d / np.linalg.norm(d, axis=-1, keepdims=True)

    def angles(a, b):
        return np.degrees(np.arccos(np.clip(np.einsum("...i,...i->...", a, b), -1, 1)))
    # Each tip's direction from the pelvis stays near the cat's in every pose:
    # within 30 degrees for the head, tail and front feet; a folded hind leg
    # (sitting, crouching) with the lion's other thigh-to-shank proportions
    # puts its foot up to 40 degrees away; a flipped or swapped limb would be
    # far beyond either.
    at_rest = angles(tips_from_root(cat, cat.vertices), tips_from_root(lion, lion.vertices))
    posed = angles(tips_from_root(cat, poses), tips_from_root(lion, result))
    assert at_rest.max() < 10
    assert posed[:, :4].max() < 30 and posed[:, 4:].max() < 45
    # nothing exploded or collapsed: each pose's extent near the cat's, scaled
    scale = diagonal(lion.vertices) / diagonal(cat.vertices)
    ratio = np.array([diagonal(r) / (scale * diagonal(p)) for r, p in zip(result, poses)])
    assert ((ratio > 0.7) & (ratio < 1.4)).all()


@pytest.mark.parametrize("folder, mesh, rig, pattern", [
    ("cat-poses", "cat-reference.obj", "cat-reference.json", "cat-0*.obj"),
    ("horse-gallop", "horse-gallop-01.obj", "horse-gallop-01.json", "*.obj")])
def test_a_round_trip_through_the_lion_comes_back(folder, mesh, rig, pattern):
    """cat -> lion -> cat and horse -> lion -> horse: within 0.8 % of the
    diagonal of the original poses on average (0.64 and 0.63 % when this
    test was written; 0.86 and 0.69 % before the cages were seated on the
    posed skeleton)."""
    source = _bind_real(folder, mesh, rig)
    lion = _bind_real("lion-reference", "lion-reference.obj", "lion-reference.json")
    frames = seqmorph.io.read_sequence(str(shared_data(folder) / pattern)).frames
    back = seqmorph.transfer(lion, source, seqmorph.transfer(source, lion, frames))
    error = np.linalg.norm(back - frames, axis=2) / diagonal(source.vertices)
    assert error.mean() < 0.008
