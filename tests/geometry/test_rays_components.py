"""Ray crossings against a sphere's intersection formula, closest points
against dense samples (and a reused, moved tree against a new one),
connected components against a breadth-first search, the parts a vertex
set encloses against the whole graph's components, and argument errors."""
import numpy as np
import pytest

import seqmorph
from seqmorph.geometry.kernels import connected_components, ray_hits
from conftest import icosphere


def test_rays_from_inside_a_sphere_leave_once_and_rays_through_it_twice(rng):
    vertices, faces = icosphere(3)
    directions = rng.normal(size=(300, 3))
    origins = rng.uniform(-0.3, 0.3, size=(300, 3))
    hits = ray_hits(vertices, faces, origins, directions)
    assert (hits.first_face >= 0).all() and (hits.first_face == hits.last_face).all()
    exit_points = origins + hits.first_t[:, None] * directions
    # on the faceted sphere: between the inscribed and the unit radius
    assert np.all(np.abs(np.linalg.norm(exit_points, axis=1) - 1) < 0.01)
    # the crossed face holds the crossing
    a, b, c = (vertices[faces[hits.first_face, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    assert np.allclose(np.einsum("ij,ij->i", exit_points - a, normal), 0, atol=1e-9)
    # from outside, through the centre: in and out, at distances 4 -+ 1
    outside = -4 * directions / np.linalg.norm(directions, axis=1, keepdims=True)
    through = ray_hits(vertices, faces, outside, -outside / 4)
    assert np.allclose(through.first_t, 3, atol=0.01) and np.allclose(through.last_t, 5, atol=0.01)
    # t_max stops a ray before the sphere
    short = ray_hits(vertices, faces, outside, -outside / 4, t_max=2.5)
    assert (short.first_face == -1).all() and np.isinf(short.first_t).all()


def test_ray_errors_name_the_argument():
    vertices, faces = icosphere(0)
    with pytest.raises(seqmorph.MeshError, match="faces"):
        ray_hits(vertices, faces + 100, [[0, 0, 0]], [[1, 0, 0]])
    with pytest.raises(seqmorph.MeshError, match="origins"):
        ray_hits(vertices, faces, [[0, np.nan, 0]], [[1, 0, 0]])
    with pytest.raises(seqmorph.MeshError, match="directions"):
        ray_hits(vertices, faces, [[0, 0, 0]], [[np.inf, 0, 0]])
    with pytest.raises(ValueError, match="directions"):
        ray_hits(vertices, faces, [[0, 0, 0]], [[1, 0, 0], [0, 1, 0]])


def _breadth_first(n, edges):
    neighbours = [[] for _ in range(n)]
    for a, b in edges:
        neighbours[a].append(b)
        neighbours[b].append(a)
    labels, count = [-1] * n, 0
    for start in range(n):
        if labels[start] < 0:
            labels[start], queue = count, [start]
            while queue:
                for b in neighbours[queue.pop()]:
                    if labels[b] < 0:
                        labels[b] = count
                        queue.append(b)
            count += 1
    return np.array(labels)


def test_components_match_a_breadth_first_search(rng):
    n = 500
    edges = rng.integers(0, n, size=(420, 2))
    assert np.array_equal(connected_components(n, edges), _breadth_first(n, edges))
    assert np.array_equal(connected_components(n, edges[::-1, ::-1]), _breadth_first(n, edges))
    assert np.array_equal(connected_components(4, np.empty((0, 2), int)), np.arange(4))


def test_component_errors():
    with pytest.raises(seqmorph.MeshError, match="edges"):
        connected_components(3, [[0, 3]])
    with pytest.raises(ValueError, match="edges"):
        connected_components(3, [[0, 1, 2]])
    with pytest.raises(seqmorph.MeshError, match="vertex_count"):
        connected_components(0, np.empty((0, 2), int))


def test_enclosed_parts_of_a_random_graph_are_its_small_outside_parts_next_to_the_inside(rng):
    # without the growth's early stop, from the whole graph's components: every part
    # the C growth finds whole is one of these (the grid tests in test_xparam.py
    # cover parts grown only until too large)
    from seqmorph.geometry.kernels import VertexGraph
    n = 300
    for _ in range(30):
        edges = rng.integers(0, n, size=(rng.integers(150, 400), 2))
        inside, held = rng.random(n) < 0.3, rng.random(n) < 0.02
        limit = float(rng.integers(2, 40))
        outside = ~inside
        part = connected_components(n, edges[outside[edges].all(axis=1)])
        size = np.bincount(part[outside], minlength=part.max() + 1)
        next_to = np.zeros(len(size), dtype=bool)
        touching = edges[inside[edges].any(axis=1)].ravel()
        next_to[part[touching[outside[touching]]]] = True
        wanted = next_to & (size < limit)
        if next_to.any():
            largest = next_to & (size == size[next_to].max())
            wanted[np.flatnonzero(largest)[0]] = False  # the lowest-numbered of the largest
        wanted[part[held & outside]] = False
        np.testing.assert_array_equal(VertexGraph(n, edges).enclosed_parts(inside, held, limit),
                                      wanted[part] & outside)


def test_rings_grown_in_a_part_are_the_rings_of_its_own_edges(rng):
    """Against the part's own edges, ring by ring as the unfolding grew
    them in numpy (every edge whose tail is reached marks its head), on
    random graphs and parts, with 0 to 5 rings."""
    from seqmorph.geometry.kernels import VertexGraph
    n = 300
    for _ in range(30):
        edges = rng.integers(0, n, size=(rng.integers(150, 600), 2))
        graph = VertexGraph(n, edges)
        ids = np.flatnonzero(rng.random(n) < 0.6)
        local_of = np.full(n, -1)
        local_of[ids] = np.arange(len(ids))
        among = edges[(local_of[edges] >= 0).all(axis=1)]
        tails = local_of[np.concatenate([among[:, 0], among[:, 1]])]
        heads = local_of[np.concatenate([among[:, 1], among[:, 0]])]
        start = rng.random(len(ids)) < 0.05
        for rings in range(6):
            expected = start.copy()
            for _ in range(rings):
                expected[heads[expected[tails]]] = True
            np.testing.assert_array_equal(graph.grown(local_of, ids, start, rings), expected)


def test_vertex_graph_errors():
    from seqmorph.geometry.kernels import VertexGraph
    with pytest.raises(seqmorph.MeshError, match="edges"):
        VertexGraph(3, [[0, 3]])
    with pytest.raises(ValueError, match="edges"):
        VertexGraph(3, [[0, 1, 2]])
    with pytest.raises(seqmorph.MeshError, match="vertex_count"):
        VertexGraph(0, np.empty((0, 2), int))
    graph = VertexGraph(3, [[0, 1], [1, 2]])
    with pytest.raises(ValueError, match="inside"):
        graph.enclosed_parts(np.ones(4, dtype=bool), np.zeros(3, dtype=bool), 2)
    with pytest.raises(ValueError, match="held"):
        graph.enclosed_parts(np.ones(3, dtype=bool), np.zeros((3, 1), dtype=bool), 2)
    with pytest.raises(ValueError, match="limit"):
        graph.enclosed_parts(np.ones(3, dtype=bool), np.zeros(3, dtype=bool), np.nan)
    part, local_of, seed = np.array([0, 1]), np.array([0, 1, -1]), np.array([True, False])
    with pytest.raises(seqmorph.MeshError, match="ids"):  # a vertex past the graph
        graph.grown(local_of, np.array([0, 3]), seed, 1)
    with pytest.raises(seqmorph.MeshError, match="ids"):  # a place past the part
        graph.grown(np.array([0, 5, -1]), part, seed, 1)
    with pytest.raises(ValueError, match="local_of"):
        graph.grown(local_of[:2], part, seed, 1)
    with pytest.raises(ValueError, match="reached"):
        graph.grown(local_of, part, np.ones(3, dtype=bool), 1)
    with pytest.raises(seqmorph.MeshError, match="rings"):
        graph.grown(local_of, part, seed, -1)


def test_closest_points_lie_on_their_face_and_beat_every_sample(rng):
    from seqmorph.geometry.kernels import closest_points
    vertices, faces = icosphere(1)
    queries = rng.normal(size=(200, 3)) * 1.3
    found = closest_points(vertices, faces, queries)
    a, b, c = (vertices[faces[found.face, k]] for k in range(3))
    normal = np.cross(b - a, c - a)
    assert np.allclose(np.einsum("ij,ij->i", found.points - a, normal), 0, atol=1e-12)
    assert np.allclose(np.linalg.norm(found.points - queries, axis=1), found.distance)
    # dense samples of every triangle are never nearer
    u, v = np.meshgrid(np.linspace(0, 1, 25), np.linspace(0, 1, 25))
    keep = (u + v) <= 1
    u, v = u[keep], v[keep]
    tri = vertices[faces]                                                   # (m, 3, 3)
    samples = (tri[:, None, 0] + u[None, :, None] * (tri[:, None, 1] - tri[:, None, 0]) +
               v[None, :, None] * (tri[:, None, 2] - tri[:, None, 0])).reshape(-1, 3)
    nearest = np.linalg.norm(queries[:, None] - samples[None], axis=2).min(axis=1)
    assert np.all(found.distance <= nearest + 1e-12)
    assert np.all(nearest - found.distance < 0.05)


def test_closest_point_errors_name_the_argument():
    from seqmorph.geometry.kernels import closest_points
    vertices, faces = icosphere(0)
    with pytest.raises(seqmorph.MeshError, match="faces"):
        closest_points(vertices, faces + 100, [[0, 0, 0]])
    with pytest.raises(seqmorph.MeshError, match="queries"):
        closest_points(vertices, faces, [[0, np.nan, 0]])
    with pytest.raises(ValueError, match="queries"):
        closest_points(vertices, faces, [[0, 0]])


def test_a_triangle_tree_answers_like_a_new_one_after_moving_and_with_any_hints(rng):
    from seqmorph.geometry.kernels import TriangleTree, closest_points
    vertices, faces = icosphere(3)
    vertices = vertices * (1 + 0.2 * rng.random((len(vertices), 1)))  # bumpy: ties are rare
    queries = rng.normal(size=(300, 3)) * 1.5
    tree = TriangleTree(vertices, faces)
    first = tree.closest_points(queries)
    wrong_hints = rng.integers(-5, len(faces) + 5, size=len(queries))
    np.testing.assert_allclose(tree.closest_points(queries, wrong_hints).distance, first.distance,
                               atol=1e-12)
    moved = vertices * [1.5, 0.7, 1.0] + [0.2, 0.0, -0.3]
    tree.move(moved)
    fresh = closest_points(moved, faces, queries)
    again = tree.closest_points(queries, first.face)
    np.testing.assert_allclose(again.distance, fresh.distance, atol=1e-12)
    np.testing.assert_allclose(again.points, fresh.points, atol=1e-12)


def test_a_tree_with_a_few_vertices_moved_answers_like_a_new_one(rng):
    """move_some refits only the boxes over the moved vertices' triangles: a
    patch pushed far out, and later part of it back, is found by queries
    next to it exactly as by a tree built afresh (a box left stale would
    hide the patch from the search)."""
    from seqmorph.geometry.kernels import TriangleTree
    vertices, faces = icosphere(3)
    tree = TriangleTree(vertices, faces)
    now = vertices.copy()
    patch = np.flatnonzero(vertices[:, 0] > 0.8)
    back = patch[: len(patch) // 2]
    for ids, positions in [(patch, vertices[patch] * 3.0), (back, vertices[back]),
                           (np.array([0, 0]), np.array([[2.0, 2.0, 2.0], [0.0, 0.0, 5.0]]))]:
        tree.move_some(ids, positions)
        now[ids] = positions
        queries = np.concatenate([now[patch] * 1.05, rng.normal(size=(200, 3)) * 2,
                                  [[0.0, 0.0, 5.2]]])
        fresh = TriangleTree(now, faces).closest_points(queries)
        got = tree.closest_points(queries)
        np.testing.assert_array_equal(got.face, fresh.face)
        np.testing.assert_array_equal(got.points, fresh.points)
    assert tree.closest_points([[0.0, 0.0, 5.2]]).distance[0] < 0.2 + 1e-12  # the last one won
    with pytest.raises(ValueError, match="positions"):
        tree.move_some([1], [[0.0, np.nan, 0.0]])
    with pytest.raises(ValueError, match="positions"):
        tree.move_some([1, 2], [[0.0, 0.0, 0.0]])
    with pytest.raises(seqmorph.SeqmorphError, match="ids"):
        tree.move_some([len(vertices)], [[0.0, 0.0, 0.0]])
    with pytest.raises(seqmorph.SeqmorphError, match="ids"):
        tree.move_some([-1], [[0.0, 0.0, 0.0]])
    np.testing.assert_array_equal(tree.closest_points(queries).face, fresh.face)  # refused: kept


def test_of_equally_near_triangles_the_lowest_numbered_answers_hint_or_not(rng):
    """A query at a mesh vertex is as near every triangle round it: the
    answer is the lowest-numbered of them, whatever triangle the hint names
    (before, the first found won, so a hint could change the face)."""
    from seqmorph.geometry.kernels import TriangleTree
    vertices, faces = icosphere(2)
    tree = TriangleTree(vertices, faces)
    lowest = np.full(len(vertices), len(faces))
    np.minimum.at(lowest, faces.ravel(), np.repeat(np.arange(len(faces)), 3))
    plain = tree.closest_points(vertices)
    np.testing.assert_array_equal(plain.face, lowest)
    for _ in range(3):
        hinted = tree.closest_points(vertices, rng.integers(0, len(faces), size=len(vertices)))
        np.testing.assert_array_equal(hinted.face, lowest)


def _segment_distance(p, a, b):
    ab = b - a
    s = np.clip(((p - a) @ ab) / max(ab @ ab, 1e-300), 0, 1)
    return np.linalg.norm(p - (a + s * ab))


def test_triangles_without_area_are_their_edges_even_as_hints(rng):
    """Corners on one line, two corners on one point, all on one point: the
    closest point is on the edges, never NaN, also when the hint names such
    a triangle (issue 19 item 5)."""
    from seqmorph.geometry.kernels import TriangleTree
    vertices = np.array([[0, 0, 0], [1, 0, 0], [3, 0, 0], [0, 2, 0], [0, 2, 0], [5, 5, 5],
                         [10, 0, 0], [10, 1, 0], [10, 0, 1]], float)
    faces = np.array([[0, 1, 2], [3, 4, 1], [5, 5, 5], [6, 7, 8]])
    queries = rng.normal(size=(200, 3)) * 4 + [3, 1, 1]
    tree = TriangleTree(vertices, faces)
    for hint in (None, 0, 1, 2):
        got = tree.closest_points(queries, None if hint is None else np.full(len(queries), hint))
        assert np.isfinite(got.distance).all() and np.isfinite(got.points).all()
        for q, d in zip(queries, got.distance):
            edges = [_segment_distance(q, vertices[f[i]], vertices[f[(i + 1) % 3]])
                     for f in faces[:3] for i in range(3)]
            real = seqmorph.geometry.kernels.closest_points(vertices[6:], [[0, 1, 2]],
                                                            q[None]).distance[0]
            assert abs(d - min(min(edges), real)) < 1e-9


def test_a_triangle_tree_refuses_bad_input_naming_it():
    from seqmorph.geometry.kernels import TriangleTree
    vertices = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], dtype=float)
    tree = TriangleTree(vertices, [[0, 1, 2]])
    with pytest.raises(ValueError, match="vertices"):
        tree.move(vertices[:2])
    with pytest.raises(ValueError, match="vertices"):
        tree.move(np.full((3, 3), np.nan))
    with pytest.raises(ValueError, match="hints"):
        tree.closest_points([[0, 0, 1]], hints=[0, 1])
    with pytest.raises(ValueError, match="queries"):
        tree.closest_points([[0, np.inf, 1]])
    with pytest.raises(ValueError, match="faces"):
        TriangleTree(vertices, [[0, 1, 5]])
