"""Strategy II on the real meshes of ../shared/data: the galloping horse
turning into the lion along its own gallop (shape weight ramping 0 -> 1),
and the cat-to-lion shape morph at rest (the paper's Fig. 9), as contact
sheets.

    python3 examples/morph_real.py [--out docs]

Writes OUT/morph-horse-lion.png and OUT/shape-morph-cat-lion.png.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import tempfile

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "examples"))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from render import render_contact_sheet, view_rotation  # noqa: E402

DATA = REPO.parent / "shared" / "data"
RIGS = REPO / "examples" / "rigs"
# The quadrupeds of ../shared stand with y up and face +z; seen from their left.
VIEW = view_rotation(up=(0, 1, 0), front=(0, 0, 1), azimuth=70, elevation=12)


def mesh(folder: str, name: str, rig: str):
    vertices, faces = seqmorph.io.read_obj(DATA / folder / name)
    return vertices, faces, seqmorph.load_rig(RIGS / rig, len(vertices))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "docs"))
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not DATA.is_dir():
        raise SystemExit(f"{DATA} is absent: this example needs ../shared/data")
    lion = mesh("lion-reference", "lion-reference.obj", "lion-reference.json")
    cache = pathlib.Path(tempfile.gettempdir()) / "seqmorph-cache"  # not beside the pictures

    gallop = seqmorph.io.read_sequence(DATA / "horse-gallop")
    horse = (gallop.frames[0], gallop.faces,
             seqmorph.load_rig(RIGS / "horse-gallop-01.json", gallop.frames.shape[1]))
    pair = seqmorph.prepare(*horse, *lion, cache=cache)
    result = seqmorph.morph(pair, gallop.frames, strategy="II", shape_weight="0:0,1:1")
    shown = np.linspace(0, len(result.frames) - 1, 8).round().astype(int)
    size = np.linalg.norm(np.ptp(gallop.frames[0], axis=0))
    rows = [("horse", [(gallop.frames[k] / size, gallop.faces) for k in shown]),
            ("morph", [(result.frames[k] / size, result.faces) for k in shown])]
    render_contact_sheet(rows, out / "morph-horse-lion.png", rotation=VIEW,
                         column_labels=[f"{k + 1}" for k in shown], cell_pixels=300)
    print(f"wrote {out / 'morph-horse-lion.png'}")

    cat = mesh("cat-poses", "cat-reference.obj", "cat-reference.json")
    pair = seqmorph.prepare(*cat, *lion, cache=cache)
    weights = np.linspace(0, 1, 6)
    cells = [((1 - w) * pair.source.vertices + w * pair.compatible.vertices, cat[1])
             for w in weights]
    render_contact_sheet([("cat -> lion", cells + [(lion[0], lion[1])])],
                         out / "shape-morph-cat-lion.png", rotation=VIEW,
                         column_labels=[f"{w:.1f}" for w in weights] + ["lion"], cell_pixels=300)
    print(f"wrote {out / 'shape-morph-cat-lion.png'}")


if __name__ == "__main__":
    main()
