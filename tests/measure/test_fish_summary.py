"""A fish run's summary figures: the wave's amplitude, wavelength and Strouhal number; its folds."""

import math

import numpy as np
import pytest

from undulate.body.build import build_body
from undulate.config import validate
from undulate.cycle import frame_times, run_cycle
from undulate.deform.build import build_deformation
from undulate.measure.fish_summary import fold_summary, wave_summary
from undulate.measure.fold_report import SIDE_NAMES
from undulate.motion.presets import get_preset


def _run(motion):
    s = validate({"body": {"triangles": 2000}, "motion": motion})
    body = build_body(s)
    return s, body, build_deformation(body, s)


def test_a_preset_reports_its_published_wavelength_and_the_strouhal_number_at_a_speed():
    s, body, d = _run({"speed": 0.5})
    w = wave_summary(body, d, s)
    trout = get_preset("trout")
    assert w["preset"] == "trout" and w["wavelength_L"] == trout.wavelength == 2 * math.pi / 6
    assert w["tail_amplitude_L"] == pytest.approx(0.21, abs=5e-3)  # (M1): 0.21 L at the tail
    # Bainbridge: f = (4/3) U/L + 4/3 = 3 Hz for 0.5 m/s on the 0.40 m trout; St = f 2A / U
    assert w["frequency_hz"] == pytest.approx(3.0, rel=1e-14)
    assert w["strouhal"] == pytest.approx(3.0 * 2 * w["tail_amplitude_L"] * 0.40 / 0.5, rel=1e-14)
    assert "Strouhal 1.01 at U = 0.5 m/s and f = 3 Hz" in w["line"]
    s, body, d = _run({})
    assert wave_summary(body, d, s)["strouhal"] is None


def test_an_own_wave_in_metres_is_measured_and_flagged():
    s, body, d = _run({"parameters": {"b": 1.2}})
    w = wave_summary(body, d, s)
    assert w["preset"] is None and w["wavelength_L"] == pytest.approx(2 * math.pi / 6, rel=1e-9)
    assert w["tail_amplitude_L"] > 0.3 and "in metres as stated" in w["line"]


def test_fold_places_are_where_kappa_w0_reaches_one():
    s, body, d = _run({})
    r = run_cycle(body, d, frames=4, intersections="none", progress=False)
    assert fold_summary(body, d, r.metrics) == ([], [])
    s, body, d = _run({"parameters": {"b": 0.6, "c": 30.0}})  # a tight bend near the head
    r = run_cycle(body, d, frames=4, intersections="none", progress=False)
    assert max(m.folds for m in r.metrics) > 0
    places, lines = fold_summary(body, d, r.metrics)
    assert places and len(lines) >= len(places)
    for p in places:
        assert 0.0 <= p["x_lo"] <= p["x_hi"] <= 1.0 and p["kappa_w0"] >= 1.0
        assert p["side"] in SIDE_NAMES.values() and p["vertices"] >= 1
        assert set(p["times"]) <= set(frame_times(4))
    worst = max(float(np.max(d.fold_kw(t))) for t in frame_times(4))
    assert max(p["kappa_w0"] for p in places) == worst
