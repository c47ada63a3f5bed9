"""The headless Blender scripts: a scene of the armature-driven synthetic
characters is built, morphed by examples/blender_morph.py and saved; bad
input exits non-zero. Skipped without Blender."""
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic

REPO = pathlib.Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.skipif(shutil.which("blender") is None, reason="Blender is absent")


def blender(*args):
    return subprocess.run(["blender", "-b", "--factory-startup", *args], capture_output=True,
                          text=True, timeout=600)


def test_build_a_scene_morph_it_headless_and_refuse_bad_names(tmp_path):
    scene = tmp_path / "morph.blend"
    made = blender("--python", str(REPO / "examples" / "blender_synthetic_scene.py"), "--",
                   str(scene))
    assert made.returncode == 0 and scene.exists(), made.stderr[-2000:]
    run = blender(str(scene), "--python", str(REPO / "examples" / "blender_morph.py"), "--",
                  "--strategy", "II", "--shape-weight", "0.4", "--out", "//out.pc2")
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    frames = seqmorph.io.read_pc2(tmp_path / "out.pc2").frames
    tabby = synthetic.make_character("tabby")
    assert frames.shape == (48, len(tabby.vertices), 3)  # the walk's frames, the tabby's mesh
    assert np.isfinite(frames).all() and np.ptp(frames, axis=0).max() > 0.1
    bad = blender(str(scene), "--python", str(REPO / "examples" / "blender_morph.py"), "--",
                  "--source", "nobody", "--out", "//never.pc2")
    assert bad.returncode != 0 and "nobody" in bad.stdout + bad.stderr
    assert not (tmp_path / "never.pc2").exists()
