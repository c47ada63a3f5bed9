"""The synthetic characters: closed meshes of different resolution, rigs
that validate, and animations that move every bone rigidly."""
import numpy as np
import pytest

from seqmorph import synthetic


def directed_edges(faces):
    return np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]])


@pytest.fixture(scope="module")
def characters():
    return {name: synthetic.make_character(name) for name in synthetic.CHARACTERS}


def test_characters_are_closed_and_differ(characters):
    counts = set()
    for c in characters.values():
        edges = directed_edges(c.faces)
        # closed and consistently oriented: each directed edge once, its reverse present
        assert len(np.unique(edges, axis=0)) == len(edges)
        assert len(np.unique(np.sort(edges, axis=1), axis=0)) * 2 == len(edges)
        counts.add(len(c.vertices))
        assert np.allclose(c.weights.sum(axis=1), 1)
    assert len(counts) == len(characters)


def test_bones_keep_their_length(characters):
    c = characters["hound"]
    for gait in [g for g, spec in synthetic.GAITS.items() if spec["kind"] == c.kind]:
        _, joints = synthetic.animate(c, gait, 12)
        bones = [(p, j) for j, p in enumerate(c.rig.parents) if p >= 0]
        rest = np.array([np.linalg.norm(c.joints[j] - c.joints[p]) for p, j in bones])
        for frame in joints:
            length = np.array([np.linalg.norm(frame[j] - frame[p]) for p, j in bones])
            assert np.allclose(length, rest, rtol=1e-12)
        assert np.ptp(joints[:, c.rig.index("knee_l")], axis=0).max() > 0.05


def test_unknown_names_are_refused(characters):
    with pytest.raises(ValueError, match="unknown character"):
        synthetic.make_character("unicorn")
    with pytest.raises(ValueError, match="unknown gait"):
        synthetic.animate(characters["tabby"], "moonwalk")
    with pytest.raises(ValueError, match="unknown gait 'slither' for a quadruped"):
        synthetic.animate(characters["tabby"], "slither")
