"""Motions: what a mesh sequence does, independent of the mesh that does it
(DESIGN.md steps 6 and 8, paper Secs. 3.4-3.5).

Frames are stored as rows (u, v, w): F @ p gives the local coordinates of a
world vector p, F.T @ c the world vector of local coordinates c.

A Motion holds, per frame:

- turns (F, J, 3, 3): each joint's rotation from its rest frame A_i to its
  deformed frame B_i in the world, B_i^T A_i (DESIGN.md step 6's R_i),
  written in the coordinates of the character's rest ground frame G (root
  forward, up, side: ground_frames): G B_i^T A_i G^T. A skeleton with rest
  frames C_i and ground frame H performs it with the same world rotation in
  its own ground frame, R = H^T turns H, D_i = C_i R^T: every bone turns
  about the same body axes by the same angle as the source's, as
  deformation transfer copies each triangle's rotation, and a character
  facing another way turns about its own axes. (Turns taken relative to
  each joint's own rest frame, B_i A_i^T C_i, differ from these wherever
  the two rest poses hold a bone differently: `seqmorph.pose_fidelity`
  cat -> lion 9.0 degrees mean with those, 3.8 with these; horse -> lion
  8.2 and 3.5; 2.2 and 2.4 with the cages seated as well; 1.8 and 2.0 with
  the bones meeting at the branches too (below), a bone in its parent's
  region turning as its parent (seqmorph.skeleton.frames.region_frames)
  and the lion's knee marker lowered.)
- stretch (F, J): each bone's length over its rest length. Joints are
  centroids of cross-sections, not rigid bones, and a branch joint is the
  mean of its neighbours (a galloping horse's pelvis-to-spine distance
  varies by a third): a skeleton performing the motion stretches its own
  rest bones as much, which keeps its proportions (DESIGN.md says "keep the
  target's bone lengths"; copying the stretch also gives a sequence's
  skeleton back exactly on its own mesh). At a branch joint, which a mesh
  gives as the mean of its neighbours, bones of other proportions turned
  as the source's do not meet at that mean: what is left over is spread
  over the branch's bones, a change along a bone costing
  BRANCH_LENGTH_COST of one across it (_meet_at_branches), so each bone
  keeps its direction and the joints read off the performing mesh turn
  as the source's.
- travel (F, 3): the root's displacement from rest in the ground frame
  (level forward, up, side; see ground_frame) over the skeleton size, so
  travel stays level, a bob vertical, and a bigger animal strides further.
- cage (F, c, 3): each cage vertex's change of offset from its joint, in the
  joint's frame, over its local size (its ring's radius; seqmorph.cage.
  build.vertex_scales): the paper's T_vk (Eq. 2), read as a translation in
  the deformed joint frame, made relative so that a thicker limb bulges
  more. Over the ring's size, not the vertex's own distance from its
  joint: a root ring's inner vertex lies close to its branch joint, and a
  change over that small distance, times another character's, would throw
  the vertex far. Softly bounded by CHANGE_LIMIT ring sizes: a bulge is a
  fraction of one (at most 0.5 on the synthetic characters), while cage
  vertices that the mesh holds only weakly swing by up to seven in real
  captures (a horse's gallop, a dancer's skirt); played on another
  character, those swings were its flaps and sheets (horse -> lion: 1.3 %
  of edges stretched past 2x unbounded, 0.3 % bounded). On the mesh the
  motion was read off (Motion.origin) they play unbounded.
- ring_turns (F, J, 3, 3): the turn of each joint's cage ring about its
  centre, in the joint's frame, for a joint whose bone has no piece of the
  mesh of its own (Binding.own_pieces: a shoulder, a hip, the neck, the
  tail's root), the identity elsewhere; the cage changes of those rings are
  what is left beside the turn. Such a joint's frame follows the trunk, and
  its ring, at the cross-section where the limb leaves the trunk, tilts
  part of the way the limb turns: a raised arm tilts the shoulder's ring
  by tens of degrees. Read as a change of offset, that tilt was most of a
  ring size and the bound above cut it, so the limb turned less on
  another character (samba -> walker: the raised left arm's elbow_l 41
  degrees off). A turn is carried whole, as a turn: it cannot throw a
  vertex far. The turn is the Kabsch fit of the ring's vertices, laid on
  the path from no turn to the limb's turn relative to the joint at the
  fraction it reaches (between 0 and 1), which keeps a ring that the mesh
  holds only loosely (a thin tail's root) from reading a wild turn (the
  fit alone: cat -> lion tail_2 30 degrees off). Measured (cage result,
  pose fidelity mean / max degrees): cat -> lion 1.72 / 12.0 -> 1.70 / 9.6,
  horse -> lion 1.58 / 9.1 -> 1.32 / 8.2, samba -> walker 2.04 / 41.1 ->
  1.68 / 15.8; every ring turned so, instead of these only: cat -> lion
  1.84 / 19.1.

motion_of() reads a Motion off a bound sequence, perform() plays it on a
binding (its cages seated so the mesh's joints sit on the posed skeleton,
seqmorph.motion.seating), sample()/mix() resample and blend Motions for
time warping.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import ArgumentError
from ..cage.binding import Binding, checked_frames, extract_cages
from ..cage.build import vertex_scales
from ..geometry.kernels import cage_deform
from ..geometry.rotations import matrices, quaternions, slerp
from ..skeleton.frames import kabsch, root_reference
from ..skeleton.joints import BRANCH, END, SECTION, neighbours, skeleton_size
from ..skeleton.rig import Rig
from .seating import own_mesh_seat, seat_cages, seat_mesh

__all__ = ["Motion", "Pose", "motion_of", "pose_of", "cages_of", "perform", "ground_frames",
           "rest_ground_frame", "ground_turns", "sample", "mix"]

CHANGE_LIMIT = 0.5  # ring sizes a cage vertex's change is softly bounded by (see above)
# What a bone's change of length costs beside a change across it, where a
# branch's bones are made to meet at its mean (_meet_at_branches). Measured
# (pose fidelity mean, cat / horse -> lion, cage result; horse round trip via
# the lion): 1.0 (spread evenly) 2.02 / 2.32 deg, 0.60 %; 0.5: 1.94 / 2.22,
# 0.62 %; 0.1: 1.83 / 2.06, 0.73 %: lengths changed that much come back
# changed again on the way home.
BRANCH_LENGTH_COST = 0.5
# Times a performed frame the stretch guard changed is seated on the mesh,
# each but the last guarded again after it (see perform).
SEATINGS = 3


@dataclasses.dataclass
class Motion:
    """turns (F, J, 3, 3), stretch (F, J), travel (F, 3), cage (F, c, 3),
    ring_turns (F, J, 3, 3): see the module docstring. origin: the Binding
    the motion was read off (None for a mix of two); on its own mesh its
    cage changes play unbounded, which gives the sequence's cage
    representation back."""

    turns: np.ndarray
    stretch: np.ndarray
    travel: np.ndarray
    cage: np.ndarray
    ring_turns: np.ndarray
    origin: Binding | None = dataclasses.field(default=None, repr=False, compare=False)

    def __len__(self) -> int:
        return len(self.turns)


@dataclasses.dataclass
class Pose:
    """A skeleton sequence: joint positions (F, J, 3), frames (F, J, 3, 3)."""

    positions: np.ndarray
    frames: np.ndarray


def _flat_unit(x: np.ndarray, up: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    flat = x - np.einsum("...i,i->...", x, up)[..., None] * up
    length = np.linalg.norm(flat, axis=-1)
    return flat / np.maximum(length, 1e-300)[..., None], length


def ground_frames(root_frames: np.ndarray, up) -> np.ndarray:
    """Rows (forward, up, side) (..., 3, 3) of a character's ground frame from
    its root frames (..., 3, 3): the root's u laid flat, or its v where u is
    within 30 degrees of up (an upright trunk)."""
    up = np.asarray(up, dtype=np.float64) / np.linalg.norm(up)
    forward_u, length_u = _flat_unit(root_frames[..., 0, :], up)
    forward_v, _ = _flat_unit(root_frames[..., 1, :], up)
    forward = np.where((length_u > 0.5)[..., None], forward_u, forward_v)
    up = np.broadcast_to(up, forward.shape)
    return np.stack([forward, up, np.cross(forward, up)], axis=-2)


def joint_ground_frames(joints: np.ndarray, rig: Rig) -> np.ndarray:
    """Ground frames (F, 3, 3) of skeleton sequences (F, J, 3) alone (no
    markers): the root's u points to its first child, v as partition frames
    choose it."""
    root = rig.root
    u = joints[:, rig.children(root)[0]] - joints[:, root]
    u /= np.linalg.norm(u, axis=-1, keepdims=True)
    v = root_reference(u, joints, rig, rig.up)
    return ground_frames(np.stack([u, v], axis=-2), rig.up)


def _bones(rig: Rig) -> np.ndarray:
    return np.flatnonzero(rig.parents >= 0)


def rest_ground_frame(binding: Binding) -> np.ndarray:
    """The bound mesh's ground frame (3, 3) at rest (ground_frames of its
    root's rest frame): the coordinates turns are written in."""
    return ground_frames(binding.rest_pose[1][binding.rig.root], binding.rig.up)


def ground_turns(binding: Binding, joint_frames: np.ndarray) -> np.ndarray:
    """Each joint's rotation (..., J, 3, 3) from its rest frame A to its
    frame B in `joint_frames` (..., J, 3, 3), in the world, B^T A, written
    in the rest ground frame G's coordinates: G B^T A G^T (see the module
    docstring)."""
    ground = rest_ground_frame(binding)
    return ground @ np.swapaxes(joint_frames, -1, -2) @ binding.rest_pose[1] @ ground.T


def _cage_offsets(binding: Binding, cages, positions, frames) -> np.ndarray:
    """Each cage vertex's offset from its joint in that joint's frame."""
    j = binding.cage.joint
    return np.einsum("...cab,...cb->...ca", frames[..., j, :, :], cages - positions[..., j, :])


def motion_of(binding: Binding, frames, cages: np.ndarray | None = None,
              pose: tuple[np.ndarray, np.ndarray] | None = None) -> Motion:
    """The Motion of a sequence `frames` (F, n, 3) of the bound mesh; its
    cage sequence is extracted unless given, and its pose, binding.pose(
    frames), found unless given."""
    frames = checked_frames(binding, frames)
    positions, joint_frames = binding.pose(frames) if pose is None else pose
    if cages is None:
        cages = extract_cages(binding, frames, (positions, joint_frames))
    rest_positions, rest_frames = binding.rest_pose
    rig = binding.rig
    bones = _bones(rig)
    root = rig.root
    ground = rest_ground_frame(binding)
    turns = ground_turns(binding, joint_frames)
    stretch = np.ones(positions.shape[:2])
    stretch[:, bones] = (np.linalg.norm(positions[:, bones] - positions[:, rig.parents[bones]],
                                        axis=-1) /
                         np.linalg.norm(rest_positions[bones] -
                                        rest_positions[rig.parents[bones]], axis=-1))
    travel = ((positions[:, root] - rest_positions[root]) @ ground.T /
              skeleton_size(rest_positions, rig))
    rest_offsets = _cage_offsets(binding, binding.cage.vertices, rest_positions, rest_frames)
    offsets = _cage_offsets(binding, cages, positions, joint_frames)
    ring_turns = _ring_turns(binding, joint_frames, rest_offsets, offsets)
    change = ((offsets - rest_offsets - _ring_shifts(binding.cage, rest_offsets, ring_turns)) /
              vertex_scales(binding.cage)[:, None])
    return Motion(turns, stretch, travel, change, ring_turns, binding)


def _ring_turns(binding: Binding, joint_frames: np.ndarray, rest_offsets: np.ndarray,
                offsets: np.ndarray) -> np.ndarray:
    """ring_turns (F, J, 3, 3) of a sequence (see the module docstring):
    joint frames (F, J, 3, 3), the cage's offsets in them at rest (c, 3)
    and in every frame (F, c, 3)."""
    rig, rest_frames = binding.rig, binding.rest_pose[1]
    out = np.broadcast_to(np.eye(3), joint_frames.shape).copy()
    own = binding.own_pieces
    for j, ring in binding.cage.rings.items():
        children = rig.children(j)
        if own[j] or len(children) != 1:
            continue
        fitted = quaternions(kabsch(rest_offsets[ring], offsets[:, ring]))
        # the child's turn relative to the joint, in the joint's frame
        turn = np.swapaxes(joint_frames[:, j], -1, -2) @ rest_frames[j]
        child = np.swapaxes(joint_frames[:, children[0]], -1, -2) @ rest_frames[children[0]]
        limb = quaternions(rest_frames[j] @ np.swapaxes(turn, -1, -2) @ child @ rest_frames[j].T)
        fitted, limb = (q * np.where(q[..., :1] < 0, -1.0, 1.0) for q in (fitted, limb))
        half_angle = np.arccos(np.clip(limb[..., 0], -1.0, 1.0))
        axis = limb[..., 1:] / np.maximum(np.sin(half_angle), 1e-12)[..., None]
        reached = np.arctan2(np.einsum("fi,fi->f", fitted[..., 1:], axis), fitted[..., 0])
        fraction = np.clip(reached / np.maximum(half_angle, 1e-12), 0.0, 1.0)
        out[:, j] = matrices(slerp(np.broadcast_to([1.0, 0.0, 0.0, 0.0], limb.shape), limb,
                                   fraction))
    return out


def _ring_shifts(cage, rest_offsets: np.ndarray, ring_turns: np.ndarray) -> np.ndarray:
    """How far (F, c, 3) each ring vertex moves in its joint's frame as its
    ring turns about its centre by ring_turns (F, J, 3, 3); 0 elsewhere."""
    shifts = np.zeros(ring_turns.shape[:1] + rest_offsets.shape)
    for j, ring in cage.rings.items():
        spokes = rest_offsets[ring] - rest_offsets[ring].mean(axis=0)
        shifts[:, ring] = np.einsum("fab,kb->fka", ring_turns[:, j], spokes) - spokes
    return shifts


def _bounded(change: np.ndarray, limit: float) -> np.ndarray:
    """Each change vector (..., 3) shortened to limit tanh(|c| / limit):
    small ones kept, none longer than `limit`."""
    length = np.linalg.norm(change, axis=-1, keepdims=True)
    scale = np.where(length > 0, limit * np.tanh(length / limit) / np.maximum(length, 1e-300), 1.0)
    return change * scale


def pose_of(binding: Binding, motion: Motion) -> Pose:
    """The bound mesh's own skeleton performing `motion`: frames D = C R^T
    (R the motion's turns in this skeleton's ground frame), bones laid from
    the root down with the bound skeleton's rest lengths stretched as in
    the motion, the root carried along its ground frame."""
    rig = binding.rig
    rest_positions, rest_frames = binding.rest_pose
    root = rig.root
    ground = rest_ground_frame(binding)
    world = ground.T @ motion.turns @ ground
    frames = rest_frames @ np.swapaxes(world, -1, -2)
    bones = np.zeros((len(motion), len(rig), 3))
    for j, parent in enumerate(rig.parents):
        if parent >= 0:
            length = np.linalg.norm(rest_positions[j] - rest_positions[parent])
            bones[:, j] = (length * motion.stretch[:, j])[:, None] * frames[:, j, 0]
    bones = _meet_at_branches(binding, bones)
    positions = np.empty((len(motion), len(rig), 3))
    positions[:, root] = (rest_positions[root] +
                          skeleton_size(rest_positions, rig) * motion.travel @ ground)
    for j, parent in enumerate(rig.parents):  # parents come before children
        if parent >= 0:
            positions[:, j] = positions[:, parent] + bones[:, j]
    return Pose(positions, frames)


def _meet_at_branches(binding: Binding, bones: np.ndarray) -> np.ndarray:
    """Bone vectors (F, J, 3) (joint j's from its parent) changed so that
    each branch joint lies at the mean of its section and end neighbours,
    as a mesh gives it: the changes d_k of the branch's bones (as vectors
    from the branch, o_k) minimise sum d_k^T W_k d_k with sum (o_k + d_k)
    = 0, W_k = BRANCH_LENGTH_COST along o_k and 1 across it, so
    d_k = -W_k^-1 (sum_i W_i^-1)^-1 sum_i o_i."""
    rig, kinds = binding.rig, binding.skeleton.kinds
    out = bones.copy()
    for b, kind in enumerate(kinds):
        if kind != BRANCH:
            continue
        around = [k for k in neighbours(rig, b) if kinds[k] in (SECTION, END)]
        bone_of = [b if k == rig.parents[b] else k for k in around]  # the bone to each
        sign = np.array([-1.0 if k == rig.parents[b] else 1.0 for k in around])[:, None]
        outward = sign * bones[:, bone_of]                                     # (F, K, 3)
        length = np.linalg.norm(outward, axis=-1, keepdims=True)
        unit = outward / np.maximum(length, 1e-300)
        along = unit[..., :, None] * unit[..., None, :]                        # (F, K, 3, 3)
        inverse_cost = along / BRANCH_LENGTH_COST + (np.eye(3) - along)
        left_over = np.linalg.solve(inverse_cost.sum(axis=1), outward.sum(axis=1)[..., None])
        change = -np.einsum("fkab,fbx->fka", inverse_cost, left_over)
        out[:, bone_of] += sign * change
    return out


def _own(binding: Binding, motion: Motion) -> bool:
    """Whether `motion` was read off the binding's own mesh: by it, by the
    binding its weights were fitted from (seqmorph.cage.fitting), or by one
    fitted from the same."""
    return (motion.origin is not None and
            motion.origin.rest_binding is binding.rest_binding)


def cages_of(binding: Binding, motion: Motion, pose: Pose) -> np.ndarray:
    """Cages (F, c, 3) of the bound mesh for its skeleton `pose` performing
    `motion` (Eq. 2): each cage vertex keeps its rest offset in its joint's
    frame and moves by the motion's relative change times its local size."""
    rest_positions, rest_frames = binding.rest_pose
    offsets = _cage_offsets(binding, binding.cage.vertices, rest_positions, rest_frames)
    change = motion.cage if _own(binding, motion) else _bounded(motion.cage, CHANGE_LIMIT)
    local = (offsets + _ring_shifts(binding.cage, offsets, motion.ring_turns) +
             vertex_scales(binding.cage)[:, None] * change)
    j = binding.cage.joint
    return pose.positions[:, j] + np.einsum("fcba,fcb->fca", pose.frames[:, j], local)


def perform(binding: Binding, motion: Motion, seat_on: Binding | None = None,
            guard: bool = True) -> np.ndarray:
    """The bound mesh performing `motion`: frames (F, n, 3). A motion read
    off another mesh has its cages seated (seqmorph.motion.seating) so that
    the joints of `seat_on`'s mesh, by default the binding's own, sit on
    the posed skeleton; a binding on another mesh's skeleton (bind_on) is
    seated only on a `seat_on` with its cage, the binding it lies on. Its
    frames are then stretch-guarded (seqmorph.geometry.stretch_guard) and,
    on the binding's own skeleton, seated again on the mesh, guard and
    seating in turn (SEATINGS); not with `guard` False (frames a
    refinement will remake, which guards its own)."""
    pose = pose_of(binding, motion)
    cages = cages_of(binding, motion, pose)
    if _own(binding, motion):
        return binding.reconstruct(cages)
    seat = seat_on if seat_on is not None else binding if binding.own_skeleton else None
    if seat is not None:
        if len(seat.cage.vertices) != len(binding.cage.vertices):
            raise ArgumentError("seat_on: its cage is not the performing binding's")
        cages = seat_cages(seat, pose, cages)
    if not guard:
        return binding.reconstruct(cages)
    # The cages of another mesh's motion can fold what the mesh's own never do:
    # edges past 2x / below 0.5x cat -> lion 1.32 %, horse -> lion 0.40 %, samba ->
    # brawler 1.00 %. The guard moves joints (pose fidelity cat -> lion 0.33 -> 1.50
    # degrees mean, 18 at worst), so the frames it changed are seated again on the
    # mesh, in its Poisson metric (0.33 / 4.3 again; seating the cage again strained
    # more edges). A seating strains some edges again (after one: cat -> lion 0.33 %,
    # worst 3.4x, samba -> walker 0.19 %), so guard and seating alternate, SEATINGS
    # seatings: 0.05 %, 2.2x and 0.004 %, pose fidelity as after one (0.32 / 4.3).
    welded = cage_deform(binding.weights, cages)
    guarded, changed = binding.stretch_guard.guarded(welded)
    mesh = own_mesh_seat(binding) if seat is binding and len(changed) else None
    for seating in range(SEATINGS if mesh is not None else 0):
        guarded[changed] = seat_mesh(mesh, binding.skeleton, guarded[changed],
                                     pose.positions[changed], pose.frames[changed])
        if seating == SEATINGS - 1:
            break
        guarded[changed], moved = binding.stretch_guard.guarded(guarded[changed])
        changed = changed[moved]
        if not len(changed):
            break
    return binding.weld.spread(guarded)


def sample(motion: Motion, times) -> Motion:
    """The motion at fractional frame times (K,) in [0, F-1]: turns by
    quaternion slerp between the neighbouring frames, the rest linearly."""
    t = np.clip(np.asarray(times, dtype=np.float64), 0, len(motion) - 1)
    low = np.floor(t).astype(int)
    high = np.minimum(low + 1, len(motion) - 1)
    f = t - low

    def turned(x):
        return matrices(slerp(quaternions(x[low]), quaternions(x[high]),
                              np.broadcast_to(f[:, None], (len(t), x.shape[1]))))

    def linear(x):
        shape = (len(t),) + (1,) * (x.ndim - 1)
        return x[low] * (1 - f).reshape(shape) + x[high] * f.reshape(shape)
    return Motion(turned(motion.turns), linear(motion.stretch), linear(motion.travel),
                  linear(motion.cage), turned(motion.ring_turns), motion.origin)


def mix(a: Motion, b: Motion, weights) -> Motion:
    """Frame by frame blend of two motions of equal length: weights (K,) of
    b (0 gives a, 1 gives b); turns by slerp, the rest linearly."""
    w = np.asarray(weights, dtype=np.float64)

    def turned(x, y):
        return matrices(slerp(quaternions(x), quaternions(y),
                              np.broadcast_to(w[:, None], x.shape[:2])))

    def linear(x, y):
        shape = (len(w),) + (1,) * (x.ndim - 1)
        return x * (1 - w).reshape(shape) + y * w.reshape(shape)
    # a mix that is all one motion keeps its origin
    origin = (a.origin if a.origin is b.origin or not w.any() else
              b.origin if (w == 1).all() else None)
    return Motion(turned(a.turns, b.turns), linear(a.stretch, b.stretch),
                  linear(a.travel, b.travel), linear(a.cage, b.cage),
                  turned(a.ring_turns, b.ring_turns), origin)
