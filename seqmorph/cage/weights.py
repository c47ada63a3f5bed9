"""Binding weights (DESIGN.md step 4): every mesh vertex as a combination
of cage vertices, W (n, c), rows summing to 1, W @ cage = the mesh (linear
precision), built region by region.

1. Mean value coordinates [JSW05] of each vertex in its own region's closed
   cage (seqmorph.cage.build.CageRegion), a ring centre's weight shared by
   its ring: a belly vertex never takes weight from a leg's cage vertices,
   and a region's cage is a tube, a capped tube or a hull round a branch,
   in which mean value coordinates stay positive and small.
2. Across each cross-section the two regions' weights are blended over a
   band of BLEND_BAND ring radii either side of the ring's plane, by where
   a vertex lies, whatever region it is in: C1 across the plane, so a bent
   knee bends smoothly and not along a crease. The band fades out beyond
   the ring (between 1 and BLEND_REACH ring radii from its centre), so the
   plane of a shoulder's ring does not reach across the chest. Where a
   limb's skin folds against the branch it leaves, the vertices near the
   crease then move towards the limb's weights by their share in it
   (seqmorph.cage.limb_roots).
3. A vertex whose weights are still large in sum of magnitudes (where a
   region's cage folds near it, or it lies outside its cage) takes, in
   part or whole, positive inverse-distance weights over its region's cage
   vertices made exact by the smallest affine correction (the weights
   reproduce it and sum to 1): rows of sum |w| up to SAFE_SUM keep mean
   value coordinates, from FALLBACK_SUM on they take these, in between a
   mix of both. No vertex can take wild weights, so none can explode when
   the cage moves.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import abs_row_sums
from ..geometry.kernels import mvc_weights
from .build import Cage
from .limb_roots import LimbRoots

__all__ = ["region_weights", "WeightQuality", "used_columns"]

BLEND_BAND = 0.5     # half-width of the blend across a cross-section, in ring radii
BLEND_REACH = 1.5    # the blend fades out between 1 and this many ring radii from its centre
SAFE_SUM = 2.0       # sum of |w| up to which mean value coordinates are kept as they are
FALLBACK_SUM = 3.0   # sum of |w| from which the fallback weights are taken whole
FALLBACK_POWER = 4   # inverse-distance power of the fallback
EXACT = 1e-12        # a row reproducing its point worse than this (of the mesh's size) is mended
LIFT = 0.2           # a limb's weights for its root's skin: of a point at least this far
                     # (ring radii) inside the limb's cage


@dataclasses.dataclass
class WeightQuality:
    """max_abs_sum: the largest sum of |w| of a row; fallback: rows that
    took fallback weights, in part or whole."""

    max_abs_sum: float
    fallback: int


def used_columns(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The cage vertices (u,) that a block of weight rows (k, c) uses (its
    columns not all zero) and the rows on them (k, u). A vertex's weights
    lie on its own region's cage and the rings it blends across (the cat's
    34 of 264 a row): products with a region's or a piece's rows need only
    those columns."""
    used = np.flatnonzero((rows != 0).any(axis=0))
    return used, rows[:, used]


def _in_region(cage: Cage, region: int, points: np.ndarray) -> np.ndarray:
    """Mean value coordinates (k, c) of points in region's own cage."""
    out = np.zeros((len(points), len(cage.vertices)))
    out[:, cage.regions[region].vertices] = _over_own(cage, region, points)
    return out


def _over_own(cage: Cage, region: int, points: np.ndarray) -> np.ndarray:
    """The same over the region's cage vertices only (k, its vertex
    count): the others are 0 (rows of the whole cage's width, made only to
    add their zeros, cost an eighth of the weights' time)."""
    part = cage.regions[region]
    return part.own(mvc_weights(part.positions(cage.vertices), part.faces, points))


def _ring_plane(cage: Cage, region: int, cap: int) -> tuple[np.ndarray, np.ndarray, float]:
    """Centre, unit normal into `region` and mean radius of the ring that
    `region`'s cap number `cap` closes."""
    part = cage.regions[region]
    ring = cage.vertices[part.vertices[part.cap_rings[cap]]]
    centre = ring.mean(axis=0)
    quarter = len(ring) // 4
    normal = np.cross(ring[0] - ring[2 * quarter], ring[quarter] - ring[3 * quarter])
    normal /= np.linalg.norm(normal)
    # The region's own faces lie on the inner side.
    own = part.faces[part.cap_of < 0]
    inner = part.positions(cage.vertices)[own].mean(axis=(0, 1))
    if (inner - centre) @ normal < 0:
        normal = -normal
    return centre, normal, float(np.linalg.norm(ring - centre, axis=1).mean())


def _share_beyond(signed: np.ndarray, radial: np.ndarray) -> np.ndarray:
    """The share (k,) of the region across a cross-section, by the signed
    distance `signed` into the near region and `radial` distance from the
    ring's centre (both in ring radii): 1/2 on the plane, C1 across it, 0
    and 1 beyond the band; scaled by the fade beyond the ring."""
    s = np.clip(signed / BLEND_BAND, -1.0, 1.0)
    across = np.where(s >= 0, 0.5 * (1 - s) ** 2, 1 - 0.5 * (1 + s) ** 2)
    fade = np.clip((BLEND_REACH - radial) / (BLEND_REACH - 1.0), 0.0, 1.0)
    return across, fade


def _blend_across_sections(cage: Cage, points: np.ndarray, labels: np.ndarray,
                           weights: np.ndarray) -> None:
    """Step 2 of the module docstring, in place."""
    for r, part in enumerate(cage.regions):
        for cap, other in enumerate(part.across):
            if other < r:
                continue  # each cross-section once, from its lower-numbered region
            centre, normal, radius = _ring_plane(cage, r, cap)
            ids = np.flatnonzero((labels == r) | (labels == other))
            offset = points[ids] - centre
            signed = offset @ normal / radius
            radial = np.linalg.norm(offset - np.outer(offset @ normal, normal), axis=1) / radius
            near = (np.abs(signed) < BLEND_BAND) & (radial < BLEND_REACH)
            ids, signed, radial = ids[near], signed[near], radial[near]
            if ids.size == 0:
                continue
            across, fade = _share_beyond(signed, radial)
            in_other = labels[ids] == other
            share = fade * across + (1 - fade) * in_other
            # Each row moves from its own region's weights by the change of
            # share, over the two regions' cage vertices (0 elsewhere).
            columns = np.union1d(part.vertices, cage.regions[other].vertices)
            here, there = (np.zeros((len(ids), len(columns))) for _ in range(2))
            here[:, np.searchsorted(columns, part.vertices)] = _over_own(cage, r, points[ids])
            there[:, np.searchsorted(columns, cage.regions[other].vertices)] = _over_own(
                cage, other, points[ids])
            weights[np.ix_(ids, columns)] += (share - in_other)[:, None] * (there - here)


def _made_exact(cage: Cage, region: int, points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """`weights` (k, c) of points in `region` changed by the least-norm
    affine correction over the region's cage vertices that makes them
    reproduce the points and sum to 1 exactly."""
    ids = cage.regions[region].vertices
    a = np.vstack([cage.vertices[ids].T, np.ones(len(ids))])             # (4, m)
    wanted = np.column_stack([points, np.ones(len(points))])             # (k, 4)
    error = wanted - np.column_stack([weights @ cage.vertices, weights.sum(axis=1)])
    out = weights.copy()
    out[:, ids] += np.linalg.solve(a @ a.T, error.T).T @ a
    return out


def _fallback(cage: Cage, region: int, points: np.ndarray) -> np.ndarray:
    """Step 3's weights (k, c): inverse-distance weights over the region's
    cage vertices, corrected by the least-norm affine change to reproduce
    the points exactly and sum to 1."""
    ids = cage.regions[region].vertices
    distance = np.linalg.norm(points[:, None] - cage.vertices[ids][None], axis=2)
    w0 = np.maximum(distance, 1e-12) ** -FALLBACK_POWER
    out = np.zeros((len(points), len(cage.vertices)))
    out[:, ids] = w0 / w0.sum(axis=1, keepdims=True)
    return _made_exact(cage, region, points, out)


def _take_limb_roots(cage: Cage, points: np.ndarray, roots: LimbRoots,
                     weights: np.ndarray) -> None:
    """Step 2's limb roots, in place: each row moved towards its limb's
    weights by its share, those of its point lifted to at least LIFT ring
    radii inside the limb's cage (a point on the branch's side of the ring
    lies outside it, where mean value coordinates extrapolate) and made
    exact; continuous, as a lift of zero is no change."""
    for branch, limb in roots.sections:
        ids = np.flatnonzero((roots.region == limb) & (roots.share > 0))
        if ids.size == 0:
            continue
        cap = int(np.flatnonzero(cage.regions[limb].across == branch)[0])
        centre, into_limb, radius = _ring_plane(cage, int(limb), cap)
        p = points[ids]
        lift = np.maximum(LIFT * radius - (p - centre) @ into_limb, 0.0)
        limb_weights = _made_exact(cage, int(limb), p,
                                   _in_region(cage, int(limb), p + lift[:, None] * into_limb))
        share = roots.share[ids, None]
        weights[ids] = (1 - share) * weights[ids] + share * limb_weights


def region_weights(cage: Cage, points, labels, roots: LimbRoots,
                   rows: np.ndarray | None = None) -> tuple[np.ndarray, WeightQuality]:
    """Weights (n, c) of `points` (n, 3), each bound in the cage of its
    region `labels` (n,), with the shares `roots` of the points at the
    limbs' roots in their limbs (seqmorph.cage.limb_roots), and their
    quality (see the module docstring). rows: the weights (k, c) and
    quality of these points only; each row depends on its own point alone
    (its exactness judged against the size of all the points, as below),
    so they are all the points' rows, up to the rounding of products over
    fewer rows."""
    points = np.asarray(points, dtype=np.float64)
    labels = np.asarray(labels)
    # mean value coordinates of a point all but on a face (a vertex beside
    # a cross-section, near its ring's fan) lose digits: rows reproducing
    # their point worse than EXACT of this are made exact again (below)
    scale = max(float(np.ptp(points, axis=0).max(initial=0.0)), 1e-300) if len(points) else 1.0
    if rows is not None:
        points, labels, roots = points[rows], labels[rows], roots.of(rows)
    weights = np.zeros((len(points), len(cage.vertices)))
    for r in range(len(cage.regions)):
        ids = np.flatnonzero(labels == r)
        if ids.size:
            weights[np.ix_(ids, cage.regions[r].vertices)] = _over_own(cage, r, points[ids])
    _blend_across_sections(cage, points, labels, weights)
    _take_limb_roots(cage, points, roots, weights)
    total = abs_row_sums(weights)
    wild = np.flatnonzero(total > SAFE_SUM)
    for r in np.unique(labels[wild]):
        ids = wild[labels[wild] == r]
        mix = np.clip((total[ids] - SAFE_SUM) / (FALLBACK_SUM - SAFE_SUM), 0.0, 1.0)[:, None]
        weights[ids] = (1 - mix) * weights[ids] + mix * _fallback(cage, int(r), points[ids])
    off = np.linalg.norm(weights @ cage.vertices - points, axis=1) > EXACT * scale
    for r in np.unique(labels[off]):
        ids = np.flatnonzero(off & (labels == r))
        weights[ids] = _made_exact(cage, int(r), points[ids], weights[ids])
    changed = np.union1d(wild, np.flatnonzero(off))  # the rows changed since `total`
    total[changed] = np.abs(weights[changed]).sum(axis=1)
    return weights, WeightQuality(float(total.max(initial=0.0)), int(wild.size))
