"""The edges past their bounds, each edge's length in each frame and each
frame's total edge length against the same in numpy; the search for room
when there are many; argument errors."""
import numpy as np
import pytest

import seqmorph
from seqmorph.geometry.kernels import edge_length_totals, edge_lengths, edges_beyond
from seqmorph.geometry.triangles import edges, face_edges
from conftest import icosphere


def _in_numpy(positions, pairs, squares, low, high):
    along = positions[pairs[:, 1]] - positions[pairs[:, 0]]               # (e, F, 3)
    ratio = np.einsum("efi,efi->ef", along, along) / squares[:, None]
    return np.nonzero(~((ratio >= low) & (ratio <= high)))


@pytest.mark.parametrize("spread", [0.05, 0.6])     # few found, then more than the first room
def test_edges_beyond_are_those_numpy_finds_in_edge_order(rng, spread):
    vertices, faces = icosphere(3)
    pairs = edges(faces, len(vertices))
    frames = 7
    positions = vertices[:, None] * rng.uniform(1 - spread, 1 + spread, (len(vertices), frames, 3))
    rest = vertices[pairs[:, 1]] - vertices[pairs[:, 0]]
    squares = np.einsum("ei,ei->e", rest, rest)
    low, high = rng.uniform(0.6, 0.9, frames), rng.uniform(1.1, 1.5, frames)
    edge, frame = edges_beyond(positions, pairs, squares, low, high)
    want_edge, want_frame = _in_numpy(positions, pairs, squares, low, high)
    assert np.array_equal(edge, want_edge) and np.array_equal(frame, want_frame)
    assert len(edge) > (1024 if spread > 0.5 else 0)


def test_a_nan_position_is_beyond(rng):
    vertices, faces = icosphere(1)
    pairs = edges(faces, len(vertices))
    positions = np.repeat(vertices[:, None], 2, axis=1)
    positions[3, 1] = np.nan
    squares = np.sum((vertices[pairs[:, 1]] - vertices[pairs[:, 0]]) ** 2, axis=1)
    edge, frame = edges_beyond(positions, pairs, squares, np.full(2, 0.9), np.full(2, 1.1))
    assert (frame == 1).all() and np.array_equal(edge, np.flatnonzero((pairs == 3).any(axis=1)))


def test_face_edges_name_each_side_of_each_face():
    vertices, faces = icosphere(1)
    pairs, sides = face_edges(faces, len(vertices))
    assert np.array_equal(pairs, edges(faces, len(vertices)))
    for k in range(3):
        side = np.sort(np.stack([faces[:, k], faces[:, (k + 1) % 3]], axis=1), axis=1)
        assert np.array_equal(pairs[sides[:, k]], side)


def test_edges_beyond_refuses_bad_input_naming_it():
    positions, pairs = np.zeros((4, 2, 3)), np.array([[0, 1], [2, 3]])
    squares, bounds = np.ones(2), np.ones(2)
    with pytest.raises(seqmorph.MeshError, match="edges"):
        edges_beyond(positions, [[0, 4], [2, 3]], squares, bounds, bounds)
    with pytest.raises(seqmorph.MeshError, match="edges"):
        edges_beyond(positions, [[-1, 1], [2, 3]], squares, bounds, bounds)
    with pytest.raises(ValueError, match="rest_squares"):
        edges_beyond(positions, pairs, np.ones(3), bounds, bounds)
    with pytest.raises(ValueError, match="high"):
        edges_beyond(positions, pairs, squares, bounds, np.ones(3))
    with pytest.raises(ValueError, match="positions"):
        edges_beyond(np.zeros((4, 3)), pairs, squares, bounds, bounds)
    with pytest.raises(ValueError, match="rest_squares, low or high"):
        edges_beyond(positions, pairs, [1.0, np.nan], bounds, bounds)
    with pytest.raises(ValueError, match="edges"):
        edges_beyond(positions, [[0.5, 1], [2, 3]], squares, bounds, bounds)


def test_edge_length_totals_are_numpys(rng):
    vertices, faces = icosphere(2)
    pairs = edges(faces, len(vertices))
    positions = vertices[:, None] * rng.uniform(0.5, 2.0, (len(vertices), 5, 3))
    along = positions[pairs[:, 1]] - positions[pairs[:, 0]]
    np.testing.assert_allclose(edge_length_totals(positions, pairs),
                               np.linalg.norm(along, axis=2).sum(axis=0), rtol=1e-12)
    with pytest.raises(seqmorph.MeshError, match="edges"):
        edge_length_totals(positions, [[0, len(vertices)]])
    with pytest.raises(ValueError, match="positions"):
        edge_length_totals(positions[:, 0], pairs)


def test_edge_lengths_are_numpys_norms_to_the_bit(rng):
    vertices, faces = icosphere(2)
    pairs = edges(faces, len(vertices))
    positions = vertices[:, None] * rng.uniform(0.5, 2.0, (len(vertices), 5, 3)) + 1e3
    along = positions[pairs[:, 0]] - positions[pairs[:, 1]]                # (e, F, 3)
    squares = along[..., 0] * along[..., 0]
    for axis in (1, 2):  # x^2 + y^2 + z^2 in that order, as the kernel sums them
        squares += along[..., axis] * along[..., axis]
    np.testing.assert_array_equal(edge_lengths(positions, pairs), np.sqrt(squares))
    assert edge_lengths(positions, np.zeros((0, 2), dtype=int)).shape == (0, 5)
    with pytest.raises(seqmorph.MeshError, match="edges"):
        edge_lengths(positions, [[0, len(vertices)]])
    with pytest.raises(ValueError, match="positions"):
        edge_lengths(positions[:, 0], pairs)
