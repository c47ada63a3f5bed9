"""Synthetic characters with a known ground truth, for the demo, the tests
and a fresh clone without ../shared.

Each character is the smooth union of tapered capsules round its bones,
meshed with surface nets (bodies.py); characters differ in proportions,
size and grid spacing, so they have different vertex counts and
connectivity. Quadrupeds (quadrupeds.py) have the standard 25-joint
skeleton: tabby and hound, and the stress characters elephant (legs as
thick as the gaps between them, ear flaps, a trunk) and sphinx (lying,
limbs and tail touching the body). Bipeds (bipeds.py) have the standard
22-joint skeleton: walker and brawler. Chains (chains.py): worm and snake.
Animations are forward kinematics of procedural gaits, skinned with
smooth distance weights (gaits.py); the joint positions of every frame are
returned as the ground truth. `split_corners` gives a mesh as glTF and FBX
importers do, every triangle corner its own vertex; `styled_bone_name`
(bone_names.py) names their bones as Mixamo, Rigify or game rigs do.

Coordinates: y is up, a character faces +x, its left is -z.

May import: seqmorph.skeleton, seqmorph.geometry.
"""
from __future__ import annotations

import numpy as np

from ..errors import ArgumentError
from ..skeleton.rig import Rig
from .bodies import Character
from .bone_names import styled_bone_name
from .bipeds import BIPED_JOINTS, BIPEDS, make_biped
from .chains import CHAIN_JOINTS, CHAINS, make_chain
from .gaits import GAITS, animate, gait_pose
from .quadrupeds import QUADRUPED_JOINTS, QUADRUPEDS, make_quadruped

__all__ = ["Character", "QUADRUPED_JOINTS", "BIPED_JOINTS", "CHAIN_JOINTS", "CHARACTERS",
           "STRESS_CHARACTERS",
           "GAITS", "make_character", "character_bones", "gait_pose", "animate",
           "split_corners", "styled_bone_name"]

CHARACTERS = (*QUADRUPEDS, *BIPEDS, *CHAINS)
STRESS_CHARACTERS = ("elephant", "sphinx", "worm", "snake")


def make_character(name: str, detail: float = 1.0) -> Character:
    """Build one of CHARACTERS by name; `detail` > 1 meshes it finer (about
    detail^2 times the vertices)."""
    if name not in CHARACTERS:
        raise ArgumentError(f"unknown character {name!r}; choose from {sorted(CHARACTERS)}")
    if not detail > 0:
        raise ArgumentError(f"detail must be positive, got {detail!r}")
    if name in QUADRUPEDS:
        return make_quadruped(name, detail)
    return make_biped(name, detail) if name in BIPEDS else make_chain(name, detail)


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
    z = character.vertices[rig.markers[bones]] - heads
    z -= np.einsum("bi,bi->b", z, along)[:, None] * along
    return {"names": [rig.names[j] for j in bones],
            "parents": [None if rig.parents[j] < 0 else rig.names[rig.parents[j]] for j in bones],
            "heads": heads, "tails": tails,
            "z_axes": z / np.linalg.norm(z, axis=1, keepdims=True)}


def split_corners(vertices, faces, rig: Rig | None = None):
    """The mesh with every triangle corner its own vertex, as glTF and FBX
    importers give it: (vertices (3m, 3), faces (m, 3), and the rig with
    each marker moved to the first copy of its vertex, or None), plus the
    copy's source vertex of each new vertex (3m,)."""
    f = np.asarray(faces)
    source = f.ravel()
    split = np.asarray(vertices)[source]
    new_faces = np.arange(len(source), dtype=np.int32).reshape(-1, 3)
    if rig is None:
        return split, new_faces, None, source
    first = np.full(len(vertices), -1)
    first[source[::-1]] = np.arange(len(source))[::-1]
    markers = np.where(rig.markers >= 0, first[np.maximum(rig.markers, 0)], -1).astype(np.int32)
    moved = Rig(rig.names, rig.parents, markers, rig.virtual, rig.positions, rig.up)
    return split, new_faces, moved, source
