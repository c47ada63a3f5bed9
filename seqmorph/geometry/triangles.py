"""Small per-triangle and per-vertex measures of triangle meshes (numpy
in, numpy out): edges, boundary edges, each vertex's triangles, areas, normals,
barycentric coordinates, sums by vertex."""
from __future__ import annotations

import numpy as np

from .. import _core
from .._arrays import as_float64, as_int32, check_shape, side_by_side
from ..errors import ArgumentError
from .kernels import boundary_edges, connected_components, edge_lengths

__all__ = ["edges", "face_edges", "boundary_edges", "edge_stretch", "faces_around", "faces_of",
           "ranges", "spans", "distinct", "numbering", "all_of", "any_of", "areas",
           "used_vertices", "surface_pieces", "surface_diagonal", "outward", "face_normals",
           "vertex_normals", "scatter_add", "barycentric"]

SORT_BELOW = 32      # ids fewer than 1/SORT_BELOW of their range are sorted, not marked
OUTWARD_SHARE = 0.1  # of the faces' volumes summed unsigned: a winding less clear is left


def edges(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """The mesh's edges (e, 2) int64, each once, lower vertex first, in the
    order of their lower vertex, then their higher."""
    return face_edges(faces, vertex_count)[0]


def face_edges(faces: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """(edges, sides): the mesh's edges (e, 2) as edges() gives them, and
    each face's sides ab, bc, ca as indices into them (m, 3), int64. In C
    (a counting sort by lower vertex; np.unique of the sides' keys took
    52 ms of 270k triangles)."""
    f = as_int32(faces, "faces").reshape(-1, 3)
    pairs = np.empty((3 * len(f), 2), dtype=np.int32)
    sides = np.empty((len(f), 3), dtype=np.int32)
    count = _core.face_edges(f, int(vertex_count), pairs, sides)
    return pairs[:count].astype(np.int64), sides.astype(np.int64)


def edge_stretch(rest: np.ndarray, faces: np.ndarray, frames: np.ndarray,
                 factor: float = 2.0) -> tuple[float, float]:
    """(share, worst): the share of the mesh's edges, over all frames
    (F, n, 3), longer than `factor` times or shorter than 1 / `factor` of
    their length in the rest mesh (n, 3), or in each frame's own rest shape
    (F, n, 3), and the largest stretch of an edge (or shrink, as its
    inverse): the measure of exploding and collapsing vertices. Edges of
    zero rest length are left out, and `worst` judges only edges at least a
    quarter of the median length (a sliver's tiny edge may double or halve
    without anything going wrong)."""
    rest, frames = np.asarray(rest, dtype=np.float64), np.asarray(frames, dtype=np.float64)
    n = rest.shape[-2]
    e = edges(np.asarray(faces), n)
    # each edge's lengths (e, F), in C: the differences gathered in numpy, (F, e, 3)
    # each, took 12 of a Strategy I command's 570 ms for each of its two prints
    moved = edge_lengths(side_by_side(frames.reshape(-1, n, 3)).reshape(n, -1, 3), e)
    rest_length = edge_lengths((side_by_side(rest) if rest.ndim == 3 else rest).reshape(n, -1, 3),
                               e)
    length = np.broadcast_to(rest_length, moved.shape)
    kept = length > 0
    if not kept.any():
        return 0.0, 1.0
    ratio = moved[kept] / length[kept]
    # one rest mesh: the median of its lengths is that of them repeated per frame
    median = np.median(rest_length[rest_length > 0] if rest.ndim == 2 else length[kept])
    long = ratio[length[kept] >= 0.25 * median]
    worst = max(float(long.max()), 1.0 / max(float(long.min()), 1e-300))
    return float(((ratio > factor) | (ratio < 1.0 / factor)).mean()), worst


def faces_around(faces: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """Each vertex's triangles (or edges, for faces (m, 2)): (start
    (vertex_count + 1,), face ids (m * width,)), int32, vertex v's being
    face_ids[start[v]:start[v + 1]], ascending; a corner not below
    vertex_count raises MeshError. In C (a counting sort; numpy's
    stable argsort of the corners took 29 ms of 270k triangles)."""
    f = as_int32(faces, "faces")
    if f.ndim != 2:
        raise ArgumentError(f"faces: expected (m, width), got shape {f.shape}")
    start = np.empty(int(vertex_count) + 1, dtype=np.int32)
    face_ids = np.empty(f.size, dtype=np.int32)
    _core.faces_around(f, int(vertex_count), start, face_ids)
    return start, face_ids


def faces_of(layout: tuple[np.ndarray, np.ndarray], vertices: np.ndarray,
             face_count: int) -> np.ndarray:
    """The faces around `vertices` (k,), each once, ascending (int32): in
    `layout`, faces_around's (start, face ids) of face_count faces. In C
    (numpy's gather of their spans, mask and flatnonzero took 0.3 ms a call
    at 135k vertices, some 650 calls an xparam). A vertex or an id out of
    range raises MeshError."""
    start, face_ids = (np.ascontiguousarray(a, dtype=np.int32) for a in layout)
    out = np.empty(int(face_count), dtype=np.int32)
    count = _core.faces_of(start, face_ids, int(face_count), as_int32(vertices, "vertices"), out)
    return out[:count].copy()


def ranges(starts: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """The indices starts[i] .. starts[i] + counts[i] - 1 of every i, in
    order: the entries of some items of a layout like faces_around's."""
    total = int(counts.sum())
    offsets = np.repeat(np.cumsum(counts) - counts, counts)
    return np.repeat(starts, counts) + np.arange(total) - offsets


def spans(starts: np.ndarray, which: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The entries of the items `which` of a layout like faces_around's
    (item i's being starts[i] .. starts[i + 1] - 1), each with the position
    in `which` of its item: (owner, entry)."""
    counts = starts[which + 1] - starts[which]
    return np.repeat(np.arange(len(which)), counts), ranges(starts[which], counts)


def distinct(values: np.ndarray, count: int) -> np.ndarray:
    """np.unique of values in [0, count): by marking them in a mask where
    they are many (a piece's repeated ids cost more to sort than one pass
    over the mask), by sorting where they are few beside count (the faces
    round a thin strand's few moved vertices, of a fine mesh)."""
    if len(values) * SORT_BELOW < count:
        return np.unique(values)
    mark = np.zeros(count, dtype=bool)
    mark[values] = True
    return np.flatnonzero(mark)


def numbering(ids: np.ndarray, count: int) -> np.ndarray:
    """Where each of `ids` (ascending, in [0, count)) stands among them, as
    an int32 array to index by id, -1 for the others (as the C kernels take
    a part's numbering: VertexGraph.grown): a lookup, faster than a search
    for the many corners of a piece."""
    local = np.full(count, -1, dtype=np.int32)
    local[ids] = np.arange(len(ids))
    return local


def all_of(mask: np.ndarray, items: np.ndarray) -> np.ndarray:
    """mask[items].all(axis=1) for items (k, w) of vertex ids (faces,
    edges), taken column by column: numpy's reduction along a short axis is
    some 7x slower."""
    out = mask[items[:, 0]]
    for column in range(1, items.shape[1]):
        out &= mask[items[:, column]]
    return out


def any_of(mask: np.ndarray, items: np.ndarray) -> np.ndarray:
    """mask[items].any(axis=1), column by column (see all_of)."""
    out = mask[items[:, 0]]
    for column in range(1, items.shape[1]):
        out |= mask[items[:, column]]
    return out


def extents(points: np.ndarray) -> np.ndarray:
    """np.ptp(points, axis=-2) for points (..., n, 3): each axis's max -
    min over the n points, taken column by column of the flattened points
    (numpy's reduction over the points' axis, 3 values wide, took 14.5 ms
    for 48 frames of 6k vertices; this 0.74 ms)."""
    flat = points.reshape(points.shape[:-2] + (-1,))
    return np.stack([flat[..., axis::3].max(axis=-1) - flat[..., axis::3].min(axis=-1)
                     for axis in range(3)], axis=-1)


def used_vertices(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """Which vertices (vertex_count,) bool some face uses: the others are
    stray points (helpers, leftovers), on no surface."""
    used = np.zeros(vertex_count, dtype=bool)
    used[np.asarray(faces).ravel()] = True
    return used


def surface_pieces(faces: np.ndarray, vertex_count: int) -> np.ndarray:
    """Each vertex's piece of the mesh (vertex_count,) int32, the pieces
    being what the faces' edges join (a stray vertex is a piece alone),
    numbered in the order of their lowest vertex."""
    f = np.asarray(faces)
    return connected_components(vertex_count, np.concatenate([f[:, :2], f[:, 1:]]))


def surface_diagonal(vertices: np.ndarray, faces: np.ndarray) -> float:
    """The bounding-box diagonal of the vertices the faces use: a stray
    vertex in no face (a helper point far off) does not widen it."""
    used = vertices[used_vertices(faces, len(vertices))]
    return float(np.linalg.norm(np.ptp(used, axis=0))) if len(used) else 0.0


def _wound_alike(faces: np.ndarray, vertex_count: int) -> tuple[np.ndarray, np.ndarray]:
    """(which faces (m,) bool to reverse so that every two faces sharing an
    edge (an edge of exactly two) cross it in opposite directions, each
    piece keeping its lowest face's winding; each face's piece (m,)). A
    piece that cannot be wound alike (a Moebius strip) is left as it is.
    Faces are nodes twice, as wound (f) and reversed (m + f): two faces
    crossing their edge the same way join f to m + g, else f to g; a face
    whose two nodes fall apart is reversed when its reversed node lies with
    its piece's lowest face as wound."""
    m = len(faces)
    edge_list, sides = face_edges(faces, vertex_count)
    ascending = (faces < np.roll(faces, -1, axis=1)).ravel()  # the side runs low to high
    # each edge's sides (3 * face + corner), ascending: its two where it has two
    start, order = faces_around(sides.reshape(-1, 1), len(edge_list))
    twice = start[:-1][np.diff(start) == 2]
    a, b = order[twice], order[twice + 1]
    same = ascending[a] == ascending[b]
    fa, fb = a // 3, b // 3
    label = connected_components(2 * m, np.concatenate([
        np.column_stack([fa, np.where(same, fb + m, fb)]),
        np.column_stack([fa + m, np.where(same, fb, fb + m)])]))
    return label[:m] > label[m:], np.minimum(label[:m], label[m:])


def outward(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """`faces` wound so that the mesh's normals point out: first alike
    across every edge of two faces (some faces reversed in an export),
    then each piece reversed where the volume it encloses about the
    centroid is clearly negative (inside out, as a mirrored object is);
    a piece whose volume is about zero (a flat or open sheet) is left as
    wound alike. `faces` itself when nothing is reversed."""
    if len(faces) == 0:
        return faces
    reverse, piece = _wound_alike(faces, len(vertices))
    wound = np.where(reverse[:, None], faces[:, ::-1], faces)
    corners = vertices[wound] - vertices[used_vertices(faces, len(vertices))].mean(axis=0)
    volumes = np.einsum("ij,ij->i", corners[:, 0], np.cross(corners[:, 1], corners[:, 2]))
    signed = np.bincount(piece, volumes)
    unsigned = np.bincount(piece, np.abs(volumes))
    inside_out = signed < -OUTWARD_SHARE * unsigned
    reverse ^= inside_out[piece]
    return np.where(reverse[:, None], faces[:, ::-1], faces) if reverse.any() else faces


def areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's area (m,)."""
    tri = vertices[faces]
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def shape_quality(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's shape (m,): 4 sqrt(3) area over the sum of its
    squared edges, 1 for an equilateral triangle, 0 for a degenerate one."""
    p = np.asarray(vertices, dtype=np.float64)[np.asarray(faces)]
    squares = (np.linalg.norm(p[:, [1, 2, 0]] - p, axis=-1) ** 2).sum(axis=1)
    return 4 * np.sqrt(3) * areas(vertices, faces) / np.maximum(squares, 1e-300)


def _normals(vertices: np.ndarray, faces: np.ndarray, of_faces: bool) -> np.ndarray:
    """The mesh's unit face normals (m, 3) or vertex normals (n, 3), in C
    (csrc/normals.c: numpy's arithmetic in its order, in a tenth of the
    time)."""
    v = as_float64(vertices, "vertices")
    check_shape(v, "vertices", (None, 3))
    f = as_int32(faces, "faces").reshape(-1, 3)
    out = np.empty((len(f) if of_faces else len(v), 3))
    _core.surface_normals(v, f, out if of_faces else None, None if of_faces else out)
    return out


def face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each triangle's unit normal (m, 3), by the right-hand rule (0 for a
    degenerate one)."""
    return _normals(vertices, faces, of_faces=True)


def vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Each vertex's unit normal (n, 3), the area-weighted mean of its
    triangles' normals (0 for a vertex in no triangle)."""
    return _normals(vertices, faces, of_faces=False)


def scatter_add(rows: np.ndarray, values: np.ndarray, row_count: int) -> np.ndarray:
    """Sums of the 3-vectors `values` (k, 3) by row: (row_count, 3) (what
    np.add.at does, several times faster)."""
    return np.stack([np.bincount(rows, values[:, axis], minlength=row_count)
                     for axis in range(3)], axis=1)


def barycentric(points, vertices, corners) -> np.ndarray:
    """Barycentric coordinates (k, 3) of points (k, d) in the planes of
    their triangles, whose corners `corners` (k, 3) index `vertices`
    (n, d), d = 2 or 3; finite, if meaningless, for a degenerate triangle.
    In C (in numpy, some 25 calls over small arrays: a tenth of the
    unfolding's time outside its kernels)."""
    p, v = as_float64(points, "points"), as_float64(vertices, "vertices")
    c = as_int32(corners, "corners")
    check_shape(p, "points", (None, None))
    if p.shape[1] not in (2, 3):
        raise ArgumentError(f"points: must be 2-D or 3-D, got {p.shape[1]} coordinates")
    check_shape(v, "vertices", (None, p.shape[1]))
    check_shape(c, "corners", (len(p), 3))
    weights = np.empty((len(p), 3))
    _core.barycentric(p, v, c, weights)
    return weights
