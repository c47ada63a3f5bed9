"""Errors that say what is wrong and where, before the work (issue 19 item
12): frame names with other digits, a zero-frame cache, bad solver
arguments, outputs checked first, write errors naming the destination."""
import dataclasses
import errno
import os

import numpy as np
import pytest

import seqmorph
from seqmorph import io, synthetic
from seqmorph.cli import main as cli_main
from seqmorph.io.atomic import atomic_file


def test_frame_names_with_other_digits_sort(tmp_path):
    for name in ("take1\u00b22.obj", "take10.obj", "take2.obj", "take\u0663.obj"):
        io.write_obj(tmp_path / name, np.eye(3), [[0, 1, 2]])
    names = [os.path.basename(p) for p in io.read_sequence(tmp_path).paths]
    assert names == ["take1\u00b22.obj", "take2.obj", "take10.obj", "take\u0663.obj"]


def test_solver_arguments_are_named():
    with pytest.raises(ValueError, match="regularization: must be a finite number >= 0, got -1"):
        seqmorph.CholeskyFactor.least_squares(np.eye(3), regularization=-1)


@pytest.fixture(scope="module")
def tabby_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tabby")
    tabby = synthetic.make_character("tabby")
    io.write_obj(folder / "rest.obj", tabby.vertices, tabby.faces)
    seqmorph.save_rig(folder / "rig.json", tabby.rig)
    return folder, tabby


def test_a_cache_without_frames_is_refused_before_binding(tabby_files, tmp_path, capsys):
    folder, tabby = tabby_files
    with open(tmp_path / "empty.pc2", "wb") as handle:  # a valid PC2 header, zero samples
        import struct
        handle.write(struct.pack("<12siiffi", b"POINTCACHE2\0", 1, len(tabby.vertices), 0, 1, 0))
    assert cli_main(["bind", "--rest", str(folder / "rest.obj"), "--rig", str(folder / "rig.json"),
                     "--frames", str(tmp_path / "empty.pc2"), "--out", str(tmp_path / "b")]) == 1
    assert "empty.pc2: holds no frames" in capsys.readouterr().err


def test_output_paths_are_checked_before_the_work(tabby_files, tmp_path, capsys):
    folder, _ = tabby_files
    pair = ["--source-rest", str(folder / "rest.obj"), "--source-rig", str(folder / "rig.json"),
            "--target-rest", str(folder / "rest.obj"), "--target-rig", str(folder / "rig.json")]
    assert cli_main(["xparam", *pair, "--out", str(tmp_path)]) == 1
    assert "is a directory; name a file" in capsys.readouterr().err
    assert cli_main(["morph", *pair, "--source-frames", str(folder / "rest.obj"),
                     "--strategy", "II", "--out", str(tmp_path / "no" / "x.pc2")]) == 1
    assert "does not exist" in capsys.readouterr().err


def test_write_errors_name_the_destination_not_the_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.pc2"
    with pytest.raises(OSError) as info:
        with atomic_file(target):
            raise OSError(errno.ENOSPC, "No space left on device")
    assert info.value.filename == str(target) and not list(tmp_path.iterdir())


def test_bad_api_input_raises_seqmorph_errors_that_name_it(tabby_files):
    """Every error about bad input is a SeqmorphError (and a ValueError),
    so `except seqmorph.SeqmorphError` catches it; a NaN names its vertex
    (the weld ran first and blamed a marker's face)."""
    _, tabby = tabby_files
    rest = tabby.vertices.copy()
    rest[100, 1] = np.nan
    with pytest.raises(seqmorph.MeshError, match="vertex 100 has a NaN"):
        seqmorph.bind(rest, tabby.faces, tabby.rig)
    faces = tabby.faces.copy()
    faces[7, 2] = len(rest)
    with pytest.raises(seqmorph.MeshError, match="face 7 has a vertex index out of range"):
        seqmorph.bind(tabby.vertices, faces, tabby.rig)
    zero_up = dataclasses.replace(tabby.rig, up=np.zeros(3))
    with pytest.raises(seqmorph.RigError, match='"up" must be three finite numbers'):
        seqmorph.bind(tabby.vertices, tabby.faces, zero_up)
    markers = tabby.rig.markers.copy()
    markers[np.flatnonzero(~tabby.rig.virtual)[1]] = -7
    with pytest.raises(seqmorph.RigError, match="needs a marker"):
        seqmorph.bind(tabby.vertices, tabby.faces, dataclasses.replace(tabby.rig, markers=markers))
    with pytest.raises(seqmorph.ArgumentError, match=r"vertices: expected shape \(\*, 3\)"):
        seqmorph.bind(tabby.vertices[:, :2], tabby.faces, tabby.rig)
    with pytest.raises(seqmorph.ArgumentError, match="weights must lie in"):
        seqmorph.weight_curve(1.5)
    assert issubclass(seqmorph.ArgumentError, ValueError)


def test_frames_in_other_units_than_the_rest_pose_are_refused(tabby_files, tmp_path, capsys):
    # a rest pose in metres and frames in millimetres: every edge of the result
    # was stretched (100 % past 2x, printed but done)
    _, tabby = tabby_files
    binding = seqmorph.bind(tabby.vertices, tabby.faces, tabby.rig)
    frames, _ = synthetic.animate(tabby, "walk", 4)
    with pytest.raises(seqmorph.ArgumentError, match=r"frames: frame 0 is 1e\+03 times the size"):
        seqmorph.transfer(binding, binding, 1000.0 * frames)
    with pytest.raises(seqmorph.ArgumentError, match="frame 2 is 0.01 times"):
        seqmorph.transfer(binding, binding, frames * np.array([1, 1, 0.01, 1])[:, None, None])
    seqmorph.transfer(binding, binding, 1.5 * frames)  # a size the motion may reach: taken
