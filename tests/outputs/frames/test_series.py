"""The VTK series sink and the cycle frequency, read back with an independent reader."""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest
from vtk.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

from undulate.body.body import Body
from undulate.cycle import run_cycle
from undulate.errors import ConfigError
from undulate.outputs.frames.series import VtpSeries, cycle_frequency, velocity_to_input

F_HZ = 2.5


def _read_vtp(path):
    r = vtkXMLPolyDataReader()
    r.SetFileName(str(path))
    r.Update()
    out = r.GetOutput()
    pd = out.GetPointData()
    arrays = {pd.GetArrayName(i): vtk_to_numpy(pd.GetArray(i))
              for i in range(pd.GetNumberOfArrays())}
    return vtk_to_numpy(out.GetPoints().GetData()), arrays


def test_vtp_frames_hold_input_coordinates_and_si_velocities(tmp_path, body, simple):
    sink = VtpSeries(tmp_path, body, simple, f_hz=F_HZ, frames=4)
    run_cycle(body, simple, frames=4, intersections="none", sink=sink, progress=False)
    pvd = sink.close()
    R = body.frame.R
    for k in range(4):
        t = k / 4
        P, arr = _read_vtp(tmp_path / "frames" / f"frame_{k:04d}.vtp")
        V = simple.pose(t).V
        np.testing.assert_allclose(P, body.frame.to_input(V), rtol=0, atol=1e-9)
        # Displacement in the input's millimetres: 1000 × metres, axes of the input.
        np.testing.assert_allclose(arr["displacement"], 1000.0 * (V - body.V) @ R, atol=1e-9)
        # Velocity: m/s, rotated into the input axes; the closed form of (M2).
        U = F_HZ * simple.velocity(t)
        np.testing.assert_allclose(arr["velocity"], U @ R, rtol=0, atol=1e-12)
        np.testing.assert_allclose(np.linalg.norm(arr["velocity"], axis=1),
                                   np.linalg.norm(U, axis=1), rtol=1e-12, atol=1e-15)
        assert arr["part"].dtype == np.int32 and not arr["part"].any()
    times = [(float(d.get("timestep")), d.get("file")) for d in ET.parse(pvd).iter("DataSet")]
    assert times == [(k / 4 / F_HZ, f"frames/frame_{k:04d}.vtp") for k in range(4)]


def test_vtp_velocity_matches_a_difference_of_the_written_frames(tmp_path, body, simple):
    # Frames 0.0999.., 0.1, 0.1000..1: the velocity array equals the difference of
    # the written displacements, converted from mm per cycle time to m/s.
    from undulate.deform.pose import Pose

    d = 1e-5
    sink = VtpSeries(tmp_path, body, simple, f_hz=F_HZ, frames=3)
    for k, t in enumerate((0.1 - d, 0.1, 0.1 + d)):
        V = simple.pose(t).V
        sink(k, Pose(t=t, V=V, skeleton=V[:2], bend_angle=np.zeros(len(V))), None)
    D = [_read_vtp(tmp_path / "frames" / f"frame_{k:04d}.vtp")[1] for k in range(3)]
    fd = (D[2]["displacement"] - D[0]["displacement"]) / (2 * d) * F_HZ / 1000.0
    np.testing.assert_allclose(D[1]["velocity"], fd, rtol=0, atol=1e-7 * np.abs(fd).max())


def test_human_parts_are_written(tmp_path):
    import trimesh

    from undulate.deform.pose import Deformation, Pose

    m = trimesh.creation.icosphere(subdivisions=1)
    parts = np.arange(len(m.vertices)) % 5
    b = Body(kind="human", V=np.asarray(m.vertices), F=np.asarray(m.faces), vertex_parts=parts)

    class Still(Deformation):
        name = "still"

        def pose(self, t):
            return Pose(t=t, V=b.V, skeleton=b.V[:2], bend_angle=np.zeros(len(b.V)))

        def map_points(self, P, t):
            return np.asarray(P, float).copy()

    sink = VtpSeries(tmp_path, b, Still(), f_hz=2.0, frames=1)
    sink(0, Still().pose(0.0), None)
    _, arr = _read_vtp(tmp_path / "frames" / "frame_0000.vtp")
    np.testing.assert_array_equal(arr["part"], parts)
    assert np.all(arr["velocity"] == 0.0) and np.all(arr["displacement"] == 0.0)


def test_bad_sink_options(tmp_path, body, simple):
    with pytest.raises(ConfigError):
        VtpSeries(tmp_path, body, simple, f_hz=0.0, frames=4)
    assert VtpSeries(tmp_path / "v", body, simple, f_hz=1.0, frames=2).close() is None


def test_frequency_of_a_configuration():
    from undulate.config import validate

    assert cycle_frequency(validate({"motion": {"frequency": 3}}), "fish") == 3.0
    assert cycle_frequency(validate({}), "fish") == 1.0
    assert cycle_frequency(validate({"body": {"kind": "human"}}), "human") == 2.0
    with pytest.raises(ConfigError):
        cycle_frequency(validate({"motion": {"frequency": -1}}), "fish")


def test_velocity_to_input_keeps_metres_per_second(body):
    U = np.array([[1.0, 2.0, 3.0]])
    np.testing.assert_allclose(velocity_to_input(body, U), U @ body.frame.R)
    assert np.linalg.norm(velocity_to_input(body, U)) == pytest.approx(np.linalg.norm(U))
