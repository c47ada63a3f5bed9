"""How faithfully an output performs a source's poses: for every joint and
frame, the angle between the source joint's rotation from its rest frame
and the output's, both read off the meshes with their own rigs (the
output's skeleton found with the target's rig, as any sequence's is) and
written in each character's rest ground frame (forward, up, side), so an
output that faces another way or stands elsewhere is measured by how its
bones turn about its own body's axes. A faithful transfer turns every bone
as the source turns it.

A bone with no piece of the mesh of its own (a limb's first bone inside a
branch region, a virtual joint's: Binding.own_pieces) shows the mesh only
its direction; its twist about itself is its parent's by construction. Its
output rotation is read from what the output does show: the parent's
rotation, carrying the source bone's rotation relative to its parent, then
laid by the least swing onto the output bone as it lies. Its angle is then
its parent's error and how far its direction strays, and a skeleton posed
exactly as the transfer poses it (seqmorph.motion.pose_of) reads 0 on every
joint. Compared frame to frame as the other joints are, such a bone read
the two rest poses' difference instead: on horse -> lion the exactly posed
lion read 8.3 / 11.7 degrees (mean / max) at shoulder_r and 5.4 / 11.3 at
hip_r, the chest -> shoulder bones of the two animals pointing apart at
rest, so no transfer could score better there.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..errors import ArgumentError
from ..cage.binding import Binding, checked_frames
from ..skeleton.frames import joint_axes, minimal_rotation
from .motion import ground_turns, rest_ground_frame

__all__ = ["PoseFidelity", "pose_fidelity", "turn_angles"]


@dataclasses.dataclass
class PoseFidelity:
    """angles (F, J): degrees per frame and joint of the binding's rig
    `names`; mean and max over all of them; per joint, mean and max over
    the frames."""

    names: list[str]
    angles: np.ndarray

    @property
    def mean(self) -> float:
        return float(self.angles.mean())

    @property
    def max(self) -> float:
        return float(self.angles.max())

    def per_joint(self) -> dict[str, tuple[float, float]]:
        """joint name -> (mean, max) degrees over the frames."""
        return {name: (float(self.angles[:, j].mean()), float(self.angles[:, j].max()))
                for j, name in enumerate(self.names)}


def _angles(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Degrees between rotations a and b (..., 3, 3)."""
    cosine = (np.trace(np.swapaxes(a, -1, -2) @ b, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))


def turn_angles(source: Binding, source_frames: np.ndarray, output: Binding,
                output_pose: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    """Degrees (F, J) between the source's joint turns, read off its frames
    (F, J, 3, 3) (a pose's frames), and those of the output's pose
    (positions (F, J, 3), frames (F, J, 3, 3)); see the module docstring."""
    rig = output.rig
    source_turns = ground_turns(source, source_frames)
    positions, frames = output_pose
    output_turns = ground_turns(output, frames).copy()
    shows_twist = output.own_pieces
    if not shows_twist.all():
        ground = rest_ground_frame(output)
        rest_axes = joint_axes(output.rest_pose[0], rig) @ ground.T
        axes = joint_axes(positions, rig) @ ground.T
        for j, parent in enumerate(rig.parents):  # parents come before children
            if shows_twist[j]:
                continue
            carried = source_turns[:, j]
            if parent >= 0:
                carried = (output_turns[:, parent] @ np.swapaxes(source_turns[:, parent], -1, -2)
                           @ carried)
            output_turns[:, j] = minimal_rotation(carried @ rest_axes[j], axes[:, j]) @ carried
    return _angles(source_turns, output_turns)


def pose_fidelity(source: Binding, source_frames, output: Binding, output_frames) -> PoseFidelity:
    """The pose fidelity (see the module docstring) of `output_frames`
    (F, n_output, 3) of the mesh bound by `output` performing
    `source_frames` (F, n_source, 3) of the mesh bound by `source`; the two
    rigs have one joint tree (bound in one order, as bind_pair makes them)."""
    a = checked_frames(source, source_frames, "source_frames")
    b = checked_frames(output, output_frames, "output_frames")
    if len(a) != len(b):
        raise ArgumentError(f"output_frames: {len(b)} frames for {len(a)} source frames")
    if source.rig.names != output.rig.names:
        raise ArgumentError("the two bindings' rigs differ; bind them together (bind_pair)")
    angles = turn_angles(source, source.pose(a)[1], output, output.pose(b))
    return PoseFidelity(list(output.rig.names), angles)
