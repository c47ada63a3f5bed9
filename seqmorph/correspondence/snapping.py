"""The last flipped triangles of the compatible mesh removed corner by
corner, each corner moved onto a vertex of the target.

Most folds the disk repair leaves (seqmorph/correspondence/unfolding.py) span a crease of
the target sharper than a right angle: the rim of a cat's thin ear, a mane
strand. A triangle of the coarser source that crosses such a rim faces
sideways wherever its corners lie on either side (measured: 54 of the 78
flipped on lion -> cat have corners on target faces whose normals are more
than 90 degrees apart). The target's own vertices lie on its creases, so a
corner moved onto one lets its triangles lie along the crease, not across.

Each free corner of a flipped triangle may move to any corner of the
target triangles where it and its neighbours landed. It takes the one
where fewest of its own triangles face against the target, if that is
fewer than now, none of them becomes degenerate and no target vertex is
left uncovered (farther than the reach from the compatible surface, where
it was not: a corner snapped a few target edges away lays its triangles
as chords across the surface). The corners go in
sets none of whose members share a triangle, a set at once, its every
placing judged in one batch of closest-point queries (one corner at a
time, a query each, the Python loop cost 6.4 s on a 135k-vertex source).
Sweeps repeat while they remove flips, at most SWEEPS times (three were
as good as six). Measured (bench/bench_xparam.py): flipped triangles
0.58 -> 0.15 % for cat -> lion, 0.68 -> 0.26 % for horse -> lion and
0.65 -> 0.20 % for lion -> cat (0.19 % one corner at a time), in 65-90 ms
(100-150 ms one at a time).
"""
from __future__ import annotations

import numpy as np

from ..geometry.kernels import ClosestPoints, TriangleTree
from ..geometry.pseudo_normals import FeatureNormals
from ..geometry.triangles import distinct, faces_around, faces_of, ranges, spans, used_vertices
from .unfolding import flipped_against

__all__ = ["snap_to_target_vertices"]

SWEEPS = 3


def _apart(corners: np.ndarray, faces: np.ndarray, start: np.ndarray,
           around: np.ndarray) -> list[np.ndarray]:
    """`corners` split into sets, in order, none of whose members share a
    triangle (greedily, each corner into the first set it fits): moving one
    member of a set changes no other's triangles, so a set moves at once
    as one after the other would."""
    sets, taken = [], []  # per set: its corners, the vertices of their triangles
    for vertex in corners.tolist():
        star = set(faces[around[start[vertex]:start[vertex + 1]]].ravel().tolist())
        for members, touched in zip(sets, taken):
            if vertex not in touched:  # else it shares a triangle with a member
                members.append(vertex)
                touched |= star
                break
        else:
            sets.append([vertex])
            taken.append(star)
    return [np.array(members, dtype=np.int64) for members in sets]


def _fewest_flips(points: np.ndarray, faces: np.ndarray, vertices: np.ndarray,
                  start: np.ndarray, around: np.ndarray, landed_face: np.ndarray,
                  target_vertices: np.ndarray, target_faces: np.ndarray,
                  target_tree: TriangleTree, target_features: FeatureNormals,
                  tiny_area: float) -> tuple[np.ndarray, np.ndarray]:
    """For corners `vertices` (k,) that share no triangle: each one's spots
    are where it is now and the corners of the target triangles under its
    own triangles' corners. (the chosen target vertex (k,), -1 to stay;
    how many fewer of its triangles face against the target than now (k,)),
    placings that leave a triangle degenerate never chosen, in one batch of
    closest-point queries."""
    star_count = start[vertices + 1] - start[vertices]
    star_owner, star_entries = spans(start, vertices)
    star_faces = around[star_entries]                                   # (S,)
    # spots: the target triangles' corners under the star's corners, per vertex
    under = target_faces[landed_face[faces[star_faces]]].reshape(len(star_faces), -1)
    # each (vertex, target corner) once, by vertex then corner, as one key each
    # (np.unique over rows sorts their columns one by one)
    width = len(target_vertices)
    keys = distinct(np.repeat(star_owner, under.shape[1]) * width + under.ravel(),
                    len(vertices) * width)
    pairs = np.column_stack([keys // width, keys % width])
    spot_count = np.bincount(pairs[:, 0], minlength=len(vertices)) + 1  # + where it is
    spot_first = np.cumsum(spot_count) - spot_count
    spot_vertex = np.full(int(spot_count.sum()), -1)
    spot_vertex[ranges(spot_first + 1, spot_count - 1)] = pairs[:, 1]
    spot_owner = np.repeat(np.arange(len(vertices)), spot_count)
    spots = np.where((spot_vertex >= 0)[:, None], target_vertices[spot_vertex],
                     points[vertices[spot_owner]])
    # every (spot, star triangle) of each vertex: the triangle with the vertex at the spot
    combos = star_count[spot_owner]
    combo_first = np.cumsum(combos) - combos
    combo_spot = np.repeat(np.arange(len(spot_owner)), combos)
    combo_vertex = vertices[spot_owner[combo_spot]]
    combo_face = star_faces[ranges((np.cumsum(star_count) - star_count)[spot_owner], combos)]
    ids = faces[combo_face]
    corners = points[ids]
    at_vertex = ids == combo_vertex[:, None]  # twice in a triangle with it twice
    corners[at_vertex] = spots[np.repeat(combo_spot, at_vertex.sum(axis=1))]
    normals = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    found = target_tree.closest_points(corners.mean(axis=1), landed_face[combo_vertex])
    against = np.einsum("ij,ij->i", normals, target_features.at(found)) < 0
    flips = np.add.reduceat(against.astype(np.int64), combo_first)
    # a triangle with a corner twice is degenerate wherever its corners go
    repeated = (ids[:, 0] == ids[:, 1]) | (ids[:, 1] == ids[:, 2]) | (ids[:, 0] == ids[:, 2])
    made_degenerate = (np.linalg.norm(normals, axis=1) < 2 * tiny_area) & ~repeated
    degenerate = np.add.reduceat(made_degenerate.astype(np.int64), combo_first) > 0
    flips[degenerate] = combos[degenerate] + 1
    # the first of equals wins: where it is, unless another spot is better
    fewest = np.minimum.reduceat(flips, spot_first)
    at_fewest = np.flatnonzero(flips == fewest[spot_owner])
    _, first = np.unique(spot_owner[at_fewest], return_index=True)
    return spot_vertex[at_fewest[first]], flips[spot_first] - fewest


def snap_to_target_vertices(landed: ClosestPoints, faces: np.ndarray, held: np.ndarray,
                            target_vertices: np.ndarray, target_faces: np.ndarray,
                            target_tree: TriangleTree, target_features: FeatureNormals,
                            tiny_area: float, reach: float) -> ClosestPoints:
    """The compatible mesh (`landed` on the target, with `faces`) with the
    corners of its flipped triangles moved onto target vertices where that
    flips fewer of their triangles and uncovers no target vertex (leaves
    none farther than `reach` from the compatible surface that was not:
    see the module docstring); `held` (n,) bool vertices stay; a triangle
    under `tiny_area` counts as degenerate."""
    out = ClosestPoints(landed.points.copy(), landed.face.copy(), landed.distance.copy())
    start, around = faces_around(faces, len(out.points))
    target_start, target_around = faces_around(target_faces, len(target_vertices))
    covered = _Covered(out.points, faces, target_vertices[used_vertices(target_faces,
                                                                        len(target_vertices))],
                       reach)
    flipped = flipped_against(out.points, faces, target_tree, target_features, out.face[faces])
    snapped = []  # the corners the last sweep moved
    for _ in range(SWEEPS):
        if snapped:
            # only the triangles around them can have turned (judging all
            # of them again took 51 ms a sweep at 135k vertices)
            near = faces_of((start, around), np.concatenate(snapped), len(faces))
            flipped[near] = flipped_against(out.points, faces[near], target_tree,
                                            target_features, out.face[faces[near]])
        corners = np.unique(faces[flipped])
        removed, snapped = 0, []
        for batch in _apart(corners[~held[corners]], faces, start, around):
            chosen, fewer = _fewest_flips(out.points, faces, batch, start, around, out.face,
                                             target_vertices, target_faces, target_tree,
                                             target_features, tiny_area)
            moves = np.flatnonzero(chosen >= 0)
            moves = moves[covered.kept(batch[moves], target_vertices[chosen[moves]],
                                       start, around)]
            removed += int(fewer[moves].sum())
            vertex, chosen = batch[moves], chosen[moves]
            out.points[vertex] = target_vertices[chosen]
            out.face[vertex] = target_around[target_start[chosen]]
            out.distance[vertex] = 0.0
            snapped.append(vertex)
        if removed == 0:
            break
    return out


class _Covered:
    """Which target `points` lie within `reach` of the compatible surface
    (`vertices`, updated in place by the caller, and `faces`), and of
    moves of vertices that share no triangle, those that uncover none of
    them: a snap onto a target vertex a few target edges away lays its
    triangles as chords across the surface (hound -> elephant: 63 corners
    moved more than 1 % of the diagonal, and the target vertices left
    farther than 1 % from the compatible surface went 14 -> 199)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray, points: np.ndarray,
                 reach: float):
        self.vertices, self.faces, self.points, self.reach = vertices, faces, points, reach
        self.tree = TriangleTree(vertices, faces)
        self.nearest = self.tree.closest_points(points)

    def kept(self, moved: np.ndarray, positions: np.ndarray, start: np.ndarray,
             around: np.ndarray) -> np.ndarray:
        """Which of the vertices `moved` (k,), no two in one triangle, may
        go to `positions` (k, 3): those whose triangles no target point
        nearest them is then beyond reach of (start, around: faces_around
        of the faces). Only such points can be uncovered: the other
        triangles stay where they are. The answers kept are updated (a
        point that a move brought nearer to other triangles keeps its
        older answer, and is looked at again when its triangle moves)."""
        owner = np.full(len(self.faces), -1)
        star_owner, entries = spans(start, moved)
        owner[around[entries]] = star_owner
        near = np.flatnonzero(owner[self.nearest.face] >= 0)
        keep = np.ones(len(moved), dtype=bool)
        self.tree.move_some(moved, positions)  # where the caller puts those kept
        if near.size == 0:
            return keep
        found = self.tree.closest_points(self.points[near], self.nearest.face[near])
        lost = (found.distance > self.reach) & (self.nearest.distance[near] <= self.reach)
        keep[owner[self.nearest.face[near[lost]]]] = False
        if not keep.all():
            back = moved[~keep]
            self.tree.move_some(back, self.vertices[back])
            found = self.tree.closest_points(self.points[near], self.nearest.face[near])
        self.nearest.points[near], self.nearest.face[near] = found.points, found.face
        self.nearest.distance[near] = found.distance
        return keep
