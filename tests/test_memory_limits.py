"""Work that would not fit in memory is refused before it is allocated,
saying how much it needs and what to do (issue 19 item 10); the CLI turns
an out-of-memory into an error line, not a traceback."""
import numpy as np
import pytest

import seqmorph
from seqmorph import io, synthetic
from seqmorph.cli import main as cli_main
from seqmorph.motion.timewarp import timewarp


@pytest.fixture
def little_memory(monkeypatch):
    monkeypatch.setattr("seqmorph._memory.available_bytes", lambda: 10_000)


def test_large_work_is_refused_with_its_size(little_memory, tmp_path):
    with pytest.raises(seqmorph.SizeError, match=r"deforming 1000 points over 2 frames needs "
                                                 r"48 kB, more than the 10 kB"):
        seqmorph.cage_deform(np.full((1000, 4), 0.25), np.zeros((2, 4, 3)))
    tabby = synthetic.make_character("tabby")
    walk, _ = synthetic.animate(tabby, "walk", 20)
    joints = walk[:, :len(tabby.rig)]  # any (F, J, 3) will do: the size is refused first
    with pytest.raises(seqmorph.SizeError, match="time warping 20 x 20 frames .* shorten"):
        timewarp(joints, joints, tabby.rig)
    with pytest.MonkeyPatch.context() as plenty:
        plenty.setattr("seqmorph._memory.available_bytes", lambda: None)
        io.write_pc2(tmp_path / "a.pc2", np.zeros((100, 10, 3)))
    with pytest.raises(seqmorph.SizeError, match="a.pc2: 100 frames of 10 points"):
        io.read_pc2(tmp_path / "a.pc2")


def test_the_cli_reports_running_out_of_memory(monkeypatch, tmp_path, capsys):
    def exhausted(*_args, **_kwargs):
        raise MemoryError

    monkeypatch.setattr("seqmorph.io.read_obj", exhausted)
    assert cli_main(["bind", "--rest", "x.obj", "--rig", "x.json", "--out",
                     str(tmp_path / "out")]) == 1
    assert "out of memory" in capsys.readouterr().err
