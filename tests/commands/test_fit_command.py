"""``undulate fit kick|wave``: the written configurations run and reproduce the motion."""

import tomllib

import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.body.trout import trout_body
from undulate.cli import main
from undulate.config import load_config, validate
from undulate.deform.backbone import ArcLengthMap
from undulate.deform.build import human_deformation
from undulate.deform.fish.fish import fish_deformation
from undulate.deform.human.chain import prone_pivots, rigid_deformation
from undulate.errors import ConfigError
from undulate.motion.build import fish_wave
from undulate.motion.fit_kick import MARKERS
from undulate.motion.fourier import TabulatedWave
from undulate.motion.kick import DolphinKick, kick_from_table
from undulate.motion.wave import trout_wave


@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


def true_kick():
    """The built-in kick with a second harmonic of 30 % (40 deg on) and a heave harmonic."""
    d = DolphinKick()
    kw = {n: (getattr(d, n)[0], [getattr(d, n)[1], 0.3 * getattr(d, n)[1]],
              [getattr(d, n)[2], getattr(d, n)[2] + 40.0]) for n in ("torso", "hip", "knee",
                                                                   "ankle")}
    return DolphinKick(heave_amplitude=[0.035, 0.006], heave_phase=[0.0, 70.0], **kw)


def write_markers(path, kick, prone, *, noise=1e-3, jump=False):
    """Markers (mm) of ``kick`` on the prone pivots, 100 frames per second over 2 s."""
    rng = np.random.default_rng(5)
    tau = np.arange(200) / 100.0
    rows = ["t," + ",".join(f"{n}_{a}" for n in MARKERS for a in ("x", "z"))]
    for k, tt in enumerate(tau):
        pv = kick.pivots(kick.frequency * tt, prone)[:, [0, 2]]
        pv = pv * [-1.0, 1.0] + [1.1 * tt, -1.2] + noise * rng.standard_normal(pv.shape)
        if jump and k == 120:
            pv[4, 1] += 0.3
        cells = [] if k % 37 else ["" for _ in range(2)]  # a missing fingertip now and then
        cells += [f"{1e3 * v:.4f}" for v in pv.reshape(-1)[len(cells):]]
        rows.append(f"{tt:.4f}," + ",".join(cells))
    path.write_text("\n".join(rows) + "\n")
    return path


def test_fit_kick_writes_a_config_that_reproduces_the_motion(tmp_path, swimmer, capsys):
    prone = prone_pivots(swimmer)
    true = true_kick()
    csv = write_markers(tmp_path / "markers.csv", true, prone)
    out, plot = tmp_path / "kick.toml", tmp_path / "kick.png"
    assert main(["fit", "kick", str(csv), "--unit", "mm", "--out", str(out),
                 "--plot", str(plot)]) == 0
    text = capsys.readouterr().out
    assert "knee" in text and "deg" in text and plot.stat().st_size > 10_000
    settings = load_config(out)
    fitted = human_deformation(swimmer, validate({**tomllib.loads(out.read_text()),
                                                  "method": {"name": "rigid"}}))
    ref = rigid_deformation(swimmer, true)
    # 1 mm marker noise: about 0.2 deg per joint, a few mm at the toes (bound 10 mm)
    d = max(np.linalg.norm(fitted.pose(t).V - ref.pose(t).V, axis=1).max()
            for t in np.arange(16) / 16)
    assert d < 0.010
    k = kick_from_table(settings.kick)
    assert len(k.knee[1]) == 2 and k.frequency == pytest.approx(2.0, rel=2e-3)
    # and it runs as a configuration of `undulate human`
    code = main(["human", "--config", str(out), "--method", "rigid", "--frames", "2",
                 "--self-intersections", "none", "--out", str(tmp_path / "run")])
    assert code in (0, 10)  # 10: the rigid chain folds at the joints (METHODS §3.1)
    assert (tmp_path / "run" / "metrics.csv").is_file()


def test_fit_kick_refuses_a_jumping_marker(tmp_path, swimmer, capsys):
    csv = write_markers(tmp_path / "m.csv", true_kick(), prone_pivots(swimmer), jump=True)
    assert main(["fit", "kick", str(csv), "--unit", "mm", "--out", str(tmp_path / "k.toml")]) == 7
    assert "marker ankle jumps" in capsys.readouterr().err
    assert not (tmp_path / "k.toml").exists()


def test_single_sinusoid_config_keeps_its_meaning(swimmer):
    # The [kick] numbers of examples/swimmer.toml (one sinusoid each) and the same as
    # one-element lists move the body exactly as the built-in kick.
    table = {"frequency": 2.0, "shoulder_heave": {"amplitude": 0.035, "phase": 0.0},
             "torso": {"mean": 0.0, "amplitude": 5.3, "phase": 280.0},
             "hip": {"mean": 5.0, "amplitude": 17.9, "phase": 217.0},
             "knee": {"mean": 30.0, "amplitude": 31.8, "phase": 116.0},
             "ankle": {"mean": 0.0, "amplitude": 15.3, "phase": 325.0},
             "arms": {"mean": 0.0, "amplitude": 0.0, "phase": 0.0}}
    lists = {k: ({kk: ([v] if kk in ("amplitude", "phase") else v) for kk, v in t.items()}
                 if isinstance(t, dict) else t) for k, t in table.items()}
    ref = rigid_deformation(swimmer, DolphinKick())
    for tab in (table, lists):
        kick = validate({"body": {"kind": "human"}, "kick": tab}).kick
        d = rigid_deformation(swimmer, kick_from_table(kick))
        for t in (0.0, 0.3, 0.75):
            assert np.array_equal(d.pose(t).V, ref.pose(t).V)


@pytest.mark.parametrize("data,match", [
    ({"body": {"kind": "human"}, "kick": {"knee": {"amplitude": [1.0, "x"], "phase": [0.0, 1.0]}}},
     "list of numbers"),
    ({"motion": {"table": "w.csv", "degree": 4}}, "needs 'motion.harmonics'"),
    ({"motion": {"table": "w.csv", "degree": 4, "harmonics": 1, "expression": "X"}},
     "exclude each other"),
    ({"motion": {"degree": 4}}, "belongs to a tabulated wave"),
    ({"motion": {"table": "w.csv", "degree": 0, "harmonics": 1}}, "at least 1"),
])
def test_bad_fourier_and_table_configs(data, match):
    with pytest.raises(ConfigError, match=match):
        validate(data)


def write_midlines(path, *, frames=150, noise=0.5e-3):
    """Length-corrected trout midlines (M1), (M3) in mm, 21 nodes, 50 frames per second."""
    w, L, xf = trout_wave(), 0.40, 0.083
    s = np.linspace(-xf, L - xf, 21)
    rng = np.random.default_rng(2)
    rows = ["t,node,x,y"]
    for k in range(frames):
        tt = k / 50.0
        t = (2.0 * tt) % 1.0
        Xt = ArcLengthMap.build(w.derivative(1), t, -xf, L - xf, tol=1e-12)(s)
        P = np.stack([-(Xt - 0.25 * tt), w.f(Xt, t)], axis=1)  # swims towards lab +x
        P += noise * rng.standard_normal(P.shape)
        rows += [f"{tt:.4f},{i + 1},{1e3 * x:.4f},{1e3 * y:.4f}" for i, (x, y) in enumerate(P)]
    path.write_text("\n".join(rows) + "\n")
    return path


def test_fit_wave_writes_a_config_that_reproduces_the_motion(tmp_path, capsys):
    csv = write_midlines(tmp_path / "mid.csv")
    out = tmp_path / "wave.toml"
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--fix-point", str(0.083 / 0.40),
                 "--out", str(out), "--plot", str(tmp_path / "w.png")]) == 0
    text = capsys.readouterr().out
    assert "classic" in text and "tabulated" in text
    settings = load_config(out)
    wave = fish_wave(settings)
    assert isinstance(wave, TabulatedWave)
    assert settings.body["length"] == pytest.approx(0.40, rel=3e-3)
    body = trout_body(triangles=4000, length=settings.body["length"],
                      fix_point=settings.body["fix_point"][0])
    got = fish_deformation(body, wave, skeleton_points=2001)
    ref = fish_deformation(body, trout_wave(), skeleton_points=2001)
    # 0.5 mm noise: the tabulated wave is within ~1 mm on the body (bound 3 mm)
    d = max(np.linalg.norm(got.pose(t).V - ref.pose(t).V, axis=1).max()
            for t in np.arange(8) / 8)
    assert d < 3e-3
    code = main(["fish", "--config", str(out), "--frames", "2", "--out", str(tmp_path / "run")])
    assert code == 0 and (tmp_path / "run" / "metrics.csv").is_file()


def test_fit_wave_window_and_output_checks(tmp_path, capsys):
    csv = write_midlines(tmp_path / "mid.csv", frames=60, noise=0.0)
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--out", str(tmp_path / "w.txt")]) == 9
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--out", str(csv)]) == 9
    # a window of 0.5 s is one cycle only: refused, naming the cycles
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--stop", "0.5",
                 "--out", str(tmp_path / "w.toml")]) == 7
    assert "cycle" in capsys.readouterr().err
    assert main(["fit", "wave", str(csv), "--harmonics", "two",
                 "--out", str(tmp_path / "w.toml")]) == 5


def test_table_path_is_a_plain_name_beside_the_config(tmp_path):
    from undulate.commands.fit import table_path
    from undulate.errors import OutputError

    out = tmp_path / "fits" / "wave.toml"
    assert table_path(out, None) == tmp_path / "fits" / "wave.table.csv"
    assert table_path(out, "x.csv") == tmp_path / "fits" / "x.csv"
    assert table_path(out, "./x.csv") == tmp_path / "fits" / "x.csv"
    for bad in ("../x.csv", "tables/x.csv", str(tmp_path / "x.csv"), "..", "."):
        with pytest.raises(OutputError, match="plain file name"):
            table_path(out, bad)


def test_fit_table_outside_and_outputs_through_links_write_nothing(tmp_path, capsys):
    csv = write_midlines(tmp_path / "mid.csv", frames=60, noise=0.0)
    (tmp_path / "work").mkdir()
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--out",
                 str(tmp_path / "work" / "w.toml"), "--table", "../x.csv"]) == 9
    assert "--table ../x.csv" in capsys.readouterr().err
    (tmp_path / "mine.png").write_bytes(b"mine")
    (tmp_path / "w.png").symlink_to(tmp_path / "mine.png")
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--out", str(tmp_path / "w.toml"),
                 "--plot", str(tmp_path / "w.png")]) == 9
    assert "symbolic link" in capsys.readouterr().err
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--out", str(tmp_path / "w.toml"),
                 "--table", "mid.csv"]) == 9
    assert "would overwrite the input" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.rglob("*")) == sorted(before + ["mine.png", "w.png"])
    assert csv.read_text().startswith("t,node,x,y")


@pytest.mark.parametrize("argv,match", [
    (["--frequency", "inf"], "--frequency inf: give the cycle frequency"),
    (["--frequency", "-2"], "--frequency -2: give the cycle frequency"),
    (["--start", "nan"], "--start nan: give a time"),
    (["--fix-point", "1.5"], "--fix-point 1.5: give the fix point's fraction"),
    (["--envelope-degree", "0"], "--envelope-degree 0: give a degree from 1 to 8"),
    (["--degree", "1000"], "--degree '1000': at most 14"),
])
def test_fit_wave_options_refused_before_reading(tmp_path, capsys, argv, match):
    assert main(["fit", "wave", str(tmp_path / "nowhere.csv"), "--out",
                 str(tmp_path / "w.toml"), *argv]) == 5
    assert match in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_fit_wave_window_without_frames_names_the_span(tmp_path, capsys):
    csv = write_midlines(tmp_path / "mid.csv", frames=60, noise=0.0)
    assert main(["fit", "wave", str(csv), "--unit", "mm", "--start", "1e300",
                 "--out", str(tmp_path / "w.toml")]) == 7
    assert "--start 1e+300 keeps 0 of the 60 frames (the data span t = 0 … 1.18 s)" in \
        capsys.readouterr().err
