"""A `python -m seqmorph` command restarts once with glibc's allocator tuned
(seqmorph/_allocator.py, issue 20); a library import, a user's own
settings and a failed exec leave the process as it is."""
import os
import pathlib
import subprocess
import sys

import pytest

from seqmorph import _allocator

OURS = ":".join(_allocator.TUNABLES)


@pytest.fixture
def execs(monkeypatch):
    """The execve calls restart_tuned makes, recorded instead of made, in a
    process that looks like a `-m seqmorph` command on glibc 2.36."""
    calls = []
    monkeypatch.setattr(_allocator.os, "execve", lambda *call: calls.append(call))
    monkeypatch.setattr(sys, "argv", ["-m"])
    monkeypatch.setattr(sys, "orig_argv", ["python3", "-m", "seqmorph", "transfer"])
    monkeypatch.setattr(_allocator, "_glibc_version", lambda: (2, 36))
    monkeypatch.delenv("GLIBC_TUNABLES", raising=False)
    monkeypatch.delenv("SEQMORPH_TUNE_ALLOCATOR", raising=False)
    return calls


def test_a_command_restarts_with_the_same_arguments_and_the_tunables(execs):
    _allocator.restart_tuned()
    [(path, arguments, environment)] = execs
    assert path == sys.executable
    assert arguments == ["python3", "-m", "seqmorph", "transfer"]
    assert environment["GLIBC_TUNABLES"] == OURS
    assert all(environment[k] == v for k, v in os.environ.items())


def test_the_users_tunables_are_kept_and_added_to(execs, monkeypatch):
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.malloc.mmap_threshold=65536:glibc.rtld.x=1")
    _allocator.restart_tuned()
    [(_, _, environment)] = execs
    assert environment["GLIBC_TUNABLES"] == ("glibc.malloc.mmap_threshold=65536:glibc.rtld.x=1:"
                                             "glibc.malloc.hugetlb=1:"
                                             "glibc.malloc.trim_threshold=1073741824")


@pytest.mark.parametrize("change", [
    lambda m: m.setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=0"),  # the user's, or ours already
    lambda m: m.setenv("SEQMORPH_TUNE_ALLOCATOR", "0"),
    lambda m: m.setattr(sys, "argv", ["/some/script.py"]),           # a library import
    lambda m: m.setattr(sys, "argv", ["-c"]),
    lambda m: m.setattr(_allocator, "_glibc_version", lambda: None),  # musl, another system
    lambda m: m.setattr(_allocator, "_glibc_version", lambda: (2, 34)),
    lambda m: m.setattr(sys, "executable", ""),
])
def test_no_restart_where_it_does_not_belong(execs, monkeypatch, change):
    change(monkeypatch)
    _allocator.restart_tuned()
    assert execs == []


def test_a_failed_exec_runs_on_as_it_is(execs, monkeypatch):
    def refuse(*_):
        raise PermissionError("no exec here")
    monkeypatch.setattr(_allocator.os, "execve", refuse)
    _allocator.restart_tuned()  # returns


def test_the_glibc_version_is_read_or_none():
    version = _allocator._glibc_version()
    assert version is None or (len(version) == 2 and version >= (2, 0))


@pytest.mark.skipif((_allocator._glibc_version() or (0, 0)) < _allocator.FIRST_GLIBC,
                    reason="no glibc with glibc.malloc.hugetlb here")
def test_the_restarted_process_is_the_same_one_with_the_tunables():
    # sys.argv[0] is "-m" while `python -m seqmorph` loads the package: the
    # child restarts itself (the same -c code), then runs on tuned
    code = ("import sys; sys.argv[0] = '-m'; import seqmorph, os; "
            "print(os.getpid(), os.environ['GLIBC_TUNABLES'])")
    environment = {k: v for k, v in os.environ.items()
                   if k not in ("GLIBC_TUNABLES", "SEQMORPH_TUNE_ALLOCATOR")}
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True,
                             env=environment, cwd=pathlib.Path(__file__).parents[1])
    out, _ = child.communicate(timeout=60)
    assert child.returncode == 0
    pid, tunables = out.split()
    assert int(pid) == child.pid  # replaced in place: the caller's process, not a new one
    assert tunables == OURS
