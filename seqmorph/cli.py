"""The command line: ``python3 -m seqmorph COMMAND ...``."""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
import warnings

import numpy as np

from . import __version__, io
from .cage.binding import bind, bind_pair, cage_mesh, extract_cages
from .cage.fitting import fit_to_frames
from .correspondence.refinement import face_correspondence, prepare_refinement, refined_frames
from .correspondence.xparam import cross_parameterize, surface_quality
from .geometry.triangles import edge_stretch
from .motion.fidelity import pose_fidelity
from .errors import MeshError, SeqmorphError
from .io.atomic import atomic_directory, check_output
from .morph import STRATEGIES, TABLE4_COLUMNS, MorphSession, compatible_vertices, prepare
from .motion.blend import blend, weight_curve
from .skeleton.rig import check_same_tree, load_rig
from .transfer import cage_transfer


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


def _sequence_of(frames_arg: str, rest_arg: str, vertex_count: int):
    frames, _ = _read_frames(frames_arg, None)
    if len(frames) == 0:
        raise MeshError(f"{frames_arg}: holds no frames")
    if frames.shape[1] != vertex_count:
        raise MeshError(f"{frames_arg}: frames have {frames.shape[1]} vertices, the rest mesh "
                        f"{rest_arg} has {vertex_count}")
    return frames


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
    caches = (".pc2", ".mdd")
    if args.source.lower().endswith(caches) and args.out.lower().endswith(caches):
        count, points = io.pointcache.convert_cache(args.source, args.out)  # streamed
        print(f"wrote {count} frames of {points} vertices to {args.out}")
        return
    frames, faces = _read_frames(args.source, args.faces)
    if faces is None and not args.out.lower().endswith((".pc2", ".mdd")):
        raise SystemExit("seqmorph convert: writing OBJ frames from a cache needs --faces MESH.obj")
    write_frames(args.out, frames, faces)
    print(f"wrote {len(frames)} frames of {frames.shape[1]} vertices to {args.out}")


def _bind(args) -> None:
    vertices, faces = io.read_obj(args.rest)
    rig = load_rig(args.rig, vertex_count=len(vertices))
    frames = _sequence_of(args.frames, args.rest, len(vertices)) if args.frames else None
    binding = bind(vertices, faces, rig)
    timings = dict(binding.timings)
    bound = binding.rig
    skeleton = {"joints": bound.names,
                "parents": [None if p < 0 else bound.names[p] for p in bound.parents],
                "kinds": binding.skeleton.kinds,
                "rest": binding.skeleton.rest.tolist()}
    with atomic_directory(args.out) as tmp:
        io.write_obj(os.path.join(tmp, "cage.obj"), binding.cage.vertices, binding.cage.faces)
        if frames is not None:
            start = time.perf_counter()
            skeleton["frames"] = binding.joints(frames).tolist()
            cages = extract_cages(binding, frames)
            # the mesh plays its own motion with weights fitted to its frames
            fitted = fit_to_frames(binding, frames, cages=cages)
            rebuilt = fitted.reconstruct(cages)
            timings["extraction and fitting"] = time.perf_counter() - start
            io.write_pc2(os.path.join(tmp, "cages.pc2"), cages)
            io.write_pc2(os.path.join(tmp, "reconstructed.pc2"), rebuilt)
        with open(os.path.join(tmp, "skeleton.json"), "w", encoding="utf-8") as handle:
            json.dump(skeleton, handle)
    print(f"{len(bound)} joints, cage {len(binding.cage.vertices)} vertices / "
          f"{len(binding.cage.faces)} faces, mesh {len(vertices)} vertices")
    print("time: " + ", ".join(f"{stage} {seconds * 1000:.0f} ms" for stage, seconds in
                                 timings.items()))
    _print_weights("mesh", binding)
    if frames is not None:
        _print_representation("mesh", binding, frames, cages, fitted)
        _print_stretch("the frames themselves", vertices, faces, frames)
        _print_stretch("reconstructed frames", vertices, faces, rebuilt)
    print(f"wrote {args.out}")


def _print_representation(name: str, binding, frames, cages, fitted=None) -> None:
    """How closely `frames` of the bound mesh are rebuilt from their cages
    (the cages its motion is read from): by the rest pose's weights, and by
    the weights `fitted` to the frames when given (with which the mesh
    plays its own motion; their quality line first)."""
    if fitted is not None:
        _print_weights(f"{name} fitted to its frames", fitted)
    diagonal = float(np.linalg.norm(np.ptp(binding.vertices, axis=0)))
    errors = {label: np.linalg.norm(b.reconstruct(cages) - frames, axis=2) / diagonal
              for label, b in (("the weights fitted to them", fitted),
                               ("the rest pose's", binding)) if b is not None}
    print(f"representation error of the {name} over {len(frames)} frames (fraction of the "
          "bounding-box diagonal): " + "; ".join(
              f"mean {e.mean():.5f}, max {e.max():.5f} with {label}"
              for label, e in errors.items()))


def _print_weights(name: str, binding) -> None:
    """The binding's quality line: the largest sum of |w| of a vertex (1 for
    a vertex held by positive weights; a large one would explode when the
    cage moves) and how many vertices took the bounded fallback."""
    print(f"weights of the {name}: max sum |w| {binding.quality.max_abs_sum:.3f}, "
          f"{binding.quality.fallback} of {len(binding.vertices)} vertices on the bounded "
          "fallback")


def _print_stretch(name: str, rest, faces, frames) -> None:
    """The share of edges of `frames` stretched past 2x or shrunk below 0.5x
    of their rest length, and the most stretched edge."""
    share, worst = edge_stretch(rest, faces, frames)
    print(f"{name}: {100 * share:.3f} % of edges stretched past 2x or shrunk below 0.5x, "
          f"largest stretch {worst:.2f}x")


def _mesh_pair(args):
    """(vertices, faces, rig) of --source-rest/--source-rig and of
    --target-rest/--target-rig, refused before any work when the two rigs'
    joint trees differ."""
    meshes = []
    for side in ("source", "target"):
        vertices, faces = io.read_obj(getattr(args, f"{side}_rest"))
        rig = load_rig(getattr(args, f"{side}_rig"), vertex_count=len(vertices))
        meshes.append((vertices, faces, rig))
    check_same_tree(meshes[0][2], meshes[1][2])
    return meshes


def _transfer(args) -> None:
    source_mesh, target_mesh = _mesh_pair(args)
    frames = _sequence_of(args.source_frames, args.source_rest, len(source_mesh[0]))
    start = time.perf_counter()
    if args.refine:
        _progress("binding both meshes and building the compatible mesh")
        pair = prepare(*source_mesh, *target_mesh, shapes=False, cache=args.cache)
        source, target = pair.source, pair.target
        compatible = compatible_vertices(source, target, args.cache)
    else:
        source, target = bind_pair(source_mesh, target_mesh)
    prepared = time.perf_counter()
    cages = extract_cages(source, frames)  # read once: for the motion and its printed error
    result, pose = cage_transfer(source, target, frames, guard=not args.refine, cages=cages)
    done = time.perf_counter()
    if args.refine:
        faces = face_correspondence(source, target, compatible)
        refinement = prepare_refinement(source, target, faces, placement=pair.placement)
        factored = time.perf_counter()
        result = refined_frames(refinement, frames, result, pose)
        refined = time.perf_counter()
    write_frames(args.out, result, target.input_faces)
    print(f"transferred {len(frames)} frames onto {len(target.vertices)} target vertices"
          + (", refined by the source's triangles" if args.refine else ""))
    print(f"time: {'preparing the pair' if args.refine else 'binding both meshes'} "
          f"{(prepared - start) * 1000:.0f} ms, transfer {(done - prepared) * 1000:.0f} ms "
          f"({(done - prepared) * 1000 / len(frames):.2f} ms per frame)")
    if args.refine:
        print(f"      refinement: {(factored - done) * 1000:.0f} ms once (correspondence and "
              f"factorization), then {(refined - factored) * 1000 / len(frames):.2f} ms per frame")
    _print_weights("source", source)
    # a transfer reads the source's motion with its rest weights (seqmorph.cage.fitting)
    _print_representation("source", source, frames, cages)
    _print_weights("target", target)
    _print_stretch("source frames", source_mesh[0], source_mesh[1], frames)
    _print_stretch("output", target_mesh[0], target_mesh[1], result)
    if args.stats:
        _print_fidelity(pose_fidelity(source, frames, target, result))
    print(f"wrote {args.out}")


def _print_fidelity(fidelity) -> None:
    """Pose fidelity: degrees between each source joint's turn and the
    output's, overall and the joints that keep least of it."""
    print(f"pose fidelity (degrees between the source's joint turns and the output's): mean "
          f"{fidelity.mean:.2f}, max {fidelity.max:.2f}")
    worst = sorted(fidelity.per_joint().items(), key=lambda item: -item[1][0])
    print("  per joint, mean / max: " + ", ".join(f"{name} {mean:.1f} / {most:.1f}"
                                                  for name, (mean, most) in worst))


def _blend(args) -> None:
    weight = weight_curve(args.motion_weight)  # a bad SPEC fails before any work
    source_mesh, target_mesh = _mesh_pair(args)
    source_frames = _sequence_of(args.source_frames, args.source_rest, len(source_mesh[0]))
    target_frames = _sequence_of(args.target_frames, args.target_rest, len(target_mesh[0]))
    start = time.perf_counter()
    source, target = bind_pair(source_mesh, target_mesh)
    prepared = time.perf_counter()
    result = blend(source, source_frames, target, target_frames, weight, geometry=args.geometry,
                   max_stall=args.max_stall)
    done = time.perf_counter()
    chosen, own_frames, mesh = ((source, source_frames, source_mesh) if args.geometry == "source"
                                else (target, target_frames, target_mesh))
    write_frames(args.out, result, chosen.input_faces)
    print(f"blended {len(source_frames)} and {len(target_frames)} frames into {len(result)} "
          f"frames of the {args.geometry}'s geometry")
    print(f"time: binding both meshes {(prepared - start) * 1000:.0f} ms, blending "
          f"{(done - prepared) * 1000:.0f} ms")
    _print_weights(args.geometry, chosen)
    cages = extract_cages(chosen, own_frames)
    _print_representation(args.geometry, chosen, own_frames, cages,
                          fit_to_frames(chosen, own_frames, cages=cages))
    _print_stretch(f"{args.geometry} frames", mesh[0], mesh[1], own_frames)
    _print_stretch("output", mesh[0], mesh[1], result)
    print(f"wrote {args.out}")


def _progress(message: str) -> None:
    """A stage line on a terminal (long runs), nothing in pipes and logs."""
    if sys.stderr.isatty():
        print(f"seqmorph: {message}", file=sys.stderr, flush=True)


def _morph(args) -> None:
    shape, motion = weight_curve(args.shape_weight), weight_curve(args.motion_weight)
    if args.strategy in ("III", "IV") and not args.target_frames:
        raise SystemExit(f"seqmorph morph: strategy {args.strategy} needs --target-frames")
    source_mesh, target_mesh = _mesh_pair(args)
    source_frames = _sequence_of(args.source_frames, args.source_rest, len(source_mesh[0]))
    target_frames = (_sequence_of(args.target_frames, args.target_rest, len(target_mesh[0]))
                     if args.target_frames else None)
    shapes = args.strategy in ("II", "IV") or args.refine
    _progress("binding both meshes" + (" and building the compatible mesh" if shapes else ""))
    pair = prepare(*source_mesh, *target_mesh, shapes=shapes, cache=args.cache)
    _progress(f"morphing {len(source_frames)} frames (strategy {args.strategy})")
    session = MorphSession(pair, source_frames, target_frames)
    result = session.morph(args.strategy, shape, motion, args.refine)
    write_frames(args.out, result.frames, result.faces)
    print(f"strategy {args.strategy}: {len(result.frames)} frames of {result.frames.shape[1]} "
          f"vertices")
    _print_weights("source", pair.source)
    # strategy I plays the target only: the source's fitted weights are not made
    _print_representation("source", pair.source, source_frames, session.source_cages,
                          None if args.strategy == "I" else session.source)
    _print_stretch("source frames", source_mesh[0], source_mesh[1], source_frames)
    _print_weights("target", pair.target)
    if pair.compatible is not None:
        _print_weights("compatible mesh", pair.compatible)
    _print_stretch("output", result.rest, result.faces, result.frames)
    if args.stats:
        if args.strategy == "I":  # the target performing the source's motion, frame for frame
            _print_fidelity(pose_fidelity(pair.source, source_frames, pair.target,
                                          result.frames))
        timings = {**pair.timings, **result.timings}
        print("time per stage (the columns of the paper's Table 4):")
        for column in TABLE4_COLUMNS + ("refinement",):
            if column in timings:
                print(f"  {column:<24} {timings[column] * 1000:9.1f} ms")
        print(f"  {'in all':<24} {sum(timings.values()) * 1000:9.1f} ms")
    print(f"wrote {args.out}")


def _xparam(args) -> None:
    source_mesh, target_mesh = _mesh_pair(args)
    start = time.perf_counter()
    # neither mesh's weights are read (cross_parameterize makes the few it needs)
    source = cage_mesh(*source_mesh)
    target = cage_mesh(*target_mesh, layout=source.cage.layout, like=source.rig)
    bound = time.perf_counter() - start
    compatible = cross_parameterize(source, target)
    io.write_obj(args.out, compatible.vertices, compatible.faces)
    print(f"compatible mesh: {len(compatible.vertices)} vertices of {args.source_rest} on "
          f"{args.target_rest}")
    print("time: " + ", ".join([f"caging both meshes "
                                f"{bound * 1000:.0f} ms"] +
                               [f"{stage} {seconds * 1000:.0f} ms"
                                for stage, seconds in compatible.timings.items()]))
    quality = surface_quality(compatible, source, target)
    print("quality: " + ", ".join(f"{name} {value:.4g}" for name, value in quality.items()))
    print(f"wrote {args.out}")


def _add_pair_arguments(command, frames=("source",), optional_frames=()) -> None:
    """--source-rest, --source-rig, --target-rest, --target-rig, and
    --SIDE-frames for the sides in `frames` (required) and in
    `optional_frames`."""
    for side in ("source", "target"):
        command.add_argument(f"--{side}-rest", required=True, help=f"{side} rest mesh (OBJ)")
        command.add_argument(f"--{side}-rig", required=True,
                             help=f"rig file (JSON) of the {side} rest mesh")
    for side in (*frames, *optional_frames):
        command.add_argument(f"--{side}-frames", required=side in frames,
                             help=f"the {side} sequence: OBJ directory or glob, .pc2, .mdd"
                                  + ("" if side in frames else " (where a strategy needs it)"))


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

    bind_command = commands.add_parser(
        "bind", help="build a mesh's skeleton-driven cage and its cage sequence",
        description="Writes OUT/cage.obj and OUT/skeleton.json; with --frames also "
                    "OUT/cages.pc2 (the cage sequence) and OUT/reconstructed.pc2 (every frame "
                    "rebuilt from its cage, by the weights fitted to the frames, with which "
                    "the mesh plays its own motion in a morph or blend).")
    bind_command.add_argument("--rest", required=True, help="rest mesh (OBJ)")
    bind_command.add_argument("--rig", required=True, help="rig file (JSON) of the rest mesh")
    bind_command.add_argument("--frames", help="the sequence: OBJ directory or glob, .pc2, .mdd")
    bind_command.add_argument("--out", required=True, help="output directory")
    bind_command.set_defaults(run=_bind)

    transfer_command = commands.add_parser(
        "transfer", help="the target rest mesh performing the source sequence (Strategy I)",
        description="OUT ending in .pc2 (or .mdd) gets a point cache, anything else becomes a "
                    "directory of OBJ frames with the target's faces. The two rigs must have "
                    "the same joint tree.")
    _add_pair_arguments(transfer_command)
    transfer_command.add_argument("--refine", action="store_true",
                                  help="refine the result so its triangles deform as the "
                                       "source's do (builds the pair's compatible mesh)")
    transfer_command.add_argument("--cache", help="directory keeping the compatible mesh of a "
                                                  "pair, so a later --refine of it is fast")
    transfer_command.add_argument("--stats", action="store_true",
                                  help="print the pose fidelity per joint")
    transfer_command.add_argument("--out", required=True, help="output .pc2/.mdd or directory")
    transfer_command.set_defaults(run=_transfer)

    blend_command = commands.add_parser(
        "blend", help="one input's geometry performing the blend of both motions (Strategy III)",
        description="The two motions are aligned by time warping and blended with the motion "
                    "weight (0: the source's motion and timing, 1: the target's). SPEC is a "
                    "number or a curve 's:w,s:w,...' over the output time fraction s, e.g. "
                    "'0:0,0.5:0,1:1' for a transition. OUT as in transfer.")
    _add_pair_arguments(blend_command, frames=("source", "target"))
    blend_command.add_argument("--motion-weight", default="0.5", metavar="SPEC",
                               help="weight of the target's motion (default 0.5)")
    blend_command.add_argument("--geometry", choices=("source", "target"), default="source",
                               help="whose mesh performs the blend (default source)")
    blend_command.add_argument("--max-stall", type=int, default=3,
                               help="most frames either motion may stand still in the time "
                                    "warp (default 3)")
    blend_command.add_argument("--out", required=True, help="output .pc2/.mdd or directory")
    blend_command.set_defaults(run=_blend)

    morph_command = commands.add_parser(
        "morph", help="morph one animated mesh into another (strategies I-IV of the paper)",
        description="I: the target performing the source's motion; II: the source's shape "
                    "morphing into the target's along the source's motion; III: the blend of "
                    "both motions on the source's geometry; IV: both. Weights are numbers or "
                    "curves 's:w,s:w,...' over the output time fraction. OUT as in transfer.")
    _add_pair_arguments(morph_command, optional_frames=("target",))
    morph_command.add_argument("--strategy", choices=STRATEGIES, default="IV")
    morph_command.add_argument("--shape-weight", default="0.5", metavar="SPEC",
                               help="0: the source's shape, 1: the target's (default 0.5)")
    morph_command.add_argument("--motion-weight", default="0.5", metavar="SPEC",
                               help="0: the source's motion, 1: the target's (default 0.5)")
    morph_command.add_argument("--cache", help="directory keeping the compatible mesh of a "
                                               "pair, so a later morph of it is fast")
    morph_command.add_argument("--refine", action="store_true",
                               help="refine the result so its triangles deform as the source's "
                                    "do (builds the pair's compatible mesh for every strategy)")
    morph_command.add_argument("--stats", action="store_true",
                               help="print the time per stage (and, for strategy I, the pose "
                                    "fidelity per joint)")
    morph_command.add_argument("--out", required=True, help="output .pc2/.mdd or directory")
    morph_command.set_defaults(run=_morph)

    xparam_command = commands.add_parser(
        "xparam", help="a compatible mesh: the source's connectivity on the target's surface",
        description="Writes OUT (OBJ) with the source's faces and prints the time per stage "
                    "and the quality measures (distances as fractions of the target's "
                    "bounding-box diagonal).")
    _add_pair_arguments(xparam_command, frames=())
    xparam_command.add_argument("--out", required=True, help="output OBJ")
    xparam_command.set_defaults(run=_xparam)
    return parser


INPUT_ARGUMENTS = ("source", "faces", "rest", "rig", "frames", "cache", "source_rest",
                   "source_rig", "source_frames", "target_rest", "target_rig", "target_frames")


def _check_out(args) -> None:
    """Refuse a bad --out before any work (seqmorph.io.atomic.check_output):
    a directory for bind, and for OUT not ending in .pc2/.mdd (OBJ frames);
    an OBJ file for xparam."""
    cache = args.out.lower().endswith((".pc2", ".mdd"))
    directory = args.command == "bind" or (args.command != "xparam" and not cache)
    inputs = [getattr(args, name, None) for name in INPUT_ARGUMENTS]
    check_output(args.out, directory=directory, inputs=inputs)


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)

    def show(message, category, *_):
        print(f"seqmorph {args.command}: warning: {message}", file=sys.stderr)
    try:
        with warnings.catch_warnings():  # warnings as one line each, without a source line
            warnings.showwarning = show
            _check_out(args)
            args.run(args)
    except (SeqmorphError, OSError, ValueError) as exc:
        print(f"seqmorph {args.command}: error: {exc}", file=sys.stderr)
        return 1
    except MemoryError:
        print(f"seqmorph {args.command}: error: out of memory; give it fewer frames or vertices "
              "at a time", file=sys.stderr)
        return 1
    return 0
