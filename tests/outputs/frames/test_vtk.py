"""VTK PolyData and collection writers, read back with the independent ``vtk`` library."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh

from undulate.errors import MeshDefectError, OutputError
from undulate.outputs.frames.vtk import write_pvd, write_vtp

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def _read_vtp(path: Path):
    reader = vtk.vtkXMLPolyDataReader()
    reader.SetFileName(str(path))
    reader.Update()
    assert reader.GetErrorCode() == 0
    return reader.GetOutput()


@pytest.fixture
def surface() -> tuple[np.ndarray, np.ndarray, dict[str, np.ndarray]]:
    mesh = trimesh.creation.icosphere(subdivisions=2)
    rng = np.random.default_rng(7)
    V = np.asarray(mesh.vertices) * [0.2, 0.025, 0.04] + rng.normal(
        scale=1e-3, size=(len(mesh.vertices), 3)
    )
    F = np.asarray(mesh.faces)
    data = {
        "displacement": rng.normal(size=V.shape),
        "velocity": rng.normal(size=V.shape) * 1e-7,  # tiny values must survive exactly
        "part": rng.integers(0, 9, size=len(V)).astype(np.int32),
    }
    return V, F, data


def test_vtp_round_trip_is_exact(tmp_path: Path, surface) -> None:
    V, F, data = surface
    path = write_vtp(tmp_path / "frame.vtp", V, F, data)
    poly = _read_vtp(path)
    np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), V)
    assert poly.GetPoints().GetData().GetDataType() == vtk.VTK_DOUBLE
    polys = poly.GetPolys()
    assert polys.GetNumberOfCells() == len(F)
    conn = vtk_to_numpy(polys.GetConnectivityArray())
    offsets = vtk_to_numpy(polys.GetOffsetsArray())
    np.testing.assert_array_equal(conn, F.ravel())
    np.testing.assert_array_equal(offsets, 3 * np.arange(len(F) + 1))
    pd = poly.GetPointData()
    assert pd.GetNumberOfArrays() == 3
    for name, values in data.items():
        arr = pd.GetArray(name)
        assert arr is not None, name
        np.testing.assert_array_equal(vtk_to_numpy(arr), values)
    assert pd.GetArray("displacement").GetNumberOfComponents() == 3
    assert pd.GetArray("part").GetDataType() == vtk.VTK_INT
    assert pd.GetArray("velocity").GetDataType() == vtk.VTK_DOUBLE


def test_vtp_without_point_data_and_with_quads(tmp_path: Path) -> None:
    # A unit square as one quad: VTK computes its area independently.
    V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], dtype=float)
    F = np.array([[0, 1, 2, 3]])
    poly = _read_vtp(write_vtp(tmp_path / "quad.vtp", V, F))
    assert poly.GetNumberOfCells() == 1
    assert poly.GetPointData().GetNumberOfArrays() == 0
    props = vtk.vtkMassProperties()
    tri = vtk.vtkTriangleFilter()
    tri.SetInputData(poly)
    props.SetInputConnection(tri.GetOutputPort())
    props.Update()
    assert props.GetSurfaceArea() == pytest.approx(1.0, abs=1e-15)


def test_vtp_large_labels_become_int64(tmp_path: Path) -> None:
    V = np.zeros((3, 3))
    V[1, 0] = V[2, 1] = 1.0
    labels = np.array([0, 2**40, -(2**35)], dtype=np.int64)
    poly = _read_vtp(write_vtp(tmp_path / "t.vtp", V, [[0, 1, 2]], {"id": labels}))
    arr = poly.GetPointData().GetArray("id")
    np.testing.assert_array_equal(vtk_to_numpy(arr), labels)


@pytest.mark.parametrize(
    ("V", "F", "data", "error"),
    [
        (np.zeros((4, 2)), [[0, 1, 2]], {}, OutputError),
        (np.zeros((4, 3)), [[0, 1, 4]], {}, OutputError),
        (np.zeros((4, 3)), [[0.0, 1.0, 2.0]], {}, OutputError),
        (np.zeros((4, 3)), [[0, 1, 2]], {"v": np.zeros((3, 3))}, OutputError),
        (np.zeros((4, 3)), [[0, 1, 2]], {"": np.zeros(4)}, OutputError),
        (np.zeros((4, 3)), [[0, 1, 2]], {"s": np.array(["a"] * 4)}, OutputError),
        (np.full((4, 3), np.nan), [[0, 1, 2]], {}, MeshDefectError),
        (np.zeros((4, 3)), [[0, 1, 2]], {"v": np.array([0, 1, np.inf, 0])}, MeshDefectError),
    ],
)
def test_vtp_rejects_bad_input(tmp_path: Path, V, F, data, error) -> None:
    with pytest.raises(error):
        write_vtp(tmp_path / "bad.vtp", V, F, data)
    assert list(tmp_path.iterdir()) == []  # nothing left behind


def test_vtp_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="does not exist"):
        write_vtp(tmp_path / "nope" / "a.vtp", np.eye(3), [[0, 1, 2]])


def test_pvd_lists_times_and_files(tmp_path: Path, surface) -> None:
    V, F, data = surface
    (tmp_path / "vtk").mkdir()
    times = [0.0, 0.1, 0.1 + 0.2, 1 / 3]  # repr-exact, not rounded
    entries = []
    for k, t in enumerate(times):
        name = f"vtk/frame_{k:03d}.vtp"
        write_vtp(tmp_path / name, V + k, F, data)
        entries.append((t, name))
    pvd = write_pvd(tmp_path / "cycle.pvd", entries)

    root = ET.parse(pvd).getroot()
    assert root.get("type") == "Collection"
    sets = root.findall("./Collection/DataSet")
    assert [float(s.get("timestep")) for s in sets] == times
    assert [s.get("file") for s in sets] == [e[1] for e in entries]

    # Each listed file is the frame written for that time (vtk has no collection
    # reader in its wheels, so the files are followed by hand).
    for k, s_ in enumerate(sets):
        poly = _read_vtp(pvd.parent / s_.get("file"))
        np.testing.assert_array_equal(vtk_to_numpy(poly.GetPoints().GetData()), V + k)


@pytest.mark.parametrize(
    "entries",
    [
        [],
        [(0.0, "a.vtp"), (0.0, "b.vtp")],
        [(0.1, "a.vtp"), (0.0, "b.vtp")],
        [(float("nan"), "a.vtp")],
        [(0.0, "")],
        [(0.0, "/abs/a.vtp")],
        [(0.0,)],
    ],
)
def test_pvd_rejects_bad_entries(tmp_path: Path, entries) -> None:
    with pytest.raises(OutputError):
        write_pvd(tmp_path / "c.pvd", entries)
    assert not (tmp_path / "c.pvd").exists()


def test_pvd_file_names_are_escaped(tmp_path: Path) -> None:
    pvd = write_pvd(tmp_path / "c.pvd", [(0.5, 'a&b "c".vtp')])
    assert ET.parse(pvd).getroot().find("./Collection/DataSet").get("file") == 'a&b "c".vtp'
