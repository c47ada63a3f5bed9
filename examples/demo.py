"""make demo: a cage-driven animation made end to end with seqmorph's kernels.

A caterpillar-like body (a dense closed mesh) is bound to a coarse closed
cage with mean value coordinates; the cage is animated with a travelling
wave; every frame of the mesh is rebuilt from its cage with one BLAS
product. Writes into OUT (default demo-out/):

    rest.obj            the rest mesh            cage.obj   the rest cage
    caterpillar.pc2     the animation, for Blender's Mesh Cache modifier
    frames/             the animation as OBJ frames
    contact-sheet.png   cage and mesh at several frames (when Blender is installed)

Everything is generated here; no data needs to be downloaded.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import time

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph import io  # noqa: E402
from seqmorph.shapes import tube_surface  # noqa: E402

sys.path.insert(0, str(REPO / "examples"))
from render import blender_available, render_contact_sheet  # noqa: E402

LENGTH = 4.0


def body_radius(x: np.ndarray) -> np.ndarray:
    """Segmented body: thick in the middle, ridged every 0.4 units."""
    envelope = 0.42 * np.sqrt(np.clip(np.sin(np.pi * x / LENGTH), 0, None))
    return envelope * (1.0 + 0.12 * np.cos(2 * np.pi * x / 0.4)) + 0.02


def travelling_wave(cage: np.ndarray, t: float) -> np.ndarray:
    """Bend the cage around a spine y = A sin(k x - w t), turning each ring
    with the spine's tangent so the body keeps its thickness."""
    x = cage[:, 0]
    k, amplitude = 2 * np.pi / 2.5, 0.35
    phase = k * x - 2 * np.pi * t
    slope = np.arctan(amplitude * k * np.cos(phase))
    offset_y = cage[:, 1]
    out = cage.copy()
    out[:, 0] = x - offset_y * np.sin(slope)
    out[:, 1] = amplitude * np.sin(phase) + offset_y * np.cos(slope)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="demo-out")
    parser.add_argument("--frames", type=int, default=48)
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    xs = np.linspace(0.02, LENGTH - 0.02, 160)
    rest, faces = tube_surface(xs, body_radius(xs), 64, cap=0.02)
    # An octagonal tube whose inscribed radius (0.6 cos 22.5 deg = 0.55)
    # clears the body's widest ring (0.49).
    cage_xs = np.linspace(0.0, LENGTH, 17)
    cage, cage_faces = tube_surface(cage_xs, np.full_like(cage_xs, 0.6), 8, cap=0.2)

    timings = {}
    start = time.perf_counter()
    weights = seqmorph.mvc_weights(cage, cage_faces, rest)
    timings["bind (MVC)"] = time.perf_counter() - start
    cages = np.stack([travelling_wave(cage, f / args.frames) for f in range(args.frames)])
    start = time.perf_counter()
    frames = seqmorph.cage_deform(weights, cages)
    timings[f"rebuild {args.frames} frames"] = time.perf_counter() - start

    # The cage at rest must give back the rest mesh (linear precision).
    diagonal = np.linalg.norm(rest.max(0) - rest.min(0))
    rest_error = np.abs(seqmorph.cage_deform(weights, cage) - rest).max() / diagonal

    io.write_obj(out / "rest.obj", rest, faces)
    io.write_obj(out / "cage.obj", cage, cage_faces)
    io.write_pc2(out / "caterpillar.pc2", frames)
    io.write_sequence(out / "frames", frames, faces)

    print(f"mesh {len(rest)} vertices / {len(faces)} faces, cage {len(cage)} vertices / "
          f"{len(cage_faces)} faces, {args.frames} frames")
    for name, seconds in timings.items():
        print(f"  {name:<22} {seconds * 1000:8.1f} ms")
    print(f"  rest mesh rebuilt from rest cage: max error {rest_error:.1e} of the diagonal")
    print(f"wrote {out}/rest.obj, cage.obj, caterpillar.pc2 and frames/")

    if blender_available():
        shown = [0, args.frames // 4, args.frames // 2, 3 * args.frames // 4]
        rows = [("cage", [(cages[f], cage_faces) for f in shown]),
                ("mesh", [(frames[f], faces) for f in shown])]
        render_contact_sheet(rows, out / "contact-sheet.png",
                             column_labels=[f"frame {f + 1}" for f in shown])
        print(f"rendered {out}/contact-sheet.png")
    else:
        print("Blender not found: no contact sheet rendered (apt-get install blender)")


if __name__ == "__main__":
    main()
