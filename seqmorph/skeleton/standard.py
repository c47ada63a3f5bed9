"""The standard skeletons of DESIGN.md (quadruped, 25 joints; biped, 22),
with a canonical rest pose each: y up, facing +x, the character's left at
-z. The canonical poses give branch regions of the cage a layout that does
not depend on any one mesh (see seqmorph.cage.build)."""
from __future__ import annotations

import numpy as np

__all__ = ["QUADRUPED", "BIPED", "STANDARD_SKELETONS", "CANONICAL_UP", "canonical_positions"]

CANONICAL_UP = np.array([0.0, 1.0, 0.0])


def _joints(trunk: dict, limbs: dict) -> dict[str, tuple[str | None, tuple]]:
    """name -> (parent, canonical position); limbs given for the left side
    (z < 0) and mirrored for the right."""
    joints = dict(trunk)
    for side, sign in (("l", 1.0), ("r", -1.0)):
        for name, (parent, (x, y, z)) in limbs.items():
            parent = parent if parent in trunk else f"{parent}_{side}"
            joints[f"{name}_{side}"] = (parent, (x, y, sign * z))
    return joints


QUADRUPED = _joints(
    {"pelvis": (None, (0.0, 0.5, 0.0)), "spine": ("pelvis", (0.3, 0.52, 0.0)),
     "chest": ("spine", (0.6, 0.53, 0.0)), "neck": ("chest", (0.75, 0.65, 0.0)),
     "head": ("neck", (0.85, 0.78, 0.0)), "head_end": ("head", (1.05, 0.72, 0.0)),
     "tail_1": ("pelvis", (-0.15, 0.53, 0.0)), "tail_2": ("tail_1", (-0.4, 0.5, 0.0)),
     "tail_end": ("tail_2", (-0.65, 0.45, 0.0))},
    {"shoulder": ("chest", (0.6, 0.33, -0.09)), "elbow": ("shoulder", (0.63, 0.2, -0.09)),
     "wrist": ("elbow", (0.6, 0.06, -0.09)), "front_foot": ("wrist", (0.66, 0.0, -0.09)),
     "hip": ("pelvis", (0.0, 0.33, -0.09)), "knee": ("hip", (0.04, 0.2, -0.09)),
     "ankle": ("knee", (-0.03, 0.07, -0.09)), "hind_foot": ("ankle", (0.03, 0.0, -0.09))})

BIPED = _joints(
    {"pelvis": (None, (0.0, 1.0, 0.0)), "spine": ("pelvis", (0.0, 1.15, 0.0)),
     "chest": ("spine", (0.0, 1.35, 0.0)), "neck": ("chest", (0.0, 1.52, 0.0)),
     "head": ("neck", (0.0, 1.62, 0.0)), "head_end": ("head", (0.0, 1.8, 0.0))},
    {"shoulder": ("chest", (0.0, 1.42, -0.19)), "elbow": ("shoulder", (0.0, 1.16, -0.27)),
     "wrist": ("elbow", (0.0, 0.92, -0.32)), "hand_end": ("wrist", (0.0, 0.8, -0.34)),
     "hip": ("pelvis", (0.0, 0.9, -0.1)), "knee": ("hip", (0.02, 0.5, -0.1)),
     "ankle": ("knee", (0.0, 0.08, -0.1)), "foot_end": ("ankle", (0.15, 0.0, -0.1))})

STANDARD_SKELETONS = {"quadruped": QUADRUPED, "biped": BIPED}


def canonical_positions(names: list[str], parents) -> np.ndarray | None:
    """Canonical rest positions (J, 3) for a rig whose joints are those of
    a standard skeleton with the same tree, else None."""
    for joints in STANDARD_SKELETONS.values():
        if set(names) != set(joints):
            continue
        if all((joints[n][0] is None) == (p < 0) and (p < 0 or joints[n][0] == names[p])
               for n, p in zip(names, parents)):
            return np.array([joints[n][1] for n in names], dtype=np.float64)
    return None
