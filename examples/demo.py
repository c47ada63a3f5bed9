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
    contact-sheet.png  source, target and morph rows (when Blender is installed)

Everything is generated here; no data needs to be downloaded.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "examples"))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph import io, synthetic  # noqa: E402
from render import blender_available, render_contact_sheet, view_rotation  # noqa: E402

COLUMNS = 8
RAMP = "0:0,0.15:0,0.85:1,1:1"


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
    io.write_sequence(out / "frames", result.frames, result.faces)

    print(f"tabby {len(tabby.vertices)} vertices walking 48 frames, hound "
          f"{len(hound.vertices)} vertices galloping 32 frames -> morph of {len(result.frames)} "
          "frames (Strategy IV, shape and motion weights ramping 0 -> 1)")
    print(f"  prepare (bindings, compatible mesh): {prepared * 1000:.0f} ms, morph: "
          f"{morphed * 1000:.0f} ms")
    for column, seconds in {**pair.timings, **result.timings}.items():
        print(f"    {column:<24} {seconds * 1000:8.1f} ms")
    print(f"wrote {out}/morph.pc2, rest.obj and frames/")

    if blender_available():
        def shown(count):
            return np.linspace(0, count - 1, COLUMNS).round().astype(int)
        rows = [("tabby walks", [(walk[k], tabby.faces) for k in shown(len(walk))]),
                ("hound gallops", [(gallop[k], hound.faces) for k in shown(len(gallop))]),
                ("morph", [(result.frames[k], result.faces) for k in shown(len(result.frames))])]
        rotation = view_rotation(up=(0, 1, 0), front=(1, 0, 0), azimuth=-70, elevation=10)
        render_contact_sheet(rows, out / "contact-sheet.png", rotation=rotation, cell_pixels=260)
        print(f"rendered {out}/contact-sheet.png")
    else:
        print("Blender not found: no contact sheet rendered (apt-get install blender)")


if __name__ == "__main__":
    main()
