"""Binding and cage-sequence extraction on synthetic sequences with known
ground truth, the bind command, and its error paths."""
import json

import numpy as np
import pytest

import seqmorph
from seqmorph import cli, io, synthetic
from seqmorph.cage.binding import carried_cages
from seqmorph.skeleton.frames import minimal_rotation


@pytest.fixture(scope="module")
def hound():
    c = synthetic.make_character("hound")
    frames, _ = synthetic.animate(c, "gallop", 24)
    return c, frames, seqmorph.bind(c.vertices, c.faces, c.rig)


def test_rest_mesh_is_reproduced(hound):
    c, _, binding = hound
    assert np.allclose(binding.weights.sum(axis=1), 1)
    assert np.allclose(binding.reconstruct(binding.cage.vertices), c.vertices, atol=1e-9)


def test_representation_error_bounds(hound):
    c, frames, binding = hound
    cages = seqmorph.extract_cages(binding, frames)
    error = np.linalg.norm(binding.reconstruct(cages) - frames, axis=2)
    error /= np.linalg.norm(np.ptp(c.vertices, axis=0))
    assert error.mean() < 0.005 and error.max() < 0.03
    # the cage moves with the mesh: far from the rest cage where the legs swing
    assert np.abs(cages - binding.cage.vertices).max() > 0.1


def test_a_rigid_motion_gives_the_moved_rest_cage(hound):
    c, _, binding = hound
    rotation = minimal_rotation(np.array([1.0, 0, 0]), np.array([0.0, 0.6, 0.8]))
    moved = np.stack([c.vertices, c.vertices @ rotation.T + [0.5, 1.0, -2.0]])
    cages = seqmorph.extract_cages(binding, moved)
    assert np.allclose(cages[0], binding.cage.vertices, atol=1e-9)
    assert np.allclose(cages[1], binding.cage.vertices @ rotation.T + [0.5, 1.0, -2.0],
                       atol=1e-9)
    # the skeleton-carried prior alone is exact for a rigid motion too
    assert np.allclose(carried_cages(binding, moved)[1], cages[1], atol=1e-9)


def test_extraction_solves_the_dense_least_squares_a_region_at_a_time(hound):
    # The normal equations are summed a region's rows at a time on the
    # cage vertices those rows use: the same as the dense products, with
    # rows that reach into other regions, a row of zeros and a lone region.
    from seqmorph.cage.binding import _normal_equations
    c, frames, binding = hound
    weights, labels = binding.weights.copy(), binding.labels.copy()
    weights[5] = 0.0
    labels[7] = labels.max() + 1
    rng = np.random.default_rng(2)
    weights[rng.choice(len(weights), 40, replace=False), rng.choice(weights.shape[1], 40)] = 0.3
    positions = rng.normal(size=(len(weights), 6))
    normal, rhs = _normal_equations(weights, labels, positions)
    np.testing.assert_allclose(normal, weights.T @ weights, rtol=0, atol=1e-12)
    np.testing.assert_allclose(rhs, weights.T @ positions, rtol=0, atol=1e-12)


def test_extraction_rejects_bad_frames(hound):
    c, frames, binding = hound
    with pytest.raises(ValueError, match="frames"):
        seqmorph.extract_cages(binding, frames[:, :-1])
    bad = frames[:3].copy()
    bad[2, 10, 0] = np.inf
    with pytest.raises(seqmorph.MeshError, match="frame 2"):
        seqmorph.extract_cages(binding, bad)


def test_bind_rejects_tiny_meshes(hound):
    c = hound[0]
    with pytest.raises(seqmorph.MeshError, match="at least 4"):
        seqmorph.bind(c.vertices[:3], c.faces[:1], c.rig)


def test_bind_command(tmp_path, hound, capsys):
    c, frames, binding = hound
    io.write_obj(tmp_path / "rest.obj", c.vertices, c.faces)
    io.write_pc2(tmp_path / "gallop.pc2", frames)
    seqmorph.save_rig(tmp_path / "rig.json", c.rig)
    out = tmp_path / "bound"
    assert cli.main(["bind", "--rest", str(tmp_path / "rest.obj"), "--rig",
                     str(tmp_path / "rig.json"), "--frames", str(tmp_path / "gallop.pc2"),
                     "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "25 joints" in printed and "representation error" in printed
    cage_v, cage_f = io.read_obj(out / "cage.obj")
    assert np.allclose(cage_v, binding.cage.vertices) and np.array_equal(cage_f, binding.cage.faces)
    skeleton = json.loads((out / "skeleton.json").read_text())
    assert skeleton["joints"] == c.rig.names
    assert np.allclose(skeleton["frames"], binding.skeleton.positions(frames), atol=1e-5)
    rebuilt = io.read_pc2(out / "reconstructed.pc2").frames
    cages = io.read_pc2(out / "cages.pc2").frames
    assert rebuilt.shape == frames.shape and cages.shape == (24, len(cage_v), 3)
    # the cages are those of the rest weights; the frames are rebuilt from them by the
    # weights fitted to the frames (PC2 is float32)
    assert np.allclose(cages, seqmorph.extract_cages(binding, frames), atol=1e-4)
    assert np.allclose(rebuilt, seqmorph.fit_to_frames(binding, frames).reconstruct(cages),
                       atol=1e-4)
    assert "with the weights fitted to them" in printed

    # frames of another mesh: an error, and the previous output is untouched
    io.write_pc2(tmp_path / "other.pc2", frames[:, :100])
    assert cli.main(["bind", "--rest", str(tmp_path / "rest.obj"), "--rig",
                     str(tmp_path / "rig.json"), "--frames", str(tmp_path / "other.pc2"),
                     "--out", str(out)]) == 1
    assert "100 vertices" in capsys.readouterr().err
    assert (out / "cages.pc2").exists()
