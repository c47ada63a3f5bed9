"""Time warping, motion blending and transitions (Strategy III)."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.motion.blend import blend_motions, weight_curve
from seqmorph.cli import main as cli_main
from seqmorph.skeleton.frames import axis_angle_rotation
from seqmorph.motion.motion import motion_of, perform, pose_of
from seqmorph.geometry.rotations import matrices, quaternions, slerp
from seqmorph.skeleton.joints import skeleton_size
from seqmorph.motion.timewarp import normalized_postures, timewarp


def _resampled(joints, frame_count, bend):
    """joints at the monotone times g (frame_count,) of a smooth warp."""
    s = np.linspace(0, 1, frame_count)
    g = s + bend * np.sin(2 * np.pi * s) / (2 * np.pi)
    g = (g - g[0]) / (g[-1] - g[0]) * (len(joints) - 1)
    low = np.floor(g).astype(int)
    high = np.minimum(low + 1, len(joints) - 1)
    f = (g - low)[:, None, None]
    return joints[low] * (1 - f) + joints[high] * f, g


@pytest.mark.parametrize("gait, frames_b, bend", [("walk", 90, 0.6), ("gallop", 150, -0.5)])
def test_a_known_warp_of_a_moved_turned_scaled_copy_is_found(pair, gait, frames_b, bend):
    c, _ = pair["tabby"]
    _, a = synthetic.animate(c, gait, 120, cycles=2)
    b, g = _resampled(a, frames_b, bend)
    turn = axis_angle_rotation(np.array([0.0, 1.0, 0.0]), 1.1)
    b = 1.7 * b @ turn.T + np.array([3.0, 0.5, -2.0])
    pairs = timewarp(a, b, c.rig)
    assert tuple(pairs[0]) == (0, 0) and tuple(pairs[-1]) == (len(a) - 1, frames_b - 1)
    steps = np.diff(pairs, axis=0)
    assert ((steps >= 0) & (steps <= 1)).all() and (steps.sum(axis=1) >= 1).all()
    error = np.array([np.abs(pairs[pairs[:, 1] == j, 0] - g[j]).min() for j in range(frames_b)])
    assert (error <= 1).mean() >= 0.95


def test_stalls_are_limited_and_impossible_limits_are_refused(pair):
    c, _ = pair["tabby"]
    _, a = synthetic.animate(c, "walk", 40)
    b = a[::2]
    for limit in (1, 2, 3):
        pairs = timewarp(a, b, c.rig, max_stall=limit)
        stalled = (np.diff(pairs, axis=0) == 0)  # one sequence stands still
        for column in (0, 1):
            run = longest = 0
            for standing in stalled[:, column]:
                run = run + 1 if standing else 0
                longest = max(longest, run)
            assert longest <= limit
    # too few frames for the stall limit: said before any work, with the frames it needs
    with pytest.raises(ValueError, match="with max_stall 0 .* needs at least 40 frames"):
        timewarp(a, b, c.rig, max_stall=0)
    with pytest.raises(ValueError, match="40 frames against 3: .* at least 20 frames"):
        timewarp(a, b[:3], c.rig, max_stall=1)
    timewarp(a, b[:10], c.rig, max_stall=3)  # 10 frames hold 4 each: 40
    with pytest.raises(ValueError, match="at least 10 frames"):
        timewarp(a, b[:9], c.rig, max_stall=3)
    with pytest.raises(seqmorph.SeqmorphError, match="no time warp"):  # the window's limit
        timewarp(a, b[:10], c.rig, max_stall=3, window=0.01)
    banded = timewarp(a, a[::-1].copy(), c.rig, window=0.1)
    assert np.all(np.abs(banded[:, 0] / 39 - banded[:, 1] / 39) <= 0.1 + 1e-12)


def test_postures_ignore_place_heading_and_size(pair):
    c, _ = pair["hound"]
    _, a = synthetic.animate(c, "gallop", 10)
    turn = axis_angle_rotation(np.array([0.0, 1.0, 0.0]), -2.0)
    moved = 0.4 * a @ turn.T + np.array([1.0, 2.0, 3.0])
    assert np.allclose(normalized_postures(moved, c.rig), normalized_postures(a, c.rig))


def test_bad_joint_arrays_are_refused(pair):
    c, _ = pair["tabby"]
    _, a = synthetic.animate(c, "walk", 10)
    with pytest.raises(ValueError, match="joints"):
        timewarp(a[:, :-1], a, c.rig)
    broken = a.copy()
    broken[3, 2, 1] = np.nan
    with pytest.raises(seqmorph.SeqmorphError, match="row 3"):
        timewarp(a, broken, c.rig)
    with pytest.raises(ValueError, match="max_stall"):
        timewarp(a, a, c.rig, max_stall=99)


def test_quaternions_round_trip_and_slerp_halves_the_angle(rng):
    axes = rng.normal(size=(50, 3))
    angles = rng.uniform(-3.1, 3.1, size=50)
    r = axis_angle_rotation(axes / np.linalg.norm(axes, axis=1, keepdims=True), angles)
    assert np.allclose(matrices(quaternions(r)), r, atol=1e-12)
    half = matrices(slerp(quaternions(np.eye(3)[None].repeat(50, 0)), quaternions(r), 0.5))
    assert np.allclose(half @ half, r, atol=1e-9)


def test_weight_zero_and_one_reproduce_the_two_motions(pair):
    (cs, bs), (ct, bt) = pair["tabby"], pair["hound"]
    walk, _ = synthetic.animate(cs, "walk", 40)
    gallop, _ = synthetic.animate(ct, "gallop", 24)
    size = skeleton_size(bs.skeleton.rest, cs.rig)
    for weight, frames, binding, reference in [(0.0, walk, bs, walk), (1.0, gallop, bt, gallop)]:
        out = seqmorph.blend(bs, walk, bt, gallop, weight, geometry="source")
        assert len(out) == len(reference)
        # the source's skeleton performing exactly that motion
        expected = pose_of(bs, motion_of(binding, reference))
        blended = pose_of(bs, blend_motions(motion_of(bs, walk), motion_of(bt, gallop),
                                            timewarp(bs.skeleton.positions(walk),
                                                     bt.skeleton.positions(gallop), cs.rig),
                                            weight))
        assert np.abs(blended.positions - expected.positions).max() < 0.005 * size
    # weight 0 on the source geometry is the source sequence as its cages represent it,
    # played with the weights fitted to it (seqmorph.cage.fitting): closer than the rest
    # weights play it
    fitted = seqmorph.fit_to_frames(bs, walk)
    cages = seqmorph.extract_cages(bs, walk)
    out = seqmorph.blend(bs, walk, bt, gallop, 0.0)
    assert np.allclose(out, fitted.reconstruct(cages), atol=1e-9)
    assert (np.abs(out - walk).mean() <
            0.8 * np.abs(bs.reconstruct(cages) - walk).mean())
    # weight 1 on the source geometry is the target's motion transferred onto it
    out = seqmorph.blend(bs, walk, bt, gallop, 1.0)
    assert np.allclose(out, seqmorph.transfer(bt, fitted, gallop), atol=1e-9)


def test_blend_timing_lies_between_and_a_transition_goes_from_one_to_the_other(pair):
    (cs, bs), (ct, bt) = pair["tabby"], pair["hound"]
    walk, _ = synthetic.animate(cs, "walk", 40)
    gallop, _ = synthetic.animate(ct, "gallop", 24)
    a, b = motion_of(bs, walk), motion_of(bt, gallop)
    pairs = timewarp(bs.skeleton.positions(walk), bt.skeleton.positions(gallop), cs.rig)
    half = blend_motions(a, b, pairs, 0.5)
    assert 24 < len(half) < 40
    ramp = blend_motions(a, b, pairs, "0:0,0.3:0,0.7:1,1:1")
    start, end = blend_motions(a, b, pairs, 0.0), blend_motions(a, b, pairs, 1.0)
    # the transition starts as the first motion and ends as the second (its
    # last whole tick falls up to a frame before the second motion's end)
    assert np.allclose(ramp.turns[0], start.turns[0], atol=1e-9)
    last = np.abs(ramp.turns[-1] - end.turns[-1]).max()
    assert last <= np.abs(np.diff(end.turns, axis=0)).max()
    # and moves smoothly: no frame-to-frame jump beyond the inputs' own
    def largest_step(motion):
        return np.abs(np.diff(pose_of(bs, motion).positions, axis=0)).max()
    assert largest_step(ramp) <= 1.5 * max(largest_step(start), largest_step(end))
    frames = perform(bs, ramp)
    assert np.isfinite(frames).all()


def test_weight_curves():
    assert np.allclose(weight_curve(0.25)(np.array([0, 1])), 0.25)
    assert np.allclose(weight_curve("0.7")(np.array([0.5])), 0.7)
    ramp = weight_curve("0:0,0.5:0,1:1")
    assert np.allclose(ramp(np.array([0, 0.25, 0.5, 0.75, 1])), [0, 0, 0, 0.5, 1])
    assert np.allclose(weight_curve(lambda s: s ** 2)(np.array([0.5])), 0.25)
    for bad in ("fast", "0:0,x:1", "1:0,0:1", [[0, 1, 2]], float("nan"), "0:0,1",
                [[0, 0], [1]]):
        with pytest.raises(ValueError, match="weight"):
            weight_curve(bad)
    # weights outside [0, 1] would extrapolate past either input: refused, for a callable
    # when it is called
    for bad in (1e300, -0.1, "0:0,1:1.5", [[0, -1], [1, 0]]):
        with pytest.raises(ValueError, match=r"in \[0, 1\]"):
            weight_curve(bad)
    with pytest.raises(ValueError, match=r"in \[0, 1\]"):
        weight_curve(lambda s: 2 * s)(np.array([0.0, 1.0]))


def test_blend_refuses_an_unknown_geometry(pair):
    (cs, bs), (_, bt) = pair["tabby"], pair["hound"]
    with pytest.raises(ValueError, match="geometry"):
        seqmorph.blend(bs, cs.vertices[None], bt, cs.vertices[None], geometry="both")


def test_cli_blend_writes_the_chosen_geometry(pair, tmp_path, capsys):
    for name, (c, _) in pair.items():
        seqmorph.io.write_obj(tmp_path / f"{name}.obj", c.vertices, c.faces)
        seqmorph.save_rig(tmp_path / f"{name}.json", c.rig)
    walk, _ = synthetic.animate(pair["tabby"][0], "walk", 12)
    gallop, _ = synthetic.animate(pair["hound"][0], "gallop", 8)
    seqmorph.io.write_pc2(tmp_path / "walk.pc2", walk)
    seqmorph.io.write_pc2(tmp_path / "gallop.pc2", gallop)
    args = ["blend", "--source-rest", str(tmp_path / "tabby.obj"),
            "--source-rig", str(tmp_path / "tabby.json"),
            "--source-frames", str(tmp_path / "walk.pc2"),
            "--target-rest", str(tmp_path / "hound.obj"),
            "--target-rig", str(tmp_path / "hound.json"),
            "--target-frames", str(tmp_path / "gallop.pc2"),
            "--motion-weight", "0:0,1:1", "--geometry", "target", "--out", str(tmp_path / "o")]
    assert cli_main(args) == 0
    sequence = seqmorph.io.read_sequence(tmp_path / "o")
    assert np.array_equal(sequence.faces, pair["hound"][0].faces)
    assert 8 <= len(sequence.frames) <= 12
    printed = capsys.readouterr().out
    assert "blended 12 and 8 frames" in printed
    # the chosen geometry's quality: its weights, fitted and not, and the output's edges
    assert "representation error of the target over 8 frames" in printed
    assert "weights of the target fitted to its frames" in printed
    assert "output: " in printed and "% of edges stretched past 2x" in printed
    args[args.index("0:0,1:1")] = "soon"
    args[-1] = str(tmp_path / "never")
    assert cli_main(args) == 1
    assert "weight" in capsys.readouterr().err
    assert not (tmp_path / "never").exists()
