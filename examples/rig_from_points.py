"""Make a rig of a standard skeleton from rough joint positions.

    python3 examples/rig_from_points.py REST.obj POINTS.json OUT.json

POINTS.json names the skeleton and gives, for every joint, a rough position
inside the mesh (for an end joint: the tip, on the surface), read off an
orthographic render of the rest mesh:

    {"skeleton": "quadruped", "up": [0, 1, 0], "front": [0, 0, 1],
     "joints": {"pelvis": [0, 0.25, -0.15], ...}}

Each joint's marker is then chosen the same way on every mesh, so that rigs
of different characters have markers in corresponding places: the plane
through the rough position across the bone (normal from the parent's rough
position to the child's) cuts the mesh, and of the loop passing nearest the
position the vertex farthest toward the front (limb joints: the front of the
knee) or toward the back's side (trunk, neck, head and tail: the top of the
back) is the marker. An end joint's marker is the vertex nearest its tip.
Look at the result with examples/rig_view.py.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import seqmorph  # noqa: E402
from seqmorph.skeleton.rig import rig_from_dict  # noqa: E402
from seqmorph.geometry.cross_section import nearest_section, plane_sections  # noqa: E402
from seqmorph.skeleton.standard import STANDARD_SKELETONS  # noqa: E402

LIMB_JOINTS = ("shoulder", "elbow", "wrist", "hip", "knee", "ankle")


def _unit(x: np.ndarray) -> np.ndarray:
    return x / np.linalg.norm(x)


def marker_direction(name: str, bone: np.ndarray, up: np.ndarray, front: np.ndarray):
    """Where on its cross-section a joint's marker sits (see the docstring)."""
    if name.startswith(LIMB_JOINTS):
        return front
    dorsal = up - (up @ bone) * bone
    return _unit(dorsal) if np.linalg.norm(dorsal) > 0.3 else -front


def choose_markers(vertices, faces, skeleton: dict, points: dict, up, front) -> dict[str, int]:
    missing = sorted(set(skeleton) - set(points))
    if missing:
        raise SystemExit(f"POINTS.json: no position for {', '.join(missing)}")
    children = {name: [c for c, (p, _) in skeleton.items() if p == name] for name in skeleton}
    markers = {}
    for name, (parent, _) in skeleton.items():
        here = np.asarray(points[name], float)
        if not children[name]:
            markers[name] = int(np.argmin(np.linalg.norm(vertices - here, axis=1)))
            continue
        start = np.asarray(points[parent], float) if parent else here
        bone = _unit(np.asarray(points[children[name][0]], float) - start)
        section = nearest_section(plane_sections(vertices, faces, here, bone), vertices, here)
        ends = np.unique(section.edges)
        toward = marker_direction(name, bone, up, front)
        markers[name] = int(ends[np.argmax(vertices[ends] @ toward)])
    return markers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rest")
    parser.add_argument("points")
    parser.add_argument("out")
    args = parser.parse_args()
    vertices, faces = seqmorph.io.read_obj(args.rest)
    spec = json.loads(pathlib.Path(args.points).read_text())
    skeleton = STANDARD_SKELETONS[spec["skeleton"]]
    up, front = _unit(np.asarray(spec["up"], float)), _unit(np.asarray(spec["front"], float))
    markers = choose_markers(vertices, faces, skeleton, spec["joints"], up, front)
    rig = {"format": "seqmorph-rig", "version": 1, "up": [float(x) for x in up],
           "joints": [{"name": name, "parent": parent, "marker": markers[name]}
                      for name, (parent, _) in skeleton.items()]}
    seqmorph.save_rig(args.out, rig_from_dict(rig, args.out, len(vertices)))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
