"""A limb's own skin past its cross-section, where it folds against the
branch it leaves (an armpit, a groin, the base of a neck).

A limb's skin may run on beyond the plane that cuts it from the branch,
up to a crease where it folds against the trunk; across the crease, a
hand's breadth away in space, lies the trunk's own skin, which does not
follow the limb. Bound by where they lie (seqmorph.cage.weights), the two
sheets take nearly the same weights, and the trunk is dragged along: a
horse's chest was pulled down behind its elbow as its leg swung back
(issue 16; 5.7 % of the body's size).

Walking on the surface tells the sheets apart: along it, the limb's skin
is near the section's loop and the trunk's across the crease is far. So
at each limb root:

- a crease vertex is one within SHARE_END ring radii of the loop along the
  surface that has another vertex within NEAR ring radii in space that is
  farther from the loop along the surface, by more than CREASE ring radii
  beyond their distance apart (the surface folds between them);
- a vertex of the two regions within SPREAD ring radii of a crease (along
  the surface) takes a share in the limb's weights: a gate fading from 1
  at the crease to 0 at SPREAD; on the branch's side also only as far as
  the limb's skin runs: whole up to SHARE_FULL ring radii from the loop
  along the surface, fading to none at SHARE_END, and only within the
  limb's stump (the tube from the root ring, where the limb leaves the
  trunk, to the limb's ring: seqmorph.cage.build), fading to none
  STUMP_WIDTH root ring radii off its axis or STUMP_BEYOND past the root
  ring into the trunk.

Where no crease lies the limb's root is blended like any cross-section,
about its plane, which is how a character skinned about its joints
deforms (the synthetic characters: sharing there unasked made their
representation error 50 % larger). A trunk between two branches (a spine)
is no limb root.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .. import _core
from .._arrays import as_float64, as_int32
from ..geometry.surface_distance import edge_path_distances
from ..geometry.triangles import all_of, edges
from ..skeleton.joints import Skeleton
from .build import Cage, vertex_scales
from .segmentation import tree_regions

__all__ = ["LimbRoots", "limb_roots"]

SHARE_FULL = 0.8    # along the surface from the loop, in limb ring radii: the limb's weights whole
SHARE_END = 1.4     # ... and from here the branch's own
STUMP_WIDTH = 1.5   # off the stump's axis, in root ring radii, where the share has faded out
STUMP_BEYOND = 0.5  # past the root ring into the trunk, in root ring radii, likewise
NEAR = 0.3          # in limb ring radii: how close in space the two sheets of a crease lie
CREASE = 0.5        # in limb ring radii: how much farther along the surface the far sheet is
SPREAD = 2.0        # in limb ring radii along the surface: how far from a crease its share reaches
FAR = 6.0           # in limb ring radii: surface distances beyond this count as this
THIN = 0.25         # of NEAR: the grid the crease search thins the mesh to


@dataclasses.dataclass
class LimbRoots:
    """sections (s, 2): the (branch region, limb region) of every limb
    root's cross-section; region (n,): the limb region whose weights each
    vertex takes in part (-1 for none), share (n,) in [0, 1]: how much."""

    sections: np.ndarray
    region: np.ndarray
    share: np.ndarray

    def of(self, ids: np.ndarray) -> LimbRoots:
        """The shares of vertices `ids`, for points that take those
        vertices' (seqmorph.cage.binding.bind_on)."""
        return LimbRoots(self.sections, self.region[ids], self.share[ids])


def _fade(x: np.ndarray) -> np.ndarray:
    """1 at x <= 0, 0 at x >= 1, C1 between."""
    t = np.clip(x, 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def _cell_keys(cells: np.ndarray, low: np.ndarray, span: np.ndarray) -> np.ndarray:
    """One int64 per grid cell (k, 3) within the box low .. low + span."""
    c = cells - low
    return (c[:, 0] * span[1] + c[:, 1]) * span[2] + c[:, 2]


def _thinned(points: np.ndarray, ids: np.ndarray, cell: float) -> np.ndarray:
    """One of `ids` per grid cell `cell` wide: a fine mesh looked at as
    coarsely as the fold's size asks, so the search costs as much at any
    resolution."""
    cells = np.floor(points[ids] / cell).astype(np.int64)
    low, span = cells.min(axis=0), np.ptp(cells, axis=0) + 1
    return ids[np.sort(np.unique(_cell_keys(cells, low, span), return_index=True)[1])]


def _fold_depths(points: np.ndarray, along: np.ndarray, queries: np.ndarray,
                 pool: np.ndarray, near: float) -> np.ndarray:
    """For each vertex `queries` (k,), the most by which a vertex of `pool`
    within `near` of it in space is farther along the surface (`along`
    (n,)) than it is, beyond their distance apart: (k,), 0 where the
    surface does not fold. In C (csrc/fold_depths.c): the pool sorted by
    grid cells `near` wide, each query looking at the 27 cells round its
    own only."""
    depth = np.empty(len(queries))
    _core.fold_depths(as_float64(points, "points"), as_float64(along, "along"),
                      as_int32(queries, "queries"), as_int32(pool, "pool"), float(near), depth)
    return depth


def _shares_at_root(cage: Cage, scales: np.ndarray, skeleton: Skeleton, vertices: np.ndarray,
                    mesh_edges: np.ndarray, labels: np.ndarray, branch: int, limb: int,
                    limb_joint: int, root: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(vertex ids, their shares) at one limb root: `scales` the cage's
    vertex_scales (a ring's mean radius), `root` its root ring."""
    ring = cage.rings[limb_joint]
    ring_centre, ring_radius = cage.vertices[ring].mean(axis=0), scales[ring[0]]
    root_centre, root_radius = cage.vertices[root].mean(axis=0), scales[root[0]]
    nothing = np.empty(0, dtype=np.int64), np.empty(0)
    # Paths start where the loop crosses its edges and stay in the two
    # regions (a border vertex labelled across the section, by float noise
    # on its plane, blocks none).
    loop = skeleton.sections[limb_joint]
    ends = loop.edges.astype(np.int64)
    span = np.linalg.norm(vertices[ends[:, 1]] - vertices[ends[:, 0]], axis=1)
    start = np.column_stack([loop.t * span, (1.0 - loop.t) * span]).ravel()
    both = (labels == branch) | (labels == limb)
    walk = mesh_edges[all_of(both, mesh_edges)]
    along = edge_path_distances(vertices, walk, ends.ravel(), start,
                                FAR * ring_radius) / ring_radius
    along[~np.isfinite(along)] = FAR
    near_loop = np.flatnonzero(both & (along < SHARE_END))
    if near_loop.size == 0:
        return nothing
    fine = THIN * NEAR * ring_radius
    band = _thinned(vertices, near_loop, fine)
    depth = _fold_depths(vertices, along * ring_radius, band,
                         _thinned(vertices, np.flatnonzero(both), fine),
                         NEAR * ring_radius) / ring_radius
    crease = band[depth > CREASE]
    if crease.size == 0:
        return nothing
    to_crease = edge_path_distances(vertices, walk, crease, np.zeros(len(crease)),
                                    SPREAD * ring_radius) / ring_radius
    ids = near_loop[np.isfinite(to_crease[near_loop])]
    axis = ring_centre - root_centre
    axis /= max(float(np.linalg.norm(axis)), 1e-300)
    offset = vertices[ids] - root_centre
    height = offset @ axis / root_radius
    off_axis = np.linalg.norm(offset - np.outer(offset @ axis, axis), axis=1) / root_radius
    runs_on = (_fade((along[ids] - SHARE_FULL) / (SHARE_END - SHARE_FULL)) *
               _fade((off_axis - 1.0) / (STUMP_WIDTH - 1.0)) * _fade(-height / STUMP_BEYOND))
    return ids, _fade(to_crease[ids] / SPREAD) * np.where(labels[ids] == limb, 1.0, runs_on)


def limb_roots(cage: Cage, skeleton: Skeleton, vertices: np.ndarray, faces: np.ndarray,
               labels: np.ndarray) -> LimbRoots:
    """The share of every welded mesh vertex (bound in region `labels`) in
    the weights of a limb at whose root it lies (see the module
    docstring)."""
    rig = skeleton.rig
    tree = tree_regions(rig, skeleton.sections)
    mesh_edges = edges(faces, len(vertices))
    region = np.full(len(vertices), -1, dtype=np.int64)
    share = np.zeros(len(vertices))
    sections = []
    branches = {tree.region_of(j, k, rig) for j, k in cage.roots}
    scales = vertex_scales(cage)
    for (branch_joint, limb_joint), root in cage.roots.items():
        if limb_joint not in skeleton.sections:
            continue  # the limb's first joint cuts nothing: no section to run past
        branch = tree.region_of(branch_joint, limb_joint, rig)
        limb = tree.across(branch, limb_joint, rig)
        if limb in branches:
            continue  # a trunk between two branches
        sections.append((branch, limb))
        ids, s = _shares_at_root(cage, scales, skeleton, vertices, mesh_edges, labels, branch,
                                 limb, limb_joint, root)
        larger = s > share[ids]
        share[ids[larger]] = s[larger]
        region[ids[larger]] = limb
    return LimbRoots(np.array(sections, dtype=np.int64).reshape(-1, 2), region, share)
