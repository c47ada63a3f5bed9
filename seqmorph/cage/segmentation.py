"""The rest mesh cut into regions by its joints' cross-sections (paper
Sec. 3.3, Fig. 4): tubes between two consecutive cross-sections of a limb,
tip regions beyond the last one, branch regions where limbs meet.

Each region knows the piece of the skeleton inside it: from every
cross-section bounding it, the bone that leads into it. The cage uses that
to tell which part of the body a stray vertex belongs to; cross-
parameterization uses the regions themselves.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..geometry.kernels import connected_components
from ..geometry.triangles import edges
from ..skeleton.joints import Skeleton

__all__ = ["Segmentation", "segment"]


@dataclasses.dataclass
class Segmentation:
    """labels (n,) int: each vertex's region; bounds[r]: the section
    joints whose cross-sections bound region r; bones[r]: (a, b) joint
    pairs, the bones of the skeleton running through region r from its
    bounding cross-sections (empty for a piece no cross-section touches)."""

    labels: np.ndarray
    bounds: list[list[int]]
    bones: list[list[tuple[int, int]]]

    def nearest_bone_points(self, joints: np.ndarray, points: np.ndarray,
                            vertex_ids: np.ndarray) -> np.ndarray:
        """For points (k, 3) lying at mesh vertices `vertex_ids`, the
        nearest point on the bones of each one's region (its nearest joint
        where the region has none), with joint positions `joints` (J, 3)."""
        result = np.empty_like(points)
        nearest_joint = np.argmin(np.linalg.norm(points[:, None] - joints[None], axis=2), axis=1)
        for r in np.unique(self.labels[vertex_ids]):
            here = self.labels[vertex_ids] == r
            if not self.bones[r]:
                result[here] = joints[nearest_joint[here]]
                continue
            a = joints[[a for a, _ in self.bones[r]]]                  # (s, 3)
            d = joints[[b for _, b in self.bones[r]]] - a
            p = points[here]
            t = np.clip(np.einsum("ksi,si->ks", p[:, None] - a[None], d) /
                        np.maximum(np.einsum("si,si->s", d, d), 1e-300), 0.0, 1.0)
            candidates = a[None] + t[..., None] * d[None]              # (k, s, 3)
            best = np.argmin(np.linalg.norm(candidates - p[:, None], axis=2), axis=1)
            result[here] = candidates[np.arange(len(p)), best]
        return result


def segment(skeleton: Skeleton, vertices, faces) -> Segmentation:
    """Cut the rest mesh (vertices, faces) along the cross-sections of
    `skeleton` (located on it). A cross-section left open by a hole cuts
    only where it runs, so the regions on its two sides may join."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    mesh_edges = edges(f, len(v))
    cut = np.concatenate([s.edges for s in skeleton.sections.values()]).astype(np.int64)
    kept = mesh_edges[~_rows_in(mesh_edges, np.sort(cut, axis=1))]
    labels = connected_components(len(v), kept)
    count = int(labels.max()) + 1
    bounds = [set() for _ in range(count)]
    bones = [set() for _ in range(count)]
    rig = skeleton.rig
    for j, section in skeleton.sections.items():
        origin, normal = skeleton.planes[j]
        parent, child = int(rig.parents[j]), rig.children(j)[0]
        for r in np.unique(labels[section.edges.ravel()]):
            bounds[r].add(j)
            beyond = (v[labels == r] - origin) @ normal
            bones[r].add((j, child) if beyond.mean() > 0 else (j, parent))
    return Segmentation(labels, [sorted(b) for b in bounds], [sorted(b) for b in bones])


def _rows_in(rows: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Which rows of `rows` (k, 2) occur in `table` (m, 2), both int."""
    width = max(int(rows.max(initial=0)), int(table.max(initial=0))) + 1
    return np.isin(rows[:, 0] * width + rows[:, 1], table[:, 0] * width + table[:, 1])
