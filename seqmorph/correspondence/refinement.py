"""Deformation-gradient refinement of a transfer (Sumner & Popovic 2004,
in the gradient form of Botsch et al. 2006), from the dense correspondence
the compatible mesh gives, with no markers beyond the rig's.

The compatible mesh G_c lies on the target with the source's triangles, so
each target triangle corresponds to the source triangle of G_c under its
centre. For every frame, each source triangle's deformation gradient S
(rest to frame, its normal as the third edge) is what the corresponding
target triangle should do: the target's vertices X minimise

    sum over target triangles t of  area_t |grad_t X - S_t P_t|^2
        + anchor |X - X_cage|^2,

where grad_t X is X's gradient on the rest triangle t and P_t projects onto
its plane: a Poisson system whose matrix (the cotangent Laplacian plus the
anchor) is the same for every frame, factored once (CHOLMOD), each frame
one solve; the right-hand side is a fixed sparse map of the source's
positions and triangle normals (prepare_refinement), so a frame costs two
sparse products and a solve.

The anchor holds the cage transfer's placement (Sumner pins a vertex; here
every vertex is held, by ANCHOR of the Laplacian's median diagonal). It only
has to fix the translation the gradients leave free, and it is kept that
weak: bending a long limb or a tail costs the gradient term little, so a
heavier anchor (1e-3 was tried) held the limbs near the cage result's
bends and the refinement lost the very rotations it is for (a tail that
should curl round the body stayed out). At ANCHOR a source turned and
scaled as a whole gives the output turned and scaled to 3e-5 of its size.

The gradients fix the shape but leave short bones free to drift: on a
lion performing a cat's poses the joints read off the refined mesh turned
7.5 degrees from the cat's on average. Given the posed skeleton, the
refined mesh is seated on it by the least change of the solve's energy
(seqmorph.motion.seating.seat_mesh: its joints read off the mesh moved
onto the posed ones, every bone's own piece turned about its bone as the
posed frame is), twice as the lengths and turns move, the stretch guard
(below) between the two. Where the gradients already put the joints there
(a sequence refined onto its own mesh) nothing moves. A compatible mesh
(bound on another mesh's skeleton) is not seated. With the twists seated,
pose fidelity (seqmorph.pose_fidelity) cat -> lion 2.33 / 15.2 degrees
(mean / max over joints and frames) -> 0.33 / 4.3, horse -> lion
1.44 / 15.5 -> 0.60 / 4.0.

What a source triangle can lend: a sliver (shape quality below SLIVER)
lends nothing, its gradient being its tiny height's noise
(face_correspondence takes the nearest other); one that stretches past
STRETCH_LIMIT in a frame (or shrinks below its inverse) lends its turn
with its stretch bounded (_bounded_stretch). Captured sequences have
such triangles where the skin folds (the horse's armpits stretch 26x in
its gallop, hidden between leg and chest), and played on a lion with
other proportions they were sheets sticking out of its chest: horse ->
lion edges past 2x 0.72 -> 0.24 %, round trip through the lion 0.573 ->
0.493 % of the diagonal; cat -> lion 1.92 -> 1.28 % (the cat's own poses:
2.55 %).

What the output may do: bounding what the source lends is not enough,
for the least-squares blend of its neighbours' gradients can still fold an
output triangle the source keeps whole. The refined frames are guarded
(seqmorph.geometry.stretch_guard, on the same factored system) between
the two seating steps, so the joints the guard moves are seated again.
Edges past 2x / below 0.5x, cat -> lion 1.29 -> 0.056 % (its own poses:
2.55 %), horse -> lion 0.24 -> 0.004 %; the worst edge 13.8x -> 2.4x and
54x -> 2.2x; pose fidelity as before, round trips cat 0.414 -> 0.422 %,
horse 0.493 -> 0.498 % (where the sources themselves fold, the lion folds
less, so the returned source does too).

A source gradient is a turn in the source's world: the output triangles
take it where they stand in the source's frame, so an output that faces
another way (or is in other units) is refined placed into the source's
frame (`placement`, seqmorph.motion.placement) and given back in its own.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import as_float64, check_shape, side_by_side
from ..cage.binding import Binding
from ..errors import ArgumentError, MeshError
from ..geometry.kernels import TriangleTree
from ..geometry.similarity import Similarity
from ..geometry.sparse import SparseRows
from ..geometry.stretch_guard import StretchGuard, bounded
from ..geometry.triangles import shape_quality
from ..motion.seating import MeshSeat, mesh_seat, seat_mesh

__all__ = ["Refinement", "prepare_refinement", "face_correspondence", "refined_frames", "ANCHOR"]

ANCHOR = 1e-8  # weight of the cage result, of the Laplacian's median diagonal (see above)
SLIVER = 0.05  # shape quality below which a source triangle lends no gradient
STRETCH_LIMIT = 2.0  # a source triangle's stretch past which it is bounded (see above)
REFINE_CHUNK = 64  # frames refined at once: bounds the per-frame arrays' memory


@dataclasses.dataclass
class Refinement:
    """The per-pair part of the refinement of one output mesh driven by the
    source, everything that does not change from frame to frame: the
    right-hand side of each frame is `edges` times the source's (welded)
    positions plus `normals` times the scaled normals of the source
    triangles `faces` (both sparse, rows by output vertex: see
    refined_frames), plus the anchor's weight times the cage result; the
    output's Poisson system, factored, with its stretch guard (`guard`,
    seqmorph.geometry.stretch_guard, placed); the placement of the
    output's frame in the source's; what bounding the source's stretch
    needs (`lending`: R^-1 (u, 3, 3) and the rest edge lengths (u, 3) of
    the source triangles `faces`, and the one each output triangle takes,
    (t,) into them: see _bounded_stretch)."""

    source: Binding
    output: Binding
    faces: np.ndarray
    edges: SparseRows
    normals: SparseRows
    guard: StretchGuard
    placement: Similarity
    seat: MeshSeat | None  # None when the output is not seated
    lending: tuple


def face_correspondence(source: Binding, target: Binding, compatible_vertices) -> np.ndarray:
    """The source triangle (m_target,) of each target triangle: the one of
    the compatible mesh (the source's welded faces on the target's surface)
    under its centre, among the source triangles that are not slivers
    (shape_quality below SLIVER at rest: a sliver's gradient is its tiny
    height's noise, and taken by a whole target triangle it threw that
    triangle across the body, horse -> lion 54x the rest length)."""
    g_c = np.asarray(compatible_vertices, dtype=np.float64)
    if g_c.shape != source.vertices.shape:
        raise MeshError(f"compatible mesh: {len(g_c)} vertices, the source has "
                        f"{len(source.vertices)}; make it for this pair")
    centres = target.vertices[target.faces].mean(axis=1)
    shaped = np.flatnonzero(shape_quality(source.vertices, source.faces) >= SLIVER)
    if not len(shaped):
        shaped = np.arange(len(source.faces))
    return shaped[TriangleTree(g_c, source.faces[shaped]).closest_points(centres).face]


def _corners(vertices: np.ndarray, faces: np.ndarray) -> tuple:
    """The triangles' corners a, b, c, each (..., m, 3), of positions (..., n, 3)."""
    return tuple(vertices[..., faces[:, k], :] for k in range(3))


def _scaled_normals(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Each triangle's normal, of its corners (..., m, 3) (_corners), scaled
    by the square root of twice its area, as Sumner's fourth vertex is (so
    that it grows with the triangle's edges), (..., m, 3)."""
    e1, e2 = b - a, c - a
    n = np.stack([e1[..., 1] * e2[..., 2] - e1[..., 2] * e2[..., 1],
                  e1[..., 2] * e2[..., 0] - e1[..., 0] * e2[..., 2],
                  e1[..., 0] * e2[..., 1] - e1[..., 1] * e2[..., 0]], axis=-1)
    return n / np.sqrt(np.maximum(np.linalg.norm(n, axis=-1, keepdims=True), 1e-300))


def prepare_refinement(source: Binding, output: Binding, source_face: np.ndarray,
                       anchor: float = ANCHOR, placement: Similarity | None = None
                       ) -> Refinement:
    """The per-pair refinement of `output` (the target's binding, or the
    compatible mesh's, seqmorph.cage.binding.bind_on) driven by `source`,
    each output triangle by the source triangle `source_face` names
    (face_correspondence; the same index for the compatible mesh), the
    output placed into the source's frame by `placement` (none: it stands
    in it already).

    Each source triangle's gradient is S = E R^-1, E its frame's edges
    and scaled normal as columns, R the same at rest; output triangle t
    wants P_t S^T (P_t: onto its plane), and vertex v of t gets
    area_t grad_v . P_t S^T on its right-hand side. That is K E^T with
    K = area_t grad_v^T P_t R^-T fixed, so the edges' part is a fixed
    sparse matrix of the source's positions and the normals' part one of
    the source's normals."""
    placement = Similarity.identity() if placement is None else placement
    ov, of = placement.apply(output.vertices), output.faces
    sv, sf = source.vertices, source.faces
    used, face_of = np.unique(np.asarray(source_face), return_inverse=True)
    a, b, c = _corners(sv, sf[used])
    rest = np.stack([b - a, c - a, _scaled_normals(a, b, c)], axis=-1)
    keep = np.abs(np.linalg.det(rest)) > 0
    inverse = np.zeros_like(rest)                                        # (u, 3, 3)
    inverse[keep] = np.linalg.inv(rest[keep])    # a degenerate source triangle tells nothing
    corners = sf[used][face_of]                                          # (t, 3)
    guard = StretchGuard.build(ov, of, anchor)
    k = guard.weighted @ np.swapaxes(inverse[face_of], -1, -2)
    # Corner (t, i): K[t, i, 0] (x_b - x_a) + K[t, i, 1] (x_c - x_a) + K[t, i, 2] n.
    # (t, output corner, source corner a, b, c): rows, columns and values.
    rows = np.repeat(of[:, :, None], 3, axis=2)
    columns = np.broadcast_to(corners[:, None, :], rows.shape)
    values = np.stack([-(k[:, :, 0] + k[:, :, 1]), k[:, :, 0], k[:, :, 1]], axis=2)
    edge_rows = SparseRows((rows.ravel(), columns.ravel(), values.ravel(), (len(ov), len(sv))))
    normal_rows = SparseRows((of.ravel(), np.repeat(face_of, 3), k[:, :, 2].ravel(),
                              (len(ov), len(used))))
    return Refinement(source, output, sf[used], edge_rows, normal_rows, guard, placement,
                      mesh_seat(output, guard.factor, placement),
                      (inverse, _edge_lengths(*_corners(sv, sf[used])), face_of))


def _edge_lengths(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The lengths (..., m, 3) of the edges ab, bc, ca of triangles of corners (..., m, 3)."""
    lengths = np.empty(a.shape)
    for k, (start, end) in enumerate(((a, b), (b, c), (c, a))):
        side = end - start
        lengths[..., k] = np.sqrt(np.einsum("...i,...i->...", side, side))
    return lengths


def _bounded_stretch(r: Refinement, corners: tuple, normals: np.ndarray, lengths: np.ndarray,
                     size: np.ndarray) -> np.ndarray:
    """What bounding the source's stretch adds to each frame's right-hand
    side, (n_output, 3F) (see STRETCH_LIMIT): for every source triangle
    whose edges stretch past STRETCH_LIMIT or shrink below its inverse in a
    frame (`corners`: a, b, c (F, u, 3) of r.faces; `normals` their scaled
    normals, `lengths` their edges' (F, u, 3)), both times the frame's
    `size` (F,), the gradient S = U s V^T
    that each output triangle taking it wants is replaced by U clip(s) V^T,
    which keeps its turn."""
    (inverse, rest_lengths, face_of), (a, b, c) = r.lending, corners
    ratio = lengths / np.maximum(rest_lengths, 1e-300)
    high, low = STRETCH_LIMIT * size[:, None], size[:, None] / STRETCH_LIMIT
    broken = np.zeros(ratio.shape[:-1], dtype=bool)
    for side in range(3):   # side by side: numpy's max along a short axis is 15x slower
        broken |= (ratio[..., side] > high) | (ratio[..., side] < low)
    if not broken.any():
        return np.zeros((len(r.output.vertices), 3 * len(a)))
    frame, face = np.nonzero(broken)
    edges = np.stack([b[frame, face] - a[frame, face], c[frame, face] - a[frame, face],
                      normals[frame, face]], axis=-1)
    gradient = edges @ inverse[face]                                        # (k, 3, 3)
    bounds = size[frame]
    change = bounded(gradient, bounds / STRETCH_LIMIT, bounds * STRETCH_LIMIT) - gradient
    # the output triangles of each broken (frame, face)
    which = np.full(broken.shape, -1)
    which[frame, face] = np.arange(len(frame))
    frame, triangle = np.nonzero(broken[:, face_of])
    return r.guard.right_hand_side(len(a), frame, triangle,
                                   change[which[frame, face_of[triangle]]])


def refined_frames(refinement: Refinement, source_frames, performed, skeleton_pose=None
                   ) -> np.ndarray:
    """The output's frames `performed` (F, n_output_input, 3: the cage
    result) refined so that each output triangle deforms as its source
    triangle does in `source_frames` (F, n_source_input, 3), the source
    performing the same motion, and seated on the output's posed skeleton
    `skeleton_pose` when given (a seqmorph.motion.motion.Pose: positions
    (F, J, 3), frames (F, J, 3, 3); see the module docstring). Frames are
    refined REFINE_CHUNK at a time."""
    r = refinement
    source = r.source.weld.merge(np.asarray(source_frames, dtype=np.float64))
    cage = r.placement.apply(r.output.weld.merge(np.asarray(performed, dtype=np.float64)))
    count = len(cage)
    pose = None
    if r.seat is not None and skeleton_pose is not None:
        shape = (count, len(r.output.rig))
        positions = as_float64(skeleton_pose.positions, "skeleton_pose.positions")
        frames = as_float64(skeleton_pose.frames, "skeleton_pose.frames")
        check_shape(positions, "skeleton_pose.positions", shape + (3,))
        check_shape(frames, "skeleton_pose.frames", shape + (3, 3))
        if not (np.isfinite(positions).all() and np.isfinite(frames).all()):
            raise ArgumentError("skeleton_pose: contains NaN or infinite values")
        pose = (r.placement.apply(positions), frames @ r.placement.rotation.T)
    solved = np.empty_like(cage)
    for start in range(0, count, REFINE_CHUNK):
        block = slice(start, start + REFINE_CHUNK)
        solved[block] = _refined_block(r, source[block], cage[block],
                                       None if pose is None else (pose[0][block], pose[1][block]))
    return r.output.weld.spread(r.placement.inverse().apply(solved))


def _refined_block(r: Refinement, source: np.ndarray, cage: np.ndarray, pose) -> np.ndarray:
    """refined_frames for a block of frames: the welded source (F, n_s, 3),
    the placed cage result (F, n, 3) and the placed posed skeleton
    (positions, frames) or None; placed, welded output frames."""
    corners = _corners(source, r.faces)
    normals = _scaled_normals(*corners)
    lengths = _edge_lengths(*corners)
    size = lengths.sum(axis=(1, 2)) / max(r.lending[1].sum(), 1e-300)  # the frame's
    rhs = (r.edges.times(side_by_side(source)) + r.normals.times(side_by_side(normals)) +
           r.guard.anchor * side_by_side(cage) +
           _bounded_stretch(r, corners, normals, lengths, size))
    solved = r.guard.factor.solve(rhs).reshape(len(rhs), len(cage), 3).transpose(1, 0, 2)
    if pose is None:
        return r.guard.guarded(solved, size)[0]
    # seated, guarded, seated again: the guard moves joints a little, and a seating
    # round after it puts them back (it moves the mesh smoothly and strains few edges)
    solved = seat_mesh(r.seat, r.output.skeleton, solved, *pose)
    return seat_mesh(r.seat, r.output.skeleton, r.guard.guarded(solved, size)[0], *pose)
