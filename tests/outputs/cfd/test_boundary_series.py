"""The OpenFOAM boundary-data sink: a closed cycle of the body's points, or of given points."""

from __future__ import annotations

import numpy as np
import pytest

from undulate.cycle import run_cycle
from undulate.errors import ConfigError, OutputError
from undulate.outputs.cfd.boundary_series import FoamSeries

F_HZ = 2.5


def _read_list(path):
    text = path.read_text()
    n = int(text.split("\n", 1)[0])
    body = text[text.index("(") + 1: text.rindex(")")].replace("(", " ").replace(")", " ")
    return np.array(body.split(), dtype=float).reshape(n, 3)


def test_foam_series_writes_a_closed_cycle(tmp_path, body, simple):
    case = tmp_path / "case"
    sink = FoamSeries(case, "fish", body, simple, f_hz=F_HZ, frames=4)
    run_cycle(body, simple, frames=4, intersections="none", sink=sink, progress=False)
    written = sink.close()
    data = case / "constant" / "boundaryData" / "fish"
    P = _read_list(data / "points")
    np.testing.assert_array_equal(P, body.frame.to_input(body.V))
    names = ["0", "0.1", "0.2", "0.3", "0.4"]  # t = k/4 at 2.5 Hz, closed by τ = 1/f
    assert sorted(p.name for p in data.iterdir() if p.is_dir()) == names
    for k, name in enumerate(names):
        D = _read_list(data / name / "pointDisplacement")
        V = simple.pose((k % 4) / 4).V
        np.testing.assert_allclose(P + D, body.frame.to_input(V), rtol=0, atol=1e-9)
    assert (case / "constant" / "dynamicMeshDict") in written
    control = (case / "system" / "controlDict").read_text()
    assert "endTime         0.4;" in control and "deltaT          0.1;" in control


def test_foam_series_moves_given_points(tmp_path, body, simple):
    rng = np.random.default_rng(3)
    P0 = body.V[rng.choice(body.n_vertices, 50, replace=False)] * 1.01  # off the surface
    P_in = body.frame.to_input(P0)
    sink = FoamSeries(tmp_path, "fish", body, simple, f_hz=1.0, frames=10, points=P_in)
    for t in (0.0, 0.1):
        sink.write_time(t)
    sink.close()
    D = _read_list(tmp_path / "constant" / "boundaryData" / "fish" / "0.1" / "pointDisplacement")
    expected = body.frame.to_input(simple.map_points(body.frame.to_body(P_in), 0.1)) - P_in
    np.testing.assert_allclose(D, expected, rtol=0, atol=1e-9)


def test_bad_sink_options(tmp_path, body, simple):
    with pytest.raises(ConfigError):
        FoamSeries(tmp_path, "fish", body, simple, f_hz=1.0, frames=0)
    sink = FoamSeries(tmp_path / "c", "fish", body, simple, f_hz=1.0, frames=4)
    sink.write_time(0.0)
    with pytest.raises(OutputError, match="at least two"):
        sink.close()
