"""Time warping of two skeleton sequences (DESIGN.md step 8, paper Sec. 3.4,
after Kovar and Gleicher's registration curves).

Frame distance: the summed distances between corresponding joints once
each frame is put in its own ground frame (root at the origin, heading
turned to the forward axis, about the rig's up axis) and divided by its
skeleton's size, so that where a character is, which way it faces and how
big it is do not count; only its posture does. The path is found by dynamic
time warping in C (seqmorph._core.timewarp).
"""
from __future__ import annotations

import numpy as np

from ..errors import ArgumentError
from .. import _core
from .._arrays import as_float64, check_shape
from .._memory import check_fits
from ..skeleton.joints import skeleton_size
from ..skeleton.rig import Rig
from .motion import joint_ground_frames

__all__ = ["timewarp", "normalized_postures"]


def normalized_postures(joints, rig: Rig) -> np.ndarray:
    """Joints (F, J, 3) of a skeleton sequence in each frame's ground frame
    (forward, up, side rows), over the first frame's skeleton size."""
    x = as_float64(joints, "joints")
    check_shape(x, "joints", (None, len(rig), 3))
    root = rig.root
    ground = joint_ground_frames(x, rig)
    local = np.einsum("fab,fjb->fja", ground, x - x[:, [root]])
    return local / skeleton_size(x[0], rig)


def timewarp(joints_a, joints_b, rig: Rig, *, rig_b: Rig | None = None, max_stall: int = 3,
             window: float | None = None) -> np.ndarray:
    """The monotone frame pairs (K, 2) int, from (0, 0) to (Fa - 1, Fb - 1),
    that best align skeleton sequence `joints_a` (Fa, J, 3) with `joints_b`
    (Fb, J, 3) (corresponding joints; `rig_b` when b's rig differs from
    `rig` with the same tree).

    Each step advances a, b or both; neither advances alone more than
    `max_stall` steps in a row (so neither motion stands still for long).
    `window` (0-1), when given, keeps every pair within that fraction of
    either sequence's length of the diagonal. Raises SeqmorphError when the
    limits leave no path (e.g. max_stall=0 with different frame counts)."""
    a = normalized_postures(joints_a, rig)
    b = normalized_postures(joints_b, rig if rig_b is None else rig_b)
    if len(a) == 0 or len(b) == 0:
        raise ArgumentError("joints: a sequence has no frames")
    if not 0 <= int(max_stall) <= 64:
        raise ArgumentError("max_stall: must be 0..64")
    shorter, longer = sorted((len(a), len(b)))
    if longer > shorter * (int(max_stall) + 1):
        # Each frame of the shorter one can wait at most max_stall frames of the other.
        raise ArgumentError(f"time warping: {len(a)} frames against {len(b)}: with max_stall "
                            f"{max_stall} each frame of the shorter sequence may hold for at most "
                            f"{max_stall} frames of the longer, so it needs at least "
                            f"{-(-longer // (int(max_stall) + 1))} frames (give it a longer frame "
                            "range, or raise max_stall)")
    states = 2 * int(max_stall) + 1
    check_fits(len(a) * len(b) * (8.0 + 9.0 * states),
               f"time warping {len(a)} x {len(b)} frames ({8 + 9 * states} bytes per frame pair)",
               "shorten the sequences, or blend them in parts")
    pairs = np.empty((len(a) + len(b) - 1, 2), dtype=np.int32)
    count = _core.timewarp(np.ascontiguousarray(a), np.ascontiguousarray(b), int(max_stall),
                           0.0 if window is None else float(window), pairs)
    return pairs[:count].astype(np.int64)
