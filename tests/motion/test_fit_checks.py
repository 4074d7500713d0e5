"""Plausibility of fitted measurements (undulate.motion.fit_checks): each case, its message."""

import math

import numpy as np
import pytest

from undulate.errors import MotionError
from undulate.motion.fit_checks import (
    check_fish_length,
    check_frequency,
    check_size,
    lateral_excursion,
    node_order,
    speed_warning,
    suggested_unit,
)
from undulate.motion.fit_kick import Markers, fit_kick
from undulate.motion.fit_wave import fit_wave
from undulate.motion.kick import DolphinKick
from undulate.motion.midlines import Midlines

L, XF = 0.40, 0.083


def simple_midlines(*, scale=1.0, fps=25.0, frames=60, speed=0.3, reverse=False,
                    in_frames=False):
    """Midlines of the (M1) trout wave without the length correction (cheap), 21 nodes.

    Positions times ``scale`` (1000: millimetres read as metres); swimming towards lab
    ``−x`` at ``speed`` m/s; ``reverse`` numbers the nodes from the tail; ``in_frames``
    gives the times as frame numbers.
    """
    X = np.linspace(-XF, L - XF, 21)
    tau = np.arange(frames) / fps
    t = 2.0 * tau[:, None]
    w = (0.023 * X**2 + 0.2573 * X) * np.sin(15.0 * X - 2.0 * math.pi * t)
    xy = np.stack([np.broadcast_to(X, w.shape) - speed * tau[:, None], w], axis=2) * scale
    xy = xy + 5e-4 * scale * np.random.default_rng(2).standard_normal(xy.shape)
    if reverse:
        xy = xy[:, ::-1]
    return Midlines(t=tau * fps if in_frames else tau, nodes=np.arange(1, 22), xy=xy,
                    source="mid.csv")


def test_suggested_unit_names_the_unit_that_brings_the_body_to_size():
    assert suggested_unit(1.0, 1000.0) == "mm"
    assert suggested_unit(1.0, 95.0) == "cm"
    assert suggested_unit(0.001, 0.001) == "m"
    assert suggested_unit(1.0, 30.0) == "0.0333"  # no named unit within a factor 3


def test_size_ten_times_the_driven_body_is_refused_with_the_unit():
    check_size("m.csv", 2.0, 2.2, what="chain", unit=1.0)  # a smaller adult: accepted
    with pytest.raises(MotionError, match=r"m\.csv: the chain measures 2\.2e\+03 m at --unit m, "
                       r"1e\+03 times the 2\.2 m of the body it drives: the unit is wrong; "
                       r"give --unit mm"):
        check_size("m.csv", 2200.0, 2.2, what="chain", unit=1.0)
    with pytest.raises(MotionError, match="give --unit m$"):
        check_size("m.csv", 0.0022, 2.2, what="chain", unit=0.001)


def test_fish_longer_than_any_fish_is_refused_with_the_units_that_fit():
    check_fish_length("mid.csv", 29.0, unit=1.0)
    with pytest.raises(MotionError, match=r"mid\.csv: the midlines are 156 m long at --unit m, "
                       r"longer than any fish \(30 m\): the unit is wrong; give the file's "
                       r"unit, --unit cm \(1\.56 m\) or --unit mm \(0\.156 m\)"):
        check_fish_length("mid.csv", 156.0, unit=1.0)


def test_frequency_below_a_tenth_of_a_hertz_is_refused():
    check_frequency("m.csv", 0.1, given=False)
    with pytest.raises(MotionError, match=r"m\.csv: the cycle frequency comes out at 0\.02 Hz, "
                       r"below 0\.1 Hz \(a cycle of 50 s\): the times are not in seconds "
                       r"\(frame numbers\?\); give t in seconds"):
        check_frequency("m.csv", 0.02, given=False)
    with pytest.raises(MotionError, match=r"--frequency 0\.05: below 0\.1 Hz"):
        check_frequency("m.csv", 0.05, given=True)


def test_speed_over_five_lengths_a_second_is_a_warning():
    assert speed_warning("m.csv", 1.9, 0.4) is None
    text = speed_warning("m.csv", 1.2e3, 2.2)
    assert text.startswith("m.csv: swimming 1.2e+03 m/s, 545 body lengths (2.2 m) a second")
    assert "check the times (in seconds?) and --unit" in text


def test_node_order_refuses_tail_to_nose_and_warns_on_one_sign():
    exc = np.array([0.08, 0.04, 0.02])
    with pytest.raises(MotionError, match=r"m\.csv: the nodes run from the tail to the nose: "
                       r"the first node sweeps 80 mm RMS, the last 20 mm.*number the nodes "
                       r"from the nose \(1\) to the tail"):
        node_order("m.csv", exc, -15.0)
    assert "sweeps wider" in node_order("m.csv", exc, 15.0)
    assert "travels from the tail to the nose" in node_order("m.csv", exc[::-1], -15.0)
    assert node_order("m.csv", exc[::-1], 15.0) is None


def test_lateral_excursion_about_the_mean_path():
    tau = np.arange(100) / 25.0  # 8 whole cycles at 2 Hz
    amp = np.array([0.01, 0.0, 0.03])
    lat = amp * np.sin(2 * math.pi * 2.0 * tau)[:, None]
    xy = np.stack([np.broadcast_to(tau[:, None], lat.shape), lat + 0.2 * tau[:, None]], axis=2)
    got = lateral_excursion(tau, xy, 0.0)
    # the line through the nodes' mean takes up a little of the sines (sin and t are not
    # orthogonal): within 5 % of the largest amplitude; the drift 0.2 m/s is removed
    np.testing.assert_allclose(got, amp / math.sqrt(2), atol=0.05 * amp.max())


@pytest.mark.parametrize(("kw", "fit_kw", "match"), [
    ({"scale": 1000.0}, {}, r"the midlines are 444 m long at --unit m.*--unit mm \(0\.444 m\)"),
    ({"in_frames": True}, {}, r"frequency comes out at 0\.08 Hz.*give t in seconds"),
    ({"reverse": True}, {}, r"the nodes run from the tail to the nose"),
])
def test_fit_wave_refuses_implausible_midlines(kw, fit_kw, match):
    with pytest.raises(MotionError, match=match):
        fit_wave(simple_midlines(**kw), fix_fraction=XF / L, **fit_kw)


def test_fit_wave_warns_of_a_fast_swimmer_and_not_of_a_cruising_one():
    # the plain fit first: 0.3 m/s for 0.4 m, no warning
    assert fit_wave(simple_midlines(), fix_fraction=XF / L, degree=4).warnings == ()
    fit = fit_wave(simple_midlines(speed=3.0), fix_fraction=XF / L, degree=4)
    assert fit.speed == pytest.approx(3.0, rel=1e-3)
    assert len(fit.warnings) == 1
    assert "swimming 3 m/s, 6.76 body lengths (0.444 m)" in fit.warnings[0]


def kick_markers(*, in_frames=False, speed=1.2, fps=50.0):
    """Markers of the built-in kick on a straight 2.2 m chain, 2 s at ``fps`` frames a second."""
    prone = np.zeros((6, 3))
    prone[:, 0] = [-0.55, 0.0, 0.6, 1.05, 1.5, 1.65]
    kick = DolphinKick()
    tau = np.arange(int(2 * fps)) / fps
    P = np.array([kick.pivots(kick.frequency * t, prone)[:, [0, 2]] for t in tau])
    P[..., 0] += speed * tau[:, None]
    P += 1e-4 * np.random.default_rng(4).standard_normal(P.shape)
    return Markers(t=tau * fps if in_frames else tau, P=P, source="m.csv"), prone


def test_fit_kick_refuses_millimetres_read_as_metres_and_times_in_frames():
    # the case: mm markers without --unit mm swam 1.2e3 m/s and heaved 70 m
    markers, prone = kick_markers()
    mm = Markers(t=markers.t, P=markers.P * 1e3, source="m.csv")
    with pytest.raises(MotionError, match=r"^m\.csv: the fingertip-to-toe chain of the markers "
                       r"measures 2\.2e\+03 m at --unit m, 1e\+03 times the 2\.2 m of the body "
                       r"it drives: the unit is wrong; give --unit mm$"):
        fit_kick(mm, prone=prone, harmonics=1)
    markers, prone = kick_markers(in_frames=True)
    with pytest.raises(MotionError, match=r"m\.csv: the cycle frequency comes out at 0\.04 Hz, "
                       r"below 0\.1 Hz.*give t in seconds \(frame number / frames per second\)"):
        fit_kick(markers, prone=prone, harmonics=1)


def test_fit_kick_warns_of_a_fast_swimmer():
    markers, prone = kick_markers(speed=12.0)
    fit = fit_kick(markers, prone=prone, harmonics=1)
    assert len(fit.warnings) == 1
    assert fit.warnings[0].startswith("m.csv: swimming 12 m/s, 5.45 body lengths (2.2 m)")
    assert fit_kick(kick_markers()[0], prone=prone, harmonics=1).warnings == ()
