"""Where one character stands in another's frame.

Shape interpolation (II, IV) mixes the source with the compatible mesh,
which lies on the target's surface wherever the target stands, faces and
is sized; mixed as they are, a target standing a metre aside or facing
another way pulls the morph aside or twists it. `placement` is the
similarity that stands the target where the source stands, by the two
bound skeletons: the target's ground frame (forward, up; motion.
ground_frames of its root's rest frame) turned onto the source's, its root
over the source's root, its lowest rest point on the source's ground. A
bigger animal stays bigger, so size is matched only when the two differ
by more than SIZE_MISMATCH, which is a change of units (a 140-unit glTF
fox and a 1-metre hound), not of animal.
"""
from __future__ import annotations

from ..cage.binding import Binding
from ..geometry.similarity import Similarity
from ..skeleton.joints import skeleton_size
from .motion import ground_frames

__all__ = ["placement", "SIZE_MISMATCH"]

SIZE_MISMATCH = 4.0


def placement(onto: Binding, moved: Binding) -> Similarity:
    """The similarity taking `moved`'s rest mesh and skeleton into `onto`'s
    frame, standing where `onto` stands (see the module docstring)."""
    (onto_joints, onto_frames), (moved_joints, moved_frames) = onto.rest_pose, moved.rest_pose
    onto_ground = ground_frames(onto_frames[onto.rig.root], onto.rig.up)
    moved_ground = ground_frames(moved_frames[moved.rig.root], moved.rig.up)
    rotation = onto_ground.T @ moved_ground
    ratio = skeleton_size(onto_joints, onto.rig) / skeleton_size(moved_joints, moved.rig)
    scale = ratio if not 1.0 / SIZE_MISMATCH <= ratio <= SIZE_MISMATCH else 1.0
    up = onto_ground[1]
    root = moved_joints[moved.rig.root]
    stood = scale * (moved.vertices - root) @ rotation.T + onto_joints[onto.rig.root]
    lift = (onto.vertices @ up).min() - (stood @ up).min()
    return Similarity(rotation, float(scale),
                      onto_joints[onto.rig.root] + lift * up - scale * rotation @ root)
