"""File formats: round trips, every malformed-file case, real data."""
import os
import struct

import numpy as np
import pytest

import seqmorph
from seqmorph import io
from seqmorph.cli import main as cli_main
from seqmorph.io.atomic import atomic_file
from conftest import icosphere, shared_data


@pytest.fixture
def mesh():
    return icosphere(1)


def write_text(path, text):
    path.write_text(text)
    return path


def test_obj_round_trip_is_exact(tmp_path, mesh, rng):
    vertices, faces = mesh
    vertices = vertices + rng.normal(scale=1e-3, size=vertices.shape)
    vertices[:3] = [[1e-300, -1e300, 5e-324], [-0.0, 1 / 3, 2.0 ** 60], [-7e-12, 123456789.0, 0.1]]
    io.write_obj(tmp_path / "m.obj", vertices, faces)
    v, f = io.read_obj(tmp_path / "m.obj")
    np.testing.assert_array_equal(v, vertices)
    np.testing.assert_array_equal(f, faces)
    assert v.dtype == np.float64 and f.dtype == np.int32


def test_obj_polygons_negative_indices_and_slashes(tmp_path):
    path = write_text(tmp_path / "quad.obj", "# comment\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0 1.0\n"
                      "v 0 1 0\nvt 0 0\nvn 0 0 1\ns off\nf 1/1/1 2/1/1 3//1 4\nf -4 -2 -1\n")
    v, f = io.read_obj(path)
    assert v.shape == (4, 3)
    np.testing.assert_array_equal(f, [[0, 1, 2], [0, 2, 3], [0, 2, 3]])


TETRA = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 3 4\nf 2/5/1 4//2 3\n"


@pytest.mark.parametrize("variant", [
    lambda t: t, lambda t: "\ufeff" + t, lambda t: t.replace("\n", "\r\n"),
    lambda t: t.replace("v ", "v\t"), lambda t: t.replace("v 0 0 1", "  v 0 0 1"),
    lambda t: t.replace("f 1 3 4", "\tf 1 3 4"), lambda t: t.replace("v 1 0 0", "v  1 0  0 "),
    lambda t: "# exported\n\n" + t.replace("\nf", "\n# a face\nf"),
])
def test_obj_variants_read_alike(tmp_path, variant):
    """A byte-order mark, CRLF, tabs, indented and spaced lines all read as
    the plain file does (none may be skipped: later indices would point at
    other vertices)."""
    expected = io.read_obj(write_text(tmp_path / "plain.obj", TETRA))
    got = io.read_obj(write_text(tmp_path / "variant.obj", variant(TETRA)))
    np.testing.assert_array_equal(got[0], expected[0])
    np.testing.assert_array_equal(got[1], expected[1])
    assert expected[0].shape == (4, 3) and expected[1].shape == (3, 3)


def test_obj_fast_and_line_by_line_readers_agree_on_a_real_mesh(tmp_path):
    """The horse read whole by numpy, and line by line (one vertex line
    moved after the faces sends it there) give the same mesh."""
    data = shared_data("horse-gallop", "horse-gallop-01.obj")
    fast = io.read_obj(data)
    text = data.read_text()
    slow = io.read_obj(write_text(tmp_path / "slow.obj", text + "v 9 9 9\n"))
    np.testing.assert_array_equal(slow[0][:-1], fast[0])
    np.testing.assert_array_equal(slow[1], fast[1])


def test_every_corner_form_reads_alike_on_both_paths(tmp_path):
    """v, v/vt, v//vn and v/vt/vn corners, mixed within a face and across
    faces, give the same vertex indices read whole and line by line (a
    vertex line after the faces sends a file there)."""
    faces = "f 1/4/2 2//3 3\nf 4 1/1 3/2/1\nf 2/9/9 4//4 3/3/3\n"
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0 0\n" + faces
    fast = io.read_obj(write_text(tmp_path / "fast.obj", text))
    slow = io.read_obj(write_text(tmp_path / "slow.obj", text + "v 9 9 9\n"))
    np.testing.assert_array_equal(fast[1], [[0, 1, 2], [3, 0, 2], [1, 3, 2]])
    np.testing.assert_array_equal(slow[1], fast[1])


def test_frames_sharing_their_faces_get_faces_of_their_own(tmp_path):
    """Frames with the same face lines parse them once, yet each read gives
    its own writable faces: changing one frame's leaves the next read's."""
    first = io.read_obj(write_text(tmp_path / "a.obj", TETRA))[1]
    first[:] = 0
    second = io.read_obj(write_text(tmp_path / "b.obj", TETRA.replace("v 1 0 0", "v 2 0 0")))[1]
    np.testing.assert_array_equal(second, [[0, 1, 2], [0, 2, 3], [1, 3, 2]])


@pytest.mark.parametrize("text, line, message", [
    ("v 0 0 0\nv 1 x 0\n", 2, "not a number"),
    ("v 0 0\n", 1, "needs 3 coordinates"),
    ("v 0 0 nan\n", 1, "NaN or infinite"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", 4, "at least 3 corners"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", 4, "not defined"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", 4, "index 0"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", 4, "not defined"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 three\n", 4, "not an integer"),
])
def test_malformed_obj_names_file_and_line(tmp_path, text, line, message):
    path = write_text(tmp_path / "bad.obj", text)
    with pytest.raises(seqmorph.FormatError, match=message) as info:
        io.read_obj(path)
    assert info.value.line == line and str(info.value).startswith(f"{path}:{line}:")


def test_empty_and_missing_obj(tmp_path):
    with pytest.raises(seqmorph.FormatError, match="no vertices"):
        io.read_obj(write_text(tmp_path / "empty.obj", "# nothing\n"))
    with pytest.raises(seqmorph.FormatError, match="No such file"):
        io.read_obj(tmp_path / "absent.obj")


def test_pc2_round_trip_and_header(tmp_path, rng):
    frames = rng.normal(size=(5, 17, 3))
    io.write_pc2(tmp_path / "a.pc2", frames, start_frame=3.0, sample_rate=0.5)
    data = (tmp_path / "a.pc2").read_bytes()
    assert data[:12] == b"POINTCACHE2\0" and len(data) == 32 + 5 * 17 * 12
    assert struct.unpack_from("<iiffi", data, 12) == (1, 17, 3.0, 0.5, 5)
    cache = io.read_pc2(tmp_path / "a.pc2")
    np.testing.assert_array_equal(cache.frames, frames.astype(np.float32))
    assert (cache.start_frame, cache.sample_rate) == (3.0, 0.5)


def test_mdd_round_trip_is_big_endian(tmp_path, rng):
    frames = rng.normal(size=(4, 9, 3))
    io.write_mdd(tmp_path / "a.mdd", frames, fps=24)
    data = (tmp_path / "a.mdd").read_bytes()
    assert struct.unpack_from(">ii", data) == (4, 9)
    assert struct.unpack_from(">f", data, 8 + 4)[0] == pytest.approx(1 / 24)
    assert struct.unpack_from(">f", data, 8 + 16)[0] == np.float32(frames[0, 0, 0])
    cache = io.read_mdd(tmp_path / "a.mdd")
    np.testing.assert_array_equal(cache.frames, frames.astype(np.float32))
    np.testing.assert_allclose(cache.times, np.arange(4) / 24, rtol=1e-6)


def pc2_bytes(points=2, samples=1, version=1, signature=b"POINTCACHE2\0", payload=None):
    header = struct.pack("<12siiffi", signature, version, points, 0.0, 1.0, samples)
    if payload is None:
        payload = np.zeros(points * samples * 3, "<f4").tobytes()
    return header + payload


@pytest.mark.parametrize("data, offset, message", [
    (pc2_bytes()[:20], 20, "truncated: header"),
    (pc2_bytes(signature=b"POINTCACHE3\0"), 0, "not a PC2 file"),
    (pc2_bytes(version=2), 12, "unsupported PC2 version"),
    (pc2_bytes(points=0), 16, "point count 0"),
    (pc2_bytes(samples=-1, payload=b""), 28, "negative"),
    (pc2_bytes(samples=2, payload=b"\0" * 24), 56, "truncated: 2 samples of 2 points"),
    (pc2_bytes() + b"\0" * 4, 56, "4 bytes after the end"),
    (pc2_bytes(payload=np.array([0, 0, 0, 0, np.nan, 0], "<f4").tobytes()), 48, "NaN"),
])
def test_malformed_pc2_names_byte_offset(tmp_path, data, offset, message):
    path = tmp_path / "bad.pc2"
    path.write_bytes(data)
    with pytest.raises(seqmorph.FormatError, match=message) as info:
        io.read_pc2(path)
    assert info.value.offset == offset and str(path) in str(info.value)


@pytest.mark.parametrize("data, offset, message", [
    (b"\0\0\0", 3, "truncated: header"),
    (struct.pack(">ii", -1, 3), 0, "negative"),
    (struct.pack(">ii", 1, 0), 4, "point count 0"),
    (struct.pack(">ii", 2, 1) + b"\0" * 8 + b"\0" * 12, 28, "truncated"),
    (struct.pack(">ii", 1, 1) + struct.pack(">f", np.inf) + b"\0" * 12, 8, "frame time"),
    (struct.pack(">ii", 1, 1) + b"\0" * 4 + struct.pack(">3f", 0, np.nan, 0), 16, "coordinate"),
])
def test_malformed_mdd_names_byte_offset(tmp_path, data, offset, message):
    path = tmp_path / "bad.mdd"
    path.write_bytes(data)
    with pytest.raises(seqmorph.FormatError, match=message) as info:
        io.read_mdd(path)
    assert info.value.offset == offset


def test_cache_writers_refuse_bad_frames(tmp_path):
    with pytest.raises(ValueError, match="frames: expected shape"):
        io.write_pc2(tmp_path / "x.pc2", np.zeros((3, 3)))
    with pytest.raises(ValueError, match="NaN"):
        io.write_mdd(tmp_path / "x.mdd", np.full((1, 2, 3), np.nan))
    assert not any(tmp_path.iterdir())


def test_failed_write_leaves_the_old_file(tmp_path):
    path = tmp_path / "keep.pc2"
    io.write_pc2(path, np.ones((1, 2, 3)))
    before = path.read_bytes()
    with pytest.raises(ValueError, match="at least one point"):
        io.write_pc2(path, np.zeros((2, 0, 3)))
    with pytest.raises(OSError, match="disk full"):
        with atomic_file(path) as handle:
            handle.write(b"partial")
            raise OSError("disk full")
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["keep.pc2"]


def test_sequence_natural_order_and_connectivity(tmp_path, mesh):
    vertices, faces = mesh
    for i in (1, 2, 10):
        io.write_obj(tmp_path / f"frame-{i}.obj", vertices * i, faces)
    seq = io.read_sequence(tmp_path)
    assert [os.path.basename(p) for p in seq.paths] == ["frame-1.obj", "frame-2.obj", "frame-10.obj"]
    np.testing.assert_allclose(seq.frames[:, 0], vertices[0] * np.array([[1], [2], [10]]))
    glob_seq = io.read_sequence(str(tmp_path / "frame-1*.obj"))
    assert len(glob_seq.paths) == 2

    io.write_obj(tmp_path / "frame-3.obj", vertices, faces[:, ::-1])
    with pytest.raises(seqmorph.MeshError, match="frame-3.obj: faces differ"):
        io.read_sequence(tmp_path)
    io.write_obj(tmp_path / "frame-3.obj", *icosphere(0))
    with pytest.raises(seqmorph.MeshError, match="frame-3.obj: 12 vertices"):
        io.read_sequence(tmp_path)
    with pytest.raises(FileNotFoundError, match="no OBJ files"):
        io.read_sequence(tmp_path / "nothing-*.obj")


def test_write_sequence_is_all_or_nothing(tmp_path, mesh):
    vertices, faces = mesh
    frames = np.stack([vertices, vertices * 2])
    out = tmp_path / "seq"
    paths = io.write_sequence(out, frames, faces)
    assert [os.path.basename(p) for p in paths] == ["frame-0001.obj", "frame-0002.obj"]
    np.testing.assert_array_equal(io.read_sequence(out).frames, frames)
    bad_faces = faces.copy()
    bad_faces[0, 0] = 999
    with pytest.raises(ValueError, match="faces: index out of range"):
        io.write_sequence(out, frames * 3, bad_faces)
    np.testing.assert_array_equal(io.read_sequence(out).frames, frames)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["seq"]


def test_cli_convert_round_trip(tmp_path, mesh, capsys):
    vertices, faces = mesh
    io.write_sequence(tmp_path / "in", np.stack([vertices, vertices + 1]), faces)
    assert cli_main(["convert", str(tmp_path / "in"), str(tmp_path / "c.pc2")]) == 0
    assert cli_main(["convert", str(tmp_path / "c.pc2"), str(tmp_path / "c.mdd")]) == 0
    assert cli_main(["convert", str(tmp_path / "c.mdd"), str(tmp_path / "out"),
                     "--faces", str(tmp_path / "in" / "frame-0001.obj")]) == 0
    seq = io.read_sequence(tmp_path / "out")
    np.testing.assert_allclose(seq.frames[1], vertices + 1, atol=1e-6)
    np.testing.assert_array_equal(seq.faces, faces)
    (tmp_path / "broken.pc2").write_bytes(b"POINT")
    assert cli_main(["convert", str(tmp_path / "broken.pc2"), str(tmp_path / "x.pc2")]) == 1
    assert "truncated" in capsys.readouterr().err


def test_reads_horse_gallop_as_48_frames():
    folder = shared_data("horse-gallop")
    seq = io.read_sequence(folder)
    assert seq.frames.shape == (48, 8431, 3) and seq.faces.shape == (16843, 3)
    assert os.path.basename(seq.paths[0]) == "horse-gallop-01.obj"
    assert os.path.basename(seq.paths[-1]) == "horse-gallop-48.obj"
    assert np.isfinite(seq.frames).all()
    # the gallop moves: consecutive frames differ, the first and last are close
    assert np.abs(seq.frames[1] - seq.frames[0]).max() > 1e-3


def test_writers_refuse_what_could_not_be_read_back(tmp_path):
    """Past float32, a point cache would hold infinities; NaN would make an
    OBJ no reader takes; fps 0 would give NaN frame times (issue 19 item 7)."""
    huge = np.full((1, 2, 3), 1e300)
    for write in (io.write_pc2, io.write_mdd):
        with pytest.raises(ValueError, match="32-bit"):
            write(tmp_path / "huge.cache", huge)
    with pytest.raises(ValueError, match="NaN or infinite"):
        io.write_obj(tmp_path / "nan.obj", np.array([[0, 0, np.nan]] * 3), [[0, 1, 2]])
    for fps in (0, -1, float("nan")):
        with pytest.raises(ValueError, match="fps"):
            io.write_mdd(tmp_path / "zero.mdd", np.zeros((2, 1, 3)), fps=fps)
    with pytest.raises(ValueError, match="sample_rate"):
        io.write_pc2(tmp_path / "rate.pc2", np.zeros((2, 1, 3)), sample_rate=0)
    assert not list(tmp_path.iterdir())  # nothing written, not even a temporary


def test_convert_streams_a_cache_block_by_block(tmp_path, rng, monkeypatch):
    """pc2 -> mdd -> pc2 block by block (blocks far smaller than the file)
    gives the frames back; a NaN deep in the file is found with its offset."""
    from seqmorph.io import pointcache
    monkeypatch.setattr(pointcache, "BLOCK_VALUES", 7)
    frames = rng.normal(size=(5, 11, 3)).astype(np.float32).astype(np.float64)
    io.write_pc2(tmp_path / "a.pc2", frames, start_frame=3, sample_rate=2)
    assert cli_main(["convert", str(tmp_path / "a.pc2"), str(tmp_path / "b.mdd")]) == 0
    assert cli_main(["convert", str(tmp_path / "b.mdd"), str(tmp_path / "c.pc2")]) == 0
    back = io.read_pc2(tmp_path / "c.pc2")
    np.testing.assert_array_equal(back.frames, frames)
    assert (back.start_frame, back.sample_rate) == pytest.approx((3.0, 2.0), rel=1e-6)
    np.testing.assert_allclose(io.read_mdd(tmp_path / "b.mdd").times, (3 + 2 * np.arange(5)) / 25)
    data = bytearray((tmp_path / "a.pc2").read_bytes())
    data[32 + 4 * 100:32 + 4 * 101] = np.float32(np.nan).tobytes()
    (tmp_path / "nan.pc2").write_bytes(bytes(data))
    with pytest.raises(seqmorph.FormatError, match="NaN") as info:
        pointcache.convert_cache(tmp_path / "nan.pc2", tmp_path / "d.mdd")
    assert info.value.offset == 32 + 400 and not (tmp_path / "d.mdd").exists()
