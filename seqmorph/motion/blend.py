"""Motion blending by time warping and motion transitions (Strategy III,
DESIGN.md step 8, paper Secs. 3.4 and 4.2.3).

Two motions are aligned by time warping (seqmorph.motion.timewarp); along the
warp path every pair of aligned frames is blended, joint turns by
quaternion slerp and bone stretches, root travel and cage changes
linearly (seqmorph.motion.mix), with a motion weight that may change over
the output's time: a constant gives a blend, a ramp from 0 to 1 a
transition from the first motion into the second.

Output timing: the output clock advances along the path by (1 - w) times
the first motion's frame steps plus w times the second's, and an output
frame is taken at every whole tick. With w = 0 this is the first motion's
own timing and frame count, with w = 1 the second's. A weight curve is
read at the path's fraction travelled, which stands in for the output time
fraction (the two agree whenever the weight is constant).
"""
from __future__ import annotations

from typing import Callable

import numpy as np

from ..errors import ArgumentError
from ..cage.binding import Binding, check_pair, checked_frames, extract_cages
from ..cage.fitting import fit_to_frames
from .motion import Motion, mix, motion_of, perform, sample
from .timewarp import timewarp

__all__ = ["weight_curve", "blend_motions", "blended_motion", "blend"]


def _checked_weights(values: np.ndarray, spec) -> np.ndarray:
    if not (np.isfinite(values).all() and (values >= 0).all() and (values <= 1).all()):
        raise ArgumentError(f"weight {spec!r}: weights must lie in [0, 1] (0: the source, "
                            "1: the target); extrapolating past them is not offered")
    return values


def weight_curve(spec) -> Callable[[np.ndarray], np.ndarray]:
    """A weight over output time fraction s in [0, 1] from a number, a
    string "s:w,s:w,..." (piecewise linear, constant beyond its ends, e.g.
    "0:0,0.5:0,1:1"), a sequence of (s, w) pairs, or a callable. Weights
    lie in [0, 1]; others are refused (a callable's when it is called)."""
    if callable(spec):
        return lambda s: _checked_weights(
            np.asarray(spec(np.asarray(s, dtype=np.float64)), dtype=np.float64), spec)
    if isinstance(spec, str):
        try:
            points = [tuple(float(x) for x in part.split(":")) for part in spec.split(",")]
        except ValueError:
            raise ArgumentError(f"weight {spec!r}: expected a number or 's:w,s:w,...'") from None
        if len(points) == 1 and len(points[0]) == 1:
            return weight_curve(points[0][0])
        if any(len(point) != 2 for point in points):
            raise ArgumentError(f"weight {spec!r}: expected a number or 's:w,s:w,...' (every "
                                "part a time fraction and a weight)")
        spec = points
    try:
        points = np.asarray(spec, dtype=np.float64)
    except (TypeError, ValueError):  # ragged pairs
        points = np.empty((0, 0))
    if points.ndim == 0:
        value = _checked_weights(points[None], spec)[0]
        return lambda s: np.full(np.shape(s), value)
    if points.ndim != 2 or points.shape[1] != 2 or not np.isfinite(points).all():
        raise ArgumentError(f"weight {spec!r}: expected (time fraction, weight) pairs")
    if np.any(np.diff(points[:, 0]) < 0):
        raise ArgumentError(f"weight {spec!r}: time fractions must not decrease")
    _checked_weights(points[:, 1], spec)
    return lambda s: np.interp(s, points[:, 0], points[:, 1])


def blend_motions(a: Motion, b: Motion, pairs, weight=0.5) -> Motion:
    """The blend of motions a and b along the warp path `pairs` (K, 2) (from
    seqmorph.motion.timewarp) with motion weight `weight` of b (see weight_curve),
    in the output timing described in the module docstring."""
    path = np.asarray(pairs, dtype=np.float64)
    along = np.linspace(0.0, 1.0, len(path)) if len(path) > 1 else np.zeros(1)
    w = weight_curve(weight)(along)
    steps = np.diff(path, axis=0)
    ticks = np.concatenate([[0.0], np.cumsum((1 - w[1:]) * steps[:, 0] + w[1:] * steps[:, 1])])
    count = int(np.floor(ticks[-1] + 1e-9)) + 1
    # The path position of each whole tick; where the clock stands still
    # (only the other motion advances) the first such position is taken.
    keep = np.concatenate([[True], np.diff(ticks) > 1e-12])
    at = np.interp(np.arange(count), ticks[keep], np.flatnonzero(keep).astype(np.float64))
    i = np.interp(at, np.arange(len(path)), path[:, 0])
    j = np.interp(at, np.arange(len(path)), path[:, 1])
    return mix(sample(a, i), sample(b, j), np.interp(at, np.arange(len(path)), w))


def blended_motion(source: Binding, source_frames: np.ndarray, target: Binding,
                   target_frames: np.ndarray, motion_weight=0.5, *, max_stall: int = 3,
                   window: float | None = None, cages=(None, None)) -> Motion:
    """The two bound sequences' motions, time warped and blended (the
    sequences already checked; their cage sequences, when given in `cages`,
    are not extracted again)."""
    pairs = timewarp(source.joints(source_frames), target.joints(target_frames), source.rig,
                     rig_b=target.rig, max_stall=max_stall, window=window)
    return blend_motions(motion_of(source, source_frames, cages[0]),
                         motion_of(target, target_frames, cages[1]), pairs, motion_weight)


def blend(source: Binding, source_frames, target: Binding, target_frames, motion_weight=0.5,
          geometry: str = "source", max_stall: int = 3, window: float | None = None):
    """Strategy III: one input's geometry ("source" or "target") performing
    the blend of the two inputs' motions with motion weight `motion_weight`
    of the target's motion (see weight_curve). `source_frames` (Fs, ns, 3)
    and `target_frames` (Ft, nt, 3) are sequences of the two bound meshes,
    whose rigs have the same joint tree. Returns the frames (F, n, 3) of the
    chosen geometry, played with its weights fitted to its own frames
    (seqmorph.cage.fitting) throughout, where the other input's motion
    weighs in too; F is Fs for weight 0 and Ft for weight 1."""
    if geometry not in ("source", "target"):
        raise ArgumentError(f"geometry {geometry!r}: choose 'source' or 'target'")
    check_pair(source, target)
    a = checked_frames(source, source_frames, "source_frames")
    b = checked_frames(target, target_frames, "target_frames")
    cages = extract_cages(source, a), extract_cages(target, b)
    blended = blended_motion(source, a, target, b, motion_weight, max_stall=max_stall,
                             window=window, cages=cages)
    # the chosen geometry plays with its weights fitted to its own frames
    if geometry == "source":
        return perform(fit_to_frames(source, a, cages=cages[0]), blended)
    return perform(fit_to_frames(target, b, cages=cages[1]), blended)
