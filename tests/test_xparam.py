"""The compatible mesh (cross-parameterization, issue 5 in progress): the
properties that hold already, on the synthetic pair."""
import numpy as np

import seqmorph
from seqmorph import synthetic
from seqmorph.xparam import cross_parameterize, surface_quality


def test_compatible_mesh_lies_on_the_target_and_covers_it(pair):
    source, target = pair["tabby"][1], pair["hound"][1]
    compatible = cross_parameterize(source, target)
    assert compatible.vertices.shape == source.vertices.shape
    assert np.array_equal(compatible.faces, source.faces)
    quality = surface_quality(compatible, source, target)
    assert quality["max distance to target"] < 1e-3
    assert quality["target vertices beyond 1 %"] < 0.01
    assert quality["max marker distance"] < 0.01
    assert quality["flipped triangles"] < 0.01
    assert quality["new degenerate triangles"] == 0


def _tip_spacing(vertices, faces, tip):
    around = np.unique(faces[(faces == tip).any(axis=1)])
    return np.linalg.norm(vertices[around[around != tip]] - vertices[tip], axis=1).mean()


def test_compatible_mesh_is_as_fine_at_the_tips_as_the_target(pair):
    # A tip vertex alone at a snout's point with its neighbours far back makes a spike
    # in every shape blended between the source and the compatible mesh.
    source, target = pair["tabby"][1], pair["hound"][1]
    compatible = cross_parameterize(source, target)
    for j, kind in enumerate(source.skeleton.kinds):
        if kind == "end":
            fitted = _tip_spacing(compatible.vertices, source.faces, source.rig.markers[j])
            own = _tip_spacing(target.vertices, target.faces, target.rig.markers[j])
            assert fitted < 2.0 * own, source.rig.names[j]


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
