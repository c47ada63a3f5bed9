"""Procedural gaits of the synthetic characters, as joint turns, and their
animation by forward kinematics and linear blend skinning (the joint
positions of every frame are the ground truth).

Quadrupeds walk and gallop (legs swing about the lateral axis, knees and
elbows flex, the spine flexes, the tail wags); chains slither (a wave of
turns about the up axis runs from head to tail); bipeds stride (legs swing
and knees flex in turn, the arms swing against them).
"""
from __future__ import annotations

import numpy as np

from ..errors import ArgumentError
from ..skeleton.frames import axis_angle_rotation
from ..skeleton.joints import skeleton_size
from .bodies import Character

__all__ = ["GAITS", "gait_pose", "pose_mesh", "animate", "turn"]

GAITS = {
    # phase of each leg within the cycle, swing and knee amplitudes (radians),
    # spine flex, forward speed in body lengths per cycle
    "walk": dict(kind="quadruped", swing=0.35, flex=0.45, spine=0.04, speed=0.6, bob=0.01,
                 phase={"hind_l": 0.0, "front_l": 0.25, "hind_r": 0.5, "front_r": 0.75}),
    "gallop": dict(kind="quadruped", swing=0.7, flex=0.8, spine=0.18, speed=1.8, bob=0.05,
                   phase={"hind_l": 0.0, "hind_r": 0.08, "front_l": 0.5, "front_r": 0.58}),
    # turn per joint, waves along the body, forward speed in body lengths per cycle
    "slither": dict(kind="chain", turn=0.35, waves=1.0, speed=0.5),
    # leg swing, knee flex, arm swing (radians), forward speed in heights per cycle
    "stride": dict(kind="biped", swing=0.45, flex=0.9, arms=0.4, speed=0.7, bob=0.01),
}

LATERAL, UP = np.array([0.0, 0.0, 1.0]), np.array([0.0, 1.0, 0.0])


def turn(axis, angle: np.ndarray) -> np.ndarray:
    """Rotations (F, 3, 3) about a fixed axis by angles (F,)."""
    axis = np.asarray(axis, dtype=np.float64)
    return axis_angle_rotation(axis / np.linalg.norm(axis), angle)


def _quadruped_turns(g: dict, names: list[str], t: np.ndarray, local: np.ndarray) -> None:
    for leg, phase in g["phase"].items():
        kind, side = leg.split("_")
        upper, middle = (("shoulder", "elbow") if kind == "front" else ("hip", "knee"))
        angle = 2 * np.pi * (t + phase)
        local[names.index(f"{upper}_{side}")] = turn(LATERAL, g["swing"] * np.sin(angle))
        # knees and elbows bend while the leg swings forward
        bend = g["flex"] * np.clip(np.cos(angle), 0, None) * (-1 if kind == "front" else 1)
        local[names.index(f"{middle}_{side}")] = turn(LATERAL, bend)
    flex = g["spine"] * np.sin(2 * np.pi * t * 2)
    local[names.index("spine")] = turn(LATERAL, flex)
    local[names.index("neck")] = turn(LATERAL, -flex * 0.5)
    local[names.index("tail_1")] = turn(UP, 0.3 * np.sin(2 * np.pi * t))


def _biped_turns(g: dict, names: list[str], t: np.ndarray, local: np.ndarray) -> None:
    for side, phase in (("l", 0.0), ("r", 0.5)):
        angle = 2 * np.pi * (t + phase)
        local[names.index(f"hip_{side}")] = turn(LATERAL, g["swing"] * np.sin(angle))
        local[names.index(f"knee_{side}")] = turn(LATERAL, -g["flex"] * np.clip(np.cos(angle), 0,
                                                                               None))
        local[names.index(f"shoulder_{side}")] = turn(LATERAL, -g["arms"] * np.sin(angle))
        local[names.index(f"elbow_{side}")] = turn(LATERAL, np.full_like(t, 0.3))
    local[names.index("spine")] = turn(UP, 0.1 * np.sin(2 * np.pi * t))


def _chain_turns(g: dict, names: list[str], rig, t: np.ndarray, local: np.ndarray) -> None:
    """Each joint of the chain turns about the up axis, the wave's phase
    along the chain from its root."""
    depth = np.zeros(len(names))
    for j, p in enumerate(rig.parents):
        depth[j] = 0 if p < 0 else depth[p] + 1
    for j in range(len(names)):
        if rig.children(j):
            phase = g["waves"] * depth[j] / max(depth.max(), 1)
            local[j] = turn(UP, g["turn"] * np.sin(2 * np.pi * (t - phase)))


def gait_pose(character: Character, gait: str = "walk", frame_count: int = 24,
              cycles: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """The gait as joint turns: local rotations (F, J, 3, 3), each turning
    its joint's subtree about the joint, in the rest pose's axes (a joint's
    world turn is its parent's world turn times its own), and the root's
    travel (F, 3), forward along +x."""
    if gait not in GAITS or GAITS[gait]["kind"] != character.kind:
        fitting = sorted(n for n, g in GAITS.items() if g["kind"] == character.kind)
        raise ArgumentError(f"unknown gait {gait!r} for a {character.kind}; choose from {fitting}")
    g = GAITS[gait]
    rig, rest = character.rig, character.joints
    t = np.arange(frame_count) / frame_count * cycles  # cycle fraction per frame
    local = np.repeat(np.eye(3)[None, None], len(rig), axis=0).repeat(frame_count, axis=1)
    if character.kind == "quadruped":
        _quadruped_turns(g, rig.names, t, local)
    elif character.kind == "biped":
        _biped_turns(g, rig.names, t, local)
    else:
        _chain_turns(g, rig.names, rig, t, local)
    size = skeleton_size(rest, rig)
    travel = np.outer(g["speed"] * size * t, [1.0, 0, 0])
    travel[:, 1] += g.get("bob", 0.0) * size * np.sin(4 * np.pi * t)
    return local.transpose(1, 0, 2, 3), travel


def pose_mesh(character: Character, local: np.ndarray, travel: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
    """Frames (F, n, 3) and joint positions (F, J, 3) of the character with
    joint turns `local` (F, J, 3, 3) (see gait_pose) and root travel
    (F, 3), by forward kinematics and linear blend skinning."""
    rig, rest = character.rig, character.joints
    frame_count = len(local)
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


def animate(character: Character, gait: str = "walk", frame_count: int = 24,
            cycles: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Frames (F, n, 3) and true joint positions (F, J, 3) of a gait
    (gait_pose), skinned by linear blending."""
    return pose_mesh(character, *gait_pose(character, gait, frame_count, cycles))
