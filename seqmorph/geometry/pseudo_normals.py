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
from .triangles import barycentric, face_edges, face_normals, faces_around, scatter_add, spans

__all__ = ["FeatureNormals"]

ON_FEATURE = 1e-9  # a barycentric coordinate this small puts the point on the opposite side


class FeatureNormals:
    """The pseudo-normals of the mesh (vertices (n, 3), faces (m, 3)): its
    triangles' unit normals, their sum over an edge, their angle-weighted
    sum at a vertex, the latter two made only for the points that lie
    there (a fit asks for them every round, of a mesh that moves).
    `topology`: another FeatureNormals' of the same faces (see
    :meth:`moved`)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray,
                 topology: "_Topology | None" = None):
        self.vertices, self.faces = vertices, faces
        self.topology = topology or _Topology(faces, len(vertices))
        self.face = face_normals(vertices, faces)

    def moved(self, vertices: np.ndarray) -> "FeatureNormals":
        """The same mesh with its vertices at `vertices`."""
        return FeatureNormals(vertices, self.faces, self.topology)

    def at(self, found: ClosestPoints) -> np.ndarray:
        """The pseudo-normals (k, 3), not all of unit length, at the
        closest points `found` on the mesh."""
        corners = self.faces[found.face]
        weights = barycentric(found.points, self.vertices[corners])
        off = weights <= ON_FEATURE
        normals = self.face[found.face]
        # on a side: the one opposite the corner whose weight is zero (sides ab, bc, ca)
        on_side = np.flatnonzero(off.sum(axis=1) == 1)
        if on_side.size:
            side = (np.argmax(off[on_side], axis=1) + 1) % 3
            owner, entries = spans(self.topology.edge_start,
                                   self.topology.sides[found.face[on_side], side])
            normals[on_side] = scatter_add(owner, self.face[self.topology.edge_faces[entries]],
                                           len(on_side))
        at_corner = np.flatnonzero(off.sum(axis=1) >= 2)
        if at_corner.size:
            vertex = corners[at_corner, np.argmax(weights[at_corner], axis=1)]
            owner, entries = spans(self.topology.vertex_start, vertex)
            around = self.topology.vertex_faces[entries]
            slot = np.argmax(self.faces[around] == vertex[owner, None], axis=1)
            normals[at_corner] = scatter_add(
                owner, _angles_at(self.vertices[self.faces[around]], slot)[:, None] *
                self.face[around], len(at_corner))
        return normals


class _Topology:
    """A mesh's faces around each edge and each vertex (faces_around's
    layout), and each face's sides ab, bc, ca as edge indices (m, 3)."""

    def __init__(self, faces: np.ndarray, vertex_count: int):
        edge_list, self.sides = face_edges(faces, vertex_count)
        self.edge_start, self.edge_faces = faces_around(self.sides, len(edge_list))
        self.vertex_start, self.vertex_faces = faces_around(faces, vertex_count)


def _angles_at(corners: np.ndarray, slot: np.ndarray) -> np.ndarray:
    """Each triangle's angle (k,) at its corner `slot` (k,), of corners (k, 3, 3)."""
    rows = np.arange(len(slot))
    here = corners[rows, slot]
    u, w = corners[rows, (slot + 1) % 3] - here, corners[rows, (slot + 2) % 3] - here
    return np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))
