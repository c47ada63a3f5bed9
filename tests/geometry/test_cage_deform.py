"""Cage deformation: shapes and values for one cage and for sequences."""
import numpy as np
import pytest

import seqmorph
from seqmorph import _core


def test_single_cage_and_sequence_match_matrix_products(star_cage, rng):
    cage, faces, _ = star_cage
    points = rng.uniform(-0.5, 0.5, (300, 3))
    w = seqmorph.mvc_weights(cage, faces, points)
    np.testing.assert_allclose(seqmorph.cage_deform(w, cage), points, atol=1e-10)

    cages = cage[None] + rng.normal(scale=0.1, size=(7,) + cage.shape)
    out = seqmorph.cage_deform(w, cages)
    assert out.shape == (7, 300, 3)
    np.testing.assert_allclose(out, np.einsum("nc,fck->fnk", w, cages), atol=1e-12)
    np.testing.assert_allclose(out[3], seqmorph.cage_deform(w, cages[3]), atol=1e-12)


def test_affine_cage_motion_moves_points_affinely(star_cage, rng):
    """Linear precision carries over to deformation: an affine map of the
    cage maps every bound point by the same affine map."""
    cage, faces, _ = star_cage
    points = rng.uniform(-0.5, 0.5, (200, 3))
    w = seqmorph.mvc_weights(cage, faces, points)
    a = rng.normal(size=(3, 3))
    t = rng.normal(size=3)
    np.testing.assert_allclose(seqmorph.cage_deform(w, cage @ a.T + t), points @ a.T + t,
                               atol=1e-9)


def test_errors_name_the_argument(rng):
    w = rng.uniform(size=(5, 4))
    with pytest.raises(ValueError, match="cages: expected shape"):
        seqmorph.cage_deform(w, np.zeros((3, 5, 3)))
    with pytest.raises(ValueError, match="cages: expected shape"):
        seqmorph.cage_deform(w, np.zeros((4, 2)))
    bad = np.zeros((2, 4, 3))
    bad[1, 2, 0] = np.nan
    with pytest.raises(seqmorph.MeshError, match=r"cages: value is NaN or infinite \(row 1\)"):
        seqmorph.cage_deform(w, bad)
    w[3, 1] = np.inf
    with pytest.raises(seqmorph.MeshError, match=r"weights: value is NaN or infinite \(row 3\)"):
        seqmorph.cage_deform(w, np.zeros((4, 3)))
    with pytest.raises(seqmorph.MeshError, match="weights: needs at least one point"):
        seqmorph.cage_deform(np.zeros((0, 4)), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="out: dimension 0 must be 1"):
        _core.cage_deform(np.zeros((5, 4)), np.zeros((1, 4, 3)), np.zeros((2, 5, 3)))
