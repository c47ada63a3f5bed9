"""How faithfully an output performs a source's poses: for every joint and
frame, the angle between the source joint's rotation from its rest frame
and the output's, both read off the meshes with their own rigs (the
output's skeleton found with the target's rig, as any sequence's is) and
written in each character's rest ground frame (forward, up, side), so an
output that faces another way or stands elsewhere is measured by how its
bones turn about its own body's axes. A faithful transfer turns every bone
as the source turns it."""
from __future__ import annotations

import dataclasses

import numpy as np

from ..cage.binding import Binding, checked_frames
from .motion import ground_frames

__all__ = ["PoseFidelity", "pose_fidelity"]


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


def _turns(binding: Binding, frames: np.ndarray) -> np.ndarray:
    """Each joint's rotation (F, J, 3, 3) from its rest frame to its frame
    in `frames`, in the coordinates of the binding's rest ground frame G:
    frames hold rows (u, v, w), so the world rotation is F_frame^T F_rest,
    and G F_frame^T F_rest G^T in the ground frame's coordinates."""
    _, moving = binding.pose(frames)
    rest = binding.rest_pose[1]
    ground = ground_frames(rest[binding.rig.root], binding.rig.up)
    return ground @ np.swapaxes(moving, -1, -2) @ rest @ ground.T


def pose_fidelity(source: Binding, source_frames, output: Binding, output_frames) -> PoseFidelity:
    """The pose fidelity (see the module docstring) of `output_frames`
    (F, n_output, 3) of the mesh bound by `output` performing
    `source_frames` (F, n_source, 3) of the mesh bound by `source`; the two
    rigs have one joint tree (bound in one order, as bind_pair makes them)."""
    a = checked_frames(source, source_frames, "source_frames")
    b = checked_frames(output, output_frames, "output_frames")
    if len(a) != len(b):
        raise ValueError(f"output_frames: {len(b)} frames for {len(a)} source frames")
    if source.rig.names != output.rig.names:
        raise ValueError("the two bindings' rigs differ; bind them together (bind_pair)")
    difference = np.swapaxes(_turns(source, a), -1, -2) @ _turns(output, b)
    cosine = np.clip((np.trace(difference, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    return PoseFidelity(list(output.rig.names), np.degrees(np.arccos(cosine)))
