"""Skeleton-driven cage-based deformation transfer (DESIGN.md step 6, paper
Sec. 3.5, Eq. 2, Fig. 7): the motion of a source mesh sequence performed by a
target rest mesh whose rig has the same joint tree.

Frames are stored as rows (u, v, w), so F @ p gives the local coordinates of
a world vector p and F.T @ c the world vector of local coordinates c.

1. Skeleton recovery. Joint i of the source turns from its rest frame A_i to
   its deformed frame B_i; expressed in its own rest frame that turn is
   B_i A_i^T (the deformed axes in rest-frame coordinates). The target joint
   makes the same turn relative to its own rest frame C_i: D_i C_i^T =
   B_i A_i^T, so D_i = B_i A_i^T C_i. When the two rest poses face the same
   way this is the paper's R_u R_v applied to the target; when one rest pose
   is the other turned, it is still the same motion. Bones are
   laid from the root down: target joint i sits at its parent plus its rest
   bone turned like frame i (whose u is that bone), with the target's own
   rest length stretched as much as the source bone is in that frame. The
   joints are centroids of cross-sections, not rigid bones, and a branch
   joint is the mean of its neighbours: a galloping horse's pelvis-to-spine
   distance varies by a third. Copying the stretch (rather than keeping the
   target lengths fixed, as DESIGN.md says) keeps the target's proportions
   and gives a sequence transferred onto its own rest mesh back exactly.
   The root moves by the source root's displacement, read in the source's
   ground frame (heading_frame: level forward, up, side), written in the
   target's, and scaled by the ratio of the
   two skeletons' sizes (`skeleton_size`: the largest distance between
   joints with children at rest).
2. Cage recovery (Eq. 2). A cage vertex k of joint i sits at local offset
   a_k = A_i (p_k - x_i) on the rest source cage and b_k = B_i (p_k' - x_i')
   on the deformed one. We read the paper's T_vk as the translation, in the
   deformed joint frame, by the change b_k - a_k of that local offset: on
   the target, vertex k keeps its own rest offset c_k = C_i (q_k - y_i)
   turned with the joint (the R_u R_v part of Eq. 2) and moves by
   s_k (b_k - a_k), where s_k = |c_k| / |a_k| scales the change to the
   target's local size (a thicker leg bulges more). Transferring a sequence
   onto its own rest mesh gives back its own cages exactly, up to the bone
   lengths the source motion itself changes.
3. Mesh recovery: target mesh = W_t Q_t, all frames in one product.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ._arrays import as_float64, check_shape
from .binding import Binding, extract_cages
from .cage import check_compatible
from .errors import MeshError
from .rig import check_same_tree
from .skeleton import skeleton_size

__all__ = ["TargetPose", "transfer", "transfer_skeleton", "transfer_cages"]


@dataclasses.dataclass
class TargetPose:
    """The deformed target skeleton: joint positions (F, J, 3) and frames
    (F, J, 3, 3)."""

    positions: np.ndarray
    frames: np.ndarray


def _check_pair(source: Binding, target: Binding) -> None:
    check_same_tree(source.rig, target.rig)
    check_compatible(source.cage, target.cage, source.rig)


def heading_frame(root_frame: np.ndarray, up: np.ndarray) -> np.ndarray:
    """Rows (forward, up, side) of a character's ground frame: the root
    frame's u (or, for an upright trunk, its v) laid flat, and the up axis.
    Root motion is carried in it, so travel stays level and a bob stays
    vertical whatever the tilt of either character's pelvis."""
    up = np.asarray(up, dtype=np.float64) / np.linalg.norm(up)
    for axis in root_frame[:2]:
        flat = axis - (axis @ up) * up
        if np.linalg.norm(flat) > 0.5:
            break
    forward = flat / np.linalg.norm(flat)
    return np.stack([forward, up, np.cross(forward, up)])


def transfer_skeleton(source: Binding, target: Binding, positions: np.ndarray,
                      frames: np.ndarray) -> TargetPose:
    """The target skeleton posed like the source skeleton sequence
    (positions (F, J, 3), frames (F, J, 3, 3) of the source, as from
    `source.pose`)."""
    rig = target.rig
    source_rest, source_rest_frames = source.pose(source.vertices)
    target_rest, target_rest_frames = target.pose(target.vertices)
    # D_i = B_i A_i^T C_i, for every frame at once.
    turn = np.einsum("jba,jbc->jac", source_rest_frames, target_rest_frames)  # A^T C
    deformed = np.einsum("fjab,jbc->fjac", frames, turn)
    placed = np.empty((len(positions), len(rig), 3))
    root = int(np.flatnonzero(rig.parents < 0)[0])
    scale = skeleton_size(target_rest, rig) / skeleton_size(source_rest, rig)
    moved = np.einsum("ab,fb->fa", heading_frame(source_rest_frames[root], source.rig.up),
                      positions[:, root] - source_rest[root])
    placed[:, root] = (target_rest[root] +
                       scale * moved @ heading_frame(target_rest_frames[root], rig.up))
    # Parents come before children in a rig (depth-first order).
    for j, parent in enumerate(rig.parents):
        if parent < 0:
            continue
        stretch = (np.linalg.norm(positions[:, j] - positions[:, parent], axis=1) /
                   np.linalg.norm(source_rest[j] - source_rest[parent]))
        bone = np.linalg.norm(target_rest[j] - target_rest[parent])
        placed[:, j] = placed[:, parent] + (bone * stretch)[:, None] * deformed[:, j, 0]
    return TargetPose(placed, deformed)


def _local_offsets(binding: Binding, cages: np.ndarray, positions: np.ndarray,
                   frames: np.ndarray) -> np.ndarray:
    """Each cage vertex's offset from its joint in that joint's frame:
    cages (..., c, 3), positions (..., J, 3), frames (..., J, 3, 3)."""
    j = binding.cage.joint
    return np.einsum("...cab,...cb->...ca", frames[..., j, :, :], cages - positions[..., j, :])


def transfer_cages(source: Binding, target: Binding, source_cages: np.ndarray,
                   source_positions: np.ndarray, source_frames: np.ndarray,
                   pose: TargetPose) -> np.ndarray:
    """Target cages (F, c, 3) for the deformed target skeleton `pose`, by
    cloning the source cage sequence's local changes (Eq. 2, see the module
    docstring)."""
    source_rest, source_rest_frames = source.pose(source.vertices)
    target_rest, target_rest_frames = target.pose(target.vertices)
    a = _local_offsets(source, source.cage.vertices, source_rest, source_rest_frames)
    b = _local_offsets(source, source_cages, source_positions, source_frames)
    c = _local_offsets(target, target.cage.vertices, target_rest, target_rest_frames)
    scale = np.linalg.norm(c, axis=1) / np.maximum(np.linalg.norm(a, axis=1), 1e-300)
    local = c + scale[:, None] * (b - a)                                   # (F, c, 3)
    j = target.cage.joint
    return pose.positions[:, j] + np.einsum("fcba,fcb->fca", pose.frames[:, j], local)


def transfer(source: Binding, target: Binding, frames) -> np.ndarray:
    """The target rest mesh performing the source sequence `frames`
    (F, n_source, 3, with the source rest mesh's connectivity): (F, n_target, 3).

    `source` and `target` are the two meshes' bindings (`seqmorph.bind`),
    computed once and reusable; their rigs must have the same joint tree
    (RigError naming the first joint that differs otherwise)."""
    _check_pair(source, target)
    q = as_float64(frames, "frames")
    check_shape(q, "frames", (None, len(source.vertices), 3))
    if len(q) == 0:
        raise MeshError("frames: the sequence has no frames")
    cages = extract_cages(source, q)
    positions, joint_frames = source.pose(q)
    pose = transfer_skeleton(source, target, positions, joint_frames)
    return target.reconstruct(transfer_cages(source, target, cages, positions, joint_frames, pose))
