"""The speed goals of issues 20 and 17, each figure printed beside its goal (timing
is never pass/fail), quiet and with one core kept busy by another program,
and beside the baselines this machine can compute itself: mean value
coordinates in numpy, sparse solves in scipy (when installed), the OBJ
reader line by line.

    make bench        or        /usr/bin/python3 bench/bench_goals.py

Whole-process figures run the CLI cold in a new process, as a user would
(no binding or compatible mesh kept; the modules compiled to bytecode, as
an installed package has them).
"""
from __future__ import annotations

import os
import pathlib
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path[:0] = [str(REPO), str(REPO / "bench")]

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from bench_kernels import best_of, grid_laplacian, mvc_seconds, points_inside, uv_sphere_cage  # noqa: E402
from seqmorph import synthetic  # noqa: E402

DATA = REPO.parent / "shared" / "data"
RIGS = REPO / "examples" / "rigs"


def compile_bytecode() -> None:
    """Compile seqmorph's modules to bytecode beside them (__pycache__, not
    tracked), as an installed package has them (pip and Debian compile them
    on install): where PYTHONDONTWRITEBYTECODE is set, every run would
    otherwise compile them again (some 50 ms). Nothing else is kept between
    runs."""
    subprocess.run([sys.executable, "-m", "compileall", "-q", str(REPO / "seqmorph")],
                   check=True, capture_output=True)


def cold(arguments: list[str]) -> float:
    """Seconds of a new `python3 -m seqmorph` process, start to end."""
    start = time.perf_counter()
    subprocess.run([sys.executable, "-m", "seqmorph", *arguments], cwd=REPO, check=True,
                   capture_output=True)
    return time.perf_counter() - start


def with_a_busy_core(function):
    """function() while another program keeps one core busy."""
    spinner = subprocess.Popen(["sh", "-c", "while :; do :; done"])
    try:
        time.sleep(0.3)
        return function()
    finally:
        spinner.kill()
        spinner.wait()


def numpy_mvc(cage, faces, points, chunk: int = 250) -> np.ndarray:
    """Mean value coordinates (Ju et al. 2005) in numpy, vectorised over
    faces and points (no degenerate cases): the baseline for the C kernel."""
    weights = np.zeros((len(points), len(cage)))
    for start in range(0, len(points), chunk):
        p = points[start:start + chunk]
        u = cage[None] - p[:, None]
        d = np.linalg.norm(u, axis=2)
        u /= d[..., None]
        corner = u[:, faces]                                      # (P, F, 3, 3)
        opposite = np.roll(corner, -1, axis=2) - np.roll(corner, -2, axis=2)
        theta = 2 * np.arcsin(np.clip(np.linalg.norm(opposite, axis=3) / 2, 0, 1))
        h = theta.sum(axis=2, keepdims=True) / 2
        sines = np.sin(theta)
        c = (2 * np.sin(h) * np.sin(h - theta) /
             (np.roll(sines, -1, axis=2) * np.roll(sines, -2, axis=2)) - 1)
        sign = np.sign(np.linalg.det(corner))[..., None]
        s = sign * np.sqrt(np.clip(1 - c * c, 0, None))
        w = ((theta - np.roll(c, -1, axis=2) * np.roll(theta, -2, axis=2) -
              np.roll(c, -2, axis=2) * np.roll(theta, -1, axis=2)) /
             (d[:, faces] * np.roll(sines, -1, axis=2) * np.roll(s, -2, axis=2)))
        rows = np.repeat(np.arange(len(p)), faces.size)
        block = np.zeros((len(p), len(cage)))
        np.add.at(block, (rows, np.tile(faces.ravel(), len(p))), w.reshape(-1))
        weights[start:start + chunk] = block / block.sum(axis=1, keepdims=True)
    return weights


def refinement_per_frame() -> float:
    """Seconds per frame of refining (seqmorph.correspondence.refinement,
    seated on the posed skeleton) a synthetic walker's stride on the
    samba dancer, a 10k-vertex target, after the one-time preparation."""
    from seqmorph.correspondence.refinement import (face_correspondence, prepare_refinement,
                                                    refined_frames)
    from seqmorph.correspondence.xparam import cross_parameterize
    from seqmorph.motion.placement import placement
    from seqmorph.transfer import cage_transfer
    dancer = seqmorph.io.read_sequence(DATA / "samba" / "samba-0000.obj")
    target = seqmorph.bind(dancer.frames[0], dancer.faces, seqmorph.load_rig(
        RIGS / "samba-0000.json", dancer.frames.shape[1]))
    walker = synthetic.make_character("walker")
    source = seqmorph.bind(walker.vertices, walker.faces, walker.rig)
    frames, _ = synthetic.animate(walker, "stride", 48)
    performed, pose = cage_transfer(source, target, frames)
    faces = face_correspondence(source, target, cross_parameterize(source, target).vertices)
    refinement = prepare_refinement(source, target, faces, placement=placement(source, target))
    return best_of(lambda: refined_frames(refinement, frames, performed, pose)) / len(frames)


def line(name: str, seconds: float, goal: str, note: str = "") -> None:
    print(f"{name:<58} {seconds:8.3f} s   goal {goal:<12} {note}")


def main() -> None:
    print(f"issues 20 and 17's goals on {os.cpu_count()} cores (s: seconds; busy: one core kept busy)\n")
    real = (DATA / "cat-poses").is_dir() and (DATA / "lion-reference").is_dir()
    with tempfile.TemporaryDirectory(prefix="seqmorph-goals-") as tmp:
        if real:
            pair = ["--source-rest", str(DATA / "cat-poses/cat-reference.obj"),
                    "--source-rig", str(RIGS / "cat-reference.json"),
                    "--target-rest", str(DATA / "lion-reference/lion-reference.obj"),
                    "--target-rig", str(RIGS / "lion-reference.json")]
            commands = {
                "xparam cat -> lion, cold, whole process": (
                    ["xparam", *pair, "--out", f"{tmp}/c.obj"], "<= 0.5 s"),
                "Strategy I cat -> lion, 9 poses, cold, whole process": (
                    ["transfer", *pair, "--source-frames", str(DATA / "cat-poses/cat-0*.obj"),
                     "--out", f"{tmp}/t.pc2"], "<= 0.6 s"),
                "the same refined (issue 17)": (
                    ["transfer", *pair, "--source-frames", str(DATA / "cat-poses/cat-0*.obj"),
                     "--refine", "--out", f"{tmp}/r.pc2"], "<= 1.5 s")}
            compile_bytecode()
            for name, (arguments, goal) in commands.items():
                quiet = min(cold(arguments) for _ in range(2))
                busy = with_a_busy_core(lambda: min(cold(arguments) for _ in range(2)))
                line(name, quiet, goal, f"busy {busy:.3f} s = {busy / quiet:.2f}x (goal <= 1.3x)")
        else:
            print("(../shared/data absent: the cat -> lion figures are left out)")

    one = float(subprocess.run([sys.executable, str(REPO / "bench" / "bench_kernels.py"),
                                "--mvc-only"], env=dict(os.environ, SEQMORPH_THREADS="1"),
                               check=True, capture_output=True, text=True).stdout.split()[-1])
    cage, faces = uv_sphere_cage()
    sample = points_inside(2_000)
    numpy_seconds = best_of(lambda: numpy_mvc(cage, faces, sample), repeats=1) * 21
    assert np.allclose(numpy_mvc(cage, faces, sample[:50]),
                       seqmorph.mvc_weights(cage, faces, sample[:50]), atol=1e-8)
    line("MVC 42,000 points x 484 faces, 1 thread", one, "<= 0.5 s",
         f"numpy {numpy_seconds:.1f} s (from 2,000 points): {numpy_seconds / one:.0f}x")
    line("MVC same, 2 threads", mvc_seconds(), "", "")

    if (DATA / "horse-gallop").is_dir():
        frame = DATA / "horse-gallop" / "horse-gallop-01.obj"
        with tempfile.TemporaryDirectory(prefix="seqmorph-obj-") as tmp:
            slow = pathlib.Path(tmp) / "slow.obj"  # a vertex after the faces: line by line
            slow.write_text(frame.read_text() + "v 0 0 0\n")
            fast_s = best_of(lambda: seqmorph.io.read_obj(frame), repeats=5)
            slow_s = best_of(lambda: seqmorph.io.read_obj(slow), repeats=5)
        line("OBJ read, a horse frame (8,431 vertices)", fast_s, ">= 5x faster",
             f"the line-by-line fallback {slow_s:.3f} s: {slow_s / fast_s:.1f}x (the reader "
             "before issue 20: 0.05 s)")

    if (DATA / "samba").is_dir():
        per_frame = refinement_per_frame()
        line("refinement per frame, 9,971-vertex target (walker -> samba)", per_frame,
             "<= 0.005 s", f"issue 17: {per_frame * 1000:.2f} ms after the one-time factorization")

    spd = grid_laplacian(200)
    rhs = np.random.default_rng(3).normal(size=(spd[3][0], 3))
    ours = best_of(lambda: seqmorph.CholeskyFactor.spd(spd).solve(rhs))
    try:
        import scipy.sparse
        import scipy.sparse.linalg
        matrix = scipy.sparse.csc_matrix((spd[2], (spd[0], spd[1])), shape=spd[3])
        theirs = best_of(lambda: scipy.sparse.linalg.splu(matrix).solve(rhs))
        note = f"scipy splu {theirs:.3f} s: {theirs / ours:.1f}x"
    except ImportError:
        note = "scipy absent"
    line("CHOLMOD factor + solve, 40,000-unknown Laplacian", ours, "", note)

    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    walk, _ = synthetic.animate(tabby, "walk", 48)
    gallop, _ = synthetic.animate(hound, "gallop", 32)
    start = time.perf_counter()
    made = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices, hound.faces,
                            hound.rig)
    seqmorph.morph(made, walk, gallop, strategy="IV", shape_weight="0:0,0.15:0,0.85:1,1:1",
                   motion_weight="0:0,0.15:0,0.85:1,1:1")
    line("Strategy IV demo (make demo's morph), compute", time.perf_counter() - start, "<= 1 s")


if __name__ == "__main__":
    main()
