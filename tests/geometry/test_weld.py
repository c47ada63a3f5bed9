"""Welding coincident vertices (seqmorph.geometry.weld): copies a rounding
error apart merge wherever they lie, vertices farther apart than the
tolerance stay apart."""
import numpy as np

from seqmorph import synthetic
from seqmorph.geometry.weld import TOLERANCE, weld


def _split(vertices, faces):
    """Every triangle corner a vertex of its own (as glTF importers give)."""
    return vertices[faces.ravel()], np.arange(faces.size).reshape(-1, 3)


def test_copies_a_rounding_error_apart_weld_even_across_grid_lines():
    tabby = synthetic.make_character("tabby")
    span = np.linalg.norm(np.ptp(tabby.vertices, axis=0))
    step = TOLERANCE * span
    # every vertex moved onto a line of the grid the tolerance makes, where
    # copies nudged either way round to different cells
    on_lines = np.round(tabby.vertices / step) * step
    split, faces = _split(on_lines, tabby.faces)
    rng = np.random.default_rng(2)
    nudge = rng.normal(size=split.shape)
    nudged = split + 0.3 * step * nudge / np.linalg.norm(nudge, axis=1, keepdims=True)
    welded, welded_faces, w = weld(nudged, faces)
    assert w.count == len(tabby.vertices)
    np.testing.assert_array_equal(welded_faces.shape, tabby.faces.shape)
    # numbered in the order of each group's first copy, which keeps its place
    first = np.unique(w.index, return_index=True)[1]
    np.testing.assert_array_equal(np.sort(first), first)
    np.testing.assert_array_equal(welded, nudged[first])
    np.testing.assert_allclose(w.spread(welded), nudged, atol=step)


def test_vertices_farther_apart_than_the_tolerance_stay_apart_and_collapsed_faces_go():
    vertices = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 0, 0]])
    span = np.linalg.norm(np.ptp(vertices, axis=0))
    vertices[4, 1] += 0.5 * TOLERANCE * span      # vertex 4 a copy of 1
    apart = vertices.copy()
    apart[4, 1] += 2.0 * TOLERANCE * span          # now beyond the tolerance
    faces = np.array([[0, 1, 2], [0, 2, 3], [1, 4, 3], [0, 3, 1]])
    same, same_faces, w = weld(vertices, faces)
    assert w.count == 4 and list(w.index) == [0, 1, 2, 3, 1]
    assert len(same_faces) == 3                    # (1, 4, 3) collapsed
    kept, kept_faces, w = weld(apart, faces)
    assert w.identity and len(kept_faces) == 4
    np.testing.assert_array_equal(kept, apart)


def test_piles_of_copies_at_one_place_weld_without_comparing_every_pair():
    # unused vertices piled at the origin, as exporters leave them: 3000 exact
    # copies, then 3000 copies a rounding error apart (the pair search would
    # compare 4.5 million pairs of each pile)
    tabby = synthetic.make_character("tabby")
    n = len(tabby.vertices)
    span = np.linalg.norm(np.ptp(tabby.vertices, axis=0))
    rng = np.random.default_rng(5)
    for pile in (np.zeros((3000, 3)), 1e-3 * TOLERANCE * span * rng.normal(size=(3000, 3))):
        welded, faces, w = weld(np.vstack([tabby.vertices, pile]), tabby.faces)
        assert w.count == n + 1 and len(faces) == len(tabby.faces)
        assert (w.index[n:] == n).all()
