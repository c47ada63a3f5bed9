"""Figures for the compatible mesh (cross-parameterization; printed, timing
is never pass/fail).

    make bench        or        /usr/bin/python3 bench/bench_xparam.py

Per stage, best of 5 in one process (binding both meshes is not counted),
with the measures of issue 5: the synthetic pair always, and cat -> lion,
horse (frame 01) -> lion and lion -> cat when ../shared/data is present. The
paper's Table 1 reports 799 ms for cat -> lion (segmentation 44, quad
parameterization 530, template fitting 225)."""
from __future__ import annotations

import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))

import seqmorph  # noqa: E402
from seqmorph import synthetic  # noqa: E402
from seqmorph.correspondence.xparam import cross_parameterize, surface_quality  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[1]
DATA = REPO.parent / "shared" / "data"
CAT = ("cat-poses/cat-reference.obj", "cat-reference.json")
LION = ("lion-reference/lion-reference.obj", "lion-reference.json")
HORSE = ("horse-gallop/horse-gallop-01.obj", "horse-gallop-01.json")
REAL = [("cat -> lion", CAT, LION), ("horse -> lion", HORSE, LION), ("lion -> cat", LION, CAT)]


def _real(mesh: str, rig: str) -> tuple:
    vertices, faces = seqmorph.io.read_obj(DATA / mesh)
    return vertices, faces, seqmorph.load_rig(REPO / "examples" / "rigs" / rig,
                                              vertex_count=len(vertices))


def cases():
    meshes = [synthetic.make_character(name) for name in ("tabby", "hound")]
    yield "tabby -> hound", *[(c.vertices, c.faces, c.rig) for c in meshes]
    if DATA.is_dir():
        for label, source, target in REAL:
            yield label, _real(*source), _real(*target)


def main() -> None:
    print(f"{'pair':<15} {'source':>6} {'target':>6} {'align ms':>8} {'fitting ms':>10} "
          f"{'project ms':>10} {'unfold ms':>9} {'snap ms':>7} {'total ms':>8} {'off target':>10} "
          f"{'beyond 1%':>9} {'flipped':>8} {'degen':>5} {'marker':>7}")
    for label, source_mesh, target_mesh in cases():
        source, target = seqmorph.bind_pair(source_mesh, target_mesh)
        runs = [cross_parameterize(source, target) for _ in range(5)]
        best = min(runs, key=lambda run: sum(run.timings.values()))
        q = surface_quality(best, source, target)
        stages = [best.timings[s] * 1000
                  for s in ("alignment", "template fitting", "projection", "unfolding", "snapping")]
        print(f"{label:<15} {len(source.vertices):>6} {len(target.vertices):>6} "
              f"{stages[0]:>8.0f} {stages[1]:>10.0f} {stages[2]:>10.0f} {stages[3]:>9.0f} "
              f"{stages[4]:>7.0f} {sum(stages):>8.0f} "
              f"{q['max distance to target']:>10.1e} {q['target vertices beyond 1 %']:>9.2%} "
              f"{q['flipped triangles']:>8.2%} "
              f"{q['new degenerate triangles']:>5} {q['max marker distance']:>7.3%}")
    print("off target: the farthest compatible vertex from the target surface, of its diagonal; "
          "beyond 1%: target vertices farther than 1 % of its diagonal from the compatible "
          "surface; flipped: triangles against the target's normal; degen: new degenerate "
          "triangles; marker: the farthest source marker from its target marker")


if __name__ == "__main__":
    main()
