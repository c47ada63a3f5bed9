"""The rest mesh cut into regions by its joints' cross-sections (paper
Sec. 3.3, Fig. 4): tubes between two consecutive cross-sections of a limb,
tip regions beyond the last one, branch regions where limbs meet.

Two views of the same cut:

- on the joint tree (`tree_regions`): the bones between cutting joints
  (those with a cross-section), bones meeting at any other joint (a branch,
  an end, a virtual joint) belonging to one region. This depends on the
  tree alone, so two characters with one tree get the same regions, and
  the cage is built region by region from it (seqmorph.cage.build);
- on the mesh (`segment`): the connected pieces left when the mesh is cut
  along the cross-sections, each knowing the cross-sections bounding it and
  from each the bone that leads into it. `region_labels` turns the pieces
  into tree regions, splitting a piece that joins two regions (an ear flap
  or a tail that crosses another region's cutting plane and joins the two
  sides) by the nearest bones.

Cross-parameterization uses the mesh pieces themselves.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..geometry.kernels import connected_components
from ..geometry.triangles import edges
from ..skeleton.joints import Skeleton, neighbours
from ..skeleton.rig import Rig

__all__ = ["Segmentation", "segment", "TreeRegions", "tree_regions", "region_labels",
           "nearest_on_segments", "nearest_on_bones", "bone_distances"]


@dataclasses.dataclass
class Segmentation:
    """labels (n,) int: each vertex's piece; bounds[r]: the section
    joints whose cross-sections bound piece r; bones[r]: (a, b) joint
    pairs, the bones of the skeleton running into piece r from its
    bounding cross-sections (empty for a piece no cross-section touches)."""

    labels: np.ndarray
    bounds: list[list[int]]
    bones: list[list[tuple[int, int]]]

    def nearest_bone_points(self, joints: np.ndarray, points: np.ndarray,
                            vertex_ids: np.ndarray) -> np.ndarray:
        """For points (k, 3) lying at mesh vertices `vertex_ids`, the
        nearest point on the bones of each one's piece (its nearest joint
        where the piece has none), with joint positions `joints` (J, 3)."""
        result = np.empty_like(points)
        nearest_joint = np.argmin(np.linalg.norm(points[:, None] - joints[None], axis=2), axis=1)
        for r in np.unique(self.labels[vertex_ids]):
            here = self.labels[vertex_ids] == r
            if not self.bones[r]:
                result[here] = joints[nearest_joint[here]]
                continue
            result[here] = nearest_on_bones(points[here], joints, self.bones[r])
        return result


def nearest_on_segments(points: np.ndarray, starts: np.ndarray, ends: np.ndarray) -> np.ndarray:
    """The nearest point (k, 3) of the segments starts[s]-ends[s] (s, 3) to
    each of `points` (k, 3)."""
    d = ends - starts
    t = np.clip(np.einsum("ksi,si->ks", points[:, None] - starts[None], d) /
                np.maximum(np.einsum("si,si->s", d, d), 1e-300), 0.0, 1.0)
    candidates = starts[None] + t[..., None] * d[None]                  # (k, s, 3)
    best = np.argmin(np.linalg.norm(candidates - points[:, None], axis=2), axis=1)
    return candidates[np.arange(len(points)), best]


def nearest_on_bones(points: np.ndarray, joints: np.ndarray,
                     bones: list[tuple[int, int]]) -> np.ndarray:
    """The nearest point (k, 3) of the segments between joint pairs `bones`
    to each of `points` (k, 3)."""
    return nearest_on_segments(points, joints[[a for a, _ in bones]],
                               joints[[b for _, b in bones]])


def bone_distances(points: np.ndarray, joints: np.ndarray,
                   bones: list[tuple[int, int]]) -> np.ndarray:
    """Distance (k,) of each point to the nearest of the segments `bones`."""
    return np.linalg.norm(nearest_on_bones(points, joints, bones) - points, axis=1)


def segment(skeleton: Skeleton, vertices, faces) -> Segmentation:
    """Cut the rest mesh (vertices, faces) along the cross-sections of
    `skeleton` (located on it). A cross-section left open by a hole cuts
    only where it runs, so the pieces on its two sides may join."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    mesh_edges = edges(f, len(v))
    cut = np.concatenate([s.edges for s in skeleton.sections.values()] +
                         [np.empty((0, 2), np.int32)]).astype(np.int64)
    kept = mesh_edges[~_rows_in(mesh_edges, np.sort(cut, axis=1))]
    labels = connected_components(len(v), kept)
    count = int(labels.max()) + 1
    bounds = [set() for _ in range(count)]
    bones = [set() for _ in range(count)]
    rig = skeleton.rig
    for j, section in skeleton.sections.items():
        origin, normal = skeleton.planes[j]
        parent, child = int(rig.parents[j]), rig.children(j)[0]
        ends = section.edges.ravel()
        side = (v[ends] - origin) @ normal >= 0  # each cut edge has an end on either side
        for r in np.unique(labels[ends]):
            bounds[r].add(j)
            # The side of the piece: that of the cut edges' ends lying in it.
            beyond = side[labels[ends] == r].mean() > 0.5
            bones[r].add((j, child) if beyond else (j, parent))
    return Segmentation(labels, [sorted(b) for b in bounds], [sorted(b) for b in bones])


def _rows_in(rows: np.ndarray, table: np.ndarray) -> np.ndarray:
    """Which rows of `rows` (k, 2) occur in `table` (m, 2), both int."""
    width = max(int(rows.max(initial=0)), int(table.max(initial=0))) + 1
    return np.isin(rows[:, 0] * width + rows[:, 1], table[:, 0] * width + table[:, 1])


@dataclasses.dataclass
class TreeRegions:
    """The regions of a joint tree cut at its cutting joints.

    of_bone (J,) int: the region of the bone from joint j's parent to j
    (-1 for the root); bones[r]: region r's bones as (parent, child);
    bounds[r]: its bounding cross-sections as (cutting joint, the joint
    next to it inside the region)."""

    of_bone: np.ndarray
    bones: list[list[tuple[int, int]]]
    bounds: list[list[tuple[int, int]]]

    def __len__(self) -> int:
        return len(self.bones)

    def region_of(self, a: int, b: int, rig: Rig) -> int:
        """The region of the bone joining joints a and b (either order)."""
        return int(self.of_bone[b] if rig.parents[b] == a else self.of_bone[a])

    def across(self, r: int, j: int, rig: Rig) -> int:
        """The region on the other side of region r's cutting joint j."""
        inner = next(k for cut, k in self.bounds[r] if cut == j)
        other = next(k for k in neighbours(rig, j) if k != inner)
        return self.region_of(j, other, rig)


def tree_regions(rig: Rig, cutting) -> TreeRegions:
    """Regions of `rig`'s bones: two bones meeting at a joint that is not in
    `cutting` (the joints with a cross-section) share a region. Regions are
    numbered in the order of their first bone, so two rigs with one tree
    (in one joint order) get the same numbering."""
    cutting = set(int(j) for j in cutting)
    joint_count = len(rig)
    group = np.arange(joint_count)  # union-find over bones, a bone named by its child joint

    def find(b: int) -> int:
        while group[b] != b:
            group[b] = group[group[b]]
            b = int(group[b])
        return b

    for x in range(joint_count):
        if x in cutting:
            continue
        touching = ([x] if rig.parents[x] >= 0 else []) + rig.children(x)
        for b in touching[1:]:
            group[find(b)] = find(touching[0])
    bones_of = [b for b in range(joint_count) if rig.parents[b] >= 0]
    numbering: dict[int, int] = {}
    of_bone = np.full(joint_count, -1, dtype=np.int64)
    for b in bones_of:
        of_bone[b] = numbering.setdefault(find(b), len(numbering))
    bones = [[] for _ in numbering]
    bounds = [[] for _ in numbering]
    for b in bones_of:
        r, a = int(of_bone[b]), int(rig.parents[b])
        bones[r].append((a, b))
        if a in cutting:
            bounds[r].append((a, b))
        if b in cutting:
            bounds[r].append((b, a))
    return TreeRegions(of_bone, bones, bounds)


def region_labels(pieces: Segmentation, tree: TreeRegions, skeleton: Skeleton,
                  vertices: np.ndarray) -> np.ndarray:
    """Each mesh vertex's tree region (n,): its piece's, where the piece
    leads into one region; among the regions it leads into, the one with the
    nearest bone on whose side of every bounding plane the vertex lies,
    where a piece joins several; the nearest region of all, for a piece no
    cross-section touches."""
    rig, x = skeleton.rig, skeleton.centres
    labels = np.empty(len(vertices), dtype=np.int64)
    for p in range(len(pieces.bones)):
        ids = np.flatnonzero(pieces.labels == p)
        candidates = sorted({tree.region_of(j, k, rig) for j, k in pieces.bones[p]})
        if len(candidates) == 1:
            labels[ids] = candidates[0]
            continue
        if not candidates:
            candidates = list(range(len(tree)))
        points = vertices[ids]
        distance = np.stack([bone_distances(points, x, tree.bones[r]) for r in candidates], 1)
        for column, r in enumerate(candidates):
            for cut, inner in tree.bounds[r]:
                origin, normal = skeleton.planes[cut]
                inward = normal if rig.parents[inner] == cut else -normal
                distance[(points - origin) @ inward < 0, column] += np.inf
        nearest = np.argmin(np.where(np.isfinite(distance), distance, np.inf), axis=1)
        fallback = ~np.isfinite(distance).any(axis=1)
        if fallback.any():
            plain = np.stack([bone_distances(points[fallback], x, tree.bones[r])
                              for r in candidates], 1)
            nearest[fallback] = np.argmin(plain, axis=1)
        labels[ids] = np.asarray(candidates)[nearest]
    return labels
