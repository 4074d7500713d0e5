"""The fish wave fitted to digitized midlines (undulate.motion.fit_wave)."""

import math

import numpy as np
import pytest

from undulate.deform.backbone import ArcLengthMap
from undulate.errors import MotionError
from undulate.motion.fit_wave import even_phase_frames, fit_wave, wave_fit_curves
from undulate.motion.midlines import Midlines, least_sway_fraction, read_midlines
from undulate.motion.wave import Wave, trout_wave

L, XF = 0.40, 0.083
FIX = XF / L


def trout_midlines(*, nodes=21, frames=200, fps=50.0, freq=2.0, noise=0.5e-3, speed=0.3,
                   heading=0.4, seed=1, grow=0.0):
    """Midlines of the length-corrected trout (M1), (M3) in a lab frame.

    Nodes evenly spaced in prone arc length from nose to tail; the fish swims head
    first at ``speed`` m/s along a heading of ``heading`` rad; Gaussian noise of
    ``noise`` m per coordinate.  ``grow`` scales the wave by ``1 + grow * time``.
    """
    w = trout_wave()
    fx = w.derivative(1)
    s = np.linspace(-XF, L - XF, nodes)
    tau = np.arange(frames) / fps
    rng = np.random.default_rng(seed)
    c, sn = math.cos(heading), math.sin(heading)
    xy = np.empty((frames, nodes, 2))
    for k, tt in enumerate(tau):
        t = (freq * tt) % 1.0
        g = 1.0 + grow * tt
        Xt = ArcLengthMap.build(lambda X, t_, g=g: g * fx(X, t_), t, -XF, L - XF, tol=1e-12)(s)
        P = np.stack([Xt - speed * tt, g * w.f(Xt, t)], axis=1)
        xy[k] = P @ np.array([[c, sn], [-sn, c]]) + [0.1, -0.2]
    xy += noise * rng.standard_normal(xy.shape)
    return Midlines(t=tau, nodes=np.arange(1, nodes + 1), xy=xy, source="synthetic.csv")


def backbone_error(wave, frames=40):
    """RMS and max of ``wave.f − f_trout`` (m) on the true backbone ``X_t(s)`` and overall."""
    w = trout_wave()
    s = np.linspace(-XF, L - XF, 201)
    on, grid = [], []
    Xg = np.linspace(-XF, L - XF, 201)
    for t in np.arange(frames) / frames:
        Xt = ArcLengthMap.build(w.derivative(1), t, -XF, L - XF, tol=1e-12)(s)
        on.append(wave.f(Xt, t) - w.f(Xt, t))
        grid.append(wave.f(Xg, t) - w.f(Xg, t))
    on, grid = np.array(on), np.array(grid)
    return (float(np.sqrt(np.mean(on**2))), float(np.abs(on).max()),
            float(np.abs(grid).max()))


@pytest.fixture(scope="module")
def midlines():
    return trout_midlines()


@pytest.fixture(scope="module")
def noisy(midlines):
    # the fix point found as the point of least sway (the default of `undulate fit wave`)
    return fit_wave(midlines, fix_fraction=None)


def test_the_least_swaying_point_is_the_wave_s_fix_point(midlines, noisy):
    # (M1) holds X = 0 still: 0.083 m of the 0.40 m trout; 0.5 mm noise moves it by
    # less than a node spacing's tenth (20 mm / 10)
    assert least_sway_fraction(midlines, period=0.5) == pytest.approx(FIX, abs=0.005)
    assert noisy.samples.fix_fraction == pytest.approx(FIX, abs=0.005)


def test_fitted_frames_within_2_mm_of_the_true_frames(noisy):
    # The length-corrected midline of the fitted wave against that of (M1) at the same
    # cycle time (both from their fix point): 0.5 mm noise; over five seeds at most
    # 0.35 mm (docs/fitting.md); the fit's own 1-sd bound on f at the samples is
    # below 1 mm.
    w, tab = trout_wave(), noisy.tabulated
    s = np.linspace(-XF, L - XF, 101)
    worst = 0.0
    for t in np.arange(20) / 20:
        pts = []
        for wave in (w, tab):
            Xt = ArcLengthMap.build(wave.derivative(1), t, -XF, L - XF, tol=1e-10)(s)
            pts.append(np.stack([Xt, wave.f(Xt, t)], axis=1))
        worst = max(worst, float(np.linalg.norm(pts[1] - pts[0], axis=1).max()))
    assert worst < 2e-3
    assert 0 < noisy.frame_sd < 1e-3 and noisy.coef_sd.shape == tab.coef.shape
    assert noisy.classic.sd["c"] < 0.04 and noisy.classic.sd["frequency"] < 5e-4


def test_noisy_trout_recovers_a_b_c(noisy):
    # 0.5 mm noise per coordinate (0.12 % of L) on 21 nodes x 200 frames (8 cycles).
    # Over five noise seeds: c within 0.02 1/m, b within 0.0015, a within 0.008 1/m;
    # a is the weak one: a X^2 is at most 2.3 mm of the 82 mm tail amplitude.  Bounds
    # twice those spreads.
    cl = noisy.classic
    assert cl.c == pytest.approx(15.0, abs=0.04)
    assert cl.b == pytest.approx(0.2573, abs=0.003)
    assert cl.a == pytest.approx(0.023, abs=0.016)
    assert cl.frequency == pytest.approx(2.0, abs=5e-4)
    # the tail amplitude E(X_tail) = a X^2 + b X at X = 0.317 m (0.0839 m)
    E = np.polynomial.polynomial.polyval(0.317, [0.0, cl.b, cl.a])
    assert E == pytest.approx(0.023 * 0.317**2 + 0.2573 * 0.317, abs=1e-3)
    assert cl.explained > 0.998 and noisy.tabulated_explained > 0.998
    assert noisy.samples.length == pytest.approx(L, rel=2e-3)


def test_noisy_trout_tabulated_error(noisy):
    # On the backbone (where the length-corrected method evaluates f) the tabulated wave
    # stays within the noise: RMS below 0.5 mm, max below 2 mm; over the whole prone
    # range (the simple and shift methods) it extrapolates beyond the data near the nose
    # and the tail, max below 5 mm.
    rms, mx, grid = backbone_error(noisy.tabulated)
    assert rms < 0.5e-3 and mx < 2e-3 and grid < 5e-3
    assert noisy.harmonics == 1  # (M1) is one harmonic in time; BIC finds it


def test_exact_trout_is_recovered():
    fit = fit_wave(trout_midlines(noise=0.0, frames=120), fix_fraction=FIX)
    cl = fit.classic
    assert cl.c == pytest.approx(15.0, rel=1e-5)
    assert cl.b == pytest.approx(0.2573, rel=1e-4)
    assert cl.a == pytest.approx(0.023, rel=1e-2)
    assert 1 - cl.explained < 1e-8
    rms, mx, _ = backbone_error(fit.tabulated)
    assert mx < 2e-5
    # cycle time 0 is the (M1) phase: the recording starts at t = 0
    assert math.remainder(cl.tau0, 0.5) == pytest.approx(0.0, abs=1e-5)


def test_expression_is_the_fitted_wave(noisy):
    text, params = noisy.classic.expression()
    assert text == "(a*X**2 + b*X)*sin(c*X - 2*pi*t)"
    w = Wave.from_string(text, **params)
    X = np.linspace(-XF, L - XF, 9)
    np.testing.assert_allclose(w.f(X, 0.3), noisy.classic.f(X, 0.3), atol=1e-15)


def test_csv_round_trip_and_dropped_frames(tmp_path):
    m = trout_midlines(frames=60, noise=0.0)
    xy = m.xy.copy()
    xy[5, 0] = np.nan  # nose missing: the frame is dropped
    xy[9, 7] = np.nan  # one middle node missing: the frame is kept
    rows = ["t,node,x,y"]
    for k in range(m.t.size):
        for i in range(m.nodes.size):
            x, y = xy[k, i] / 1e-3
            rows.append(f"{m.t[k]:.17g},{m.nodes[i]},"
                        + ("," if np.isnan(x) else f"{x:.17g},{y:.17g}"))
    p = tmp_path / "mid.csv"
    p.write_text("\n".join(rows) + "\n")
    back = read_midlines(p, unit=1e-3)
    np.testing.assert_allclose(back.xy, xy, rtol=1e-15)
    fit = fit_wave(back, fix_fraction=FIX, degree=8, harmonics=1)
    assert fit.samples.dropped == 1 and fit.samples.tau.size == 59


def test_figure_curves(noisy):
    c = wave_fit_curves(noisy)
    assert [i for i, *_ in c.nodes] == [0, 8, 14, 20]            # nose to tail of 21 nodes
    assert len(c.midlines) == 4
    # four frames a quarter cycle apart (to a frame: 25 per cycle), each wave drawn over
    # its frame's data only
    phases = np.array([m[0] for m in c.midlines])
    gaps = np.mod(np.diff(np.r_[phases, phases[0] + 1.0]), 1.0)
    np.testing.assert_allclose(gaps, 0.25, atol=1.0 / 25)
    for _, X, w, Xg, classic, tabulated in c.midlines:
        assert Xg[0] == X.min() and Xg[-1] == X.max() and X.shape == w.shape
        assert classic.shape == tabulated.shape == Xg.shape
    for _, tau, w, classic, tabulated in c.nodes:
        assert tau.shape == w.shape == classic.shape == tabulated.shape
        assert np.sqrt(np.mean((tabulated - w) ** 2)) < 2e-3    # 0.5 mm noise
    assert c.tabulated_explained == noisy.tabulated_explained and c.length == noisy.samples.length


def test_even_phase_frames_spread_over_the_cycle():
    # the lamprey's case: 41 frames at 3.68 cycles over 0.8 s; the first frames of the
    # first cycle had phases 0.98, 0.27, 0.57, 0.94 (two almost equal)
    t = 3.683 * np.arange(41) / 50 + 0.98
    k = even_phase_frames(t, 4)
    ph = np.mod(t[k], 1.0)
    assert len(set(k)) == 4
    np.testing.assert_allclose(np.abs(np.mod(ph - [0, 0.25, 0.5, 0.75] + 0.5, 1) - 0.5), 0,
                               atol=0.5 * 3.683 / 50)
    assert even_phase_frames(np.zeros(4), 4) == [0, 1, 2, 3]  # all different when it must


# ------------------------------------------------------------------------ bad data
def test_jumping_node_is_refused():
    m = trout_midlines(frames=100)
    xy = m.xy.copy()
    xy[40, 12] += [0.0, 0.05]
    with pytest.raises(MotionError, match="node 13 jumps .* between t = 0.78 and 0.8 s"):
        fit_wave(Midlines(t=m.t, nodes=m.nodes, xy=xy, source="x.csv"), fix_fraction=FIX)


def test_too_few_cycles():
    with pytest.raises(MotionError, match="span 1.16 cycle"):
        fit_wave(trout_midlines(frames=30), fix_fraction=FIX, frequency=2.0)


def test_non_periodic_is_refused_with_the_mismatch():
    m = trout_midlines(frames=150, grow=0.3)
    with pytest.raises(MotionError, match=r"not periodic: .* differ by [0-9.e-]+ m RMS"):
        fit_wave(m, fix_fraction=FIX, degree=8, harmonics=1)


def test_too_many_harmonics_for_the_frame_rate():
    m = trout_midlines(frames=100, fps=12.0)  # 6 frames per cycle
    with pytest.raises(MotionError, match="3 harmonic.* more than 6 frames per cycle"):
        fit_wave(m, fix_fraction=FIX, harmonics=3, frequency=2.0)


@pytest.mark.parametrize("text,match", [
    ("t,node,x\n0,1,2\n", "missing column.*y"),
    ("t,node,x,y\n0,1,2,3\n0,1,2,3\n", "node 1 appears twice"),
    ("t,node,x,y\n0,1,a,3\n", "line 2"),
    ("", "empty"),
])
def test_bad_files(tmp_path, text, match):
    p = tmp_path / "m.csv"
    p.write_text(text)
    with pytest.raises(MotionError, match=match):
        read_midlines(p)


# ------------------------------------------------------------------ reading a CSV
def _read(tmp_path, data, **kw):
    from undulate.motion.midlines import read_measurements

    p = tmp_path / "m.csv"
    if isinstance(data, str):
        p.write_text(data)
    else:
        p.write_bytes(data)
    return read_measurements(p, ("t", "x"), what="records", expected="t,x",
                             positions=("x",), **kw)


def test_read_measurements_values_and_lines(tmp_path):
    a, lines = _read(tmp_path, "T, X ,other\n0,1.5,a\n\n0.1,,b\n0.2,nan,c\n")
    np.testing.assert_array_equal(a[:, 0], [0.0, 0.1, 0.2])
    assert a[0, 1] == 1.5 and np.isnan(a[1:, 1]).all()
    np.testing.assert_array_equal(lines, [2, 4, 5])
    b, _ = _read(tmp_path, b"\xef\xbb\xbft,x\r\n0,1\r\n")  # Excel's UTF-8 with a BOM
    np.testing.assert_array_equal(b, [[0.0, 1.0]])


@pytest.mark.parametrize("data,match", [
    ("", "empty file"),
    ("t,x\n", "no data rows"),
    ("t;x\n0;1\n", "columns separated by ';': save as comma-separated"),
    ("t\tx\n0\t1\n", "columns separated by tabs"),
    ("t,y\n0,1\n", "missing column.*x in the header t,y"),
    ("t,x,x\n0,1,2\n", "column x is given 2 times in the header .columns 2, 3."),
    ("t,x\n0,1\n0.1,1,5\n0.2,abc\n", "line 4: x = 'abc' is not a number"),
    ("t,x\n0,inf\n", "line 2: x = 'inf' is not finite"),
    ("t,x\n0,-1e999\n", "line 2: x = '-1e999' is not finite"),
    ("t,x\n0,2e7\n", "line 2: x = '2e7' is 2e\\+07 m from the origin"),
    ("t,x\n2e10,1\n", "line 2: t = '2e10' is beyond 1e\\+10 s"),
    (b"t,x\n0,\x00\n", "not a text file .a NUL byte at byte 6."),
    (b"t,x\n0,\xff\n", "not a text file .byte 6 is not UTF-8"),
    ("t,x\n0,1\n0," + "1" * 200_000 + "\n", "line 3: not a CSV row .field larger"),
])
def test_read_measurements_refusals_name_the_file_line_and_value(tmp_path, data, match):
    with pytest.raises(MotionError, match=match) as info:
        _read(tmp_path, data)
    assert str(info.value).startswith(str(tmp_path / "m.csv"))


def test_positions_are_bounded_in_metres(tmp_path):
    a, _ = _read(tmp_path, "t,x\n0,5e9\n", unit=1e-3)  # 5e6 m in mm: accepted
    assert a[0, 1] == 5e9
    with pytest.raises(MotionError, match=r"is 2e\+307 m from the origin .at 1e\+300 m per"):
        _read(tmp_path, "t,x\n0,2e7\n", unit=1e300)


def test_read_midlines_refuses_fractional_nodes_and_scattered_times(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("t,node,x,y\n0,1,0,0\n0,2.5,1,0\n")
    with pytest.raises(MotionError, match="line 3: node = 2.5 is not a whole number"):
        read_midlines(p)
    p.write_text("t,node,x,y\n" + "".join(f"{k / 1e3},{k + 1},{k},0\n" for k in range(200)))
    with pytest.raises(MotionError, match="200 times × 200 nodes for 200 samples"):
        read_midlines(p)
    p.write_text("t,node,x,y\n0,1,0,0\n0,1,1,0\n")
    with pytest.raises(MotionError, match="line 3: node 1 appears twice"):
        read_midlines(p)


def test_a_fifo_is_not_opened(tmp_path):
    import os

    p = tmp_path / "m.csv"
    os.mkfifo(p)
    with pytest.raises(MotionError, match="FIFO"):
        read_midlines(p)


def test_too_many_samples_are_refused_before_fitting(monkeypatch):
    import undulate.motion.fit_wave as fw

    monkeypatch.setattr(fw, "MAX_SAMPLES", 1000)
    with pytest.raises(MotionError, match="4,200 samples .200 frames × 21 nodes.; at most 1,000"):
        fit_wave(trout_midlines())


def test_config_text_quotes_the_table_and_keeps_comments_one_line(noisy):
    import tomllib

    from undulate.motion.fit_wave import comment_text, toml_string, wave_config_text

    text = wave_config_text(noisy, 'my "wave"\\table.csv', source="mid\n[body]\nkind = 1.csv")
    data = tomllib.loads(text)
    assert data["motion"]["table"] == 'my "wave"\\table.csv'
    assert data["body"]["kind"] == "fish"
    assert comment_text("a\nb\udcff") == "a\\nb\\udcff"
    for s in ("plain.csv", "é.csv", "tab\there", "del\x7f"):
        assert tomllib.loads(f"k = {toml_string(s)}")["k"] == s


def test_midlines_without_a_wave_are_refused():
    straight = trout_midlines(noise=0.0)
    flat = Midlines(t=straight.t, nodes=straight.nodes, xy=straight.xy * [1.0, 0.0],
                    source="flat.csv")
    with pytest.raises(MotionError, match="flat.csv: the midlines do not bend"):
        fit_wave(flat)
    tiny = Midlines(t=straight.t, nodes=straight.nodes, xy=straight.xy * 1e-300,
                    source="tiny.csv")
    with pytest.raises(MotionError, match=r"tiny.csv: the midlines span .* less than 0.001 m"):
        fit_wave(tiny)
    rng = np.random.default_rng(1)
    scatter = Midlines(t=straight.t, nodes=straight.nodes,
                       xy=rng.uniform(0.0, 0.1, straight.xy.shape), source="scatter.csv")
    with pytest.raises(MotionError, match=r"scatter.csv: the fitted wave explains -?\d"):
        fit_wave(scatter)
