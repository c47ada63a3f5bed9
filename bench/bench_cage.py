"""Figures for the skeleton-driven cage representation (printed; timing is
never pass/fail).

    make bench        or        /usr/bin/python3 bench/bench_cage.py

Per stage: joints from markers, cage construction, MVC binding, cage
sequence extraction for 48 frames and the weights fitted to them, on the synthetic characters (always) and
on horse-gallop (rest = frame 01, 48 frames) and samba (rest = frame 0000,
60 frames) when ../shared/data is present. The paper's Table 4 reports 0.9-5.7 s
for its "Scage extraction"."""
from __future__ import annotations

import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
REAL = [("horse-gallop", "horse-gallop", "horse-gallop-01.json"),
        ("samba", "samba", "samba-0000.json")]


def cases():
    for name in synthetic.CHARACTERS:
        c = synthetic.make_character(name)
        # the gallop for quadrupeds, the first gait of their kind for the others
        gait = "gallop" if c.kind == "quadruped" else next(
            g for g, spec in synthetic.GAITS.items() if spec["kind"] == c.kind)
        frames, _ = synthetic.animate(c, gait, 48)
        yield f"synthetic {name}", c.vertices, c.faces, c.rig, frames
    for label, folder, rig_file in REAL:
        if (DATA / folder).is_dir():
            sequence = seqmorph.io.read_sequence(DATA / folder)
            rig = seqmorph.load_rig(REPO / "examples" / "rigs" / rig_file,
                                    vertex_count=sequence.frames.shape[1])
            yield label, sequence.frames[0], sequence.faces, rig, sequence.frames


def main() -> None:
    print(f"{'mesh':<18} {'verts':>6} {'cage':>5} {'frames':>6} {'joints ms':>9} {'cage ms':>8} "
          f"{'MVC ms':>7} {'extract ms':>10} {'fit ms':>6} {'total ms':>9} {'mean err':>9} "
          f"{'p99 err':>8} {'max err':>8} {'fitted mean':>11} {'max':>8}")
    for label, rest, faces, rig, frames in cases():
        best = None
        for _ in range(3):
            binding = seqmorph.bind(rest, faces, rig)
            start = time.perf_counter()
            cages = seqmorph.extract_cages(binding, frames)
            extraction = time.perf_counter() - start
            start = time.perf_counter()
            fitted = seqmorph.fit_to_frames(binding, frames, cages=cages)
            fitting = time.perf_counter() - start
            times = [binding.timings["skeleton"], binding.timings["cage"], binding.timings["mvc"],
                     extraction, fitting]
            if best is None or sum(times) < sum(best):
                best = times
        diagonal = np.linalg.norm(np.ptp(rest, axis=0))
        error, fitted_error = (np.linalg.norm(b.reconstruct(cages) - frames, axis=2) / diagonal
                               for b in (binding, fitted))
        print(f"{label:<18} {len(rest):>6} {len(binding.cage.vertices):>5} {len(frames):>6} "
              + " ".join(f"{t * 1000:>{w}.0f}" for t, w in zip(best, (9, 8, 7, 10, 6)))
              + f" {sum(best) * 1000:>9.0f} {error.mean():>9.5f} "
              f"{np.quantile(error.max(axis=0), 0.99):>8.5f} {error.max():>8.5f} "
              f"{fitted_error.mean():>11.5f} {fitted_error.max():>8.5f}")
    print("errors: reconstructed versus input frames, fraction of the bounding-box diagonal;"
          " p99: the 99th percentile over vertices of each vertex's worst frame; fitted: with"
          " the weights fitted to the frames (seqmorph.fit_to_frames), as a morph plays them")


if __name__ == "__main__":
    main()
