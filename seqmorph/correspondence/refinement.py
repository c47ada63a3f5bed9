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
every vertex is held, by ANCHOR of the Laplacian's mean diagonal). It only
has to fix the translation the gradients leave free, and it is kept that
weak: bending a long limb or a tail costs the gradient term little, so a
heavier anchor (1e-3 was tried) held the limbs near the cage result's
bends and the refinement lost the very rotations it is for (a tail that
should curl round the body stayed out). At ANCHOR a source turned and
scaled as a whole gives the output turned and scaled to 3e-5 of its size.

The gradients fix the shape but leave short bones free to drift: on a
lion performing a cat's poses the joints read off the refined mesh turned
7.5 degrees from the cat's on average. Given the posed skeleton, the
refined mesh is seated on it: its joints read off the mesh (section
centroids, tip-region means) are moved onto the posed ones, and every
bone's own piece of the mesh is turned about its bone as the posed frame
is (seqmorph.skeleton.frames.twist_past: the twist Binding.pose reads), by
the least change of the solve's energy, X = X0 + M^-1 A^T (A M^-1 A^T)^-1
(goal - A X0), A the joints' reading as a linear map with the rest
sections' length weights held (Skeleton.reading_rows) and the twists'
gradients, twice as the lengths and turns move (the stretch guard, below,
between the two).
M^-1 of the joints' rows costs one solve per joint, once; a twist's
gradient is a fixed field (the piece's rest points) turned by a per-frame
3x3, so its M^-1 is three solves per piece, once (Seat); a frame, one
small dense system. Where the gradients already put the joints there (a
sequence refined onto its own mesh) nothing moves. A compatible mesh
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
output triangle the source keeps whole (a thin lion triangle at the join
of leg and chest, where the cat's are many and small, went to 0.05 of its
length). The stretch guard (_guarded) finds the output triangles whose
edges stretch past GUARD_LIMIT or shrink below its inverse, both times the
frame's size, and moves each one's target gradient by GUARD_GAIN times
what its nearest bounded gradient misses (keeping the turn, clipping the
stretch), re-solving only the frames that have such triangles; GUARD_ROUNDS
times, so a triangle its neighbours still hold out is asked for more. A
frame's check is one pass over its edges (seqmorph.geometry.kernels.
edges_beyond), a round a solve of the frames concerned. It runs between
the two seating steps, so the joints it moves are seated again. Edges past
2x / below 0.5x, cat -> lion 1.29 -> 0.058 % (its own poses: 2.55 %),
horse -> lion 0.24 -> 0.008 %; the worst edge 13.8x -> 2.4x and 54x ->
2.2x; pose fidelity and round trips as before (cat 0.414 -> 0.422 %,
horse 0.493 -> 0.499 %: where the sources themselves fold, the lion
folds less, so the returned source does too). Gain 2 because a triangle
moves less than its target does, its neighbours holding it: with gain 1,
three rounds left cat -> lion at 0.218 %.

A source gradient is a turn in the source's world: the output triangles
take it where they stand in the source's frame, so an output that faces
another way (or is in other units) is refined placed into the source's
frame (`placement`, seqmorph.motion.placement) and given back in its own.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import as_float64, check_shape
from ..cage.binding import Binding
from ..errors import MeshError
from ..geometry.kernels import TriangleTree, edges_beyond
from ..geometry.similarity import Similarity
from ..geometry.sparse import CholeskyFactor, SparseRows
from ..geometry.triangles import face_edges, faces_around, shape_quality
from ..skeleton.frames import TWIST_STEP, joint_axes, twist_past

__all__ = ["Refinement", "prepare_refinement", "face_correspondence", "refined_frames", "ANCHOR"]

ANCHOR = 1e-8  # weight of the cage result, of the Laplacian's mean diagonal (see above)
SLIVER = 0.05  # shape quality below which a source triangle lends no gradient
STRETCH_LIMIT = 2.0  # a source triangle's stretch past which it is bounded (see above)
GUARD_LIMIT = 1.9  # output stretch past which a triangle is pulled back (see above)
GUARD_ROUNDS = 3  # the guard's rounds per seating step (see above)
GUARD_GAIN = 2.0  # how much of a triangle's miss each guard round asks for (see above)
REFINE_CHUNK = 64  # frames refined at once: bounds the per-frame arrays' memory


@dataclasses.dataclass
class Refinement:
    """The per-pair part of the refinement of one output mesh driven by the
    source, everything that does not change from frame to frame: the
    right-hand side of each frame is `edges` times the source's (welded)
    positions plus `normals` times the scaled normals of the source
    triangles `faces` (both sparse, rows by output vertex: see
    refined_frames), plus the anchor's weight times the cage result; the
    factored system; the placement of the output's frame in the source's."""

    source: Binding
    output: Binding
    faces: np.ndarray
    edges: SparseRows
    normals: SparseRows
    factor: CholeskyFactor
    anchor: float
    placement: Similarity
    seat: Seat | None  # None when the output is not seated
    strain: Strain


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


def _vertex_gradients(vertices: np.ndarray, faces: np.ndarray):
    """Per triangle the gradients (m, 3 corners, 3) of its three hat
    functions, its area (m,) and its plane's projector (m, 3, 3)."""
    p = vertices[faces]                                      # (m, 3, 3)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    double = np.linalg.norm(normal, axis=1)
    unit = normal / np.maximum(double, 1e-300)[:, None]
    # grad of corner k's hat = (unit x opposite edge) / (2 area)
    opposite = np.stack([p[:, 2] - p[:, 1], p[:, 0] - p[:, 2], p[:, 1] - p[:, 0]], axis=1)
    gradients = np.cross(unit[:, None], opposite) / np.maximum(double, 1e-300)[:, None, None]
    projectors = np.eye(3) - unit[:, :, None] * unit[:, None, :]
    return gradients, 0.5 * double, projectors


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
    gradients, areas, projectors = _vertex_gradients(ov, of)
    weighted = areas[:, None, None] * gradients @ projectors             # (t, 3, 3)
    k = weighted @ np.swapaxes(inverse[face_of], -1, -2)
    # Corner (t, i): K[t, i, 0] (x_b - x_a) + K[t, i, 1] (x_c - x_a) + K[t, i, 2] n.
    # (t, output corner, source corner a, b, c): rows, columns and values.
    rows = np.repeat(of[:, :, None], 3, axis=2)
    columns = np.broadcast_to(corners[:, None, :], rows.shape)
    values = np.stack([-(k[:, :, 0] + k[:, :, 1]), k[:, :, 0], k[:, :, 1]], axis=2)
    edge_rows = SparseRows((rows.ravel(), columns.ravel(), values.ravel(), (len(ov), len(sv))))
    normal_rows = SparseRows((of.ravel(), np.repeat(face_of, 3), k[:, :, 2].ravel(),
                              (len(ov), len(used))))
    # The cotangent Laplacian: sum over triangles of area * grad_a . grad_b.
    block = areas[:, None, None] * np.einsum("tai,tbi->tab", gradients, gradients)
    lap_rows = np.repeat(of, 3, axis=1).ravel()
    lap_cols = np.tile(of, (1, 3)).ravel()
    same = lap_rows == lap_cols
    diagonal = np.bincount(lap_rows[same], block.reshape(-1)[same], len(ov))
    weight = anchor * float(diagonal.mean())
    matrix = (np.concatenate([lap_rows, np.arange(len(ov))]),
              np.concatenate([lap_cols, np.arange(len(ov))]),
              np.concatenate([block.ravel(), np.full(len(ov), weight)]), (len(ov), len(ov)))
    factor = CholeskyFactor.spd(matrix)
    return Refinement(source, output, sf[used], edge_rows, normal_rows, factor, weight, placement,
                      _seat(output, factor, placement),
                      Strain(inverse, _edge_lengths(*_corners(sv, sf[used])), face_of, weighted,
                             gradients, *_sides(ov, of)))


def _edge_lengths(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """The lengths (..., m, 3) of the edges ab, bc, ca of triangles of corners (..., m, 3)."""
    sides = np.stack([b - a, c - b, a - c], axis=-2)
    return np.sqrt(np.einsum("...i,...i->...", sides, sides))


def _sides(vertices: np.ndarray, faces: np.ndarray) -> tuple:
    """The mesh's edges (e, 2) int32, each edge's triangles (faces_around
    of the triangles' sides) and the edges' squared lengths (e,)."""
    pairs, sides = face_edges(faces, len(vertices))
    along = vertices[pairs[:, 1]] - vertices[pairs[:, 0]]
    return (pairs.astype(np.int32), faces_around(sides, len(pairs)),
            np.einsum("ei,ei->e", along, along))


@dataclasses.dataclass
class Strain:
    """What bounding stretch needs, fixed for the pair: of the source
    triangles r.faces, R^-1 (u, 3, 3) (their gradients' rest part) and rest
    edge lengths (u, 3); of the output's triangles, each one's source
    triangle (an index into r.faces, (t,)), area grad P (t, 3, 3) (a target
    gradient's map onto its corners' right-hand side), its hat functions'
    gradients (t, 3, 3) and its rest edge lengths (t, 3), placed."""

    source_inverse: np.ndarray
    source_lengths: np.ndarray
    face_of: np.ndarray
    weighted: np.ndarray
    output_gradients: np.ndarray
    edges: np.ndarray
    edge_faces: tuple
    edge_squares: np.ndarray


@dataclasses.dataclass
class Seat:
    """What seating a refined output on its posed skeleton needs, fixed for
    the pair (see the module docstring), in the placed output's frame:
    the section and end joints of J's rows, Z = M^-1 J^T (n, K) and J Z
    (K, K); for each bone with a piece of the mesh of its own (Binding.
    bone_pieces), its joint, its vertices, their rest positions about
    their centroid a (k, 3), the joint's rest v, and Y = M^-1 of the
    three fields a_x, a_y, a_z on the piece (n, 3), with J Y (K, 3) and
    the pieces' products P_st = a_s^T Y_t[piece s] (T, T, 3, 3): a twist's
    gradient is the field C_t a on its piece (seqmorph.skeleton.frames.
    twist_past), so M^-1 of it is Y_t C_t^T and every product of the
    frame's system follows from these."""

    joints: list[int]
    spread: np.ndarray
    gram: np.ndarray
    twisting: list[int]
    pieces: list[np.ndarray]
    rests: list[np.ndarray]
    rest_v: np.ndarray
    twist_spread: np.ndarray   # (n, T, 3)
    twist_cross: np.ndarray    # (K, T, 3)
    twist_gram: np.ndarray     # (T, T, 3, 3)


def _seat(output: Binding, factor: CholeskyFactor, placement: Similarity) -> Seat | None:
    """The Seat of an output on its own skeleton; None otherwise."""
    if not output.own_skeleton:
        return None
    placed = placement.apply(output.vertices)
    (rows, cols, values, shape), joints = output.skeleton.reading_rows(placed)
    if shape[0] == 0:
        return None
    reading = SparseRows((rows, cols, values, shape))
    transposed = np.zeros((shape[1], shape[0]))
    np.add.at(transposed, (cols, rows), values)
    spread = factor.solve(transposed)
    gram = reading.times(spread)
    found = output.twisting_pieces()
    twisting, pieces = [j for j, _ in found], [ids for _, ids in found]
    rests = [placed[ids] - placed[ids].mean(axis=0) for ids in pieces]
    fields = np.zeros((len(placed), len(pieces), 3))
    for t, (ids, rest) in enumerate(zip(pieces, rests)):
        fields[ids, t] = rest
    twist_spread = fields.copy()                                      # nothing to solve for
    if pieces:
        twist_spread = factor.solve(fields.reshape(len(placed), -1)).reshape(fields.shape)
    products = np.array([[rest.T @ twist_spread[ids, t] for t in range(len(pieces))]
                         for ids, rest in zip(pieces, rests)]).reshape(len(pieces), len(pieces),
                                                                        3, 3)
    cross = np.zeros((len(joints), len(pieces), 3))
    if pieces:
        cross = reading.times(twist_spread.reshape(len(placed), -1)).reshape(cross.shape)
    rest_v = placement.rotation @ output.rest_pose[1][twisting, 1].T
    return Seat(joints, spread, gram + 1e-12 * np.trace(gram) / len(gram) * np.eye(len(gram)),
                twisting, pieces, rests, rest_v.T, twist_spread, cross, products)


def _seated(seat: Seat, skeleton, solved: np.ndarray, positions: np.ndarray,
            frames: np.ndarray) -> np.ndarray:
    """Refined frames `solved` (F, n, 3), placed, moved by the least change
    of the solve's energy that puts their section and end joints on the
    posed `positions` (F, J, 3) and turns every bone's piece about its
    bone as the posed `frames` (F, J, 3, 3) do, all placed: one linearized
    step (_refined_block takes two, as the section lengths and the pieces'
    turns move)."""
    count, k, t = len(solved), len(seat.joints), len(seat.twisting)
    wanted = skeleton.wanted_centres(positions, seat.joints)                   # (F, K, 3)
    bones = joint_axes(positions, skeleton.rig)[:, seat.twisting]             # (F, T, 3)
    goals = frames[:, seat.twisting, 1]                                       # (F, T, 3)
    eye = np.eye(3)
    miss = wanted - skeleton.read_centres(solved, seat.joints)                 # (F, K, 3)
    excess, couplings = np.zeros((count, t)), np.zeros((count, t, 3, 3))
    for i, (ids, rest) in enumerate(zip(seat.pieces, seat.rests)):
        excess[:, i], couplings[:, i] = twist_past(rest, solved[:, ids], seat.rest_v[i],
                                                   bones[:, i], goals[:, i])
    # J M^-1 G_t = (J Y_t) C_t^T; <G_s, M^-1 G_t> = trace(C_s P_st C_t^T)
    cross = np.einsum("ktp,ftdp->fkdt", seat.twist_cross, couplings).reshape(count, 3 * k, t)
    system = np.zeros((count, 3 * k + t, 3 * k + t))
    system[:, :3 * k, :3 * k] = np.kron(seat.gram, eye)
    system[:, :3 * k, 3 * k:] = cross
    system[:, 3 * k:, :3 * k] = np.swapaxes(cross, 1, 2)
    twist_gram = np.einsum("fsdp,stpq,ftdq->fst", couplings, seat.twist_gram, couplings)
    diagonal = np.arange(t)
    twist_gram[:, diagonal, diagonal] += (1e-12 * np.trace(twist_gram, axis1=1, axis2=2) /
                                          max(t, 1))[:, None]
    system[:, 3 * k:, 3 * k:] = twist_gram
    rhs = np.concatenate([miss.reshape(count, 3 * k),
                          -np.clip(excess, -TWIST_STEP, TWIST_STEP)], axis=1)
    multipliers = np.linalg.solve(system, rhs[..., None])[..., 0]
    # the change Z L + sum_t Y_t C_t^T m_t, all frames side by side (n, 3F)
    turned = (couplings * multipliers[:, 3 * k:, None, None]).transpose(1, 3, 0, 2)
    change = (seat.spread @ multipliers[:, :3 * k].reshape(count, k, 3).transpose(1, 0, 2)
              .reshape(k, 3 * count) +
              seat.twist_spread.reshape(len(seat.spread), 3 * t) @
              turned.reshape(3 * t, 3 * count))
    return solved + change.reshape(len(change), count, 3).transpose(1, 0, 2)


def _bounded(gradients: np.ndarray, low: np.ndarray, high: np.ndarray) -> np.ndarray:
    """Gradients U s V^T (k, 3, 3) as U clip(s, low, high) V^T: the same
    turn with each singular value (stretch) within [low, high] (k,)."""
    left, spread, right = np.linalg.svd(gradients)
    return left @ (np.clip(spread, low[:, None], high[:, None])[..., None] * right)


def _scattered(r: Refinement, count: int, frame: np.ndarray, triangle: np.ndarray,
               change: np.ndarray) -> np.ndarray:
    """The right-hand side (n_output, 3 count) that changes output triangle
    triangle[i]'s target gradient by change[i] (k, 3, 3) in frame frame[i]:
    its corners get area grad P change^T."""
    added = np.einsum("tij,tdj->tid", r.strain.weighted[triangle], change)  # (k, corner, xyz)
    rows = r.output.faces[triangle][:, :, None].astype(np.int64)
    cells = rows * (3 * count) + 3 * frame[:, None, None] + np.arange(3)
    return np.bincount(cells.ravel(), added.ravel(),
                       len(r.output.vertices) * 3 * count).reshape(-1, 3 * count)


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
    strain, (a, b, c) = r.strain, corners
    ratio = lengths / np.maximum(strain.source_lengths, 1e-300)
    broken = ((ratio.max(axis=-1) > STRETCH_LIMIT * size[:, None]) |
              (ratio.min(axis=-1) < size[:, None] / STRETCH_LIMIT))
    if not broken.any():
        return np.zeros((len(r.output.vertices), 3 * len(a)))
    frame, face = np.nonzero(broken)
    edges = np.stack([b[frame, face] - a[frame, face], c[frame, face] - a[frame, face],
                      normals[frame, face]], axis=-1)
    gradient = edges @ strain.source_inverse[face]                          # (k, 3, 3)
    bounds = size[frame]
    change = _bounded(gradient, bounds / STRETCH_LIMIT, bounds * STRETCH_LIMIT) - gradient
    # the output triangles of each broken (frame, face)
    which = np.full(broken.shape, -1)
    which[frame, face] = np.arange(len(frame))
    frame, triangle = np.nonzero(broken[:, strain.face_of])
    return _scattered(r, len(a), frame, triangle, change[which[frame, strain.face_of[triangle]]])


def _guarded(r: Refinement, solved: np.ndarray, size: np.ndarray) -> np.ndarray:
    """Refined frames `solved` (F, n, 3), placed, with the output triangles
    whose edges stretch past GUARD_LIMIT times the frame's `size` (F,) (or
    shrink below its inverse) pulled back within it: GUARD_ROUNDS times,
    each such triangle's target gradient is moved by clip(D) - D, D its
    gradient now (_bounded), and the solve's response added, so a triangle
    that its neighbours hold out of bounds is asked again for more."""
    strain, count = r.strain, len(solved)
    positions = np.ascontiguousarray(solved.transpose(1, 0, 2))                 # (n, F, 3)
    rest = np.maximum(strain.edge_squares, 1e-300)
    start, faces_of = strain.edge_faces
    moving = np.arange(count)                 # the frames that can have changed
    for _ in range(GUARD_ROUNDS):
        bound = size[moving] ** 2
        edge, frame = edges_beyond(positions if len(moving) == count else positions[:, moving],
                                   strain.edges, rest, bound / GUARD_LIMIT ** 2,
                                   bound * GUARD_LIMIT ** 2)
        if not len(edge):
            break
        # the triangles of those edges, once per frame
        counts = start[edge + 1] - start[edge]
        within = np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts)
        keys = np.unique(np.repeat(frame, counts) * len(r.output.faces) +
                         faces_of[np.repeat(start[edge], counts) + within])
        frame, triangle = np.divmod(keys, len(r.output.faces))
        gradient = np.einsum("kvd,kvj->kdj",
                             positions[r.output.faces[triangle], moving[frame][:, None]],
                             strain.output_gradients[triangle])               # (k, 3, 3)
        bounds = size[moving[frame]]
        change = GUARD_GAIN * (_bounded(gradient, bounds / GUARD_LIMIT, bounds * GUARD_LIMIT) -
                               gradient)
        which, frame = np.unique(frame, return_inverse=True)       # solve only those frames
        moving = moving[which]
        moved = r.factor.solve(_scattered(r, len(moving), frame, triangle, change))
        for column, f in enumerate(moving):   # one frame at a time: a fancy += copies twice
            positions[:, f] += moved[:, 3 * column:3 * column + 3]
    return positions.transpose(1, 0, 2)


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
            raise ValueError("skeleton_pose: contains NaN or infinite values")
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
    def side_by_side(x: np.ndarray) -> np.ndarray:          # (F, k, 3) -> (k, 3F)
        return x.transpose(1, 0, 2).reshape(x.shape[1], -1)

    corners = _corners(source, r.faces)
    normals = _scaled_normals(*corners)
    lengths = _edge_lengths(*corners)
    size = lengths.sum(axis=(1, 2)) / max(r.strain.source_lengths.sum(), 1e-300)  # the frame's
    rhs = (r.edges.times(side_by_side(source)) + r.normals.times(side_by_side(normals)) +
           r.anchor * side_by_side(cage) + _bounded_stretch(r, corners, normals, lengths, size))
    solved = r.factor.solve(rhs).reshape(len(rhs), len(cage), 3).transpose(1, 0, 2)
    if pose is None:
        return _guarded(r, solved, size)
    # seated, guarded, seated again: the guard moves joints a little, and a seating
    # round after it puts them back (it moves the mesh smoothly and strains few edges)
    solved = _seated(r.seat, r.output.skeleton, solved, *pose)
    return _seated(r.seat, r.output.skeleton, _guarded(r, solved, size), *pose)
