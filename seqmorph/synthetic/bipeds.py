"""Synthetic bipeds on the standard 22-joint skeleton (DESIGN.md), standing
in an A-pose, facing +x:

- walker: slim, long legs;
- brawler: stocky and broad, short legs, big hands and feet, coarser.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..skeleton.standard import BIPED
from .bodies import Character, build_character

__all__ = ["BIPED_JOINTS", "BIPEDS", "make_biped"]

BIPED_JOINTS = [(name, parent) for name, (parent, _) in BIPED.items()]


@dataclasses.dataclass(frozen=True)
class _Build:
    height: float      # top of the head
    shoulders: float   # half the shoulder width
    hips: float        # half the hip width
    legs: float        # hip height, of the height
    torso_radius: float
    limb_radius: float
    scale: float
    spacing: float


BIPEDS = {
    "walker": _Build(height=1.8, shoulders=0.19, hips=0.12, legs=0.5, torso_radius=0.13,
                     limb_radius=0.055, scale=1.0, spacing=0.019),
    "brawler": _Build(height=1.6, shoulders=0.25, hips=0.14, legs=0.42, torso_radius=0.18,
                      limb_radius=0.065, scale=1.15, spacing=0.024),
}


def _skeleton(p: _Build) -> tuple[dict, dict]:
    """Rest joint positions and radii (unscaled) by joint name: the arms
    hanging out and down at 30 degrees from the sides (an A-pose), the legs
    a little apart, the feet pointing forward."""
    hip_y = p.legs * p.height
    x = {"pelvis": (0.0, hip_y + 0.06, 0.0), "spine": (0.0, hip_y + 0.22, 0.0),
         "chest": (0.0, 0.76 * p.height, 0.0), "neck": (0.0, 0.84 * p.height, 0.0),
         "head": (0.0, 0.9 * p.height, 0.0), "head_end": (0.0, p.height, 0.0)}
    r = {"pelvis": p.torso_radius, "spine": 0.9 * p.torso_radius,
         "chest": 1.05 * p.torso_radius, "neck": 0.4 * p.torso_radius,
         "head": 0.55 * p.torso_radius + 0.03, "head_end": 0.35 * p.torso_radius + 0.02}
    arm = 0.37 * p.height                      # shoulder to wrist
    down, out = np.cos(np.radians(30.0)), np.sin(np.radians(30.0))
    for side, z in (("l", -1.0), ("r", 1.0)):
        sx, sy, sz = 0.0, 0.8 * p.height, z * p.shoulders
        x[f"shoulder_{side}"] = (sx, sy, sz)
        x[f"elbow_{side}"] = (sx - 0.02, sy - 0.5 * arm * down, sz + z * 0.5 * arm * out)
        x[f"wrist_{side}"] = (sx + 0.02, sy - arm * down, sz + z * arm * out)
        x[f"hand_end_{side}"] = (sx + 0.03, sy - 1.25 * arm * down, sz + z * 1.25 * arm * out)
        x[f"hip_{side}"] = (0.0, hip_y, z * p.hips)
        x[f"knee_{side}"] = (0.02, 0.52 * hip_y, z * (p.hips + 0.01))
        x[f"ankle_{side}"] = (0.0, 0.08 * hip_y, z * (p.hips + 0.02))
        x[f"foot_end_{side}"] = (0.16 * p.height / 1.8, 0.02, z * (p.hips + 0.02))
        r[f"shoulder_{side}"] = 1.25 * p.limb_radius
        r[f"elbow_{side}"] = p.limb_radius
        r[f"wrist_{side}"] = 0.8 * p.limb_radius
        r[f"hand_end_{side}"] = 0.9 * p.limb_radius
        r[f"hip_{side}"] = 1.6 * p.limb_radius
        r[f"knee_{side}"] = 1.2 * p.limb_radius
        r[f"ankle_{side}"] = 0.9 * p.limb_radius
        r[f"foot_end_{side}"] = 0.8 * p.limb_radius
    return x, r


def _marker_direction(name: str) -> np.ndarray:
    """On the front of the body and of the legs, on the outside of the arms."""
    if name.startswith(("shoulder", "elbow", "wrist")):
        return np.array([0.0, 0.0, -1.0 if name.endswith("_l") else 1.0])
    return np.array([1.0, 0.0, 0.0])


def make_biped(name: str, detail: float = 1.0) -> Character:
    """One of BIPEDS; `detail` > 1 meshes it finer."""
    p = BIPEDS[name]
    x, r = _skeleton(p)
    return build_character(name, "biped", BIPED_JOINTS, x, r, _marker_direction,
                           p.spacing / detail, p.scale, 3 * p.torso_radius)
