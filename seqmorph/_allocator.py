"""`python -m seqmorph ...` with glibc's allocator tuned for a batch command,
in place, before numpy loads (a library imported into someone else's
process, Blender's, leaves its allocator alone).

A cold command spent a fifth of its time in the kernel handing it memory
4 KB at a time (a Strategy I transfer cat -> lion: 26,000 page faults,
0.14 s of system time in 0.74 s), as glibc gives freed arrays back and
maps large ones afresh. Tuned:

- mmap_threshold 32 MB (glibc's largest): arrays below it come from the
  heap, where freed memory is used again, not freshly mapped each time;
  larger ones are mapped, in huge pages as numpy asks;
- trim_threshold 1 GB: freed memory at the heap's top is kept for the
  next array instead of given back. Setting either ends glibc's own moving
  of the other, so both are set;
- the heap in transparent huge pages (where the kernel offers them on
  request, madvise): the heap is grown once by HEAP_RESERVE, address space
  that costs nothing until touched, and that range advised MADV_HUGEPAGE,
  as glibc.malloc.hugetlb=1 advises each growth of it (huge pages with only
  the trim threshold set mapped every array over 128 kB afresh: 1.07 s).

Measured (the transfer above, cold, alternating): 0.73-0.77 -> 0.55-0.58 s,
5,000 page faults; xparam cat -> lion 1.17 -> 1.05 s. These were first set
as GLIBC_TUNABLES, which glibc reads only when a process starts, by
restarting the command once: a second interpreter start, some 20 ms of
every command. Set in place (mallopt; the heap advised as glibc would),
medians of 10-12 alternated cold runs: xparam cat -> lion 0.783 -> 0.761 s,
the transfer 0.548 -> 0.530 s, the same as with the tunables set before
the start (0.761, 0.528 s).

A user's own GLIBC_TUNABLES is kept: each glibc.malloc setting it names
(mmap_threshold, trim_threshold, hugetlb: the heap's advice) is left as
the user set it; SEQMORPH_TUNE_ALLOCATOR=0 leaves the allocator alone.
"""
from __future__ import annotations

import os
import sys

__all__ = ["tune_in_place"]

# mallopt's parameters (glibc's malloc.h), each with the tunable that names it
M_TRIM_THRESHOLD, M_TOP_PAD, M_MMAP_THRESHOLD = -1, -2, -3
SETTINGS = (("glibc.malloc.mmap_threshold", M_MMAP_THRESHOLD, 32 << 20),
            ("glibc.malloc.trim_threshold", M_TRIM_THRESHOLD, 1 << 30))
HEAP_RESERVE = 256 << 20   # the heap grown by this much at once, to advise it whole
GROW_BLOCK = 8 << 20       # asked for to make it grow: more than its top has free
DEFAULT_TOP_PAD = 128 << 10  # glibc's own growth step, restored after
HUGE_PAGE = 2 << 20
MADV_HUGEPAGE = 14


def _glibc_version() -> tuple[int, int] | None:
    """glibc's (major, minor), or None for another C library."""
    try:
        name, version = os.confstr("CS_GNU_LIBC_VERSION").split()
        major, minor = version.split(".")[:2]
        return (int(major), int(minor)) if name == "glibc" else None
    except (AttributeError, OSError, ValueError):
        return None


def _libc():
    """The process's C library through ctypes, its calls typed."""
    import ctypes

    libc = ctypes.CDLL(None, use_errno=True)
    libc.malloc.restype = libc.sbrk.restype = ctypes.c_void_p
    libc.malloc.argtypes = [ctypes.c_size_t]
    libc.free.argtypes = [ctypes.c_void_p]
    libc.sbrk.argtypes = [ctypes.c_ssize_t]
    libc.madvise.argtypes = [ctypes.c_void_p, ctypes.c_size_t, ctypes.c_int]
    libc.mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    return libc


def _advise_heap(libc) -> None:
    """Grow the heap by HEAP_RESERVE now and advise huge pages for it: a
    block larger than the space left at the heap's top (glibc gives back
    all but 128 kB there, and Python's start has freed little) makes glibc
    grow it, by the block and the padding."""
    libc.mallopt(M_TOP_PAD, HEAP_RESERVE)
    block = libc.malloc(GROW_BLOCK)
    try:
        end = libc.sbrk(0)
        if block and end:
            start = -(-block // HUGE_PAGE) * HUGE_PAGE
            # only the heap just grown: a block glibc had to map elsewhere
            # (a heap that cannot grow; sbrk's (void *) -1) is not below it
            if 0 < end - start <= GROW_BLOCK + HEAP_RESERVE + HUGE_PAGE:
                libc.madvise(start, end - start, MADV_HUGEPAGE)  # refused: small pages
    finally:
        libc.free(block)
        libc.mallopt(M_TOP_PAD, DEFAULT_TOP_PAD)


def tune_in_place() -> None:
    """Tune glibc's allocator (see the module docstring) when this is a
    seqmorph command (`python -m seqmorph...`: while the package loads for
    -m, sys.argv[0] is "-m") on glibc; else, or where the C library cannot
    be reached, leave it as it is."""
    if sys.argv[:1] != ["-m"]:
        return  # a library import: the common case, decided first
    if _glibc_version() is None or os.environ.get("SEQMORPH_TUNE_ALLOCATOR") == "0":
        return
    tunables = os.environ.get("GLIBC_TUNABLES", "")
    try:
        libc = _libc()
    except (OSError, AttributeError):
        return
    for tunable, parameter, value in SETTINGS:
        if tunable not in tunables:
            libc.mallopt(parameter, value)
    if "glibc.malloc.hugetlb" not in tunables:
        _advise_heap(libc)
