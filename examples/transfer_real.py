"""Strategy I on the real meshes of ../shared/data: the lion performing the
cat's poses (the paper's Fig. 10 case) and the horse's gallop, each as a
contact sheet (top row the source, bottom row the lion).

    python3 examples/transfer_real.py [--out docs]

Writes OUT/transfer-cat-lion.png and OUT/transfer-horse-lion.png, and the
transferred sequences as OUT/transfer-*.pc2 when --keep-pc2 is given.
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
from render import render_contact_sheet, view_rotation  # noqa: E402

DATA = REPO.parent / "shared" / "data"
RIGS = REPO / "examples" / "rigs"


def bind(folder: str, mesh: str, rig: str) -> seqmorph.Binding:
    vertices, faces = seqmorph.io.read_obj(DATA / folder / mesh)
    return seqmorph.bind(vertices, faces, seqmorph.load_rig(RIGS / rig, len(vertices)))


def _size(vertices: np.ndarray) -> float:
    return float(np.linalg.norm(np.ptp(vertices, axis=0)))


def sheet(path: pathlib.Path, source: seqmorph.Binding, frames: np.ndarray,
          target: seqmorph.Binding, result: np.ndarray, labels: list[str], names) -> None:
    # The quadrupeds of ../shared stand with y up and face +z; seen from their left,
    # each row scaled to the same size (the horse is three times the lion).
    rotation = view_rotation(up=(0, 1, 0), front=(0, 0, 1), azimuth=70, elevation=12)
    rows = [(names[0], [(f / _size(source.vertices), source.faces) for f in frames]),
            (names[1], [(r / _size(target.vertices), target.faces) for r in result])]
    render_contact_sheet(rows, path, column_labels=labels, rotation=rotation, cell_pixels=300)
    print(f"wrote {path}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "docs"))
    parser.add_argument("--keep-pc2", action="store_true")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not DATA.is_dir():
        raise SystemExit(f"{DATA} is absent: this example needs ../shared/data")

    lion = bind("lion-reference", "lion-reference.obj", "lion-reference.json")
    cat = bind("cat-poses", "cat-reference.obj", "cat-reference.json")
    poses = seqmorph.io.read_sequence(str(DATA / "cat-poses" / "cat-0*.obj"))
    horse_sequence = seqmorph.io.read_sequence(DATA / "horse-gallop")
    horse = seqmorph.bind(horse_sequence.frames[0], horse_sequence.faces,
                          seqmorph.load_rig(RIGS / "horse-gallop-01.json",
                                            horse_sequence.frames.shape[1]))

    for name, source, frames, shown in [
            ("cat-lion", cat, poses.frames, range(len(poses.frames))),
            ("horse-lion", horse, horse_sequence.frames, range(0, 24, 3))]:
        start = time.perf_counter()
        result = seqmorph.transfer(source, lion, frames)
        elapsed = time.perf_counter() - start
        print(f"{name}: {len(frames)} frames in {elapsed * 1000:.0f} ms")
        shown = list(shown)
        sheet(out / f"transfer-{name}.png", source, frames[shown], lion, result[shown],
              [str(i + 1) for i in shown], (name.split("-")[0], "lion"))
        if args.keep_pc2:
            seqmorph.io.write_pc2(out / f"transfer-{name}.pc2", result)


if __name__ == "__main__":
    main()
