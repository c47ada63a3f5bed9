"""Point caches for Blender's Mesh Cache modifier.

PC2: a 32-byte little-endian header ``POINTCACHE2\\0``, int32 version (1),
int32 point count, float32 start frame, float32 sample rate, int32 sample
count, then samples x points x 3 float32.
MDD: big-endian int32 frame count and point count, frame times in seconds
(float32), then frames x points x 3 float32.
"""
from __future__ import annotations

import dataclasses
import os
import struct

import numpy as np

from .._arrays import as_float64, check_shape
from ..errors import FormatError
from .atomic import atomic_file

__all__ = ["PointCache", "read_pc2", "write_pc2", "read_mdd", "write_mdd"]

_PC2_HEADER = struct.Struct("<12siiffi")
FLOAT32_MAX = float(np.finfo(np.float32).max)
_PC2_SIGNATURE = b"POINTCACHE2\0"
_MDD_HEADER = struct.Struct(">ii")


@dataclasses.dataclass
class PointCache:
    """Frames (F, n, 3) float64 with their timing: PC2 gives start frame and
    sample rate (frames per sample), MDD gives a time in seconds per frame."""

    frames: np.ndarray
    start_frame: float = 0.0
    sample_rate: float = 1.0
    times: np.ndarray | None = None


def _read_bytes(path) -> bytes:
    try:
        with open(path, "rb") as handle:
            return handle.read()
    except OSError as exc:
        raise FormatError(path, exc.strerror or str(exc)) from None


def _check_size(path, data: bytes, expected: int, what: str) -> None:
    if len(data) < expected:
        raise FormatError(path, f"truncated: {what} needs {expected} bytes, file ends",
                          offset=len(data))
    if len(data) > expected:
        raise FormatError(path, f"{len(data) - expected} bytes after the end of {what}",
                          offset=expected)


def _decode_frames(path, data: bytes, offset: int, frames: int, points: int,
                   dtype: str) -> np.ndarray:
    """Decode frames x points x 3 float32 at `offset`; a NaN or infinite
    value is reported with its byte offset."""
    raw = np.frombuffer(data, dtype=dtype, count=frames * points * 3, offset=offset)
    bad = np.flatnonzero(~np.isfinite(raw))
    if bad.size:
        raise FormatError(path, "coordinate is NaN or infinite", offset=offset + 4 * int(bad[0]))
    return raw.astype(np.float64).reshape(frames, points, 3)


def read_pc2(path: str | os.PathLike) -> PointCache:
    """Read a PC2 file; malformed files raise FormatError with a byte offset."""
    data = _read_bytes(path)
    if len(data) < _PC2_HEADER.size:
        raise FormatError(path, f"truncated: header needs {_PC2_HEADER.size} bytes",
                          offset=len(data))
    signature, version, points, start, rate, samples = _PC2_HEADER.unpack_from(data)
    if signature != _PC2_SIGNATURE:
        raise FormatError(path, "not a PC2 file (no POINTCACHE2 signature)", offset=0)
    if version != 1:
        raise FormatError(path, f"unsupported PC2 version {version}", offset=12)
    if points <= 0:
        raise FormatError(path, f"point count {points} must be positive", offset=16)
    if samples < 0:
        raise FormatError(path, f"sample count {samples} is negative", offset=28)
    if not (np.isfinite(start) and np.isfinite(rate)):
        raise FormatError(path, "start frame or sample rate is NaN or infinite", offset=20)
    _check_size(path, data, _PC2_HEADER.size + 12 * points * samples,
                f"{samples} samples of {points} points")
    frames = _decode_frames(path, data, _PC2_HEADER.size, samples, points, "<f4")
    return PointCache(frames, start_frame=float(start), sample_rate=float(rate))


def _frames_argument(frames) -> np.ndarray:
    array = as_float64(frames, "frames")
    check_shape(array, "frames", (None, None, 3))
    if array.shape[1] == 0:
        raise ValueError("frames: a point cache needs at least one point")
    if not np.isfinite(array).all():
        raise ValueError("frames: coordinates are NaN or infinite")
    if np.abs(array).max() > FLOAT32_MAX:
        raise ValueError(f"frames: coordinates reach {np.abs(array).max():.3g}, past what a point "
                         "cache's 32-bit floats hold (it would read back as infinite)")
    return array


def write_pc2(path: str | os.PathLike, frames, start_frame: float = 0.0,
              sample_rate: float = 1.0) -> None:
    """Write frames (F, n, 3) as a PC2 file, atomically."""
    array = _frames_argument(frames)
    for name, value in (("start_frame", start_frame), ("sample_rate", sample_rate)):
        if not (np.isfinite(value) and abs(value) <= FLOAT32_MAX):
            raise ValueError(f"{name}: must be a finite 32-bit number, got {value!r}")
    if not sample_rate > 0:
        raise ValueError(f"sample_rate: must be positive, got {sample_rate!r}")
    header = _PC2_HEADER.pack(_PC2_SIGNATURE, 1, array.shape[1], start_frame, sample_rate,
                              array.shape[0])
    with atomic_file(path) as handle:
        handle.write(header)
        handle.write(array.astype("<f4").tobytes())


def read_mdd(path: str | os.PathLike) -> PointCache:
    """Read an MDD file; malformed files raise FormatError with a byte offset."""
    data = _read_bytes(path)
    if len(data) < _MDD_HEADER.size:
        raise FormatError(path, "truncated: header needs 8 bytes", offset=len(data))
    frames, points = _MDD_HEADER.unpack_from(data)
    if frames < 0:
        raise FormatError(path, f"frame count {frames} is negative", offset=0)
    if points <= 0:
        raise FormatError(path, f"point count {points} must be positive", offset=4)
    _check_size(path, data, 8 + 4 * frames + 12 * points * frames,
                f"{frames} frames of {points} points")
    times = np.frombuffer(data, dtype=">f4", count=frames, offset=8).astype(np.float64)
    if not np.isfinite(times).all():
        raise FormatError(path, "frame time is NaN or infinite",
                          offset=8 + 4 * int(np.flatnonzero(~np.isfinite(times))[0]))
    positions = _decode_frames(path, data, 8 + 4 * frames, frames, points, ">f4")
    return PointCache(positions, times=times)


def write_mdd(path: str | os.PathLike, frames, fps: float = 25.0, times=None) -> None:
    """Write frames (F, n, 3) as an MDD file, atomically. Frame times are
    `times` (seconds) when given, else frame / fps."""
    array = _frames_argument(frames)
    count = array.shape[0]
    if times is None and not (np.isfinite(fps) and fps > 0):
        raise ValueError(f"fps: must be a positive number of frames per second, got {fps!r}")
    stamps = (np.arange(count) / float(fps)) if times is None else as_float64(times, "times")
    check_shape(stamps, "times", (count,))
    if not (np.isfinite(stamps).all() and np.abs(stamps).max(initial=0) <= FLOAT32_MAX):
        raise ValueError("times: frame times must be finite 32-bit numbers")
    with atomic_file(path) as handle:
        handle.write(_MDD_HEADER.pack(count, array.shape[1]))
        handle.write(stamps.astype(">f4").tobytes())
        handle.write(array.astype(">f4").tobytes())
