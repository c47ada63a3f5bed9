"""`python -m seqmorph ...` restarted once, before numpy loads, with glibc's
allocator tuned for a batch command (GLIBC_TUNABLES, which glibc reads only
when a process starts; a library imported into someone else's process,
Blender's, leaves its allocator alone).

A cold command spent a fifth of its time in the kernel handing it memory
4 KB at a time (a Strategy I transfer cat -> lion: 26,000 page faults,
0.14 s of system time in 0.74 s), as glibc gives freed arrays back and
maps large ones afresh. Tuned:

- glibc.malloc.hugetlb=1: the heap in transparent huge pages (madvise;
  where the kernel offers them);
- mmap_threshold 32 MB (glibc's largest): arrays below it come from the
  heap, where freed memory is used again, not freshly mapped each time;
  larger ones are mapped, in huge pages as numpy asks;
- trim_threshold 1 GB: freed memory at the heap's top is kept for the
  next array instead of given back. Setting either threshold ends glibc's
  own moving of the other, so both are set (huge pages with only the trim
  threshold set mapped every array over 128 kB afresh: 1.07 s).

Measured (the transfer above, cold, alternating): 0.73-0.77 -> 0.55-0.58 s,
5,000 page faults; xparam cat -> lion 1.17 -> 1.05 s; the 135k-vertex
horse's bind and xparam 22.3 -> 20.8 s. A user's own GLIBC_TUNABLES is kept:
one naming glibc.malloc.hugetlb stops the restart, others are added to;
SEQMORPH_TUNE_ALLOCATOR=0 stops it too.
"""
from __future__ import annotations

import os
import sys

__all__ = ["restart_tuned"]

TUNABLES = ("glibc.malloc.hugetlb=1", "glibc.malloc.mmap_threshold=33554432",
            "glibc.malloc.trim_threshold=1073741824")
FIRST_GLIBC = (2, 35)  # the first with glibc.malloc.hugetlb


def _glibc_version() -> tuple[int, int] | None:
    """glibc's (major, minor), or None for another C library."""
    try:
        name, version = os.confstr("CS_GNU_LIBC_VERSION").split()
        major, minor = version.split(".")[:2]
        return (int(major), int(minor)) if name == "glibc" else None
    except (AttributeError, OSError, ValueError):
        return None


def restart_tuned() -> None:
    """Replace this process by the same command with the tuned allocator,
    when it is a seqmorph command (`python -m seqmorph...`: while the
    package loads for -m, sys.argv[0] is "-m") on glibc 2.35 or later not
    tuned yet; else return and run as it is (an exec that fails too)."""
    if sys.argv[:1] != ["-m"]:
        return  # a library import: the common case, decided first
    tunables = os.environ.get("GLIBC_TUNABLES", "")
    version = _glibc_version()
    if (not sys.executable or not getattr(sys, "orig_argv", None)
            or "glibc.malloc.hugetlb" in tunables or version is None or version < FIRST_GLIBC
            or os.environ.get("SEQMORPH_TUNE_ALLOCATOR") == "0"):
        return
    # the user's own settings kept, ours added where the user set none
    ours = [t for t in TUNABLES if t.split("=")[0] not in tunables]
    environment = dict(os.environ, GLIBC_TUNABLES=":".join(filter(None, [tunables, *ours])))
    try:
        os.execve(sys.executable, sys.orig_argv, environment)
    except OSError:
        return
