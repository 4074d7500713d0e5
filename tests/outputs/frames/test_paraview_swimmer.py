"""A ParaView series of the built-in swimmer, read back with VTK (an independent reader)."""

import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.cli import main
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.mesh.io.stl import read_stl

vtk = pytest.importorskip("vtk")
from vtk.util.numpy_support import vtk_to_numpy  # noqa: E402


def _read(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    pd = r.GetOutput()
    arrays = {pd.GetPointData().GetArrayName(i): vtk_to_numpy(pd.GetPointData().GetArray(i))
              for i in range(pd.GetPointData().GetNumberOfArrays())}
    return vtk_to_numpy(pd.GetPoints().GetData()), arrays


def test_swimmer_series_has_velocity_and_parts(tmp_path):
    out = tmp_path / "run"
    assert main(["human", "--method", "skin-stretched", "--frames", "4", "--out", str(out),
                 "--formats", "stl,vtp", "--self-intersections", "none"]) == 0
    body = swimmer_body()
    d = skin_stretched_deformation(body)
    pvd = (out / "cycle.pvd").read_text()
    assert pvd.count("<DataSet") == 4 and 'timestep="0.125"' in pvd  # t = 1/4 at 2 Hz
    for k in (1, 3):
        P, arrays = _read(out / "frames" / f"frame_{k:04d}.vtp")
        # the same vertices as the STL frame (float32 there), in the input's coordinates
        tri = read_stl(out / "frames" / f"frame_{k:04d}.stl").triangles
        np.testing.assert_allclose(P[body.F], tri, atol=1e-6)
        np.testing.assert_array_equal(arrays["part"], body.vertex_parts)
        np.testing.assert_allclose(arrays["displacement"], P - body.frame.to_input(body.V),
                                   atol=1e-12)
        # velocity: a central difference of the map itself, 2 Hz, turned into the input axes
        t, h = k / 4, 1e-6
        dV = (d.pose(t + h).V - d.pose(t - h).V) / (2 * h) * 2.0
        expected = dV @ body.frame.R  # body → input axes, metres stay metres
        scale = np.abs(expected).max()
        assert scale > 0.5  # the feet move at metres per second
        np.testing.assert_allclose(arrays["velocity"], expected, atol=1e-6 * scale)
