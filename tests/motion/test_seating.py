"""Seating: a motion played on another mesh puts that mesh's joints, as
they are read off it, on the skeleton that posed it, in the cage result
and in the refined one; a seat on another cage is refused."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.correspondence.refinement import face_correspondence, prepare_refinement, \
    refined_frames
from seqmorph.correspondence.xparam import cross_parameterize
from seqmorph.motion import seating
from seqmorph.motion.motion import cages_of, motion_of, perform, pose_of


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
    whole = seating.seat_cages(target, pose.positions, cages)
    monkeypatch.setattr(seating, "SEATING_CHUNK", 3)
    np.testing.assert_allclose(seating.seat_cages(target, pose.positions, cages), whole,
                               rtol=0, atol=1e-12)


def test_the_refined_result_sits_on_the_posed_skeleton(gallop):
    source, target, frames, motion, pose = gallop
    faces = face_correspondence(source, target, cross_parameterize(source, target).vertices)
    refinement = prepare_refinement(source, target, faces)
    performed = perform(target, motion)
    free = refined_frames(refinement, frames, performed)
    seated = refined_frames(refinement, frames, performed, pose.positions)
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
    with pytest.raises(ValueError, match="skeleton_pose: expected shape"):
        refined_frames(refinement, frames, performed, pose.positions[:, :3])
    broken = pose.positions.copy()
    broken[2, 4, 1] = np.nan
    with pytest.raises(ValueError, match="skeleton_pose: contains NaN"):
        refined_frames(refinement, frames, performed, broken)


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
