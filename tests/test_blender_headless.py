"""The headless Blender scripts: a scene of the armature-driven synthetic
characters is built, morphed by examples/blender_morph.py and saved; bad
input exits non-zero; the demo's pictures and scene. Skipped without
Blender."""
import pathlib
import shutil
import struct
import subprocess
import sys
import zlib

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


def _png_chunks(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    at, chunks = 8, []
    while at < len(data):
        length, kind = struct.unpack(">I4s", data[at:at + 8])
        body = data[at + 8:at + 8 + length]
        assert struct.unpack(">I", data[at + 8 + length:at + 12 + length])[0] == \
            zlib.crc32(kind + body) & 0xFFFFFFFF
        chunks.append((kind, body))
        at += 12 + length
    return chunks


CHECK_DEMO_SCENE = f"""
import bpy, os, sys
sys.path.insert(0, {str(REPO)!r})
import addon
addon.register()
scene = bpy.context.scene
result = bpy.data.objects["tabby.morph"]
cache = result.modifiers["seqmorph"]
ok = (scene.seqmorph.source.name == "tabby" and scene.seqmorph.target.name == "hound"
      and scene.seqmorph.strategy == "IV" and os.path.isfile(bpy.path.abspath(cache.filepath))
      and scene.animation_data is not None and result.location.y < -0.5)
sys.exit(0 if ok else 1)
"""


def test_the_demo_leaves_a_contact_sheet_an_animated_preview_and_a_scene(tmp_path):
    run = subprocess.run([sys.executable, str(REPO / "examples" / "demo.py"), "--out",
                          str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    last = run.stdout.strip().splitlines()[-3:]  # the paths come last
    assert [line.split()[0] for line in last] == ["look:", "play:", "open:"]
    assert (tmp_path / "contact-sheet.png").stat().st_size > 10000
    chunks = _png_chunks(tmp_path / "preview.png")
    kinds = [kind for kind, _ in chunks]
    frame_count = struct.unpack(">I", chunks[kinds.index(b"acTL")][1][:4])[0]
    morph = seqmorph.io.read_pc2(tmp_path / "morph.pc2").frames
    assert frame_count == (len(morph) + 1) // 2 == kinds.count(b"fcTL") > 10
    # sequence numbers run over fcTL and fdAT chunks together, from 0
    numbers = [struct.unpack(">I", body[:4])[0] for kind, body in chunks
               if kind in (b"fcTL", b"fdAT")]
    assert numbers == list(range(len(numbers)))
    opened = blender(str(tmp_path / "morph.blend"), "--python-exit-code", "1", "--python-expr",
                     CHECK_DEMO_SCENE)
    assert opened.returncode == 0, opened.stderr[-2000:]


def test_the_morph_script_exits_non_zero_after_a_traceback(tmp_path):
    """Blender exits 0 after a script's traceback unless told otherwise;
    blender_morph.py promises non-zero (issue 19 item 11)."""
    broken = (f"import sys; sys.path.insert(0, {str(REPO)!r}); import addon; "
              "addon.operators.run_morph = lambda *args, **kwargs: 1 / 0")
    run = blender("--python-expr", broken, "--python", str(REPO / "examples" / "blender_morph.py"),
                  "--", "--out", str(tmp_path / "never.pc2"))
    assert run.returncode != 0 and "ZeroDivisionError" in run.stderr
