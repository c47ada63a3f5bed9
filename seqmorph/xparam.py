"""A compatible mesh from joint-like markers only (DESIGN.md step 7, paper
Sec. 3.3, Eq. 1): the source's connectivity with every vertex on the
target's surface.

1. End caps (S1 sections: a head, a paw, a tail tip) are mapped one to one
   through the unit disk (seqmorph.disk_map): each cap, cut off by its
   parent joint's cross-section, is flattened by mean value
   parameterization with its boundary loop on the circle, aligned by the
   partition directions of that joint's frame. A cap that is not a disk
   (a hole in the mesh) is left to the fitting below.
2. Initial alignment by the cages. The two cages have the same faces and
   corresponding vertices, so the source rest mesh's mean value weights,
   applied to the target's rest cage, carry every source vertex to the
   matching place around the target (each cage vertex of a leg's ring to the
   target leg's ring, and so on).
3. Non-rigid ICP with LS-mesh solves (Eq. 1), the end caps held where
   step 1 put them: keep the aligned mesh's
   Laplacian coordinates (its detail) while every vertex is pulled to its
   closest target point and every target vertex pulls the closest point of
   the fitted surface (so no part of the target is left out), each pair
   rejected when the normals disagree or it spans over 10 % of the
   diagonal; the markers are held on the target's markers. Constraint
   weights grow over the rounds (stiff first, close last). One CHOLMOD
   factorization per round.
4. Every other vertex is finally projected onto the target surface.

Not built yet: the quad-patch layouts of the branch regions (the paper
maps those through patches of the cage); they are fitted with the tubes.
"""
from __future__ import annotations

import dataclasses
import time

import numpy as np

from .binding import Binding
from .cage import ring_frames
from .disk_map import barycentric, disk_coordinates, map_through_disk
from .errors import MeshError
from .kernels import closest_points
from .segmentation import segment
from .skeleton import END
from .sparse import CholeskyFactor
from .transfer import check_pair

__all__ = ["CompatibleMesh", "cross_parameterize", "surface_quality"]

ROUNDS = 8
REJECT_DISTANCE = 0.10          # of the target's bounding-box diagonal
WEIGHTS = np.geomspace(0.3, 10.0, ROUNDS)  # closest-point constraints, per round
MARKER_WEIGHT = 30.0
HELD_WEIGHT = 100.0             # end-cap vertices placed through the disk


@dataclasses.dataclass
class CompatibleMesh:
    """vertices (n_source, 3) on the target surface, with the source's faces;
    timings: seconds per stage."""

    vertices: np.ndarray
    faces: np.ndarray
    timings: dict[str, float]


def _uniform_laplacian(vertex_count: int, faces: np.ndarray):
    """Rows of L = I - mean of neighbours, as triplets."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    edges = np.unique(np.sort(edges, axis=1), axis=0)
    both = np.concatenate([edges, edges[:, ::-1]])
    degree = np.bincount(both[:, 0], minlength=vertex_count).astype(np.float64)
    degree[degree == 0] = 1.0
    rows = np.concatenate([np.arange(vertex_count), both[:, 0]])
    cols = np.concatenate([np.arange(vertex_count), both[:, 1]])
    values = np.concatenate([np.ones(vertex_count), -1.0 / degree[both[:, 0]]])
    return rows, cols, values


def _areas(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    return 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)


def _face_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return n / np.maximum(np.linalg.norm(n, axis=1, keepdims=True), 1e-300)


def _vertex_normals(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    tri = vertices[faces]
    area_normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals = np.zeros_like(vertices)
    for corner in range(3):
        np.add.at(normals, faces[:, corner], area_normal)
    return normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-300)


def _cap(binding: Binding, regions, parent: int, end: int):
    """The vertex ids of the end cap of joint `end` and its faces in them."""
    region = [r for r, bones in enumerate(regions.bones) if bones == [(parent, end)]]
    if len(region) != 1:
        raise MeshError(f"joint {binding.rig.names[end]!r}: its tip is not a region of its own")
    inside = regions.labels == region[0]
    faces = binding.faces[inside[binding.faces].all(axis=1)]
    ids = np.unique(faces)
    local = np.full(len(inside), -1)
    local[ids] = np.arange(len(ids))
    return ids, local[faces]


def _local(ids: np.ndarray, vertex: int) -> int | None:
    """The position of `vertex` in the sorted `ids`, None when absent."""
    at = int(np.searchsorted(ids, vertex))
    return at if at < len(ids) and ids[at] == vertex else None


def map_end_caps(source: Binding, target: Binding) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Source vertex ids (k,), their places (k, 3) on the target's end caps,
    and a mask (n_target,) of the target vertices those caps cover; caps
    that are not disks on either mesh are skipped."""
    source_regions = segment(source.skeleton, source.vertices, source.faces)
    target_regions = segment(target.skeleton, target.vertices, target.faces)
    source_frames, target_frames = ring_frames(source.skeleton), ring_frames(target.skeleton)
    ids, places = [], []
    covered = np.zeros(len(target.vertices), dtype=bool)
    for end, kind in enumerate(source.skeleton.kinds):
        parent = int(source.rig.parents[end])
        if kind != END or parent < 0:
            continue
        try:
            s_ids, s_faces = _cap(source, source_regions, parent, end)
            t_ids, t_faces = _cap(target, target_regions, parent, end)
            s_uv = disk_coordinates(source.vertices[s_ids], s_faces, source.skeleton.rest[parent],
                                    source_frames[parent], _local(s_ids, source.rig.markers[end]))
            t_uv = disk_coordinates(target.vertices[t_ids], t_faces, target.skeleton.rest[parent],
                                    target_frames[parent], _local(t_ids, target.rig.markers[end]))
        except MeshError:
            continue
        ids.append(s_ids)
        places.append(map_through_disk(s_uv, target.vertices[t_ids], t_faces, t_uv))
        covered[t_ids] = True
    if not ids:
        return np.empty(0, int), np.empty((0, 3)), covered
    return np.concatenate(ids), np.concatenate(places), covered


def cross_parameterize(source: Binding, target: Binding) -> CompatibleMesh:
    """The source rest mesh's connectivity with every vertex placed on the
    target rest mesh's surface (see the module docstring)."""
    check_pair(source, target)
    timings = {}
    start = time.perf_counter()
    held, held_places, covered = map_end_caps(source, target)
    timings["end caps"] = time.perf_counter() - start
    start = time.perf_counter()
    aligned = source.weights @ target.cage.vertices
    aligned[held] = held_places
    timings["alignment"] = time.perf_counter() - start

    start = time.perf_counter()
    n = len(aligned)
    faces = source.faces
    tv, tf = target.vertices, target.faces
    diagonal = float(np.linalg.norm(np.ptp(tv, axis=0)))
    target_normals = _face_normals(tv, tf)
    target_vertex_normals = _vertex_normals(tv, tf)
    lap_rows, lap_cols, lap_values = _uniform_laplacian(n, faces)
    detail = np.zeros((n, 3))
    np.add.at(detail, lap_rows, lap_values[:, None] * aligned[lap_cols])
    markers = source.rig.markers >= 0
    marker_rows = source.rig.markers[markers]
    marker_targets = tv[target.rig.markers[markers]]
    free = np.ones(n, dtype=bool)
    free[held] = False
    current = aligned
    for weight in WEIGHTS:
        rows, cols, values, rhs = [lap_rows], [lap_cols], [lap_values], [detail]
        next_row = n
        # every fitted vertex to its closest target point
        forward = closest_points(tv, tf, current)
        keep = (free & (forward.distance < REJECT_DISTANCE * diagonal) &
                (np.einsum("ij,ij->i", _vertex_normals(current, faces),
                           target_normals[forward.face]) > 0))
        ids = np.flatnonzero(keep)
        rows.append(next_row + np.arange(len(ids)))
        cols.append(ids)
        values.append(np.full(len(ids), weight))
        rhs.append(weight * forward.points[ids])
        next_row += len(ids)
        # every target vertex to its closest point of the fitted surface
        backward = closest_points(current, faces, tv)
        fitted_normals = _face_normals(current, faces)
        keep = (~covered & (backward.distance < REJECT_DISTANCE * diagonal) &
                (np.einsum("ij,ij->i", fitted_normals[backward.face], target_vertex_normals) > 0))
        ids = np.flatnonzero(keep)
        corners = faces[backward.face[ids]]
        bary = barycentric(backward.points[ids], current[corners])
        rows.append(np.repeat(next_row + np.arange(len(ids)), 3))
        cols.append(corners.ravel())
        values.append(weight * bary.ravel())
        rhs.append(weight * tv[ids])
        next_row += len(ids)
        # end caps where the disk put them
        rows.append(next_row + np.arange(len(held)))
        cols.append(held)
        values.append(np.full(len(held), HELD_WEIGHT))
        rhs.append(HELD_WEIGHT * held_places)
        next_row += len(held)
        # markers on markers
        rows.append(next_row + np.arange(len(marker_rows)))
        cols.append(marker_rows)
        values.append(np.full(len(marker_rows), MARKER_WEIGHT))
        rhs.append(MARKER_WEIGHT * marker_targets)
        next_row += len(marker_rows)
        matrix = (np.concatenate(rows), np.concatenate(cols), np.concatenate(values),
                  (next_row, n))
        current = CholeskyFactor.least_squares(matrix).solve(np.concatenate(rhs))
    timings["template fitting"] = time.perf_counter() - start
    start = time.perf_counter()
    projected = closest_points(tv, tf, current).points
    projected[held] = held_places
    timings["projection"] = time.perf_counter() - start
    return CompatibleMesh(projected, faces.copy(), timings)


def surface_quality(compatible: CompatibleMesh, source: Binding, target: Binding) -> dict:
    """The measures of issue 5, each as a fraction of the target's diagonal
    or of a count: vertices' distance to the target surface (max), target
    vertices farther than 1 % from the compatible surface, flipped and
    degenerate triangles, marker distances (max)."""
    tv, tf = target.vertices, target.faces
    diagonal = float(np.linalg.norm(np.ptp(tv, axis=0)))
    on = closest_points(tv, tf, compatible.vertices)
    cover = closest_points(compatible.vertices, compatible.faces, tv)
    centres = compatible.vertices[compatible.faces].mean(axis=1)
    under = closest_points(tv, tf, centres)
    normals = _face_normals(compatible.vertices, compatible.faces)
    flipped = np.einsum("ij,ij->i", normals, _face_normals(tv, tf)[under.face]) < 0
    area = _areas(compatible.vertices, compatible.faces)
    source_area = _areas(source.vertices, source.faces)
    tiny = 1e-10 * diagonal ** 2
    markers = (source.rig.markers >= 0) & (target.rig.markers >= 0)
    marker_gap = np.linalg.norm(compatible.vertices[source.rig.markers[markers]] -
                                tv[target.rig.markers[markers]], axis=1)
    return {"max distance to target": float(on.distance.max() / diagonal),
            "target vertices beyond 1 %": float((cover.distance > 0.01 * diagonal).mean()),
            "flipped triangles": float(flipped.mean()),
            "new degenerate triangles": int(((area < tiny) & (source_area >= tiny)).sum()),
            "max marker distance": float(marker_gap.max() / diagonal)}
