"""Winding numbers against the inside of a sphere, and argument errors."""
import numpy as np
import pytest

import seqmorph
from conftest import icosphere


def test_inside_and_outside_of_a_sphere(rng):
    vertices, faces = icosphere(3)
    points = rng.uniform(-1.3, 1.3, size=(2000, 3))
    radius = np.linalg.norm(points, axis=1)
    points = points[np.abs(radius - 1) > 0.02]  # away from the faceted surface
    w = seqmorph.winding_numbers(vertices, faces, points)
    assert np.allclose(w, np.linalg.norm(points, axis=1) < 1, atol=1e-9)
    assert np.allclose(seqmorph.winding_numbers(vertices, faces[:, ::-1], points[:5]),
                       -w[:5])


def test_errors_name_the_argument():
    vertices, faces = icosphere(0)
    with pytest.raises(seqmorph.MeshError, match="faces"):
        seqmorph.winding_numbers(vertices, faces + 100, [[0, 0, 0]])
    with pytest.raises(seqmorph.MeshError, match="points"):
        seqmorph.winding_numbers(vertices, faces, [[0, np.nan, 0]])
    with pytest.raises(ValueError, match="points"):
        seqmorph.winding_numbers(vertices, faces, [[0, 0]])
