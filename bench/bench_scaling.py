"""How the compatible mesh and the binding scale with the source's vertex
count (issue 20: xparam of the 135k-vertex horse onto the lion <= 10 s,
time per vertex at 539k within 1.5x of that at 135k). Printed; timing is
never pass/fail.

    make bench        or        /usr/bin/python3 bench/bench_scaling.py [--largest]

The horse-gallop rest mesh is split 1-to-4 (each triangle at its edges'
midpoints, the shape unchanged) once and twice (34k and 135k vertices;
--largest adds 539k, some ten minutes and 6 GB) and each is bound with the
horse's rig and cross-parameterized onto the lion, once, cold, as a user's
first run would be. Needs ../shared/data.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph.correspondence.xparam import cross_parameterize, surface_quality  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"


def split_in_four(vertices: np.ndarray, faces: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Each triangle split into four at its edges' midpoints (new vertices
    after the old ones, so the rig's marker indices still hold)."""
    n = len(vertices)
    edge = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    keys, which = np.unique(edge[:, 0].astype(np.int64) * n + edge[:, 1], return_inverse=True)
    middle = n + which.reshape(3, -1).T                      # (m, 3): edges 01, 12, 20
    new_vertices = np.vstack([vertices, 0.5 * (vertices[keys // n] + vertices[keys % n])])
    a, b, c = faces.T
    ab, bc, ca = middle.T
    new_faces = np.concatenate([np.column_stack([a, ab, ca]), np.column_stack([ab, b, bc]),
                                np.column_stack([ca, bc, c]), np.column_stack([ab, bc, ca])])
    return new_vertices, new_faces.astype(np.int32)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--largest", action="store_true", help="add the 539k-vertex level")
    args = parser.parse_args()
    if not DATA.is_dir():
        print("bench_scaling: ../shared/data is absent; nothing measured")
        return
    horse, horse_faces = seqmorph.io.read_obj(DATA / "horse-gallop" / "horse-gallop-01.obj")
    lion = seqmorph.io.read_obj(DATA / "lion-reference" / "lion-reference.obj")
    lion_rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "lion-reference.json")
    print(f"{'source':>8} {'bind s':>7} {'xparam s':>9} {'fitting':>8} {'unfold':>7} "
          f"{'snap':>6} {'us/vertex':>9} {'x last':>6} {'flipped':>8}")
    previous = None
    for level in range(4 if args.largest else 3):
        rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "horse-gallop-01.json",
                                vertex_count=len(horse))
        start = time.perf_counter()
        source, target = seqmorph.bind_pair((horse, horse_faces, rig), (*lion, lion_rig))
        bound = time.perf_counter() - start
        start = time.perf_counter()
        compatible = cross_parameterize(source, target)
        seconds = time.perf_counter() - start
        per_vertex = 1e6 * seconds / len(horse)
        stages = compatible.timings
        flipped = surface_quality(compatible, source, target)["flipped triangles"]
        ratio = f"{per_vertex / previous:6.2f}" if previous else f"{'':>6}"
        print(f"{len(horse):>8} {bound:>7.2f} {seconds:>9.2f} {stages['template fitting']:>8.2f} "
              f"{stages['unfolding']:>7.2f} {stages['snapping']:>6.2f} {per_vertex:>9.1f} "
              f"{ratio} {flipped:>8.2%}", flush=True)
        previous = per_vertex
        horse, horse_faces = split_in_four(horse, horse_faces)
    print("x last: time per vertex over the level before's (goal at 539k: <= 1.5); goal at "
          "135k: xparam <= 10 s")


if __name__ == "__main__":
    main()
