"""Cache entries: only intact entries seqmorph wrote are read; nothing
hangs, allocates past the file, or runs code (issue 19, item 9)."""
import os
import threading
import zipfile

import numpy as np

from seqmorph.io.cache_file import load_entry, save_entry


def test_an_entry_reads_back_and_a_changed_one_does_not(tmp_path):
    arrays = {"vertices": np.arange(12.0).reshape(4, 3), "faces": np.array([[0, 1, 2]])}
    save_entry(tmp_path / "e.npz", arrays)
    back = load_entry(tmp_path / "e.npz")
    assert back.keys() == arrays.keys() and all(np.array_equal(back[k], arrays[k]) for k in arrays)
    back["vertices"][0, 0] = 5  # writable, as np.load gives them
    with np.load(tmp_path / "e.npz") as stored:
        changed = dict(stored)
    changed["vertices"] = changed["vertices"] + 0.76
    np.savez(tmp_path / "changed.npz", **changed)
    assert load_entry(tmp_path / "changed.npz") is None
    np.savez(tmp_path / "unsigned.npz", **arrays)  # no digest: not seqmorph's
    assert load_entry(tmp_path / "unsigned.npz") is None


def test_a_tiny_file_declaring_ten_billion_floats_is_not_allocated(tmp_path):
    header = {"descr": "<f8", "fortran_order": False, "shape": (10**10,)}
    with zipfile.ZipFile(tmp_path / "huge.npz", "w") as archive:
        with archive.open("vertices.npy", "w") as member:
            np.lib.format.write_array_header_1_0(member, header)
            member.write(b"\0" * 64)
    assert load_entry(tmp_path / "huge.npz") is None


def test_a_fifo_or_a_folder_is_not_waited_on(tmp_path):
    os.mkfifo(tmp_path / "fifo.npz")
    os.symlink(tmp_path / "fifo.npz", tmp_path / "link.npz")
    results = []
    reader = threading.Thread(target=lambda: results.extend(
        load_entry(tmp_path / name) for name in ("fifo.npz", "link.npz", ".")))
    reader.start()
    reader.join(timeout=10)
    assert not reader.is_alive() and results == [None, None, None]


def test_damaged_entries_read_as_absent(tmp_path):
    save_entry(tmp_path / "e.npz", {"a": np.ones(3)})
    data = (tmp_path / "e.npz").read_bytes()
    for cut in (0, 10, len(data) // 2, len(data) - 1):
        (tmp_path / "cut.npz").write_bytes(data[:cut])
        assert load_entry(tmp_path / "cut.npz") is None
    assert load_entry(tmp_path / "absent.npz") is None
