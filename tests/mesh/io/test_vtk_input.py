"""Readers of VTK XML and legacy files, checked against VTK's own readers and writers."""

import itertools

import numpy as np
import pytest
import trimesh

from undulate.errors import MeshReadError
from undulate.mesh.io.formats import read_surface

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray, vtk_to_numpy  # noqa: E402


def _polydata(V, F, parts=None, strips=None):
    """A vtkPolyData of triangles ``F`` (and optional strips), with a ``part`` cell array."""
    pd = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(np.ascontiguousarray(V), deep=True))
    pd.SetPoints(pts)
    cells = vtk.vtkCellArray()
    offsets = np.arange(0, 3 * len(F) + 1, 3)
    cells.SetData(numpy_to_vtkIdTypeArray(offsets.astype(np.int64), deep=True),
                  numpy_to_vtkIdTypeArray(F.ravel().astype(np.int64), deep=True))
    pd.SetPolys(cells)
    if strips is not None:
        s = vtk.vtkCellArray()
        for strip in strips:
            s.InsertNextCell(len(strip), strip)
        pd.SetStrips(s)
    if parts is not None:
        a = numpy_to_vtk(parts.astype(np.int32), deep=True)
        a.SetName("part")
        pd.GetCellData().AddArray(a)
    return pd


def _box():
    tm = trimesh.creation.box(extents=(3.0, 2.0, 1.0))
    return np.asarray(tm.vertices, float), np.asarray(tm.faces, np.int64)


def test_human_vtp_matches_vtk_reader(external):
    human = external / "vtk_Human.vtp"
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(human))
    r.Update()
    pd = r.GetOutput()
    V = vtk_to_numpy(pd.GetPoints().GetData()).astype(float)
    F = vtk_to_numpy(pd.GetPolys().GetConnectivityArray()).reshape(-1, 3)
    s = read_surface(human)
    assert s.format == "VTK XML PolyData"
    assert np.array_equal(s.V, V) and np.array_equal(s.F, F)
    assert s.groups is None  # the file has no integer cell array


@pytest.mark.parametrize(
    "mode,compressor,header,encode",
    [c for c in itertools.product(["ascii", "binary", "appended"], ["none", "zlib", "lzma"],
                                  [32, 64], [True, False])
     if not (c[0] == "ascii" and (c[1] != "none" or c[2] == 64 or not c[3]))
     and not (c[0] == "binary" and not c[3])],
)
def test_vtp_every_encoding_written_by_vtk(tmp_path, mode, compressor, header, encode):
    rng = np.random.default_rng(1)
    V, F = _box()
    V = V + rng.normal(scale=1e-3, size=V.shape)  # values that need every bit
    parts = np.arange(len(F)) % 3 + 5
    w = vtk.vtkXMLPolyDataWriter()
    w.SetInputData(_polydata(V, F, parts))
    fn = tmp_path / "box.vtp"
    w.SetFileName(str(fn))
    {"ascii": w.SetDataModeToAscii, "binary": w.SetDataModeToBinary,
     "appended": w.SetDataModeToAppended}[mode]()
    {"none": w.SetCompressorTypeToNone, "zlib": w.SetCompressorTypeToZLib,
     "lzma": w.SetCompressorTypeToLZMA}[compressor]()
    (w.SetHeaderTypeToUInt32 if header == 32 else w.SetHeaderTypeToUInt64)()
    w.SetEncodeAppendedData(encode)
    w.SetByteOrderToBigEndian() if header == 64 else w.SetByteOrderToLittleEndian()
    assert w.Write() == 1
    s = read_surface(fn)
    if mode == "ascii":  # VTK prints 6+ significant digits
        np.testing.assert_allclose(s.V, V, rtol=1e-5, atol=1e-6 * np.abs(V).max())
    else:
        assert np.array_equal(s.V, V)
    assert np.array_equal(s.F, F)
    assert np.array_equal(s.group_names, ("5", "6", "7"))
    assert np.array_equal(s.groups, parts - 5)


def test_vtp_strips_and_quads_split_like_vtk(tmp_path):
    """Strips give vtkTriangleFilter's triangles and winding; a quad is a fan from corner 0."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0, 2, 0], [1, 2, 0],
                  [2, 0, 0], [2, 1, 0]], float)
    pd = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(V, deep=True))
    pd.SetPoints(pts)
    polys = vtk.vtkCellArray()
    polys.InsertNextCell(4, [1, 6, 7, 3])
    polys.InsertNextCell(3, [0, 1, 2])
    pd.SetPolys(polys)
    strips = vtk.vtkCellArray()
    strips.InsertNextCell(6, [0, 1, 2, 3, 4, 5])
    pd.SetStrips(strips)
    w = vtk.vtkXMLPolyDataWriter()
    w.SetInputData(pd)
    w.SetFileName(str(tmp_path / "s.vtp"))
    w.Write()
    tf = vtk.vtkTriangleFilter()
    tf.SetInputData(pd)
    tf.Update()
    ref = vtk_to_numpy(tf.GetOutput().GetPolys().GetConnectivityArray()).reshape(-1, 3)
    s = read_surface(tmp_path / "s.vtp")

    def canon(F):  # each triangle as the cyclic rotation starting at its smallest index
        k = np.argmin(F, axis=1)
        return sorted(tuple(np.roll(f, -i)) for f, i in zip(F, k, strict=True))

    assert len(s.F) == 2 + 1 + 4
    assert np.array_equal(s.F[:3], [[1, 6, 7], [1, 7, 3], [0, 1, 2]])
    assert canon(s.F[3:]) == canon(ref[-4:])  # the strip: same triangles, same winding


def test_vtu_surface_cells_and_volume_only(tmp_path):
    V, F = _box()
    ug = vtk.vtkUnstructuredGrid()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(V, deep=True))
    ug.SetPoints(pts)
    for f in F:
        ug.InsertNextCell(vtk.VTK_TRIANGLE, 3, [int(i) for i in f])
    ug.InsertNextCell(vtk.VTK_TETRA, 4, [0, 1, 2, 4])  # a volume cell is skipped
    ug.InsertNextCell(vtk.VTK_QUAD, 4, [0, 1, 3, 2])
    w = vtk.vtkXMLUnstructuredGridWriter()
    w.SetInputData(ug)
    w.SetFileName(str(tmp_path / "b.vtu"))
    w.Write()
    s = read_surface(tmp_path / "b.vtu")
    assert np.array_equal(s.V, V)
    assert np.array_equal(s.F[:len(F)], F)
    assert np.array_equal(s.F[len(F):], [[0, 1, 3], [0, 3, 2]])
    tet = vtk.vtkUnstructuredGrid()
    tet.SetPoints(pts)
    tet.InsertNextCell(vtk.VTK_TETRA, 4, [0, 1, 2, 4])
    w.SetInputData(tet)
    w.SetFileName(str(tmp_path / "t.vtu"))
    w.Write()
    with pytest.raises(MeshReadError, match="volume cells only"):
        read_surface(tmp_path / "t.vtu")


@pytest.mark.parametrize("binary,version", [(False, 42), (True, 42), (False, 51), (True, 51)])
def test_legacy_vtk_polydata(tmp_path, binary, version):
    rng = np.random.default_rng(2)
    V, F = _box()
    V = V + rng.normal(scale=1e-3, size=V.shape)
    parts = np.arange(len(F)) % 2
    w = vtk.vtkPolyDataWriter()
    w.SetInputData(_polydata(V, F, parts))
    w.SetFileName(str(tmp_path / "b.vtk"))
    w.SetFileVersion(version)
    (w.SetFileTypeToBinary if binary else w.SetFileTypeToASCII)()
    w.Write()
    s = read_surface(tmp_path / "b.vtk")
    if binary:
        assert np.array_equal(s.V, V)
    else:
        np.testing.assert_allclose(s.V, V, rtol=1e-5, atol=1e-6 * np.abs(V).max())
    assert np.array_equal(s.F, F)
    assert np.array_equal(s.groups, parts)


@pytest.mark.parametrize("binary", [False, True])
def test_legacy_vtk_unstructured_grid(tmp_path, binary):
    V, F = _box()
    ug = vtk.vtkUnstructuredGrid()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(V, deep=True))
    ug.SetPoints(pts)
    for f in F:
        ug.InsertNextCell(vtk.VTK_TRIANGLE, 3, [int(i) for i in f])
    w = vtk.vtkUnstructuredGridWriter()
    w.SetInputData(ug)
    w.SetFileName(str(tmp_path / "u.vtk"))
    (w.SetFileTypeToBinary if binary else w.SetFileTypeToASCII)()
    w.Write()
    s = read_surface(tmp_path / "u.vtk")
    np.testing.assert_allclose(s.V, V, rtol=1e-6, atol=1e-7 * np.abs(V).max())
    assert np.array_equal(s.F, F)


def _vtp_points(tmp_path, compressor, blocks, block, last, nblocks=None):
    import base64

    head = np.array([len(blocks) if nblocks is None else nblocks, block, last]
                    + [len(b) for b in blocks], "<u4").tobytes()
    text = base64.b64encode(head).decode() + base64.b64encode(b"".join(blocks)).decode()
    p = tmp_path / "c.vtp"
    p.write_text(f'<VTKFile type="PolyData" header_type="UInt32" compressor="{compressor}">'
                 '<PolyData><Piece NumberOfPoints="1" NumberOfPolys="0"><Points>'
                 '<DataArray type="Float32" NumberOfComponents="3" format="binary">'
                 f"{text}</DataArray></Points></Piece></PolyData></VTKFile>")
    return p


@pytest.mark.parametrize("compressor, pack", [
    ("vtkZLibDataCompressor", __import__("zlib").compress),
    ("vtkLZMADataCompressor", __import__("lzma").compress),
])
def test_compressed_blocks_inflate_to_their_stated_size_at_most(tmp_path, compressor, pack):
    big = pack(bytes(1 << 24))  # 16 MiB of zeros, stated as 12 bytes
    with pytest.raises(MeshReadError, match="inflates to more than its stated size of 12"):
        read_surface(_vtp_points(tmp_path, compressor, [big], 12, 12))
    with pytest.raises(MeshReadError, match="inflates to 12 bytes, not its stated size of 24"):
        read_surface(_vtp_points(tmp_path, compressor, [pack(bytes(12))], 24, 24))


def test_stated_inflated_sizes_are_capped_before_inflating(tmp_path, monkeypatch):
    import zlib

    from undulate.mesh.io import vtk_input

    z = zlib.compress(bytes(32768))
    p = _vtp_points(tmp_path, "vtkZLibDataCompressor", [z] * 4, 32768, 32768)
    monkeypatch.setattr(vtk_input, "MAX_INFLATED_BYTES", 4 * 32768 - 1)
    with pytest.raises(MeshReadError, match="state 131,072 bytes when inflated, more than "
                                            "the 131,071"):
        read_surface(p)


@pytest.mark.parametrize("cells", [b"POLYGONS 4000000000 4\n3 0 1 2\n",
                                   b"POLYGONS 1 4000000000\n3 0 1 2\n"])
def test_legacy_counts_are_checked_against_the_bytes_that_follow(tmp_path, cells):
    p = tmp_path / "h.vtk"
    p.write_bytes(b"# vtk DataFile Version 3.0\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                  b"0 0 0 1 0 0 0 1 0\n" + cells)
    with pytest.raises(MeshReadError, match="4,000,000,000"):
        read_surface(p)
