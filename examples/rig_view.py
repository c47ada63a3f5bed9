"""Render a rest mesh with its markers, skeleton and cage (for choosing
markers and checking cages).

    python3 examples/rig_view.py REST.obj RIG.json OUT.png [--no-cage]
        [--front X,Y,Z]

Markers are red, joints and bones dark blue, cage edges green; the mesh is
drawn half transparent. Views: side, front and top.
"""
from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))
sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))

import seqmorph  # noqa: E402
from render import render_contact_sheet, view_rotation  # noqa: E402

MARKER, BONE, CAGE = (0.9, 0.15, 0.1), (0.1, 0.15, 0.6), (0.1, 0.6, 0.2)


def blobs(points: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """An octahedron of `radius` at each point."""
    corners = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1.0]])
    faces = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5],
                      [3, 1, 5], [0, 3, 5]])
    v = (points[:, None, :] + radius * corners[None]).reshape(-1, 3)
    f = (faces[None] + 6 * np.arange(len(points))[:, None, None]).reshape(-1, 3)
    return v, f


def rods(starts: np.ndarray, ends: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """A triangular prism of `radius` along each segment."""
    axis = ends - starts
    axis /= np.maximum(np.linalg.norm(axis, axis=1, keepdims=True), 1e-30)
    helper = np.where(np.abs(axis[:, :1]) < 0.9, [[1.0, 0, 0]], [[0, 1.0, 0]])
    e1 = np.cross(axis, helper)
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    e2 = np.cross(axis, e1)
    angles = np.array([0, 2 * np.pi / 3, 4 * np.pi / 3])
    ring = radius * (np.cos(angles)[None, :, None] * e1[:, None] +
                     np.sin(angles)[None, :, None] * e2[:, None])
    v = np.concatenate([starts[:, None] + ring, ends[:, None] + ring], axis=1).reshape(-1, 3)
    quad = np.array([[0, 1, 4], [0, 4, 3], [1, 2, 5], [1, 5, 4], [2, 0, 3], [2, 3, 5]])
    f = (quad[None] + 6 * np.arange(len(starts))[:, None, None]).reshape(-1, 3)
    return v, f


def rig_layers(vertices, faces, rig, show_cage=True) -> list:
    """Layers for render_contact_sheet: mesh, markers, bones, joints, cage."""
    skeleton = seqmorph.locate_joints(vertices, faces, rig)
    diagonal = np.linalg.norm(np.ptp(vertices, axis=0))
    x = skeleton.rest
    bones = [(int(p), j) for j, p in enumerate(rig.parents) if p >= 0]
    layers = [(vertices, faces),
              (*blobs(vertices[rig.markers[rig.markers >= 0]], 0.008 * diagonal), MARKER),
              (*rods(x[[p for p, _ in bones]], x[[c for _, c in bones]], 0.003 * diagonal), BONE),
              (*blobs(x, 0.006 * diagonal), BONE)]
    if show_cage:
        cage = seqmorph.build_cage(skeleton, vertices, faces)
        edges = np.unique(np.sort(np.concatenate([cage.faces[:, [0, 1]], cage.faces[:, [1, 2]],
                                                  cage.faces[:, [2, 0]]]), axis=1), axis=0)
        layers.append((*rods(cage.vertices[edges[:, 0]], cage.vertices[edges[:, 1]],
                             0.002 * diagonal), CAGE))
    return layers


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("rest")
    parser.add_argument("rig")
    parser.add_argument("out")
    parser.add_argument("--no-cage", action="store_true")
    parser.add_argument("--front", default="1,0,0",
                        help="the direction the character faces (default +x)")
    args = parser.parse_args()
    vertices, faces = seqmorph.io.read_obj(args.rest)
    rig = seqmorph.load_rig(args.rig, vertex_count=len(vertices))
    front = np.array([float(x) for x in args.front.split(",")])
    side = np.cross(rig.up, front)
    layers = rig_layers(vertices, faces, rig, show_cage=not args.no_cage)
    views = [("side", view_rotation(rig.up, side, 0, 5)), ("front", view_rotation(rig.up, front, 0, 5)),
             ("top", view_rotation(rig.up, side, 0, 89))]
    cells = [[(v @ rotation.T, *rest) for v, *rest in layers] for _, rotation in views]
    render_contact_sheet([("", cells)], args.out,
                         column_labels=[name for name, _ in views], rotation=np.eye(3),
                         xray=0.6, cell_pixels=700)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
