"""Kernels run without the GIL: another Python thread changing the arrays
passed in meanwhile must not crash the interpreter (issue 19 item 3), and a
shared triangle tree answers each query of one pose; the thread count is a
knob (SEQMORPH_THREADS, seqmorph.set_threads) and threads wait passively."""
import os
import pathlib
import subprocess
import sys
import threading

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

MUTATE_WHILE_RUNNING = """
import sys, threading
import numpy as np
sys.path.insert(0, {repo!r})
sys.path.insert(0, {tests!r})
import seqmorph
from seqmorph.geometry.kernels import ray_hits
from conftest import icosphere
vertices, faces = icosphere(3)
faces = faces.astype(np.int32)
points = np.random.default_rng(0).normal(size=(20000, 3)) * 0.5
stop = threading.Event()
good = faces.copy()
bad = np.random.default_rng(1).integers(-10**9, 10**9, size=faces.shape).astype(np.int32)
def vandal():  # valid faces when a kernel checks them, others while it runs
    while not stop.is_set():
        faces[:] = bad
        faces[:] = good
threading.Thread(target=vandal, daemon=True).start()
outcomes = set()
for _ in range(30):
    for kernel in (lambda: seqmorph.winding_numbers(vertices, faces, points),
                   lambda: seqmorph.mvc_weights(vertices, faces, points[:2000]),
                   lambda: ray_hits(vertices, faces, points, points)):
        try:
            kernel()
            outcomes.add("ran")
        except ValueError as exc:
            outcomes.add("refused")
stop.set()
print(sorted(outcomes))
"""


def test_a_thread_changing_faces_while_a_kernel_runs_does_not_crash_it():
    script = MUTATE_WHILE_RUNNING.format(repo=str(REPO), tests=str(REPO / "tests"))
    run = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]  # SIGSEGV was -11
    assert run.stdout.strip().startswith("[")  # every call ran or refused the faces by name


def test_a_shared_tree_answers_of_one_pose_while_another_thread_moves_it(rng):
    from seqmorph.geometry.kernels import TriangleTree
    from conftest import icosphere
    vertices, faces = icosphere(3)
    poses = [vertices, vertices * 2.0]
    tree = TriangleTree(vertices, faces)
    queries = rng.normal(size=(5000, 3)) * 3
    expected = [TriangleTree(p, faces).closest_points(queries).distance for p in poses]
    stop = threading.Event()

    def mover():
        k = 0
        while not stop.is_set():
            k += 1
            tree.move(poses[k % 2])

    thread = threading.Thread(target=mover)
    thread.start()
    try:
        for _ in range(40):
            got = tree.closest_points(queries).distance
            assert any(np.allclose(got, e, atol=1e-12) for e in expected)
    finally:
        stop.set()
        thread.join()


def test_the_thread_count_is_a_knob(rng):
    import seqmorph
    from conftest import icosphere
    vertices, faces = icosphere(2)
    points = rng.normal(size=(500, 3)) * 0.5
    before = seqmorph.set_threads(1)
    try:
        one = seqmorph.mvc_weights(vertices, faces, points)
        assert seqmorph.set_threads(2) == 1
        np.testing.assert_allclose(seqmorph.mvc_weights(vertices, faces, points), one, atol=1e-12)
        for bad in (0, -3):
            with pytest.raises(ValueError, match="threads: must be 1"):
                seqmorph.set_threads(bad)
    finally:
        seqmorph.set_threads(before)
    run = subprocess.run([sys.executable, "-c", f"import sys; sys.path.insert(0, {str(REPO)!r}); "
                          "import os, seqmorph; print(seqmorph.set_threads(2), "
                          "os.environ['OMP_WAIT_POLICY'])"],
                         capture_output=True, text=True,
                         env={**{k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"},
                              "SEQMORPH_THREADS": "1"})
    assert run.stdout.split() == ["1", "PASSIVE"], run.stderr


BLAS_POOL = ("import sys; sys.path.insert(0, {repo!r}); import numpy; import seqmorph; "
             "from seqmorph import _core; print(_core.set_blas_threads(1))")


@pytest.mark.parametrize("user_setting, pool", [(None, "1"), ("2", "2")])
def test_openblas_runs_one_thread_unless_the_user_says_otherwise(user_setting, pool):
    """numpy loaded first (as in Blender): seqmorph sets its OpenBLAS pool to
    one thread, unless OPENBLAS_NUM_THREADS was set."""
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if user_setting is not None:
        env["OPENBLAS_NUM_THREADS"] = user_setting
    run = subprocess.run([sys.executable, "-c", BLAS_POOL.format(repo=str(REPO))],
                         capture_output=True, text=True, env=env)
    assert run.returncode == 0, run.stderr
    if run.stdout.strip() == "-1":
        pytest.skip("the BLAS is not OpenBLAS")
    assert run.stdout.strip() == pool
