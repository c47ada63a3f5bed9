"""A MorphSession morphs the same sequences again with other weights: the
same frames as a fresh morph, without performing again when only the shape
weight changed."""
import sys

import numpy as np
import pytest

import seqmorph
from seqmorph import synthetic


@pytest.fixture(scope="module")
def pair_and_gaits():
    tabby, hound = (synthetic.make_character(n) for n in ("tabby", "hound"))
    pair = seqmorph.prepare(tabby.vertices, tabby.faces, tabby.rig, hound.vertices, hound.faces,
                            hound.rig)
    return pair, synthetic.animate(tabby, "walk", 16)[0], synthetic.animate(hound, "gallop", 12)[0]


def test_a_session_gives_what_fresh_morphs_give(pair_and_gaits, monkeypatch):
    pair, walk, gallop = pair_and_gaits
    session = seqmorph.MorphSession(pair, walk, gallop)
    first = session.morph("IV", 0.2, 0.3)
    assert "cage extraction" in first.timings and "motion blending" in first.timings
    module = sys.modules["seqmorph.morph"]
    performed = []
    real = module.perform
    monkeypatch.setattr(module, "perform", lambda *a, **k: performed.append(1) or real(*a, **k))
    for strategy, shape, motion in (("IV", 0.8, 0.3), ("IV", "0:0,1:1", 0.3), ("IV", 0.8, 0.9),
                                    ("II", 0.5, 0.0), ("III", 0.0, "0:1,1:0"), ("I", 0, 0)):
        before = len(performed)
        again = session.morph(strategy, shape, motion)
        if (strategy, motion) == ("IV", 0.3):  # only the shape weight changed: a mix
            assert len(performed) == before
        fresh = seqmorph.morph(pair, walk, gallop, strategy=strategy, shape_weight=shape,
                               motion_weight=motion)
        assert np.allclose(again.frames, fresh.frames) and np.allclose(again.rest, fresh.rest)
    assert "cage extraction" not in session.morph("IV", 0.1, 0.9).timings
