"""One-to-one maps between corresponding disk-like mesh regions (the end
caps of two characters: a head, a paw, a tail tip) through the unit disk:
each region is flattened by mean value parameterization (Floater 2003) with
its boundary loop on the circle, the loops aligned by the four partition
directions of their joint's frame, and a point of one region goes to the
point of the other with the same disk coordinates. Mean value
parameterization with a convex boundary is an embedding, so the map folds
no triangle.
"""
from __future__ import annotations

import numpy as np

from .errors import MeshError
from .kernels import closest_points
from .sparse import LUFactor

__all__ = ["boundary_loop", "disk_coordinates", "map_through_disk", "barycentric"]


def boundary_loop(faces: np.ndarray) -> np.ndarray:
    """The ordered boundary vertices of a triangle mesh with one boundary
    (a topological disk), following the faces' orientation. MeshError when
    the boundary is not a single simple loop."""
    directed = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    keys = np.sort(directed, axis=1)
    _, inverse, counts = np.unique(keys, axis=0, return_inverse=True, return_counts=True)
    border = directed[counts[inverse] == 1]
    if len(border) == 0:
        raise MeshError("region: has no boundary (a closed surface is not a disk)")
    following = {}
    for a, b in border:
        if a in following:
            raise MeshError("region: its boundary touches itself (not a disk)")
        following[int(a)] = int(b)
    loop = [int(border[0, 0])]
    while following[loop[-1]] != loop[0]:
        loop.append(following[loop[-1]])
        if len(loop) > len(border):
            raise MeshError("region: its boundary does not close")
    if len(loop) != len(border):
        raise MeshError(f"region: has {1 + (len(border) > len(loop))} or more boundary loops "
                        "(holes): not a disk")
    return np.array(loop)


def _wrapped(angle):
    return np.angle(np.exp(1j * angle))


def _circle(vertices: np.ndarray, loop: np.ndarray, centre: np.ndarray,
            frame: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The boundary loop, counter-clockwise about the frame's u and starting
    nearest its +v direction (seen from `centre`, in the plane across u),
    and its disk positions (len(loop), 2): by arc length, with the loop
    vertices nearest +v, +w, -v and -w at angles 0, 90, 180 and 270 degrees
    when they come in that order (plain arc length otherwise)."""
    p = vertices[loop] - centre
    angle = np.arctan2(p @ frame[2], p @ frame[1])
    if _wrapped(np.diff(np.append(angle, angle[0]))).sum() < 0:
        loop, angle = loop[::-1], angle[::-1]
    start = int(np.argmin(np.abs(_wrapped(angle))))
    loop, angle = np.roll(loop, -start), np.roll(angle, -start)
    step = np.linalg.norm(vertices[np.roll(loop, -1)] - vertices[loop], axis=1)
    arc = np.concatenate([[0.0], np.cumsum(step)])          # arc[-1]: the whole loop
    anchors = [0] + [int(np.argmin(np.abs(_wrapped(angle - a))))
                     for a in (0.5 * np.pi, np.pi, 1.5 * np.pi)]
    if all(x < y for x, y in zip(anchors, anchors[1:])):
        theta = np.interp(arc[:-1], np.append(arc[anchors], arc[-1]),
                          [0, 0.5 * np.pi, np.pi, 1.5 * np.pi, 2 * np.pi])
    else:
        theta = 2 * np.pi * arc[:-1] / arc[-1]
    return loop, np.stack([np.cos(theta), np.sin(theta)], axis=1)


def disk_coordinates(vertices: np.ndarray, faces: np.ndarray, centre: np.ndarray,
                     frame: np.ndarray, tip: int | None = None) -> np.ndarray:
    """Disk coordinates (n, 2) of a disk-like mesh (vertices (n, 3), faces of
    it only) by mean value parameterization: the boundary on the unit
    circle (see _circle), vertex `tip` (the end joint's marker: a nose, a
    toe) at the disk's centre, every other inner vertex the mean value
    combination of its neighbours, solved with UMFPACK (the system is not
    symmetric)."""
    loop, boundary_uv = _circle(vertices, boundary_loop(faces), centre, frame)
    n = len(vertices)
    inner = np.ones(n, dtype=bool)
    inner[loop] = False
    if tip is not None and inner[tip]:
        inner[tip] = False  # held at (0, 0)
    # Floater's weight of edge (i, j) at i: (tan(a/2) + tan(b/2)) / |v_j - v_i|, with a, b
    # the angles at i of the two triangles beside the edge.
    rows, cols, values = [], [], []
    for k in range(3):
        i, j, other = faces[:, k], faces[:, (k + 1) % 3], faces[:, (k + 2) % 3]
        e1, e2 = vertices[j] - vertices[i], vertices[other] - vertices[i]
        l1, l2 = np.linalg.norm(e1, axis=1), np.linalg.norm(e2, axis=1)
        cosine = np.clip(np.einsum("ij,ij->i", e1, e2) / np.maximum(l1 * l2, 1e-300), -1, 1)
        half = np.tan(0.5 * np.arccos(cosine))
        rows += [i, i]
        cols += [j, other]
        values += [half / np.maximum(l1, 1e-300), half / np.maximum(l2, 1e-300)]
    rows, cols, values = np.concatenate(rows), np.concatenate(cols), np.concatenate(values)
    keep = inner[rows]
    rows, cols, values = rows[keep], cols[keep], values[keep]
    diagonal = np.bincount(rows, weights=values, minlength=n)
    # boundary rows are the identity
    matrix = (np.concatenate([rows, np.arange(n)]), np.concatenate([cols, np.arange(n)]),
              np.concatenate([-values, np.where(inner, diagonal, 1.0)]), (n, n))
    rhs = np.zeros((n, 2))
    rhs[loop] = boundary_uv
    return LUFactor(matrix).solve(rhs)


def map_through_disk(source_uv: np.ndarray, target_vertices: np.ndarray,
                     target_faces: np.ndarray, target_uv: np.ndarray) -> np.ndarray:
    """Points (k, 3) of the target region at the disk coordinates source_uv
    (k, 2): the target triangle holding each point in the disk, and the
    same barycentric combination of its corners in space."""
    flat = np.column_stack([target_uv, np.zeros(len(target_uv))])
    found = closest_points(flat, target_faces, np.column_stack([source_uv,
                                                                 np.zeros(len(source_uv))]))
    corners = target_faces[found.face]
    weights = barycentric(found.points, flat[corners])
    return np.einsum("kc,kcd->kd", weights, target_vertices[corners])


def barycentric(points: np.ndarray, triangles: np.ndarray) -> np.ndarray:
    """Barycentric coordinates (k, 3) of points (k, 3) in the planes of
    triangles (k, 3, 3); finite, if meaningless, for a degenerate triangle."""
    a, b, c = triangles[:, 0], triangles[:, 1], triangles[:, 2]
    v0, v1, v2 = b - a, c - a, points - a
    d00, d01, d11 = (v0 * v0).sum(1), (v0 * v1).sum(1), (v1 * v1).sum(1)
    d20, d21 = (v2 * v0).sum(1), (v2 * v1).sum(1)
    det = d00 * d11 - d01 * d01
    det = np.where(np.abs(det) > 1e-300, det, 1.0)
    v = (d11 * d20 - d01 * d21) / det
    w = (d00 * d21 - d01 * d20) / det
    return np.stack([1 - v - w, v, w], axis=1)
