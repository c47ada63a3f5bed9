"""Synthetic quadrupeds on the standard 25-joint skeleton (DESIGN.md):

- tabby: long body, short legs, long tail, fine mesh;
- hound: short body, long legs, big head, short tail, coarser, bigger;
- elephant (a stress character): heavy, legs as thick as the gaps between
  them, large ear flaps hanging beside the head and a long trunk;
- sphinx (a stress character): a standing character laid down by its
  skeleton (so its mesh is posed as a real one is, parts pressed into each
  other, not merged): hind legs folded against the belly, front legs
  stretched forward on the ground, tail curled along the flank, each
  touching the body.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .bodies import Character, Flap, build_character
from .gaits import pose_mesh, turn

__all__ = ["QUADRUPED_JOINTS", "QUADRUPEDS", "make_quadruped"]

# (name, parent) in the order of DESIGN.md's quadruped; the first child of a
# joint continues its chain.
QUADRUPED_JOINTS = [("pelvis", None), ("spine", "pelvis"), ("chest", "spine"),
                    ("neck", "chest"), ("head", "neck"), ("head_end", "head"),
                    ("tail_1", "pelvis"), ("tail_2", "tail_1"), ("tail_end", "tail_2")]
for _side in ("l", "r"):
    QUADRUPED_JOINTS += [(f"shoulder_{_side}", "chest"), (f"elbow_{_side}", f"shoulder_{_side}"),
                         (f"wrist_{_side}", f"elbow_{_side}"),
                         (f"front_foot_{_side}", f"wrist_{_side}"),
                         (f"hip_{_side}", "pelvis"), (f"knee_{_side}", f"hip_{_side}"),
                         (f"ankle_{_side}", f"knee_{_side}"), (f"hind_foot_{_side}", f"ankle_{_side}")]


@dataclasses.dataclass(frozen=True)
class _Proportions:
    body: float        # pelvis to chest
    height: float      # shoulder joint height above the ground
    tail: float
    head: float
    torso_radius: float
    leg_radius: float
    scale: float
    spacing: float     # surface-nets grid spacing, before scaling
    lateral: float | None = None  # a leg's distance from the midline (default: legs apart)
    trunk: float = 0.0            # a trunk this long instead of a snout
    ears: float = 0.0             # ear flaps this tall beside the head
    pose: str = "standing"        # or "lying"


QUADRUPEDS = {
    "tabby": _Proportions(body=0.55, height=0.30, tail=0.55, head=0.16, torso_radius=0.105,
                          leg_radius=0.040, scale=1.0, spacing=0.018),
    "hound": _Proportions(body=0.45, height=0.52, tail=0.30, head=0.24, torso_radius=0.12,
                          leg_radius=0.045, scale=1.6, spacing=0.022),
    "elephant": _Proportions(body=0.50, height=0.42, tail=0.25, head=0.22, torso_radius=0.20,
                             leg_radius=0.075, lateral=0.15, trunk=0.42, ears=0.17, scale=2.4,
                             spacing=0.017),
    "sphinx": _Proportions(body=0.50, height=0.30, tail=0.45, head=0.18, torso_radius=0.11,
                           leg_radius=0.042, scale=1.2, spacing=0.017, pose="lying"),
}


def _standing(p: _Proportions) -> tuple[dict, dict]:
    """Rest joint positions and radii (unscaled) by joint name."""
    top = p.height + 0.10 + p.torso_radius
    x = {"pelvis": (0.0, top, 0.0), "spine": (p.body / 2, top + 0.01, 0.0),
         "chest": (p.body, top + 0.015, 0.0),
         "neck": (p.body + 0.12, top + 0.09, 0.0),
         "head": (p.body + 0.20, top + 0.17, 0.0),
         "head_end": (p.body + 0.20 + p.head, top + 0.14, 0.0),
         "tail_1": (-0.13, top + 0.03, 0.0),
         "tail_2": (-0.13 - p.tail / 2, top + 0.06 + p.tail * 0.15, 0.0),
         "tail_end": (-0.13 - p.tail, top + 0.06 + p.tail * 0.35, 0.0)}
    r = {"pelvis": p.torso_radius, "spine": p.torso_radius * 0.95, "chest": p.torso_radius * 1.08,
         "neck": p.torso_radius * 0.55, "head": p.head * 0.42, "head_end": p.head * 0.2,
         "tail_1": 0.038, "tail_2": 0.032, "tail_end": 0.026}
    if p.trunk:  # a short neck, a big head, a trunk hanging from it, thinning to its tip
        x["neck"] = (p.body + 0.14, top + 0.06, 0.0)
        x["head"] = (p.body + 0.34, top + 0.10, 0.0)
        x["head_end"] = (p.body + 0.34 + 0.45 * p.trunk, top + 0.10 - 0.85 * p.trunk, 0.0)
        r["neck"], r["head"], r["head_end"] = p.torso_radius * 0.7, p.head * 0.55, p.head * 0.13
    lateral_offset = 1.25 * p.leg_radius + 0.045 if p.lateral is None else p.lateral
    for side, z in (("l", -1.0), ("r", 1.0)):
        lateral = z * lateral_offset
        for prefix, x0 in (("front", p.body), ("hind", 0.0)):
            a, b, c, d = (("shoulder", "elbow", "wrist", "front_foot") if prefix == "front"
                          else ("hip", "knee", "ankle", "hind_foot"))
            bend = 0.04 if prefix == "front" else -0.05
            x[f"{a}_{side}"] = (x0, p.height, lateral)
            x[f"{b}_{side}"] = (x0 + bend, p.height * 0.55, lateral)
            x[f"{c}_{side}"] = (x0 - bend * 0.5, p.height * 0.12, lateral)
            x[f"{d}_{side}"] = (x0 + 0.06, 0.0, lateral)
            r[f"{a}_{side}"] = p.leg_radius * 1.25
            r[f"{b}_{side}"] = p.leg_radius
            r[f"{c}_{side}"] = p.leg_radius * 0.8
            r[f"{d}_{side}"] = p.leg_radius * 0.7
    return x, r


# The sphinx's pose: each joint's turns (about the lateral axis z or the up
# axis y, degrees), applied in order.
LYING = {"hip": [("z", 95.0)], "knee": [("z", -172.0)], "ankle": [("z", 80.0)],
         "shoulder": [("z", 80.0)], "elbow": [("z", -5.0)], "wrist": [("z", -70.0)],
         "tail_1": [("y", 80.0), ("z", 60.0)], "tail_2": [("y", 80.0)],
         "neck": [("z", -10.0)]}


def _laid_down(character: Character, p: _Proportions) -> Character:
    """The character posed as LYING says, its belly lowered to the ground:
    the posed mesh, joints and skeleton are its rest pose."""
    rig = character.rig
    local = np.repeat(np.eye(3)[None, None], len(rig), axis=1)
    for j, name in enumerate(rig.names):
        key = name.rsplit("_", 1)[0] if name.endswith(("_l", "_r")) else name
        for axis, degrees in LYING.get(key, []):
            local[0, j] = local[0, j] @ turn(np.array([0.0, 0.0, 1.0] if axis == "z" else
                                                      [0.0, 1.0, 0.0]), np.array(np.radians(degrees)))
    drop = -(p.height + 0.10) * p.scale
    vertices, joints = pose_mesh(character, local, np.array([[0.0, drop, 0.0]]))
    vertices, joints = vertices[0], joints[0]
    lift = -vertices[:, 1].min()  # resting on the ground
    vertices[:, 1] += lift
    joints[:, 1] += lift
    return dataclasses.replace(character, vertices=vertices, joints=joints)


def _ears(p: _Proportions, x: dict) -> tuple[Flap, ...]:
    """Two large flaps standing out from the sides of the head, turned
    back, fixed to the head; four grid cells thick, so the mesh
    keeps their two sides apart."""
    if not p.ears:
        return ()
    hx, hy, _ = x["head"]
    flaps = []
    for z in (-1.0, 1.0):
        turn = np.radians(35.0)
        normal = (np.sin(turn), 0.0, z * np.cos(turn))     # the flap's thin axis
        along = (np.cos(turn), 0.0, -z * np.sin(turn))
        centre = (hx - 0.10, hy - 0.03, z * (0.55 * p.head + 0.55 * p.ears))
        flaps.append(Flap("head", centre, (along, (0.0, 1.0, 0.0), normal),
                          (0.75 * p.ears, p.ears, 2.0 * p.spacing)))
    return tuple(flaps)


def _marker_direction(name: str) -> np.ndarray:
    """Where a joint's marker sits on the surface: on top of the back and
    head, on the front of the legs (DESIGN.md)."""
    if any(name.startswith(k) for k in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")):
        return np.array([1.0, 0.0, 0.0])
    return np.array([0.0, 1.0, 0.0])


def make_quadruped(name: str, detail: float = 1.0) -> Character:
    """One of QUADRUPEDS; `detail` > 1 meshes it finer (about detail^2
    times the vertices)."""
    p = QUADRUPEDS[name]
    x, r = _standing(p)
    character = build_character(name, "quadruped", QUADRUPED_JOINTS, x, r, _marker_direction,
                                p.spacing / detail, p.scale, 3 * p.torso_radius, _ears(p, x))
    return _laid_down(character, p) if p.pose == "lying" else character
