"""Mesh sequence morphing, strategies I-IV, on the synthetic pair whose
ground truth is known; the cache and the CLI."""
import errno
import os
import sys

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic
from seqmorph.cli import main as cli_main
from seqmorph.geometry.kernels import closest_points
from seqmorph.motion.motion import motion_of, perform


def diagonal(v):
    return np.linalg.norm(np.ptp(v, axis=0))


@pytest.fixture(scope="module")
def setup(tmp_path_factory):
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    cache = tmp_path_factory.mktemp("cache")
    pair = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices, hound.faces,
                            hound.rig, cache=cache)
    walk, _ = synthetic.animate(tabby, "walk", 32)
    gallop, _ = synthetic.animate(hound, "gallop", 24)
    return tabby, hound, pair, walk, gallop, cache


def test_strategy_two_goes_from_the_source_to_the_compatible_mesh_smoothly(setup):
    tabby, hound, pair, walk, gallop, _ = setup
    d = diagonal(tabby.vertices)
    zero = seqmorph.morph(pair, walk, strategy="II", shape_weight=0.0)
    assert (np.linalg.norm(zero.frames - walk, axis=2) / d).mean() < 0.01
    # the source's own geometry is its cages played by the weights fitted to its frames,
    # closer to them than the rest weights play them
    fitted = seqmorph.MorphSession(pair, walk).source
    cages = seqmorph.extract_cages(pair.source, walk)
    assert fitted.fitted_from is pair.source
    assert np.allclose(zero.frames, fitted.reconstruct(cages), atol=1e-9)
    assert (np.linalg.norm(zero.frames - walk, axis=2).mean() <
            0.8 * np.linalg.norm(pair.source.reconstruct(cages) - walk, axis=2).mean())
    one = seqmorph.morph(pair, walk, strategy="II", shape_weight=1.0)
    carried = pair.placement.apply(perform(pair.compatible, motion_of(pair.source, walk),
                                           seat_on=pair.target))
    assert np.allclose(one.frames, carried)
    ramp = seqmorph.morph(pair, walk, strategy="II", shape_weight="0:0,1:1")
    assert np.allclose(ramp.frames[0], zero.frames[0]) and np.allclose(ramp.frames[-1],
                                                                         one.frames[-1])
    # no jump between consecutive frames beyond what motion and a steady shape change give
    step = np.linalg.norm(np.diff(ramp.frames, axis=0), axis=2).max()
    motion_step = max(np.linalg.norm(np.diff(f, axis=0), axis=2).max() for f in (zero.frames,
                                                                                one.frames))
    shape_step = np.linalg.norm(one.frames - zero.frames, axis=2).max() / (len(walk) - 1)
    assert step <= 1.05 * (motion_step + shape_step)
    assert np.array_equal(ramp.faces, tabby.faces)


def test_strategy_four_meets_the_sources_and_the_targets_ground_truth(setup):
    tabby, hound, pair, walk, gallop, _ = setup
    d = diagonal(tabby.vertices)
    source = seqmorph.morph(pair, walk, gallop, strategy="IV", shape_weight=0, motion_weight=0)
    assert (np.linalg.norm(source.frames - walk, axis=2) / d).mean() < 0.01
    # fully the target: the tabby's connectivity on the galloping hound, frame by frame
    target = seqmorph.morph(pair, walk, gallop, strategy="IV", shape_weight=1, motion_weight=1)
    assert len(target.frames) == len(gallop)
    # (stood where the tabby stands: pair.placement)
    placed = pair.placement.apply(gallop)
    gaps = np.array([closest_points(f, hound.faces, g).distance
                     for f, g in zip(placed, target.frames)]) / diagonal(hound.vertices)
    # measured: mean 0.07 %, 99th percentile 0.66 %, max 1.3 %
    assert gaps.mean() < 0.005 and np.quantile(gaps, 0.99) < 0.02 and gaps.max() < 0.03


def test_strategies_one_and_three_are_transfer_and_blending(setup):
    tabby, hound, pair, walk, gallop, _ = setup
    one = seqmorph.morph(pair, walk, strategy="I")
    assert np.allclose(one.frames, seqmorph.transfer(pair.source, pair.target, walk))
    assert np.array_equal(one.faces, hound.faces)
    three = seqmorph.morph(pair, walk, gallop, strategy="III", motion_weight=0.3)
    assert np.allclose(three.frames, seqmorph.blend(pair.source, walk, pair.target, gallop, 0.3))
    assert set(three.timings) == {"cage extraction", "motion blending", "transfer"}


def _turned(points, degrees, scale, shift):
    """Points turned about y (the synthetic characters' up), scaled, moved."""
    a = np.radians(degrees)
    turn = np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])
    return scale * np.asarray(points) @ turn.T + shift


@pytest.mark.parametrize("degrees, scale", [(90, 1.0), (-135, 100.0), (180, 0.01)])
def test_a_target_standing_elsewhere_morphs_as_if_it_stood_with_the_source(setup, degrees,
                                                                           scale):
    """II and IV stand the target where the source stands (a turn or another
    place changes nothing; other units are taken for the source's, the hound
    then morphing at the size it has beside the tabby); I performs where the
    target stands, facing its way; the refinement follows both."""
    tabby, hound, pair, walk, gallop, _ = setup
    shift = np.array([3.0, 0.5, -2.0]) * scale
    moved = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig,
                             _turned(hound.vertices, degrees, scale, shift), hound.faces,
                             hound.rig)
    moved_gallop = _turned(gallop, degrees, scale, shift)
    assert abs(moved.placement.degrees - abs(degrees)) < 1.0
    sized, sized_gallop = pair, gallop
    if scale != 1.0:
        units = moved.placement.scale * scale
        assert 0.5 < units < 2  # the hound back at about the tabby's size
        sized_gallop = units * gallop
        sized = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, units * hound.vertices,
                                 hound.faces, hound.rig)
    d = diagonal(tabby.vertices)
    for strategy in ("II", "IV"):
        for refine in (False, True):
            plain, turned = (seqmorph.morph(p, walk, g, strategy=strategy, shape_weight=0.8,
                                            refine=refine)
                             for p, g in ((sized, sized_gallop), (moved, moved_gallop)))
            gap = np.linalg.norm(turned.frames - plain.frames, axis=2).max() / d
            assert gap < 0.005, (strategy, refine, gap)
    for refine in (False, True):
        plain, turned = (seqmorph.morph(p, walk, strategy="I", refine=refine)
                         for p in (pair, moved))
        expected = _turned(plain.frames, degrees, scale, shift)
        gap = np.linalg.norm(turned.frames - expected, axis=2).max() / (scale * d)
        assert gap < 0.005, (refine, gap)


def test_refined_strategies(setup):
    tabby, hound, pair, walk, gallop, _ = setup
    one = seqmorph.morph(pair, walk, strategy="I", refine=True)
    assert np.allclose(one.frames, seqmorph.transfer(pair.source, pair.target, walk, refine=True,
                                                     compatible=pair.compatible.vertices))
    assert "refinement" in one.timings
    # II at shape weight 0 is the source's own frames, at 1 the compatible
    # mesh refined by them: it turns as the source does
    two = seqmorph.morph(pair, walk, strategy="II", shape_weight="0:0,1:1", refine=True)
    assert np.allclose(two.frames[0], walk[0])
    with pytest.raises(ValueError, match="cannot read one off frames"):
        seqmorph.pose_fidelity(pair.source, walk, pair.compatible, two.frames)
    shaped = seqmorph.bind(pair.compatible.vertices, tabby.faces, tabby.rig)
    fidelity = seqmorph.pose_fidelity(pair.source, walk[-1:], shaped, two.frames[-1:])
    assert fidelity.mean < 1.5
    # III is the source's own geometry performing the blend: the refinement's driver itself
    three = [seqmorph.morph(pair, walk, gallop, strategy="III", refine=r) for r in (True, False)]
    assert np.array_equal(three[0].frames, three[1].frames)
    # IV refines the compatible mesh's part
    refined, plain = (seqmorph.morph(pair, walk, gallop, strategy="IV", refine=r)
                      for r in (True, False))
    gap = np.linalg.norm(refined.frames - plain.frames, axis=2) / diagonal(tabby.vertices)
    assert 0 < gap.mean() < 0.01


def test_bindings_and_the_compatible_mesh_are_cached_and_a_damaged_cache_is_rebuilt(setup):
    tabby, hound, pair, walk, gallop, cache = setup
    again = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices, hound.faces,
                             hound.rig, cache=cache)
    assert again.timings == {"MVC": again.timings["MVC"]}  # only G_c's weights in the cage
    assert np.array_equal(again.compatible.vertices, pair.compatible.vertices)
    for new, old in ((again.source, pair.source), (again.target, pair.target)):
        assert np.array_equal(new.weights, old.weights)
        assert np.array_equal(new.cage.faces, old.cage.faces)
    assert np.array_equal(seqmorph.morph(again, walk, gallop).frames,
                          seqmorph.morph(pair, walk, gallop).frames)
    assert len(list(cache.glob("binding-*.npz"))) == 2
    for stored in cache.iterdir():
        stored.write_bytes(b"not numpy")
    rebuilt = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices,
                               hound.faces, hound.rig, cache=cache)
    assert "cross-parameterization" in rebuilt.timings and "skeleton-driven cages" in rebuilt.timings
    assert np.allclose(rebuilt.compatible.vertices, pair.compatible.vertices)


def test_a_binding_file_can_only_name_binding_types(tmp_path, setup):
    from seqmorph.cage.store import load_binding, save_binding
    from seqmorph.io.cache_file import load_entry, save_entry
    pair = setup[2]
    save_binding(tmp_path / "b.npz", pair.source)
    loaded = load_binding(tmp_path / "b.npz")
    assert np.array_equal(loaded.weights, pair.source.weights)
    assert loaded.skeleton.sections.keys() == pair.source.skeleton.sections.keys()
    arrays = load_entry(tmp_path / "b.npz")
    manifest = arrays["manifest"].tobytes().decode()

    def stored_with(text, name):  # an entry with a valid digest: only the manifest decides
        save_entry(tmp_path / name, {**arrays, "manifest": np.frombuffer(text.encode(), np.uint8)})
        return load_binding(tmp_path / name)

    assert stored_with(manifest.replace('"Skeleton"', '"Popen"'), "evil.npz") is None
    assert stored_with(manifest.replace('"fields": {"vertices"', '"fields": {"vertices": 3, '
                                        '"x"', 1), "typed.npz") is None
    assert stored_with('{"format": "seqmorph-binding-3", "binding": ' + '{"list": [' * 50000 +
                       ']}' * 50000 + '}', "deep.npz") is None
    assert load_binding(tmp_path / "absent.npz") is None


def test_a_binding_that_has_performed_saves_without_what_it_derived(tmp_path, setup):
    """Performing another mesh's motion keeps the binding's stretch guard
    and mesh seat with it (factored systems, not arrays: Binding.derived
    and a cached property): saved, the binding is written without them
    and makes them again."""
    from seqmorph.cage.store import load_binding, save_binding
    from seqmorph.motion.seating import own_mesh_seat
    tabby, hound, pair, walk, _, _ = setup
    played = perform(pair.target, motion_of(pair.source, walk[:4]))
    assert own_mesh_seat(pair.target) is not None and "stretch_guard" in vars(pair.target)
    save_binding(tmp_path / "used.npz", pair.target)
    loaded = load_binding(tmp_path / "used.npz")
    assert loaded.derived == {} and "stretch_guard" not in vars(loaded)
    np.testing.assert_allclose(perform(loaded, motion_of(pair.source, walk[:4])), played,
                               atol=1e-12)


def test_a_changed_cache_entry_is_not_used(setup, tmp_path):
    """A compatible mesh shifted in the cache (a valid file, not what
    seqmorph wrote) is built again, not used."""
    tabby, hound, pair, walk, gallop, cache = setup
    entry = next(cache.glob("compatible-*.npz"))
    with np.load(entry) as stored:
        arrays = dict(stored)
    np.savez(entry, vertices=arrays["vertices"] + 0.76, sha256=arrays["sha256"])
    again = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices,
                             hound.faces, hound.rig, cache=cache)
    assert "cross-parameterization" in again.timings
    assert np.allclose(again.compatible.vertices, pair.compatible.vertices)


def test_a_cache_that_cannot_be_written_warns_and_the_morph_goes_on(setup, tmp_path,
                                                                    monkeypatch):
    tabby, hound, pair, walk, gallop, _ = setup
    locked = tmp_path / "locked"
    locked.mkdir()

    def full_disk(*_args, **_kwargs):
        raise OSError(errno.ENOSPC, "No space left on device")

    module = sys.modules["seqmorph.morph"]  # (seqmorph.morph is also the function)
    monkeypatch.setattr(module, "save_entry", full_disk)
    monkeypatch.setattr(module, "save_binding", full_disk)
    with pytest.warns(seqmorph.CacheWarning, match="No space left"):
        made = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices,
                                hound.faces, hound.rig, cache=locked)
    assert np.allclose(seqmorph.morph(made, walk, gallop).frames,
                       seqmorph.morph(pair, walk, gallop).frames)
    assert not list(locked.iterdir())
    monkeypatch.undo()
    if os.geteuid() != 0:  # root writes anywhere
        locked.chmod(0o500)
        with pytest.warns(seqmorph.CacheWarning, match="not written"):
            seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices,
                             hound.faces, hound.rig, cache=locked)


def test_morph_refuses_what_it_cannot_do(setup):
    tabby, hound, pair, walk, gallop, _ = setup
    with pytest.raises(ValueError, match="strategy"):
        seqmorph.morph(pair, walk, strategy="V")
    with pytest.raises(ValueError, match="target_frames"):
        seqmorph.morph(pair, walk, strategy="IV")
    bare = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices, hound.faces,
                            hound.rig, shapes=False)
    with pytest.raises(ValueError, match="shapes=True"):
        seqmorph.morph(bare, walk, strategy="II")
    with pytest.raises(ValueError, match="source_frames"):
        seqmorph.morph(pair, walk[:, :-1], strategy="I")


def test_cli_morph_prints_the_table_four_columns(setup, tmp_path, capsys):
    tabby, hound, pair, walk, gallop, cache = setup
    for name, c, frames in (("tabby", tabby, walk), ("hound", hound, gallop)):
        seqmorph.io.write_obj(tmp_path / f"{name}.obj", c.vertices, c.faces)
        seqmorph.save_rig(tmp_path / f"{name}.json", c.rig)
        seqmorph.io.write_pc2(tmp_path / f"{name}.pc2", frames)
    args = ["morph", "--source-rest", str(tmp_path / "tabby.obj"),
            "--source-rig", str(tmp_path / "tabby.json"),
            "--source-frames", str(tmp_path / "tabby.pc2"),
            "--target-rest", str(tmp_path / "hound.obj"),
            "--target-rig", str(tmp_path / "hound.json"),
            "--target-frames", str(tmp_path / "hound.pc2"),
            "--strategy", "IV", "--shape-weight", "0:0,1:1", "--cache", str(cache),
            "--stats", "--out", str(tmp_path / "morph.pc2")]
    assert cli_main(args) == 0
    printed = capsys.readouterr().out
    # the bindings and the compatible mesh come from the cache the fixture filled
    for column in ("MVC", "cage extraction", "motion blending", "transfer",
                   "shape interpolation"):
        assert column in printed
    assert "skeleton-driven cages" not in printed and "cross-parameterization" not in printed
    assert "representation error of the source over 32 frames" in printed
    expected = seqmorph.morph(pair, walk, gallop, strategy="IV", shape_weight="0:0,1:1")
    written = seqmorph.io.read_pc2(tmp_path / "morph.pc2").frames
    assert np.abs(written - expected.frames).max() < 1e-5 * diagonal(expected.frames[0])
    refined = [a for a in args if a != "--stats"]
    refined[-1] = str(tmp_path / "refined.pc2")
    assert cli_main(refined + ["--refine"]) == 0
    expected = seqmorph.morph(pair, walk, gallop, strategy="IV", shape_weight="0:0,1:1",
                              refine=True)
    written = seqmorph.io.read_pc2(tmp_path / "refined.pc2").frames
    assert np.abs(written - expected.frames).max() < 1e-5 * diagonal(expected.frames[0])
    assert "pose fidelity" not in printed  # strategy IV's output performs a blended motion
    one = [a for a in args if a not in ("IV", "--shape-weight", "0:0,1:1")]
    one[one.index("--strategy") + 1:one.index("--strategy") + 1] = ["I"]
    one[-1] = str(tmp_path / "one.pc2")
    assert cli_main(one) == 0
    fidelity = seqmorph.pose_fidelity(pair.source, walk, pair.target,
                                      seqmorph.morph(pair, walk, strategy="I").frames)
    assert (f"pose fidelity (degrees between the source's joint turns and the output's): mean "
            f"{fidelity.mean:.2f}, max {fidelity.max:.2f}") in capsys.readouterr().out
    no_target = [a for a in args if a not in (str(tmp_path / "hound.pc2"), "--target-frames")]
    no_target[-1] = str(tmp_path / "never.pc2")
    with pytest.raises(SystemExit, match="target-frames"):
        cli_main(no_target)
    assert not (tmp_path / "never.pc2").exists()
