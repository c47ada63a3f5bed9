"""Untangling a plane mesh (seqmorph.geometry.kernels.untangle_plane): folds opened
with held vertices kept, and bad input refused."""
import numpy as np
import pytest

import seqmorph
from seqmorph.geometry.kernels import untangle_plane


def _grid(n):
    x, y = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n))
    uv = np.column_stack([x.ravel(), y.ravel()])
    index = np.arange(n * n).reshape(n, n)
    a, b = index[:-1, :-1].ravel(), index[:-1, 1:].ravel()
    c, d = index[1:, 1:].ravel(), index[1:, :-1].ravel()
    return uv, np.concatenate([np.column_stack([a, b, c]), np.column_stack([a, c, d])])


def _doubled_areas(uv, faces):
    p, q, r = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return (q - p)[:, 0] * (r - p)[:, 1] - (q - p)[:, 1] * (r - p)[:, 0]


def test_a_crumpled_patch_is_opened_and_its_held_border_kept():
    uv, faces = _grid(8)
    border = (uv == 0).any(axis=1) | (uv == 1).any(axis=1)
    crumpled = uv.copy()
    crumpled[~border] = np.random.default_rng(1).uniform(0.05, 0.95, ((~border).sum(), 2))
    assert (_doubled_areas(crumpled, faces) <= 0).sum() > 10
    median = np.median(np.abs(_doubled_areas(uv, faces)))
    opened, folded = untangle_plane(crumpled, faces, ~border, 0.1 * median, 0.1 * median, 100)
    assert folded == 0 and (_doubled_areas(opened, faces) > 0).all()
    np.testing.assert_array_equal(opened[border], uv[border])
    assert (_doubled_areas(crumpled, faces) <= 0).sum() > 10  # the input is not changed


def test_with_nothing_movable_the_folds_stay_and_are_counted():
    uv, faces = _grid(4)
    uv[5] = [1.4, 0.2]
    folded_before = int((_doubled_areas(uv, faces) <= 0).sum())
    opened, folded = untangle_plane(uv, faces, np.zeros(len(uv), dtype=bool), 0.0, 1e-3)
    assert folded == folded_before > 0
    np.testing.assert_array_equal(opened, uv)


def test_bad_input_is_refused():
    uv, faces = _grid(3)
    movable = np.ones(len(uv), dtype=bool)
    with pytest.raises(ValueError, match="min_area"):
        untangle_plane(uv, faces, movable, -1.0, 0.1)
    with pytest.raises(ValueError, match="smoothing"):
        untangle_plane(uv, faces, movable, 0.0, 0.0)
    with pytest.raises(ValueError, match="movable"):
        untangle_plane(uv, faces, movable[:-1], 0.0, 0.1)
    with pytest.raises(ValueError, match="uv"):
        untangle_plane(uv[:, :1], faces, movable, 0.0, 0.1)
    with pytest.raises(seqmorph.MeshError, match="faces"):
        untangle_plane(uv, faces + 1, movable, 0.0, 0.1)
    bad = uv.copy()
    bad[2, 1] = np.nan
    with pytest.raises(seqmorph.MeshError, match="uv"):
        untangle_plane(bad, faces, movable, 0.0, 0.1)


def test_sweeps_carried_on_in_one_call_match_sweeps_called_one_at_a_time():
    # Between sweeps the kernel keeps which triangles are below min_area,
    # checking again only those of vertices that moved: it must answer as
    # a fresh call (which checks every triangle) given the last sweep's uv.
    uv, faces = _grid(12)
    border = (uv == 0).any(axis=1) | (uv == 1).any(axis=1)
    crumpled = uv.copy()
    inner = np.flatnonzero(~border)
    crumpled[inner] += np.random.default_rng(7).normal(scale=0.08, size=(len(inner), 2))
    median = np.median(np.abs(_doubled_areas(uv, faces)))
    settings = (~border, 0.5 * median, 0.1 * median)
    stepped = crumpled
    for _ in range(12):
        stepped, folded_stepped = untangle_plane(stepped, faces, *settings, 1)
    at_once, folded = untangle_plane(crumpled, faces, *settings, 12)
    np.testing.assert_array_equal(at_once, stepped)
    assert folded == folded_stepped
    # the later sweeps had vertices to move that the first sweep did not
    first, _ = untangle_plane(crumpled, faces, *settings, 1)
    second, _ = untangle_plane(first, faces, *settings, 1)
    newly = ((second != first).any(axis=1) & (first == crumpled).all(axis=1)).sum()
    assert newly > 0


def test_a_triangle_with_a_corner_twice_changes_nothing():
    # (v, a, v) has no area wherever v goes: left out, the untangling is as
    # without it (it pulled v along, and kept every sweep going)
    uv, faces = _grid(8)
    border = (uv == 0).any(axis=1) | (uv == 1).any(axis=1)
    crumpled = uv.copy()
    crumpled[~border] = np.random.default_rng(4).uniform(0.05, 0.95, ((~border).sum(), 2))
    v, a = faces[20, 0], faces[20, 1]
    median = np.median(np.abs(_doubled_areas(uv, faces)))
    settings = (~border, 0.1 * median, 0.1 * median, 40)
    plain, _ = untangle_plane(crumpled, faces, *settings)
    with_it, _ = untangle_plane(crumpled, np.vstack([faces, [v, a, v]]), *settings)
    np.testing.assert_array_equal(with_it, plain)
    still, _ = untangle_plane(uv, np.vstack([faces, [v, a, v]]), *settings)
    np.testing.assert_array_equal(still, uv)  # nothing folded: nothing moves


def test_plane_doubled_areas_are_numpys_bit_for_bit_and_refuse_bad_input():
    from seqmorph.geometry.kernels import plane_doubled_areas
    uv, faces = _grid(8)
    crumpled = uv + np.random.default_rng(2).normal(scale=0.2, size=uv.shape)
    areas = plane_doubled_areas(crumpled, faces)
    assert (areas <= 0).any() and (areas > 0).any()
    assert np.array_equal(areas, _doubled_areas(crumpled, faces))
    assert plane_doubled_areas(uv, faces[::-1, ::-1]).max() < 0  # clockwise is negative
    assert plane_doubled_areas(uv, np.zeros((0, 3), int)).shape == (0,)
    with pytest.raises(seqmorph.MeshError, match="faces"):
        plane_doubled_areas(uv, [[0, 1, len(uv)]])
    with pytest.raises(seqmorph.ArgumentError, match="uv"):
        plane_doubled_areas(np.zeros((4, 3)), [[0, 1, 2]])
