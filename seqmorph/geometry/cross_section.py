"""Plane cross-sections of a triangle mesh, stored as (edge, t) pairs.

A cross-section is the polyline where a plane cuts the rest mesh. Each of
its points lies on a mesh edge (a, b) at (1 - t) V[a] + t V[b], so the same
(edge, t) pairs give the deformed section, and its centroid, in every frame
of a sequence with the rest mesh's connectivity (DESIGN.md step 1).

Open and non-manifold meshes are handled: a cut through a hole gives an open
chain, an edge shared by three faces is walked through once per face pair.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import ArgumentError
from .. import _core
from .._arrays import as_float64, as_int32, check_shape

__all__ = ["CrossSection", "plane_sections", "nearest_section", "centroid_weights"]


@dataclasses.dataclass
class CrossSection:
    """Points on edges `edges` (k, 2) at parameters `t` (k,), in order along
    the cut; `closed` when the last point joins the first."""

    edges: np.ndarray
    t: np.ndarray
    closed: bool

    def points(self, vertices: np.ndarray) -> np.ndarray:
        """The section's points for positions (n, 3) -> (k, 3), or for a
        sequence (F, n, 3) -> (F, k, 3)."""
        v = np.asarray(vertices)
        a, b = v[..., self.edges[:, 0], :], v[..., self.edges[:, 1], :]
        return a + self.t[:, None] * (b - a)

    def _segments(self, vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Start and end points of the polyline's segments (closing segment
        included when closed), for one pose or a sequence."""
        p = self.points(vertices)
        if self.closed:  # np.roll(p, -1, axis=-2), without its overhead (some 600 calls a bind)
            return p, np.concatenate([p[..., 1:, :], p[..., :1, :]], axis=-2)
        return p[..., :-1, :], p[..., 1:, :]

    def centroid(self, vertices: np.ndarray) -> np.ndarray:
        """Length-weighted centroid of the polyline (closed or not) for
        positions (n, 3) -> (3,), or a sequence (F, n, 3) -> (F, 3)."""
        if len(self.t) == 1:
            return self.points(vertices)[..., 0, :]
        p, q = self._segments(vertices)
        length = np.linalg.norm(q - p, axis=-1)[..., None]
        total = length.sum(axis=-2)
        weighted = (length * 0.5 * (p + q)).sum(axis=-2)
        # A section of zero length (all points coincide) is its first point.
        return np.where(total > 0, weighted / np.where(total > 0, total, 1), p[..., 0, :])

    def centroid_weights(self, vertices: np.ndarray) -> np.ndarray:
        """The weights of the section's points (k,) that give its centroid
        for positions (n, 3), or (F, k) for a sequence (see
        centroid_weights)."""
        v = np.asarray(vertices, dtype=np.float64)
        points = self.points(v[None] if v.ndim == 2 else v)
        weights = centroid_weights(points, self.closed)
        return weights[0] if v.ndim == 2 else weights

    def length(self, vertices: np.ndarray) -> float:
        """Total length of the polyline in one pose (n, 3)."""
        p, q = self._segments(vertices)
        return float(np.linalg.norm(q - p, axis=-1).sum())


def centroid_weights(points: np.ndarray, closed: bool) -> np.ndarray:
    """Weights (F, k) that give a polyline's length-weighted centroid
    (CrossSection.centroid) from its points (F, k, 3): half of each
    segment's length to either end, over the total; its first point alone
    where it has no length. With the lengths held, the centroid is linear
    in the points."""
    if points.shape[1] == 1:
        return np.ones(points.shape[:2])
    ends = np.roll(points, -1, axis=1) if closed else points[:, 1:]
    length = np.linalg.norm(ends - (points if closed else points[:, :-1]), axis=2)
    weights = np.zeros(points.shape[:2])
    if closed:
        weights += 0.5 * (length + np.roll(length, 1, axis=1))
    else:
        weights[:, :-1] += 0.5 * length
        weights[:, 1:] += 0.5 * length
    total = weights.sum(axis=1, keepdims=True)
    first = np.zeros_like(weights)
    first[:, 0] = 1.0
    return np.where(total > 0, weights / np.where(total > 0, total, 1.0), first)


def plane_sections(vertices, faces, origin, normal) -> list[CrossSection]:
    """Every connected piece of the cut of the mesh by the plane through
    `origin` with `normal`.

    A vertex exactly on the plane counts as lying on its positive side, so
    every cut point lies on an edge whose ends are on opposite sides (t in
    [0, 1]) and each crossed face holds exactly one segment.
    """
    v = as_float64(vertices, "vertices")
    f = as_int32(faces, "faces")
    check_shape(v, "vertices", (None, 3))
    check_shape(f, "faces", (None, 3))
    n = as_float64(normal, "normal")
    length = np.linalg.norm(n)
    if n.shape != (3,) or not np.isfinite(length) or length == 0:
        raise ArgumentError("normal: must be a non-zero 3-vector")
    distance = (v - as_float64(origin, "origin")) @ (n / length)
    if not np.isfinite(distance).all():
        raise ArgumentError("vertices and origin: must be finite")
    if len(f) == 0:
        return []
    # The walk over the crossed faces is C's (csrc/plane_cut.c): 2 points a
    # crossed face at most, a chain a crossed face.
    edges = np.empty((2 * len(f), 2), dtype=np.int32)
    t = np.empty(2 * len(f))
    ends = np.empty(len(f), dtype=np.int32)
    closed = np.empty(len(f), dtype=np.int32)
    _, chains = _core.plane_sections(distance, f, edges, t, ends, closed)
    starts = np.concatenate([[0], ends[:chains - 1]]) if chains else ends[:0]
    return [CrossSection(edges[a:b].copy(), t[a:b].copy(), bool(c))
            for a, b, c in zip(starts.tolist(), ends[:chains].tolist(), closed[:chains].tolist())]


def nearest_section(sections: list[CrossSection], vertices, point) -> CrossSection:
    """The section passing nearest `point` (a marker, on the surface of the
    part the section belongs to). An open chain counts like a loop: a plane
    through a hole in the marker's own part cuts it open, and a closed loop
    farther away belongs to another part."""
    if not sections:
        raise ArgumentError("no cross-section: the plane misses the mesh")
    v = as_float64(vertices, "vertices")
    p = as_float64(point, "point")
    gaps = [np.linalg.norm(s.points(v) - p, axis=1).min() for s in sections]
    return sections[int(np.argmin(gaps))]
