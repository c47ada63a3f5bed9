"""What seqmorph never loses: directory outputs replace only seqmorph's own
outputs, never the user's files or the inputs, swap atomically, clean up
after killed runs, and honour the umask (issue 19, items 1, 2, 13)."""
import os
import pathlib
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from seqmorph import io, synthetic
from seqmorph.cli import main as cli_main
from seqmorph.skeleton.rig import save_rig
from seqmorph.io.atomic import (OUTPUT_MARK, OutputError, atomic_directory, atomic_file,
                                check_output)

REPO = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def tabby_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("tabby")
    tabby = synthetic.make_character("tabby")
    walk, _ = synthetic.animate(tabby, "walk", 4)
    io.write_obj(folder / "rest.obj", tabby.vertices, tabby.faces)
    save_rig(folder / "rig.json", tabby.rig)
    io.write_sequence(folder / "shot", walk, tabby.faces)
    return folder


def test_bind_into_a_folder_of_the_users_files_is_refused_and_deletes_nothing(tabby_files,
                                                                           tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    code = cli_main(["bind", "--rest", str(tabby_files / "rest.obj"), "--rig",
                     str(tabby_files / "rig.json"), "--out", str(tmp_path)])
    assert code == 1
    assert "seqmorph did not make" in capsys.readouterr().err
    assert (tmp_path / "notes.txt").read_text() == "mine"


def test_an_output_holding_the_inputs_is_refused_before_any_work(tabby_files, capsys):
    shot = tabby_files / "shot"
    before = sorted(os.listdir(shot))
    for command in (["transfer", "--source-rest", str(tabby_files / "rest.obj"),
                     "--source-rig", str(tabby_files / "rig.json"),
                     "--source-frames", str(shot),
                     "--target-rest", str(tabby_files / "rest.obj"),
                     "--target-rig", str(tabby_files / "rig.json"), "--out", str(shot)],
                    ["convert", str(shot / "*.obj"), str(shot)],
                    ["convert", str(shot), str(tabby_files)]):
        assert cli_main(command) == 1
        assert "holds the input" in capsys.readouterr().err
    assert sorted(os.listdir(shot)) == before


def test_a_seqmorph_output_is_replaced_but_not_once_the_user_added_to_it(tabby_files, tmp_path,
                                                                      capsys):
    out = tmp_path / "bound"
    arguments = ["bind", "--rest", str(tabby_files / "rest.obj"), "--rig",
                 str(tabby_files / "rig.json"), "--out", str(out)]
    assert cli_main(arguments) == 0
    assert (out / OUTPUT_MARK).exists() and (out / "cage.obj").exists()
    assert cli_main(arguments) == 0  # its own output: replaced
    (out / "render.png").write_bytes(b"mine")
    assert cli_main(arguments) == 1
    assert "render.png" in capsys.readouterr().err
    assert (out / "render.png").read_bytes() == b"mine"
    # an empty folder is fine too
    empty = tmp_path / "empty"
    empty.mkdir()
    io.write_sequence(empty, np.zeros((2, 3, 3)), np.array([[0, 1, 2]]))
    assert len(list(empty.glob("frame-*.obj"))) == 2


def test_check_output_names_missing_and_unwritable_folders(tmp_path):
    with pytest.raises(OutputError, match="does not exist"):
        check_output(tmp_path / "no" / "out.pc2", directory=False)
    with pytest.raises(OutputError, match="is a directory"):
        check_output(tmp_path, directory=False)
    (tmp_path / "file").write_text("x")
    with pytest.raises(OutputError, match="not a directory"):
        check_output(tmp_path / "file", directory=True)
    if os.geteuid() != 0:  # root writes anywhere
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        with pytest.raises(OutputError, match="not writable"):
            check_output(locked / "out.pc2", directory=False)


KILLED_WRITER = """
import sys, time
sys.path.insert(0, {repo!r})
from seqmorph.io.atomic import atomic_directory
with atomic_directory({out!r}) as tmp:
    open(tmp + "/frame-1.obj", "w").write("v 0 0 0\\n")
    print("writing", flush=True)
    time.sleep(60)
"""


def test_a_killed_write_leaves_the_old_output_and_its_leftovers_are_cleaned(tmp_path):
    out = tmp_path / "frames"
    io.write_sequence(out, np.zeros((1, 3, 3)), np.array([[0, 1, 2]]))
    writer = subprocess.Popen([sys.executable, "-c",
                               KILLED_WRITER.format(repo=str(REPO), out=str(out))],
                              stdout=subprocess.PIPE, text=True)
    assert writer.stdout.readline().strip() == "writing"
    writer.send_signal(signal.SIGKILL)
    writer.wait()
    leftovers = [p for p in tmp_path.iterdir() if p.name.startswith(".seqmorph-tmp-")]
    assert leftovers and sorted(p.name for p in out.iterdir()) == [OUTPUT_MARK, "frame-0001.obj"]
    io.write_sequence(out, np.ones((2, 3, 3)), np.array([[0, 1, 2]]))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]
    assert len(list(out.glob("frame-*.obj"))) == 2


def test_the_swap_leaves_an_output_in_place_at_every_instant(tmp_path):
    out = tmp_path / "frames"
    io.write_sequence(out, np.zeros((1, 3, 3)), np.array([[0, 1, 2]]))
    watcher = subprocess.Popen(
        [sys.executable, "-c", f"""
import os, sys, time
end = time.time() + 3
missing = 0
while time.time() < end:
    missing += not os.path.exists({str(out / OUTPUT_MARK)!r})
print(missing)
"""], stdout=subprocess.PIPE, text=True)
    time.sleep(0.2)
    for k in range(60):
        with atomic_directory(out) as tmp:
            open(os.path.join(tmp, f"frame-{k}.obj"), "w").close()
    assert watcher.communicate()[0].strip() == "0"


def test_outputs_get_the_modes_the_umask_gives(tmp_path):
    old = os.umask(0o022)
    try:
        path = tmp_path / "a.pc2"
        io.write_pc2(path, np.zeros((1, 2, 3)))
        assert path.stat().st_mode & 0o777 == 0o644
        path.chmod(0o664)
        io.write_pc2(path, np.ones((1, 2, 3)))
        assert path.stat().st_mode & 0o777 == 0o664  # a replaced file keeps its own mode
        folder = tmp_path / "frames"
        io.write_sequence(folder, np.zeros((1, 3, 3)), np.array([[0, 1, 2]]))
        assert folder.stat().st_mode & 0o777 == 0o755
        assert all(f.stat().st_mode & 0o777 == 0o644 for f in folder.iterdir())
        with atomic_file(tmp_path / "b.bin") as handle:
            handle.write(b"x")
        assert (tmp_path / "b.bin").stat().st_mode & 0o777 == 0o644
    finally:
        os.umask(old)
