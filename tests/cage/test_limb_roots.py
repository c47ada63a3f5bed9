"""A limb's own skin past its cross-section (seqmorph.cage.limb_roots):
found only where the surface folds, so characters skinned about their
joints bind as before; on the real horse it keeps the chest from being
dragged along behind the elbow."""
import dataclasses

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cage.binding import cage_mesh
from seqmorph.cage.limb_roots import LimbRoots, _fold_depths
from seqmorph.cage.weights import region_weights
from seqmorph.skeleton.frames import axis_angle_rotation
from conftest import REPO, shared_data


def test_fold_depths_are_the_plain_definition(rng):
    points = rng.random((400, 3))
    along = rng.random(400) * 2.0
    queries, pool = np.arange(0, 400, 3), np.arange(400)
    near = 0.15
    gap = np.linalg.norm(points[queries, None] - points[None, pool], axis=2)
    expected = np.where(gap < near, along[pool][None] - along[queries][:, None] - gap, 0.0)
    # to the bit: the same gaps and excesses, whichever cells the kernel looked in
    assert np.array_equal(_fold_depths(points, along, queries, pool, near),
                          np.maximum(expected.max(axis=1), 0.0))
    assert _fold_depths(points, along, queries[:0], pool, near).shape == (0,)
    assert not _fold_depths(points, along, queries, pool[:0], near).any()


def test_bad_fold_depth_input_is_refused(rng):
    points, along = rng.random((20, 3)), rng.random(20)
    everyone = np.arange(20)
    with pytest.raises(seqmorph.MeshError, match="queries and pool"):
        _fold_depths(points, along, np.array([20]), everyone, 0.1)
    with pytest.raises(seqmorph.MeshError, match="queries and pool"):
        _fold_depths(points, along, everyone, np.array([-1]), 0.1)
    for near in (0.0, np.nan):
        with pytest.raises(seqmorph.MeshError, match="near"):
            _fold_depths(points, along, everyone, everyone, near)
    along[4] = np.inf
    with pytest.raises(seqmorph.MeshError, match="along"):
        _fold_depths(points, along, everyone, everyone, 0.1)


@pytest.mark.parametrize("name", ["tabby", "hound", "walker", "brawler"])
def test_characters_skinned_about_their_joints_have_no_crease_and_bind_as_before(name):
    c = synthetic.make_character(name)
    binding = seqmorph.bind(c.vertices, c.faces, c.rig)
    roots = binding.limb_roots
    assert len(roots.sections) >= 4   # legs (and arms) and neck leave a branch
    assert not roots.share.any() and (roots.region == -1).all()


@pytest.fixture(scope="module")
def horse():
    frames = seqmorph.io.read_sequence(shared_data("horse-gallop")).frames
    v, f = seqmorph.io.read_obj(shared_data("horse-gallop", "horse-gallop-01.obj"))
    rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "horse-gallop-01.json", len(v))
    return seqmorph.bind(v, f, rig), frames


def _error(binding, weights, frames):
    fitted = dataclasses.replace(binding, weights=weights)
    rebuilt = fitted.reconstruct(seqmorph.extract_cages(fitted, frames))
    return np.linalg.norm(rebuilt - frames, axis=2) / np.linalg.norm(np.ptp(frames[0], axis=0))


def test_the_horses_leg_skin_at_its_armpit_follows_the_leg(horse):
    binding, frames = horse
    roots = binding.limb_roots
    names = binding.rig.names
    shared = roots.share > 0
    assert 0 < shared.mean() < 0.1 and roots.share.max() <= 1.0
    # at the front legs' roots, where the leg presses against the chest
    joints = {names[j] for r in np.unique(roots.region[shared])
              for j in binding.cage.joint[binding.cage.regions[r].vertices]}
    assert {"shoulder_l", "shoulder_r"} & joints
    # every shared vertex is in the branch or the limb of its section
    for branch, limb in roots.sections:
        mine = roots.region == limb
        assert np.isin(binding.labels[mine], [branch, limb]).all()
    # and it is what halves the worst of the representation, which the same
    # binding without the shares leaves where it was
    none = LimbRoots(roots.sections, np.full_like(roots.region, -1), np.zeros_like(roots.share))
    plain, _ = region_weights(binding.cage, binding.vertices, binding.labels, none)
    with_shares, without = _error(binding, binding.weights, frames), _error(binding, plain, frames)
    assert with_shares.max() < 0.045 < 0.055 < without.max()
    assert (with_shares.max(axis=0) > 0.03).sum() < 0.5 * (without.max(axis=0) > 0.03).sum()


def test_the_shares_do_not_depend_on_the_horses_place_size_or_facing(horse):
    binding, _ = horse
    turn = axis_angle_rotation(np.array([0.0, 1.0, 0.0]), np.radians(125.0))
    moved = 40.0 * binding.vertices @ turn.T + [3.0, -1.0, 7.0]
    other = seqmorph.bind(moved, binding.faces, binding.rig)
    # (but for a border vertex or two, on a cross-section's plane within float noise)
    same = other.labels == binding.labels
    assert (~same).sum() <= 3
    difference = np.abs(other.limb_roots.share - binding.limb_roots.share)[same]
    assert binding.limb_roots.share.any() and difference.max() < 1e-6


def test_weights_of_a_few_rows_are_binds_rows_made_alone(horse):
    # What reads a few rows of the weights (the compatible mesh's alignment) makes those
    # alone, with the limb roots found on the whole mesh: the same of a mesh only caged
    # as of its binding, and bind's rows to rounding (products over fewer rows).
    binding, _ = horse
    v, f = seqmorph.io.read_obj(shared_data("horse-gallop", "horse-gallop-01.obj"))
    rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "horse-gallop-01.json", len(v))
    caged = cage_mesh(v, f, rig)
    rows = np.concatenate([np.flatnonzero(binding.limb_roots.share > 0)[::5],
                           np.flatnonzero(binding.limb_roots.share == 0)[::97]])
    assert (binding.limb_roots.share[rows] > 0).sum() > 20  # the limb roots' rows are asked
    made = binding.weights_of(rows)
    assert np.array_equal(caged.weights_of(rows), made)
    assert np.allclose(made, binding.weights[rows], rtol=0, atol=1e-14)
    assert np.allclose(made @ binding.cage.vertices, binding.vertices[rows], rtol=0, atol=1e-12)
    assert caged.weights_of(np.zeros(0, dtype=int)).shape == (0, len(binding.cage.vertices))
