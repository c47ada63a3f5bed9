"""seqmorph._arrays: the row sums of |w| made a block of rows at a time."""
import numpy as np

from seqmorph._arrays import ABS_BLOCK, abs_row_sums


def test_row_sums_of_abs_across_blocks_are_those_of_the_whole_array():
    rows = np.random.default_rng(5).normal(size=(2 * ABS_BLOCK + 17, 7))
    assert np.array_equal(abs_row_sums(rows), np.abs(rows).sum(axis=1))
    assert np.array_equal(abs_row_sums(rows[:3]), np.abs(rows[:3]).sum(axis=1))
    assert abs_row_sums(np.zeros((0, 7))).shape == (0,)
