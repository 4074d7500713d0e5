"""Fit the dolphin kick (M5)–(M7) to digitized sagittal joint markers (METHODS §3).

Input: a CSV with a column ``t`` (seconds) and, for each of the markers fingertip,
shoulder, hip, knee, ankle and toe, the columns ``<name>_x`` (horizontal) and
``<name>_z`` (vertical, up), positions in any unit times ``unit`` metres; missing
samples empty or NaN.  Steps (:func:`fit_kick`):

1. A marker whose frame-to-frame step (after removing the mean swimming velocity)
   exceeds :data:`JUMP_FACTOR` times its median step and :data:`JUMP_SEGMENT` of the
   shortest segment is refused as a tracking jump.
2. Body frame: ``x`` from the fingertips towards the toes (the lab ``x`` is mirrored
   when the toes are on the ``−x`` side), ``z`` up (the back of a prone swimmer).
   The mean swimming velocity, the least-squares slope of the shoulder's path (the
   co-moving observer of (M5) follows the shoulder; fitted together with three
   harmonics at the kick frequency, so a part cycle does not bias it), is removed.
3. Angles (METHODS §3, rotation ``+x`` towards ``+z`` positive): each segment's
   direction ``φ_n(t)`` (arm S→E, torso S→H, thigh H→K, shank K→A, foot A→T) minus
   its prone direction ``φ_n,0`` on the body the motion will drive gives
   ``α_n`` of (M7); then ``θ_1 = α_1`` (torso to the horizontal), ``θ_n = α_n − α_{n−1}``
   for hip, knee and ankle, and the arms ``θ_a = α_1 − α_arm``.  The shoulder heave
   ``z_S`` is the shoulder's height with the mean velocity removed and its mean set to 0
   (the prone shoulder is the mean shoulder).
4. Frequency: the best single sinusoid through all angles (each scaled by its
   standard deviation), refined by minimising the summed three-harmonic residual.
   Cycle time ``t = F (τ − τ_0)`` with ``τ_0`` chosen so that the heave's first
   harmonic has phase 0 (the phases of METHODS §6.3 are relative to the heave).
5. Each channel is fitted as a :class:`~undulate.motion.fourier.FourierSeries`; with
   ``harmonics="auto"`` its ``H`` is the one of smallest BIC (M19)
   ``n ln(RSS/n) + (2H + 1) ln n`` for ``H = 0 … H_max`` (``H_max`` below half the
   frames per cycle, at most :data:`MAX_HARMONICS`).
6. Periodicity: the first and the last cycle of every angle are compared (RMS
   difference at equal phase); more than :data:`PERIODIC_TOLERANCE_DEG` plus
   ``3√2`` times the channel's sample noise (from fourth differences, independent
   of the fit) refuses the data.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import minimize_scalar

from undulate.errors import MotionError
from undulate.limits import MIN_LENGTH
from undulate.motion.fit_checks import check_frequency, check_size, speed_warning
from undulate.motion.fit_wave import comment_text
from undulate.motion.fourier import (
    TWO_PI,
    FourierSeries,
    difference_noise,
    dominant_frequency,
    fit_fourier,
)
from undulate.motion.kick import DolphinKick
from undulate.motion.midlines import read_measurements
from undulate.vocabulary import (
    ANGLE_NAMES,
    ANKLE,
    FINGERTIPS,
    HIP,
    KNEE,
    PIVOT_NAMES,
    SHOULDER,
    TOE,
)

#: Markers in chain order (the pivots of METHODS §3, fingertips to toes; the
#: singular of :data:`undulate.vocabulary.PIVOT_NAMES`).
MARKERS = tuple(name.removesuffix("s") for name in PIVOT_NAMES)
#: Accepted header spellings of each marker (the landmark names are plural).
ALIASES = {f"{marker}s": marker for marker in MARKERS}
#: Joint angles, in the order of the angle vector θ.
JOINTS = ANGLE_NAMES
FINGERTIP, SHOULDER, HIP, KNEE, ANKLE, TOE = FINGERTIPS, SHOULDER, HIP, KNEE, ANKLE, TOE
#: A step larger than this many median steps of the marker (and than JUMP_SEGMENT of
#: the shortest segment) is a tracking jump.  A smooth periodic path steps within about
#: three median steps (|sin| has max/median 1.4, a second harmonic doubles that).
JUMP_FACTOR = 6.0
JUMP_SEGMENT = 0.25
#: Fewest cycles in the record (frequency and the periodicity check need more than one).
MIN_CYCLES = 1.5
#: First and last cycle of an angle may differ by this RMS (degrees) plus three times
#: the noise of the angle before the data are refused as non-periodic.
PERIODIC_TOLERANCE_DEG = 5.0
MAX_HARMONICS = 8
#: Standard deviation of a joint angle (rad) below which the joints do not move at all.
STILL_ANGLE = 1e-6


@dataclass(frozen=True)
class Markers:
    """Sagittal marker positions: ``P[k, m]`` is marker ``m`` (:data:`MARKERS`) at ``t[k]``.

    Attributes
    ----------
    t : ndarray, shape (F,)
        Times (s), increasing.
    P : ndarray, shape (F, 6, 2)
        Lab ``(x, z)`` positions (m), NaN where missing.
    source : str
        File name (for messages).
    """

    t: np.ndarray
    P: np.ndarray
    source: str = "markers"


def read_markers(path, *, unit: float = 1.0) -> Markers:
    """Read a marker CSV (header ``t, fingertip_x, fingertip_z, shoulder_x, …, toe_z``).

    Parameters
    ----------
    path : str or Path
        CSV file; columns in any order, other columns ignored.
    unit : float
        Metres per position unit.

    Returns
    -------
    Markers

    Raises
    ------
    MotionError
        As :func:`undulate.motion.midlines.read_measurements` (the file, a column, a
        number, finite positions within 1e7 m); a row without its time, times not
        increasing.
    """
    path = Path(path)
    need = ["t"] + [f"{m}_{a}" for m in MARKERS for a in ("x", "z")]
    a, lines = read_measurements(
        path, need, what="markers", unit=unit, positions=need[1:], key=_column,
        expected=f"t and <marker>_x, <marker>_z for {', '.join(MARKERS)} (z vertical, up)")
    t = a[:, 0]
    if not np.all(np.isfinite(t)):
        raise MotionError(f"{path}, line {lines[np.argmax(~np.isfinite(t))]}: t is empty; "
                          "every row needs its time")
    back = np.flatnonzero(np.diff(t) <= 0)
    if back.size:
        k = int(back[0]) + 1
        raise MotionError(f"{path}, line {lines[k]}: t = {t[k]:g} s is not after {t[k - 1]:g} "
                          f"s (line {lines[k - 1]}); sort the rows by time, one row a time")
    return Markers(t=t, P=a[:, 1:].reshape(-1, 6, 2) * unit, source=str(path))


def _column(name: str) -> str:
    """The column of a header cell: lower case, a plural landmark name made singular."""
    key = name.lower()
    base, _, axis = key.rpartition("_")
    base = ALIASES.get(base, base)
    return f"{base}_{axis}" if base else key


# ----------------------------------------------------------------------- the angles
@dataclass(frozen=True)
class KickAngles:
    """Joint angles and heave measured from markers (step 1–3 of :func:`fit_kick`).

    Attributes
    ----------
    tau : ndarray, shape (F,)
        Times (s).
    theta : ndarray, shape (F, 5)
        ``θ_1 … θ_4, θ_a`` (radians), NaN where a marker is missing.
    heave : ndarray, shape (F,)
        ``z_S`` (m), mean not yet removed.
    velocity : ndarray, shape (2,)
        Mean swimming velocity removed, body frame (m/s).
    mirrored : bool
        True if the lab ``x`` was mirrored (toes on the ``−x`` side).
    surge : float
        Peak-to-peak axial excursion of the shoulder after removing the mean velocity (m):
        the co-moving observer of (M5) keeps ``x_S`` fixed, so this is not modelled.
    """

    tau: np.ndarray
    theta: np.ndarray
    heave: np.ndarray
    velocity: np.ndarray
    mirrored: bool
    surge: float


def straight_prone() -> np.ndarray:
    """Prone pivots (6, 2) of a straight horizontal chain (unit segments): all ``φ_n,0 = 0``."""
    return np.array([[-1.0, 0.0], [0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]])


def _segments(P):
    """Segment vectors arm, torso, thigh, shank, foot of pivots ``P`` (..., 6, 2)."""
    return np.stack([P[..., FINGERTIP, :] - P[..., SHOULDER, :],
                     P[..., HIP, :] - P[..., SHOULDER, :],
                     P[..., KNEE, :] - P[..., HIP, :],
                     P[..., ANKLE, :] - P[..., KNEE, :],
                     P[..., TOE, :] - P[..., ANKLE, :]], axis=-2)


def _check_jumps(src: str, tau: np.ndarray, P: np.ndarray) -> None:
    seg = np.linalg.norm(_segments(P), axis=-1)
    shortest = float(np.nanmin(np.nanmedian(seg, axis=0)))
    cen = np.nanmean(P, axis=1)
    A = np.stack([np.ones_like(tau), tau], axis=1)
    ok = np.all(np.isfinite(cen), axis=1)
    coef, *_ = np.linalg.lstsq(A[ok], cen[ok], rcond=None)
    rel = P - (A @ coef)[:, None, :]
    step = np.linalg.norm(np.diff(rel, axis=0), axis=-1)  # (F-1, 6)
    med = np.nanmedian(step, axis=0)
    with np.errstate(invalid="ignore"):
        bad = (step > JUMP_FACTOR * med) & (step > JUMP_SEGMENT * shortest)
    if np.any(bad):
        k, m = np.argwhere(bad)[0]
        raise MotionError(
            f"{src}: marker {MARKERS[m]} jumps by {step[k, m]:.4g} m between t = {tau[k]:g} "
            f"and {tau[k + 1]:g} s ({step[k, m] / med[m]:.1f} times its median step of "
            f"{med[m]:.3g} m); fix or blank that sample"
        )


def measure_angles(markers: Markers, *, prone=None, frequency: float | None = None
                   ) -> KickAngles:
    """Steps 1–3 of :func:`fit_kick`: joint angles and heave from markers.

    Parameters
    ----------
    markers : Markers
    prone : ndarray, shape (6, 2) or (6, 3), optional
        Prone pivots of the body to drive (body frame; for (6, 3) the ``x`` and ``z``
        columns are used).  Default a straight horizontal chain.
    frequency : float, optional
        Kick frequency (Hz) for the velocity fit; estimated from the markers' heights if
        not given.

    Returns
    -------
    KickAngles
    """
    src = markers.source
    tau, P = markers.t, np.array(markers.P, dtype=np.float64)
    if tau.size < 8:
        raise MotionError(f"{src}: {tau.size} frame(s); need at least 8")
    extent = float(np.nanmax(P) - np.nanmin(P)) if np.isfinite(P).any() else 0.0
    if not extent >= MIN_LENGTH:
        raise MotionError(f"{src}: the markers span {extent:.3g} m, less than {MIN_LENGTH:g} m; "
                          "check the unit (--unit, metres per unit of the file)")
    for m, name in enumerate(MARKERS):
        if np.isfinite(P[:, m, 0]).sum() < 8:
            raise MotionError(f"{src}: marker {name} has fewer than 8 samples")
    _check_jumps(src, tau, P)
    dx = np.nanmean(P[:, TOE, 0] - P[:, FINGERTIP, 0])
    mirrored = bool(dx < 0)
    if mirrored:
        P[..., 0] = -P[..., 0]
    if prone is None:
        prone = straight_prone()
    prone = np.asarray(prone, dtype=np.float64)
    if prone.shape == (6, 3):
        prone = prone[:, [0, 2]]
    if prone.shape != (6, 2) or not np.all(np.isfinite(prone)):
        raise MotionError(f"prone pivots: expected a finite (6, 2) or (6, 3) array, got "
                          f"shape {prone.shape}")
    # Mean swimming velocity: the slope of the shoulder's path (the co-moving observer of
    # (M5) follows the shoulder), fitted together with three harmonics.
    sh = P[:, SHOULDER]
    if frequency is None:
        frequency = dominant_frequency(tau, P[..., 1] / np.nanstd(P[..., 1]), trend=True)
    om = TWO_PI * frequency
    tc = tau - tau.mean()
    A = np.stack([np.ones_like(tau), tc] + [f(h * om * tc) for h in (1, 2, 3)
                                            for f in (np.cos, np.sin)], axis=1)
    ok = np.all(np.isfinite(sh), axis=1)
    coef, *_ = np.linalg.lstsq(A[ok], sh[ok], rcond=None)
    v = coef[1]
    P = P - (tc[:, None] * v)[:, None, :]
    seg = _segments(P)
    phi = np.arctan2(seg[..., 1], seg[..., 0])  # (F, 5) arm, torso, thigh, shank, foot
    phi0 = np.arctan2(*(_segments(prone)[..., ::-1].T))  # (5,)
    alpha = np.angle(np.exp(1j * (phi - phi0)))  # wrapped to (−π, π]
    for j in range(5):
        m = np.isfinite(alpha[:, j])
        alpha[m, j] = np.unwrap(alpha[m, j])
    arm, a1, a2, a3, a4 = alpha.T
    theta = np.stack([a1, a2 - a1, a3 - a2, a4 - a3, a1 - arm], axis=1)
    xs = P[:, SHOULDER, 0]
    return KickAngles(tau=tau, theta=theta, heave=P[:, SHOULDER, 1], velocity=v,
                      mirrored=mirrored, surge=float(np.nanmax(xs) - np.nanmin(xs)))


# -------------------------------------------------------------------------- the fit
@dataclass(frozen=True)
class KickFit:
    """The result of :func:`fit_kick`.

    Attributes
    ----------
    kick : DolphinKick
        The fitted motion (cycle time 0 at heave phase 0), a Fourier series per channel.
    angles : KickAngles
        The measured angles it was fitted to.
    tau0 : float
        Time (s) of cycle time 0.
    harmonics : dict of str to int
        ``H`` per channel (``heave`` and :data:`JOINTS`).
    residual : dict of str to float
        RMS residual per channel: degrees for the joints, metres for the heave.
    mismatch : dict of str to float
        RMS difference of the first and the last cycle, same units.
    cycles : float
        Cycles in the record.
    warnings : tuple of str
        Implausible figures that did not stop the fit
        (:func:`undulate.motion.fit_checks.speed_warning`).
    """

    kick: DolphinKick
    angles: KickAngles
    tau0: float
    harmonics: dict
    residual: dict
    mismatch: dict
    cycles: float
    warnings: tuple = ()

    def cycle_time(self, tau) -> np.ndarray:
        """Cycle time of lab time ``tau`` (s)."""
        return self.kick.frequency * (np.asarray(tau, dtype=np.float64) - self.tau0)

    def report(self) -> dict:
        """Figures of the fit for printing or a JSON summary (degrees, metres, Hz)."""
        out = {"frequency_hz": self.kick.frequency, "cycles": self.cycles,
               "frames": int(self.angles.tau.size),
               "swimming_velocity_m_s": float(np.hypot(*self.angles.velocity)),
               "shoulder_surge_m": self.angles.surge}
        for k in ("heave",) + JOINTS:
            unit = "m" if k == "heave" else "deg"
            out[f"{k}_harmonics"] = self.harmonics[k]
            out[f"{k}_residual_{unit}"] = self.residual[k]
            out[f"{k}_cycle_mismatch_{unit}"] = self.mismatch[k]
        return out


def _auto_fit(t, y, hmax: int):
    best = None
    for H in range(0, hmax + 1):
        if np.isfinite(y).sum() < 2 * (2 * H + 1):
            break
        f = fit_fourier(t, y, H)
        if best is None or f.bic < best[1].bic:
            best = (H, f)
    return best


def _mismatch(t: np.ndarray, y: np.ndarray) -> float:
    """RMS difference of the first and the last cycle of ``y`` at equal phase (cycle time t)."""
    m = np.isfinite(y)
    t, y = t[m], y[m]
    first = t <= t[0] + 1.0
    last = t >= t[-1] - 1.0
    tl, yl = t[last], y[last]
    # Phase of each first-cycle sample moved into the last cycle's time span.
    q = t[first] + np.ceil(tl[0] - t[first])
    q = np.where(q > tl[-1], q - 1.0, q)
    inside = (q >= tl[0]) & (q <= tl[-1])
    if not np.any(inside):
        return 0.0
    d = y[first][inside] - np.interp(q[inside], tl, yl)
    return float(np.sqrt(np.mean(d * d)))


def _kick_frequency(tau: np.ndarray, th: np.ndarray) -> float:
    """Step 4: one sinusoid through all angles, then the 3-harmonic residual minimised (Hz)."""
    Y = th / np.nanstd(th, axis=0).clip(1e-12)
    F0 = dominant_frequency(tau, Y)

    def cost(F):
        t = F * tau
        return sum(fit_fourier(t, Y[:, j], 3).rms ** 2 for j in range(5))

    return float(minimize_scalar(cost, bounds=(0.97 * F0, 1.03 * F0), method="bounded",
                                 options={"xatol": 1e-9 * F0}).x)


def _check_chain(markers: Markers, prone, unit: float) -> float:
    """Refuse markers ten times the size of the driven body; its fingertip-to-toe length (m).

    The size is the sum of the median segment lengths (arm, torso, thigh, shank, foot),
    of the markers and of the prone pivots (:func:`~undulate.motion.fit_checks.check_size`).
    """
    P = np.asarray(markers.P, dtype=np.float64)
    measured = float(np.nansum(np.nanmedian(np.linalg.norm(_segments(P), axis=-1), axis=0)))
    if prone is None:
        return measured
    pr = np.asarray(prone, dtype=np.float64)
    pr = pr[:, [0, 2]] if pr.shape == (6, 3) else pr
    expected = float(np.linalg.norm(_segments(pr), axis=-1).sum())
    if measured > 0 and expected > 0:
        check_size(markers.source, measured, expected, what="fingertip-to-toe chain of the "
                   "markers", unit=unit)
    return expected


def fit_kick(markers: Markers, *, prone=None, harmonics: int | str = "auto",
             frequency: float | None = None,
             periodic_tolerance: float = PERIODIC_TOLERANCE_DEG, unit: float = 1.0) -> KickFit:
    """Fit every joint angle and the heave as a Fourier series (module notes, steps 1–6).

    Parameters
    ----------
    markers : Markers
        As read by :func:`read_markers`.
    prone : ndarray, shape (6, 2) or (6, 3), optional
        Prone pivots of the body the motion will drive (body frame, m); the angles are
        measured from its prone segment directions.  Default a straight horizontal chain.
    harmonics : int or "auto"
        ``H`` for every channel, or ``"auto"`` (smallest BIC per channel).
    frequency : float, optional
        Kick frequency (Hz); estimated if not given.
    periodic_tolerance : float
        Degrees (see :data:`PERIODIC_TOLERANCE_DEG`).
    unit : float
        Metres per unit of the file the markers were read from (for the messages of the
        plausibility checks, :mod:`undulate.motion.fit_checks`).

    Returns
    -------
    KickFit

    Raises
    ------
    MotionError
        Too few frames for the harmonics, a jumping marker, non-periodic data, fewer than
        :data:`MIN_CYCLES` cycles; a chain ten times the size of ``prone``'s (a wrong
        unit), a frequency below 0.1 Hz (times not in seconds).
    """
    src = markers.source
    if frequency is not None and not float(frequency) > 0:
        raise MotionError(f"frequency {frequency!r}: must be positive (Hz)")
    ang = measure_angles(markers, prone=prone, frequency=frequency)
    length = _check_chain(markers, prone, unit)
    tau, th = ang.tau, ang.theta
    spread = float(np.nanmax(np.nanstd(th, axis=0)))
    if not spread > STILL_ANGLE:
        raise MotionError(
            f"{src}: the joint angles do not change (largest standard deviation "
            f"{math.degrees(spread):.2g} deg): the markers keep their places relative to each "
            "other, there is no kick to fit; check the marker columns"
        )
    if frequency is None:
        F = _kick_frequency(tau, th)
        # The angles do not depend on the velocity; the heave does: remove the velocity
        # again, fitted at the refined frequency.
        ang = measure_angles(markers, prone=prone, frequency=F)
    else:
        F = float(frequency)
    z = ang.heave - np.nanmean(ang.heave)
    check_frequency(src, F, given=frequency is not None)
    span = float(tau[-1] - tau[0])
    cycles = span * F
    if cycles < MIN_CYCLES:
        raise MotionError(
            f"{src}: the frames span {cycles:.2f} kick cycle(s) at {F:.3g} Hz; need at least "
            f"{MIN_CYCLES} to fit a periodic motion and check it; record longer"
        )
    per_cycle = 1.0 / (F * float(np.median(np.diff(tau))))
    hmax = min(MAX_HARMONICS, int(math.ceil(per_cycle / 2.0)) - 1)
    if harmonics != "auto":
        H = int(harmonics)
        if H < 1:
            raise MotionError(f"--harmonics {harmonics!r}: give a number >= 1 or 'auto'")
        if H > hmax:
            raise MotionError(
                f"{src}: {H} harmonic(s) need more than {2 * H} frames per cycle (Nyquist); "
                f"the data have {per_cycle:.1f}; use --harmonics {max(hmax, 1)} or fewer"
            )
    # Cycle time origin: heave's first harmonic at phase 0.
    h1 = fit_fourier(F * tau, z, 1).series
    # sin(2πFτ + φ) = sin(2πt) for t = F (τ − τ_0): τ_0 = −φ/(2πF)
    tau0 = float(-h1.phase[0] / (TWO_PI * F)) if h1.harmonics else 0.0
    t = F * (tau - tau0)
    fitted, Hs, res, mism = {}, {}, {}, {}
    chans = {"heave": z, **{n: th[:, j] for j, n in enumerate(JOINTS)}}
    for name, y in chans.items():
        n_ok = int(np.isfinite(y).sum())
        if harmonics == "auto":
            got = _auto_fit(t, y, hmax)
            if got is None:
                raise MotionError(f"{src}: {name}: {n_ok} valid sample(s); need at least 2")
            H_, f = got
        else:
            if n_ok < 2 * (2 * H + 1):
                raise MotionError(
                    f"{src}: {name}: {n_ok} valid sample(s) for {H} harmonic(s); need at least "
                    f"{2 * (2 * H + 1)}; use fewer harmonics or more frames"
                )
            H_, f = H, fit_fourier(t, y, H)
        series = f.series
        if name == "heave":
            series = FourierSeries(0.0, series.amplitude, series.phase)
        k = 1.0 if name == "heave" else 180.0 / math.pi
        fitted[name], Hs[name], res[name] = series, H_, f.rms * k
        mism[name] = _mismatch(t, y) * k
        noise = difference_noise(y) * k
        if name != "heave" and mism[name] > periodic_tolerance + 3.0 * math.sqrt(2.0) * noise:
            raise MotionError(
                f"{src}: not periodic: the {name} angle of the first and the last cycle differ "
                f"by {mism[name]:.2f} deg RMS (allowed {periodic_tolerance:g} deg plus three "
                f"times the sample noise {noise:.2f} deg); use a stretch of steady kicking"
            )
    # The heave's own fit (its H harmonics) sets cycle time 0 exactly: shift every series
    # by δ with φ_1 + 2πδ = 0 (phases gain 2πhδ) and move τ_0 by δ/F.
    if fitted["heave"].harmonics:
        delta = -float(fitted["heave"].phase[0]) / TWO_PI
        fitted = {n: s.shifted(delta) for n, s in fitted.items()}
        tau0 += delta / F
    kick = DolphinKick.from_series(fitted, F)
    warn = speed_warning(src, float(np.hypot(*ang.velocity)), length)
    return KickFit(kick=kick, angles=ang, tau0=tau0, harmonics=Hs, residual=res,
                   mismatch=mism, cycles=cycles, warnings=(warn,) if warn else ())


@dataclass(frozen=True)
class KickFitCurves:
    """What the figure of a kick fit shows, from :func:`kick_fit_curves`.

    Attributes
    ----------
    phase : ndarray, shape (n,)
        Cycle time of each sample, mod 1 (heave phase 0).
    grid : ndarray, shape (400,)
        Cycle times ``0 … 1`` where the fitted series are given.
    channels : tuple of (str, ndarray, ndarray, str, float, int)
        The heave, then each angle of :data:`JOINTS`: its name, the measured values
        (n,), the fitted series on :attr:`grid`, the unit shown (the heave in mm about
        its mean, the angles in degrees), the RMS residual in that unit and the
        number of harmonics.
    frequency : float
        Cycle frequency (Hz).
    cycles : float
        Cycles the record spans.
    """

    phase: np.ndarray
    grid: np.ndarray
    channels: tuple
    frequency: float
    cycles: float


def kick_fit_curves(fit: KickFit) -> KickFitCurves:
    """Every measured angle and the heave, and its fitted series, over cycle time.

    Parameters
    ----------
    fit : KickFit

    Returns
    -------
    KickFitCurves
        Drawn by :func:`undulate.outputs.figures.fits.plot_kick_fit`.
    """
    t = fit.cycle_time(fit.angles.tau)
    ph = np.mod(t, 1.0)
    tg = np.linspace(0.0, 1.0, 400)
    chans = [("heave", 1e3 * (fit.angles.heave - np.nanmean(fit.angles.heave)), 1e3, "mm")]
    chans += [(n, np.degrees(fit.angles.theta[:, j]), 180.0 / math.pi, "deg")
              for j, n in enumerate(JOINTS)]
    channels = []
    for name, y, k, unit in chans:
        s = fit.kick.series(name)
        r = fit.residual[name] * (1e3 if name == "heave" else 1.0)
        channels.append((name, y, k * s(tg), unit, r, fit.harmonics[name]))
    return KickFitCurves(phase=ph, grid=tg, channels=tuple(channels),
                         frequency=fit.kick.frequency, cycles=fit.cycles)


def _num(v: float) -> str:
    return f"{float(v):.10g}"


def _list(vs) -> str:
    return "[" + ", ".join(_num(v) for v in vs) + "]"


def kick_config_text(fit: KickFit, *, source: str = "markers") -> str:
    """A configuration (TOML text) that runs the fitted kick on the built-in swimmer.

    Parameters
    ----------
    fit : KickFit
    source : str
        Name of the marker file, for the header comment.

    Returns
    -------
    str
        ``[body] kind = "human"`` and a ``[kick]`` table with ``frequency``,
        ``shoulder_heave = {amplitude = [...], phase = [...]}`` (metres, degrees) and per
        joint ``{mean, amplitude = [...], phase = [...]}`` (degrees), harmonic ``h`` at
        list position ``h``.
    """
    k = fit.kick
    lines = [
        f"# The dolphin kick fitted to {comment_text(source)} (undulate fit kick): every joint "
        "angle and",
        "# the shoulder heave a Fourier series  mean + sum_h A_h sin(2 pi h t + phi_h)",
        "# (METHODS §3, (M5), (M6)); angles and phases in degrees, phases relative to the",
        "# heave's first harmonic, the heave in metres.  RMS residual per channel:",
        "#   " + ", ".join(f"{n} {fit.residual[n]:.3g} {'m' if n == 'heave' else 'deg'}"
                         for n in ("heave",) + JOINTS),
        "",
        "[body]",
        'kind = "human"',
        "",
        "[kick]",
        f"frequency = {_num(k.frequency)}   # Hz",
    ]
    h = k.degrees("heave")
    lines.append(f"shoulder_heave = {{ amplitude = {_list(h['amplitude'])}, "
                 f"phase = {_list(h['phase'])} }}")
    for n in JOINTS:
        d = k.degrees(n)
        lines.append(f"{n} = {{ mean = {_num(d['mean'])}, amplitude = {_list(d['amplitude'])}, "
                     f"phase = {_list(d['phase'])} }}")
    return "\n".join(lines) + "\n"
