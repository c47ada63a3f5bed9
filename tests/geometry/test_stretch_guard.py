"""The stretch guard: a squashed patch of a sphere pulled back within the
bounds, keeping its turn; frames within the bounds, and a sphere grown as a
whole, left exactly as they are; a sphere told it grew too much pulled back
to its rest size, not past it."""
import numpy as np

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
