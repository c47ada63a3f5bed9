"""Conversion of array-like arguments to the exact layouts the C kernels
take (float64 or int32, C-contiguous), with errors that name the argument.

The public functions accept anything numpy can turn into an array of real
numbers; seqmorph._core itself accepts only the exact layouts. Also the
layout the per-sequence products take (side_by_side), and row sums of |w|
of a large weight matrix (abs_row_sums)."""
from __future__ import annotations

import numpy as np

from .errors import ArgumentError

_INT32 = np.iinfo(np.int32)


def as_float64(value, name: str) -> np.ndarray:
    """A C-contiguous float64 copy (or view) of a real-valued array."""
    array = np.asarray(value)
    if array.dtype.kind not in "fiu":
        raise ArgumentError(f"{name}: expected real numbers, got dtype {array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64)


def as_int32(value, name: str) -> np.ndarray:
    """A C-contiguous int32 copy of integer-valued input; values that do not
    fit int32 are refused rather than wrapped. Always a private copy: the
    kernels index vertices with it after checking it, without the GIL, and
    another thread changing the caller's array in between must not send an
    index out of range."""
    array = np.asarray(value)
    if array.dtype.kind not in "iu":
        raise ArgumentError(f"{name}: expected integers, got dtype {array.dtype}")
    copied = np.array(array, order="C")
    every_value_fits = np.can_cast(copied.dtype, np.int32)  # int8-int32, uint8, uint16
    if not every_value_fits and copied.size and (int(copied.min()) < _INT32.min or
                                                 int(copied.max()) > _INT32.max):
        raise ArgumentError(f"{name}: values do not fit in int32")
    return copied.astype(np.int32, copy=False)


def check_shape(array: np.ndarray, name: str, shape: tuple) -> None:
    """Raise naming `name` unless `array` has len(shape) dimensions matching
    `shape` where it is not None."""
    ok = array.ndim == len(shape) and all(
        want is None or got == want for got, want in zip(array.shape, shape))
    if not ok:
        want = "(" + ", ".join("*" if s is None else str(s) for s in shape) + ")"
        raise ArgumentError(f"{name}: expected shape {want}, got {array.shape}")


def side_by_side(frames: np.ndarray) -> np.ndarray:
    """Frames (F, k, 3) as (k, 3F), each point's frames side by side, for
    one product over every frame. Copied a coordinate at a time: numpy's
    copy of the transposed (k, F, 3) moves 3 values per step (5.0 against
    1.5 ms for 48 frames of 6k vertices)."""
    out = np.empty((frames.shape[1], frames.shape[0], 3))
    for axis in range(3):
        out[:, :, axis] = frames[:, :, axis].T
    return out.reshape(frames.shape[1], -1)


ABS_BLOCK = 256  # rows of a weight matrix whose |w| is made at a time


def abs_row_sums(rows: np.ndarray) -> np.ndarray:
    """The sum of |w| of each row (n,) of `rows` (n, c), ABS_BLOCK rows at a
    time: np.abs of all at once is a second (n, c) array, whose first touch
    alone took 0.6 s for 135k rows of 264 columns; a block this small stays
    in the cache and its memory is used again (the cat's 7207 rows in a new
    process: 24 ms at once, 22 ms in blocks of 4096, 0.8 ms in these)."""
    return np.concatenate([np.abs(rows[start:start + ABS_BLOCK]).sum(axis=1)
                           for start in range(0, len(rows), ABS_BLOCK)] or [np.zeros(0)])
