"""Fish at any size: presets, waves in body lengths, bend plane, straightening, fold guidance.

Configuration → pipeline → command line, on the built-in trout and the cetacean test body.
"""

import json

import numpy as np
import pytest

import undulate
from undulate.body.build import bend_plane, read_body
from undulate.body.cetacean import cetacean_mesh
from undulate.cli import main
from undulate.config import validate
from undulate.errors import ConfigError
from undulate.mesh.io.stl import write_stl
from undulate.motion.build import fish_wave
from undulate.motion.wave import trout_wave


def _settings(**sections):
    return validate(sections)


# ------------------------------------------------------------------ configuration
@pytest.mark.parametrize("bad, match", [
    ({"motion": {"preset": "eel"}}, "motion.preset"),
    ({"body": {"bend": "sideways"}}, "body.bend"),
    ({"motion": {"units": "feet"}}, "motion.units"),
    ({"motion": {"preset": "trout", "expression": "0*X"}}, "not both"),
    ({"motion": {"speed": 0}}, "motion.speed"),
    ({"body": {"skeleton": [[0, 0, 0]]}}, "body.skeleton"),
])
def test_bad_settings(bad, match):
    with pytest.raises(ConfigError, match=match):
        validate(bad)


def test_bend_plane_from_preset_or_body():
    assert bend_plane(_settings(motion={"preset": "cetacean"})) == "dorsoventral"
    assert bend_plane(_settings(motion={"preset": "cetacean"}, body={"bend": "lateral"})) \
        == "lateral"
    assert bend_plane(_settings()) is None


# ----------------------------------------------------------------- waves
def test_default_wave_on_the_builtin_trout_is_m1():
    body = undulate.trout_body(triangles=2000)
    assert fish_wave(_settings(), body).expr == trout_wave().expr


def test_default_wave_scales_with_the_body():
    small = undulate.trout_body(triangles=2000)
    big = undulate.trout_body(length=2.5, triangles=2000, fix_point=2.5 * 0.083 / 0.40)
    ws, wb = fish_wave(_settings(), small), fish_wave(_settings(), big)
    u = np.linspace(-0.2, 0.79, 101)[:, None]
    t = np.linspace(0.0, 1.0, 9)[None, :]
    assert np.max(np.abs(ws.f(0.40 * u, t) / 0.40 - wb.f(2.5 * u, t) / 2.5)) <= 1e-14


def test_units_body_for_an_own_expression():
    body = undulate.trout_body(triangles=2000)
    text = "(a*X**2 + b*X)*sin(c*X - 2*pi*t)"
    rel = fish_wave(_settings(motion={"expression": text, "units": "body", "parameters": {
        "a": 0.023 * 0.40, "b": 0.2573, "c": 15 * 0.40}}), body)
    stated = fish_wave(_settings(motion={"expression": text, "parameters": {
        "a": 0.023, "b": 0.2573, "c": 15.0}}), body)
    X = np.linspace(-0.083, 0.317, 201)[:, None]
    t = np.linspace(0.0, 1.0, 9)[None, :]
    for k in range(3):
        a, b = rel.derivative(k)(X, t), stated.derivative(k)(X, t)
        assert np.max(np.abs(a - b)) <= 1e-14 * np.max(np.abs(b))
    # stated units stay metres: the same expression on a 2.5 m body is unchanged
    big = undulate.trout_body(length=2.5, triangles=2000)
    assert fish_wave(_settings(motion={"expression": text, "parameters": {
        "a": 0.023, "b": 0.2573, "c": 15.0}}), big).expr == stated.expr


# ------------------------------------------------------------ command line
@pytest.fixture(scope="module")
def cetacean_stl(tmp_path_factory):
    d = tmp_path_factory.mktemp("cetacean")
    V, F = cetacean_mesh(length=2.5, n_axial=90, n_around=24)
    write_stl(d / "cetacean.stl", V, F)
    return d / "cetacean.stl"


def _config(path, text):
    path.write_text(text)
    return path


def test_cetacean_preset_runs_clean_and_prints_its_figures(cetacean_stl, tmp_path, capsys):
    cfg = _config(tmp_path / "c.toml", f'''
[mesh]
path = "{cetacean_stl}"
axial = "+x"
dorsal = "+z"
[body]
kind = "fish"
fix_point = [0.75, 0.0, 0.0]
[motion]
preset = "cetacean"
speed = 2.5
''')
    assert main(["run", str(cfg), "--frames", "4", "--out", str(tmp_path / "out")]) == 0
    out = capsys.readouterr().out
    assert "wave (cetacean): tail-beat amplitude 0.1" in out
    assert "wavelength 1 L, Strouhal 0.29" in out
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["wave"]["frequency_hz"] == pytest.approx(0.89 * 1.0 + 0.59)
    assert summary["folds_max"] == 0 and summary["fold_places"] == []
    body = read_body(validate({"mesh": {"path": str(cetacean_stl), "axial": "+x",
                                        "dorsal": "+z"},
                               "motion": {"preset": "cetacean"}}))
    assert body.bend_axis == 2


def test_folds_are_named_on_the_terminal(cetacean_stl, tmp_path, capsys):
    # (M1) in metres on a 2.5 m body bent sideways: the flukes fold
    cfg = _config(tmp_path / "m1.toml", f'''
[mesh]
path = "{cetacean_stl}"
axial = "+x"
dorsal = "+z"
[body]
kind = "fish"
bend = "lateral"
[motion]
expression = "(a*X**2 + b*X)*sin(c*X - 2*pi*t)"
parameters = {{a = 0.023, b = 0.2573, c = 15.0}}
''')
    code = main(["run", str(cfg), "--frames", "4", "--out", str(tmp_path / "out"),
                 "--self-intersections", "none"])
    assert code == 10
    cap = capsys.readouterr()
    assert "wavelengths along this body: motion.units" in cap.out
    assert "warning: folds at x/L = " in cap.err
    assert "kappa*w0 reached" in cap.err and "bending radius" in cap.err
    assert "to avoid it: reduce the amplitude to about" in cap.err
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["fold_places"] and all(p["kappa_w0"] >= 1 for p in summary["fold_places"])


def test_straighten_in_the_configuration(tmp_path):
    body = undulate.trout_body(triangles=4000)
    bent = undulate.fish_deformation(body, undulate.trout_wave()).pose(0.25).V
    write_stl(tmp_path / "bent.stl", bent, body.F)
    s = validate({"mesh": {"path": str(tmp_path / "bent.stl"), "axial": "+x", "dorsal": "+z"},
                  "body": {"straighten": True}})
    straight = read_body(s)
    # compare corner by corner in the file's triangle order (vertices are renumbered on
    # reading); fish_body puts the origin at the nose and the volume centroid
    T = straight.V[straight.F]
    T0 = body.V[body.F]
    d = (T - T.reshape(-1, 3).mean(axis=0)) - (T0 - T0.reshape(-1, 3).mean(axis=0))
    assert np.max(np.linalg.norm(d, axis=2)) <= 2e-3 * 0.40
    assert any(n.startswith("midline curvature") for n in straight.notes)
    assert straight.landmarks["tail"][0] == pytest.approx(0.40, rel=1e-3)
