"""Figures for time warping and motion blending (printed; timing is never
pass/fail).

    make bench        or        /usr/bin/python3 bench/bench_blend.py

Time warping of two 200-frame, 30-joint skeleton sequences (the C dynamic
time warping with its frame-distance matrix, plus the normalisation of
both sequences), and Strategy III on the synthetic pair: the blend of the
tabby's walk (48 frames) and the hound's gallop (24 frames) performed by
the tabby. The paper's Table 4 reports 30-55 ms for its motion blending.
"""
from __future__ import annotations

import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402
from seqmorph.motion.blend import blend_motions  # noqa: E402
from seqmorph.motion.motion import motion_of, perform  # noqa: E402
from seqmorph.skeleton.rig import rig_from_dict  # noqa: E402


def best_of(runs: int, work) -> float:
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        work()
        times.append(time.perf_counter() - start)
    return min(times)


def thirty_joint_chain_rig():
    joints = [{"name": "root", "parent": None, "marker": 0},
              {"name": "left", "parent": "root", "marker": 0},
              {"name": "right", "parent": "root", "marker": 0}]
    joints += [{"name": f"j{k}", "parent": "root" if k == 0 else f"j{k - 1}", "marker": 0}
               for k in range(27)]
    return rig_from_dict({"format": "seqmorph-rig", "version": 1, "joints": joints})


def main() -> None:
    rng = np.random.default_rng(1)
    rig = thirty_joint_chain_rig()
    a = np.cumsum(rng.normal(scale=0.01, size=(200, len(rig), 3)), axis=0) + rng.normal(
        size=(1, len(rig), 3))
    b = a[np.sort(rng.choice(200, 200))] * 1.3
    seconds = best_of(20, lambda: seqmorph.timewarp(a, b, rig))
    print(f"time warp, 200 x 200 frames, {len(rig)} joints: {seconds * 1000:.2f} ms")

    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    first = seqmorph.bind(tabby.vertices, tabby.faces, tabby.rig)
    second = seqmorph.bind(hound.vertices, hound.faces, hound.rig)
    walk, _ = synthetic.animate(tabby, "walk", 48)
    gallop, _ = synthetic.animate(hound, "gallop", 24)
    motions = {}
    read = best_of(3, lambda: motions.update(a=motion_of(first, walk), b=motion_of(second, gallop)))
    pairs = []
    warp = best_of(3, lambda: pairs.append(seqmorph.timewarp(
        first.skeleton.positions(walk), second.skeleton.positions(gallop), tabby.rig)))
    blended = []
    mixing = best_of(3, lambda: blended.append(blend_motions(motions["a"], motions["b"],
                                                             pairs[-1], 0.5)))
    play = best_of(3, lambda: perform(first, blended[-1]))
    print(f"Strategy III, tabby walk 48 + hound gallop 24 -> {len(blended[-1])} frames of "
          f"{len(tabby.vertices)} vertices: motions {read * 1000:.1f} ms, time warp "
          f"{warp * 1000:.1f} ms, blending {mixing * 1000:.1f} ms, mesh {play * 1000:.1f} ms, "
          f"in all {(read + warp + mixing + play) * 1000:.1f} ms (bindings not counted)")


if __name__ == "__main__":
    main()
