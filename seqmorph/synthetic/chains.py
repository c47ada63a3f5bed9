"""Synthetic chain characters (stress characters): a body with joints in a
line and no branch, as a worm, a snake or a tentacle has.

- worm: short and fat, lying straight;
- snake: long and thin, lying in an S on the ground.

Both have the joints CHAIN_JOINTS; their rigs are written rooted at the
middle of the body (a joint with two neighbours, which seqmorph re-roots).
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .bodies import Character, build_character

__all__ = ["CHAIN_JOINTS", "CHAINS", "make_chain"]

SEGMENTS = 7
CHAIN_JOINTS = ([("tail_end", None)] + [(f"body_{k}", "tail_end" if k == 1 else f"body_{k - 1}")
                                         for k in range(1, SEGMENTS + 1)]
                + [("head_end", f"body_{SEGMENTS}")])


@dataclasses.dataclass(frozen=True)
class _Chain:
    length: float
    radius: float
    taper: float       # tip radius over body radius
    wave: float        # the S's amplitude, of the length
    scale: float
    spacing: float


CHAINS = {
    "worm": _Chain(length=1.0, radius=0.09, taper=0.6, wave=0.0, scale=1.0, spacing=0.02),
    "snake": _Chain(length=1.6, radius=0.045, taper=0.4, wave=0.08, scale=1.3, spacing=0.014),
}


def make_chain(name: str, detail: float = 1.0) -> Character:
    """One of CHAINS; `detail` > 1 meshes it finer."""
    p = CHAINS[name]
    count = len(CHAIN_JOINTS)
    s = np.linspace(0.0, 1.0, count)
    x = {n: (p.length * t, p.radius + 0.01,
             p.wave * p.length * np.sin(2 * np.pi * t)) for (n, _), t in zip(CHAIN_JOINTS, s)}
    r = {n: p.radius * (1 - (1 - p.taper) * abs(2 * t - 1) ** 3)
         for (n, _), t in zip(CHAIN_JOINTS, s)}
    return build_character(name, "chain", CHAIN_JOINTS, x, r, lambda _: (0.0, 1.0, 0.0),
                           p.spacing / detail, p.scale, 3 * p.radius,
                           root=f"body_{SEGMENTS // 2 + 1}")
