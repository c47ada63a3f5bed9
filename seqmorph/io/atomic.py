"""Writing outputs so that nothing is left half-written and nothing of the
user's is lost.

Everything is written under a temporary name beside the destination and
renamed into place at the end. The temporary names carry this host and
process (`.seqmorph-tmp-HOST-PID-...`), so what a killed run left behind is
recognised and removed by the next write into that folder, and a live
run's is not. A directory output is swapped in with one atomic exchange
(Linux renameat2), so its path holds the old output or the new one at
every instant. A directory seqmorph writes holds OUTPUT_MARK, the names it
wrote; an existing directory is replaced only when it is empty or holds
nothing but those, never when it holds anything else (check_output).
Files and folders get the modes the umask gives (a replaced file keeps its
own), so the other users of a render farm can read them.
"""
from __future__ import annotations

import contextlib
import ctypes
import errno
import glob
import json
import os
import shutil
import socket
import tempfile

from ..errors import SeqmorphError

__all__ = ["OutputError", "OUTPUT_MARK", "atomic_file", "atomic_directory", "check_output"]

OUTPUT_MARK = ".seqmorph-output"
_TMP = ".seqmorph-tmp-"


class OutputError(SeqmorphError, ValueError):
    """An output path cannot be written without losing something, or at all."""


def _own_prefix() -> str:
    return f"{_TMP}{socket.gethostname()}-{os.getpid()}-"


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def sweep_leftovers(directory: str) -> None:
    """Remove what killed seqmorph runs on this host left in `directory`
    (nothing to do inside a temporary folder of a run still writing: the
    frames of a sequence are written there one by one)."""
    if os.path.basename(os.path.abspath(directory)).startswith(_TMP):
        return
    host = socket.gethostname()
    for entry in glob.glob(os.path.join(glob.escape(directory), f"{_TMP}{glob.escape(host)}-*")):
        pid = os.path.basename(entry)[len(_TMP) + len(host) + 1:].split("-", 1)[0]
        if not pid.isdigit() or _alive(int(pid)):
            continue
        with contextlib.suppress(OSError):
            if os.path.isdir(entry) and not os.path.islink(entry):
                shutil.rmtree(entry)
            else:
                os.unlink(entry)


def _umask() -> int:
    with contextlib.suppress(OSError, ValueError):
        with open("/proc/self/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    mask = os.umask(0o022)  # no /proc: read it by setting it, and put it back
    os.umask(mask)
    return mask


def _inside(path: str, folder: str) -> bool:
    path, folder = os.path.realpath(path), os.path.realpath(folder)
    return path == folder or path.startswith(folder.rstrip(os.sep) + os.sep)


def check_output(path: str | os.PathLike, *, directory: bool, inputs=()) -> None:
    """Raise OutputError unless `path` can take a new output (a directory
    with `directory`, else a file) without losing anything: its folder
    exists and is writable, it holds none of `inputs` (paths or globs), and
    an existing directory there is empty or holds only what seqmorph wrote
    into it (OUTPUT_MARK). Called before the work, so a bad OUT costs
    nothing."""
    path = os.path.abspath(os.fspath(path))
    parent = os.path.dirname(path)
    if not os.path.isdir(parent):
        raise OutputError(f"{path}: its folder {parent} does not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise OutputError(f"{path}: its folder {parent} is not writable")
    for given in inputs:
        if not given:
            continue
        given = os.fspath(given)
        literal = given[:min((given.find(c) for c in "*?[" if c in given), default=len(given))]
        if literal and _inside(literal if literal == given else os.path.dirname(literal) or ".",
                               path):
            raise OutputError(f"{path}: it holds the input {given}; write the output elsewhere")
    if not os.path.lexists(path):
        return
    if not directory:
        if os.path.isdir(path):
            raise OutputError(f"{path}: is a directory; name a file")
        return
    if not os.path.isdir(path) or os.path.islink(path):
        raise OutputError(f"{path}: exists and is not a directory; name a new or empty folder")
    entries = set(os.listdir(path))
    if not entries:
        return
    written = set()
    if OUTPUT_MARK in entries:
        with contextlib.suppress(OSError, ValueError, TypeError):
            with open(os.path.join(path, OUTPUT_MARK), encoding="utf-8") as handle:
                written = {str(name) for name in json.load(handle)["written"]}
    others = sorted(entries - written - {OUTPUT_MARK})
    if others:
        shown = ", ".join(others[:5]) + (" ..." if len(others) > 5 else "")
        made = ("holds files seqmorph did not write" if written
                else "is a folder seqmorph did not make")
        raise OutputError(f"{path}: {made} ({shown}); seqmorph replaces only its own outputs, "
                          "so name a new or empty folder")


@contextlib.contextmanager
def atomic_file(path: str | os.PathLike, mode: str = "wb"):
    """Open a temporary file beside `path`; on success it replaces `path`,
    on any error it is removed and `path` is untouched."""
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    sweep_leftovers(directory)
    fd, tmp = tempfile.mkstemp(prefix=_own_prefix(), dir=directory)
    try:
        try:
            kept = os.stat(path).st_mode & 0o7777
        except OSError:
            kept = 0o666 & ~_umask()
        os.chmod(tmp, kept)
        with os.fdopen(fd, mode) as handle:
            yield handle
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and exc.errno is not None and exc.filename in (None, tmp):
            # name the destination, not the temporary
            raise OSError(exc.errno, exc.strerror, path) from None
        raise


def _exchange(a: str, b: str) -> bool:
    """Swap two paths in one step (Linux renameat2 RENAME_EXCHANGE); False
    where the system or the filesystem cannot."""
    libc = ctypes.CDLL(None, use_errno=True)
    renameat2 = getattr(libc, "renameat2", None)
    if renameat2 is None:
        return False
    at_cwd, exchange = -100, 2
    if renameat2(at_cwd, os.fsencode(a), at_cwd, os.fsencode(b), exchange) == 0:
        return True
    code = ctypes.get_errno()
    if code in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(code, os.strerror(code), b)


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike, inputs=()):
    """Yield a temporary directory beside `path`; on success it takes the
    place of `path` (see check_output for when an existing directory may be
    replaced), on any error it is removed and `path` is untouched."""
    path = os.path.abspath(os.fspath(path))
    parent = os.path.dirname(path)
    check_output(path, directory=True, inputs=inputs)
    sweep_leftovers(parent)
    tmp = tempfile.mkdtemp(prefix=_own_prefix(), dir=parent)
    try:
        os.chmod(tmp, 0o777 & ~_umask())
        yield tmp
        with open(os.path.join(tmp, OUTPUT_MARK), "w", encoding="utf-8") as handle:
            json.dump({"written": sorted(os.listdir(tmp))}, handle)
        check_output(path, directory=True, inputs=inputs)  # nothing of the user's came meanwhile
        if not os.path.isdir(path):
            os.replace(tmp, path)
        elif _exchange(tmp, path):
            shutil.rmtree(tmp, ignore_errors=True)  # it holds the previous output now
        else:
            old = tempfile.mkdtemp(prefix=_own_prefix(), dir=parent)
            os.replace(path, os.path.join(old, "previous"))
            os.replace(tmp, path)
            shutil.rmtree(old, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
