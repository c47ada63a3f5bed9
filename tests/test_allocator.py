"""A `python -m seqmorph` command tunes glibc's allocator in place
(seqmorph/_allocator.py, issue 20); a library import, a user's own settings
and a C library out of reach leave the process as it is."""
import os
import pathlib
import subprocess
import sys

import pytest

from seqmorph import _allocator

MB = 1 << 20
HEAP_TOP = 0x7000000  # where the fake heap ends once grown


class FakeLibc:
    """The calls tune_in_place makes, recorded: a heap that ends at `top`
    once asked for a block, which it gives at `block`."""

    def __init__(self, block=0x1234567, top=HEAP_TOP):
        self.calls, self.block, self.top = [], block, top

    def mallopt(self, parameter, value):
        self.calls.append(("mallopt", parameter, value))
        return 1

    def malloc(self, size):
        self.calls.append(("malloc", size))
        return self.block

    def free(self, block):
        self.calls.append(("free", block))

    def sbrk(self, increment):
        return self.top

    def madvise(self, start, length, advice):
        self.calls.append(("madvise", start, length, advice))
        return 0


@pytest.fixture
def libc(monkeypatch):
    """A fake C library in a process that looks like a `-m seqmorph`
    command on glibc 2.36, with no settings of the user's."""
    fake = FakeLibc()
    monkeypatch.setattr(_allocator, "_libc", lambda: fake)
    monkeypatch.setattr(sys, "argv", ["-m"])
    monkeypatch.setattr(_allocator, "_glibc_version", lambda: (2, 36))
    monkeypatch.delenv("GLIBC_TUNABLES", raising=False)
    monkeypatch.delenv("SEQMORPH_TUNE_ALLOCATOR", raising=False)
    return fake


def test_a_command_keeps_freed_memory_and_advises_its_heap_whole(libc):
    _allocator.tune_in_place()
    start = 0x1400000  # the block's address rounded up to a huge page
    assert libc.calls == [
        ("mallopt", _allocator.M_MMAP_THRESHOLD, 32 * MB),
        ("mallopt", _allocator.M_TRIM_THRESHOLD, 1024 * MB),
        ("mallopt", _allocator.M_TOP_PAD, _allocator.HEAP_RESERVE),
        ("malloc", _allocator.GROW_BLOCK),
        ("madvise", start, HEAP_TOP - start, _allocator.MADV_HUGEPAGE),
        ("free", 0x1234567),
        ("mallopt", _allocator.M_TOP_PAD, _allocator.DEFAULT_TOP_PAD)]


def test_the_users_tunables_are_kept(libc, monkeypatch):
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.malloc.mmap_threshold=65536:glibc.rtld.x=1")
    _allocator.tune_in_place()
    assert ("mallopt", _allocator.M_TRIM_THRESHOLD, 1024 * MB) in libc.calls
    assert not any(call[:2] == ("mallopt", _allocator.M_MMAP_THRESHOLD) for call in libc.calls)
    assert any(call[0] == "madvise" for call in libc.calls)
    libc.calls.clear()
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=0")
    _allocator.tune_in_place()
    assert [call[0] for call in libc.calls] == ["mallopt", "mallopt"]  # the thresholds only


@pytest.mark.parametrize("block, top", [
    (0x1234567, 2 ** 64 - 1),         # sbrk's (void *) -1: no heap
    (0x7F0000000000, HEAP_TOP),       # the block mapped above the heap, which did not grow
    (0x1000, 0x1000 + 1024 * MB),     # ... or far below its end
])
def test_a_block_not_from_a_grown_heap_advises_nothing_and_the_padding_is_restored(
        libc, block, top):
    libc.block, libc.top = block, top
    _allocator.tune_in_place()
    assert not any(call[0] == "madvise" for call in libc.calls)
    assert libc.calls[-2:] == [("free", block),
                               ("mallopt", _allocator.M_TOP_PAD, _allocator.DEFAULT_TOP_PAD)]


@pytest.mark.parametrize("change", [
    lambda m: m.setenv("SEQMORPH_TUNE_ALLOCATOR", "0"),
    lambda m: m.setattr(sys, "argv", ["/some/script.py"]),           # a library import
    lambda m: m.setattr(sys, "argv", ["-c"]),
    lambda m: m.setattr(_allocator, "_glibc_version", lambda: None),  # musl, another system
])
def test_no_tuning_where_it_does_not_belong(libc, monkeypatch, change):
    change(monkeypatch)
    _allocator.tune_in_place()
    assert libc.calls == []


def test_a_c_library_out_of_reach_runs_on_as_it_is(libc, monkeypatch):
    def refuse():
        raise OSError("no C library here")
    monkeypatch.setattr(_allocator, "_libc", refuse)
    _allocator.tune_in_place()  # returns


def test_the_glibc_version_is_read_or_none():
    version = _allocator._glibc_version()
    assert version is None or (len(version) == 2 and version >= (2, 0))


HEAP_REPORT = """
import sys; sys.argv[0] = '-m'
import seqmorph, ctypes, os
libc = ctypes.CDLL(None)
libc.malloc.restype = libc.sbrk.restype = ctypes.c_void_p
libc.free.argtypes = [ctypes.c_void_p]
libc.sbrk.argtypes = [ctypes.c_ssize_t]
heaps = [line.split()[0].split("-") for line in open("/proc/self/maps") if "[heap]" in line]
low, high = int(heaps[0][0], 16), int(heaps[-1][1], 16)
block = libc.malloc(8 << 20)
in_heap = low <= block < high
top = libc.sbrk(0)
libc.free(block)
heap_flags, in_heap_entry = [], False
for line in open("/proc/self/smaps"):
    if "-" in line.split()[0]:
        in_heap_entry = "[heap]" in line
    elif line.startswith("VmFlags") and in_heap_entry:
        heap_flags += line.split()[1:]
print(in_heap, libc.sbrk(0) == top, "hg" in heap_flags, "GLIBC_TUNABLES" in os.environ)
"""


@pytest.mark.skipif(_allocator._glibc_version() is None or not sys.platform.startswith("linux"),
                    reason="glibc's mallopt and Linux's /proc only")
def test_a_tuned_process_takes_arrays_from_its_advised_heap_and_keeps_them():
    # an 8 MB block, over glibc's own mmap threshold, comes from the heap
    # (which was grown HEAP_RESERVE at once), and freeing it gives nothing
    # back; the heap is advised huge pages; nothing was restarted to do it
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("GLIBC_TUNABLES", "SEQMORPH_TUNE_ALLOCATOR")}
    out = subprocess.run([sys.executable, "-c", HEAP_REPORT], capture_output=True, text=True,
                         env=environment, cwd=pathlib.Path(__file__).parents[1], timeout=60)
    assert out.returncode == 0, out.stderr
    in_heap, kept, advised, restarted = out.stdout.split()
    assert (in_heap, kept, restarted) == ("True", "True", "False")
    thp = pathlib.Path("/sys/kernel/mm/transparent_hugepage/enabled")
    assert advised == str(thp.exists())  # a kernel without huge pages refuses the advice
