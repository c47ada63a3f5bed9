"""The nearest point on closed polylines (kernels.nearest_on_loops):
against a square worked by hand, against dense samples of random loops,
and argument errors."""
import numpy as np
import pytest

import seqmorph
from seqmorph.geometry.kernels import nearest_on_loops

SQUARE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]])


def test_a_square_by_hand():
    far = SQUARE + [0.0, 0.0, 5.0]
    points = [[0.5, -0.1, 0.0],    # off the first side, half along it: 0.5 of 4
              [1.2, 0.5, 0.0],     # off the second: 1.5 of 4
              [-0.3, 0.25, 0.1],   # off the closing side, from (0, 1) down: 3.75 of 4
              [2.0, 2.0, 0.0],     # nearest the corner (1, 1): 2 of 4
              [0.5, 0.5, 4.9]]     # over the far square's middle: its first side's middle
    which, fraction = nearest_on_loops(points, [SQUARE, far])
    assert which.tolist() == [0, 0, 0, 0, 1]
    np.testing.assert_allclose(fraction, [0.125, 0.375, 0.9375, 0.5, 0.125], atol=1e-15)


def test_random_loops_against_dense_samples(rng):
    for _ in range(20):
        loops = []
        for lift in range(rng.integers(1, 4)):
            angles = np.sort(rng.uniform(0, 2 * np.pi, rng.integers(3, 40)))
            radius = rng.uniform(0.5, 2.0)
            loops.append(np.column_stack([radius * np.cos(angles), radius * np.sin(angles),
                                          rng.normal(scale=0.1, size=len(angles)) + lift]))
        points = rng.normal(size=(30, 3))
        which, fraction = nearest_on_loops(points, loops)
        for p, w, f in zip(points, which, fraction):
            best = np.inf
            for index, loop in enumerate(loops):
                ends = np.roll(loop, -1, axis=0)
                lengths = np.linalg.norm(ends - loop, axis=1)
                t = np.linspace(0, 1, 2001)[:, None, None]
                samples = loop + t * (ends - loop)                     # (2001, m, 3)
                gaps = np.linalg.norm(samples - p, axis=2)
                step, side = np.unravel_index(gaps.argmin(), gaps.shape)
                if gaps[step, side] < best:
                    best = gaps[step, side]
                    along = (lengths[:side].sum() + t[step, 0, 0] * lengths[side]) / lengths.sum()
                    nearest = index
            assert w == nearest
            assert abs((f - along + 0.5) % 1.0 - 0.5) < 1e-3


def test_a_loop_of_one_point_and_bad_input():
    which, fraction = nearest_on_loops([[1.0, 2.0, 3.0]], [SQUARE[:1], SQUARE + 9.0])
    assert which.tolist() == [0] and fraction.tolist() == [0.0]
    with pytest.raises(seqmorph.ArgumentError, match="loops"):
        nearest_on_loops([[0.0, 0.0, 0.0]], [])
    with pytest.raises(seqmorph.MeshError, match="NaN"):
        nearest_on_loops([[np.nan, 0.0, 0.0]], [SQUARE])
    with pytest.raises(seqmorph.ArgumentError, match="points"):
        nearest_on_loops([[0.0, 0.0]], [SQUARE])
    with pytest.raises(seqmorph.ArgumentError, match="loops"):  # not read as 4 points of 3
        nearest_on_loops([[0.0, 0.0, 0.0]], [np.zeros((6, 2))])
    assert nearest_on_loops(np.zeros((0, 3)), [SQUARE])[0].shape == (0,)
