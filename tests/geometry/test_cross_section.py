"""Plane cross-sections: loops on closed, open and non-manifold meshes, and
the same (edge, t) pairs followed through a deforming sequence."""
import numpy as np
import pytest

from seqmorph import io
from seqmorph.geometry.cross_section import CrossSection, nearest_section, plane_sections
from seqmorph.geometry.shapes import tube_surface
from conftest import shared_data


@pytest.fixture
def tube():
    xs = np.linspace(0, 2, 21)
    return tube_surface(xs, 0.3, 16, cap=0.1)


def test_tube_cut_across_is_one_closed_loop_around_the_axis(tube):
    v, f = tube
    sections = plane_sections(v, f, [0.73, 0, 0], [1, 0, 0])
    assert len(sections) == 1 and sections[0].closed
    section = sections[0]
    # each quad of the ring is two triangles: the cut crosses 16 ring edges
    # and 16 diagonals
    assert len(section.t) == 32 and ((section.t >= 0) & (section.t <= 1)).all()
    points = section.points(v)
    np.testing.assert_allclose(points[:, 0], 0.73, atol=1e-12)
    radius = np.linalg.norm(points[:, 1:], axis=1)
    assert (radius <= 0.3 + 1e-12).all() and (radius >= 0.3 * np.cos(np.pi / 16) - 1e-12).all()
    np.testing.assert_allclose(section.centroid(v), [0.73, 0, 0], atol=1e-12)
    # consecutive points are neighbours around the ring
    steps = np.linalg.norm(np.diff(points, axis=0, append=points[:1]), axis=1)
    assert steps.max() < 2 * 0.3 * np.sin(np.pi / 16)


def test_plane_through_vertices_still_gives_one_loop(tube):
    v, f = tube
    sections = plane_sections(v, f, [0.4, 0, 0], [1, 0, 0])  # exactly on ring 4
    assert len(sections) == 1 and sections[0].closed
    np.testing.assert_allclose(sections[0].points(v)[:, 0], 0.4, atol=1e-12)


def test_two_limbs_give_two_loops_and_the_nearest_is_kept(tube):
    v, f = tube
    legs_v = np.vstack([v + [0, 0, 1], v - [0, 0, 1]])
    legs_f = np.vstack([f, f + len(v)])
    sections = plane_sections(legs_v, legs_f, [1.0, 0, 0], [1, 0, 0])
    assert len(sections) == 2 and all(s.closed for s in sections)
    kept = nearest_section(sections, legs_v, [1.0, 0.3, -1.0])
    np.testing.assert_allclose(kept.centroid(legs_v), [1.0, 0, -1.0], atol=1e-12)


def test_a_limb_cut_open_by_a_hole_is_kept_over_the_closed_loop_of_another(tube):
    v, f = tube
    legs_v = np.vstack([v + [0, 0, 1], v - [0, 0, 1]])
    near_leg = np.flatnonzero(np.isclose(v[f].mean(axis=1)[:, 0], 1.05, atol=0.05))[:1]
    legs_f = np.vstack([np.delete(f, near_leg, axis=0), f + len(v)])
    sections = plane_sections(legs_v, legs_f, [1.05, 0, 0], [1, 0, 0])
    assert sorted(s.closed for s in sections) == [False, True]
    kept = nearest_section(sections, legs_v, [1.05, 0.3, 1.0])
    assert not kept.closed and kept.centroid(legs_v)[2] > 0.9


def test_slit_mesh_gives_an_open_chain(tube):
    v, f = tube
    ring_faces = np.flatnonzero(np.isclose(v[f].mean(axis=1)[:, 0], 1.05, atol=0.05))
    slit = np.delete(f, ring_faces[:1], axis=0)  # a face removed where the plane cuts
    sections = plane_sections(v, slit, [1.05, 0, 0], [1, 0, 0])
    assert len(sections) == 1 and not sections[0].closed
    assert nearest_section(sections, v, [1.05, 0.3, 0]) is sections[0]
    centroid = sections[0].centroid(v)
    assert np.linalg.norm(centroid[1:]) < 0.1


def test_non_manifold_edge_does_not_break_the_walk(tube):
    v, f = tube
    # a fin: one extra triangle on a ring edge makes that edge shared by 3 faces
    a, b = f[100][0], f[100][1]
    fin_v = np.vstack([v, 0.5 * (v[a] + v[b]) + [0, 0, 0.5]])
    fin_f = np.vstack([f, [[a, b, len(v)]]])
    x = 0.5 * (v[a, 0] + v[b, 0])
    sections = plane_sections(fin_v, fin_f, [x, 0, 0], [1, 0, 0.01])
    assert sum(len(s.t) for s in sections) >= 16
    assert all(np.isfinite(s.centroid(fin_v)).all() for s in sections)


def test_same_edges_follow_a_sequence(tube, rng):
    v, f = tube
    section = plane_sections(v, f, [1.1, 0, 0], [1, 0, 0])[0]
    rotation, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    frames = np.stack([v, v @ rotation.T + [1, 2, 3], v * 2.0])
    centroids = section.centroid(frames)
    assert centroids.shape == (3, 3)
    np.testing.assert_allclose(centroids[1], [1.1, 0, 0] @ rotation.T + [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(centroids[2], [2.2, 0, 0], atol=1e-12)


def test_centroid_weights_give_the_centroid_of_a_loop_a_chain_and_a_point(tube, rng):
    v, f = tube
    loop = plane_sections(v, f, [0.73, 0, 0], [1, 0.2, 0.1])[0]
    chain = CrossSection(loop.edges[:9], loop.t[:9], False)
    point = CrossSection(loop.edges[:1], loop.t[:1], False)
    frames = v[None] + rng.normal(scale=0.05, size=(3,) + v.shape)
    for section in (loop, chain, point):
        for x in (v, frames):
            weights = section.centroid_weights(x)
            np.testing.assert_allclose(np.einsum("...k,...kd->...d", weights, section.points(x)),
                                       section.centroid(x), atol=1e-12)
    # no length: its first point
    flat = np.repeat(v[:1], len(v), axis=0)
    np.testing.assert_array_equal(loop.centroid_weights(flat), np.eye(len(loop.t))[0])


def test_misses_and_bad_arguments(tube):
    v, f = tube
    assert plane_sections(v, f, [5, 0, 0], [1, 0, 0]) == []
    with pytest.raises(ValueError, match="plane misses"):
        nearest_section([], v, [0, 0, 0])
    with pytest.raises(ValueError, match="normal: must be a non-zero"):
        plane_sections(v, f, [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="faces: index out of range"):
        plane_sections(v, f + 1000, [0, 0, 0], [1, 0, 0])
    with pytest.raises(ValueError, match="vertices and origin: must be finite"):
        plane_sections(v, f, [np.nan, 0, 0], [1, 0, 0])


def test_horse_leg_section_and_its_gallop():
    """The Sumner-Popovic horse is open and non-manifold in places; a cut
    across the torso must still give closed loops, and the centroid of the
    same (edge, t) pairs must move with the gallop."""
    seq = io.read_sequence(shared_data("horse-gallop"))
    rest = seq.frames[0]
    lo, hi = rest.min(0), rest.max(0)
    axis = int(np.argmax(hi - lo))  # the body's long axis
    normal = np.eye(3)[axis]
    centre = 0.5 * (lo + hi)
    sections = plane_sections(rest, seq.faces, centre, normal)
    assert any(s.closed for s in sections)
    torso = max(sections, key=lambda s: s.length(rest))
    path = torso.centroid(seq.frames)
    assert path.shape == (48, 3) and np.isfinite(path).all()
    assert np.ptp(path[:, axis]) > 0.0
