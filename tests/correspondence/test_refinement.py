"""Deformation-gradient refinement: exact on deformations a triangle field
can take, faithful on the synthetic pairs, errors for pairs without a
compatible mesh, and the real pairs' figures."""
import glob
import types

import numpy as np
import pytest

import seqmorph
from seqmorph import io, synthetic
from seqmorph.correspondence.refinement import (face_correspondence, prepare_refinement,
                                                refined_frames)
from seqmorph.correspondence import refinement as refinement_module
from seqmorph.correspondence.xparam import cross_parameterize
from seqmorph.errors import MeshError
from seqmorph.geometry import stretch_guard
from seqmorph.geometry.triangles import edge_stretch, shape_quality
from seqmorph.skeleton.frames import axis_angle_rotation
from conftest import REPO, shared_data


def diagonal(v):
    return np.linalg.norm(np.ptp(v, axis=0))


@pytest.mark.parametrize("scale", [1.3, 3.0])
def test_a_turned_and_scaled_source_gives_the_output_turned_and_scaled(pair, scale):
    """Every triangle of the source turned by R and scaled by s: the output
    (here the same mesh) is s R of its rest shape, placed where the cage
    result's centroid is, whatever that cage result's shape; a source grown
    as a whole past STRETCH_LIMIT is not bounded."""
    c, b = pair["tabby"]
    turn = axis_angle_rotation(np.array([0.3, 1.0, 0.2]) / np.linalg.norm([0.3, 1.0, 0.2]), 0.9)
    moved = scale * c.vertices @ turn.T + [0.5, -0.2, 0.1]
    refinement = prepare_refinement(b, b, np.arange(len(b.faces)))
    cage_result = c.vertices + 0.05 * np.sin(7 * c.vertices)       # any placement
    out = refined_frames(refinement, moved[None], cage_result[None])[0]
    expected = (scale * (c.vertices - c.vertices.mean(axis=0)) @ turn.T +
                cage_result.mean(axis=0))
    assert np.abs(out - expected).max() < 1e-4 * scale * diagonal(c.vertices)


def test_a_sliver_of_the_source_lends_no_triangle_its_gradient(monkeypatch):
    """A flat grid onto itself: every triangle takes its own, but for the
    sliver, which takes a neighbour's."""
    side = np.arange(6, dtype=float)
    x, y = np.meshgrid(side, side)
    vertices = np.column_stack([x.ravel(), y.ravel(), np.zeros(36)])
    corner = (np.arange(5)[:, None] * 6 + np.arange(5)).ravel()
    faces = np.concatenate([np.column_stack([corner, corner + 1, corner + 7]),
                            np.column_stack([corner, corner + 7, corner + 6])]).astype(np.int32)
    vertices[14] = [2.0, 2.0 + 0.99, 0.0]  # close to the vertex above: slivers around it
    mesh = types.SimpleNamespace(vertices=vertices, faces=faces)
    quality = shape_quality(vertices, faces)
    slivers = np.flatnonzero(quality < refinement_module.SLIVER)
    assert len(slivers)
    taken = face_correspondence(mesh, mesh, vertices)
    assert not np.isin(taken, slivers).any()
    kept = quality >= refinement_module.SLIVER
    assert np.array_equal(taken[kept], np.flatnonzero(kept))
    monkeypatch.setattr(refinement_module, "SLIVER", 0.0)
    assert np.array_equal(face_correspondence(mesh, mesh, vertices), np.arange(len(faces)))


def test_a_spike_in_the_source_is_no_shard_in_the_refined_output(pair, monkeypatch):
    """One source vertex thrown a fifth of the body's size out (a capture's
    glitch, a skin fold): the refined output takes the turns of the
    triangles around it but not their stretch, bounded where the source
    lends it (STRETCH_LIMIT) and, without that, by the output's own stretch
    guard; with neither, a shard."""
    (ca, sa), (cb, sb) = pair["tabby"], pair["hound"]
    frames, _ = synthetic.animate(ca, "walk", 2)
    frames[1, 500] += 0.2 * diagonal(ca.vertices) * np.array([0.0, 1.0, 0.0])
    refinement = prepare_refinement(sa, sb, face_correspondence(
        sa, sb, cross_parameterize(sa, sb).vertices))
    performed = seqmorph.transfer(sa, sb, frames)

    def worst() -> float:
        return edge_stretch(cb.vertices, cb.faces, refined_frames(refinement, frames,
                                                                  performed))[1]
    both = worst()
    monkeypatch.setattr(refinement_module, "STRETCH_LIMIT", np.inf)
    guarded = worst()
    monkeypatch.setattr(stretch_guard, "GUARD_ROUNDS", 0)
    monkeypatch.setattr(stretch_guard, "SPIKE_ROUNDS", 0)
    assert max(both, guarded) < 2.5 and worst() > 3.0


def test_refining_onto_its_own_mesh_gives_the_frames_back(pair):
    c, b = pair["hound"]
    frames, _ = synthetic.animate(c, "gallop", 8)
    cage_result = seqmorph.transfer(b, b, frames)
    refined = seqmorph.transfer(b, b, frames, refine=True, compatible=b.vertices)
    d = diagonal(c.vertices)
    cage_error = np.linalg.norm(cage_result - frames, axis=2) / d
    refined_error = np.linalg.norm(refined - frames, axis=2) / d
    assert refined_error.max() < 2e-3 < cage_error.max()
    assert refined_error.mean() < 0.2 * cage_error.mean()


@pytest.fixture(scope="module")
def refined_pairs(pair):
    """(source, target, gait) -> (source frames, truth, cage result, refined)."""
    out = {}
    for a, b, gait in (("tabby", "hound", "walk"), ("walker", "brawler", "stride")):
        (ca, sa), (cb, sb) = pair[a], pair[b]
        frames, _ = synthetic.animate(ca, gait, 10)
        truth, _ = synthetic.animate(cb, gait, 10)
        compatible = cross_parameterize(sa, sb).vertices
        out[a, b] = (frames, truth, seqmorph.transfer(sa, sb, frames),
                     seqmorph.transfer(sa, sb, frames, refine=True, compatible=compatible))
    return out


@pytest.mark.parametrize("source, target", [("tabby", "hound"), ("walker", "brawler")])
def test_refinement_is_faithful_on_the_synthetic_pairs(pair, refined_pairs, source, target):
    (_, sa), (cb, sb) = pair[source], pair[target]
    frames, truth, cage_result, refined = refined_pairs[source, target]
    d = diagonal(cb.vertices)
    # near the target's own gait (skinned, so not the same triangle deformations)
    for out in (cage_result, refined):
        error = np.linalg.norm(out - truth, axis=2) / d
        assert error.mean() < 0.01 and error.max() < 0.045
    # every joint turns as the source's: within a degree on average
    fidelity = seqmorph.pose_fidelity(sa, frames, sb, refined)
    assert fidelity.mean < 1.0 and fidelity.max < 8.0
    # and no less faithfully than the cage result, to a thousandth of a
    # degree: walker -> brawler's cage result is itself at 0.012 degrees
    assert fidelity.mean < seqmorph.pose_fidelity(sa, frames, sb, cage_result).mean + 1e-3
    share, _ = edge_stretch(cb.vertices, cb.faces, refined)
    assert share <= 0.002


def test_refinement_needs_a_compatible_mesh(pair):
    (ca, sa), (cb, sb) = pair["tabby"], pair["hound"]
    plain = seqmorph.prepare(ca.vertices, ca.faces, ca.rig, cb.vertices, cb.faces, cb.rig,
                             shapes=False)
    frames, _ = synthetic.animate(ca, "walk", 3)
    with pytest.raises(ValueError, match="no compatible mesh yet.*shapes=True"):
        seqmorph.morph(plain, frames, strategy="I", refine=True)
    with pytest.raises(MeshError, match="compatible mesh: .* vertices, the source has"):
        face_correspondence(sa, sb, cb.vertices)
    with pytest.raises(MeshError, match="compatible mesh"):
        seqmorph.transfer(sa, sb, frames, refine=True, compatible=cb.vertices)


def _real_meshes(source: str):
    """(source mesh and rig, lion mesh and rig, the source's frames)."""
    data = shared_data()
    rigs = REPO / "examples" / "rigs"
    if source == "cat":
        paths = sorted(glob.glob(str(data / "cat-poses" / "cat-0*.obj")))
        rest, rig = io.read_obj(data / "cat-poses" / "cat-reference.obj"), "cat-reference"
    else:
        paths = sorted(glob.glob(str(data / "horse-gallop" / "*.obj")))
        rest, rig = io.read_obj(paths[0]), "horse-gallop-01"
    frames = np.array([io.read_obj(p)[0] for p in paths])
    lion = io.read_obj(data / "lion-reference" / "lion-reference.obj")
    return ((*rest[:2], seqmorph.load_rig(rigs / f"{rig}.json")),
            (*lion[:2], seqmorph.load_rig(rigs / "lion-reference.json")), frames)


def _real_pair(source: str):
    mesh, lion, frames = _real_meshes(source)
    return seqmorph.prepare(*mesh, *lion, shapes=True), frames


@pytest.mark.parametrize("source", ["cat", "horse"])
def test_real_pairs_refined(source):
    """cat -> lion (9 poses) and horse -> lion (48 frames): cage result and
    refined both turn every joint as the source's, within 1 degree on
    average and 8 at worst (0.33 / 4.3 and 0.60 / 4.0 now; 1.7 / 9.6 and
    1.3 / 8.2 before every bone's piece was seated on its posed twist; 3.8
    and 3.5 mean before the cages were seated at all), the cat's licking
    pose's head bent as the cat's; refined, at most 0.2 % of the edges
    stretched past 2x or shrunk below 0.5x, none past 3x, the cage result
    at most 0.1 %, where the sources' own poses have 2.55 and 1.16 %."""
    pair, frames = _real_pair(source)
    s, t = pair.source, pair.target
    head = t.rig.index("head")
    cage_result = seqmorph.morph(pair, frames, strategy="I").frames
    out = seqmorph.morph(pair, frames, strategy="I", refine=True).frames
    share, worst = edge_stretch(t.vertices, t.faces, t.weld.merge(out))
    # cat 0.056 %, worst 2.4x; horse 0.004 %, 2.2x. Without the output's stretch guard
    # 1.29 % (13.8x) and 0.24 % (54x); 1.91 and 0.72 % (sheets at the horse's armpits)
    # while source slivers and stretches past 2x lent their gradients whole
    assert share <= 0.002 and worst < 3.0
    # the cage results' stretch guard: cat 1.32 -> 0.33 %, horse 0.40 -> 0.08 % with one
    # seating after it; 0.053 and 0.000 % as guard and seating alternate
    assert edge_stretch(t.vertices, t.faces, t.weld.merge(cage_result))[0] <= 0.001
    for result in (cage_result, out):
        fidelity = seqmorph.pose_fidelity(s, frames, t, result)
        assert fidelity.mean < 1.0 and fidelity.max <= 8.0
        if source == "cat":
            assert fidelity.angles[8, head] <= 5.0


@pytest.mark.parametrize("source", ["cat", "horse"])
def test_a_refined_round_trip_through_the_lion_comes_back(source):
    """cat -> lion -> cat and horse -> lion -> horse, refined both ways:
    within 0.55 % of the diagonal of the original poses on average (0.399
    and 0.516 %; 0.418 and 0.492 % before the plane untangling gave back the
    fewest folds it saw, which flipped fewer of horse -> lion's triangles,
    0.344 -> 0.285 %, and moved the horse's tail and hind foot a little
    further in the round trip; 0.414 and 0.493 % before the output's
    stretch guard, which lets the lion fold less where the sources fold;
    0.39 and 0.57 % before
    source slivers and stretches past 2x were kept from lending their
    gradients, 1.28 and 1.15 % before the refined mesh was seated on the
    posed skeleton)."""
    mesh, lion, frames = _real_meshes(source)
    there = seqmorph.morph(seqmorph.prepare(*mesh, *lion, shapes=True), frames, strategy="I",
                           refine=True).frames
    back = seqmorph.morph(seqmorph.prepare(*lion, *mesh, shapes=True), there, strategy="I",
                          refine=True).frames
    error = np.linalg.norm(back - frames, axis=2) / diagonal(mesh[0])
    assert error.mean() < 0.0055


def test_a_dancer_onto_a_synthetic_biped():
    """samba (60 frames, a woman in a skirt) onto the walker: the skirt's
    cage swings stay off the walker's legs, and refined, the walker keeps
    the dancer's turns within a few degrees (as measured when this test was
    written: cage 4.6 (10.1 with turns relative to each joint's own rest
    frame), refined 4.9 degrees mean)."""
    paths = sorted(glob.glob(str(shared_data("samba") / "*.obj")))
    frames = np.array([io.read_obj(p)[0] for p in paths])
    vertices, faces = io.read_obj(paths[0])
    rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "samba-0000.json", len(vertices))
    walker = synthetic.make_character("walker")
    pair = seqmorph.prepare(vertices, faces, rig, walker.vertices, walker.faces, walker.rig,
                            shapes=True)
    cage_result = seqmorph.morph(pair, frames, strategy="I").frames
    refined = seqmorph.morph(pair, frames, strategy="I", refine=True).frames
    for out, most, turn in ((cage_result, 0.001, 6.0), (refined, 0.002, 5.0)):
        share, _ = edge_stretch(walker.vertices, walker.faces, out)
        assert share <= most
        assert seqmorph.pose_fidelity(pair.source, frames, pair.target, out).mean < turn
