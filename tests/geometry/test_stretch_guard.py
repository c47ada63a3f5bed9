"""The stretch guard: a squashed patch of a sphere pulled back within the
bounds, keeping its turn; frames within the bounds, and a sphere grown as a
whole, left exactly as they are; a sphere told it grew too much pulled back
to its rest size, not past it; after the rounds, only spikes pulled on."""
import numpy as np

from seqmorph.geometry import stretch_guard
from seqmorph.geometry.stretch_guard import StretchGuard
from seqmorph.geometry.triangles import edge_stretch, edges
from seqmorph.skeleton.frames import axis_angle_rotation
from conftest import icosphere


def _squashed(vertices: np.ndarray, amount: float) -> np.ndarray:
    """The sphere with the cap around +z flattened towards its base plane
    by `amount` (1: onto it): the cap's triangles fold into slivers."""
    out = vertices.copy()
    cap = out[:, 2] > 0.6
    out[cap, 2] = 0.6 + (1 - amount) * (out[cap, 2] - 0.6)
    out[cap, :2] *= 1 - 0.9 * amount       # and drawn in, so its edges shrink below half
    return out


def test_a_squashed_cap_is_pulled_back_within_the_bounds():
    vertices, faces = icosphere(3)
    guard = StretchGuard.build(vertices, faces)
    turn = axis_angle_rotation(np.array([0.0, 1.0, 0.0]), 0.7)
    frames = np.stack([_squashed(vertices, 0.95) @ turn.T, vertices @ turn.T])
    share, worst = edge_stretch(vertices, faces, frames[:1])
    assert share > 0.02 and worst > 5
    guarded, changed = guard.guarded(frames)
    assert changed.tolist() == [0]
    share, worst = edge_stretch(vertices, faces, guarded[:1])
    assert share == 0 and worst < 2.0
    # the change is local: the far side of the sphere keeps its place and turn
    far = vertices[:, 2] < -0.5
    assert np.array_equal(guarded[0, far], frames[0, far])
    # a frame within the bounds is left exactly as it is
    assert np.array_equal(guarded[1], frames[1])


def test_a_sphere_grown_as_a_whole_is_not_pulled_back():
    vertices, faces = icosphere(2)
    guard = StretchGuard.build(vertices, faces)
    pair = edges(faces, len(vertices))
    rest = np.linalg.norm(vertices[pair[:, 0]] - vertices[pair[:, 1]], axis=1)
    for factor in (3.0, 5.0):
        grown = factor * vertices[None]
        same, changed = guard.guarded(grown)
        assert np.array_equal(same, grown) and not len(changed)
        # told its size is 1, it is pulled back to its rest size: not past it (asked
        # twice the way to its bound, a patch that moves as a whole would overshoot)
        # and never inverted
        pulled = guard.guarded(grown, np.ones(1))[0]
        ratio = np.linalg.norm(pulled[0, pair[:, 0]] - pulled[0, pair[:, 1]], axis=1) / rest
        np.testing.assert_allclose(ratio, 1.0, atol=1e-3)


def test_a_degenerate_triangle_and_an_open_mesh_are_guarded_without_harm():
    """A triangle without area (its cotangents unbounded: the Laplacian was
    no longer positive definite) and a mesh with a boundary are guarded as
    any other; the frames given are left as they are."""
    vertices, faces = icosphere(3)
    flat = vertices.copy()
    a, b, c = faces[0]
    flat[c] = 0.5 * (flat[a] + flat[b])                     # a triangle without area
    upper = faces[vertices[faces].mean(axis=1)[:, 2] > 0]    # an open patch: the upper half
    used = np.unique(upper)
    local = np.full(len(vertices), -1)
    local[used] = np.arange(len(used))
    for rest, triangles in ((flat, faces), (vertices[used], local[upper])):
        squashed = _squashed(rest, 0.95)[None]
        given = squashed.copy()
        guarded, changed = StretchGuard.build(rest, triangles).guarded(squashed)
        assert np.array_equal(squashed, given)       # one frame is not changed in place
        assert np.isfinite(guarded).all() and changed.tolist() == [0]
        assert edge_stretch(rest, triangles, guarded)[1] < 2.0 < \
            edge_stretch(rest, triangles, squashed)[1]


def test_after_its_rounds_the_guard_pulls_on_spikes_only(monkeypatch):
    """The rounds past GUARD_ROUNDS (what a triangle's neighbours held out)
    take only edges past SPIKE_LIMIT: without the first rounds, a sphere
    stretched 2.2x along x is left as it is, a squashed cap is pulled back."""
    vertices, faces = icosphere(3)
    guard = StretchGuard.build(vertices, faces)
    frames = np.stack([vertices * [2.2, 1.0, 1.0], _squashed(vertices, 0.95)])
    assert 1.9 < edge_stretch(vertices, faces, frames[:1])[1] < stretch_guard.SPIKE_LIMIT
    monkeypatch.setattr(stretch_guard, "GUARD_ROUNDS", 0)
    guarded, changed = guard.guarded(frames, np.ones(2))
    assert changed.tolist() == [1] and np.array_equal(guarded[0], frames[0])
    assert edge_stretch(vertices, faces, guarded[1:])[1] < 2.0
    monkeypatch.setattr(stretch_guard, "SPIKE_ROUNDS", 0)
    assert not len(guard.guarded(frames, np.ones(2))[1])
