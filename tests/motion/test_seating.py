"""Seating: a motion played on another mesh puts that mesh's joints, as
they are read off it, on the skeleton that posed it and twists each bone's
piece of the mesh as that skeleton does, in the cage result and in the
refined one; a seat on another cage is refused."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.correspondence import refinement as refinement_module
from seqmorph.correspondence.refinement import face_correspondence, prepare_refinement, \
    refined_frames
from seqmorph.correspondence.xparam import cross_parameterize
from seqmorph.motion import seating
from seqmorph.motion.motion import Pose, cages_of, motion_of, perform, pose_of
from seqmorph.geometry.triangles import edge_stretch
from seqmorph.skeleton.frames import TWIST_STEP, shows_twist, twist_past


def _twists_off(binding, frames, pose):
    """Degrees (F, T) each bone with a piece of its own turns about its bone
    past the posed frame, as the frames read off `frames` show it."""
    read = binding.pose(frames)[1]
    own = np.flatnonzero(binding.own_pieces)
    u, v, goal = read[:, own, 0], read[:, own, 1], pose.frames[:, own, 1]
    goal = goal - np.einsum("fti,fti->ft", goal, u)[..., None] * u
    return np.degrees(np.abs(np.arctan2(np.einsum("fti,fti->ft", v, np.cross(u, goal)),
                                        np.einsum("fti,fti->ft", v, goal))))


def _off_skeleton(binding, frames, positions):
    """How far (fraction of the diagonal) the section and end joints read off
    `frames` lie from `positions`, at most."""
    skeleton = binding.skeleton
    joints = sorted(skeleton.sections) + sorted(skeleton.regions)
    read = skeleton.read_centres(binding.weld.merge(frames), joints)
    wanted = skeleton.wanted_centres(positions, joints)
    diagonal = np.linalg.norm(np.ptp(binding.vertices, axis=0))
    return float(np.linalg.norm(read - wanted, axis=-1).max() / diagonal)


@pytest.fixture(scope="module")
def gallop(pair):
    (tabby, source), (_, target) = pair["tabby"], pair["hound"]
    frames, _ = synthetic.animate(tabby, "gallop", 8)
    motion = motion_of(source, frames)
    return source, target, frames, motion, pose_of(target, motion)


def test_the_cage_result_sits_on_the_posed_skeleton(gallop):
    _, target, _, motion, pose = gallop
    unseated = target.reconstruct(cages_of(target, motion, pose))
    seated = perform(target, motion)
    before, after = (_off_skeleton(target, x, pose.positions) for x in (unseated, seated))
    assert after < 5e-4 < before and after < 0.1 * before


def test_frames_seated_in_blocks_are_seated_as_all_at_once(gallop, monkeypatch):
    _, target, _, motion, pose = gallop
    cages = cages_of(target, motion, pose)
    whole = seating.seat_cages(target, pose, cages)
    monkeypatch.setattr(seating, "SEATING_CHUNK", 3)
    np.testing.assert_allclose(seating.seat_cages(target, pose, cages), whole,
                               rtol=0, atol=1e-12)


@pytest.fixture(scope="module")
def refined(gallop):
    """The gallop's refined result, free and seated on the posed skeleton."""
    source, target, frames, motion, pose = gallop
    faces = face_correspondence(source, target, cross_parameterize(source, target).vertices)
    refinement = prepare_refinement(source, target, faces)
    performed = perform(target, motion)
    return (refined_frames(refinement, frames, performed),
            refined_frames(refinement, frames, performed, pose))


def test_frames_refined_in_blocks_are_refined_as_all_at_once(gallop, refined, monkeypatch):
    source, target, frames, motion, pose = gallop
    faces = face_correspondence(source, target, cross_parameterize(source, target).vertices)
    refinement = prepare_refinement(source, target, faces)
    monkeypatch.setattr(refinement_module, "REFINE_CHUNK", 3)
    np.testing.assert_allclose(refined_frames(refinement, frames, perform(target, motion), pose),
                               refined[1], rtol=0, atol=1e-12)


def test_the_refined_result_sits_on_the_posed_skeleton(gallop, refined):
    _, target, _, _, pose = gallop
    free, seated = refined
    before, after = (_off_skeleton(target, x, pose.positions) for x in (free, seated))
    assert after < 5e-4 < before
    # the triangles' shapes are the gradients', the placement the skeleton's: a small change
    diagonal = np.linalg.norm(np.ptp(target.vertices, axis=0))
    assert np.linalg.norm(seated - free, axis=2).mean() < 0.01 * diagonal


def test_a_skeleton_pose_that_does_not_fit_is_refused(gallop):
    source, target, frames, motion, pose = gallop
    any_faces = np.arange(len(target.faces)) % len(source.faces)
    refinement = prepare_refinement(source, target, any_faces)
    performed = perform(target, motion)
    with pytest.raises(ValueError, match="skeleton_pose.positions: expected shape"):
        refined_frames(refinement, frames, performed, Pose(pose.positions[:, :3], pose.frames))
    with pytest.raises(ValueError, match="skeleton_pose.frames: expected shape"):
        refined_frames(refinement, frames, performed, Pose(pose.positions, pose.frames[1:]))
    broken = pose.frames.copy()
    broken[2, 4, 1, 0] = np.nan
    with pytest.raises(ValueError, match="skeleton_pose: contains NaN"):
        refined_frames(refinement, frames, performed, Pose(pose.positions, broken))


def test_a_seat_on_another_cage_is_refused(pair, gallop):
    _, target, _, motion, _ = gallop
    walker = pair["walker"][1]
    with pytest.raises(ValueError, match="seat_on"):
        perform(target, motion, seat_on=walker)


def test_seating_makes_the_measured_turns_the_sources(gallop):
    source, target, frames, motion, pose = gallop
    unseated = target.reconstruct(cages_of(target, motion, pose))
    before = seqmorph.pose_fidelity(source, frames, target, unseated)
    after = seqmorph.pose_fidelity(source, frames, target, perform(target, motion))
    assert after.mean < 0.5 * before.mean


def test_every_bone_of_the_cage_result_twists_as_the_posed_skeleton(gallop):
    _, target, _, motion, pose = gallop
    unseated = target.reconstruct(cages_of(target, motion, pose))
    before, after = (_twists_off(target, x, pose) for x in (unseated, perform(target, motion)))
    assert after.max() < 0.5 < before.max()


def test_every_bone_of_the_refined_result_twists_as_the_posed_skeleton(gallop, refined):
    _, target, _, _, pose = gallop
    before, after = (_twists_off(target, x, pose) for x in refined)
    assert after.max() < 0.5 < before.max()


def test_a_pieces_twist_gradient_is_the_change_of_its_reading():
    rng = np.random.default_rng(4)
    rest = rng.normal(size=(40, 3)) * [3.0, 1.0, 0.5]
    rest -= rest.mean(axis=0)
    turn = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    turn *= np.sign(np.linalg.det(turn))
    moved = (rest @ turn.T + 0.05 * rng.normal(size=rest.shape))[None]
    axis = np.array([[0.6, 0.0, 0.8]])
    goal = np.array([[0.0, 1.0, 0.0]])
    rest_v = np.array([0.0, 0.0, 1.0])
    excess, coupling = twist_past([rest], [moved], rest_v[None], axis[:, None], goal[:, None])
    step = 1e-6 * rng.normal(size=rest.shape)
    moved_excess, _ = twist_past([rest], [moved + step], rest_v[None], axis[:, None],
                                 goal[:, None])
    predicted = np.sum((rest @ coupling[0, 0].T) * step)
    assert abs(moved_excess[0, 0] - excess[0, 0] - predicted) < 1e-3 * abs(predicted)


def test_pieces_twists_read_together_are_each_read_alone():
    """twist_past takes every bone's piece at once: each answer is the one
    its piece gets alone, whatever the others' sizes."""
    rng = np.random.default_rng(5)
    rests = [rng.normal(size=(k, 3)) for k in (7, 30, 12)]
    rests = [r - r.mean(axis=0) for r in rests]
    moved = [(r @ np.linalg.qr(rng.normal(size=(3, 3)))[0].T)[None] +
             0.1 * rng.normal(size=(4,) + r.shape) for r in rests]
    axis = rng.normal(size=(4, 3, 3))
    axis /= np.linalg.norm(axis, axis=2, keepdims=True)
    rest_v, goal = rng.normal(size=(3, 3)), rng.normal(size=(4, 3, 3))
    excess, coupling = twist_past(rests, moved, rest_v, axis, goal)
    assert excess.shape == (4, 3) and coupling.shape == (4, 3, 3, 3)
    for t in range(3):
        alone, alone_coupling = twist_past([rests[t]], [moved[t]], rest_v[t:t + 1],
                                           axis[:, t:t + 1], goal[:, t:t + 1])
        assert np.allclose(alone[:, 0], excess[:, t], rtol=0, atol=1e-12)
        assert np.allclose(alone_coupling[:, 0], coupling[:, t], rtol=0, atol=1e-12)


def test_a_piece_on_a_line_shows_no_twist_and_a_squashed_one_stays_finite():
    line = np.outer(np.linspace(-1.0, 1.0, 9), [0.0, 1.0, 0.0])
    assert not shows_twist(line) and not shows_twist(line[:2] + [[0.3, 0, 0], [0, 0, 0]])
    rest = line + np.outer(np.cos(np.arange(9)), [0.2, 0.0, 0.0])
    assert shows_twist(rest - rest.mean(axis=0))
    excess, coupling = twist_past([rest - rest.mean(axis=0)], [line[None]],
                                  np.array([[1.0, 0, 0]]), np.array([[[0.0, 1.0, 0.0]]]),
                                  np.array([[[1.0, 0.0, 0.0]]]))
    assert np.isfinite(excess).all() and np.isfinite(coupling).all()


def test_a_twist_far_from_the_mesh_is_taken_a_bounded_step_at_a_time(gallop):
    """A posed frame turned half round its bone (as no motion asks): each
    round turns the piece by at most TWIST_STEP, so the cage stays whole."""
    _, target, _, motion, pose = gallop
    knee = target.rig.index("knee_l")
    frames = pose.frames.copy()
    frames[:, knee, 1:] = -frames[:, knee, 1:]   # v and w turned by pi about u
    cages = seating.seat_cages(target, Pose(pose.positions, frames),
                               cages_of(target, motion, pose))
    seated = target.reconstruct(cages)
    column = list(np.flatnonzero(target.own_pieces)).index(knee)
    turned = _twists_off(target, seated, pose)[:, column]
    assert np.isfinite(seated).all()
    assert (turned <= np.degrees(seating.SEATING_ROUNDS * TWIST_STEP) + 1.0).all()
    assert edge_stretch(target.vertices, target.faces, seated)[0] < 0.01


def test_a_binding_without_twisting_pieces_is_seated_on_its_joints(gallop, monkeypatch):
    _, target, _, motion, pose = gallop
    monkeypatch.setattr(seating, "_twist_pieces", lambda binding: [])
    cages = seating.seat_cages(target, pose, cages_of(target, motion, pose))
    assert _off_skeleton(target, target.reconstruct(cages), pose.positions) < 5e-4


def test_a_refined_output_without_twisting_pieces_is_seated_on_its_joints(gallop, monkeypatch):
    source, target, frames, motion, pose = gallop
    monkeypatch.setattr(type(target), "bone_pieces", lambda binding: [None] * len(binding.rig))
    faces = face_correspondence(source, target, cross_parameterize(source, target).vertices)
    refinement = prepare_refinement(source, target, faces)
    seated = refined_frames(refinement, frames, perform(target, motion), pose)
    assert _off_skeleton(target, seated, pose.positions) < 5e-4
