"""Weights fitted to a binding's own frames (seqmorph.cage.fitting)."""

import numpy as np
import pytest

import seqmorph
import seqmorph.cage.fitting as fitting
from seqmorph import synthetic
from seqmorph.cage.binding import bind_on
from seqmorph.motion.motion import _own, motion_of, perform
from conftest import REPO, shared_data


@pytest.fixture(scope="module")
def elephant():
    """A heavy quadruped whose legs are as thick as the gaps between them,
    its gallop, the binding and the cages its rest weights extract."""
    c = synthetic.make_character("elephant")
    frames, _ = synthetic.animate(c, "gallop", 24)
    binding = seqmorph.bind(c.vertices, c.faces, c.rig)
    return c, frames, binding, seqmorph.extract_cages(binding, frames)


def error(binding, cages, frames):
    return np.linalg.norm(binding.reconstruct(cages) - frames, axis=2)


def test_fitted_weights_keep_their_support_sum_to_one_and_reproduce_the_rest_mesh(elephant):
    c, frames, binding, cages = elephant
    fitted = seqmorph.fit_to_frames(binding, frames, cages=cages)
    assert np.array_equal(fitted.weights != 0, binding.weights != 0)
    assert np.allclose(fitted.weights.sum(axis=1), 1.0, atol=1e-9)
    assert np.abs(fitted.reconstruct(binding.cage.vertices) - c.vertices).max() < 1e-9
    assert not np.allclose(fitted.weights, binding.weights)
    assert fitted.quality.max_abs_sum == pytest.approx(np.abs(fitted.weights).sum(axis=1).max())
    assert fitted.fitted_from is binding and fitted.rest_binding is binding
    # fitting a fitted binding fits its rest binding again
    again = seqmorph.fit_to_frames(fitted, frames)
    assert again.fitted_from is binding and np.allclose(again.weights, fitted.weights)
    # the same fit whether the caller gives the cages or not
    assert np.allclose(seqmorph.fit_to_frames(binding, frames).weights, fitted.weights)


def test_the_fit_is_the_same_wherever_the_sequence_stands(elephant):
    c, frames, binding, cages = elephant
    fitted = seqmorph.fit_to_frames(binding, frames, cages=cages)
    away = 20 * np.linalg.norm(np.ptp(c.vertices, axis=0)) * np.array([1.0, -0.5, 0.3])
    moved = seqmorph.fit_to_frames(binding, frames + away, cages=cages + away)
    assert np.abs(moved.weights - fitted.weights).max() < 1e-6


def test_a_fitted_binding_reads_motions_as_its_rest_binding_does(elephant, pair):
    c, frames, binding, cages = elephant
    fitted = seqmorph.fit_to_frames(binding, frames, cages=cages)
    assert np.array_equal(seqmorph.extract_cages(fitted, frames), cages)
    target = pair["elephant"][1]
    assert np.allclose(seqmorph.transfer(fitted, target, frames[:6]),
                       seqmorph.transfer(binding, target, frames[:6]), atol=1e-12)


def test_fitted_weights_rebuild_the_frames_and_unseen_frames_closer(elephant):
    c, frames, binding, cages = elephant
    seen, unseen = slice(0, 12), slice(12, 24)
    fitted = seqmorph.fit_to_frames(binding, frames[seen], cages=cages[seen])
    before, after = error(binding, cages, frames), error(fitted, cages, frames)
    assert after[seen].mean() < 0.7 * before[seen].mean()
    assert after[unseen].mean() < 0.9 * before[unseen].mean()
    assert after[unseen].max() < before[unseen].max()


def test_the_sum_limit_moves_rows_back_towards_the_rest_weights(elephant, monkeypatch):
    c, frames, binding, cages = elephant
    free = seqmorph.fit_to_frames(binding, frames, cages=cages)
    rest_sum = np.abs(binding.weights).sum(axis=1)
    limit = 0.5 * (rest_sum.max() + free.quality.max_abs_sum)
    monkeypatch.setattr(fitting, "FIT_SUM_LIMIT", limit)
    limited = seqmorph.fit_to_frames(binding, frames, cages=cages)
    sums = np.abs(limited.weights).sum(axis=1)
    assert (sums <= np.maximum(limit, rest_sum) + 1e-9).all()
    moved = np.abs(free.weights).sum(axis=1) > np.maximum(limit, rest_sum)
    assert moved.any()
    # a row moved back lies on the way from its rest row to its free fit, at the limit
    assert np.allclose(sums[moved], np.maximum(limit, rest_sum[moved]), rtol=1e-6)
    way = free.weights[moved] - binding.weights[moved]
    done = limited.weights[moved] - binding.weights[moved]
    fraction = (done * way).sum(axis=1) / (way * way).sum(axis=1)
    assert np.allclose(done, fraction[:, None] * way, atol=1e-9) and (fraction < 1).all()
    assert np.array_equal(limited.weights[~moved], free.weights[~moved])
    assert np.abs(limited.reconstruct(binding.cage.vertices) - c.vertices).max() < 1e-9


def test_a_fitted_binding_plays_the_motion_of_its_frames_as_its_own(elephant):
    c, frames, binding, cages = elephant
    fitted = seqmorph.fit_to_frames(binding, frames, cages=cages)
    motion = motion_of(binding, frames)
    assert np.allclose(perform(fitted, motion), fitted.reconstruct(cages), atol=1e-9)
    # and a rest binding plays a fitted one's motion as its own too
    assert np.allclose(perform(binding, motion_of(fitted, frames)),
                       binding.reconstruct(cages), atol=1e-9)
    # another binding of the same mesh is another mesh's binding: its motion is not own
    other = seqmorph.bind(c.vertices, c.faces, c.rig)
    assert not _own(fitted, motion_of(other, frames)) and _own(fitted, motion)
    # nor is a compatible mesh bound on the fitted binding's surface
    on_it = bind_on(fitted, c.vertices, c.faces, like=binding)
    assert on_it.fitted_from is None and not _own(on_it, motion)


def test_an_unwelded_mesh_is_fitted_in_its_own_vertex_order():
    c = synthetic.make_character("tabby")
    frames, _ = synthetic.animate(c, "walk", 8)
    split, split_faces, split_rig, source = synthetic.split_corners(c.vertices, c.faces, c.rig)
    binding = seqmorph.bind(split, split_faces, split_rig)
    fitted = seqmorph.fit_to_frames(binding, frames[:, source])
    cages = seqmorph.extract_cages(binding, frames[:, source])
    rebuilt = fitted.reconstruct(cages)
    assert rebuilt.shape == (8, len(split), 3)
    assert (error(fitted, cages, frames[:, source]).mean() <
            error(binding, cages, frames[:, source]).mean())


def test_bad_frames_and_cages_are_refused(elephant):
    c, frames, binding, cages = elephant
    with pytest.raises(ValueError, match="frames"):
        seqmorph.fit_to_frames(binding, frames[:, :-1])
    broken = frames.copy()
    broken[3, 7, 1] = np.nan
    with pytest.raises(seqmorph.MeshError, match="frame 3"):
        seqmorph.fit_to_frames(binding, broken)
    with pytest.raises(seqmorph.MeshError, match="no frames"):
        seqmorph.fit_to_frames(binding, frames[:0])
    with pytest.raises(ValueError, match="cages"):
        seqmorph.fit_to_frames(binding, frames, cages=cages[:-1])
    with pytest.raises(ValueError, match="cages"):
        seqmorph.fit_to_frames(binding, frames, cages=cages.astype(str))
    broken = cages.copy()
    broken[4, 2, 0] = np.inf
    with pytest.raises(seqmorph.MeshError, match="cages: frame 4"):
        seqmorph.fit_to_frames(binding, frames, cages=broken)
    # a compatible mesh's binding lies on another mesh's skeleton: it reads no frames
    on_itself = bind_on(binding, c.vertices, c.faces, like=binding)
    with pytest.raises(ValueError, match="cannot read one off frames"):
        seqmorph.fit_to_frames(on_itself, frames)


def test_one_frame_fits_and_the_rest_pose_keeps_its_weights(elephant):
    c, frames, binding, cages = elephant
    one = seqmorph.fit_to_frames(binding, frames[5:6])
    assert np.allclose(one.weights.sum(axis=1), 1.0, atol=1e-9)
    assert error(one, cages[5:6], frames[5:6]).mean() < error(binding, cages[5:6],
                                                               frames[5:6]).mean()
    # the rest pose alone is rebuilt exactly already: nothing to fit
    rest = seqmorph.fit_to_frames(binding, c.vertices[None])
    assert np.abs(rest.weights - binding.weights).max() < 1e-9


# Measured, fitted to samba's first 30 frames: its last 30 0.305 / 4.36 -> 0.201 / 2.39 %
# (mean / max of the bounding-box diagonal).
def test_samba_fitted_to_half_its_dance_plays_the_other_half_closer():
    sequence = seqmorph.io.read_sequence(shared_data("samba"))
    frames = sequence.frames
    rig = seqmorph.load_rig(REPO / "examples" / "rigs" / "samba-0000.json", frames.shape[1])
    binding = seqmorph.bind(frames[0], sequence.faces, rig)
    cages = seqmorph.extract_cages(binding, frames)
    fitted = seqmorph.fit_to_frames(binding, frames[:30], cages=cages[:30])
    diagonal = np.linalg.norm(np.ptp(frames[0], axis=0))
    before = error(binding, cages[30:], frames[30:]) / diagonal
    after = error(fitted, cages[30:], frames[30:]) / diagonal
    assert after.mean() < 0.8 * before.mean()
    assert after.max() < 0.03 < before.max()
