"""Folds of the compatible mesh undone region by region in the target's
parameter disks (the paper's S1 tool, Sec. 3.3, used here as a repair).

Fitting leaves triangles folded over where two shapes differ most (a cat's
chin on a lion's mane, toes on paws). Each region of the target (an end
cap, a tube between two cross-sections, a branch region), its smaller
boundary loops closed by fans, is laid in the unit disk by mean value
parameterization: a plane where a fold is a triangle of negative area. The
compatible vertices that landed in the region are carried into the disk
through their target triangles; the corners of folded triangles and two
rings around them are placed afresh, the rest held, the set growing while
folds remain; then they are carried back onto the target.

Two things stop a placing from undoing every fold (Tutte's guarantee needs
a disk with its boundary held on a convex polygon), and each is met here:

- A fold that dips out of the region and back leaves a hole in the lifted
  mesh, its rim held where the fold put it. Such an enclosed piece (one
  that holds no marker and is not the rest of the body) is lifted too, its
  vertices placed from the start.
- The lifted mesh's rim, the vertices whose triangles leave the region, is
  held where it landed, and near a seam it zigzags across the target's
  cross-section (measured: 20 of 109 steps backwards round a lion's neck).
  When folds are left, the rim is laid once more on the region's loop in
  its own order (by the source's arc length, turned to fit where it
  landed) and the placing tried again.

Two placements are tried each time: the mean of the neighbours (Tutte's
embedding) and the mean value combination weighted by the source's own
shape (which keeps folded detail of the source, such as a lion's mane
strands, from being crushed); the one that removes more folds is kept,
and only when no more of the region's target vertices are left uncovered.
Vertices of triangles that leave the region, and the rig's markers, are
held. Measured (bench/bench_xparam.py), flipped triangles went 5.4 -> 1.6 %
for cat -> lion, 7.3 -> 4.0 % for horse -> lion and 9.7 -> 5.2 % for
lion -> cat.
"""
from __future__ import annotations

import dataclasses
import functools

import numpy as np

from .errors import MeshError
from .kernels import ClosestPoints, TriangleTree, connected_components
from .parameterization import (boundary_edges, boundary_loops, disk_parameterization,
                               mean_value_weights, place_by_weights)
from .segmentation import segment
from .triangles import barycentric, face_normals

__all__ = ["unfold", "flipped_against"]

ROUNDS = 4           # times the set of placed vertices may grow
RINGS_PER_ROUND = 2  # by this many rings around the folds (as good as 1 x 8, 25 % faster)
ISLAND_FRACTION = 0.1  # an enclosed piece is smaller than this part of the lifted mesh
RIM_AGREEMENT = 0.8  # of a rim's vertices nearest one loop of the region, to be laid on it


def _signed_areas(uv: np.ndarray, faces: np.ndarray) -> np.ndarray:
    a, b, c = uv[faces[:, 0]], uv[faces[:, 1]], uv[faces[:, 2]]
    return (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]


@dataclasses.dataclass
class _Lifted:
    """The compatible vertices that landed in one target region, carried
    into its parameter disk: uv (n, 2) (0 outside), `fixed` (n,) bool,
    `loose` (n,) bool: vertices of enclosed pieces, to be placed first;
    `rim` (k,) vertex ids and `rim_uv` (k, 2): the rim laid in order on the
    region's loops (empty when it cannot be); the compatible triangles
    wholly inside (m, 3), their edges both ways, and the disk itself (plane
    positions, 3-D vertices and faces of the region with its holes closed,
    and a tree over it)."""

    uv: np.ndarray
    fixed: np.ndarray
    loose: np.ndarray
    rim: np.ndarray
    rim_uv: np.ndarray
    faces: np.ndarray
    both: np.ndarray
    disk: np.ndarray
    disk_vertices: np.ndarray
    disk_faces: np.ndarray
    disk_tree: TriangleTree  # the disk in the plane z = 0, to find where a uv lies


def _enclosed(inside: np.ndarray, edges: np.ndarray, held: np.ndarray) -> np.ndarray:
    """Which vertices outside the region belong to a piece enclosed by it: a
    connected piece of outside vertices that is not the largest, is small
    beside the inside, and holds no marker (every other part of the body,
    a paw beyond a leg's tube, has a joint's marker)."""
    outside = ~inside
    piece = connected_components(len(inside), edges[outside[edges].all(axis=1)])
    size = np.bincount(piece[outside], minlength=int(piece.max(initial=0)) + 1)
    if not size.any():
        return np.zeros(len(inside), dtype=bool)
    enclosed = (size > 0) & (size < ISLAND_FRACTION * inside.sum())
    enclosed[size.argmax()] = False
    enclosed[piece[held & outside]] = False
    return enclosed[piece] & outside


def _nearest_on_loops(points: np.ndarray, loops: list[np.ndarray]):
    """For points (k, 3): the loop (each an (m, 3) closed polyline) whose
    nearest point is nearest, and where along it that point lies, as a
    fraction of its length."""
    best = np.full(len(points), np.inf)
    which, fraction = np.zeros(len(points), dtype=int), np.zeros(len(points))
    rows = np.arange(len(points))
    for index, loop in enumerate(loops):
        step = np.roll(loop, -1, axis=0) - loop
        length = np.linalg.norm(step, axis=1)
        start = np.concatenate([[0.0], np.cumsum(length)[:-1]])
        t = np.clip(np.einsum("ksi,si->ks", points[:, None] - loop[None], step) /
                    np.maximum(np.einsum("si,si->s", step, step), 1e-300), 0.0, 1.0)
        distance = np.linalg.norm(points[:, None] - loop[None] - t[..., None] * step[None], axis=2)
        segment_index = distance.argmin(axis=1)
        nearer = distance[rows, segment_index] < best
        best[nearer] = distance[rows, segment_index][nearer]
        which[nearer] = index
        fraction[nearer] = ((start[segment_index] + t[rows, segment_index] * length[segment_index]) /
                            length.sum())[nearer]
    return which, fraction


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
                  region_vertices: np.ndarray, region_faces: np.ndarray, disk: np.ndarray,
                  held: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each boundary loop of the lifted mesh (faces (m, 3), vertices landed
    at `points`) that lies along one loop of the region, laid on that loop's
    plane image in its own order: spaced by the source's arc length, turned
    to where it landed. (ids (k,), uv (k, 2)); markers are left out."""
    try:
        rims = boundary_loops(faces)
    except MeshError:
        return np.zeros(0, dtype=int), np.zeros((0, 2))
    loops = boundary_loops(region_faces)
    ids, uv = [], []
    for rim in rims:
        which, landed_at = _nearest_on_loops(points[rim], [region_vertices[l] for l in loops])
        loop = np.bincount(which).argmax()
        turn = np.diff(np.append(landed_at, landed_at[0]))
        if ((which == loop).mean() < RIM_AGREEMENT or
                abs(((turn + 0.5) % 1.0 - 0.5).sum() - 1.0) > 0.25):
            continue  # not along one loop, or not once round it in the faces' sense
        arc = np.linalg.norm(source_vertices[np.roll(rim, -1)] - source_vertices[rim], axis=1)
        spaced = np.concatenate([[0.0], np.cumsum(arc)[:-1]]) / arc.sum()
        offset = np.angle(np.exp(2j * np.pi * (landed_at - spaced)).mean()) / (2 * np.pi)
        free = ~held[rim]
        ids.append(rim[free])
        uv.append(_along(region_vertices[loops[loop]], disk[loops[loop]], spaced + offset)[free])
    if not ids:
        return np.zeros(0, dtype=int), np.zeros((0, 2))
    return np.concatenate(ids), np.concatenate(uv)


def _lift(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
          target_vertices: np.ndarray, region_faces: np.ndarray, region_face_ids: np.ndarray,
          source_vertices: np.ndarray) -> _Lifted | None:
    """None when the region cannot be laid in a disk (a handle, a torn
    boundary): it is left as fitted."""
    corners, local = np.unique(region_faces, return_inverse=True)
    local = local.reshape(-1, 3).astype(np.int32)
    try:
        disk, closed_vertices, closed_faces = disk_parameterization(target_vertices[corners],
                                                                    local)
    except MeshError:
        return None
    in_region = np.full(max(int(region_face_ids.max()), int(landed.face.max())) + 1, -1)
    in_region[region_face_ids] = np.arange(len(region_face_ids))
    region_face = in_region[landed.face]
    inside = region_face >= 0
    loose = _enclosed(inside, edges, held)
    member = inside | loose
    whole = member[faces].all(axis=1)
    fixed = held | ~member
    fixed[faces[~whole].ravel()] = True
    both = np.concatenate([edges, edges[:, ::-1]])
    uv = np.zeros((len(landed.points), 2))
    ids = np.flatnonzero(inside)
    weights = barycentric(landed.points[ids], target_vertices[corners][local[region_face[ids]]])
    uv[ids] = np.einsum("ij,ijk->ik", weights, disk[local[region_face[ids]]])
    rim, rim_uv = _ordered_rims(landed.points, faces[whole], source_vertices,
                                target_vertices[corners], local, disk, held)
    plane = TriangleTree(np.column_stack([disk, np.zeros(len(disk))]), closed_faces)
    return _Lifted(uv, fixed, loose & ~fixed, rim, rim_uv, faces[whole],
                   both[member[both].all(axis=1)], disk, closed_vertices, closed_faces, plane)


def _untangle(lifted: _Lifted, place, ordered_rim: bool = False
              ) -> tuple[np.ndarray, np.ndarray] | None:
    """Vertex ids and their new 3-D positions (off the target where they fell
    into a closed hole), or None when nothing could move. `place(uv,
    placed)` re-places the `placed` vertices with the others held; with
    `ordered_rim` the rim is first laid on the region's loops, and its
    neighbours placed."""
    uv, fixed = lifted.uv.copy(), lifted.fixed.copy()
    placed = lifted.loose.copy()
    shifted = np.zeros(len(uv), dtype=bool)
    if ordered_rim:
        uv[lifted.rim] = lifted.rim_uv
        shifted[lifted.rim] = True
        fixed |= shifted
        placed[lifted.both[shifted[lifted.both[:, 0]], 1]] = True
        placed &= ~fixed
    if placed.any():
        uv = place(uv, placed)
    for _ in range(ROUNDS):
        folded = _signed_areas(uv, lifted.faces) <= 0
        if not folded.any():
            break
        placed[lifted.faces[folded].ravel()] = True
        for _ in range(RINGS_PER_ROUND):
            ring = placed.copy()
            ring[lifted.both[placed[lifted.both[:, 0]], 1]] = True
            placed = ring
        placed &= ~fixed
        if not placed.any():
            break
        uv = place(uv, placed)
    moved = np.flatnonzero(placed | shifted)
    if moved.size == 0:
        return None
    found = lifted.disk_tree.closest_points(np.column_stack([uv[moved], np.zeros(len(moved))]))
    weights = barycentric(found.points[:, :2], lifted.disk[lifted.disk_faces[found.face]])
    corners = lifted.disk_vertices[lifted.disk_faces[found.face]]
    return moved, np.einsum("ij,ijk->ik", weights, corners)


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
                    target_normals: np.ndarray) -> np.ndarray:
    """Which triangles (m,) face against the target's normal at the point
    of the target nearest their centre."""
    under = target_tree.closest_points(vertices[faces].mean(axis=1))
    return np.einsum("ij,ij->i", face_normals(vertices, faces), target_normals[under.face]) < 0


class _Coverage:
    """How many target points lie farther than `reach` from the compatible
    surface, for any placing of its vertices: one tree over the whole
    compatible mesh, refitted to each (a refit costs a tenth of a build)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, reach: float):
        self.tree, self.reach = TriangleTree(vertices, faces), reach

    def uncovered(self, vertices: np.ndarray, points: np.ndarray) -> int:
        self.tree.move(vertices)
        return int((self.tree.closest_points(points).distance > self.reach).sum())


def _judge(out: ClosestPoints, faces: np.ndarray, moved: np.ndarray, positions: np.ndarray,
           flipped: np.ndarray, target_tree: TriangleTree, target_normals: np.ndarray,
           covered_as_well) -> tuple | None:
    """(folds removed, moved, their new closest points, the triangles around
    them, which of those still face against the target) for re-placed
    vertices, or None when they remove no fold or `covered_as_well(points)`
    is False for the compatible mesh with them moved."""
    back = target_tree.closest_points(positions, out.face[moved])
    candidate = out.points.copy()
    candidate[moved] = back.points
    near = np.flatnonzero(np.isin(faces, moved).any(axis=1))
    now = flipped_against(candidate, faces[near], target_tree, target_normals)
    gain = int(flipped[near].sum() - now.sum())
    if gain <= 0 or not covered_as_well(candidate):
        return None
    return gain, moved, back, near, now


def unfold(landed: ClosestPoints, faces: np.ndarray, edges: np.ndarray, held: np.ndarray,
           source_vertices: np.ndarray, target, target_tree: TriangleTree,
           reach: float) -> ClosestPoints:
    """The compatible mesh (its projection onto the target, `landed`; its
    faces and edges (e, 2); the source rest mesh's vertices, which space the
    rims and weight one of the placements) with its folds undone in every
    region of `target` (a Binding), smallest first; `held` (n,) bool:
    vertices that must not move; `reach`: how far a target vertex may lie
    from the compatible surface and still count as covered."""
    out = ClosestPoints(landed.points.copy(), landed.face.copy(), landed.distance.copy())
    target_normals = face_normals(target.vertices, target.faces)
    flipped = flipped_against(out.points, faces, target_tree, target_normals)
    coverage = _Coverage(out.points, faces, reach)
    labels = segment(target.skeleton, target.vertices, target.faces).labels
    face_label = np.where((labels[target.faces] == labels[target.faces[:, :1]]).all(axis=1),
                          labels[target.faces[:, 0]], -1)
    for label in np.argsort(np.bincount(labels)):
        if not flipped[(face_label[out.face[faces]] == label).any(axis=1)].any():
            continue  # nothing folded landed here
        patch = np.flatnonzero(face_label == label)
        patch = patch[_disk_like(target.faces[patch])] if len(patch) else patch
        if len(patch) == 0:
            continue
        lifted = _lift(out, faces, edges, held, target.vertices, target.faces[patch], patch,
                       source_vertices)
        if lifted is None:
            continue
        region_points = target.vertices[labels == label]
        uncovered = coverage.uncovered(out.points, region_points)
        covered_as_well = lambda points: coverage.uncovered(points, region_points) <= uncovered
        # Uniform weights (Tutte) suit most regions; the source's own mean
        # value weights keep folded detail of the source (a lion's mane
        # strands) from being crushed. The rim is laid in order only when
        # folds are left with it held where it landed. The best kept.
        uniform = (lifted.both[:, 0], lifted.both[:, 1], np.ones(len(lifted.both)))
        source_shaped = functools.cache(lambda: mean_value_weights(source_vertices, lifted.faces))
        ways = [(False, lambda: uniform), (False, source_shaped)]
        if lifted.rim.size:
            ways.append((True, lambda: uniform))
        best = None
        for ordered_rim, weights in ways:
            if best is not None and not best[4].any():
                break  # nothing left folded there
            place = functools.partial(place_by_weights, **dict(zip(("rows", "cols", "weights"),
                                                                   weights())))
            try:
                result = _untangle(lifted, place, ordered_rim)
            except MeshError:
                continue  # a piece of the mesh with nothing held around it: no unique placing
            if result is None:
                continue
            judged = _judge(out, faces, *result, flipped, target_tree, target_normals,
                            covered_as_well)
            if judged is not None and (best is None or judged[0] > best[0]):
                best = judged
        if best is not None:
            _, moved, back, near, now = best
            out.points[moved], out.face[moved], out.distance[moved] = back
            flipped[near] = now
    return out
