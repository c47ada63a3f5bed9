"""Figures for morphing, beside the paper's Table 4 (printed; timing is never
pass/fail).

    make bench        or        /usr/bin/python3 bench/bench_morph.py

Each case is prepared (both bindings and, for strategies II and IV, the
compatible mesh, without a cache) and morphed once; the time per stage is
printed in the columns of the paper's Table 4 (milliseconds). Cases: the
synthetic pair with Strategy IV (always); with ../shared/data cat -> lion
with Strategy I (9 poses) and horse-gallop -> lion with Strategy II (48
frames). The paper's Table 4 (Strategy IV, Cat & Lion, 24/24 frames)
lists, in ms: cages 765/476, MVC 1932/1714/1932 (source, target, G_c),
cross-parameterization 799, cage extraction 900/797, motion blending 30,
then 900/971, 117, 11 and a pipeline total of 333.
"""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402
from seqmorph.morph import TABLE4_COLUMNS  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
RIGS = REPO / "examples" / "rigs"


def _real(folder: str, mesh: str, rig: str):
    vertices, faces = seqmorph.io.read_obj(DATA / folder / mesh)
    return vertices, faces, seqmorph.load_rig(RIGS / rig, len(vertices))


def cases():
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    walk, _ = synthetic.animate(tabby, "walk", 48)
    gallop, _ = synthetic.animate(hound, "gallop", 24)
    yield ("tabby -> hound IV", (tabby.vertices, tabby.faces, tabby.rig),
           (hound.vertices, hound.faces, hound.rig), walk, gallop, "IV")
    if DATA.is_dir():
        lion = _real("lion-reference", "lion-reference.obj", "lion-reference.json")
        poses = seqmorph.io.read_sequence(str(DATA / "cat-poses" / "cat-0*.obj")).frames
        yield ("cat -> lion I", _real("cat-poses", "cat-reference.obj", "cat-reference.json"),
               lion, poses, None, "I")
        horse = seqmorph.io.read_sequence(DATA / "horse-gallop")
        yield ("horse -> lion II", (horse.frames[0], horse.faces,
                                    seqmorph.load_rig(RIGS / "horse-gallop-01.json",
                                                      horse.frames.shape[1])),
               lion, horse.frames, None, "II")


def main() -> None:
    short = ["cages", "MVC", "x-param", "extract", "blend", "transfer", "shape i."]
    print(f"{'case':<18} {'frames':>6} " + " ".join(f"{s:>9}" for s in short) + f" {'in all':>9}")
    for label, source, target, source_frames, target_frames, strategy in cases():
        pair = seqmorph.prepare(*source, *target, shapes=strategy in ("II", "IV"))
        result = seqmorph.morph(pair, source_frames, target_frames, strategy=strategy,
                                shape_weight="0:0,1:1", motion_weight=0.5)
        timings = {**pair.timings, **result.timings}
        print(f"{label:<18} {len(result.frames):>6} " +
              " ".join(f"{timings[c] * 1000:>9.1f}" if c in timings else f"{'-':>9}"
                       for c in TABLE4_COLUMNS) + f" {sum(timings.values()) * 1000:>9.0f}")
    print("milliseconds per stage, in the columns of the paper's Table 4")


if __name__ == "__main__":
    main()
