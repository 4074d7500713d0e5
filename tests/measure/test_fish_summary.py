"""A fish run's summary figures: the wave's amplitude, wavelength and Strouhal number; its folds."""

import math

import numpy as np
import pytest

from undulate.body.build import build_body
from undulate.config import validate
from undulate.cycle import frame_times, run_cycle
from undulate.deform.backbone import ArcLengthMap
from undulate.deform.build import build_deformation
from undulate.measure.fish_summary import fold_summary, wave_summary
from undulate.measure.fold_report import SIDE_NAMES
from undulate.motion.fourier import fit_tabulated_wave, write_wave_table
from undulate.motion.presets import get_preset
from undulate.motion.wave import trout_wave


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


def test_a_fitted_wave_is_labelled_and_measured_on_the_moved_tail(tmp_path):
    # (M1) as a table (degree 10 x 1 harmonic, as `undulate fit wave` writes one)
    w, xf, L = trout_wave(), 0.083, 0.40
    X, t = np.meshgrid(np.linspace(-xf, L - xf, 41), np.arange(8) / 8, indexing="ij")
    fit = fit_tabulated_wave(X, t, w.f(X, t), X_lo=-xf, X_hi=L - xf, degree=10, harmonics=1)
    write_wave_table(fit.wave, tmp_path / "trout.table.csv")
    s, body, d = _run({"table": str(tmp_path / "trout.table.csv"), "degree": 10,
                       "harmonics": 1})
    got = wave_summary(body, d, s)
    assert got["preset"] is None and got["line"].startswith("wave (fitted, trout.table.csv): ")
    # the length-corrected tail tip (M3) sweeps less than f at the prone tail (0.21 L)
    tip = [f(ArcLengthMap.build(w.derivative(1), tt, -xf, L - xf, tol=1e-9)(
        np.array([L - xf])), tt)[0] for tt in np.arange(64) / 64 for f in (w.f,)]
    assert got["tail_amplitude_L"] == pytest.approx(0.5 * np.ptp(tip) / L, rel=2e-3)
    assert got["tail_amplitude_L"] < 0.205
    # the measured wavelength, not the trout preset's 1.05 L
    assert got["wavelength_L"] == pytest.approx(2 * math.pi / 15 / L, rel=0.03)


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


def test_a_fold_of_triangles_only_carries_its_creases_prone_angle():
    """A frame whose only fold is one new crease: the place is the crease's, marked
    ``crease_only``, with the edge's prone dihedral angle measured on the body."""
    from dataclasses import replace

    from undulate.mesh.integrity import dihedral_angles, face_normals
    from undulate.mesh.topology import edge_face_table

    s, body, d = _run({})
    r = run_cycle(body, d, frames=4, intersections="none", progress=False)
    _, ef = edge_face_table(body.F)
    prone = np.degrees(dihedral_angles(face_normals(body.V, body.F), ef))
    corners = body.V[body.F[ef]]  # (e, 2, 3, 3): an edge on the tail's right side only
    tail = np.flatnonzero((corners[..., 0].min(axis=(1, 2)) > 0.3)
                          & (corners[..., 1].min(axis=(1, 2)) > 0.0))
    e = tail[int(np.argmax(prone[tail]))]
    m = replace(r.metrics[1], folds=1, fold_faces=np.sort(ef[e]),
                flipped_faces=np.zeros(0, np.int64), crease_face_pairs=ef[e:e + 1])
    places, lines = fold_summary(body, d, [m])
    assert len(places) == 1 and places[0]["crease_only"] and places[0]["mesh_only"]
    assert places[0]["prone_crease_deg"] == pytest.approx(prone[e], rel=1e-9)
    assert places[0]["part"] == "tail" and "only triangles fold" in lines[0]
    flipped = replace(m, flipped_faces=ef[e, :1], crease_face_pairs=np.zeros((0, 2), int))
    again, _ = fold_summary(body, d, [flipped])
    assert not again[0]["crease_only"] and again[0]["prone_crease_deg"] is None


def test_a_place_behind_the_fix_point_is_on_the_body_at_any_length():
    """The part of a place from its ``x/L`` and the fix point's ``x_f / L``, for L != 1 m.

    ``x_f / L`` was divided by ``L`` once more: on the 0.40 m trout (fix point at
    0.21 L) everything ahead of 0.52 L was named the head; on a 0.06 m fish, every place.
    """
    from undulate.body.build import body_length
    from undulate.measure.defects import _fish_side_part

    s, body, d = _run({})
    L, xf = body_length(body)
    assert L == pytest.approx(0.40) and xf == pytest.approx(0.083 / 0.40)
    c = (body.V[body.F].mean(axis=1)[:, 0] - body.landmarks["nose"][0]) / L
    for lo, hi, part in ((0.30, 0.45, "body"), (0.05, 0.15, "head"), (0.90, 0.97, "tail")):
        faces = np.flatnonzero((c > lo) & (c < hi) & (body.V[body.F].mean(axis=1)[:, 1] > 0))
        assert _fish_side_part(body, faces, d.fins).endswith(f"on the {part}"), (lo, part)
