"""STL reading, exact deduplication and atomic writing (METHODS §0)."""

from pathlib import Path

import numpy as np
import pytest
import trimesh
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from undulate.errors import MeshReadError, OutputError
from undulate.mesh.io.stl import RECORD_DTYPE, deduplicate, read_stl, write_stl

SWIMMER = (Path(__file__).resolve().parents[3] / "src" / "undulate" / "data" / "swimmer-female"
           / "female_streamline.stl")
needs_swimmer = pytest.mark.skipif(not SWIMMER.exists(), reason="reference swimmer not available")


def records(path):
    return np.frombuffer(Path(path).read_bytes(), dtype=RECORD_DTYPE, offset=84)


@pytest.fixture(scope="module")
def sphere():
    m = trimesh.creation.icosphere(subdivisions=2, radius=0.3)
    return np.asarray(m.vertices), np.asarray(m.faces, dtype=np.int64)


@needs_swimmer
def test_swimmer_dedup_counts_and_exact_reconstruction():
    data = read_stl(SWIMMER)
    assert data.binary and data.n_triangles == 24812  # figures of the data README
    V, F = deduplicate(data.triangles)
    assert len(V) == 12408
    assert 3 * len(F) / len(V) == pytest.approx(6.0, abs=0.01)  # paper §4.1: factor ~6-8
    assert F.dtype == np.int64 and F.shape == (24812, 3)
    assert np.array_equal(V[F], data.triangles)
    # all vertices distinct
    assert len(np.unique(V, axis=0)) == len(V)


@needs_swimmer
def test_swimmer_round_trip_is_bit_exact(tmp_path):
    V, F = deduplicate(read_stl(SWIMMER).triangles)
    out = write_stl(tmp_path / "copy.stl", V, F)
    a, b = records(SWIMMER), records(out)
    assert a["vertices"].tobytes() == b["vertices"].tobytes()
    assert out.stat().st_size == SWIMMER.stat().st_size
    # written normals: unit and equal to an independent computation on the float32 corners
    tri32 = a["vertices"].astype(np.float64)
    expect = trimesh.triangles.normals(tri32)[0]
    assert np.allclose(b["normal"], expect, atol=1e-6)


def test_ascii_read_equals_binary_read(tmp_path, sphere):
    V, F = sphere
    pb = write_stl(tmp_path / "b.stl", V, F)
    pa = write_stl(tmp_path / "a.stl", V, F, binary=False, header="ball")
    b, a = read_stl(pb), read_stl(pa)
    assert b.binary and not a.binary and a.header == b"ball"
    assert np.array_equal(a.triangles.astype(np.float32), b.triangles.astype(np.float32))
    assert np.allclose(a.normals, b.normals, atol=1e-7)
    Va, Fa = deduplicate(a.triangles)
    Vb, Fb = deduplicate(b.triangles)
    assert np.array_equal(Fa, Fb) and len(Va) == len(V)


def test_ascii_reader_accepts_upper_case_and_several_solids(tmp_path, sphere):
    V, F = sphere
    text = write_stl(tmp_path / "a.stl", V, F[:4], binary=False).read_text()
    lines = text.splitlines()
    body = [ln.upper() for ln in lines[1:-1]]
    two = "\n".join(["solid one", *body[:14], "endsolid one", "solid two", *body[14:],
                     "endsolid two"])
    (tmp_path / "two.stl").write_text(two + "\n")
    got = read_stl(tmp_path / "two.stl")
    assert np.array_equal(got.triangles, read_stl(tmp_path / "a.stl").triangles)


def test_binary_file_whose_header_starts_with_solid(tmp_path, sphere):
    V, F = sphere
    p = write_stl(tmp_path / "s.stl", V, F, header=b"solid but binary")
    data = read_stl(p)
    assert data.binary and data.header.startswith(b"solid but binary")
    assert np.array_equal(data.triangles, V.astype(np.float32).astype(np.float64)[F])


def test_dedup_merges_signed_zero_and_keeps_first_appearance_order():
    T = np.array([[[0.0, 0, 0], [1, 0, 0], [0, 1, 0]], [[-0.0, 0, 0], [0, 1, 0], [0, 0, 1]]])
    V, F = deduplicate(T)
    assert len(V) == 4
    assert np.array_equal(F, [[0, 1, 2], [0, 2, 3]])
    assert np.array_equal(V[F], T)  # -0.0 == 0.0


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.integers(0, 7), min_size=3, max_size=60).filter(lambda x: len(x) % 3 == 0),
       st.integers(0, 2**31))
def test_dedup_reproduces_any_soup(idx, seed):
    pool = np.random.default_rng(seed).normal(size=(8, 3))
    T = pool[np.array(idx)].reshape(-1, 3, 3)
    V, F = deduplicate(T)
    assert np.array_equal(V[F], T)
    assert len(V) == len(set(idx))


def test_missing_empty_and_folder_errors_name_the_file(tmp_path):
    with pytest.raises(MeshReadError, match="nope.stl.*no such file"):
        read_stl(tmp_path / "nope.stl")
    (tmp_path / "empty.stl").write_bytes(b"")
    with pytest.raises(MeshReadError, match="empty.stl.*empty"):
        read_stl(tmp_path / "empty.stl")
    with pytest.raises(MeshReadError, match="folder"):
        read_stl(tmp_path)


def test_truncated_and_wrong_count_binary(tmp_path, sphere):
    V, F = sphere
    raw = write_stl(tmp_path / "ok.stl", V, F).read_bytes()
    m = len(F)
    (tmp_path / "cut.stl").write_bytes(raw[:-7])
    with pytest.raises(MeshReadError) as err:
        read_stl(tmp_path / "cut.stl")
    msg = str(err.value)
    assert "cut.stl" in msg and str(m) in msg and str(len(raw) - 7) in msg
    wrong = bytearray(raw)
    wrong[80:84] = np.uint32(m + 3).tobytes()
    (tmp_path / "count.stl").write_bytes(bytes(wrong))
    with pytest.raises(MeshReadError) as err:
        read_stl(tmp_path / "count.stl")
    msg = str(err.value)
    assert "count.stl" in msg and str(m + 3) in msg and str(84 + 50 * (m + 3)) in msg
    (tmp_path / "short.stl").write_bytes(b"\x00" * 40)
    with pytest.raises(MeshReadError, match="short.stl.*84-byte"):
        read_stl(tmp_path / "short.stl")


def test_zero_triangles(tmp_path):
    (tmp_path / "z.stl").write_bytes(b"\x00" * 84)
    with pytest.raises(MeshReadError, match="z.stl.*zero triangles"):
        read_stl(tmp_path / "z.stl")
    (tmp_path / "za.stl").write_text("solid nothing\nendsolid nothing\n")
    with pytest.raises(MeshReadError, match="za.stl.*zero triangles"):
        read_stl(tmp_path / "za.stl")


@pytest.mark.parametrize(
    ("line_no", "replacement", "needle"),
    [
        (5, "  vertex 1.0 oops 2.0", "not a number"),
        (4, "  vertex 1 2", "expected 'vertex x y z'"),
        (3, " outer hoop", "expected 'outer loop'"),
        (8, " endloop", "expected 'endfacet'"),
        (7, " endloop now", "expected 'endloop' alone"),
    ],
)
def test_ascii_syntax_errors_give_the_line(tmp_path, sphere, line_no, replacement, needle):
    V, F = sphere
    lines = write_stl(tmp_path / "a.stl", V, F[:3], binary=False).read_text().splitlines()
    lines[line_no - 1] = replacement
    bad = tmp_path / "bad.stl"
    bad.write_text("\n".join(lines) + "\n")
    with pytest.raises(MeshReadError, match=rf"bad.stl: line {line_no}: .*({needle})"):
        read_stl(bad)


def test_ascii_truncated(tmp_path, sphere):
    V, F = sphere
    lines = write_stl(tmp_path / "a.stl", V, F[:3], binary=False).read_text().splitlines()
    (tmp_path / "t.stl").write_text("\n".join(lines[:10]) + "\n")
    with pytest.raises(MeshReadError, match="t.stl: line 10: .*endsolid"):
        read_stl(tmp_path / "t.stl")


def test_write_refuses_protected_input_and_is_atomic(tmp_path, sphere):
    V, F = sphere
    src = write_stl(tmp_path / "in.stl", V, F)
    before = src.read_bytes()
    with pytest.raises(OutputError, match="in.stl"):
        write_stl(tmp_path / "." / "in.stl", V, F[:5], protect=[src])
    assert src.read_bytes() == before
    # replacing another existing file leaves no temporary behind
    dst = tmp_path / "out.stl"
    dst.write_bytes(b"old")
    write_stl(dst, V, F[:5])
    assert read_stl(dst).n_triangles == 5
    assert sorted(p.name for p in tmp_path.iterdir()) == ["in.stl", "out.stl"]
    with pytest.raises(OutputError, match="does not exist"):
        write_stl(tmp_path / "no" / "x.stl", V, F)
    with pytest.raises(OutputError, match="header"):
        write_stl(tmp_path / "h.stl", V, F, header=b"x" * 81)


@pytest.mark.parametrize("index_dtype,block", [(np.int32, None), (np.int64, None),
                                               (np.int32, 64)])
def test_compiled_binary_writer_bytes_equal_the_numpy_record_layout(tmp_path, monkeypatch,
                                                                    index_dtype, block):
    """The records the compiled pass streams are the numpy record layout byte for byte.

    In one block or many; the numpy side is :data:`RECORD_DTYPE` filled with
    :func:`stl_normals` and the float32 corners.
    """
    from undulate.mesh.io import stl, stl_nb
    from undulate.mesh.io.stl import RECORD_DTYPE, stl_normals, write_stl

    if block is not None:  # 1001 faces: 15 full blocks and an odd tail of 41
        monkeypatch.setattr(stl, "RECORD_BLOCK", block)
    calls = []
    kernel = stl_nb.stl_records
    monkeypatch.setattr(stl_nb, "stl_records", lambda *a: calls.append(len(a[1])) or kernel(*a))

    rng = np.random.default_rng(5)
    V = rng.normal(size=(300, 3)) * 1e-1 + 7.0
    F = rng.integers(0, 300, size=(1001, 3)).astype(index_dtype)  # odd count: odd offsets
    F[:5] = F[:5, :1]  # zero-area faces: zero normals
    V[F[7, 1]] = V[F[7, 0]]
    path = write_stl(tmp_path / "a.stl", V, F, header=b"hdr")
    V32 = V.astype(np.float32)
    rec = np.zeros(len(F), dtype=RECORD_DTYPE)
    rec["normal"] = stl_normals(V32, F)
    rec["vertices"] = V32[F]
    head = b"hdr".ljust(80, b"\0") + np.uint32(len(F)).astype("<u4").tobytes()
    assert path.read_bytes() == head + rec.tobytes()
    assert sum(calls) == len(F)  # every record came from the compiled pass
    assert not np.any(rec["normal"][:5])
    bad = F.copy()
    bad[500, 2] = 300
    with pytest.raises(ValueError, match="outside"):
        write_stl(tmp_path / "b.stl", V, bad)
    bad[500, 2] = -1
    with pytest.raises(ValueError, match="outside"):
        write_stl(tmp_path / "b.stl", V, bad)
    assert not (tmp_path / "b.stl").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.stl"]  # no temporary left
