"""Figures for deformation transfer, Strategy I (printed; timing is never
pass/fail).

    make bench        or        /usr/bin/python3 bench/bench_transfer.py

Preprocessing is binding both meshes (joints, cage, MVC weights); the
transfer itself is cage extraction of the source sequence, skeleton and
cage recovery, and the target mesh for every frame. Cases: the synthetic
pair (always); with ../shared/data the paper's cat -> lion (9 poses),
horse-gallop -> lion (48 frames), cat -> horse (a 8431-vertex target, 9 poses)
and horse -> horse (the same target, 48 frames).
The paper's Table 3 reports 28 ms per frame and 5 s in all for 24 frames;
a C implementation of Sumner-Popovic deformation transfer takes about 14 s
for horse -> camel with 10 poses.
"""
from __future__ import annotations

import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
RIGS = REPO / "examples" / "rigs"
REAL = {"cat": ("cat-poses/cat-reference.obj", "cat-reference.json", "cat-poses/cat-0*.obj"),
        "lion": ("lion-reference/lion-reference.obj", "lion-reference.json", None),
        "horse": ("horse-gallop/horse-gallop-01.obj", "horse-gallop-01.json", "horse-gallop")}


def _real(name: str):
    mesh, rig, frames = REAL[name]
    vertices, faces = seqmorph.io.read_obj(DATA / mesh)
    sequence = seqmorph.io.read_sequence(str(DATA / frames)).frames if frames else None
    return vertices, faces, seqmorph.load_rig(RIGS / rig, len(vertices)), sequence


def cases():
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    frames, _ = synthetic.animate(tabby, "gallop", 48)
    yield ("tabby -> hound", (tabby.vertices, tabby.faces, tabby.rig),
           (hound.vertices, hound.faces, hound.rig), frames)
    if DATA.is_dir():
        meshes = {name: _real(name) for name in REAL}
        for source, target in (("cat", "lion"), ("horse", "lion"), ("cat", "horse"),
                               ("horse", "horse")):
            yield (f"{source} -> {target}", meshes[source][:3], meshes[target][:3],
                   meshes[source][3])


def main() -> None:
    print(f"{'case':<16} {'frames':>6} {'target verts':>12} {'bind both ms':>12} "
          f"{'transfer ms':>11} {'per frame ms':>12} {'in all ms':>9}")
    for label, source_mesh, target_mesh, frames in cases():
        best = None
        for _ in range(3):
            start = time.perf_counter()
            source, target = seqmorph.bind(*source_mesh), seqmorph.bind(*target_mesh)
            bound = time.perf_counter()
            seqmorph.transfer(source, target, frames)
            done = time.perf_counter()
            times = (bound - start, done - bound)
            if best is None or sum(times) < sum(best):
                best = times
        print(f"{label:<16} {len(frames):>6} {len(target_mesh[0]):>12} {best[0] * 1000:>12.0f} "
              f"{best[1] * 1000:>11.1f} {best[1] * 1000 / len(frames):>12.2f} "
              f"{sum(best) * 1000:>9.0f}")


if __name__ == "__main__":
    main()
