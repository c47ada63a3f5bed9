"""The last flipped triangles of the compatible mesh removed corner by
corner, each corner moved onto a vertex of the target.

Most folds the disk repair leaves (seqmorph/correspondence/unfolding.py) span a crease of
the target sharper than a right angle: the rim of a cat's thin ear, a mane
strand. A triangle of the coarser source that crosses such a rim faces
sideways wherever its corners lie on either side (measured: 54 of the 78
flipped on lion -> cat have corners on target faces whose normals are more
than 90 degrees apart). The target's own vertices lie on its creases, so a
corner moved onto one lets its triangles lie along the crease, not across.

Each free corner of a flipped triangle, in turn, may move to any corner of
the target triangles where it and its neighbours landed. It takes the one
where fewest of its own triangles face against the target, if that is
fewer than now and none of them becomes degenerate. Sweeps repeat while
they remove flips, at most SWEEPS times (three were as good as six).
Measured (bench/bench_xparam.py): flipped triangles 0.46 -> 0.19 % for
cat -> lion, 0.66 -> 0.25 % for horse -> lion and 0.78 -> 0.20 % for
lion -> cat, for 100-200 ms; target vertices beyond 1 % of the diagonal
from the compatible surface rose to 0.03-0.18 %.
"""
from __future__ import annotations

import numpy as np

from ..geometry.kernels import ClosestPoints, TriangleTree
from ..geometry.triangles import faces_around
from .unfolding import flipped_against

__all__ = ["snap_to_target_vertices"]

SWEEPS = 3


def _fewest_flips(points: np.ndarray, star: np.ndarray, vertex: int, spots: np.ndarray,
                  target_tree: TriangleTree, target_normals: np.ndarray,
                  tiny_area: float, near_face: int) -> tuple[int, int]:
    """(which of `spots` (k, 3) flips fewest of the triangles `star` (s, 3)
    around `vertex`, spot 0 being where it is now; how many fewer than now),
    a placing that leaves a triangle degenerate never chosen. near_face: the
    target face under the vertex, a hint for the search."""
    corners = np.broadcast_to(points[star], (len(spots),) + star.shape + (3,)).copy()
    corners[:, star == vertex] = spots[:, None]
    normals = np.cross(corners[:, :, 1] - corners[:, :, 0], corners[:, :, 2] - corners[:, :, 0])
    under = target_tree.closest_points(corners.mean(axis=2).reshape(-1, 3),
                                       np.full(corners.shape[0] * corners.shape[1], near_face))
    against = (np.einsum("ij,ij->i", normals.reshape(-1, 3), target_normals[under.face]) < 0)
    flips = against.reshape(len(spots), -1).sum(axis=1)
    flips[(np.linalg.norm(normals, axis=2) < 2 * tiny_area).any(axis=1)] = len(star) + 1
    best = int(np.argmin(flips))  # the first of equals: where it is, unless another is better
    return best, int(flips[0] - flips[best])


def snap_to_target_vertices(landed: ClosestPoints, faces: np.ndarray, held: np.ndarray,
                            target_vertices: np.ndarray, target_faces: np.ndarray,
                            target_tree: TriangleTree, target_normals: np.ndarray,
                            tiny_area: float) -> ClosestPoints:
    """The compatible mesh (`landed` on the target, with `faces`) with the
    corners of its flipped triangles moved onto target vertices where that
    flips fewer of their triangles (see the module docstring); `held` (n,)
    bool vertices stay; a triangle under `tiny_area` counts as degenerate."""
    out = ClosestPoints(landed.points.copy(), landed.face.copy(), landed.distance.copy())
    start, around = faces_around(faces, len(out.points))
    target_start, target_around = faces_around(target_faces, len(target_vertices))
    for _ in range(SWEEPS):
        flipped = flipped_against(out.points, faces, target_tree, target_normals,
                                  out.face[faces[:, 0]])
        corners = np.unique(faces[flipped])
        removed = 0
        for vertex in corners[~held[corners]]:
            star = faces[around[start[vertex]:start[vertex + 1]]]
            options = np.unique(target_faces[out.face[np.unique(star)]])
            spots = np.vstack([out.points[vertex][None], target_vertices[options]])
            best, fewer = _fewest_flips(out.points, star, vertex, spots, target_tree,
                                        target_normals, tiny_area, int(out.face[vertex]))
            if best == 0:
                continue
            removed += fewer
            chosen = options[best - 1]
            out.points[vertex] = target_vertices[chosen]
            out.face[vertex] = target_around[target_start[chosen]]
            out.distance[vertex] = 0.0
        if removed == 0:
            break
    return out
