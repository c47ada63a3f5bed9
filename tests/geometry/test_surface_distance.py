"""Distances along a mesh's edges, against scipy's Dijkstra (a test-only
cross-check): from several seeds with their own start offsets, cut off at
a limit, and infinite where no path leads; to the bit the numpy loop the
C kernel replaced; bad input refused."""
import numpy as np
import pytest

import seqmorph
from seqmorph.geometry.surface_distance import edge_path_distances
from seqmorph.geometry.triangles import edges
from conftest import icosphere

csgraph = pytest.importorskip("scipy.sparse.csgraph")
sparse = pytest.importorskip("scipy.sparse")


def _reference(vertices, mesh_edges, seeds, start):
    """Dijkstra from a virtual source joined to each seed by its start."""
    n = len(vertices)
    length = np.linalg.norm(vertices[mesh_edges[:, 0]] - vertices[mesh_edges[:, 1]], axis=1)
    rows = np.concatenate([mesh_edges[:, 0], mesh_edges[:, 1], np.full(len(seeds), n)])
    cols = np.concatenate([mesh_edges[:, 1], mesh_edges[:, 0], seeds])
    # a zero start would be a missing entry to scipy: every start is shifted by 1
    graph = sparse.coo_matrix((np.concatenate([length, length, start + 1.0]), (rows, cols)),
                              shape=(n + 1, n + 1)).tocsr()
    return csgraph.dijkstra(graph, indices=n)[:n] - 1.0


def test_distances_are_the_shortest_edge_paths_from_the_seeds(rng):
    v, f = icosphere(3)
    v = v * rng.uniform(0.5, 1.5, size=(1, 3))  # an ellipsoid: edges of many lengths
    mesh_edges = edges(f, len(v))
    for _ in range(5):
        seeds = rng.choice(len(v), size=4, replace=False)
        start = rng.uniform(0.0, 0.2, size=4)
        expected = _reference(v, mesh_edges, seeds, start)
        limit = float(np.quantile(expected, 0.6))
        got = edge_path_distances(v, mesh_edges, seeds, start, limit)
        inside = expected < limit
        assert np.allclose(got[inside], expected[inside], rtol=0, atol=1e-12)
        assert np.isinf(got[~inside]).all()


def test_a_vertex_no_edge_path_reaches_stays_infinite(rng):
    v, f = icosphere(2)
    mesh_edges = edges(f, len(v))
    kept = mesh_edges[(v[mesh_edges[:, 0], 2] > 0) & (v[mesh_edges[:, 1], 2] > 0)]
    top = int(np.argmax(v[:, 2]))
    got = edge_path_distances(v, kept, np.array([top]), np.array([0.0]), np.inf)
    assert got[top] == 0.0 and np.isfinite(got[v[:, 2] > 0]).all()
    assert np.isinf(got[v[:, 2] < 0]).all()
    # a seed whose start is already past the limit starts nothing
    assert np.isinf(edge_path_distances(v, kept, np.array([top]), np.array([2.0]), 1.0)).all()


def _label_correcting(vertices, mesh_edges, seeds, start, limit):
    """The numpy definition the kernel replaced: rounds relaxing the edges
    leaving the vertices the last round improved, each length numpy's norm."""
    distance = np.full(len(vertices), np.inf)
    near = start < limit
    np.minimum.at(distance, seeds[near], start[near])
    tail = np.concatenate([mesh_edges[:, 0], mesh_edges[:, 1]])
    head = np.concatenate([mesh_edges[:, 1], mesh_edges[:, 0]])
    length = np.linalg.norm(vertices[tail] - vertices[head], axis=1)
    frontier = np.unique(seeds[near])
    while frontier.size:
        out = np.flatnonzero(np.isin(tail, frontier))
        reach = distance[tail[out]] + length[out]
        better = (reach < distance[head[out]]) & (reach < limit)
        best = np.full(len(vertices), np.inf)
        np.minimum.at(best, head[out][better], reach[better])
        frontier = np.unique(head[out][better])
        distance[frontier] = best[frontier]
    return distance


def test_distances_are_the_label_correcting_loops_to_the_bit(rng):
    # Rounded sums are path-dependent; both reach the least one over the paths. On a grid
    # of integer lengths with ties, duplicate seeds and zero-length edges alike.
    v, f = icosphere(3)
    cases = [(v * rng.uniform(0.5, 1.5, size=(1, 3)), edges(f, len(v)))]
    for _ in range(40):
        n = int(rng.integers(2, 50))
        cases.append((rng.integers(0, 3, size=(n, 3)).astype(float),
                      rng.integers(0, n, size=(int(rng.integers(0, 4 * n)), 2))))
    for vertices, mesh_edges in cases:
        seeds = rng.integers(0, len(vertices), size=int(rng.integers(1, 6)))
        start = rng.integers(0, 3, size=len(seeds)) * rng.choice([1.0, 0.1], size=len(seeds))
        for limit in (0.5, 2.0, float(rng.uniform(1, 6)), np.inf):
            assert np.array_equal(edge_path_distances(vertices, mesh_edges, seeds, start, limit),
                                  _label_correcting(vertices, mesh_edges, seeds, start, limit))


def test_bad_paths_are_refused():
    # (no vertices is no error: nothing to measure)
    assert edge_path_distances(np.zeros((0, 3)), np.zeros((0, 2), dtype=int), np.zeros(0, int),
                               np.zeros(0), 1.0).shape == (0,)
    v, f = icosphere(1)
    mesh_edges = edges(f, len(v))
    seed, start = np.array([0]), np.array([0.0])
    with pytest.raises(seqmorph.ArgumentError, match="seeds"):
        edge_path_distances(v, mesh_edges, np.array([len(v)]), start, 1.0)
    with pytest.raises(seqmorph.MeshError, match="edges"):
        edge_path_distances(v, np.vstack([mesh_edges, [[0, len(v)]]]), seed, start, 1.0)
    with pytest.raises(seqmorph.ArgumentError, match="start"):
        edge_path_distances(v, mesh_edges, seed, np.array([0.0, 1.0]), 1.0)
    bad = v.copy()
    bad[3, 1] = np.nan
    with pytest.raises(seqmorph.MeshError, match="vertices: value is NaN"):
        edge_path_distances(bad, mesh_edges, seed, start, 1.0)
