"""kernels.svd3: numpy's singular value decompositions of 3 x 3 matrices,
in C (the stretch guard's and the refinement's triangle gradients)."""
import numpy as np
import pytest

from seqmorph.errors import ArgumentError, MeshError
from seqmorph.geometry.kernels import svd3


def test_the_decompositions_rebuild_the_matrices_with_numpys_values():
    rng = np.random.default_rng(8)
    matrices = rng.normal(size=(2, 50, 3, 3))
    matrices[0, :10, :, 2] = 0.0                      # rank 2, as a triangle's gradient
    matrices[1, :5] = 1e-200 * matrices[1, :5]        # tiny
    u, s, vt = svd3(matrices)
    assert u.shape == vt.shape == matrices.shape and s.shape == (2, 50, 3)
    scale = s[..., :1, None]
    assert np.abs(u @ (s[..., None] * vt) - matrices).max(axis=(-2, -1)).max() <= \
        1e-14 * scale.max()
    assert np.allclose(s, np.linalg.svd(matrices, compute_uv=False), rtol=1e-13, atol=0)
    for q in (u, vt):
        assert np.allclose(q @ np.swapaxes(q, -1, -2), np.eye(3), atol=1e-14)


def test_wrong_shapes_and_nan_are_refused():
    with pytest.raises(ArgumentError, match="3, 3"):
        svd3(np.zeros((4, 3, 2)))
    bad = np.eye(3)[None].repeat(2, axis=0)
    bad[1, 0, 0] = np.nan
    with pytest.raises(MeshError, match="NaN"):
        svd3(bad)
