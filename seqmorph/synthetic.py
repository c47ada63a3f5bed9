"""Synthetic quadrupeds with a known ground truth, for the demo, the tests and
a fresh clone without ../shared.

Each character is the smooth union of tapered capsules around the bones of
the standard 25-joint quadruped skeleton (DESIGN.md), meshed with surface
nets; two characters differ in proportions, size and grid spacing, so they
have different vertex counts and connectivity. Animations are forward
kinematics of procedural gaits, skinned with smooth distance weights; the
joint positions of every frame are returned as the ground truth.

Coordinates: y is up, the character faces +x, its left is -z.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from .geometry.surface_nets import surface_nets
from .skeleton.frames import axis_angle_rotation
from .skeleton.joints import skeleton_size
from .skeleton.rig import Rig, bound_rig, rig_from_dict

__all__ = ["Character", "QUADRUPED_JOINTS", "make_character", "character_bones", "gait_pose",
           "animate", "CHARACTERS"]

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


@dataclasses.dataclass
class Character:
    """A rest mesh with its rig and its true skeleton.

    joints : (J, 3) true joint positions in the rig's order; radii : (J,)
    the capsule radius at each joint; weights : (n, J) skinning weights.
    """

    name: str
    vertices: np.ndarray
    faces: np.ndarray
    rig: Rig
    joints: np.ndarray
    radii: np.ndarray
    weights: np.ndarray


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


CHARACTERS = {
    # long body, short legs, long tail, fine mesh
    "tabby": _Proportions(body=0.55, height=0.30, tail=0.55, head=0.16, torso_radius=0.105,
                          leg_radius=0.040, scale=1.0, spacing=0.018),
    # short body, long legs, big head, short tail, coarser mesh, bigger
    "hound": _Proportions(body=0.45, height=0.52, tail=0.30, head=0.24, torso_radius=0.12,
                          leg_radius=0.045, scale=1.6, spacing=0.022),
}


def _skeleton(p: _Proportions) -> tuple[dict, dict]:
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
    for side, z in (("l", -1.0), ("r", 1.0)):
        lateral = z * (1.25 * p.leg_radius + 0.045)  # keeps the legs apart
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


def _segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray):
    """Distance of each point to segment a-b and the parameter of its
    closest point."""
    ab = b - a
    t = np.clip((points - a) @ ab / (ab @ ab), 0.0, 1.0)
    return np.linalg.norm(points - (a + t[:, None] * ab), axis=1), t


def _bones(parents: np.ndarray) -> list[tuple[int, int]]:
    return [(int(p), j) for j, p in enumerate(parents) if p >= 0]


def _signed_distance(points, joints, radii, parents, blend: float) -> np.ndarray:
    """Smooth union (polynomial smooth minimum) of tapered capsules."""
    field = np.full(len(points), np.inf)
    for p, c in _bones(parents):
        d, t = _segment_distance(points, joints[p], joints[c])
        capsule = d - (radii[p] + t * (radii[c] - radii[p]))
        h = np.clip(blend - np.abs(field - capsule), 0.0, None) / blend
        field = np.minimum(field, capsule) - h * h * blend / 4
    return field


def _marker_direction(name: str) -> np.ndarray:
    """Where a joint's marker sits on the surface: on top of the back and
    head, on the front of the legs (DESIGN.md)."""
    if any(name.startswith(k) for k in ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")):
        return np.array([1.0, 0.0, 0.0])
    return np.array([0.0, 1.0, 0.0])


def _skinning_weights(vertices, joints, parents, radii) -> np.ndarray:
    """Weights (n, J): each bone moves with its parent joint's transform;
    inverse fourth power of the distance to the bone, relative to its radius."""
    weights = np.zeros((len(vertices), len(joints)))
    for p, c in _bones(parents):
        d, _ = _segment_distance(vertices, joints[p], joints[c])
        weights[:, p] += 1.0 / (d / max(radii[p], radii[c]) + 0.05) ** 4
    return weights / weights.sum(axis=1, keepdims=True)


def make_character(name: str, detail: float = 1.0) -> Character:
    """Build one of CHARACTERS by name; `detail` > 1 meshes it finer (about
    detail^2 times the vertices)."""
    if name not in CHARACTERS:
        raise ValueError(f"unknown character {name!r}; choose from {sorted(CHARACTERS)}")
    if not detail > 0:
        raise ValueError(f"detail must be positive, got {detail!r}")
    p = dataclasses.replace(CHARACTERS[name], spacing=CHARACTERS[name].spacing / detail)
    position, radius = _skeleton(p)
    names = [n for n, _ in QUADRUPED_JOINTS]
    parents = np.array([-1 if q is None else names.index(q) for _, q in QUADRUPED_JOINTS])
    joints = np.array([position[n] for n in names])
    radii = np.array([radius[n] for n in names])

    margin = 3 * p.torso_radius
    lo, hi = joints.min(axis=0) - margin, joints.max(axis=0) + margin
    axes = [np.arange(lo[k], hi[k] + p.spacing, p.spacing) for k in range(3)]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1)
    field = _signed_distance(grid.reshape(-1, 3), joints, radii, parents, blend=0.05)
    vertices, faces = surface_nets(field.reshape(grid.shape[:3]), lo, p.spacing)
    vertices *= p.scale
    joints = joints * p.scale
    radii = radii * p.scale

    children = {j: [c for c in range(len(names)) if parents[c] == j] for j in range(len(names))}
    entries = []
    for j, joint_name in enumerate(names):
        if children[j]:
            target = joints[j] + radii[j] * _marker_direction(joint_name)
            marker = int(np.argmin(np.linalg.norm(vertices - target, axis=1)))
        else:  # an end joint's marker is the tip: farthest along its bone
            bone = joints[j] - joints[parents[j]]
            near = np.linalg.norm(vertices - joints[j], axis=1) < 2 * radii[j] + p.spacing * 2
            marker = int(np.flatnonzero(near)[np.argmax(vertices[near] @ bone)])
        entries.append({"name": joint_name,
                        "parent": None if parents[j] < 0 else names[parents[j]],
                        "marker": marker})
    # In the order seqmorph binds it, so the character's joints line up with a binding's.
    rig = bound_rig(rig_from_dict({"format": "seqmorph-rig", "version": 1, "up": [0, 1, 0],
                                   "joints": entries}, source=name, vertex_count=len(vertices)))
    order = [names.index(n) for n in rig.names]
    return Character(name, vertices, faces, rig, joints[order], radii[order],
                     _skinning_weights(vertices, joints, parents, radii)[:, order])


def character_bones(character: Character) -> dict:
    """The character's skeleton as an armature's bones would hold it: one
    bone per joint that has children, named after it, from the joint to its
    first child, its Z axis towards where the joint's marker sits (its
    roll). Returns names, parents (bone names or None), heads, tails and
    z_axes (B, 3). `animate` turns each bone's subtree about its head, so an
    armature of these bones skinned with `character.weights` (vertex groups
    named after the joints) plays the same frames."""
    rig, joints = character.rig, character.joints
    bones = [j for j in range(len(rig)) if rig.children(j)]
    tails = np.array([joints[rig.children(j)[0]] for j in bones])
    heads = joints[bones]
    along = (tails - heads) / np.linalg.norm(tails - heads, axis=1, keepdims=True)
    z = np.array([_marker_direction(rig.names[j]) for j in bones])
    z -= np.einsum("bi,bi->b", z, along)[:, None] * along
    return {"names": [rig.names[j] for j in bones],
            "parents": [None if rig.parents[j] < 0 else rig.names[rig.parents[j]] for j in bones],
            "heads": heads, "tails": tails,
            "z_axes": z / np.linalg.norm(z, axis=1, keepdims=True)}


def _rotation(axis, angle: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) about a fixed axis by angles (F,)."""
    axis = np.asarray(axis, dtype=np.float64)
    return axis_angle_rotation(axis / np.linalg.norm(axis), angle)


GAITS = {
    # phase of each leg within the cycle, swing and knee amplitudes (radians),
    # spine flex, forward speed in body lengths per cycle
    "walk": dict(phase={"hind_l": 0.0, "front_l": 0.25, "hind_r": 0.5, "front_r": 0.75},
                 swing=0.35, flex=0.45, spine=0.04, speed=0.6, bob=0.01),
    "gallop": dict(phase={"hind_l": 0.0, "hind_r": 0.08, "front_l": 0.5, "front_r": 0.58},
                   swing=0.7, flex=0.8, spine=0.18, speed=1.8, bob=0.05),
}


def gait_pose(character: Character, gait: str = "walk", frame_count: int = 24,
              cycles: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The gait as joint turns: local rotations (F, J, 3, 3), each turning
    its joint's subtree about the joint, in the rest pose's axes (a joint's
    world turn is its parent's world turn times its own), and the root's
    travel (F, 3). Legs swing about the lateral axis, knees flex, the spine
    flexes, the tail wags about the up axis; the root bobs and moves forward."""
    if gait not in GAITS:
        raise ValueError(f"unknown gait {gait!r}; choose from {sorted(GAITS)}")
    g = GAITS[gait]
    rig, rest = character.rig, character.joints
    names = rig.names
    t = np.arange(frame_count) / frame_count * cycles  # cycle fraction per frame
    size = skeleton_size(rest, rig)
    lateral, up = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])
    local = np.repeat(np.eye(3)[None, None], len(names), axis=0).repeat(frame_count, axis=1)
    for leg, phase in g["phase"].items():
        kind, side = leg.split("_")
        upper, middle = (("shoulder", "elbow") if kind == "front" else ("hip", "knee"))
        angle = 2 * np.pi * (t + phase)
        local[names.index(f"{upper}_{side}")] = _rotation(lateral, g["swing"] * np.sin(angle))
        # knees and elbows bend while the leg swings forward
        bend = g["flex"] * np.clip(np.cos(angle), 0, None) * (-1 if kind == "front" else 1)
        local[names.index(f"{middle}_{side}")] = _rotation(lateral, bend)
    flex = g["spine"] * np.sin(2 * np.pi * t * 2)
    local[names.index("spine")] = _rotation(lateral, flex)
    local[names.index("neck")] = _rotation(lateral, -flex * 0.5)
    local[names.index("tail_1")] = _rotation(up, 0.3 * np.sin(2 * np.pi * t))
    travel = np.outer(g["speed"] * size * t, [1.0, 0, 0])
    travel[:, 1] += g["bob"] * size * np.sin(4 * np.pi * t)
    return local.transpose(1, 0, 2, 3), travel


def animate(character: Character, gait: str = "walk", frame_count: int = 24,
            cycles: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Frames (F, n, 3) and true joint positions (F, J, 3) of a gait
    (gait_pose), skinned by linear blending."""
    local, travel = gait_pose(character, gait, frame_count, cycles)
    rig, rest = character.rig, character.joints
    world = np.empty_like(local)
    joints = np.empty((frame_count, len(rig), 3))
    for j, parent in enumerate(rig.parents):  # parents precede children
        if parent < 0:
            world[:, j] = local[:, j]
            joints[:, j] = rest[j] + travel
        else:
            world[:, j] = world[:, parent] @ local[:, j]
            joints[:, j] = joints[:, parent] + world[:, parent] @ (rest[j] - rest[parent])
    # Linear blend skinning: a vertex moves with each joint's rigid motion.
    offsets = character.vertices[None, :, :] - rest[:, None, :]        # (J, n, 3)
    moved = np.einsum("fjab,jnb->fjna", world, offsets)                # (F, J, n, 3)
    moved += joints[:, :, None, :]
    frames = np.einsum("nj,fjna->fna", character.weights, moved)
    return frames, joints
