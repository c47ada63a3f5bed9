"""Strategy III on the project's synthetic pair: the tabby's geometry
performing its own walk, the hound's gallop, their blend at 0.5 and a
transition from the walk into the gallop, as a contact sheet.

    python3 examples/blend_synthetic.py [--out docs/blend-synthetic.png]

Also prints how much the feet slide while on the ground in each row (the
blend should slide no more than its inputs).
"""
from __future__ import annotations

import argparse
import pathlib
import sys

REPO = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "examples"))

import numpy as np  # noqa: E402

import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402
from render import render_contact_sheet, view_rotation  # noqa: E402

COLUMNS = 8
FEET = ("front_foot_l", "front_foot_r", "hind_foot_l", "hind_foot_r")


def foot_sliding(binding: seqmorph.Binding, frames: np.ndarray) -> float:
    """Mean horizontal foot speed (per frame, over the skeleton size) while a
    foot is within 2 % of the skeleton size of its lowest height."""
    rig = binding.rig
    markers = binding.skeleton.markers(frames)[:, [rig.index(n) for n in FEET]]  # (F, 4, 3)
    up = rig.up / np.linalg.norm(rig.up)
    height = markers @ up
    flat = markers - height[..., None] * up
    size = seqmorph.skeleton.joints.skeleton_size(binding.skeleton.rest, rig)
    planted = (height - height.min(axis=0)) < 0.02 * size
    speed = np.linalg.norm(np.diff(flat, axis=0), axis=-1) / size
    both = planted[1:] & planted[:-1]
    return float(speed[both].mean()) if both.any() else 0.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "docs" / "blend-synthetic.png"))
    args = parser.parse_args()
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    first = seqmorph.bind(tabby.vertices, tabby.faces, tabby.rig)
    second = seqmorph.bind(hound.vertices, hound.faces, hound.rig)
    walk, _ = synthetic.animate(tabby, "walk", 48)
    gallop, _ = synthetic.animate(hound, "gallop", 24)
    rows = []
    for label, weight in [("walk (tabby)", 0.0), ("gallop (hound)", 1.0), ("blend 0.5", 0.5),
                          ("transition", "0:0,0.35:0,0.65:1,1:1")]:
        frames = seqmorph.blend(first, walk, second, gallop, weight, geometry="source")
        print(f"{label:<16} {len(frames):>3} frames, feet sliding "
              f"{foot_sliding(first, frames):.4f} of the skeleton size per frame")
        shown = np.linspace(0, len(frames) - 1, COLUMNS).round().astype(int)
        rows.append((label, [(frames[k], tabby.faces) for k in shown]))
    rotation = view_rotation(up=(0, 1, 0), front=(1, 0, 0), azimuth=-70, elevation=10)
    render_contact_sheet(rows, args.out, rotation=rotation, cell_pixels=260)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
