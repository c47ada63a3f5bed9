"""The command line: ``python3 -m seqmorph COMMAND ...``."""
from __future__ import annotations

import argparse
import sys

from . import __version__, io
from .errors import SeqmorphError


def _read_frames(source: str, faces_path: str | None):
    """Frames of a .pc2 or .mdd cache, or of an OBJ directory or glob, and
    the faces: those of `faces_path` when given, else the OBJ frames' own
    (None for a cache)."""
    lower = source.lower()
    faces = io.read_obj(faces_path)[1] if faces_path else None
    if lower.endswith(".pc2"):
        return io.read_pc2(source).frames, faces
    if lower.endswith(".mdd"):
        return io.read_mdd(source).frames, faces
    sequence = io.read_sequence(source)
    return sequence.frames, sequence.faces if faces is None else faces


def write_frames(out: str, frames, faces) -> None:
    """OUT ending in .pc2 or .mdd gets a point cache; anything else becomes a
    directory of OBJ frames with `faces`."""
    lower = out.lower()
    if lower.endswith(".pc2"):
        io.write_pc2(out, frames)
    elif lower.endswith(".mdd"):
        io.write_mdd(out, frames)
    else:
        io.write_sequence(out, frames, faces)


def _convert(args) -> None:
    frames, faces = _read_frames(args.source, args.faces)
    if faces is None and not args.out.lower().endswith((".pc2", ".mdd")):
        raise SystemExit("seqmorph convert: writing OBJ frames from a cache needs --faces MESH.obj")
    write_frames(args.out, frames, faces)
    print(f"wrote {len(frames)} frames of {frames.shape[1]} vertices to {args.out}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python3 -m seqmorph",
                                     description="Morph one animated mesh into another.")
    parser.add_argument("--version", action="version", version=f"seqmorph {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    convert = commands.add_parser(
        "convert", help="convert a mesh sequence between OBJ frames, PC2 and MDD",
        description="SOURCE and OUT are a .pc2 or .mdd file, or a directory/glob of OBJ frames.")
    convert.add_argument("source")
    convert.add_argument("out")
    convert.add_argument("--faces", help="OBJ mesh whose faces OBJ output frames get")
    convert.set_defaults(run=_convert)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        args.run(args)
    except (SeqmorphError, OSError) as exc:
        print(f"seqmorph {args.command}: error: {exc}", file=sys.stderr)
        return 1
    return 0
