"""Local joint frames (DESIGN.md step 2).

A frame is a 3x3 matrix whose rows are (u, v, w): u along the bone, v
across it, w = u x v.

DESIGN.md takes v towards the joint's marker. Here the rest frames'
v is carried from the root down the tree by rotation-minimizing transport
instead (bone_frames), as the cage's partition frames are: a motion's
cage changes are read in each joint's frame and played in another
skeleton's, so the two skeletons' v must point the same way on the body,
and markers put by different people (on the front of one character's arm,
on the outside of another's, wherever an armature's bone heads put them)
turned a raised arm into a sideways one (a dancer moved onto a biped:
9.8 degrees mean pose fidelity with transported frames, 21 with the
markers'). In a sequence, v follows the bone's own piece of the mesh
(region_frames).
"""
from __future__ import annotations

import numpy as np

from .._arrays import side_by_side
from .rig import Rig

__all__ = ["axis_angle_rotation", "minimal_rotation", "joint_axes", "bone_frames", "region_frames",
           "kabsch", "shows_twist", "twist_past", "TWIST_STEP", "partition_frames",
           "root_reference"]

def _unit(x: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(x, axis=-1, keepdims=True)
    return x / np.where(length > 0, length, 1.0)


def _any_orthogonal(a: np.ndarray) -> np.ndarray:
    """A unit vector orthogonal to each unit vector a (..., 3)."""
    helper = np.where(np.abs(a[..., :1]) < 0.9, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0])
    return _unit(np.cross(a, helper))


def axis_angle_rotation(axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotations (..., 3, 3) about unit axes (..., 3) by angles (...,)
    (Rodrigues' formula); axis and angle broadcast against each other."""
    k = np.asarray(axis, dtype=np.float64)
    angle = np.asarray(angle, dtype=np.float64)
    k = np.broadcast_to(k, angle.shape + (3,)) if k.ndim == 1 else k
    cross = np.zeros(k.shape[:-1] + (3, 3))
    cross[..., 0, 1], cross[..., 0, 2] = -k[..., 2], k[..., 1]
    cross[..., 1, 0], cross[..., 1, 2] = k[..., 2], -k[..., 0]
    cross[..., 2, 0], cross[..., 2, 1] = -k[..., 1], k[..., 0]
    sin, cos = np.sin(angle)[..., None, None], np.cos(angle)[..., None, None]
    outer = k[..., :, None] * k[..., None, :]
    return cos * np.eye(3) + sin * cross + (1 - cos) * outer


def minimal_rotation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The smallest rotation taking unit vectors a to b, shapes (..., 3) ->
    (..., 3, 3). Opposite vectors turn by pi about an axis orthogonal to a."""
    a, b = np.broadcast_arrays(np.asarray(a, float), np.asarray(b, float))
    axis = np.cross(a, b)
    s = np.linalg.norm(axis, axis=-1)
    c = np.einsum("...i,...i->...", a, b)
    opposite = (s < 1e-12) & (c < 0)
    axis = np.where(opposite[..., None], _any_orthogonal(a), _unit(axis))
    return axis_angle_rotation(axis, np.arctan2(s, c))


def joint_axes(joints: np.ndarray, rig: Rig) -> np.ndarray:
    """u per joint, (..., J, 3): parent to joint; for the root, root to its
    first child."""
    x = np.asarray(joints, float)
    parents = rig.parents
    axes = x - x[..., np.maximum(parents, 0), :]
    root = rig.root
    first_child = rig.children(root)
    if first_child:
        axes[..., root, :] = x[..., first_child[0], :] - x[..., root, :]
    return _unit(axes)


def _transport(u_parent, v_parent, u):
    """Carry v_parent from axis u_parent to axis u by the minimal rotation
    (rotation-minimizing transport along the bone chain)."""
    v = np.einsum("...ij,...j->...i", minimal_rotation(u_parent, u), v_parent)
    return _unit(v - np.einsum("...i,...i->...", v, u)[..., None] * u)


def _assemble(u, v):
    return np.stack([u, v, np.cross(u, v)], axis=-2)


def bone_frames(joints: np.ndarray, rig: Rig) -> np.ndarray:
    """Rest frames (J, 3, 3) for joint positions (J, 3): u along each bone
    (joint_axes), v carried from the root by rotation-minimizing transport
    (partition_frames), so two skeletons of one tree in like rest poses get
    frames that point the same way on their bodies whatever their markers."""
    return partition_frames(joint_axes(joints, rig), joints, rig)


def kabsch(rest: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """The rotations (F, 3, 3) that best carry points `rest` (k, 3) onto
    each frame's `moved` (F, k, 3), both about their own centroids
    (Kabsch's least-squares fit, never a reflection)."""
    return _turn_of(_point_pairs(rest, moved))


def _point_pairs(rest: np.ndarray, moved: np.ndarray) -> np.ndarray:
    """The sums over the points of (rest a)(moved b)^T (F, 3, 3), of points
    `rest` (k, 3) and each frame's `moved` (F, k, 3), both about their own
    centroids: one product of every frame side by side (einsum's
    ki,fkj->fij and the mean over the middle axis took 0.66 ms a call of
    300 points over 48 frames, this 0.42 ms; some 160 calls a morph)."""
    a = rest - rest.mean(axis=0)
    b = side_by_side(moved)                                              # (k, 3F)
    b = b - b.mean(axis=0)
    return (a.T @ b).reshape(3, len(moved), 3).transpose(1, 0, 2)


def _turn_of(pairs: np.ndarray) -> np.ndarray:
    """Kabsch's rotations (..., 3, 3) from the sums over the points of
    (rest a)(moved b)^T, both centred (..., 3, 3)."""
    left, _, right = np.linalg.svd(pairs)
    flip = np.ones(left.shape[:-1])
    flip[..., -1] = np.sign(np.linalg.det(np.swapaxes(right, -1, -2) @
                                          np.swapaxes(left, -1, -2)))
    return np.swapaxes(right, -1, -2) @ (flip[..., None] * np.swapaxes(left, -1, -2))


# The most a seating round turns a piece about its bone, radians: twist_past
# is linear, and a step much past this would be unreliable (measured excesses
# are a few degrees; a bigger one is taken over several rounds).
TWIST_STEP = 0.5


def shows_twist(rest: np.ndarray) -> bool:
    """Whether points (k, 3) can show a turn about any axis: at least
    three, not all on one line (a line's turn about itself is unread)."""
    if len(rest) < 3:
        return False
    spread = np.linalg.svd(rest - rest.mean(axis=0), compute_uv=False)
    return bool(spread[1] > 1e-6 * spread[0])


def twist_past(rests: list, moved: list, rest_v: np.ndarray, axis: np.ndarray,
               goal_v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """How far each of T bones' pieces of the mesh, rest points rests[t]
    (k_t, 3) about their centroid moved to moved[t] (F, k_t, 3), turns a
    joint about its bone axis[:, t] (F, T, 3, unit) past the frame whose v
    is goal_v[:, t] (F, T, 3), as region_frames reads it (v = the Kabsch
    turn R of rest_v[t] (T, 3), made orthogonal to the bone): (excess
    (F, T) radians, C (F, T, 3, 3)). A small move dp_i of a piece's points
    changes its excess by sum_i (C a_i) . dp_i, a_i the rest points.
    Kabsch's R is the polar factor of K = sum p_i a_i^T = R S, so it turns
    by dw = H^-1 sum_i R a_i x dp_i with H = R (tr(S) I - S) R^T; v = R
    rest_v turns by dw x v, and its angle about the bone, v made orthogonal
    to it (v_o), by e . dw with e = axis - (axis . v) v_o / |v_o|^2. So
    C = [H^-1 e]x R. Only the sums over each piece's points are taken piece
    by piece; the rest is done for all pieces at once (piece by piece, some
    thirty small products each: cat -> lion, horse -> lion and tabby ->
    hound transferred 6 % slower together)."""
    pairs = np.stack([_point_pairs(r, m) for r, m in zip(rests, moved)], axis=1)  # (F, T, 3, 3)
    # sum (moved b) a^T, the rests about their centroids: the pairs' transposes
    covariance = np.swapaxes(pairs, -1, -2)
    turn = _turn_of(pairs)
    symmetric = np.swapaxes(turn, -1, -2) @ covariance
    symmetric = 0.5 * (symmetric + np.swapaxes(symmetric, -1, -2))
    trace = np.trace(symmetric, axis1=-2, axis2=-1)[..., None, None]
    # a ridge of 1e-9 of the trace: points squashed onto a line in a frame stay solvable
    h = turn @ ((1 + 1e-9) * trace * np.eye(3) - symmetric) @ np.swapaxes(turn, -1, -2) + \
        1e-300 * np.eye(3)
    shown = np.einsum("ftij,tj->fti", turn, rest_v)
    along = np.einsum("fti,fti->ft", shown, axis)[..., None]
    across = shown - along * axis
    effective = axis - along * across / np.maximum(np.einsum("fti,fti->ft", across, across),
                                                   1e-300)[..., None]
    b = np.linalg.solve(h, effective[..., None])[..., 0]
    goal = _unit(goal_v - np.einsum("fti,fti->ft", goal_v, axis)[..., None] * axis)
    excess = np.arctan2(np.einsum("fti,fti->ft", across, np.cross(axis, goal)),
                        np.einsum("fti,fti->ft", across, goal))
    return excess, np.cross(b[..., None, :], np.swapaxes(turn, -1, -2)).swapaxes(-1, -2)


def region_frames(rest_frames: np.ndarray, rig: Rig, rest_points: list, points: list,
                  joints: np.ndarray) -> np.ndarray:
    """Frames (F, J, 3, 3) of a sequence that follow the rest frames
    (J, 3, 3): u along each bone of `joints` (F, J, 3), as ever; v the rest
    v turned as the bone's own piece of the mesh turns, rest_points[j]
    (k, 3) to points[j] (F, k, 3) (kabsch), made orthogonal to u; a joint
    without points (None) turns as its parent's frame turns and then by the
    least rotation that lays its rest u on its bone (pose fidelity max on
    cat -> lion 12.0 degrees, 13.0 making v orthogonal instead; horse ->
    lion 9.1 and 8.6). Hundreds of points turn a frame surely where one
    marker on sliding skin would not (a bent knee's marker slides round
    it, a tail twisted half round turns its frame with it)."""
    u = joint_axes(np.asarray(joints, float), rig)
    frames = np.empty(u.shape[:-1] + (3, 3))
    for j, parent in enumerate(rig.parents):  # parents come before children
        if rest_points[j] is not None:
            turn = kabsch(rest_points[j], points[j])
        elif parent >= 0:  # the parent's turn, then the least swing onto the bone
            turn = np.swapaxes(frames[:, parent], -1, -2) @ rest_frames[parent]
            turn = minimal_rotation(turn @ rest_frames[j, 0], u[:, j]) @ turn
        else:
            turn = np.broadcast_to(np.eye(3), (len(u), 3, 3))
        v = turn @ rest_frames[j, 1]
        along = u[:, j]
        frames[:, j] = _assemble(along, _unit(v - np.einsum("fi,fi->f", v, along)[:, None] * along))
    return frames


def root_reference(u: np.ndarray, joints: np.ndarray, rig: Rig, up: np.ndarray) -> np.ndarray:
    """The root's v: the up axis made orthogonal to the root's axis u, or,
    for an upright trunk (u within 30 degrees of up: a biped's pelvis to
    spine), the line across the two root children that stand farthest apart
    across u (the hips, in the rig's order) turned a quarter about u.
    u (..., 3), joints (..., J, 3)."""
    up = _unit(np.asarray(up, float))
    v = up - np.einsum("...i,i->...", u, up)[..., None] * u
    root = rig.root
    kids = rig.children(root)
    offsets = joints[..., kids, :] - joints[..., [root], :]
    across = offsets - np.einsum("...ki,...i->...k", offsets, u)[..., None] * u[..., None, :]
    first = across.reshape(-1, len(kids), 3)[0]
    pairs = [(a, b) for a in range(len(kids)) for b in range(a + 1, len(kids))]
    spread = max(pairs, default=None, key=lambda ab: np.linalg.norm(first[ab[0]] - first[ab[1]]))
    if np.all(np.linalg.norm(v, axis=-1) >= 0.5) or spread is None or \
            np.linalg.norm(first[spread[0]] - first[spread[1]]) < 1e-9:
        return _unit(np.where(np.linalg.norm(v, axis=-1, keepdims=True) > 1e-9, v,
                              _any_orthogonal(u)))
    return _unit(np.cross(u, across[..., spread[0], :] - across[..., spread[1], :]))


def partition_frames(axes: np.ndarray, joints: np.ndarray, rig: Rig,
                     up: np.ndarray | None = None) -> np.ndarray:
    """Frames (J, 3, 3) for cutting cross-sections into arcs: u = `axes`
    (J, 3) (the cross-section normals), v carried from the root (see
    root_reference: `up`, by default the rig's, made orthogonal to the
    root's axis) down the tree by rotation-minimizing transport, so two
    meshes get consistent frames whatever their markers. joints (J, 3)."""
    u = _unit(np.asarray(axes, float))
    up = rig.up if up is None else np.asarray(up, float)
    v = np.empty_like(u)
    x = np.asarray(joints, float)
    v[rig.root] = root_reference(u[rig.root], x, rig, up)
    for level in _below_root_by_depth(rig):  # a level at once: each joint after its parent
        parents = rig.parents[level]
        v[level] = _transport(u[parents], v[parents], u[level])
    return _assemble(u, v)


def _below_root_by_depth(rig: Rig) -> list[np.ndarray]:
    """The joints below the root, one array per depth (1, 2, ...)."""
    depth = [0] * len(rig)
    for j, parent in enumerate(rig.parents.tolist()):  # depth-first: a parent comes first
        if parent >= 0:
            depth[j] = depth[parent] + 1
    depth = np.array(depth)
    return [np.flatnonzero(depth == d) for d in range(1, int(depth.max(initial=0)) + 1)]
