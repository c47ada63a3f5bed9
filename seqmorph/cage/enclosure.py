"""Each region's cage fitted around the mesh vertices of that region.

A mesh vertex is bound in its own region's closed cage (the region's cage
faces and fans closing the rings at its cross-sections), never in a whole
cage that may pass between two legs, fold round an armpit or overlap
itself where body parts stand close: what one region's cage does near
another part of the body does not matter, only that it holds its own
vertices. So a cage is never refused for overlapping itself.

A vertex still outside its region's cage moves to a neighbouring region
whose cage holds it; one that no cage holds is looked at along the segment
to it from the nearest point of its region's bones:

- it left through a fan closing a ring: it lies beyond that cross-section
  (an ear flap or a curled tail crossing the cutting plane), so it belongs
  to the region on the other side, and moves there (once; a vertex that
  leaves through a fan again lies outside the ring's rim, which widens);
- it left through one of the region's own faces: that face is pushed out
  along its normal, past the vertex with MARGIN's room. A pushed vertex can
  tilt a neighbouring face inwards, and rings are shared by two regions, so
  every round tests every region again.

After every round the root rings of a branch are kept apart as when they
were built (build.part_roots, by their centres then): pushed out round a
skirt hanging between two legs, they crossed, and the skirt's front then
followed one leg, or the other.
"""
from __future__ import annotations

import numpy as np

from ..geometry.kernels import ray_hits, winding_numbers
from .build import MARGIN, Cage, part_roots, root_centres
from .segmentation import nearest_on_segments

__all__ = ["enclose", "inside_own_cage"]

ROUNDS = 30
TOLERANCE = 5e-4   # fraction of mesh vertices that may stay outside
MOVES = 1          # times a vertex may move to the region beyond a cross-section
SAMPLES = 11       # points along each bone, to look from when its nearest point is outside


def inside_own_cage(cage: Cage, region: int, points: np.ndarray) -> np.ndarray:
    """(k,) bool: which points lie inside region `region`'s own cage."""
    part = cage.regions[region]
    return winding_numbers(part.positions(cage.vertices), part.faces, points) > 0.5


def _outside(cage: Cage, vertices: np.ndarray, labels: np.ndarray,
             before: tuple | None = None) -> list[np.ndarray]:
    """Per region, the ids of its vertices outside its own cage. before:
    (this answer, the cage's vertices, the labels) of the last round: a
    region whose cage vertices and vertices are as they were then keeps its
    answer (most regions, after the first rounds: the test is most of the
    enclosure's time)."""
    found = []
    for r, part in enumerate(cage.regions):
        members = labels == r
        if before is not None:
            answer, cage_then, labels_then = before
            if (np.array_equal(cage.vertices[part.vertices], cage_then[part.vertices]) and
                    np.array_equal(members, labels_then == r)):
                found.append(answer[r])
                continue
        ids = np.flatnonzero(members)
        found.append(ids[~inside_own_cage(cage, r, vertices[ids])] if ids.size else ids)
    return found


def _origins(cage: Cage, region: int, points: np.ndarray) -> np.ndarray:
    """Where to look at each point from: the nearest point of the region's
    bones, or, where that lies outside its cage (a ring pushed off its
    bone), the nearest of SAMPLES points along the bones that lies inside."""
    part = cage.regions[region]
    origins = nearest_on_segments(points, part.segments[:, 0], part.segments[:, 1])
    stray = ~inside_own_cage(cage, region, origins)
    if stray.any():
        t = np.linspace(0.0, 1.0, SAMPLES)[None, :, None]
        samples = (part.segments[:, :1] + t * (part.segments[:, 1:] - part.segments[:, :1]))
        samples = samples.reshape(-1, 3)
        samples = samples[inside_own_cage(cage, region, samples)]
        if len(samples):
            gaps = np.linalg.norm(points[stray, None] - samples[None], axis=2)
            origins[stray] = samples[np.argmin(gaps, axis=1)]
    return origins


def _widen_ring(cage: Cage, ring: np.ndarray, points: np.ndarray, amount: np.ndarray,
                direction: np.ndarray) -> None:
    """Ask the ring's vertices (global ids) to move out from its centre far
    enough, with MARGIN's room, to take in `points` that lie beyond its rim
    in the cage regions on both sides of it (each asks the ring vertex in
    its direction); the asks are added to `amount` and `direction` as the
    face pushes are."""
    corners = cage.vertices[ring]
    centre = corners.mean(axis=0)
    normal = np.linalg.svd(corners - centre)[2][2]
    offset = points - centre
    offset -= np.outer(offset @ normal, normal)
    spokes = corners - centre
    radius = np.linalg.norm(spokes, axis=1)
    nearest = np.argmax(offset @ (spokes / radius[:, None]).T, axis=1)
    needed = MARGIN * np.linalg.norm(offset, axis=1) - radius[nearest]
    wanted = needed > 0
    np.maximum.at(amount, ring[nearest[wanted]], needed[wanted])
    np.add.at(direction, ring[nearest[wanted]],
              needed[wanted, None] * spokes[nearest[wanted]] / radius[nearest[wanted], None])


def enclose(cage: Cage, vertices: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """Fit `cage` (in place) round the mesh `vertices`, each in its region
    `labels` (n,); returns the labels after vertices beyond a cross-section
    moved across it (see the module docstring)."""
    labels = labels.copy()
    moves = np.zeros(len(vertices), dtype=np.int64)
    centres = root_centres(cage.vertices, cage.roots)
    before = None
    for _ in range(ROUNDS):
        outside = _outside(cage, vertices, labels, before)
        before = (outside, cage.vertices.copy(), labels.copy())
        if sum(len(ids) for ids in outside) <= TOLERANCE * len(vertices):
            break
        amount = np.zeros(len(cage.vertices))
        direction = np.zeros(cage.vertices.shape)
        for r, ids in enumerate(outside):
            part = cage.regions[r]
            for other in part.across:  # outside its own, inside a neighbour's: it moves there
                held = inside_own_cage(cage, int(other), vertices[ids]) if ids.size else ids
                labels[ids[held]] = other
                ids = ids[~held]
            if ids.size == 0:
                continue
            local = part.positions(cage.vertices)
            points = vertices[ids]
            origins = _origins(cage, r, points)
            face = ray_hits(local, part.faces, origins, points - origins, 1.0).last_face
            capped = part.cap_of[np.maximum(face, 0)]
            beyond = (face >= 0) & (capped >= 0) & (moves[ids] < MOVES)
            labels[ids[beyond]] = part.across[capped[beyond]]
            moves[ids[beyond]] += 1
            stuck = (face >= 0) & (capped >= 0) & ~beyond
            for cap in np.unique(capped[stuck]):
                _widen_ring(cage, part.vertices[part.cap_rings[cap]],
                            points[stuck & (capped == cap)], amount, direction)
            push = (face >= 0) & (capped < 0)
            face, point, origin = face[push], points[push], origins[push]
            tri = local[part.faces[face]]
            normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
            normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-300)
            needed = (np.einsum("ki,ki->k", point - tri[:, 0], normal) +
                      (MARGIN - 1.0) * np.linalg.norm(point - origin, axis=1))
            # Each cage vertex moves by the largest push asked of it, along the
            # mean of the normals of the faces asking.
            for corner in range(3):
                ids_global = part.vertices[part.faces[face, corner]]
                np.maximum.at(amount, ids_global, needed)
                np.add.at(direction, ids_global, needed[:, None] * normal)
        length = np.linalg.norm(direction, axis=1, keepdims=True)
        cage.vertices += amount[:, None] * direction / np.maximum(length, 1e-300)
        part_roots(cage.vertices, cage.roots, centres)
    return labels
