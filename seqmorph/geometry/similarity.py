"""Similarity transforms x -> scale * rotation x + translation: how one
character's rest pose is brought into another's frame."""
from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Similarity"]


@dataclasses.dataclass(frozen=True)
class Similarity:
    """rotation (3, 3), scale > 0, translation (3,)."""

    rotation: np.ndarray
    scale: float
    translation: np.ndarray

    @classmethod
    def identity(cls) -> "Similarity":
        return cls(np.eye(3), 1.0, np.zeros(3))

    def apply(self, points) -> np.ndarray:
        """Points (..., 3) moved."""
        return np.asarray(points, dtype=np.float64) @ (self.scale * self.rotation).T + \
            self.translation

    def inverse(self) -> "Similarity":
        turn_back = self.rotation.T
        return Similarity(turn_back, 1.0 / self.scale, -(turn_back @ self.translation) / self.scale)

    @property
    def degrees(self) -> float:
        """The rotation's angle."""
        cosine = (np.trace(self.rotation) - 1.0) / 2.0
        return float(np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0))))
