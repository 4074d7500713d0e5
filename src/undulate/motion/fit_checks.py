"""Plausibility of measurements fitted by ``undulate fit`` (METHODS §8).

A wrong unit or a wrong column passes every check of form (numbers, frames, periodicity)
and gives a motion that runs: millimetre markers read as metres swim at 1.2e3 m/s and
heave 70 m.  These checks compare what was measured with what an animal can do, and
name the likely slip and its fix in one line:

- :func:`check_size`: a body more than :data:`SIZE_FACTOR` times larger or smaller than
  the body the motion will drive (the built-in swimmer), or a fish longer than
  :data:`MAX_FISH_LENGTH`, is refused: the unit is wrong.  The unit that brings it to
  size is named.
- :func:`check_frequency`: a cycle frequency below :data:`MIN_FREQUENCY` is refused: the
  times are in frames (or milliseconds are read as seconds the other way round).
- :func:`speed_warning`: a mean swimming speed above :data:`MAX_SPEED_LENGTHS` body
  lengths a second is warned about (a fast start can reach it; steady swimming does not;
  the mean velocity is removed before fitting, so the fitted motion does not depend on it).
- :func:`node_order`: midline nodes numbered from the tail to the nose (the larger
  lateral excursion at the first node and a wave travelling towards it) are refused;
  one of the two signs alone is warned about.
"""

from __future__ import annotations

import math

import numpy as np

from undulate.errors import MotionError

#: A measured body this many times larger (or smaller) than the body it drives is read
#: in the wrong unit (a child is 0.6 times an adult; cm read as m is 100 times).
SIZE_FACTOR = 10.0
#: Longest fish (m): the whale shark reaches about 20 m, the blue whale 30 m.
MAX_FISH_LENGTH = 30.0
#: Lowest cycle frequency (Hz) accepted: swimmers kick at 1–3 Hz, fish beat their tails at
#: 1–20 Hz, large whales at about 0.2 Hz; 0.02 Hz is a 100 frames-per-second record timed
#: in frames.
MIN_FREQUENCY = 0.1
#: Mean swimming speed (body lengths per second) above which a warning is printed: a
#: human swims below 1.2, a trout cruises at 1–2, fish sprints reach about 10 briefly.
MAX_SPEED_LENGTHS = 5.0
#: Named units offered as the fix, metres per unit.
UNITS = (("m", 1.0), ("cm", 0.01), ("mm", 0.001))


def unit_name(unit: float) -> str:
    """``--unit`` text of ``unit`` metres per unit (a name if it is one, else the number)."""
    for name, value in UNITS:
        if math.isclose(unit, value, rel_tol=1e-9):
            return name
    return f"{unit:.3g}"


def suggested_unit(unit: float, ratio: float) -> str:
    """The ``--unit`` that brings a body ``ratio`` times its expected size to size.

    Parameters
    ----------
    unit : float
        Metres per unit used.
    ratio : float
        Measured size over expected size at ``unit``.

    Returns
    -------
    str
        The named unit nearest (in ratio) to ``unit / ratio`` if within a factor 3, else
        the number ``unit / ratio`` itself.
    """
    want = unit / ratio
    name, value = min(UNITS, key=lambda nv: abs(math.log(nv[1] / want)))
    return name if abs(math.log(value / want)) < math.log(3.0) else f"{want:.3g}"


def check_size(src: str, measured: float, expected: float, *, what: str, unit: float) -> None:
    """Refuse a body more than :data:`SIZE_FACTOR` times larger or smaller than ``expected``.

    Parameters
    ----------
    src : str
        File name, for the message.
    measured, expected : float
        Sizes (m): the measured one at ``unit``, and the size of the body it will drive.
    what : str
        What was measured, in words (``"fingertip-to-toe chain"``).
    unit : float
        Metres per unit of the file (``--unit``).

    Raises
    ------
    MotionError
        ``measured / expected`` at least :data:`SIZE_FACTOR` or at most its inverse.
    """
    ratio = measured / expected
    if 1.0 / SIZE_FACTOR < ratio < SIZE_FACTOR:
        return
    raise MotionError(
        f"{src}: the {what} measures {measured:.3g} m at --unit {unit_name(unit)}, "
        f"{ratio:.3g} times the {expected:.3g} m of the body it drives: the unit is wrong; "
        f"give --unit {suggested_unit(unit, ratio)}"
    )


def check_fish_length(src: str, length: float, *, unit: float) -> None:
    """Refuse midlines longer than :data:`MAX_FISH_LENGTH` (a unit slip).

    Parameters
    ----------
    src : str
        File name, for the message.
    length : float
        Median arc length of the midlines (m) at ``unit``.
    unit : float
        Metres per unit of the file (``--unit``).

    Raises
    ------
    MotionError
        ``length > MAX_FISH_LENGTH``, naming the units that give a fish at most that long.
    """
    if length <= MAX_FISH_LENGTH:
        return
    fits = [f"--unit {n} ({length * v / unit:.3g} m)" for n, v in UNITS
            if length * v / unit <= MAX_FISH_LENGTH]
    fix = " or ".join(fits) if fits else f"--unit {unit * MAX_FISH_LENGTH / length:.3g} or less"
    raise MotionError(
        f"{src}: the midlines are {length:.3g} m long at --unit {unit_name(unit)}, longer "
        f"than any fish ({MAX_FISH_LENGTH:g} m): the unit is wrong; give the file's unit, "
        f"{fix}"
    )


def check_frequency(src: str, frequency: float, *, given: bool) -> None:
    """Refuse a cycle frequency below :data:`MIN_FREQUENCY` (times not in seconds).

    Parameters
    ----------
    src : str
        File name, for the message.
    frequency : float
        Cycle frequency (Hz), estimated or given.
    given : bool
        Whether it came from ``--frequency`` (the fix named differs).

    Raises
    ------
    MotionError
        ``frequency < MIN_FREQUENCY``.
    """
    if frequency >= MIN_FREQUENCY:
        return
    if given:
        raise MotionError(
            f"--frequency {frequency:.3g}: below {MIN_FREQUENCY:g} Hz, slower than any "
            f"swimmer; give the frequency in Hz (cycles per second)"
        )
    raise MotionError(
        f"{src}: the cycle frequency comes out at {frequency:.3g} Hz, below "
        f"{MIN_FREQUENCY:g} Hz (a cycle of {1.0 / frequency:.3g} s): the times are not in "
        f"seconds (frame numbers?); give t in seconds (frame number / frames per second)"
    )


def speed_warning(src: str, speed: float, length: float) -> str | None:
    """A warning for a mean speed above :data:`MAX_SPEED_LENGTHS` body lengths a second.

    Parameters
    ----------
    src : str
        File name, for the message.
    speed : float
        Mean swimming speed (m/s).
    length : float
        Body length (m).

    Returns
    -------
    str or None
        The warning's text, or None when the speed is plausible.
    """
    per = speed / length
    if not per > MAX_SPEED_LENGTHS:
        return None
    return (f"{src}: swimming {speed:.3g} m/s, {per:.3g} body lengths ({length:.3g} m) a "
            f"second, above the {MAX_SPEED_LENGTHS:g} of fast swimming: check the times (in "
            "seconds?) and --unit; the fit removes the mean velocity, so the motion is kept")


def lateral_excursion(tau: np.ndarray, xy: np.ndarray, heading: float) -> np.ndarray:
    """RMS lateral excursion (m) of each node about the straight mean path.

    Parameters
    ----------
    tau : ndarray, shape (F,)
        Times (s).
    xy : ndarray, shape (F, N, 2)
        Lab positions (m), NaN where missing.
    heading : float
        Direction of the mean nose-to-tail chord (rad).

    Returns
    -------
    ndarray, shape (N,)
        Per node, the RMS over the frames of the lateral (across ``heading``) position
        minus a straight line in time fitted to the nodes' mean.
    """
    lat = xy @ np.array([-math.sin(heading), math.cos(heading)])
    ok = np.isfinite(lat).any(axis=1)
    lat, tau = lat[ok], tau[ok]
    mean = np.nanmean(lat, axis=1)
    A = np.stack([np.ones_like(tau), tau], axis=1)
    coef, *_ = np.linalg.lstsq(A, mean, rcond=None)
    rel = lat - (A @ coef)[:, None]
    return np.sqrt(np.nanmean(rel**2, axis=0))


def node_order(src: str, excursion: np.ndarray, wave_number: float) -> str | None:
    """Refuse midlines numbered tail to nose; a warning when only one sign says so.

    A fish's tail sweeps wider than its head, and its body wave travels from the head to
    the tail (a positive wave number ``c`` of ``sin(c X − 2π t)``, ``X`` growing with
    the node number).

    Parameters
    ----------
    src : str
        File name, for the message.
    excursion : ndarray, shape (N,)
        RMS lateral excursion of each node (:func:`lateral_excursion`), m.
    wave_number : float
        Fitted ``c`` (1/m) of the classic wave, for a positive frequency.

    Returns
    -------
    str or None
        A warning when one of the two signs points to a reversed order.

    Raises
    ------
    MotionError
        Both signs: the first node sweeps wider and the wave travels towards it.
    """
    head, tail = float(excursion[0]), float(excursion[-1])
    wider = head > tail
    backwards = wave_number < 0
    fix = "number the nodes from the nose (1) to the tail (node N becomes N + 1 − node)"
    if wider and backwards:
        raise MotionError(
            f"{src}: the nodes run from the tail to the nose: the first node sweeps "
            f"{1e3 * head:.3g} mm RMS, the last {1e3 * tail:.3g} mm, and the wave travels "
            f"from the last node to the first; {fix}"
        )
    if wider:
        return (f"{src}: the first node (the nose) sweeps wider ({1e3 * head:.3g} mm RMS) "
                f"than the last (the tail, {1e3 * tail:.3g} mm); if the nodes run from the "
                f"tail, {fix}")
    if backwards:
        return (f"{src}: the wave travels from the tail to the nose (wave number "
                f"{wave_number:.3g} 1/m); if the nodes run from the tail, {fix}")
    return None
