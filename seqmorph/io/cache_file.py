"""Cache entries on disk: named numpy arrays in one .npz file with a digest
of their content.

A cache folder may sit beside a .blend from anywhere and be damaged,
tampered with, or not a file at all, and a cache is only ever an
optimisation: reading an entry gives None (compute it again) for anything
but an intact entry seqmorph wrote, and never blocks, runs code, or
allocates more than the file holds:

- only a regular file is opened, without blocking (a FIFO is not waited on);
- each array's declared shape must fit in the bytes stored for it (a tiny
  file declaring 10^10 floats is not allocated);
- the digest (SHA-256 over the names, dtypes, shapes and bytes) must match,
  so an entry changed after it was written is not used.
"""
from __future__ import annotations

import contextlib
import hashlib
import os
import stat
import zipfile

import numpy as np

from .atomic import atomic_file

__all__ = ["save_entry", "load_entry"]

_DIGEST_KEY = "sha256"


def _digest(arrays: dict[str, np.ndarray]) -> np.ndarray:
    digest = hashlib.sha256(b"seqmorph cache entry")
    for name in sorted(arrays):
        array = np.ascontiguousarray(arrays[name])
        digest.update(f"{name}|{array.dtype.str}|{array.shape}|".encode())
        digest.update(array.tobytes())
    return np.frombuffer(digest.digest(), dtype=np.uint8).copy()


def save_entry(path: str | os.PathLike, arrays: dict[str, np.ndarray]) -> None:
    """Write `arrays` (name -> array, no object arrays) to `path`, atomically."""
    if _DIGEST_KEY in arrays:
        raise ValueError(f"a cache entry cannot hold an array named {_DIGEST_KEY!r}")
    with atomic_file(path) as handle:
        np.savez(handle, **arrays, **{_DIGEST_KEY: _digest(arrays)})


def _member(archive: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """One .npy member (stored, as np.savez writes them: its size is what the
    file holds), its header checked against the bytes stored for it before
    anything is allocated; ValueError when it does not fit."""
    if info.compress_type != zipfile.ZIP_STORED or info.compress_size != info.file_size:
        raise ValueError(f"{info.filename}: not stored as seqmorph stores it")
    with archive.open(info) as stream:
        version = np.lib.format.read_magic(stream)
        readers = {(1, 0): np.lib.format.read_array_header_1_0,
                   (2, 0): np.lib.format.read_array_header_2_0}
        if version not in readers:
            raise ValueError(f"{info.filename}: .npy version {version}")
        shape, fortran, dtype = readers[version](stream)
        if dtype.hasobject:
            raise ValueError("object arrays are not cached")
        size = int(np.prod(shape, dtype=np.int64)) * dtype.itemsize
        header = stream.tell()
        if size < 0 or header + size != info.file_size:
            raise ValueError(f"{info.filename}: declares {size} bytes, holds "
                             f"{info.file_size - header}")
        data = bytearray(stream.read(size))  # writable, as np.load gives them
    array = np.frombuffer(data, dtype=dtype)
    return array.reshape(shape, order="F" if fortran else "C")


def load_entry(path: str | os.PathLike) -> dict[str, np.ndarray] | None:
    """The arrays of the intact entry at `path`, or None (see the module
    docstring)."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK)
    except OSError:
        return None
    with contextlib.ExitStack() as stack:
        stack.callback(os.close, fd)
        try:
            if not stat.S_ISREG(os.fstat(fd).st_mode):
                return None
            handle = stack.enter_context(os.fdopen(os.dup(fd), "rb"))
            archive = stack.enter_context(zipfile.ZipFile(handle))
            arrays = {info.filename[:-len(".npy")]: _member(archive, info)
                      for info in archive.infolist() if info.filename.endswith(".npy")}
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, MemoryError):
            return None
    stored = arrays.pop(_DIGEST_KEY, None)
    if stored is None or not np.array_equal(stored, _digest(arrays)):
        return None
    return arrays
