"""Mean value coordinates, cage deformation, winding numbers, ray crossings,
closest points, connected components, patch boundaries, nearest points on
closed polylines, parts enclosed in a vertex graph, edges past their
bounds, edge length totals, plane untangling and plane triangles' areas
(numpy in, numpy out)."""
from __future__ import annotations

import threading
from typing import NamedTuple

import numpy as np

from ..errors import ArgumentError
from .. import _core
from .._arrays import as_float64, as_int32, check_shape
from .._memory import check_fits

__all__ = ["set_threads", "mvc_weights", "cage_deform", "winding_numbers", "RayHits", "ray_hits",
           "ClosestPoints", "TriangleTree", "closest_points", "connected_components",
           "boundary_edges", "nearest_on_loops", "VertexGraph",
           "edges_beyond", "edge_lengths", "edge_length_totals", "untangle_plane",
           "plane_doubled_areas", "svd3"]


def set_threads(count: int) -> int:
    """Use `count` threads (>= 1) in the kernels started from this thread
    (OpenMP's); returns the count before. OpenBLAS's pool is left at one
    thread (see seqmorph's package docstring)."""
    return _core.set_threads(int(count))


def _coordinates(value, name: str, rows: int | None = None) -> np.ndarray:
    """`value` as float64 of shape (rows, 3), refused naming `name` otherwise."""
    array = as_float64(value, name)
    check_shape(array, name, (rows, 3))
    return array


def _triangles(value, name: str = "faces") -> np.ndarray:
    """`value` as int32 of shape (m, 3), refused naming `name` otherwise."""
    array = as_int32(value, name)
    check_shape(array, name, (None, 3))
    return array


def mvc_weights(cage_vertices, cage_faces, points) -> np.ndarray:
    """Mean value coordinates of points with respect to a closed triangle cage.

    Parameters
    ----------
    cage_vertices : array_like, shape (c, 3)
        Cage vertex positions.
    cage_faces : array_like of int, shape (m, 3)
        Triangles of the cage, 0-based; the cage must be closed (every edge
        in exactly two faces) and consistently oriented.
    points : array_like, shape (n, 3)
        Points inside or outside the cage, or on it.

    Returns
    -------
    ndarray, shape (n, c), float64
        Row i holds the coordinates of point i: it sums to 1 and
        ``W @ cage_vertices`` reproduces the points (Ju et al. 2005). Computed
        in parallel over points, without the GIL.

    Raises
    ------
    MeshError
        Open, empty or inconsistently oriented cage, face index out of range,
        NaN or infinite coordinates.
    """
    vertices = _coordinates(cage_vertices, "cage_vertices")
    faces = _triangles(cage_faces, "cage_faces")
    pts = _coordinates(points, "points")
    out = np.empty((pts.shape[0], vertices.shape[0]), dtype=np.float64)
    _core.mvc_weights(vertices, faces, pts, out)
    return out


def cage_deform(weights, cages) -> np.ndarray:
    """Positions of the bound points for one cage or a sequence of cages.

    Parameters
    ----------
    weights : array_like, shape (n, c)
        Coordinates from :func:`mvc_weights`.
    cages : array_like, shape (c, 3) or (F, c, 3)
        One cage, or the cage of every frame.

    Returns
    -------
    ndarray, shape (n, 3) or (F, n, 3), float64
        ``weights @ cage`` for each frame; all frames are computed with one
        BLAS product, without the GIL.
    """
    w = as_float64(weights, "weights")
    q = as_float64(cages, "cages")
    check_shape(w, "weights", (None, None))
    single = q.ndim == 2
    if single:
        q = q[np.newaxis]
    check_shape(q, "cages", (None, w.shape[1], 3))
    check_fits(24.0 * q.shape[0] * w.shape[0], f"deforming {w.shape[0]} points over "
               f"{q.shape[0]} frames", "deform fewer frames at a time")
    out = np.empty((q.shape[0], w.shape[0], 3), dtype=np.float64)
    _core.cage_deform(w, q, out)
    return out[0] if single else out


def winding_numbers(vertices, faces, points) -> np.ndarray:
    """Generalized winding numbers of points with respect to a triangle surface.

    Parameters
    ----------
    vertices : array_like, shape (v, 3)
    faces : array_like of int, shape (m, 3)
    points : array_like, shape (n, 3)

    Returns
    -------
    ndarray, shape (n,), float64
        1 inside and 0 outside a closed, outward-oriented surface; a point
        is inside when its winding number exceeds 0.5. Computed in parallel
        over points, without the GIL.
    """
    v, f = _coordinates(vertices, "vertices"), _triangles(faces)
    p = _coordinates(points, "points")
    out = np.empty(p.shape[0], dtype=np.float64)
    _core.winding_numbers(v, f, p, out)
    return out


class RayHits(NamedTuple):
    """The first and last triangle each ray crosses (-1: none) and the ray
    parameters there (inf and -inf: none)."""

    first_face: np.ndarray
    first_t: np.ndarray
    last_face: np.ndarray
    last_t: np.ndarray


def ray_hits(vertices, faces, origins, directions, t_max: float = np.inf) -> RayHits:
    """Where rays origins + t directions (k, 3 each), 0 < t <= t_max, cross
    a triangle mesh (vertices (v, 3), faces (m, 3)): the first and the last
    crossing of each. Open and non-manifold meshes are fine; degenerate
    triangles are never crossed. Computed in parallel over rays, without
    the GIL."""
    v, f = _coordinates(vertices, "vertices"), _triangles(faces)
    o = _coordinates(origins, "origins")
    d = _coordinates(directions, "directions", len(o))
    hits = RayHits(np.empty(len(o), np.int32), np.empty(len(o)), np.empty(len(o), np.int32),
                   np.empty(len(o)))
    _core.ray_hits(v, f, o, d, float(t_max), *hits)
    return hits


def connected_components(vertex_count: int, edges) -> np.ndarray:
    """Component labels (vertex_count,) int32 of the graph with `edges`
    (e, 2), numbered 0, 1, ... in the order of each component's lowest
    vertex (an isolated vertex is a component of its own)."""
    e = as_int32(edges, "edges")
    if e.size == 0:
        e = e.reshape(0, 2)
    check_shape(e, "edges", (None, 2))
    labels = np.empty(int(vertex_count), dtype=np.int32)
    _core.connected_components(int(vertex_count), e, labels)
    return labels


def boundary_edges(faces) -> np.ndarray:
    """The directed edges (b, 2) int32 of a consistently oriented triangle
    patch (faces (m, 3) int) that no face runs the other way: its boundary,
    in the faces' orientation; every face's first side, then its second,
    then its third (a side from a vertex to itself is none). In C."""
    f = _triangles(faces)
    if len(f) == 0:
        return np.zeros((0, 2), dtype=np.int32)
    out = np.empty((3 * len(f), 2), dtype=np.int32)
    count = _core.boundary_edges(f, max(int(f.max()) + 1, 1), out)
    return out[:count]


def nearest_on_loops(points, loops) -> tuple[np.ndarray, np.ndarray]:
    """For points (k, 3): the closed polyline of `loops` (a list of (m, 3)
    point arrays, each closed back to its first point) whose nearest point
    is nearest (the first of equally near ones), (k,) int32, and where along
    it that point lies, as a fraction of its length from its first point
    (k,). In C, without the GIL."""
    p = _coordinates(points, "points")
    if not loops:
        raise ArgumentError("loops: needs at least one polyline")
    joined = np.concatenate([_coordinates(loop, "loops") for loop in loops])
    ends = as_int32(np.cumsum([len(loop) for loop in loops]), "loops")
    which, fraction = np.empty(len(p), dtype=np.int32), np.empty(len(p))
    _core.nearest_on_loops(p, joined, ends, which, fraction)
    return which, fraction


class VertexGraph:
    """A mesh's `vertex_count` vertices and the edges (e, 2) between them,
    in C, built once for questions about parts of the mesh grown ring by
    ring, each costing what the part holds, not the mesh."""

    def __init__(self, vertex_count: int, edges):
        e = as_int32(edges, "edges")
        if e.size == 0:
            e = e.reshape(0, 2)
        check_shape(e, "edges", (None, 2))
        self.vertex_count = int(vertex_count)
        self._capsule = _core.vertex_graph(self.vertex_count, e)

    def _mask(self, value, name: str) -> np.ndarray:
        mask = np.ascontiguousarray(value, dtype=bool)
        check_shape(mask, name, (self.vertex_count,))
        return mask

    def enclosed_parts(self, inside, held, limit: float) -> np.ndarray:
        """Which vertices (n,) bool outside `inside` (n,) bool belong to a
        part the inside encloses: a connected part of the outside vertices
        next to it, grown ring by ring (4 rings, then twice as many each
        time, until every part still growing has `limit` vertices or more),
        that has stopped growing, has fewer than `limit` vertices, is not
        the largest part (the one with the lowest vertex of equally large
        ones) and holds no `held` (n,) bool vertex. A part not next to the
        inside is none. In C, without the GIL."""
        if not np.isfinite(limit):
            raise ArgumentError(f"limit: must be finite, got {limit}")
        enclosed = np.empty(self.vertex_count, dtype=bool)
        _core.enclosed_parts(self._capsule, self._mask(inside, "inside"),
                             self._mask(held, "held"), float(limit), enclosed)
        return enclosed

    def grown(self, local_of, ids, reached, rings: int) -> np.ndarray:
        """`reached` (k,) bool of the part `ids` (k,) of the graph's
        vertices (each vertex's place in it `local_of` (n,), -1 outside),
        with every vertex of the part within `rings` edges of one reached
        through the part's own vertices marked too: ring by ring from the
        vertices reached last, in C, at a cost that follows the rings."""
        local = as_int32(local_of, "local_of")
        check_shape(local, "local_of", (self.vertex_count,))
        part = as_int32(ids, "ids")
        check_shape(part, "ids", (None,))
        out = np.array(reached, dtype=bool, order="C")
        check_shape(out, "reached", (len(part),))
        _core.vertex_graph_grow(self._capsule, local, part, int(rings), out)
        return out


def _edge_frames(positions, edges) -> tuple[np.ndarray, np.ndarray]:
    """positions as float64 (n, F, 3) and edges as int32 (e, 2), checked."""
    p = as_float64(positions, "positions")
    check_shape(p, "positions", (None, None, 3))
    e = as_int32(edges, "edges")
    check_shape(e, "edges", (None, 2))
    return p, e


def edge_lengths(positions, edges) -> np.ndarray:
    """Each of `edges` (e, 2)'s length in each frame of `positions` (n, F,
    3: each vertex's frames side by side), (e, F): numpy's norm of the
    differences, without their (F, e, 3) arrays."""
    p, e = _edge_frames(positions, edges)
    lengths = np.empty((len(e), p.shape[1]))
    _core.edge_lengths(p, e, lengths)
    return lengths


def edge_length_totals(positions, edges) -> np.ndarray:
    """Each frame's sum of the lengths of `edges` (e, 2) in `positions`
    (n, F, 3: each vertex's frames side by side), (F,)."""
    p, e = _edge_frames(positions, edges)
    totals = np.empty(p.shape[1])
    _core.edge_length_totals(p, e, totals)
    return totals


def svd3(matrices) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(u, s, vt) with matrices[k] = u[k] diag(s[k]) vt[k], for 3 x 3
    `matrices` (..., 3, 3), as np.linalg.svd gives them (s descending and
    >= 0, u and vt orthogonal), in C, in parallel and without the GIL:
    numpy's costs some 3 us a matrix, most of it per-matrix overhead."""
    a = as_float64(matrices, "matrices")
    if a.ndim < 2 or a.shape[-2:] != (3, 3):
        raise ArgumentError(f"matrices: expected shape (..., 3, 3), got {a.shape}")
    flat = np.ascontiguousarray(a.reshape(-1, 3, 3))
    u, s, vt = np.empty_like(flat), np.empty((len(flat), 3)), np.empty_like(flat)
    _core.svd3(flat, u, s, vt)
    return u.reshape(a.shape), s.reshape(a.shape[:-1]), vt.reshape(a.shape)


def edges_beyond(positions, edges, rest_squares, low, high) -> tuple[np.ndarray, np.ndarray]:
    """(edge, frame) int32 arrays of the pairs whose squared length in
    `positions` (n, F, 3: each vertex's frames side by side) leaves
    [low[f], high[f]] ((F,) each) times the edge's `rest_squares` (e,), or
    is NaN; `edges` (e, 2) vertex indices. In edge order, frames ascending
    within an edge."""
    p, e = _edge_frames(positions, edges)
    squares = as_float64(rest_squares, "rest_squares")
    check_shape(squares, "rest_squares", (len(e),))
    bounds = []
    for value, name in ((low, "low"), (high, "high")):
        bound = as_float64(value, name)
        check_shape(bound, name, (p.shape[1],))
        bounds.append(bound)
    room = 1024
    while True:
        found_edges, found_frames = np.empty(room, np.int32), np.empty(room, np.int32)
        found = _core.edges_beyond(p, e, squares, *bounds, found_edges, found_frames)
        if found <= room:
            return found_edges[:found], found_frames[:found]
        room = found


def untangle_plane(uv, faces, movable, min_area: float, smoothing: float,
                   sweeps: int = 30) -> tuple[np.ndarray, int]:
    """(new uv (n, 2), triangles still folded): the plane mesh uv (n, 2),
    faces (m, 3) counter-clockwise, with its `movable` (n,) bool vertices
    moved one at a time, at most `sweeps` times, until every triangle has a
    doubled signed area of `min_area` (>= 0), no vertex can gain or several
    sweeps in a row remove no fold; each minimises a convex penalty of its
    triangles' areas, smooth over `smoothing` (> 0, an area). The uv with
    the fewest folded triangles seen is given back (never more folded than
    it came). In C, without the GIL."""
    out = as_float64(uv, "uv").copy()
    check_shape(out, "uv", (None, 2))
    f = _triangles(faces)
    m = np.asarray(movable)
    check_shape(m, "movable", (len(out),))
    if not (np.isfinite(min_area) and min_area >= 0):
        raise ArgumentError(f"min_area: must be finite and not negative, got {min_area}")
    if not (np.isfinite(smoothing) and smoothing > 0):
        raise ArgumentError(f"smoothing: must be finite and above zero, got {smoothing}")
    folded = _core.untangle_plane(out, f, m.astype(np.int32), float(min_area), float(smoothing),
                                  int(sweeps))
    return out, folded


def plane_doubled_areas(uv, faces) -> np.ndarray:
    """Each triangle's doubled signed area (m,) of the plane mesh uv (n, 2),
    faces (m, 3), counter-clockwise positive. In C."""
    points = as_float64(uv, "uv")
    check_shape(points, "uv", (None, 2))
    f = _triangles(faces)
    areas = np.empty(len(f))
    _core.plane_doubled_areas(points, f, areas)
    return areas


class ClosestPoints(NamedTuple):
    """The closest surface point of each query, its triangle and distance."""

    points: np.ndarray
    face: np.ndarray
    distance: np.ndarray


class TriangleTree:
    """A bounding-volume hierarchy over a triangle mesh (vertices (v, 3),
    faces (m, 3); open and non-manifold meshes are fine), in C: build it
    once, then ask for closest points as often as needed, and refit it with
    :meth:`move` when the same mesh moves (rounds of a fit). Threads may
    share a tree: a move waits for the queries running, and queries wait
    for a move, so every answer is of one pose."""

    def __init__(self, vertices, faces):
        v, f = _coordinates(vertices, "vertices"), _triangles(faces)
        self._capsule = _core.triangle_tree(v, f)
        self.vertex_count = len(v)
        self._lock = threading.Lock()

    def move(self, vertices) -> None:
        """New positions (v, 3) of the same vertices."""
        moved = _coordinates(vertices, "vertices", self.vertex_count)
        with self._lock:
            _core.triangle_tree_move(self._capsule, moved)

    def move_some(self, ids, positions) -> None:
        """New positions (k, 3) of the vertices `ids` (k,) only, the others
        kept: in time that grows with k, not with the mesh (a search that
        tries many small changes of one large mesh); the boxes are those
        :meth:`move` would give."""
        i = as_int32(ids, "ids")
        check_shape(i, "ids", (None,))
        p = _coordinates(positions, "positions", len(i))
        with self._lock:
            _core.triangle_tree_move_some(self._capsule, i, p)

    def closest_points(self, queries, hints=None) -> ClosestPoints:
        """The closest surface point of each query (k, 3), in parallel,
        without the GIL. hints: None or (k,) triangles near the queries (the
        faces of an earlier answer, say), which only make the search faster:
        of equally near triangles the lowest-numbered is the answer either
        way, and a query lying on its hinted triangle (to 1e-12 of its size)
        and inside it is answered there without a search (the same answer,
        but for a surface that passes that near itself)."""
        q = _coordinates(queries, "queries")
        h = None if hints is None else as_int32(hints, "hints")
        if h is not None:
            check_shape(h, "hints", (len(q),))
        out = ClosestPoints(np.empty((len(q), 3)), np.empty(len(q), np.int32), np.empty(len(q)))
        with self._lock:
            _core.triangle_tree_closest(self._capsule, q, h, *out)
        return out

    def faces_against(self, mesh: tuple, vertices, faces, corner_faces=None) -> np.ndarray:
        """Which triangles `faces` (k, 3) of `vertices` (p, 3) point against
        the tree's mesh's pseudo-normal at its point nearest their centres
        (k,) bool, in one C pass: the centres, their closest points, the
        normals there and the signs. mesh: the tree's mesh as the C kernel
        takes it, (vertices, faces, face normals, sides, edge_start,
        edge_faces, vertex_start, vertex_faces) (FeatureNormals.arrays).
        corner_faces: None or (k, 3), the tree's faces each triangle's
        corners lie on (the faces of their closest points; -1 where not
        known): a triangle with all three on one face, its centre on that
        face (to 1e-12 of its size) and inside it, takes that face's normal
        without a search (the answer the search gives, but for a surface
        that passes within that of itself); the others' first corner's face
        hints their search, as for closest_points."""
        v = _coordinates(vertices, "vertices")
        f = _triangles(faces)
        h = None if corner_faces is None else as_int32(corner_faces, "corner_faces")
        if h is not None:
            check_shape(h, "corner_faces", (len(f), 3))
        against = np.empty(len(f), np.int32)
        with self._lock:
            _core.faces_against(self._capsule, *mesh, v, f, h, against)
        return against.astype(bool)


def closest_points(vertices, faces, queries) -> ClosestPoints:
    """The closest points of a triangle mesh to queries (k, 3): a
    :class:`TriangleTree` built for one set of queries."""
    return TriangleTree(vertices, faces).closest_points(queries)
