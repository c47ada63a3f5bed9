"""The exceptions seqmorph raises.

Every error is a :class:`SeqmorphError`; the ones about bad input are also
``ValueError``, so ``except ValueError`` keeps working for numpy users.
``MeshError`` and ``SolverError`` are defined by the C extension, which
raises them from its kernels.
"""
from __future__ import annotations

import os

from ._core import MeshError, SeqmorphError, SolverError

__all__ = ["SeqmorphError", "ArgumentError", "MeshError", "SolverError", "FormatError",
           "RigError", "SizeError", "CacheWarning", "RigWarning"]


class FormatError(SeqmorphError, ValueError):
    """A file is malformed. ``path`` names it; ``line`` (text formats) or
    ``offset`` (binary formats, in bytes) says where."""

    def __init__(self, path: str | os.PathLike, message: str, *, line: int | None = None,
                 offset: int | None = None):
        self.path = os.fspath(path)
        self.line = line
        self.offset = offset
        where = self.path
        if line is not None:
            where += f":{line}"
        elif offset is not None:
            where += f": byte {offset}"
        super().__init__(f"{where}: {message}")


class ArgumentError(SeqmorphError, ValueError):
    """An argument is unusable: an array of the wrong shape or type, a
    weight outside [0, 1], an unknown strategy, counts that do not match.
    The message names the argument."""


class RigError(SeqmorphError, ValueError):
    """A rig is invalid or two rigs do not match; the message names the joint."""


class CacheWarning(UserWarning):
    """A cache could not be written (a read-only folder, a full disk): the
    work goes on without it, only a later run is not faster."""


class RigWarning(UserWarning):
    """A rig binds, but looks wrong for its mesh (its up axis, say): the
    work goes on, and the message says what to check."""


class SizeError(SeqmorphError, ValueError):
    """An input whose work would not fit in this machine's memory; the
    message says how much it needs, how much there is, and what to do."""
