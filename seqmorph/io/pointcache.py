"""Point caches for Blender's Mesh Cache modifier.

PC2: a 32-byte little-endian header ``POINTCACHE2\\0``, int32 version (1),
int32 point count, float32 start frame, float32 sample rate, int32 sample
count, then samples x points x 3 float32.
MDD: big-endian int32 frame count and point count, frame times in seconds
(float32), then frames x points x 3 float32.

Files are read block by block (positioned reads, so a file another
program shortens meanwhile gives an error, never a crash), so reading one
costs its float64 frames only, and convert_cache streams one format into
the other in a few megabytes whatever the file's size.
"""
from __future__ import annotations

import dataclasses
import os
import stat
import struct

import numpy as np

from .._arrays import as_float64, check_shape
from .._memory import check_fits
from ..errors import ArgumentError, FormatError
from .atomic import atomic_file

__all__ = ["PointCache", "read_pc2", "write_pc2", "read_mdd", "write_mdd", "convert_cache"]

BLOCK_VALUES = 1 << 20  # float32 values decoded (checked, converted, written) at a time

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


class _Source:
    """A cache file open for positioned reads (a pipe or other stream is read
    whole first); len() is its size."""

    def __init__(self, path):
        self.path = path
        try:
            self._handle = open(path, "rb")
            info = os.fstat(self._handle.fileno())
            self._whole = None if stat.S_ISREG(info.st_mode) else self._handle.read()
        except OSError as exc:
            raise FormatError(path, exc.strerror or str(exc)) from None
        self._size = info.st_size if self._whole is None else len(self._whole)

    def __enter__(self):
        return self

    def __exit__(self, *_exc):
        self._handle.close()

    def __len__(self) -> int:
        return self._size

    def read(self, offset: int, count: int) -> bytes:
        if self._whole is not None:
            data = self._whole[offset:offset + count]
        else:
            try:
                data = os.pread(self._handle.fileno(), count, offset)
            except OSError as exc:
                raise FormatError(self.path, exc.strerror or str(exc), offset=offset) from None
        if len(data) != count:
            raise FormatError(self.path, "the file ended early (did it change while it was "
                                         "read?)", offset=offset + len(data))
        return data


def _check_size(path, size: int, expected: int, what: str) -> None:
    if size < expected:
        raise FormatError(path, f"truncated: {what} needs {expected} bytes, file ends",
                          offset=size)
    if size > expected:
        raise FormatError(path, f"{size - expected} bytes after the end of {what}",
                          offset=expected)


@dataclasses.dataclass
class _Layout:
    """Where a cache file's frames are: `frames` x `points` x 3 float32 of
    `dtype` from byte `offset`, with the file's timing."""

    frames: int
    points: int
    offset: int
    dtype: str
    start_frame: float = 0.0
    sample_rate: float = 1.0
    times: np.ndarray | None = None


def _blocks(source: _Source, at: _Layout):
    """(first value, block) over the frames' float32 values, BLOCK_VALUES at
    a time, each block checked: a NaN or infinite value is reported with its
    byte offset."""
    count = at.frames * at.points * 3
    for start in range(0, count, BLOCK_VALUES):
        size = min(BLOCK_VALUES, count - start)
        block = np.frombuffer(source.read(at.offset + 4 * start, 4 * size), dtype=at.dtype)
        bad = np.flatnonzero(~np.isfinite(block))
        if bad.size:
            raise FormatError(source.path, "coordinate is NaN or infinite",
                              offset=at.offset + 4 * (start + int(bad[0])))
        yield start, block


def _decode_frames(source: _Source, at: _Layout) -> np.ndarray:
    """The frames as float64 (frames, points, 3)."""
    count = at.frames * at.points * 3
    check_fits(8 * count, f"{source.path}: {at.frames} frames of {at.points} points",
               "read fewer frames at a time (seqmorph convert streams a cache without "
               "reading it whole)")
    out = np.empty(count, dtype=np.float64)
    for start, block in _blocks(source, at):
        out[start:start + len(block)] = block
    return out.reshape(at.frames, at.points, 3)


def _pc2_layout(source: _Source) -> _Layout:
    path = source.path
    if len(source) < _PC2_HEADER.size:
        raise FormatError(path, f"truncated: header needs {_PC2_HEADER.size} bytes",
                          offset=len(source))
    signature, version, points, start, rate, samples = _PC2_HEADER.unpack(
        source.read(0, _PC2_HEADER.size))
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
    _check_size(path, len(source), _PC2_HEADER.size + 12 * points * samples,
                f"{samples} samples of {points} points")
    return _Layout(samples, points, _PC2_HEADER.size, "<f4", float(start), float(rate))


def read_pc2(path: str | os.PathLike) -> PointCache:
    """Read a PC2 file; malformed files raise FormatError with a byte offset."""
    with _Source(path) as source:
        at = _pc2_layout(source)
        return PointCache(_decode_frames(source, at), start_frame=at.start_frame,
                          sample_rate=at.sample_rate)


def _frames_argument(frames) -> np.ndarray:
    array = as_float64(frames, "frames")
    check_shape(array, "frames", (None, None, 3))
    if array.shape[1] == 0:
        raise ArgumentError("frames: a point cache needs at least one point")
    if not np.isfinite(array).all():
        raise ArgumentError("frames: coordinates are NaN or infinite")
    if np.abs(array).max() > FLOAT32_MAX:
        raise ArgumentError(f"frames: coordinates reach {np.abs(array).max():.3g}, past what a "
                            "point cache's 32-bit floats hold (it would read back as infinite)")
    return array


def write_pc2(path: str | os.PathLike, frames, start_frame: float = 0.0,
              sample_rate: float = 1.0) -> None:
    """Write frames (F, n, 3) as a PC2 file, atomically."""
    array = _frames_argument(frames)
    for name, value in (("start_frame", start_frame), ("sample_rate", sample_rate)):
        if not (np.isfinite(value) and abs(value) <= FLOAT32_MAX):
            raise ArgumentError(f"{name}: must be a finite 32-bit number, got {value!r}")
    if not sample_rate > 0:
        raise ArgumentError(f"sample_rate: must be positive, got {sample_rate!r}")
    header = _PC2_HEADER.pack(_PC2_SIGNATURE, 1, array.shape[1], start_frame, sample_rate,
                              array.shape[0])
    with atomic_file(path) as handle:
        handle.write(header)
        handle.write(array.astype("<f4").tobytes())


def _mdd_layout(source: _Source) -> _Layout:
    path = source.path
    if len(source) < _MDD_HEADER.size:
        raise FormatError(path, "truncated: header needs 8 bytes", offset=len(source))
    frames, points = _MDD_HEADER.unpack(source.read(0, _MDD_HEADER.size))
    if frames < 0:
        raise FormatError(path, f"frame count {frames} is negative", offset=0)
    if points <= 0:
        raise FormatError(path, f"point count {points} must be positive", offset=4)
    _check_size(path, len(source), 8 + 4 * frames + 12 * points * frames,
                f"{frames} frames of {points} points")
    times = np.frombuffer(source.read(8, 4 * frames), dtype=">f4").astype(np.float64)
    if not np.isfinite(times).all():
        raise FormatError(path, "frame time is NaN or infinite",
                          offset=8 + 4 * int(np.flatnonzero(~np.isfinite(times))[0]))
    return _Layout(frames, points, 8 + 4 * frames, ">f4", times=times)


def read_mdd(path: str | os.PathLike) -> PointCache:
    """Read an MDD file; malformed files raise FormatError with a byte offset."""
    with _Source(path) as source:
        at = _mdd_layout(source)
        return PointCache(_decode_frames(source, at), times=at.times)


def write_mdd(path: str | os.PathLike, frames, fps: float = 25.0, times=None) -> None:
    """Write frames (F, n, 3) as an MDD file, atomically. Frame times are
    `times` (seconds) when given, else frame / fps."""
    array = _frames_argument(frames)
    count = array.shape[0]
    if times is None and not (np.isfinite(fps) and fps > 0):
        raise ArgumentError(f"fps: must be a positive number of frames per second, got {fps!r}")
    stamps = (np.arange(count) / float(fps)) if times is None else as_float64(times, "times")
    check_shape(stamps, "times", (count,))
    if not (np.isfinite(stamps).all() and np.abs(stamps).max(initial=0) <= FLOAT32_MAX):
        raise ArgumentError("times: frame times must be finite 32-bit numbers")
    with atomic_file(path) as handle:
        handle.write(_MDD_HEADER.pack(count, array.shape[1]))
        handle.write(stamps.astype(">f4").tobytes())
        handle.write(array.astype(">f4").tobytes())


def convert_cache(source: str | os.PathLike, out: str | os.PathLike, fps: float = 25.0) -> tuple:
    """Convert a .pc2 or .mdd point cache into another (by `out`'s ending),
    streaming: block by block, atomically, never holding the file in memory.
    MDD's frame times become PC2's start frame and sample rate (times
    `fps`), PC2's frames MDD times at `fps`. Returns (frames, points)."""
    source, out = os.fspath(source), os.fspath(out)
    if not (np.isfinite(fps) and fps > 0):
        raise ArgumentError(f"fps: must be a positive number of frames per second, got {fps!r}")
    with _Source(source) as reading:
        at = (_pc2_layout if source.lower().endswith(".pc2") else _mdd_layout)(reading)
        if out.lower().endswith(".pc2"):
            start, rate = at.start_frame, at.sample_rate
            if at.times is not None and len(at.times):
                start = float(at.times[0] * fps)
                rate = float((at.times[1] - at.times[0]) * fps) if len(at.times) > 1 else 1.0
            header = _PC2_HEADER.pack(_PC2_SIGNATURE, 1, at.points, start,
                                      rate if rate > 0 else 1.0, at.frames)
            dtype = "<f4"
        else:
            stamps = ((at.start_frame + at.sample_rate * np.arange(at.frames)) / fps
                      if at.times is None else at.times)
            header = _MDD_HEADER.pack(at.frames, at.points) + stamps.astype(">f4").tobytes()
            dtype = ">f4"
        with atomic_file(out) as handle:
            handle.write(header)
            for _, block in _blocks(reading, at):
                handle.write(block.astype(dtype).tobytes())
    return at.frames, at.points
