"""Shared fixtures: cages made in the test, and the path of ../shared/data."""
from __future__ import annotations

import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


def shared_data(*parts: str) -> pathlib.Path:
    """A path under ../shared/data; the test skips when it is absent."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"{path} is absent (../shared/data is not beside this clone)")
    return path


def icosphere(subdivisions: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """A unit icosphere with outward faces."""
    t = (1.0 + 5 ** 0.5) / 2.0
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    vertices = [np.array(p, float) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(subdivisions):
        midpoint = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in midpoint:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                midpoint[key] = len(vertices) - 1
            return midpoint[key]

        new_faces = []
        for a, b, c in faces:
            ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
            new_faces += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new_faces
    return np.array(vertices), np.array(faces, dtype=np.int32)


def closed_and_outward(faces: np.ndarray) -> bool:
    """Every directed edge of `faces` once and every edge in two faces."""
    edges = np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])
    return (len(np.unique(edges, axis=0)) == len(edges) and
            len(np.unique(np.sort(edges, axis=1), axis=0)) * 2 == len(edges))


def assert_regions_hold_the_mesh(binding, share: float = 0.995) -> None:
    """Each region's own cage is closed and outward and holds its vertices,
    but for a `share` of them or two (a vertex on a cross-section's plane may
    lie just beyond its region's fan; two legs' stumps may overlap inside a
    branch's cage, which mean value coordinates do not mind); the weights
    reproduce the rest mesh, sum to 1 and stay small (no vertex can explode
    when the cage moves)."""
    import seqmorph

    cage = binding.cage
    assert closed_and_outward(cage.faces)
    for r, part in enumerate(cage.regions):
        assert closed_and_outward(part.faces)
        ids = np.flatnonzero(binding.labels == r)
        if ids.size:
            layers = seqmorph.winding_numbers(part.positions(cage.vertices), part.faces,
                                              binding.vertices[ids])
            assert (layers < 0.5).sum() <= max(2, (1 - share) * len(ids)), r
    assert np.allclose(binding.weights.sum(axis=1), 1)
    assert np.allclose(binding.weights @ cage.vertices, binding.vertices, atol=1e-9 * np.ptp(
        binding.vertices).max())
    assert np.abs(binding.weights).sum(axis=1).max() <= 5.0
    assert binding.quality.max_abs_sum == pytest.approx(np.abs(binding.weights).sum(axis=1).max())


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


@pytest.fixture
def star_cage(rng):
    """A non-convex, star-shaped cage: an icosphere (42 vertices) with radii
    perturbed by up to 35 %; returns (vertices, faces, radii)."""
    vertices, faces = icosphere(1)
    radii = 1.0 + rng.uniform(-0.35, 0.35, len(vertices))
    return vertices * radii[:, None], faces, radii


@pytest.fixture(scope="session")
def pair():
    """The two synthetic characters and their bindings: name -> (character,
    binding), shared by the tests (which must not change them)."""
    import seqmorph
    from seqmorph import synthetic

    out = {}
    for name in synthetic.CHARACTERS:
        c = synthetic.make_character(name)
        out[name] = (c, seqmorph.bind(c.vertices, c.faces, c.rig))
    return out
