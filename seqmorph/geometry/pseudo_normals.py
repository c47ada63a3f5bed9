"""The normal of a mesh at a closest point, whichever triangle the query
names: the angle-weighted pseudo-normal (Baerentzen and Aanaes 2005) of the
feature the point lies on, its triangle's normal inside the triangle, the
sum of its two triangles' normals on an edge, the angle-weighted sum of its
triangles' normals at a corner.

A closest point often lies on an edge or a corner (beside any convex part of
the surface), and which of the triangles there the query names is a tie
that rounding breaks: a rotated or renumbered copy of a mesh names another.
A test against that triangle's normal then goes the other way, which moved
the template fitting's result by 2-4 % of the diagonal between equivalent
inputs; the feature's normal is the same whichever triangle is named.
"""
from __future__ import annotations

import numpy as np

from .kernels import ClosestPoints
from .triangles import barycentric, face_edges, scatter_add

__all__ = ["FeatureNormals"]

ON_FEATURE = 1e-9  # a barycentric coordinate this small puts the point on the opposite side


class FeatureNormals:
    """The pseudo-normals of the mesh (vertices (n, 3), faces (m, 3)): its
    triangles' unit normals, their sums over each edge and their
    angle-weighted sums at each vertex. `sides`: each face's sides as
    face_edges gives them, when known (see :meth:`moved`)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray,
                 sides: tuple[int, np.ndarray] | None = None):
        self.vertices, self.faces = vertices, faces
        self.sides = sides or _sides(faces, len(vertices))
        edge_count, side = self.sides
        corners = vertices[faces]
        area_normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
        self.face = area_normal / np.maximum(np.linalg.norm(area_normal, axis=1, keepdims=True),
                                             1e-300)
        self.edge = scatter_add(side.ravel(), np.repeat(self.face, 3, axis=0), edge_count)
        angled = _corner_angles(corners)[..., None] * self.face[:, None]
        self.corner = scatter_add(faces.ravel(), angled.reshape(-1, 3), len(vertices))

    def moved(self, vertices: np.ndarray) -> "FeatureNormals":
        """The same mesh with its vertices at `vertices`."""
        return FeatureNormals(vertices, self.faces, self.sides)

    def at(self, found: ClosestPoints) -> np.ndarray:
        """The pseudo-normals (k, 3), not all of unit length, at the
        closest points `found` on the mesh."""
        corners = self.faces[found.face]
        weights = barycentric(found.points, self.vertices[corners])
        off = weights <= ON_FEATURE
        normals = self.face[found.face]
        # on a side: the one opposite the corner whose weight is zero (sides ab, bc, ca)
        on_side = off.sum(axis=1) == 1
        side = (np.argmax(off[on_side], axis=1) + 1) % 3
        normals[on_side] = self.edge[self.sides[1][found.face[on_side], side]]
        at_corner = off.sum(axis=1) >= 2
        normals[at_corner] = self.corner[corners[at_corner, np.argmax(weights[at_corner], axis=1)]]
        return normals


def _sides(faces: np.ndarray, vertex_count: int) -> tuple[int, np.ndarray]:
    """(edge count, each face's sides ab, bc, ca as edge indices (m, 3))."""
    edge_list, side = face_edges(faces, vertex_count)
    return len(edge_list), side


def _corner_angles(corners: np.ndarray) -> np.ndarray:
    """Each triangle's angles (m, 3) at its corners (m, 3, 3)."""
    angles = np.empty(corners.shape[:2])
    for k in range(3):
        u = corners[:, (k + 1) % 3] - corners[:, k]
        v = corners[:, (k + 2) % 3] - corners[:, k]
        angles[:, k] = np.arctan2(np.linalg.norm(np.cross(u, v), axis=1),
                                  np.einsum("ij,ij->i", u, v))
    return angles
