"""Folds of the compatible mesh undone piece by piece in the target's
parameter disks (the paper's S1 tool, Sec. 3.3, used here as a repair).

Fitting leaves triangles folded over where two shapes differ most (a cat's
chin on a lion's mane, toes on paws). Each piece of the target, its
smaller boundary loops closed by fans, is laid in the unit disk by mean
value parameterization: a plane where a fold is a triangle of negative
area. The pieces are the regions (end caps, tubes between two cross-
sections, branch regions), smallest first, then bands across each seam
between two regions, 2, 4 and 6 rings either side, where the triangles
that cross a cross-section are whole (about half the flips left after the
regions crossed one). Every piece is gone over up to PASSES times while
that removes folds, a piece skipped when nothing in it moved since it was
tried in vain.

The compatible vertices that landed in a piece are carried into its disk
through their target triangles; the corners of folded triangles and three
rings around them are placed afresh in one solve, the rest held; folds
still left are opened vertex by vertex (kernels.untangle_plane); then the
vertices are carried back onto the target. Two things stop a placing from
undoing every fold (Tutte's guarantee needs a disk with its boundary held
on a convex polygon), and each is met:

- A fold that dips out of the piece and back leaves a hole in the lifted
  mesh, its rim held where the fold put it. Such an enclosed part (one that
  holds no marker and is not the rest of the body) is lifted too, its
  vertices placed from the start. A part of the mesh of its own (an eye's
  shell) is not such a dip; landed in the piece, it keeps its place, as
  nothing around it would place it (lifted, it had left every placing
  without an answer: elephant -> sphinx with an eye in the elephant's head
  flipped 2.16 % of the body's triangles, against 1.26 % without; now 1.23).
- The lifted mesh's rim, the vertices whose triangles leave the piece, is
  held where it landed, and near a seam it zigzags across the target's
  cross-section (measured: 20 of 109 steps backwards round a lion's neck).
  When folds are left, the rim is laid on the piece's loop in its own
  order (by the source's arc length, turned to fit where it landed) and
  the placing tried again, in the first pass only (RIM_PASSES).

Placings tried: the mean of the neighbours (Tutte's embedding), the mean
value combination weighted by the source's own shape (which keeps folded
detail of the source, such as a lion's mane strands, from being crushed),
and the mean of the neighbours inside the ordered rim. The one that
removes the most folds is kept, and only when no more of the piece's
target vertices are left uncovered. The rig's markers are held. Measured
(bench/bench_xparam.py), flipped triangles went 5.4 -> 0.46 % for
cat -> lion, 7.3 -> 0.66 % for horse -> lion and 9.7 -> 0.78 % for
lion -> cat, in 0.56-0.79 s on 2 cores.
"""
from __future__ import annotations

import dataclasses
import functools
import threading

import numpy as np

from ..cage.segmentation import segment
from ..errors import MeshError
from ..geometry.kernels import (ClosestPoints, TriangleTree, VertexGraph, connected_components,
                                nearest_on_loops, plane_doubled_areas, untangle_plane)
from ..geometry.pseudo_normals import FeatureNormals
from ..geometry.triangles import (all_of, any_of, barycentric, boundary_edges, faces_around,
                                  faces_of, numbering, used_vertices)
from ..geometry.triangles import edges as unique_edges
from .parameterization import (boundary_loops, disk_parameterization, mean_value_weights,
                               place_by_weights)

__all__ = ["unfold", "flipped_against", "TargetPieces"]

RINGS = 3            # placed afresh around the folds (as good as growing 2 x 2, one solve less)
# ... for a compatible mesh with up to FINE_SOURCE edges per target edge;
# a finer one places proportionally more rings, so the placed neighbourhood
# spans as much of the target (folds are the target's features' size).
# Measured (horse split 1-to-4 onto the lion, flipped triangles): 34k
# vertices 0.38 % with 3 rings, 0.24 % with 5; 135k 1.08 % and 0.34 % with
# 10, in the same time; at 5-8k, 4 or 5 rings flipped more than 3.
FINE_SOURCE = 1.5
SEAM_BANDS = (2, 4, 6)  # rings on either side of a seam, in its bands
# Times over every piece, while folds are removed, the ordered rim tried in
# the first RIM_PASSES of them. Over the ensemble of 21 pairs (7 pairs of
# real and synthetic characters, as given, turned 90 degrees, renumbered)
# the ordered rim won 46 of 513 placings tried in the first pass and 1 of
# 358 in the second, which is a second pass's dearest placing; 2 passes with
# it in both flipped 0.4388 % of the triangles on average (largest 1.2518),
# 3 with it in the first only 0.4331 % (1.2458), no pair worse and 6 better,
# in 1 % less time (cat -> lion 0.49 -> 0.46 s, the same triangles); the
# horse split to 135k vertices onto the lion 0.34 -> 0.20 %, its unfolding
# 4.75 -> 4.91 s (2 passes with the rim in the first only: 0.37 %, 4.0 s).
PASSES = 3
RIM_PASSES = 1
ISLAND_FRACTION = 0.1  # an enclosed part is smaller than this fraction of the lifted mesh
RIM_AGREEMENT = 0.8  # of a rim's vertices nearest one loop of the piece, to be laid on it
# Opening what folds the placings leave, as parts of the lifted triangles'
# median area: each reaches MIN_AREA, under a penalty smooth over SMOOTHING.
# Measured from 0.02 to 0.3 each, flipped triangles moved within half a point.
MIN_AREA = 0.1
SMOOTHING = 0.1


@dataclasses.dataclass
class _Disk:
    """A piece of the target laid in the unit disk, once for all passes:
    its target faces (p,) and their corners (q,); its faces (p, 3) and
    boundary loops over those corners; plane positions (q', 2), 3-D vertices
    (q', 3) and faces of the piece with its holes closed (the fan centres
    after the corners); a tree over the disk in the plane z = 0, to find
    where a uv lies; and its target vertices, which it must keep covered."""

    face_ids: np.ndarray
    corners: np.ndarray
    faces: np.ndarray
    loops: list[np.ndarray]
    uv: np.ndarray
    vertices: np.ndarray
    closed_faces: np.ndarray
    tree: TriangleTree
    points: np.ndarray


def _lay_in_disk(target_vertices: np.ndarray, target_faces: np.ndarray,
                 in_piece: np.ndarray) -> _Disk | None:
    """None when the piece cannot be laid in a disk (a handle, a torn
    boundary): it is left as fitted."""
    face_ids = np.flatnonzero(in_piece)
    if len(face_ids) == 0:
        return None
    face_ids = face_ids[_disk_like(target_faces[face_ids])]
    corners, local = np.unique(target_faces[face_ids], return_inverse=True)
    local = local.reshape(-1, 3).astype(np.int32)
    try:
        loops = boundary_loops(local)
        uv, closed_vertices, closed_faces = disk_parameterization(target_vertices[corners], local,
                                                                  loops)
    except MeshError:
        return None
    plane = TriangleTree(np.column_stack([uv, np.zeros(len(uv))]), closed_faces)
    return _Disk(face_ids, corners, local, loops, uv, closed_vertices,
                 closed_faces, plane, target_vertices[np.unique(target_faces[in_piece])])


@dataclasses.dataclass
class _Lifted:
    """The compatible vertices that landed in one piece, with those of the
    parts it encloses, carried into its disk and numbered apart, so that
    placing them costs what the piece holds, not the mesh: ids (k,) their
    numbers in the compatible mesh (ascending, so every sweep over them
    goes in the mesh's order); uv (k, 2) (0 for the enclosed ones) and the
    disk's triangle each lies on (k,) (-1 for the enclosed ones); `fixed`
    (k,) bool; `loose` (k,) bool: vertices of enclosed parts, to be placed
    first; the triangles wholly among them (m, 3) and their edges both
    ways, in their own numbers, as tails and heads (2e,) each (contiguous:
    the rim's neighbours gather through them, a third faster than through
    the columns of one (2e, 2) array); local_of (n,) int32, each compatible
    vertex's number among them, -1 for the others, and the compatible
    mesh's graph, in which the rings round the folds are grown."""

    ids: np.ndarray
    uv: np.ndarray
    disk_face: np.ndarray
    fixed: np.ndarray
    loose: np.ndarray
    faces: np.ndarray
    tails: np.ndarray
    heads: np.ndarray
    disk: _Disk
    local_of: np.ndarray
    graph: VertexGraph


def _enclosed(inside: np.ndarray, graph: VertexGraph, held: np.ndarray) -> np.ndarray:
    """Which vertices outside the piece belong to a part enclosed by it: a
    connected part of outside vertices next to it that is not the largest,
    is small beside the inside, and holds no marker (every other part of
    the body, a paw beyond a leg's tube, has a joint's marker). A part not
    next to the piece (an eye's shell) is not enclosed by it. The parts
    are grown from the piece outwards in C (VertexGraph.enclosed_parts),
    only until each is whole or as large as an enclosed part may be: the
    cost follows the piece, not the mesh (in numpy, 0.46 ms a piece)."""
    return graph.enclosed_parts(inside, held, ISLAND_FRACTION * inside.sum())


def _along(loop: np.ndarray, loop_uv: np.ndarray, fraction: np.ndarray) -> np.ndarray:
    """Plane positions at `fraction` of a closed polyline's length (in 3-D,
    `loop` (m, 3)) along its plane image `loop_uv` (m, 2)."""
    length = np.linalg.norm(np.roll(loop, -1, axis=0) - loop, axis=1)
    start = np.concatenate([[0.0], np.cumsum(length)]) / length.sum()
    f = np.mod(fraction, 1.0)
    segment_index = np.clip(np.searchsorted(start, f, side="right") - 1, 0, len(loop) - 1)
    t = (f - start[segment_index]) / np.maximum(np.diff(start)[segment_index], 1e-300)
    following = np.roll(loop_uv, -1, axis=0)
    return loop_uv[segment_index] + t[:, None] * (following - loop_uv)[segment_index]


def _ordered_rims(points: np.ndarray, faces: np.ndarray, source_vertices: np.ndarray,
                  disk: _Disk, target_vertices: np.ndarray,
                  held: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each boundary loop of the lifted mesh (faces (m, 3), vertices landed
    at `points`) that lies along one loop of the piece, laid on that loop's
    plane image in its own order: spaced by the source's arc length, turned
    to where it landed. (ids (k,), uv (k, 2)); markers are left out."""
    try:
        rims = boundary_loops(faces)
    except MeshError:
        return np.zeros(0, dtype=int), np.zeros((0, 2))
    loops = [target_vertices[disk.corners[loop]] for loop in disk.loops]
    ids, uv = [], []
    for rim in rims:
        which, landed_at = nearest_on_loops(points[rim], loops)
        loop = np.bincount(which).argmax()
        turn = np.diff(np.append(landed_at, landed_at[0]))
        if ((which == loop).mean() < RIM_AGREEMENT or
                abs(((turn + 0.5) % 1.0 - 0.5).sum() - 1.0) > 0.25):
            continue  # not along one loop, or not once round it in the faces' sense
        arc = np.linalg.norm(source_vertices[np.roll(rim, -1)] - source_vertices[rim], axis=1)
        if arc.sum() <= 0:
            continue  # the source has the whole rim at one point: no order to keep
        spaced = np.concatenate([[0.0], np.cumsum(arc)[:-1]]) / arc.sum()
        offset = np.angle(np.exp(2j * np.pi * (landed_at - spaced)).mean()) / (2 * np.pi)
        free = ~held[rim]
        ids.append(rim[free])
        uv.append(_along(loops[loop], disk.uv[disk.loops[loop]], spaced + offset)[free])
    if not ids:
        return np.zeros(0, dtype=int), np.zeros((0, 2))
    return np.concatenate(ids), np.concatenate(uv)


def _lift(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
          disk: _Disk, target_vertices: np.ndarray, faces_at: tuple[np.ndarray, np.ndarray],
          edges_at: tuple[np.ndarray, np.ndarray], graph: VertexGraph) -> _Lifted | None:
    """The compatible mesh (landed on the target; faces, edges (e, 2), each
    vertex's faces and edges: faces_around of them, and the graph of its
    edges) as it lies in `disk`, the vertices `held` (n,) bool kept where
    they are, with the triangles and edges among the lifted vertices
    gathered from theirs (a look at every triangle of a fine mesh, for
    every piece, took a tenth of the unfolding's time). A part of the
    lifted mesh with no vertex held (a separate shell, an eye, that landed
    in the piece) keeps its place: nothing around it would place it. None
    when nothing landed in the disk (only on faces the disk leaves out, at
    a pinch)."""
    in_piece = np.full(max(int(disk.face_ids.max()), int(landed.face.max())) + 1, -1)
    in_piece[disk.face_ids] = np.arange(len(disk.face_ids))
    piece_face = in_piece[landed.face]
    inside = piece_face >= 0
    if not inside.any():
        return None
    loose = _enclosed(inside, graph, held)
    member = inside | loose
    ids = np.flatnonzero(member)
    local = numbering(ids, len(member))
    near = faces_of(faces_at, ids, len(faces))
    whole = all_of(member, faces[near])
    fixed = held[ids]
    # the corners of the faces that leave the piece
    leaving = faces[near[~whole]].ravel()
    fixed[local[leaving[member[leaving]]]] = True
    kept = edges[faces_of(edges_at, ids, len(edges))]
    kept = local[kept[all_of(member, kept)]]
    part = connected_components(len(ids), kept)
    anchored = np.zeros(int(part.max(initial=-1)) + 1, dtype=bool)
    anchored[part[fixed]] = True
    fixed |= ~anchored[part]
    uv = np.zeros((len(ids), 2))
    landed_in = np.flatnonzero(inside[ids])
    corners = disk.faces[piece_face[ids[landed_in]]]
    weights = barycentric(landed.points[ids[landed_in]], target_vertices, disk.corners[corners])
    uv[landed_in] = np.einsum("ij,ijk->ik", weights, disk.uv[corners])
    return _Lifted(ids, uv, piece_face[ids], fixed, loose[ids] & ~fixed,
                   local[faces[near[whole]]], np.concatenate([kept[:, 0], kept[:, 1]]),
                   np.concatenate([kept[:, 1], kept[:, 0]]), disk, local, graph)


def _fold_rings(points: np.ndarray, edges: np.ndarray, target) -> int:
    """How many rings around the folds are placed afresh (RINGS, grown by
    how much finer than the target the compatible mesh, at `points` with
    `edges`, lies on it: see FINE_SOURCE)."""
    def median_edge(vertices, pairs):
        return float(np.median(np.linalg.norm(vertices[pairs[:, 0]] - vertices[pairs[:, 1]],
                                              axis=1)))
    finer = (median_edge(target.vertices, unique_edges(target.faces, len(target.vertices))) /
             max(median_edge(points, edges), 1e-300))
    return int(round(RINGS * max(1.0, finer / FINE_SOURCE)))


def _untangle(lifted: _Lifted, place, rings: int, rim: tuple[np.ndarray, np.ndarray] | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Vertex ids (of the compatible mesh, ascending), their new 3-D
    positions (off the target where they fell into a closed hole) and the
    target face each lies on (-1 in a hole's fan), or None when nothing
    could move. `place(uv, placed)` re-places the `placed` vertices with
    the others held, the folded triangles' corners and `rings` rings around
    them; `rim`: (ids, uv) of rim vertices to lay first (see
    _ordered_rims), their neighbours then placed."""
    uv, fixed = lifted.uv.copy(), lifted.fixed.copy()
    placed = lifted.loose.copy()
    shifted = np.zeros(len(uv), dtype=bool)
    if rim is not None:
        uv[rim[0]] = rim[1]
        shifted[rim[0]] = True
        fixed |= shifted
        placed[lifted.heads[shifted[lifted.tails]]] = True
        placed &= ~fixed
    if placed.any():
        uv = place(uv, placed)
    folded = plane_doubled_areas(uv, lifted.faces) <= 0
    if folded.any():
        placed[lifted.faces[folded].ravel()] = True
        placed = lifted.graph.grown(lifted.local_of, lifted.ids, placed, rings) & ~fixed
        uv = place(uv, placed)
    areas = plane_doubled_areas(uv, lifted.faces)
    scale = float(np.median(np.abs(areas))) if len(areas) else 0.0
    if (areas <= 0).any() and scale > 0:
        # Folds the placings left (held markers inside, a rim out of order)
        # are opened vertex by vertex, the held ones kept.
        movable = used_vertices(lifted.faces, len(uv)) & ~fixed
        opened, _ = untangle_plane(uv, lifted.faces, movable, MIN_AREA * scale,
                                   SMOOTHING * scale)
        placed |= (opened[:, 0] != uv[:, 0]) | (opened[:, 1] != uv[:, 1])
        uv = opened
    moved = np.flatnonzero(placed | shifted)
    if moved.size == 0:
        return None
    disk = lifted.disk
    # each starts the search from where it lay before (only faster)
    found = disk.tree.closest_points(np.column_stack([uv[moved], np.zeros(len(moved))]),
                                     lifted.disk_face[moved])
    corners = disk.closed_faces[found.face]
    weights = barycentric(found.points[:, :2], disk.uv, corners)
    # the disk's first faces are the piece's target faces, its fans' after them
    on_target = found.face < len(disk.face_ids)
    lies_on = np.where(on_target, disk.face_ids[np.where(on_target, found.face, 0)], -1)
    return lifted.ids[moved], np.einsum("ij,ijk->ik", weights, disk.vertices[corners]), lies_on


def _disk_like(faces: np.ndarray, rounds: int = 10) -> np.ndarray:
    """Which of a region's faces (m, 3) to parameterize: the region without
    the faces at pinch vertices (where it touches itself, so its boundary
    would pass a vertex twice), then its largest connected piece."""
    keep = np.ones(len(faces), dtype=bool)
    for _ in range(rounds):
        starts, count = np.unique(boundary_edges(faces[keep])[:, 0], return_counts=True)
        pinch = starts[count > 1]
        if pinch.size == 0:
            break
        keep &= ~np.isin(faces, pinch).any(axis=1)
    if not keep.any():
        return keep
    kept = np.flatnonzero(keep)
    piece = connected_components(int(faces.max()) + 1,
                                 np.concatenate([faces[kept][:, [0, 1]], faces[kept][:, [1, 2]]]))
    label = piece[faces[kept, 0]]
    keep[:] = False
    keep[kept[label == np.bincount(label).argmax()]] = True
    return keep


def flipped_against(vertices: np.ndarray, faces: np.ndarray, target_tree: TriangleTree,
                    target_features: FeatureNormals,
                    corner_faces: np.ndarray | None = None) -> np.ndarray:
    """Which triangles (m,) face against the target's normal at the point
    of the target nearest their centre (its pseudo-normal: the same
    whichever target triangle the query names where that point is on an
    edge or a corner), in one C pass (FeatureNormals.against). corner_faces:
    (m, 3) the target faces the corners lie on, where the vertices are on
    the target (TriangleTree.faces_against)."""
    return target_features.against(target_tree, vertices, faces, corner_faces)


class _Coverage:
    """How many target points lie farther than `reach` from the compatible
    surface, as it is (`vertices` (n, 3), which the caller updates in place
    and reports with :meth:`moved`) or with a few vertices placed anew: one
    tree over the whole compatible mesh, in which a placing tried moves only
    its vertices' boxes, and back (refitting the whole tree for each took a
    tenth of the unfolding's time at 135k vertices).

    A placing tried asks again only for the points it can change: those
    uncovered as the surface is, and those whose nearest triangle it moves.
    Any other point is covered by a triangle that stays, and nearer ones can
    only come closer (the count is the same as a query of them all)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, reach: float,
                 around: tuple[np.ndarray, np.ndarray]):
        self.vertices, self.faces, self.reach = vertices, faces, reach
        self.tree = TriangleTree(vertices, faces)
        self.around = around  # each vertex's triangles (faces_around), the caller's
        self.last_faces = {}  # id of a points array -> its last answer, to hint the next
        # id of a points array -> (nearest face, uncovered) as the surface is, until it moves
        self.as_is = {}

    def uncovered(self, points: np.ndarray, moved: np.ndarray | None = None,
                  positions: np.ndarray | None = None) -> int:
        """Of `points`, how many are uncovered, with the vertices `moved` at
        `positions` (none moved when None)."""
        if moved is None:
            found = self.tree.closest_points(points, self.last_faces.get(id(points)))
            self.last_faces[id(points)] = found.face
            self.as_is[id(points)] = found.face, found.distance > self.reach
            return int(self.as_is[id(points)][1].sum())
        face, uncovered = self.as_is.get(id(points)) or (self.last_faces.get(id(points)), None)
        asked = slice(None)
        if uncovered is not None:
            touched = np.zeros(len(self.faces), dtype=bool)
            touched[faces_of(self.around, moved, len(self.faces))] = True
            asked = np.flatnonzero(uncovered | touched[face])
        self.tree.move_some(moved, positions)
        try:
            found = self.tree.closest_points(points[asked], None if face is None else face[asked])
        finally:
            self.tree.move_some(moved, self.vertices[moved])
        return int((found.distance > self.reach).sum())

    def moved(self, ids: np.ndarray) -> None:
        """The vertices `ids` were moved in `vertices`."""
        self.tree.move_some(ids, self.vertices[ids])
        self.as_is.clear()


def _judge(out: ClosestPoints, faces: np.ndarray, around: tuple[np.ndarray, np.ndarray],
           moved: np.ndarray, positions: np.ndarray, lies_on: np.ndarray, flipped: np.ndarray,
           target_tree: TriangleTree, target_features: FeatureNormals, to_beat: int,
           covered_as_well) -> tuple | None:
    """(folds removed, moved, their new closest points, the triangles around
    them, which of those still face against the target) for re-placed
    vertices (`moved` ascending, at `positions`, on the target faces
    `lies_on`, -1 where not known), or None when they remove no more than
    `to_beat` folds or `covered_as_well(moved, their closest points)` is
    False (asked last: it costs the most). around: each compatible vertex's
    triangles (triangles.faces_around). The work grows with the vertices
    moved, not with the mesh."""
    # The face a position lies on bounds its query at once (the answer does
    # not depend on the hint; where it was before, often rings away, bounds
    # it loosely).
    back = target_tree.closest_points(positions, np.where(lies_on >= 0, lies_on,
                                                          out.face[moved]))
    near = faces_of(around, moved, len(faces))
    corners = faces[near]
    # The triangles around, judged with the moved vertices put where they
    # go for the C pass, and then back: no gathering of their corners
    # (that was half of the judge's time at 135k vertices).
    was = out.points[moved], out.face[moved]
    out.points[moved], out.face[moved] = back.points, back.face
    try:
        now = flipped_against(out.points, corners, target_tree, target_features,
                              out.face[corners])
    finally:
        out.points[moved], out.face[moved] = was
    gain = int(flipped[near].sum() - now.sum())
    if gain <= to_beat or not covered_as_well(moved, back.points):
        return None
    return gain, moved, back, near, now


def _pieces(labels: np.ndarray, faces: np.ndarray) -> list[np.ndarray]:
    """Which target faces (m,) bool make each piece to unfold, in order:
    each region, smallest first; then, for each width of SEAM_BANDS, a band
    across each seam between two regions (the faces crossing it and that
    many rings on either side), where the compatible triangles that cross
    the seam are whole."""
    corner = labels[faces]
    one = (corner == corner[:, :1]).all(axis=1)
    pieces = [one & (corner[:, 0] == label) for label in np.argsort(np.bincount(labels))]
    ends = np.sort(corner, axis=1).astype(np.int64)
    # the label pairs as one key each (np.unique over rows took 17 ms of 20k)
    width = int(labels.max(initial=0)) + 1
    keys = np.unique(np.concatenate([ends[:, 0] * width + ends[:, 1],
                                     ends[:, 1] * width + ends[:, 2]]))
    pairs = np.column_stack([keys // width, keys % width])
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]
    # Each seam's band is grown once, over the two regions' faces only, and
    # each face keeps the ring it joined at; the bands of every width are
    # then cut from that (growing each width over the whole mesh cost 4x).
    rings_of = np.full((len(pairs), len(faces)), np.iinfo(np.int16).max, dtype=np.int16)
    for k, pair in enumerate(pairs):
        of_pair = np.zeros(width, dtype=bool)
        of_pair[pair] = True
        allowed = np.flatnonzero(all_of(of_pair, corner))
        ring = np.where(one[allowed], -1, 0)
        near = np.zeros(len(labels), dtype=bool)
        for step in range(1, max(SEAM_BANDS) + 1):
            near[faces[allowed[ring >= 0]]] = True
            ring[(ring < 0) & any_of(near, faces[allowed])] = step
        rings_of[k, allowed[ring >= 0]] = ring[ring >= 0]
    pieces += [rings_of[k] <= rings for rings in SEAM_BANDS for k in range(len(pairs))]
    return pieces


class TargetPieces:
    """The target's pieces to unfold (_pieces), each laid in its disk
    (_lay_in_disk: None where it cannot be), made on a thread of their own
    from the moment the target is known: they depend on the target alone,
    and the alignment and the template fitting run meanwhile, mostly in C
    without the GIL (cat -> lion in-process 0.47-0.48 -> 0.44-0.46 s, with
    one core busy 0.52 -> 0.51 s). Every piece is laid, not only those a
    fold lands in: the same disks, each being its piece's alone. A piece
    whose laying raised raises when the unfolding asks for it, as when each
    was laid on demand."""

    def __init__(self, target):
        self._target = target
        self._pieces, self._disks, self._failure = [], [], None
        self._thread = threading.Thread(target=self._lay, name="seqmorph target pieces",
                                        daemon=True)
        self._thread.start()

    def _lay(self) -> None:
        t = self._target
        try:
            self._pieces = _pieces(segment(t.skeleton, t.vertices, t.faces).labels, t.faces)
            for in_piece in self._pieces:
                try:
                    self._disks.append(_lay_in_disk(t.vertices, t.faces, in_piece))
                except Exception as error:  # the caller's, if it asks for this piece
                    self._disks.append(error)
        except Exception as error:  # the caller's, when it asks for the pieces
            self._failure = error

    def pieces(self) -> list[np.ndarray]:
        """The pieces, in order (see _pieces), once all are laid."""
        self._thread.join()
        if self._failure is not None:
            raise self._failure
        return self._pieces

    def disk(self, index: int) -> _Disk | None:
        """Piece `index`'s disk (pieces() first)."""
        laid = self._disks[index]
        if isinstance(laid, Exception):
            raise laid
        return laid


def _best_placing(lifted: _Lifted, out: ClosestPoints, faces: np.ndarray,
                  around: tuple[np.ndarray, np.ndarray], flipped: np.ndarray, held: np.ndarray,
                  source_vertices: np.ndarray, target_vertices: np.ndarray,
                  target_tree: TriangleTree, target_features: FeatureNormals, rings: int,
                  covered_as_well, ordered_rim: bool) -> tuple | None:
    """The judged placing (see _judge) that removes the most folds, or None.
    Uniform weights (Tutte) suit most pieces; the source's own mean value
    weights keep folded detail of the source (a lion's mane strands) from
    being crushed; the rim is laid in order (uniform weights inside it) only
    when folds are left with it held where it landed, and `ordered_rim`
    (see RIM_PASSES). A piece with nothing folded in its plane and no
    enclosed part to place is not tried: the held placings would move
    nothing, and it has no fold for the rim to open (cat -> lion: 21 of 77
    attempts, none of which had removed a fold)."""
    if not lifted.loose.any() and not (plane_doubled_areas(lifted.uv, lifted.faces) <= 0).any():
        return None
    uniform = dict(rows=lifted.tails, cols=lifted.heads, weights=np.ones(len(lifted.tails)),
                   symmetric=True)
    source = source_vertices[lifted.ids]
    ways = [(lambda: uniform, lambda: None),
            (lambda: dict(zip(("rows", "cols", "weights"),
                              mean_value_weights(source, lifted.faces))), lambda: None),
            (lambda: uniform, lambda: _ordered_rims(out.points[lifted.ids], lifted.faces, source,
                                                    lifted.disk, target_vertices,
                                                    held[lifted.ids]))]
    best = None
    if not ordered_rim:
        ways = ways[:2]
    for weights, laid_rim in ways:
        if best is not None and not best[4].any():
            break  # nothing left folded there
        rim = laid_rim()
        if rim is not None and rim[0].size == 0:
            continue  # no rim runs along the piece's loops
        place = functools.partial(place_by_weights, **weights())
        try:
            result = _untangle(lifted, place, rings, rim)
        except MeshError:
            continue  # a piece of the mesh with nothing held around it: no unique placing
        if result is None:
            continue
        judged = _judge(out, faces, around, *result, flipped, target_tree, target_features,
                        0 if best is None else best[0], covered_as_well)
        if judged is not None:
            best = judged
    return best


def unfold(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
           source_vertices: np.ndarray, target, target_tree: TriangleTree,
           target_features: FeatureNormals, reach: float,
           laid: TargetPieces | None = None) -> ClosestPoints:
    """The compatible mesh (its projection onto the target, `landed`; its
    faces and edges (e, 2); the source rest mesh's vertices, which space the
    rims and weight one of the placements) with its folds undone piece by
    piece of `target` (a CagedMesh; see _pieces), PASSES times over; `held`
    (n,) bool: vertices that must not move; `reach`: how far a target
    vertex may lie from the compatible surface and still count as covered;
    target_tree and target_features: of the target's surface; laid: the
    target's TargetPieces, where the caller started them earlier."""
    out = ClosestPoints(landed.points.copy(), landed.face.copy(), landed.distance.copy())
    flipped = flipped_against(out.points, faces, target_tree, target_features, out.face[faces])
    around = faces_around(faces, len(out.points))
    coverage = _Coverage(out.points, faces, reach, around)
    edges_at = faces_around(edges, len(out.points))
    graph = VertexGraph(len(out.points), edges)
    rings = _fold_rings(out.points, edges, target)
    laid = TargetPieces(target) if laid is None else laid
    pieces = laid.pieces()
    tried_at = {}
    moved_at = np.zeros(len(out.points), dtype=int)  # the attempt that last moved each vertex
    attempt = 0
    for pass_index in range(PASSES):
        folds_before = int(flipped.sum())
        for index, in_piece in enumerate(pieces):
            # where the folded triangles' corners landed: a few faces to
            # look up, not every vertex of the mesh
            if not in_piece[out.face[faces[flipped]]].any():
                continue  # nothing folded landed here
            if index in tried_at and moved_at[in_piece[out.face]].max(initial=0) < tried_at[index]:
                continue  # tried in vain, and nothing there has moved since
            disk = laid.disk(index)
            if disk is None:
                continue
            attempt += 1
            tried_at[index] = attempt
            lifted = _lift(out, faces, edges, held, disk, target.vertices, around, edges_at,
                           graph)
            if lifted is None:
                continue
            uncovered_now = functools.cache(lambda: coverage.uncovered(disk.points))

            def covered_as_well(moved, positions):
                now = uncovered_now()  # first: the placing's count asks only what it can change
                return coverage.uncovered(disk.points, moved, positions) <= now

            best = _best_placing(lifted, out, faces, around, flipped, held, source_vertices,
                                 target.vertices, target_tree, target_features, rings,
                                 covered_as_well, pass_index < RIM_PASSES)
            if best is not None:
                _, moved, back, near, now = best
                out.points[moved], out.face[moved], out.distance[moved] = back
                coverage.moved(moved)
                flipped[near] = now
                moved_at[moved] = attempt
        if flipped.sum() == folds_before:
            break
    return out
