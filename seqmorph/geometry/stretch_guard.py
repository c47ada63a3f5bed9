"""The stretch guard: the triangles of a mesh sequence that stretch past
GUARD_LIMIT times the frame's size, or shrink below its inverse, pulled
back within it, each keeping its turn, by the least change of the mesh's
Poisson energy (numpy in, numpy out).

Whatever makes a frame, a cage deformation or a blend of gradients, it
can fold a triangle its neighbours keep whole: a thin lion triangle at the
join of leg and chest, where the cat's are many and small, went to 0.05 of
its length in the cat's poses. The guard finds those triangles and moves
each one's target gradient (its turn kept, its stretches s changed) by
GUARD_GAIN times the way to its bound, never past the rest length, then
adds the response of the mesh's Poisson system (the cotangent Laplacian
with a weak anchor) to that change of right-hand side, on the patch of the
round's triangles and PATCH_RINGS rings around them, the rest of the mesh
held, for the frames that have such triangles; GUARD_ROUNDS times, so a
triangle its neighbours still hold out is asked for more. The change of a
triangle's target sums to nothing over its corners, and its response
fades within a few rings: solved on the whole mesh instead, edges past
2x / below 0.5x came out the same or a little worse (cat -> lion cage
0.341 % against 0.332 %, horse -> lion 0.090 against 0.079 %; 8 rings
0.337 and 0.090 %), and a 135k-vertex horse's 48 frames took 5.3 s
instead of 2.3 s, the solves being with the whole mesh's factor.
Gain 2 because a triangle moves less than its target does, its neighbours
holding it: on cat -> lion refined, three rounds of gain 1 left 0.210 % of
edges past 2x / below 0.5x, gain 2 0.056 %. Never past the rest length
because a patch that moves as a whole does arrive where it is asked: a
sphere told it grew 5x was asked for 5 + 2 (1.9 - 5) = -1.2, inverted.
A frame's size is by default its edges' total length over the rest's,
which does not change as a character bends (cat -> lion 0.98-1.02 over
its poses, where the bones' total length, read off section centroids,
went 0.86-1.02), so a character grown as a whole is left as it is. A
frame's check is one pass over its edges in C (kernels.edges_beyond);
after a round only the edges at the vertices it moved are checked again
(a 135k-vertex horse performing 48 frames, guarded and seated three
times: 5.8 -> 3.8 s).
Then up to SPIKE_ROUNDS more rounds take what is still past SPIKE_LIMIT
(asked towards GUARD_LIMIT as before): a triangle its neighbours hold out,
such as one lion edge left at 0.25 of its length after three rounds by a
compatible mesh that differed from today's only by rounding (refined cat
-> lion's worst edge 4.0x -> 2.6x), while the triangles between the two
limits are left as the first rounds leave them (three more rounds at
GUARD_LIMIT moved the refined horse -> lion -> horse round trip 0.4985 ->
0.4990 % of the diagonal).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .kernels import edge_length_totals, edges_beyond, svd3
from .sparse import CholeskyFactor, SparseRows
from .triangles import distinct, face_edges, faces_around, numbering, spans

__all__ = ["StretchGuard", "vertex_gradients", "bounded", "GUARD_LIMIT"]

GUARD_LIMIT = 1.9  # stretch past which (or shrink below whose inverse) a triangle is pulled back
GUARD_ROUNDS = 3
SPIKE_LIMIT = 2.5  # then, up to SPIKE_ROUNDS more rounds on what still stretches past this
SPIKE_ROUNDS = 3
GUARD_GAIN = 2.0   # how far towards its bound, in the way to it, a round asks (see above)
ANCHOR = 1e-8      # of the Laplacian's median diagonal: only keeps the system definite
SLIVER_HEIGHT = 1e-3  # a triangle's least height, of its longest edge, for its gradients
PATCH_RINGS = 4    # rings around a round's triangles that move with them (see above)


def vertex_gradients(vertices: np.ndarray, faces: np.ndarray):
    """Per triangle the gradients (m, 3 corners, 3) of its three hat
    functions, its area (m,) and its plane's projector (m, 3, 3). A sliver's
    gradients are bounded as a triangle's of height SLIVER_HEIGHT of its
    longest edge would be: the exact ones grow without bound as it
    flattens: a triangle with a corner on its opposite edge made the Laplacian's entries
    10^16 times its median, no longer positive definite in floating point."""
    p = vertices[faces]                                      # (m, 3, 3)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    double = np.linalg.norm(normal, axis=1)
    unit = normal / np.maximum(double, 1e-300)[:, None]
    # grad of corner k's hat = (unit x opposite edge) / (2 area)
    opposite = np.stack([p[:, 2] - p[:, 1], p[:, 0] - p[:, 2], p[:, 1] - p[:, 0]], axis=1)
    longest = np.einsum("tki,tki->tk", opposite, opposite).max(axis=1)
    scale = np.maximum(double, np.maximum(SLIVER_HEIGHT * longest, 1e-300))
    gradients = np.cross(unit[:, None], opposite) / scale[:, None, None]
    projectors = np.eye(3) - unit[:, :, None] * unit[:, None, :]
    return gradients, 0.5 * double, projectors


def bounded(gradients: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Gradients U s V^T (k, 3, 3) as U clip(s, low, high) V^T: the same
    turn with each singular value (stretch) within [low, high] (k,)."""
    left, spread, right = svd3(gradients)
    return left @ (np.clip(spread, low[:, None], high[:, None])[..., None] * right)


def _asked(gradients: np.ndarray, size: np.ndarray) -> np.ndarray:
    """What triangles of gradients U s V^T (k, 3, 3) are asked for: the same
    turn, each stretch s moved GUARD_GAIN times as far as to its bound b
    ([size / GUARD_LIMIT, size * GUARD_LIMIT], size (k,)), but never past
    the rest length (size): where the neighbours move with a triangle (a
    patch stretched as a whole) it arrives where it was asked, and twice
    the way to its bound could be past the opposite one, or inverted."""
    left, spread, right = svd3(gradients)
    scale = size[:, None]
    bound = np.clip(spread, scale / GUARD_LIMIT, scale * GUARD_LIMIT)
    asked = spread + GUARD_GAIN * (bound - spread)
    asked = np.where(spread > bound, np.maximum(asked, scale),
                     np.where(spread < bound, np.minimum(asked, scale), spread))
    return left @ (asked[..., None] * right)


@dataclasses.dataclass
class StretchGuard:
    """A mesh's Poisson system M, the cotangent Laplacian plus `anchor`
    times the identity (`system`, by rows, and `factor`, factored for
    the solves of the whole mesh others make: a refinement's, a mesh's
    seating), and what the guard needs of its triangles `faces` (m, 3):
    area grad P (m, 3, 3) (how a change of a target gradient enters its
    corners' right-hand side), its hat functions' gradients (m, 3, 3); its
    edges (e, 2) int32, each edge's triangles (faces_around of their sides)
    and squared rest lengths."""

    faces: np.ndarray
    factor: CholeskyFactor
    anchor: float
    weighted: np.ndarray
    gradients: np.ndarray
    edges: np.ndarray
    edge_faces: tuple
    edge_squares: np.ndarray
    system: SparseRows

    @classmethod
    def build(cls, vertices: np.ndarray, faces: np.ndarray, anchor: float = ANCHOR
              ) -> "StretchGuard":
        """The guard of the rest mesh (vertices (n, 3), faces (m, 3)), its
        anchor `anchor` times the Laplacian's median diagonal (not the mean:
        one nearly degenerate triangle, whose cotangents are huge, made the
        mean 10^5 times the median, and the anchor held the mesh still)."""
        gradients, areas, projectors = vertex_gradients(vertices, faces)
        # the cotangent Laplacian: sum over triangles of area * grad_a . grad_b
        block = areas[:, None, None] * np.einsum("tai,tbi->tab", gradients, gradients)
        rows, cols = np.repeat(faces, 3, axis=1).ravel(), np.tile(faces, (1, 3)).ravel()
        same = rows == cols
        diagonal = np.bincount(rows[same], block.reshape(-1)[same], len(vertices))
        weight = anchor * float(np.median(diagonal))
        count = np.arange(len(vertices))
        system = (np.concatenate([rows, count]), np.concatenate([cols, count]),
                  np.concatenate([block.ravel(), np.full(len(count), weight)]),
                  (len(vertices), len(vertices)))
        pairs, sides = face_edges(faces, len(vertices))
        along = vertices[pairs[:, 1]] - vertices[pairs[:, 0]]
        return cls(np.asarray(faces), CholeskyFactor.spd(system), weight,
                   areas[:, None, None] * gradients @ projectors, gradients,
                   pairs.astype(np.int32), faces_around(sides, len(pairs)),
                   np.einsum("ei,ei->e", along, along), SparseRows(system))

    def right_hand_side(self, count: int, frame: np.ndarray, triangle: np.ndarray,
                        change: np.ndarray, local: np.ndarray | None = None) -> np.ndarray:
        """The right-hand side (n, 3 count) that changes triangle
        triangle[i]'s target gradient by change[i] (k, 3, 3) in frame
        frame[i]: its corners get area grad P change^T. With `local` (n,:
        each vertex's row, -1 for none), only those rows."""
        added = np.einsum("tij,tdj->tid", self.weighted[triangle], change)  # (k, corner, xyz)
        corners = self.faces[triangle] if local is None else local[self.faces[triangle]]
        row_count = self.factor.shape[0] if local is None else int(local.max()) + 1
        cells = corners[:, :, None].astype(np.int64) * (3 * count) + 3 * frame[:, None, None] + \
            np.arange(3)
        return np.bincount(cells.ravel(), added.ravel(),
                           row_count * 3 * count).reshape(-1, 3 * count)

    def _patch(self, triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray, CholeskyFactor]:
        """The vertices (p,) within PATCH_RINGS rings of the corners of
        `triangles`, each vertex's row among them (n,: -1 outside), and the
        factored system on them with every other vertex held (see the
        module docstring)."""
        inside = np.zeros(self.factor.shape[0], dtype=bool)
        inside[self.faces[triangles].ravel()] = True
        first, second = self.edges[:, 0], self.edges[:, 1]
        for _ in range(PATCH_RINGS):
            reached = inside[first] | inside[second]
            inside[first[reached]] = inside[second[reached]] = True
        ids = np.flatnonzero(inside)
        local = np.full(len(inside), -1)
        local[ids] = np.arange(len(ids))
        system = self.system
        owner, entry = spans(system.starts, ids)
        column = local[system.cols[entry]]
        kept = column >= 0
        return ids, local, CholeskyFactor.spd((owner[kept], column[kept],
                                               system.values[entry][kept], (len(ids), len(ids))))

    def guarded(self, frames: np.ndarray, size: np.ndarray | None = None
                ) -> tuple[np.ndarray, np.ndarray]:
        """Frames (F, n, 3) of the mesh with the triangles whose edges
        stretch past GUARD_LIMIT times the frame's `size` (F,: its scale
        beside the rest mesh's; by default its edges' total length over the
        rest's) or shrink below its inverse pulled back within it (see the
        module docstring), and which frames changed (ascending indices)."""
        count = len(frames)
        positions = np.array(np.transpose(frames, (1, 0, 2)), order="C")   # (n, F, 3), a copy
        if size is None:
            size = (edge_length_totals(positions, self.edges) /
                    max(float(np.sqrt(self.edge_squares).sum()), 1e-300))
        rest = np.maximum(self.edge_squares, 1e-300)
        start, faces_of = self.edge_faces
        moving = np.arange(count)                 # the frames that can have changed
        changed = np.zeros(count, dtype=bool)
        moved_last = None                         # the vertices the last round moved
        for round_ in range(GUARD_ROUNDS + SPIKE_ROUNDS):
            limit = GUARD_LIMIT if round_ < GUARD_ROUNDS else SPIKE_LIMIT
            bound = size[moving] ** 2
            low, high = bound / limit ** 2, bound * limit ** 2
            if moved_last is None:                # the first round: every frame, every edge
                edge, frame = edges_beyond(positions, self.edges, rest, low, high)
            else:
                # only edges at the vertices the last round moved can have left
                # the bounds since they were checked (nor does the looser spike
                # limit find one the last check passed)
                near = np.flatnonzero(moved_last[self.edges[:, 0]] |
                                      moved_last[self.edges[:, 1]])
                # their ends, ascending, and each edge's ends among them (what
                # np.unique gives; its sort was a third of the guard's own time)
                ends = distinct(self.edges[near].ravel(), len(positions))
                among = numbering(ends, len(positions))
                edge, frame = edges_beyond(positions[np.ix_(ends, moving)],
                                           among[self.edges[near]], rest[near], low, high)
                edge = near[edge]
            if not len(edge):
                break
            # the triangles of those edges, once per frame
            owner, entry = spans(start, edge)
            keys = np.unique(frame[owner] * len(self.faces) + faces_of[entry])
            frame, triangle = np.divmod(keys, len(self.faces))
            gradient = np.einsum("kvd,kvj->kdj", positions[self.faces[triangle],
                                                           moving[frame][:, None]],
                                 self.gradients[triangle])                        # (k, 3, 3)
            change = _asked(gradient, size[moving[frame]]) - gradient
            which, frame = np.unique(frame, return_inverse=True)   # solve only those frames
            moving = moving[which]
            changed[moving] = True
            ids, local, factor = self._patch(triangle)
            moved = factor.solve(self.right_hand_side(len(moving), frame, triangle, change, local))
            for column, f in enumerate(moving):   # one frame at a time: a fancy += copies twice
                positions[ids, f] += moved[:, 3 * column:3 * column + 3]
            moved_last = np.zeros(len(positions), dtype=bool)
            moved_last[ids] = True
        return positions.transpose(1, 0, 2), np.flatnonzero(changed)
