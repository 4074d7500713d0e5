"""The dolphin kick fitted to sagittal joint markers (undulate.motion.fit_kick)."""

import math

import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.deform.human.chain import prone_pivots, rigid_deformation
from undulate.errors import MotionError
from undulate.motion.fit_kick import (
    JOINTS,
    MARKERS,
    Markers,
    fit_kick,
    kick_fit_curves,
    read_markers,
)
from undulate.motion.kick import DolphinKick


@pytest.fixture(scope="module")
def body():
    return swimmer_body()


@pytest.fixture(scope="module")
def prone(body):
    return prone_pivots(body)


def builtin_series(second=0.0, heave2=0.0):
    """The built-in kick (METHODS §6.3), plus a second harmonic.

    ``second`` is the second harmonic's amplitude as a fraction of the first (its phase
    40 degrees on from the first's); ``heave2`` the heave's second harmonic in metres.
    """
    d = DolphinKick()
    kw = {}
    for n in JOINTS:
        m, A, ph = getattr(d, n)
        kw[n] = (m, [A, second * A], [ph, ph + 40.0]) if second else (m, A, ph)
    if heave2:
        kw.update(heave_amplitude=[d.heave_amplitude, heave2], heave_phase=[0.0, 70.0])
    return DolphinKick(frequency=2.0, **kw)


def synthetic_markers(kick, prone, *, fps=100.0, seconds=2.0, noise=1e-3, speed=1.2, seed=3,
                      missing=0.02, grow=0.0, start=0.0):
    """Markers of the chain code's pivots (M5)-(M7) in a lab frame.

    The swimmer moves head first towards lab +x at ``speed`` (so the body x is mirrored)
    1.5 m deep; Gaussian noise of ``noise`` metres per coordinate, a fraction
    ``missing`` of the samples blanked.  ``grow`` scales every angle's oscillation by
    ``1 + grow * time`` (a kick that is not periodic).  The first frame is at ``start``
    seconds (cycle time ``2 start``: the recording does not begin at heave phase 0).
    """
    tau = np.arange(int(round(seconds * fps))) / fps + start
    rng = np.random.default_rng(seed)
    P = np.empty((tau.size, 6, 2))
    for k, tt in enumerate(tau):
        t = kick.frequency * tt
        kk = kick
        if grow:
            g = 1.0 + grow * tt
            kk = DolphinKick(heave_amplitude=kick.heave_amplitude, heave_phase=kick.heave_phase,
                             **{n: (getattr(kick, n)[0], g * np.asarray(getattr(kick, n)[1]),
                                    getattr(kick, n)[2]) for n in JOINTS})
        pv = kk.pivots(t, prone)  # the kick's own pivot placement (M5)-(M7)
        P[k, :, 0] = -pv[:, 0] + speed * tt
        P[k, :, 1] = pv[:, 2] - 1.5
    P += noise * rng.standard_normal(P.shape)
    P[rng.random(P.shape[:2]) < missing] = np.nan
    return Markers(t=tau, P=P, source="synthetic.csv")


@pytest.fixture(scope="module")
def noisy_fit(prone):
    true = builtin_series(second=0.3, heave2=0.006)
    return true, fit_kick(synthetic_markers(true, prone), prone=prone)


def test_second_harmonic_and_noise_recovered(noisy_fit):
    # 1 mm noise on markers ~0.2-0.5 m apart is 0.2-0.5 deg per relative angle and
    # sample; a 5-coefficient fit to 196 samples has an error of about sqrt(5/196) of
    # that (0.03-0.08 deg).  Bound: 0.5 deg RMS per joint, 1 mm for the heave.
    true, fit = noisy_fit
    t = np.linspace(0.0, 1.0, 1000, endpoint=False)
    for n in JOINTS:
        err = np.degrees(fit.kick.series(n)(t) - true.series(n)(t))
        assert np.sqrt(np.mean(err**2)) < 0.5, n
        assert fit.harmonics[n] == (0 if n == "arms" else 2), n
        assert fit.residual[n] < 1.0  # degrees: the noise level, not a misfit
    err = fit.kick.heave(t) - true.heave(t)
    assert np.sqrt(np.mean(err**2)) < 1e-3
    assert fit.harmonics["heave"] == 2
    assert fit.kick.frequency == pytest.approx(2.0, rel=2e-3)
    assert abs(fit.angles.velocity[0] + 1.2) < 0.01  # body frame: head first is -x
    assert fit.angles.mirrored


def test_fitted_frames_against_the_true_motion(noisy_fit, body):
    # Vertices move rigidly with their bone: a 0.2 deg error at 1.5 m from the shoulder is
    # 5 mm; the bound is 10 mm over the 40 frames of a cycle.
    true, fit = noisy_fit
    a, b = rigid_deformation(body, true), rigid_deformation(body, fit.kick)
    d = max(np.linalg.norm(a.pose(t).V - b.pose(t).V, axis=1).max()
            for t in np.arange(40) / 40)
    assert d < 0.010


def test_exact_markers_give_the_table_values(prone):
    # No noise, no second harmonic: the METHODS §6.3 table comes back.
    true = builtin_series()
    fit = fit_kick(synthetic_markers(true, prone, noise=0.0, missing=0.0), prone=prone,
                   harmonics=1)
    table = DolphinKick()
    for n in JOINTS:
        got = fit.kick.degrees(n)
        m, A, ph = getattr(table, n)
        # the frequency is estimated (to about 1e-7 relative), hence 1e-4 deg
        assert got["mean"] == pytest.approx(m, abs=1e-4)
        assert got["amplitude"][0] == pytest.approx(A, abs=1e-4)
        if A:
            d = math.remainder(got["phase"][0] - ph, 360.0)
            assert abs(d) < 1e-4
        assert fit.residual[n] < 1e-4
    assert fit.kick.frequency == pytest.approx(2.0, rel=1e-6)
    heave = fit.kick.series("heave")
    assert heave.amplitude[0] == pytest.approx(0.035, abs=1e-9)
    assert abs(math.remainder(heave.phase[0], 2 * math.pi)) < 1e-9


def test_time_origin_is_the_heave_phase(prone):
    # A recording that starts 0.37 s (0.74 cycles) into the motion gives the same kick
    # (phases relative to the heave): cycle time 0 is found at tau0 = 0 modulo the period.
    true = builtin_series(second=0.2, heave2=0.004)
    fit = fit_kick(synthetic_markers(true, prone, noise=0.0, missing=0.0, start=0.37),
                   prone=prone, harmonics=2)
    t = np.linspace(0, 1, 50)
    for n in ("heave",) + JOINTS:
        np.testing.assert_allclose(fit.kick.series(n)(t), true.series(n)(t), atol=1e-6)
    assert math.remainder(fit.tau0, 0.5) == pytest.approx(0.0, abs=1e-7)


def test_straight_chain_default_without_prone(prone):
    # Markers of a straight horizontal chain are measured against the same default.
    straight = np.array([[-0.6, 0.0, 0.0], [0.0, 0, 0], [0.5, 0, 0], [0.9, 0, 0],
                         [1.3, 0, 0], [1.5, 0, 0]])
    true = builtin_series(second=0.2)
    fit = fit_kick(synthetic_markers(true, straight, noise=0.0, missing=0.0), harmonics=2)
    t = np.linspace(0, 1, 50)
    for n in JOINTS:
        np.testing.assert_allclose(fit.kick.series(n)(t), true.series(n)(t), atol=1e-6)


def test_csv_round_trip_with_gaps_and_aliases(tmp_path, prone):
    m = synthetic_markers(builtin_series(), prone, noise=0.0, missing=0.05)
    names = {"fingertip": "fingertips", "toe": "toes"}  # landmark spellings are accepted
    head = ["t"] + [f"{names.get(n, n)}_{a}" for n in MARKERS for a in ("x", "z")]
    lines = [",".join(head)]
    for k in range(m.t.size):
        cells = [f"{m.t[k]:.17g}"] + ["" if np.isnan(v) else f"{v / 1e-3:.17g}"
                                  for v in m.P[k].reshape(-1)]
        lines.append(",".join(cells))
    p = tmp_path / "markers.csv"
    p.write_text("\n".join(lines) + "\n")
    back = read_markers(p, unit=1e-3)
    np.testing.assert_array_equal(np.isnan(back.P), np.isnan(m.P))
    np.testing.assert_allclose(back.P, m.P, rtol=1e-15)


def test_figure_curves(noisy_fit):
    c = kick_fit_curves(noisy_fit[1])
    assert [ch[0] for ch in c.channels] == ["heave", *JOINTS]
    assert c.grid.shape == (400,) and np.all((0 <= c.phase) & (c.phase < 1))
    for name, y, fitted, unit, r, harmonics in c.channels:
        assert y.shape == c.phase.shape and fitted.shape == c.grid.shape
        assert unit == ("mm" if name == "heave" else "deg") and r >= 0 and harmonics >= 0


# ------------------------------------------------------------------------ bad data
def test_too_few_frames_for_the_harmonics(prone):
    m = synthetic_markers(builtin_series(), prone, fps=20.0)  # 10 frames per cycle
    with pytest.raises(MotionError, match="6 harmonic.* more than 12 frames per cycle"):
        fit_kick(m, prone=prone, harmonics=6)


def test_marker_jump_is_refused(prone):
    m = synthetic_markers(builtin_series(), prone)
    P = m.P.copy()
    P[57, 3] += [0.0, 0.25]  # the knee swapped with something 25 cm away for one frame
    with pytest.raises(MotionError, match="marker knee jumps .* between t = 0.56"):
        fit_kick(Markers(t=m.t, P=P, source="jumpy.csv"), prone=prone)


def test_non_periodic_kick_is_refused_with_the_mismatch(prone):
    m = synthetic_markers(builtin_series(), prone, seconds=2.5, grow=0.4)
    with pytest.raises(MotionError, match=r"not periodic: the \w+ angle .* differ by [0-9.]+ deg"):
        fit_kick(m, prone=prone)


def test_too_short_a_record(prone):
    m = synthetic_markers(builtin_series(), prone, seconds=0.6)
    with pytest.raises(MotionError, match="cycle"):
        fit_kick(m, prone=prone, frequency=2.0)


def test_missing_column(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("t,hip_x,hip_z\n0,1,2\n")
    with pytest.raises(MotionError, match="missing column.*fingertip_x"):
        read_markers(p)


def test_bad_number_names_the_line(tmp_path):
    head = ["t"] + [f"{n}_{a}" for n in MARKERS for a in ("x", "z")]
    p = tmp_path / "m.csv"
    p.write_text(",".join(head) + "\n" + ",".join(["0"] * 13) + "\n"
                 + ",".join(["0.01"] + ["x"] * 12) + "\n")
    with pytest.raises(MotionError, match="line 3"):
        read_markers(p)


def _marker_csv(tmp_path, rows):
    head = ["t"] + [f"{n}_{a}" for n in MARKERS for a in ("x", "z")]
    p = tmp_path / "m.csv"
    p.write_text(",".join(head) + "\n" + "".join(",".join(r) + "\n" for r in rows))
    return p


@pytest.mark.parametrize("rows,match", [
    ([["0"] + ["1"] * 12, ["0.01"] + ["1"] * 12, ["0.01"] + ["1"] * 12],
     r"line 4: t = 0.01 s is not after 0.01 s \(line 3\)"),
    ([["0"] + ["1"] * 12, ["0.02"] + ["1"] * 12, ["0.01"] + ["1"] * 12],
     r"line 4: t = 0.01 s is not after 0.02 s \(line 3\)"),
    ([["0"] + ["1"] * 12, [""] + ["1"] * 12], "line 3: t is empty"),
    ([["0"] + ["1"] * 11 + ["1e306"]], r"line 2: toe_z = '1e306' is 1e\+306 m from the origin"),
    ([["0"] + ["1"] * 11 + ["inf"]], "line 2: toe_z = 'inf' is not finite"),
])
def test_marker_rows_refused_by_line(tmp_path, rows, match):
    with pytest.raises(MotionError, match=match):
        read_markers(_marker_csv(tmp_path, rows))


def test_semicolons_and_plural_names(tmp_path):
    p = tmp_path / "m.csv"
    p.write_text("t;fingertip_x;fingertip_z\n0;1;2\n")
    with pytest.raises(MotionError, match="columns separated by ';'"):
        read_markers(p)
    head = ["T"] + [f"{n}s_{a.upper()}" for n in MARKERS for a in ("x", "z")]
    p.write_text(",".join(head) + "\n" + ",".join(["0"] + ["1"] * 12) + "\n")
    m = read_markers(p, unit=1e-3)
    assert m.P.shape == (1, 6, 2) and m.P[0, 0, 0] == 1e-3


def test_markers_that_do_not_kick_are_refused(prone):
    m = synthetic_markers(builtin_series(), prone, noise=0.0, missing=0.0)
    still = Markers(t=m.t, P=np.broadcast_to(m.P[:1], m.P.shape) + m.t[:, None, None] * 0.5,
                    source="still.csv")
    with pytest.raises(MotionError, match="still.csv: the joint angles do not change"):
        fit_kick(still, prone=prone)
    tiny = Markers(t=m.t, P=m.P * 1e-300, source="tiny.csv")
    with pytest.raises(MotionError, match=r"tiny.csv: the markers span .* less than 0.001 m"):
        fit_kick(tiny, prone=prone)
