"""Kabsch's fit (seqmorph.skeleton.frames.kabsch): each frame's rotation
recovered from its points, wherever they stand, never a reflection."""
import numpy as np

from seqmorph.skeleton.frames import kabsch


def _rotations(rng, count):
    q = rng.normal(size=(count, 4))
    w, x, y, z = (q / np.linalg.norm(q, axis=1, keepdims=True)).T
    rows = [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]
    return np.stack([np.stack(row, axis=-1) for row in rows], axis=1)


def test_each_frames_rotation_is_recovered_far_from_the_origin():
    rng = np.random.default_rng(8)
    rest = rng.normal(size=(40, 3)) * [1.0, 0.3, 2.0] + 1e4
    turns = _rotations(rng, 7)
    shifts = rng.normal(size=(7, 1, 3)) * 1e3
    moved = np.einsum("fij,kj->fki", turns, rest - rest.mean(axis=0)) + shifts
    found = kabsch(rest, moved)
    np.testing.assert_allclose(found, turns, atol=1e-10)
    # noise moves the fit a little, not the frames' order
    noisy = kabsch(rest, moved + rng.normal(size=moved.shape) * 1e-3)
    np.testing.assert_allclose(noisy, turns, atol=1e-3)


def test_a_mirrored_set_of_points_gives_a_rotation_not_a_reflection():
    rng = np.random.default_rng(9)
    rest = rng.normal(size=(30, 3))
    mirrored = (rest * [1.0, 1.0, -1.0])[None]
    found = kabsch(rest, mirrored)[0]
    np.testing.assert_allclose(found @ found.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(found) > 0.999
