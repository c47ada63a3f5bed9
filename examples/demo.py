"""make demo: mesh sequence morphing (Strategy IV) on the project's own
synthetic characters, end to end.

The tabby (a cat-like quadruped) walks; the hound (longer legs, another
mesh resolution) gallops. Strategy IV blends the two motions by time
warping and, along the blended motion, morphs the tabby's shape into the
hound's (shape and motion weights both ramp from 0 to 1). Writes into OUT
(default demo-out/):

    morph.pc2          the morph, for Blender's Mesh Cache modifier on rest.obj
    rest.obj           the tabby's rest mesh (the morph's connectivity)
    frames/            the morph as OBJ frames
    contact-sheet.png  source, target and morph rows
    preview.png        an animated PNG of the three side by side (a browser plays it)
    morph.blend        the tabby, the hound and the add-on's morph playing in a scene

The pictures and the scene need Blender (`make demo` installs it). Everything
is generated here; no data needs to be downloaded.
"""
from __future__ import annotations

import argparse
import os
import pathlib
import shutil
import subprocess
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "examples"))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph import io, synthetic  # noqa: E402
from seqmorph.io.atomic import OUTPUT_MARK  # noqa: E402
from render import (blender_available, render_animation, render_contact_sheet,  # noqa: E402
                    view_rotation)

COLUMNS = 8
RAMP = "0:0,0.15:0,0.85:1,1:1"  # as examples/blender_synthetic_scene.py --ramp keyframes it
PREVIEW_STEP = 2  # every other frame, played at 12 frames a second
VIEW = view_rotation(up=(0, 1, 0), front=(1, 0, 0), azimuth=-70, elevation=10)


def forget_unmarked_frames(folder: pathlib.Path) -> None:
    """Remove an earlier demo's frames/ written before seqmorph marked its
    outputs (seqmorph.io.atomic.OUTPUT_MARK): seqmorph would rightly refuse
    to replace a folder it cannot tell is its own."""
    if folder.is_dir() and not (folder / OUTPUT_MARK).exists() and all(
            p.name.startswith("frame-") and p.suffix == ".obj" for p in folder.iterdir()):
        shutil.rmtree(folder)


def at(sequence, fraction: float):
    """The frame of `sequence` at a time fraction in [0, 1]."""
    return sequence[round(fraction * (len(sequence) - 1))]


def render_pictures(out: pathlib.Path, tabby, hound, walk, gallop, result) -> list:
    """contact-sheet.png and preview.png of the source, target and morph."""
    def shown(count):
        return np.linspace(0, count - 1, COLUMNS).round().astype(int)
    rows = [("tabby walks", [(walk[k], tabby.faces) for k in shown(len(walk))]),
            ("hound gallops", [(gallop[k], hound.faces) for k in shown(len(gallop))]),
            ("morph", [(result.frames[k], result.faces) for k in shown(len(result.frames))])]
    sheet = out / "contact-sheet.png"
    render_contact_sheet(rows, sheet, rotation=VIEW, cell_pixels=260)
    colours = [(0.85, 0.55, 0.35), (0.40, 0.60, 0.85), (0.55, 0.78, 0.45)]
    count = len(result.frames)
    sheets = []
    for t in range(0, count, PREVIEW_STEP):
        fraction = t / max(count - 1, 1)
        cells = [(at(walk, fraction), tabby.faces, colours[0]),
                 (at(gallop, fraction), hound.faces, colours[1]),
                 (result.frames[t], result.faces, colours[2])]
        sheets.append([("", cells)])
    preview = out / "preview.png"
    render_animation(sheets, preview, fps=24 / PREVIEW_STEP, rotation=VIEW,
                     column_labels=["tabby (source)", "hound (target)", "morph (IV)"])
    return [sheet, preview]


def save_scene(out: pathlib.Path) -> pathlib.Path:
    """morph.blend: the add-on morphs the two characters again inside
    Blender, as pressing Morph would (examples/blender_synthetic_scene.py)."""
    blend = out / "morph.blend"
    script = REPO / "examples" / "blender_synthetic_scene.py"
    made = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1",
                           "--python", str(script), "--", str(blend), "--morph", "IV", "--ramp"],
                          capture_output=True, text=True, timeout=900)
    if made.returncode != 0:
        raise SystemExit(f"demo: Blender could not make {blend}:\n{made.stderr[-2000:]}")
    return blend


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo-out")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    walk, _ = synthetic.animate(tabby, "walk", 48)
    gallop, _ = synthetic.animate(hound, "gallop", 32)
    start = time.perf_counter()
    pair = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig,
                            hound.vertices, hound.faces, hound.rig, cache=out / "cache")
    prepared = time.perf_counter() - start
    start = time.perf_counter()
    result = seqmorph.morph(pair, walk, gallop, strategy="IV", shape_weight=RAMP,
                            motion_weight=RAMP)
    morphed = time.perf_counter() - start

    io.write_obj(out / "rest.obj", tabby.vertices, tabby.faces)
    io.write_pc2(out / "morph.pc2", result.frames)
    forget_unmarked_frames(out / "frames")
    io.write_sequence(out / "frames", result.frames, result.faces)

    print(f"tabby {len(tabby.vertices)} vertices walking 48 frames, hound "
          f"{len(hound.vertices)} vertices galloping 32 frames -> morph of {len(result.frames)} "
          "frames (Strategy IV, shape and motion weights ramping 0 -> 1)")
    print(f"  prepare (bindings, compatible mesh): {prepared * 1000:.0f} ms, morph: "
          f"{morphed * 1000:.0f} ms")
    for column, seconds in {**pair.timings, **result.timings}.items():
        print(f"    {column:<24} {seconds * 1000:8.1f} ms")
    print(f"wrote {out}/morph.pc2, rest.obj and frames/")

    if not blender_available():
        raise SystemExit("demo: Blender not found, so nothing was rendered: `make demo` "
                         "installs it (or apt-get install blender)")
    start = time.perf_counter()
    pictures = render_pictures(out, tabby, hound, walk, gallop, result)
    blend = save_scene(out)
    print(f"rendered and saved the scene in {time.perf_counter() - start:.0f} s (Blender)")
    with_addon = os.path.relpath(REPO / "examples" / "blender_with_addon.py")
    print(f"  look:  {pictures[0]}\n  play:  {pictures[1]}  (animated PNG: open it in a web "
          f"browser)\n  open:  blender {blend} --python {with_addon}  (scrub the timeline, "
          "or press Morph in the sidebar's Morph tab)")


if __name__ == "__main__":
    main()
