"""Mean value parameterization (Floater 2003) of patches: a planar patch
maps to itself, curved caps and caps with holes lie in the disk without a
folded triangle, boundary loops walked as a dictionary walk finds them,
and the error paths."""
import numpy as np
import pytest

import seqmorph
from seqmorph import _core
from seqmorph.geometry.triangles import boundary_edges
from seqmorph.correspondence.parameterization import (boundary_loops, disk_parameterization,
                                       mean_value_parameterization)
from conftest import icosphere


def _grid(n: int, rng) -> tuple[np.ndarray, np.ndarray]:
    """A unit square in z = 0, triangulated irregularly (jittered inner
    vertices, random diagonals), faces counter-clockwise seen from +z."""
    xs, ys = np.meshgrid(np.linspace(0, 1, n), np.linspace(0, 1, n), indexing="ij")
    v = np.column_stack([xs.ravel(), ys.ravel(), np.zeros(n * n)])
    inner = (xs.ravel() > 0) & (xs.ravel() < 1) & (ys.ravel() > 0) & (ys.ravel() < 1)
    v[inner, :2] += rng.uniform(-0.3, 0.3, (inner.sum(), 2)) / (n - 1)
    index = np.arange(n * n).reshape(n, n)
    faces = []
    for i in range(n - 1):
        for j in range(n - 1):
            a, b, c, d = index[i, j], index[i + 1, j], index[i + 1, j + 1], index[i, j + 1]
            faces += [[a, b, c], [a, c, d]] if rng.random() < 0.5 else [[a, b, d], [b, c, d]]
    return v, np.array(faces)


def _areas(uv, faces):
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return 0.5 * ((b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0])


def test_a_planar_quad_patch_with_its_own_boundary_maps_to_itself(rng):
    v, f = _grid(9, rng)
    outer = boundary_loops(f)[0]
    assert len(boundary_loops(f)) == 1 and len(outer) == 4 * 8
    uv = mean_value_parameterization(v, f, outer, v[outer, :2])
    np.testing.assert_allclose(uv, v[:, :2], atol=1e-12)


def test_a_curved_cap_lies_in_the_unit_disk_without_folds():
    v, f = icosphere(3)
    cap = f[(v[f][:, :, 2] > -0.2).all(axis=1)]
    uv, closed_v, closed_f = disk_parameterization(v, cap)
    used = np.unique(cap)
    assert (np.linalg.norm(uv[used], axis=1) <= 1 + 1e-12).all()
    outer = boundary_loops(cap)[0]
    np.testing.assert_allclose(np.linalg.norm(uv[outer], axis=1), 1.0, atol=1e-12)
    assert (_areas(uv, closed_f) > 0).all()


def test_holes_are_closed_by_fans_and_nothing_folds(rng):
    v, f = _grid(11, rng)
    centre = f[np.linalg.norm(v[f].mean(axis=1)[:, :2] - 0.5, axis=1) < 0.15]
    holed = np.array([face for face in f.tolist() if face not in centre.tolist()])
    uv, closed_v, closed_f = disk_parameterization(v, holed)
    assert len(closed_v) == len(v) + 1 and len(closed_f) > len(holed)
    np.testing.assert_array_equal(closed_f[:len(holed)], holed)
    assert (_areas(uv, closed_f) > 0).all()


def test_patch_errors_are_reported():
    v, f = icosphere(1)
    with pytest.raises(seqmorph.MeshError, match="closed"):
        disk_parameterization(v, f)
    with pytest.raises(seqmorph.MeshError, match="reaches no held vertex"):
        # a closed sphere beside the square: none of its vertices is held
        sq, sf = _grid(3, np.random.default_rng(0))
        both_v = np.vstack([sq, v + 5])
        both_f = np.vstack([sf, f + len(sq)])
        outer = boundary_loops(sf)[0]
        mean_value_parameterization(both_v, both_f, outer, sq[outer, :2])
    with pytest.raises(seqmorph.MeshError, match="twice"):
        # two squares sharing one corner: the boundary passes it twice
        sq, sf = _grid(2, np.random.default_rng(0))
        boundary_loops(np.vstack([sf, np.where(sf == 0, 0, sf + 3)]))


def _walked_loops(boundary):
    """Boundary loops by a dictionary walk (boundary_loops before C): from
    each edge's start not walked yet, in the edges' order; "twice" or "open"
    where the boundary is no set of simple loops."""
    following = dict(zip(boundary[:, 0].tolist(), boundary[:, 1].tolist()))
    if len(following) != len(boundary):
        return "twice"
    loops, seen = [], set()
    for start in following:
        if start in seen:
            continue
        loop = [start]
        seen.add(start)
        while (step := following[loop[-1]]) != start:
            if step in seen or step not in following:
                return "open"
            loop.append(step)
            seen.add(step)
        loops.append(loop)
    return loops


def _kernel_loops(boundary):
    vertices, ends = (np.empty(len(boundary), dtype=np.int32) for _ in range(2))
    edges = np.ascontiguousarray(boundary, dtype=np.int32)
    count, fault = _core.boundary_loops(edges, int(edges.max(initial=0)) + 1, vertices, ends)
    if fault:
        return "twice" if fault == 1 else "open"
    return [part.tolist() for part in np.split(vertices, ends[:count - 1])] if count else []


def test_boundary_loops_are_those_a_walk_by_dictionary_finds(rng):
    """Patches cut from a sphere (one loop, several, a boundary passing a
    vertex twice) and hand-made edge lists that run into a walked loop or
    stop: the same loops in the same order, or the same fault; longest
    first from boundary_loops, ties in the walk's order."""
    v, f = icosphere(3)
    seen_faults = set()
    for trial in range(40):
        keep = np.ones(len(f), dtype=bool)
        for centre in rng.integers(0, len(v), rng.integers(1, 6)):
            keep &= ~(np.linalg.norm(v[f].mean(axis=1) - v[centre], axis=1) <
                      rng.uniform(0.1, 0.6))
        patch = f[keep]
        if not len(patch):
            continue
        boundary = boundary_edges(patch)
        walked = _walked_loops(boundary)
        assert _kernel_loops(boundary) == walked
        if isinstance(walked, str):
            seen_faults.add(walked)
            with pytest.raises(seqmorph.MeshError):
                boundary_loops(patch)
        else:
            loops = boundary_loops(patch)
            assert [loop.tolist() for loop in loops] == sorted(walked, key=len, reverse=True)
            assert all(loop.dtype == np.int64 for loop in loops)
    runs_into = np.array([[1, 3], [2, 3], [3, 4], [4, 1]])    # 2 -> 3 meets the walked loop
    stops = np.array([[5, 6], [6, 7], [7, 5], [8, 9]])         # 9 starts no edge
    twice = np.array([[1, 2], [2, 1], [1, 3], [3, 1]])
    assert seen_faults == {"twice"}  # a consistent patch does not stop, but may pinch
    for edges, fault in ((runs_into, "open"), (stops, "open"), (twice, "twice")):
        assert _walked_loops(edges) == fault and _kernel_loops(edges) == fault
    assert _kernel_loops(np.zeros((0, 2))) == [] == boundary_loops(np.zeros((0, 3), dtype=int))
    with pytest.raises(seqmorph.MeshError, match="out of range"):
        _kernel_loops(np.array([[0, -1], [-1, 0]]))
    with pytest.raises(seqmorph.MeshError, match="out of range"):
        _core.boundary_loops(np.array([[0, 5], [5, 0]], dtype=np.int32), 5,
                             *(np.empty(2, dtype=np.int32) for _ in range(2)))


def test_bad_input_is_refused_naming_the_argument(rng):
    v, f = _grid(4, rng)
    outer = boundary_loops(f)[0]
    with pytest.raises(ValueError, match="faces"):
        mean_value_parameterization(v, f + 100, outer, v[outer, :2])
    with pytest.raises(ValueError, match="boundary"):
        mean_value_parameterization(v, f, [], np.zeros((0, 2)))
    with pytest.raises(ValueError, match="boundary_uv"):
        mean_value_parameterization(v, f, outer, v[outer, :1])
    nan = v.copy()
    nan[5, 1] = np.nan
    with pytest.raises(ValueError, match="vertices"):
        mean_value_parameterization(nan, f, outer, v[outer, :2])
    with pytest.raises(ValueError, match="boundary_uv"):
        mean_value_parameterization(v, f, outer, np.full((len(outer), 2), np.inf))


def test_symmetric_weights_are_placed_as_the_general_solve_places_them(rng):
    """Uniform weights (the same both ways) solved by CHOLMOD as
    symmetric give the LU solve's placing; a part that reaches no held
    vertex is refused either way."""
    from seqmorph.correspondence.parameterization import place_by_weights
    from seqmorph.geometry.triangles import edges
    v, f = _grid(9, rng)
    pairs = edges(f, len(v))
    both = np.concatenate([pairs, pairs[:, ::-1]])
    held = np.zeros(len(v), dtype=bool)
    held[boundary_loops(f)[0]] = True
    uv = np.where(held[:, None], v[:, :2], 0.0)
    weights = (both[:, 0], both[:, 1], np.ones(len(both)))
    general = place_by_weights(uv, ~held, *weights)
    symmetric = place_by_weights(uv, ~held, *weights, symmetric=True)
    np.testing.assert_allclose(symmetric, general, atol=1e-12)
    assert (_areas(symmetric, f) > 0).all()
    with pytest.raises(seqmorph.MeshError, match="reaches no held vertex"):
        place_by_weights(uv, np.ones(len(v), dtype=bool), *weights, symmetric=True)


def test_place_by_weights_refuses_entries_that_do_not_fit_and_leaves_uv_alone():
    from seqmorph.correspondence.parameterization import place_by_weights
    uv = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 1.0], [9.0, 9.0]])
    placed = np.array([False, False, False, True])
    rows, cols = np.array([3, 3, 3]), np.array([0, 1, 2])
    placed_uv = place_by_weights(uv, placed, rows, cols, np.ones(3))
    np.testing.assert_allclose(placed_uv[3], [0.5, 1 / 3], atol=1e-12)
    assert uv[3].tolist() == [9.0, 9.0]  # the input is not written
    with pytest.raises(seqmorph.MeshError, match="index out of range"):
        place_by_weights(uv, placed, rows, np.array([0, 1, 4]), np.ones(3))
    with pytest.raises(seqmorph.ArgumentError, match="placed"):
        place_by_weights(uv, placed[:3], rows, cols, np.ones(3))
    with pytest.raises(ValueError, match="weights"):
        place_by_weights(uv, placed, rows, cols, np.ones(2))
    with pytest.raises(seqmorph.MeshError, match="NaN"):
        place_by_weights(uv, placed, rows, cols, np.array([1.0, np.nan, 1.0]))
    # the held vertices' weights all zero: no mean to take
    with pytest.raises(seqmorph.MeshError, match="degenerate triangles"):
        place_by_weights(uv, placed, rows, cols, np.zeros(3), symmetric=True)


def test_mean_value_weights_are_floaters_half_angle_tangents_over_the_edge_lengths(rng):
    # against the definition through the angle itself (atan2 of the sine and cosine,
    # in long double); a corner of 179.99 degrees and two of 0.005 (where acos of the
    # cosine lost digits), and an edge of no length (its weight pulls its ends together)
    from seqmorph.correspondence.parameterization import mean_value_weights
    v = rng.normal(size=(40, 3))
    f = np.array([rng.choice(37, 3, replace=False) for _ in range(30)] +
                 [[37, 38, 39], [38, 39, 37], [37, 37, 38]])
    v[37], v[38] = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]
    angle = np.radians(179.99)
    v[39] = [np.cos(angle), np.sin(angle), 0.0]  # at 37: 179.99 degrees; at 38 and 39 thin
    rows, cols, weights = mean_value_weights(v, f)
    assert len(rows) == len(cols) == len(weights) == 6 * len(f)
    wide = v.astype(np.longdouble)
    for corner in range(3):
        i, j, k = f[:, corner], f[:, (corner + 1) % 3], f[:, (corner + 2) % 3]
        for block, other in ((2 * corner, j), (2 * corner + 1, k)):
            entries = slice(block * len(f), (block + 1) * len(f))
            assert rows[entries].tolist() == i.tolist() and cols[entries].tolist() == other.tolist()
        a, b = wide[j] - wide[i], wide[k] - wide[i]
        la, lb = np.sqrt((a * a).sum(axis=1)), np.sqrt((b * b).sum(axis=1))
        proper = (la > 0) & (lb > 0)
        sine = np.linalg.norm(np.cross(a, b), axis=1)
        angle = np.arctan2(sine, (a * b).sum(axis=1))[proper]
        expected = np.tan(angle / 2) / la[proper]
        got = weights[2 * corner * len(f):(2 * corner + 1) * len(f)][proper]
        np.testing.assert_allclose(got, expected.astype(float), rtol=1e-12)
    # the face with corner 37 twice: its zero-length edge's weight is 1 / 1e-300
    assert weights[len(f) - 1] == pytest.approx(1e300)
