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
from .motion import ground_turns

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
    difference = (np.swapaxes(ground_turns(source, source.pose(a)[1]), -1, -2) @
                  ground_turns(output, output.pose(b)[1]))
    cosine = np.clip((np.trace(difference, axis1=-2, axis2=-1) - 1.0) / 2.0, -1.0, 1.0)
    return PoseFidelity(list(output.rig.names), np.degrees(np.arccos(cosine)))
