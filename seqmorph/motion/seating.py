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
"""
from __future__ import annotations

import numpy as np

from ..cage.binding import Binding
from ..geometry.cross_section import centroid_weights
from ..skeleton.frames import TWIST_STEP, joint_axes, twist_past

__all__ = ["seat_cages"]

SEATING_ROUNDS = 2    # the second settles the length weights (0.03 % of the diagonal left)
SEATING_RIDGE = 1e-9  # of the mean diagonal of A A^T: two joints with one row stay solvable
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
    frames = len(out)
    piece_rows = np.concatenate([points] + [weights for _, weights, *_ in pieces])
    piece_starts = np.cumsum([len(points)] + [len(rest) for _, _, rest, _ in pieces])
    for _ in range(SEATING_ROUNDS):
        # the sections' and the pieces' points, all frames side by side (k, 3F) in one product
        side_by_side = out.transpose(1, 0, 2).reshape(out.shape[1], 3 * frames)
        at = (piece_rows @ side_by_side).reshape(len(piece_rows), frames, 3).transpose(1, 0, 2)
        centroid_rows = [centroid_weights(at[:, part], closed)[:, None] @ points[part]
                         for part, closed in slices]                        # each (F, 1, c)
        a = np.concatenate(centroid_rows + [end_rows], axis=1)              # (F, K, c)
        excess, gradients = [], []
        for t, (_, weights, rest, rest_v) in enumerate(pieces):
            moved = at[:, piece_starts[t]:piece_starts[t + 1]]
            past, coupling = twist_past(rest, moved, rest_v, bones[:, t], goals[:, t])
            excess.append(past)
            along = rest @ np.swapaxes(coupling, 1, 2)                        # (F, k, 3)
            gradients.append(weights.T @ along.transpose(1, 0, 2).reshape(len(rest), 3 * frames))
        k, t, c = a.shape[1], len(pieces), out.shape[1]
        g = np.zeros((frames, 0, 3 * c))                                     # (F, T, 3c)
        if pieces:
            g = (np.stack(gradients).reshape(t, c, frames, 3).transpose(2, 0, 1, 3)
                 .reshape(frames, t, 3 * c))
        a_g = a @ g.reshape(frames, t, c, 3).transpose(0, 2, 1, 3).reshape(frames, c, 3 * t)
        cross = a_g.reshape(frames, k, t, 3).transpose(0, 1, 3, 2).reshape(frames, 3 * k, t)
        system = np.zeros((frames, 3 * k + t, 3 * k + t))
        system[:, :3 * k, :3 * k] = np.einsum("fkl,de->fkdle", _ridged(a @ np.swapaxes(a, 1, 2)),
                                              np.eye(3)).reshape(frames, 3 * k, 3 * k)
        system[:, :3 * k, 3 * k:] = cross
        system[:, 3 * k:, :3 * k] = np.swapaxes(cross, 1, 2)
        system[:, 3 * k:, 3 * k:] = _ridged(g @ np.swapaxes(g, 1, 2))
        miss = (wanted - a @ out).reshape(frames, 3 * k)
        turns = np.stack(excess, axis=1) if pieces else miss[:, :0]
        rhs = np.concatenate([miss, -np.clip(turns, -TWIST_STEP, TWIST_STEP)], axis=1)
        solved = np.linalg.solve(system, rhs[..., None])[..., 0]
        out += (np.swapaxes(a, 1, 2) @ solved[:, :3 * k].reshape(frames, k, 3) +
                (solved[:, None, 3 * k:] @ g).reshape(frames, c, 3))
    return out


def _ridged(gram: np.ndarray) -> np.ndarray:
    """A stack of Gram matrices (F, K, K) with SEATING_RIDGE of their mean
    diagonal added, so rows that say nearly the same stay solvable."""
    out = gram.copy()
    diagonal = np.arange(out.shape[1])
    out[:, diagonal, diagonal] += (SEATING_RIDGE * np.trace(gram, axis1=1, axis2=2) /
                                   max(gram.shape[1], 1))[:, None]
    return out
