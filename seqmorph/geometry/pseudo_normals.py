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

from .. import _core
from .._arrays import as_float64, as_int32, check_shape
from .kernels import ClosestPoints, TriangleTree
from .triangles import face_edges, face_normals, faces_around

__all__ = ["FeatureNormals"]


class FeatureNormals:
    """The pseudo-normals of the mesh (vertices (n, 3), faces (m, 3)): its
    triangles' unit normals, their sum over an edge, their angle-weighted
    sum at a vertex, the latter two made only for the points that lie
    there (a fit asks for them every round, of a mesh that moves).
    `topology`: another FeatureNormals' of the same faces (see
    :meth:`moved`)."""

    def __init__(self, vertices: np.ndarray, faces: np.ndarray,
                 topology: "_Topology | None" = None):
        self.vertices, self.faces = as_float64(vertices, "vertices"), as_int32(faces, "faces")
        self.topology = topology or _Topology(self.faces, len(self.vertices))
        self.face = face_normals(self.vertices, self.faces)

    def moved(self, vertices: np.ndarray) -> "FeatureNormals":
        """The same mesh with its vertices at `vertices`."""
        return FeatureNormals(vertices, self.faces, self.topology)

    def at(self, found: ClosestPoints) -> np.ndarray:
        """The pseudo-normals (k, 3), not all of unit length, at the
        closest points `found` on the mesh: in C (csrc/feature_normals.c),
        which names the feature by the point's barycentric coordinates in
        its face, a coordinate at most 1e-9 putting it on the opposite side
        (numpy's dozen operations a call took 0.3 ms of a few hundred
        points, 180 calls a compatible mesh)."""
        points = as_float64(found.points, "points")
        check_shape(points, "points", (None, 3))
        faces = as_int32(found.face, "face")
        check_shape(faces, "face", (len(points),))
        normals = np.empty((len(points), 3))
        _core.feature_normals(*self.arrays, points, faces, normals)
        return normals

    @property
    def arrays(self) -> tuple:
        """The mesh as the C kernels take it: vertices, faces, face normals,
        and the topology's sides, edge_start, edge_faces, vertex_start and
        vertex_faces."""
        t = self.topology
        return (self.vertices, self.faces, self.face, t.sides, t.edge_start, t.edge_faces,
                t.vertex_start, t.vertex_faces)

    def against(self, tree: TriangleTree, vertices, faces, corner_faces=None) -> np.ndarray:
        """Which triangles `faces` (k, 3) of `vertices` point against this
        mesh's normal at its point nearest their centres (k,) bool; `tree`:
        a TriangleTree of this mesh; corner_faces: see
        TriangleTree.faces_against."""
        return tree.faces_against(self.arrays, vertices, faces, corner_faces)


class _Topology:
    """A mesh's faces around each edge and each vertex (faces_around's
    layout), and each face's sides ab, bc, ca as edge indices (m, 3), all
    int32 for the kernel."""

    def __init__(self, faces: np.ndarray, vertex_count: int):
        edge_list, sides = face_edges(faces, vertex_count)
        edge_start, edge_faces = faces_around(sides, len(edge_list))
        vertex_start, vertex_faces = faces_around(faces, vertex_count)
        self.sides, self.edge_start, self.edge_faces, self.vertex_start, self.vertex_faces = (
            np.ascontiguousarray(a, dtype=np.int32)
            for a in (sides, edge_start, edge_faces, vertex_start, vertex_faces))
