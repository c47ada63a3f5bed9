"""Seating a performed cage so the mesh's joints sit on the skeleton that
posed it (issue 17: where the lost joint rotations went).

A skeleton performing a motion carries the source's joint turns exactly,
but the mesh that follows its cage does not put its joints there: the
joints read off it (cross-section centroids, tip-region means: seqmorph.
skeleton.joints) sit off the posed ones, most at short bones and bent
joints, where a cross-section's points take their weights from the cage
rings on both sides. On a lion performing a cat's poses the knee read off
the mesh lay 10-33 % of the thigh's length from the posed knee, and its
bone turned 17 degrees from the source's on average.

seat_cages changes each frame's cage by the least amount (in the sum of
squared cage-vertex moves) that puts every section and end joint read off
the reconstructed mesh on the posed one. A joint read off the mesh is
linear in the cage (mesh = W Q) but for the section's length weights;
those are taken from the cage as it stands and the change found again,
SEATING_ROUNDS times. A raised joint's centroid is seated where the
raise puts the joint on the posed one. Branch and virtual joints follow
their neighbours.

The same least change also turns every bone's own piece of the mesh
(Binding.bone_pieces) about its bone as the posed frame turns: a bone's
twist is read off its piece (Kabsch's fit, seqmorph.skeleton.frames.
region_frames), and with the joints seated alone the pieces still twisted
their own way, a blend of the cage rings at both ends of the bone weighted
by the other character's proportions: pose fidelity cat -> lion
1.71 / 9.6 degrees (mean / max; knee_l), horse -> lion 1.32 / 8.2
(ankle_l), nearly all of it twist about the seated bones. The twist is
linearised about the cage as it stands (twist_past: its gradient through
the piece's weights), one row per bone beside the joints' rows, found
again every round and taken at most TWIST_STEP a round: cat -> lion
0.33 / 4.3, horse -> lion 0.60 / 4.0, the rest at bones without a piece
of their own (a shoulder, which the branch meeting moves on purpose).
Edges stretched past 2x barely move (cat -> lion 1.28 -> 1.32 %, horse
-> lion 0.40 -> 0.40 %).

Only for a motion played on another mesh than the one it was read off: on
its own mesh a sequence gets its cage representation back exactly.

seat_mesh seats a mesh itself rather than its cage, where the mesh has
moved off what its cage makes (a refinement's solve, a stretch guard's
change: seqmorph.geometry.stretch_guard), by the least change in the
mesh's Poisson metric M, X = X0 + M^-1 A^T (A M^-1 A^T)^-1 (goal - A X0),
A the joints' reading as a linear map with the rest sections' length
weights held (Skeleton.reading_rows) and the twists' gradients; one step.
M^-1 of the joints' rows costs one solve per joint, once; a twist's
gradient is a fixed field (the piece's rest points) turned by a per-frame
3x3, so its M^-1 is three solves per piece, once (MeshSeat); a frame,
one small dense system. The least change in M moves the mesh smoothly:
after a stretch guard, seating the cage again (the guard's change held)
left cat -> lion 0.40 % of its edges past 2x / below 0.5x, seating the
mesh 0.34 % (both with the guard solved on the whole mesh).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .._arrays import side_by_side
from ..cage.binding import Binding
from ..cage.weights import used_columns
from ..geometry.cross_section import centroid_weights
from ..geometry.similarity import Similarity
from ..geometry.sparse import SparseRows
from ..skeleton.frames import TWIST_STEP, joint_axes, twist_past

__all__ = ["seat_cages", "MeshSeat", "mesh_seat", "seat_mesh", "own_mesh_seat"]

SEATING_ROUNDS = 2    # the second settles the length weights (0.03 % of the diagonal left)
SEATING_RIDGE = 1e-9  # of the mean diagonal of A A^T: two joints with one row stay solvable
MESH_SEAT_RIDGE = 1e-12  # the same, for seat_mesh's Gram matrices in the Poisson metric
SEATING_CHUNK = 64    # frames seated at once: bounds the (frames, rows, cage) arrays' memory


def _joint_rows(binding: Binding):
    """The section and end joints, in the order of their rows; the weights
    over the cage vertices of every section's points, stacked (k_all, c),
    with each section's slice and whether it is closed; the end joints'
    rows over the cage vertices (E, c)."""
    skeleton, w = binding.skeleton, binding.weights
    joints, points, slices, start = [], [], [], 0
    for j, s in skeleton.sections.items():
        points.append((1 - s.t)[:, None] * w[s.edges[:, 0]] + s.t[:, None] * w[s.edges[:, 1]])
        slices.append((slice(start, start + len(s.t)), s.closed))
        start += len(s.t)
        joints.append(j)
    joints += list(skeleton.regions)
    ends = np.array([w[region].mean(axis=0) for region in skeleton.regions.values()])
    return (joints, np.concatenate(points) if points else np.empty((0, w.shape[1])), slices,
            ends.reshape(len(skeleton.regions), w.shape[1]))


def _twist_pieces(binding: Binding) -> list[tuple]:
    """For each piece of Binding.twisting_pieces: the joint, the piece's
    rows of the weights (k, c), its rest points about their centroid
    (k, 3) and the joint's rest v, whose turn about the bone the piece
    shows."""
    rest_frames = binding.rest_pose[1]
    out = []
    for j, ids in binding.twisting_pieces():
        rest = binding.vertices[ids]
        out.append((j, binding.weights[ids], rest - rest.mean(axis=0), rest_frames[j, 1]))
    return out


def seat_cages(binding: Binding, pose, cages) -> np.ndarray:
    """`cages` (F, c, 3) of `binding` (bound on its own mesh) changed least
    so that the joints read off binding.reconstruct(result) sit at the
    posed skeleton's (pose.positions (F, J, 3)) and every bone's own piece
    of the mesh turns about its bone as its posed frame (pose.frames
    (F, J, 3, 3)) does (see the module docstring)."""
    joints, points, slices, ends = _joint_rows(binding)
    out = np.array(cages, dtype=np.float64)
    if not joints:
        return out
    positions = np.asarray(pose.positions, dtype=np.float64)
    wanted = binding.skeleton.wanted_centres(positions, joints)            # (F, K, 3)
    pieces = _twist_pieces(binding)
    twisting = [j for j, *_ in pieces]
    bones = joint_axes(positions, binding.rig)[:, twisting]                # (F, T, 3)
    goals = np.asarray(pose.frames, dtype=np.float64)[:, twisting, 1]      # (F, T, 3)
    for start in range(0, len(out), SEATING_CHUNK):
        block = slice(start, start + SEATING_CHUNK)
        out[block] = _seated(points, slices, ends, pieces, wanted[block], bones[block],
                             goals[block], out[block])
    return out


def _seated(points, slices, ends, pieces, wanted, bones, goals, cages) -> np.ndarray:
    """seat_cages for a block of frames: cages (F, c, 3) to the centres
    wanted (F, K, 3) and the pieces' twists about their bones (F, T, 3)
    to the posed v `goals` (F, T, 3). The least change dQ with
    a dQ = miss (every coordinate; a the joints' rows) and
    <G_t, dQ> = -excess_t (G_t the twist's gradient, seqmorph.skeleton.
    frames.twist_past, through the piece's weights) is
    dQ = a^T L + sum_t m_t G_t, the multipliers L (K, 3) and m (T,)
    from one system per frame."""
    out = cages.copy()
    end_rows = np.broadcast_to(ends, (len(out),) + ends.shape)
    frames, c = out.shape[:2]
    # each section's and each piece's rows on the cage vertices they use
    # (cage.weights.used_columns): the products with whole rows of the cage
    # were half of the seating's time (the tabby's walk: 36 of 80 ms)
    section_rows = [used_columns(points[part]) for part, _ in slices]
    piece_rows = [used_columns(weights) for _, weights, *_ in pieces]

    def placed(block, stacked):
        # a block's points in every frame (F, k, 3), of the cages side by side (c, 3F)
        used, rows = block
        return (rows @ stacked[used]).reshape(len(rows), frames, 3).transpose(1, 0, 2)

    for _ in range(SEATING_ROUNDS):
        stacked = side_by_side(out)
        centroid_rows = [centroid_weights(placed(block, stacked), closed)[:, None] @ points[part]
                         for block, (part, closed) in zip(section_rows, slices)]  # (F, 1, c)
        a = np.concatenate(centroid_rows + [end_rows], axis=1)              # (F, K, c)
        gradients = []
        if pieces:
            excess, couplings = twist_past([rest for _, _, rest, _ in pieces],
                                           [placed(block, stacked) for block in piece_rows],
                                           np.array([rest_v for *_, rest_v in pieces]), bones,
                                           goals)
        for t, ((_, _, rest, _), (used, rows)) in enumerate(zip(pieces, piece_rows)):
            along = rest @ np.swapaxes(couplings[:, t], 1, 2)                 # (F, k, 3)
            gradient = np.zeros((c, 3 * frames))
            gradient[used] = rows.T @ side_by_side(along)
            gradients.append(gradient)
        k, t = a.shape[1], len(pieces)
        g = np.zeros((frames, 0, 3 * c))                                     # (F, T, 3c)
        if pieces:
            g = (np.stack(gradients).reshape(t, c, frames, 3).transpose(2, 0, 1, 3)
                 .reshape(frames, t, 3 * c))
        a_g = a @ g.reshape(frames, t, c, 3).transpose(0, 2, 1, 3).reshape(frames, c, 3 * t)
        cross = a_g.reshape(frames, k, t, 3).transpose(0, 1, 3, 2).reshape(frames, 3 * k, t)
        system = np.zeros((frames, 3 * k + t, 3 * k + t))
        gram = _ridged(a @ np.swapaxes(a, 1, 2))                             # (F, K, K)
        for axis in range(3):  # the Gram once per coordinate: kron(gram, I3), written in place
            system[:, axis:3 * k:3, axis:3 * k:3] = gram
        system[:, :3 * k, 3 * k:] = cross
        system[:, 3 * k:, :3 * k] = np.swapaxes(cross, 1, 2)
        system[:, 3 * k:, 3 * k:] = _ridged(g @ np.swapaxes(g, 1, 2))
        miss = (wanted - a @ out).reshape(frames, 3 * k)
        turns = excess if pieces else miss[:, :0]
        rhs = np.concatenate([miss, -np.clip(turns, -TWIST_STEP, TWIST_STEP)], axis=1)
        solved = np.linalg.solve(system, rhs[..., None])[..., 0]
        out += (np.swapaxes(a, 1, 2) @ solved[:, :3 * k].reshape(frames, k, 3) +
                (solved[:, None, 3 * k:] @ g).reshape(frames, c, 3))
    return out


def _ridged(gram: np.ndarray, ridge: float = SEATING_RIDGE) -> np.ndarray:
    """A stack of Gram matrices (F, K, K) with `ridge` of their mean
    diagonal added, so rows that say nearly the same stay solvable."""
    out = gram.copy()
    diagonal = np.arange(out.shape[1])
    out[:, diagonal, diagonal] += (ridge * np.trace(gram, axis1=1, axis2=2) /
                                   max(gram.shape[1], 1))[:, None]
    return out


@dataclasses.dataclass
class MeshSeat:
    """What seating a mesh on its posed skeleton in its Poisson metric M
    needs (see the module docstring), fixed for the mesh, in its placed
    frame:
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


def mesh_seat(output: Binding, factor, placement: Similarity | None = None) -> MeshSeat | None:
    """The MeshSeat of `output` on its own skeleton (None otherwise) in the
    metric of `factor` (CholeskyFactor of M), the mesh placed by
    `placement` (none: as it stands)."""
    placement = Similarity.identity() if placement is None else placement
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
    return MeshSeat(joints, spread, _ridged(gram[None], MESH_SEAT_RIDGE)[0], twisting, pieces,
                    rests, rest_v.T, twist_spread, cross, products)


def seat_mesh(seat: MeshSeat, skeleton, solved: np.ndarray, positions: np.ndarray,
              frames: np.ndarray) -> np.ndarray:
    """Welded frames `solved` (F, n, 3), placed, moved by the least change
    in M that puts their section and end joints on the posed `positions`
    (F, J, 3) and turns every bone's piece about its bone as the posed
    `frames` (F, J, 3, 3) do, all placed: one linearized step."""
    count, k, t = len(solved), len(seat.joints), len(seat.twisting)
    wanted = skeleton.wanted_centres(positions, seat.joints)                   # (F, K, 3)
    bones = joint_axes(positions, skeleton.rig)[:, seat.twisting]             # (F, T, 3)
    goals = frames[:, seat.twisting, 1]                                       # (F, T, 3)
    eye = np.eye(3)
    miss = wanted - skeleton.read_centres(solved, seat.joints)                 # (F, K, 3)
    excess, couplings = np.zeros((count, t)), np.zeros((count, t, 3, 3))
    if t:
        excess, couplings = twist_past(seat.rests, [solved[:, ids] for ids in seat.pieces],
                                       np.asarray(seat.rest_v), bones, goals)
    # J M^-1 G_t = (J Y_t) C_t^T; <G_s, M^-1 G_t> = trace(C_s P_st C_t^T)
    cross = np.einsum("ktp,ftdp->fkdt", seat.twist_cross, couplings).reshape(count, 3 * k, t)
    system = np.zeros((count, 3 * k + t, 3 * k + t))
    system[:, :3 * k, :3 * k] = np.kron(seat.gram, eye)
    system[:, :3 * k, 3 * k:] = cross
    system[:, 3 * k:, :3 * k] = np.swapaxes(cross, 1, 2)
    system[:, 3 * k:, 3 * k:] = _ridged(np.einsum("fsdp,stpq,ftdq->fst", couplings,
                                                  seat.twist_gram, couplings), MESH_SEAT_RIDGE)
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


def own_mesh_seat(binding: Binding) -> MeshSeat | None:
    """The binding's MeshSeat in its stretch guard's Poisson metric, made
    once and kept with the binding (Binding.derived)."""
    if "mesh seat" not in binding.derived:
        binding.derived["mesh seat"] = mesh_seat(binding, binding.stretch_guard.factor)
    return binding.derived["mesh seat"]
