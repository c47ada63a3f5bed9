"""Disk maps of end caps and the compatible mesh (cross-parameterization,
in progress): the properties that hold already."""
import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.disk_map import boundary_loop, disk_coordinates, map_through_disk
from seqmorph.xparam import cross_parameterize, map_end_caps, surface_quality
from conftest import icosphere


def _hemisphere(subdivisions=3):
    v, f = icosphere(subdivisions)
    keep = (v[f][:, :, 2] > -1e-9).all(axis=1)
    f = f[keep]
    ids = np.unique(f)
    local = np.full(len(v), -1)
    local[ids] = np.arange(len(ids))
    return v[ids], local[f]


def test_mean_value_parameterization_of_a_disk_folds_no_triangle():
    v, f = _hemisphere()
    frame = np.eye(3)[[2, 0, 1]]  # u = +z, v = +x, w = +y
    uv = disk_coordinates(v, f, np.zeros(3), frame)
    loop = boundary_loop(f)
    assert np.allclose(np.linalg.norm(uv[loop], axis=1), 1)
    assert (np.linalg.norm(uv, axis=1) <= 1 + 1e-12).all()
    a, b, c = (uv[f[:, k]] for k in range(3))
    signed = (b - a)[:, 0] * (c - a)[:, 1] - (b - a)[:, 1] * (c - a)[:, 0]
    assert (signed > 0).all() or (signed < 0).all()     # an embedding: one orientation
    # the boundary vertex nearest +v sits at angle 0, the one nearest +w at 90 degrees
    nearest_v = loop[np.argmax(v[loop, 0])]
    assert np.allclose(uv[nearest_v], [1, 0], atol=1e-9)
    # a map of the disk onto itself through its own coordinates is the identity
    assert np.allclose(map_through_disk(uv, v, f, uv), v, atol=1e-9)


def test_regions_that_are_not_disks_are_refused():
    v, f = icosphere(2)
    with pytest.raises(seqmorph.MeshError, match="no boundary"):
        boundary_loop(f)
    band = f[np.abs(v[f][:, :, 2]).max(axis=1) < 0.5]
    with pytest.raises(seqmorph.MeshError, match="loops|touches"):
        boundary_loop(band)


def test_compatible_mesh_lies_on_the_target_and_covers_it(pair):
    source, target = pair["tabby"][1], pair["hound"][1]
    compatible = cross_parameterize(source, target)
    assert compatible.vertices.shape == source.vertices.shape
    assert np.array_equal(compatible.faces, source.faces)
    quality = surface_quality(compatible, source, target)
    assert quality["max distance to target"] < 1e-3
    assert quality["target vertices beyond 1 %"] < 0.02
    assert quality["max marker distance"] < 0.03
    assert quality["flipped triangles"] < 0.03
    # the end caps sit on the target's matching caps
    held, places, covered = map_end_caps(source, target)
    assert len(held) > 0 and covered.any()
    assert np.allclose(compatible.vertices[held], places)


def test_cli_xparam_writes_the_compatible_mesh_and_its_figures(tmp_path, capsys):
    from seqmorph.cli import main as cli_main
    for name in ("tabby", "hound"):
        c = synthetic.make_character(name)
        seqmorph.io.write_obj(tmp_path / f"{name}.obj", c.vertices, c.faces)
        seqmorph.save_rig(tmp_path / f"{name}.json", c.rig)
    args = ["xparam", "--source-rest", str(tmp_path / "tabby.obj"),
            "--source-rig", str(tmp_path / "tabby.json"),
            "--target-rest", str(tmp_path / "hound.obj"),
            "--target-rig", str(tmp_path / "hound.json"), "--out", str(tmp_path / "c.obj")]
    assert cli_main(args) == 0
    vertices, faces = seqmorph.io.read_obj(tmp_path / "c.obj")
    tabby = synthetic.make_character("tabby")
    assert np.array_equal(faces, tabby.faces) and vertices.shape == tabby.vertices.shape
    printed = capsys.readouterr().out
    assert "template fitting" in printed and "flipped triangles" in printed
