"""The per-triangle helpers the unfolding leans on, against plain
definitions: boundary edges (a directed edge no face runs the other way),
all_of / any_of (numpy's mask[items].all / .any along rows), and spans
(the entries of some items of a faces_around layout), extents (np.ptp over
each frame's points), edge_stretch (the share of edges past a factor of
their rest length, and the worst long one) and barycentric coordinates
(the normal equations' solution, as numpy computed them)."""
import numpy as np
import pytest

from seqmorph import _core
from seqmorph.errors import ArgumentError, MeshError
from seqmorph.geometry.triangles import (all_of, any_of, barycentric, boundary_edges,
                                        edge_stretch, edges, extents, face_edges, face_normals,
                                        faces_around, faces_of, outward, spans, vertex_normals)
from conftest import icosphere


def _reference_boundary(faces):
    """In boundary_edges' order: every face's first sides, then second, then third."""
    directed = [(int(f[k]), int(f[(k + 1) % 3])) for k in range(3) for f in faces]
    present = set(directed)
    return [edge for edge in directed if (edge[1], edge[0]) not in present]


def test_boundary_edges_are_the_directed_edges_no_face_runs_back(rng):
    v, f = icosphere(2)
    assert boundary_edges(f).shape == (0, 2)  # closed
    for _ in range(20):
        patch = f[rng.random(len(f)) < rng.uniform(0.2, 0.9)]
        if rng.random() < 0.3:  # a face the wrong way round: its edges count as boundary
            patch[0] = patch[0, ::-1]
        assert boundary_edges(patch).tolist() == [list(e) for e in _reference_boundary(patch)]


def test_a_degenerate_faces_edge_from_a_vertex_to_itself_is_not_boundary():
    faces = np.array([[0, 0, 1], [0, 1, 2]])
    assert boundary_edges(faces).tolist() == [list(e) for e in _reference_boundary(faces)]
    assert boundary_edges(faces).tolist() == [[1, 2], [2, 0]]
    assert boundary_edges(np.zeros((0, 3), dtype=int)).shape == (0, 2)


def test_boundary_edges_refuse_what_is_no_triangle_list():
    with pytest.raises(MeshError, match="index out of range"):
        boundary_edges(np.array([[0, 1, -1]]))
    with pytest.raises(ArgumentError, match="shape"):
        boundary_edges(np.array([[0, 1]]))
    with pytest.raises(ArgumentError, match="integers"):
        boundary_edges(np.array([[0.0, 1.0, 2.0]]))


def test_all_of_and_any_of_are_numpys_row_reductions(rng):
    mask = rng.random(50) < 0.7
    for width in (2, 3):
        items = rng.integers(0, 50, (200, width))
        np.testing.assert_array_equal(all_of(mask, items), mask[items].all(axis=1))
        np.testing.assert_array_equal(any_of(mask, items), mask[items].any(axis=1))
    empty = np.zeros((0, 3), dtype=int)
    assert all_of(mask, empty).shape == any_of(mask, empty).shape == (0,)
    before = mask.copy()
    all_of(mask, items), any_of(mask, items)
    np.testing.assert_array_equal(mask, before)  # the mask is not written


def test_faces_around_lists_each_vertexs_faces_ascending(rng):
    """Against the definition, on a shuffled icosphere with two vertices in
    no face and a triangle with a corner twice (listed twice there); a
    corner past vertex_count and faces that are not (m, width) refused."""
    v, f = icosphere(2)
    f = np.vstack([f[rng.permutation(len(f))], [[5, 5, 7]]])
    count = len(v) + 2
    start, around = faces_around(f, count)
    assert start.dtype == around.dtype == np.int32
    assert start[0] == 0 and start[-1] == f.size and np.all(np.diff(start) >= 0)
    for vertex in range(count):
        expected = [k for k in range(len(f)) for corner in f[k] if corner == vertex]
        assert around[start[vertex]:start[vertex + 1]].tolist() == expected
    assert start[len(v)] == start[count]  # the two vertices in no face have none
    with pytest.raises(MeshError, match="out of range"):
        faces_around(f, len(v) - 1)
    with pytest.raises(MeshError, match="out of range"):
        faces_around(np.array([[0, -1, 2]]), 3)
    with pytest.raises(ArgumentError, match="width"):
        faces_around(np.arange(6), 6)
    empty_start, empty_around = faces_around(np.zeros((0, 3), dtype=np.int32), 4)
    assert empty_start.tolist() == [0] * 5 and empty_around.size == 0


def test_face_edges_are_the_sorted_distinct_sides(rng):
    """Against np.unique of the sides' (low, high) keys: a shuffled
    icosphere with a fan of 40 triangles round one vertex (more sides than
    a vertex's few, sorted otherwise) and a triangle with a corner twice
    (its side from the vertex to itself an edge); faces out of range
    refused."""
    v, f = icosphere(1)
    n = len(v)
    fan = np.array([[n, n + 1 + k, n + 2 + k] for k in range(40)])
    f = np.vstack([f[rng.permutation(len(f))], fan, [[3, 3, 5]]])
    count = n + 42
    ends = np.stack([f, np.roll(f, -1, axis=1)], axis=2)
    keys = ends.min(axis=2) * count + ends.max(axis=2)
    unique, inverse = np.unique(keys, return_inverse=True)
    pairs, sides = face_edges(f, count)
    np.testing.assert_array_equal(pairs, np.stack([unique // count, unique % count], axis=1))
    np.testing.assert_array_equal(sides, inverse.reshape(-1, 3))
    np.testing.assert_array_equal(edges(f, count), pairs)
    assert [3, 3] in pairs.tolist()
    with pytest.raises(MeshError, match="out of range"):
        face_edges(f, count - 1)


def test_face_and_vertex_normals_are_numpys_to_the_bit(rng):
    """Against numpy's cross product, sums by vertex and norms, on a
    shuffled, scaled, displaced icosphere with a degenerate triangle and a
    vertex in none (their normals 0); unit normals where numpy's squares
    leave a double's range; faces out of range refused."""
    v, f = icosphere(2)
    v = np.vstack([v * 3.7 + rng.normal(0, 0.05, v.shape) + [1e3, 0, -2], [[9, 9, 9]]])
    f = np.vstack([f[rng.permutation(len(f))], [[4, 4, 8]]])
    corners = v[f]
    cross = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    by_vertex = np.stack([np.bincount(f.ravel(), np.repeat(cross[:, d], 3), len(v))
                          for d in range(3)], axis=1)
    unit = (lambda n: n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300))
    np.testing.assert_array_equal(face_normals(v, f), unit(cross))
    np.testing.assert_array_equal(vertex_normals(v, f), unit(by_vertex))
    assert not face_normals(v, f)[-1].any() and not vertex_normals(v, f)[-1].any()
    # a sliver whose cross product's squares underflow (numpy's formula made
    # its normal 1e140 long) and a huge triangle whose squares overflow: unit
    tiny = np.array([[0, 0, 0], [1e-85, 0, 0], [0, 1e-85, 0], [1e100, 0, 0], [0, 1e100, 0]])
    both = face_normals(tiny, [[0, 1, 2], [0, 3, 4]])
    np.testing.assert_allclose(both, [[0, 0, 1], [0, 0, 1]], rtol=0, atol=1e-15)
    with pytest.raises(MeshError, match="out of range"):
        face_normals(v[:10], f)
    with pytest.raises(MeshError, match="out of range"):
        vertex_normals(v, -f)


def test_faces_of_are_the_distinct_faces_around_some_vertices(rng):
    """Against np.unique of the faces that hold any of the vertices, for
    none, one, some (repeated, unsorted) and all of an icosphere's vertices
    and for its edges; a vertex or a layout out of range refused."""
    v, f = icosphere(2)
    layout = faces_around(f, len(v))
    for which in (np.zeros(0, dtype=int), np.array([7]), rng.integers(0, len(v), 40),
                  np.arange(len(v))):
        near = faces_of(layout, which, len(f))
        assert near.dtype == np.int32
        assert near.tolist() == np.flatnonzero(np.isin(f, which).any(axis=1)).tolist()
    pairs = edges(f, len(v))
    assert faces_of(faces_around(pairs, len(v)), [3, 4], len(pairs)).tolist() == (
        np.flatnonzero(np.isin(pairs, [3, 4]).any(axis=1)).tolist())
    with pytest.raises(MeshError, match="out of range"):
        faces_of(layout, [len(v)], len(f))
    with pytest.raises(MeshError, match="out of range"):
        faces_of(layout, [-1], len(f))
    with pytest.raises(MeshError, match="out of range"):  # ids past face_count
        faces_of(layout, [f[-1, 0]], len(f) - 1)
    start, ids = layout
    with pytest.raises(MeshError, match="out of range"):  # a span past the ids
        faces_of((start, ids[:10]), [len(v) - 1], len(f))


def test_spans_are_each_chosen_vertexs_triangles_in_order(rng):
    v, f = icosphere(2)
    start, around = faces_around(f, len(v))
    which = rng.choice(len(v), 30, replace=False)
    owner, entry = spans(start, which)
    for position, vertex in enumerate(which):
        mine = around[entry[owner == position]]
        assert sorted(mine.tolist()) == np.flatnonzero((f == vertex).any(axis=1)).tolist()
    assert np.all(np.diff(owner) >= 0)  # item by item, in the order given
    empty = spans(start, np.zeros(0, dtype=int))
    assert empty[0].shape == empty[1].shape == (0,)
    # the same layout of edges (width 2): each vertex's edges, ascending
    from seqmorph.geometry.triangles import edges
    pairs = edges(f, len(v))
    start, around = faces_around(pairs, len(v))
    for vertex in which:
        mine = around[start[vertex]:start[vertex + 1]]
        assert mine.tolist() == np.flatnonzero((pairs == vertex).any(axis=1)).tolist()


def test_outward_winds_every_face_alike_and_each_closed_piece_out(rng):
    body_v, body_f = icosphere(3)
    eye_v, eye_f = icosphere(1)
    vertices = np.vstack([body_v, 0.1 * eye_v + [0.5, 0.0, 0.0]])
    faces = np.vstack([body_f, eye_f + len(body_v)])
    assert outward(vertices, faces) is faces                    # wound out already: itself
    mixed = faces.copy()
    some = rng.choice(len(body_f), len(body_f) // 3, replace=False)
    mixed[some] = mixed[some, ::-1]                             # a third of the body reversed
    mixed[len(body_f):] = mixed[len(body_f):, ::-1]              # the eye inside out
    np.testing.assert_array_equal(outward(vertices, mixed), faces)
    np.testing.assert_array_equal(outward(vertices, faces[:, ::-1]), faces)
    # an open flat sheet: wound alike (the lowest face's way), else left as it is
    flat = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [2, 0.5, 0]])
    crossed = np.array([[0, 1, 2], [0, 3, 2], [1, 4, 2]])   # the second runs 2 -> 0 as the first
    np.testing.assert_array_equal(outward(flat, crossed), [[0, 1, 2], [2, 3, 0], [1, 4, 2]])


def test_extents_are_numpys_ptp_over_the_points_of_each_frame():
    rng = np.random.default_rng(4)
    frames = rng.normal(size=(5, 37, 3)) * [1.0, 10.0, 0.1]
    np.testing.assert_array_equal(extents(frames), np.ptp(frames, axis=1))
    np.testing.assert_array_equal(extents(frames[2]), np.ptp(frames[2], axis=0))
    assert extents(frames[:, :1]).max() == 0.0  # one point: no extent


def test_edge_stretch_counts_the_edges_past_the_factor_and_the_worst_long_one():
    v, f = icosphere(2)
    frames = np.repeat(v[None], 4, axis=0) * np.array([1.0, 1.2, 0.9, 1.0])[:, None, None]
    frames[3, 5] *= 3.0                        # one vertex pulled out: its edges stretch
    pairs = np.array(sorted({tuple(sorted((a, b))) for t in f for a, b in
                             ((t[0], t[1]), (t[1], t[2]), (t[2], t[0]))}))
    rest = np.linalg.norm(v[pairs[:, 0]] - v[pairs[:, 1]], axis=1)
    moved = np.linalg.norm(frames[:, pairs[:, 0]] - frames[:, pairs[:, 1]], axis=2)
    ratio = moved / rest
    share, worst = edge_stretch(v, f, frames)
    assert share == ((ratio > 2) | (ratio < 0.5)).mean() > 0
    long = rest >= 0.25 * np.median(rest)
    assert worst == max(ratio[:, long].max(), 1 / ratio[:, long].min())
    # the same against each frame's own rest shape, the rest repeated
    assert edge_stretch(np.repeat(v[None], 4, axis=0), f, frames) == (share, worst)


def _numpy_barycentric(points, triangles):
    """The normal equations' solution in numpy, each sum of products taken
    a coordinate at a time in order (barycentric's definition before C)."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    v0, v1, v2 = b - a, c - a, points - a

    def dot(u, w):
        total = u[:, 0] * w[:, 0]
        for column in range(1, u.shape[1]):
            total += u[:, column] * w[:, column]
        return total
    d00, d01, d11, d20, d21 = dot(v0, v0), dot(v0, v1), dot(v1, v1), dot(v2, v0), dot(v2, v1)
    det = d00 * d11 - d01 * d01
    det = np.where(np.abs(det) > 1e-300, det, 1.0)
    v = (d11 * d20 - d01 * d21) / det
    w = (d00 * d21 - d01 * d20) / det
    return np.stack([1 - v - w, v, w], axis=1)


@pytest.mark.parametrize("dimension", [2, 3])
def test_barycentric_coordinates_are_numpys_to_the_bit(rng, dimension):
    """Points in, on and off random triangles of a displaced icosphere (or
    its first two coordinates), a degenerate triangle among them: the same
    bits as numpy's solution, reproducing points in their triangles' plane;
    wrong shapes and corners out of range refused."""
    v, f = icosphere(2)
    v = (v * 3.7 + rng.normal(0, 0.05, v.shape) + [1e3, 0, -2])[:, :dimension]
    corners = np.vstack([f[rng.integers(0, len(f), 300)], [[4, 4, 8]]])
    share = rng.uniform(-0.5, 1.5, (len(corners), 3))
    share /= share.sum(axis=1, keepdims=True)
    points = np.einsum("ij,ijk->ik", share, v[corners])
    weights = barycentric(points, v, corners)
    np.testing.assert_array_equal(weights, _numpy_barycentric(points, v[corners]))
    assert np.isfinite(weights).all()
    np.testing.assert_allclose(weights[:-1], share[:-1], atol=1e-6)
    with pytest.raises(ArgumentError, match="2-D or 3-D"):
        barycentric(np.zeros((3, 4)), np.zeros((5, 4)), corners[:3])
    with pytest.raises(MeshError, match="points"):  # the kernel refuses it as well
        _core.barycentric(np.zeros((3, 4)), np.zeros((5, 4)), corners[:3].astype(np.int32),
                          np.empty((3, 3)))
    with pytest.raises(ArgumentError, match="vertices"):
        barycentric(points, v[:, :1], corners)
    with pytest.raises(ArgumentError, match="corners"):
        barycentric(points, v, corners[:-1])
    with pytest.raises(MeshError, match="out of range"):
        barycentric(points, v[:8], corners)
