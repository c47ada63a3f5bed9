"""A posed skeleton meets at its branches as a mesh gives them: each branch
joint at the mean of its section and end neighbours, the branch's bones
keeping their directions (their lengths take what is left over), and a
motion on its own mesh still gives its own skeleton back."""
import numpy as np
import pytest

import seqmorph
from seqmorph.motion import motion as motion_module
from seqmorph.motion.motion import motion_of, pose_of
from seqmorph.skeleton.joints import BRANCH, END, SECTION, neighbours
from conftest import REPO, shared_data


def _branch_misses(binding, positions) -> float:
    """How far each branch joint lies from the mean of its section and end
    neighbours, at most, over the skeleton's size."""
    kinds, rig = binding.skeleton.kinds, binding.rig
    misses = [np.linalg.norm(positions[:, b] - positions[:, [k for k in neighbours(rig, b)
                                                            if kinds[k] in (SECTION, END)]]
                             .mean(axis=1), axis=-1).max()
              for b, kind in enumerate(kinds) if kind == BRANCH]
    return float(max(misses) / np.ptp(binding.rest_pose[0], axis=0).max())


def _bone_turns(pose, rig) -> np.ndarray:
    """Degrees between each bone and its frame's u (F, bones)."""
    bones = np.flatnonzero(rig.parents >= 0)
    vectors = pose.positions[:, bones] - pose.positions[:, rig.parents[bones]]
    vectors /= np.linalg.norm(vectors, axis=-1, keepdims=True)
    cosine = np.einsum("fbi,fbi->fb", vectors, pose.frames[:, bones, 0])
    return np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))


def _real(folder: str, mesh: str, rig: str):
    vertices, faces = seqmorph.io.read_obj(shared_data(folder, mesh))
    return vertices, faces, seqmorph.load_rig(REPO / "examples" / "rigs" / rig)


@pytest.fixture(scope="module")
def gallop():
    """A horse's gallop read off it and the lion's binding: the two
    skeletons' bones are in other proportions at the chest and pelvis."""
    source, target = seqmorph.bind_pair(
        _real("horse-gallop", "horse-gallop-01.obj", "horse-gallop-01.json"),
        _real("lion-reference", "lion-reference.obj", "lion-reference.json"))
    frames = seqmorph.io.read_sequence(str(shared_data("horse-gallop") /
                                           "horse-gallop-0[1-8].obj")).frames
    return source, target, frames, motion_of(source, frames)


def test_another_skeleton_meets_at_its_branches(gallop, monkeypatch):
    _, target, _, motion = gallop
    met = pose_of(target, motion)
    monkeypatch.setattr(motion_module, "_meet_at_branches", lambda binding, bones: bones)
    laid = pose_of(target, motion)
    assert _branch_misses(target, met.positions) < 1e-12
    assert _branch_misses(target, laid.positions) > 1e-3
    assert np.array_equal(met.frames, laid.frames)
    # The left-over goes more into the bones' lengths than into their
    # directions: they turn off their frames less than spread evenly.
    monkeypatch.undo()
    monkeypatch.setattr(motion_module, "BRANCH_LENGTH_COST", 1.0)
    even = pose_of(target, motion)
    assert _branch_misses(target, even.positions) < 1e-12
    turned, turned_evenly = (_bone_turns(p, target.rig).max() for p in (met, even))
    assert turned < 6.0 and turned < 0.8 * turned_evenly


def test_only_the_bones_at_a_branch_change(gallop, monkeypatch):
    _, target, _, motion = gallop
    kinds, rig = target.skeleton.kinds, target.rig
    met = pose_of(target, motion)
    monkeypatch.setattr(motion_module, "_meet_at_branches", lambda binding, bones: bones)
    laid = pose_of(target, motion)
    bones = np.flatnonzero(rig.parents >= 0)
    away = [j for j in bones if BRANCH not in (kinds[j], kinds[rig.parents[j]])]

    def vectors(pose):
        return pose.positions[:, away] - pose.positions[:, rig.parents[away]]

    np.testing.assert_allclose(vectors(met), vectors(laid), rtol=0, atol=1e-12)


def test_a_motion_on_its_own_mesh_gives_its_skeleton_back(gallop):
    source, _, frames, motion = gallop
    np.testing.assert_allclose(pose_of(source, motion).positions, source.pose(frames)[0],
                               rtol=0, atol=1e-9 * np.ptp(source.vertices))
