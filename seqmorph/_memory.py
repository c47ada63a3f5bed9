"""Checking a large allocation against the memory this machine has, before
making it: on Linux an allocation past it may succeed and the process be
killed later, in the middle of a user's Blender session."""
from __future__ import annotations

import contextlib

from .errors import SizeError

__all__ = ["available_bytes", "check_fits"]


def available_bytes() -> int | None:
    """MemAvailable of /proc/meminfo in bytes, or None where it is unknown."""
    with contextlib.suppress(OSError, ValueError, IndexError):
        with open("/proc/meminfo", encoding="ascii") as meminfo:
            for line in meminfo:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    return None


def _size(count: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6)):
        if count >= scale:
            return f"{count / scale:.1f} {unit}"
    return f"{count / 1e3:.0f} kB"


def check_fits(nbytes: float, what: str, hint: str) -> None:
    """Raise SizeError when `what` needs more than the available memory."""
    available = available_bytes()
    if available is not None and nbytes > available:
        raise SizeError(f"{what} needs {_size(nbytes)}, more than the {_size(available)} of "
                        f"memory available: {hint}")
