"""Fit a fish backbone motion ``f(X, t)`` to digitized midlines (METHODS §2).

Input: rows ``t, node, x, y`` in the lab frame (seconds; positions in any unit, times
``unit`` metres), nodes numbered from the nose to the tail, missing samples empty or
NaN.  Steps (:func:`fit_wave`):

1. Frames whose first or last node is missing, or with fewer than
   :data:`~undulate.motion.midlines.MIN_NODE_FRACTION` of the nodes, are dropped (and
   counted).  A node whose frame-to-frame step is larger than
   :data:`~undulate.motion.midlines.JUMP_FACTOR` times its median step and than
   :data:`~undulate.motion.midlines.JUMP_SPACING` node spacings is refused as a
   tracking jump (steps 1–4: :mod:`undulate.motion.midlines`).
2. The mean yaw is removed: the lab frame is turned so that the mean angle of the
   chord nose → tail is ``+x`` (the constant of a fit of that angle by a constant
   and three harmonics at the cycle frequency, so that a part cycle does not tilt
   it; this works for free swimming and for a flow tank alike).
3. Each frame is parametrised by arc length ``s`` (a cubic spline through the nodes
   over the cumulative chord length); the body length ``L`` is the median frame
   length and the fix point sits at the arc-length fraction ``fix_fraction`` from
   the nose (METHODS §7 default 0.2).  The fix point's position is subtracted per
   frame: the model's fix point does not move (``f(0, t) = 0``), so the measured
   surge and sway of that point are removed and reported.  The samples are then
   ``(X_i, τ_i, w_i)``: axial coordinate from the fix point, time, lateral offset.
4. The frequency is the maximum of the sum over nodes of the one-sinusoid
   periodogram, refined by a bounded scalar search; periodicity is checked by
   comparing the first and the last cycle (their RMS difference may be at most
   :data:`PERIODIC_TOLERANCE` of the RMS offset plus ``3√2`` times the sample noise,
   estimated from fourth differences in time).
5. Classic form (M16) ``f = E(X) sin(c X − 2π t)``, ``E(X) = Σ_{k=1..d} p_k (X/L)^k``,
   ``t = F (τ − τ_0)``: nonlinear least squares over ``p``, ``c``, ``F`` and
   ``τ_0`` from a start found node by node.  With ``d = 2`` this is (M1) with
   ``a = p_2/L²`` and ``b = p_1/L``.
6. Tabulated form: a :class:`~undulate.motion.fourier.TabulatedWave` (Chebyshev degree
   ``K`` in ``X`` × ``H`` harmonics in ``t``) by linear least squares on the same
   cycle times, ``K`` (and ``H`` unless given) by the smallest BIC.

Both report the fraction of the data's variance they explain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares

from undulate.errors import MotionError
from undulate.limits import MIN_LENGTH
from undulate.motion.fit_checks import (
    check_fish_length,
    check_frequency,
    lateral_excursion,
    node_order,
    speed_warning,
)
from undulate.motion.fourier import (
    TWO_PI,
    TabulatedFit,
    TabulatedWave,
    fit_tabulated_wave,
    sinusoid_fit,
    tabulated_design,
)
from undulate.motion.midlines import (
    Midlines,
    WaveSamples,
    cycle_mismatch,
    estimate_frequency,
    least_sway_fraction,
    prepare_midlines,
    sample_noise,
)

#: Fewest cycles the data must span (frequency and periodicity need more than one).
MIN_CYCLES = 1.5
#: First and last cycle may disagree by this fraction of the RMS lateral displacement
#: (plus three times the noise) before the data are refused as non-periodic.
PERIODIC_TOLERANCE = 0.35
#: Chebyshev degrees tried for the tabulated wave, and the most harmonics tried.
DEGREES = tuple(range(2, 15))
MAX_HARMONICS = 6
#: Most samples (frames × nodes) a wave is fitted to: the tabulated fit's design matrix
#: holds up to 14 × 13 columns of doubles per sample (100,000 samples: 146 MB, and as
#: much for its QR factor), and its six QR factorisations take the time (30,000
#: samples: 57 s in all, 32 s of QR).
MAX_SAMPLES = 100_000
#: RMS lateral offset (a share of the length) below which midlines do not bend at all.
STRAIGHT_SHARE = 1e-6
#: Least fraction of the lateral offsets' variance the tabulated wave must explain: the
#: built-in trout's synthetic midlines 99.9 %, the lamprey's of the docs 96.6 %,
#: midline nodes placed at random about 0 %.
MIN_EXPLAINED = 0.5


@dataclass(frozen=True)
class ClassicWave:
    """``f(X, t) = E(X) sin(c X − 2π t)``, ``E = Σ_{k=1..d} p_k (X/L)^k`` (M1 for d = 2).

    Attributes
    ----------
    envelope : ndarray, shape (d,)
        ``p_1 … p_d`` (m).
    c : float
        Wave number (1/m); wavelength ``2π/c``.
    frequency : float
        ``F`` (Hz).
    tau0 : float
        Time (s) of cycle time 0.
    length : float
        ``L`` (m).
    explained : float
        Fraction of the data's variance explained.
    rms : float
        RMS residual (m).
    sd : dict of str to float
        Standard errors of ``frequency``, ``c``, ``a`` and ``b`` (their units) from the
        least-squares covariance ``σ² (JᵀJ)⁻¹`` at the solution.
    """

    envelope: np.ndarray
    c: float
    frequency: float
    tau0: float
    length: float
    explained: float
    rms: float
    sd: dict = field(default_factory=dict)

    @property
    def a(self) -> float:
        """(M1) ``a`` (1/m): ``p_2 / L²`` (0 for a linear envelope)."""
        return float(self.envelope[1] / self.length**2) if self.envelope.size > 1 else 0.0

    @property
    def b(self) -> float:
        """(M1) ``b``: ``p_1 / L``."""
        return float(self.envelope[0] / self.length)

    def f(self, X, t) -> np.ndarray:
        """``f(X, t)`` (m) at cycle time ``t``."""
        X = np.asarray(X, dtype=np.float64)
        phase = self.c * X - TWO_PI * np.asarray(t)
        return _envelope(self.envelope, X / self.length) * np.sin(phase)

    def expression(self) -> tuple[str, dict]:
        """The motion as a :class:`undulate.motion.Wave` expression and its parameters.

        ``d = 2`` gives the trout form ``(a*X**2 + b*X)*sin(c*X - 2*pi*t)`` of (M1); a
        higher degree adds ``p3*X**3 …`` with ``p_k = envelope_k / L^k``.
        """
        names = {1: "b", 2: "a"}
        params = {"c": float(self.c)}
        terms = []
        for k, p in enumerate(self.envelope, start=1):
            name = names.get(k, f"p{k}")
            params[name] = float(p / self.length**k)
            terms.append(f"{name}*X**{k}" if k > 1 else f"{name}*X")
        return f"({' + '.join(reversed(terms))})*sin(c*X - 2*pi*t)", params


def _envelope(p, u):
    out = np.zeros_like(np.asarray(u, dtype=np.float64))
    for k in range(len(p), 0, -1):
        out = (out + p[k - 1]) * u
    return out


def fit_classic(samples: WaveSamples, frequency: float, *, degree: int = 2) -> ClassicWave:
    """Step 5: the classic travelling wave by nonlinear least squares (see the module notes).

    Parameters
    ----------
    samples : WaveSamples
    frequency : float
        Start value of ``F`` (Hz).
    degree : int
        Envelope degree ``d >= 1``.

    Returns
    -------
    ClassicWave
    """
    L = samples.length
    tau, X, W = samples.tau, samples.X, samples.W
    a, b, _ = sinusoid_fit(tau, W, frequency)
    # a cos ωτ + b sin ωτ = E sin(θ − ωτ) with θ = cX + ωτ0: E sin θ = a, −E cos θ = b.
    Xn = np.nanmean(X, axis=0)
    amp = np.hypot(a, b)
    theta = np.unwrap(np.arctan2(a, -b))
    back = Xn > 0.25 * Xn.max()
    wts = amp[back]
    c0, th0 = np.polyfit(Xn[back], theta[back], 1, w=wts)
    # Signed envelope at the start phase, then its polynomial.
    thm = c0 * Xn + th0
    env = a * np.sin(thm) - b * np.cos(thm)
    V = np.stack([(Xn / L) ** k for k in range(1, degree + 1)], axis=1)
    p0, *_ = np.linalg.lstsq(V, env, rcond=None)
    tau0 = th0 / (TWO_PI * frequency)
    m = np.isfinite(W)
    Xs, ts, ws = X[m], np.broadcast_to(tau[:, None], X.shape)[m], W[m]
    tref = float(np.mean(tau))  # centre the time so that F and τ0 decouple

    def resid(q):
        F, t0, c = q[0], q[1], q[2]
        return _envelope(q[3:], Xs / L) * np.sin(c * Xs - TWO_PI * F * (ts - tref - t0)) - ws

    q0 = np.concatenate([[frequency, tau0 - tref, c0], p0])
    # The start phase is only known modulo a period: try the start and half a period on.
    best = None
    for dt0 in (0.0, 0.5 / frequency):
        for sgn in (1.0, -1.0):
            qs = q0.copy()
            qs[1] += dt0
            qs[3:] *= sgn
            sol = least_squares(resid, qs, x_scale="jac", method="lm")
            if best is None or sol.cost < best.cost:
                best = sol
    q = best.x
    F, c, p = float(q[0]), float(q[2]), np.array(q[3:])
    t0 = float(q[1]) + tref
    if F < 0:
        F, t0, c, p = -F, t0, -c, -p
    # Normalise: the first envelope coefficient >= 0 (a half-period time shift flips E).
    if p[0] < 0:
        p, t0 = -p, t0 + 0.5 / F
    t0 = tau[0] + math.fmod(t0 - tau[0], 1.0 / F)
    r = best.fun
    rss = float(r @ r)
    tss = float(np.sum((ws - ws.mean()) ** 2))
    cov = np.linalg.pinv(best.jac.T @ best.jac) * rss / max(ws.size - q.size, 1)
    sd = np.sqrt(np.diag(cov))
    sds = {"frequency": float(sd[0]), "c": float(sd[2]),
           "b": float(sd[3] / L), "a": float(sd[4] / L**2) if degree > 1 else 0.0}
    return ClassicWave(envelope=p, c=c, frequency=F, tau0=t0, length=L,
                       explained=1.0 - rss / tss, rms=math.sqrt(rss / ws.size), sd=sds)


# ---------------------------------------------------------------------- tabulated
def fit_tabulated(samples: WaveSamples, frequency: float, tau0: float, *,
                  harmonics: int | None = None, degree: int | None = None) -> tuple[
                      TabulatedFit, int, int]:
    """Step 6: the tabulated wave on cycle times ``t = F (τ − τ_0)``.

    Parameters
    ----------
    samples : WaveSamples
    frequency, tau0 : float
        Cycle frequency (Hz) and time origin (s), from the classic fit.
    harmonics, degree : int, optional
        ``H`` and ``K``; each one not given is chosen by the smallest BIC
        (``H`` in 1..MAX_HARMONICS, ``K`` in :data:`DEGREES`).

    Returns
    -------
    fit : TabulatedFit
    degree, harmonics : int
        The ``K`` and ``H`` used.
    """
    L, sf = samples.length, samples.fix_fraction
    m = np.isfinite(samples.W)
    X = samples.X[m]
    t = (frequency * (np.broadcast_to(samples.tau[:, None], samples.X.shape) - tau0))[m]
    w = samples.W[m]
    X_lo, X_hi = -sf * L, (1.0 - sf) * L
    frames = samples.tau.size
    per_cycle = 1.0 / (frequency * float(np.median(np.diff(samples.tau))))
    Hs = [harmonics] if harmonics is not None else [
        h for h in range(1, MAX_HARMONICS + 1) if 2 * h < per_cycle]
    if harmonics is not None and 2 * harmonics >= per_cycle:
        raise MotionError(
            f"{harmonics} harmonic(s) need more than {2 * harmonics} frames per cycle; the "
            f"data have {per_cycle:.1f}; ask for fewer harmonics"
        )
    nodes = samples.X.shape[1]
    Ks = [degree] if degree is not None else [k for k in DEGREES if k < nodes - 1]
    # The columns of degree K are the first K (2H + 1) of those of degree K_max, so one QR
    # per H gives the residual of every K: RSS_K = |w|² − Σ_{i < K(2H+1)} (Qᵀw)_i².
    best = None
    n = X.size
    ww = float(w @ w)
    for H in Hs:
        ok = [K for K in Ks if n >= 2 * K * (2 * H + 1) and frames >= 2 * (2 * H + 1)]
        if not ok:
            continue
        A = tabulated_design(X, t, X_lo, X_hi, max(ok), H)
        A /= np.sqrt(np.mean(A * A, axis=0)).clip(1e-300)
        Q, _ = np.linalg.qr(A)
        cum = np.cumsum((Q.T @ w) ** 2)
        for K in ok:
            p = K * (2 * H + 1)
            rss = max(ww - float(cum[p - 1]), 1e-300)
            bic = n * math.log(rss / n) + p * math.log(n)
            if best is None or bic < best[0]:
                best = (bic, K, H)
    if best is None:
        raise MotionError(
            f"too few samples ({X.size} over {frames} frames) for a tabulated wave; give more "
            f"frames or fewer harmonics"
        )
    _, K, H = best
    fit = fit_tabulated_wave(X, t, w, X_lo=X_lo, X_hi=X_hi, degree=K, harmonics=H)
    return fit, K, H


# --------------------------------------------------------------------------- all
@dataclass(frozen=True)
class WaveFit:
    """The result of :func:`fit_wave`.

    Attributes
    ----------
    samples : WaveSamples
    classic : ClassicWave
    tabulated : TabulatedWave
    tabulated_explained, tabulated_rms : float
        Explained variance fraction and RMS residual (m) of the tabulated wave.
    degree, harmonics : int
        ``K`` and ``H`` of the tabulated wave.
    cycles : float
        Cycles spanned by the frames used.
    mismatch : float
        RMS difference of the first and the last cycle (m).
    sway : float
        Peak-to-peak lateral excursion of the fix point in the lab frame (m), after
        removing its mean line: what the model (fix point at rest) leaves out.
    speed : float
        Mean swimming speed of the fix point (m/s).
    warnings : tuple of str
        Implausible figures that did not stop the fit (:mod:`undulate.motion.fit_checks`).
    coef_sd : ndarray
        Standard error of each coefficient of the tabulated wave (shape of its ``coef``),
        m, from the least-squares covariance.
    frame_sd : float
        Largest standard error of the tabulated ``f`` at the samples (m): how far the
        fitted frames may be from the true ones by the fit's own account.
    """

    samples: WaveSamples
    classic: ClassicWave
    tabulated: TabulatedWave
    tabulated_explained: float
    tabulated_rms: float
    degree: int
    harmonics: int
    cycles: float
    mismatch: float
    sway: float
    speed: float = 0.0
    warnings: tuple = ()
    coef_sd: np.ndarray | None = None
    frame_sd: float = math.nan

    def report(self) -> dict:
        """Figures of the fit (SI units) for printing or a JSON summary."""
        cl = self.classic
        return {
            "frames": int(self.samples.tau.size), "frames_dropped": self.samples.dropped,
            "length_m": self.samples.length, "cycles": self.cycles,
            "frequency_hz": cl.frequency, "a_per_m": cl.a, "b": cl.b, "c_per_m": cl.c,
            "wavelength_m": TWO_PI / abs(cl.c) if cl.c else math.inf,
            "classic_explained": cl.explained, "classic_rms_m": cl.rms,
            "tabulated_explained": self.tabulated_explained,
            "tabulated_rms_m": self.tabulated_rms, "tabulated_degree": self.degree,
            "tabulated_harmonics": self.harmonics, "cycle_mismatch_m": self.mismatch,
            "fix_point_sway_m": self.sway, "length_spread": self.samples.length_spread,
            "speed_m_s": self.speed, "fix_fraction": self.samples.fix_fraction,
            "sd": {"frequency_hz": cl.sd.get("frequency"), "a_per_m": cl.sd.get("a"),
                   "b": cl.sd.get("b"), "c_per_m": cl.sd.get("c"),
                   "tabulated_coef_m": None if self.coef_sd is None else
                   self.coef_sd[1:].tolist(), "tabulated_frame_max_m": self.frame_sd},
        }


def fit_wave(mid: Midlines, *, fix_fraction: float | None = 0.2,
             harmonics: int | None = None,
             degree: int | None = None, envelope_degree: int = 2,
             frequency: float | None = None,
             periodic_tolerance: float = PERIODIC_TOLERANCE, unit: float = 1.0) -> WaveFit:
    """Fit the classic and the tabulated backbone motion to midlines (module notes).

    Parameters
    ----------
    mid : Midlines
        As read by :func:`read_midlines`.
    fix_fraction : float or None
        Fix point as a fraction of the arc length from the nose; None: the point that
        sways least (:func:`~undulate.motion.midlines.least_sway_fraction`).
    harmonics, degree : int, optional
        Harmonics ``H`` and Chebyshev degree ``K`` of the tabulated wave (default: BIC).
    envelope_degree : int
        Degree ``d`` of the classic envelope (2: the (M1) form).
    frequency : float, optional
        Tail-beat frequency (Hz) if known; else estimated.
    periodic_tolerance : float
        Largest first-to-last-cycle RMS difference as a fraction of the RMS offset.
    unit : float
        Metres per unit of the file the midlines were read from (for the messages of the
        plausibility checks, :mod:`undulate.motion.fit_checks`).

    Returns
    -------
    WaveFit

    Raises
    ------
    MotionError
        Bad data: more than :data:`MAX_SAMPLES` samples, spanning less than
        :data:`~undulate.limits.MIN_LENGTH`, midlines that do not bend, too few frames or
        cycles, a jumping node, non-periodic motion, a wave explaining less than
        :data:`MIN_EXPLAINED` of the data; implausible figures
        (:mod:`undulate.motion.fit_checks`): midlines longer than 30 m, a frequency below
        0.1 Hz, nodes numbered from the tail.
    """
    src = mid.source
    n = int(np.isfinite(mid.xy[..., 0]).sum())
    if n > MAX_SAMPLES:
        raise MotionError(
            f"{src}: {n:,} samples ({mid.t.size:,} frames × {mid.nodes.size:,} nodes); at most "
            f"{MAX_SAMPLES:,} are fitted: use every k-th frame, a stretch of the record "
            "(--start, --stop) or fewer nodes"
        )
    extent = float(np.nanmax(mid.xy) - np.nanmin(mid.xy)) if np.isfinite(mid.xy).any() else 0.0
    if not extent >= MIN_LENGTH:
        raise MotionError(f"{src}: the midlines span {extent:.3g} m, less than {MIN_LENGTH:g} m; "
                          "check the unit (--unit, metres per unit of the file)")
    s = prepare_midlines(mid, fix_fraction=0.2 if fix_fraction is None else fix_fraction)
    check_fish_length(src, s.length, unit=unit)
    bend = float(np.sqrt(np.nanmean(s.W**2)))
    if not bend > STRAIGHT_SHARE * s.length:
        raise MotionError(
            f"{src}: the midlines do not bend (RMS lateral offset {bend:.3g} m for a length of "
            f"{s.length:.3g} m): there is no wave to fit; check the x and y columns"
        )
    F = estimate_frequency(s.tau, s.W) if frequency is None else float(frequency)
    if not F > 0:
        raise MotionError(f"frequency {frequency!r}: must be positive (Hz)")
    check_frequency(src, F, given=frequency is not None)
    if fix_fraction is None:
        fix_fraction = least_sway_fraction(mid, period=1.0 / F)
    s = prepare_midlines(mid, fix_fraction=fix_fraction, period=1.0 / F)
    span = float(s.tau[-1] - s.tau[0])
    cycles = span * F
    if cycles < MIN_CYCLES:
        raise MotionError(
            f"{src}: the frames span {cycles:.2f} cycle(s) at {F:.3g} Hz; need at least "
            f"{MIN_CYCLES} to fit a periodic motion and check it; record longer"
        )
    cl = fit_classic(s, F, degree=envelope_degree)
    tab, K, H = fit_tabulated(s, cl.frequency, cl.tau0, harmonics=harmonics, degree=degree)
    mism, wrms = cycle_mismatch(s.tau, s.W, cl.frequency)
    limit = periodic_tolerance * wrms + 3.0 * math.sqrt(2.0) * sample_noise(s.W)
    if mism > limit:
        raise MotionError(
            f"{src}: not periodic: the first and the last cycle differ by {mism:.3g} m RMS "
            f"({mism / wrms:.0%} of the RMS lateral offset {wrms:.3g} m; allowed "
            f"{limit:.3g} m); use a stretch of steady swimming"
        )
    if tab.explained < MIN_EXPLAINED:
        raise MotionError(
            f"{src}: the fitted wave explains {tab.explained:.1%} of the variance of the "
            f"lateral offsets (at least {MIN_EXPLAINED:.0%} for one periodic wave): the data "
            "are mostly scatter; check the node order (nose to tail), the columns and the "
            "frames used"
        )
    # after the scatter check: nodes at random would point either way
    warnings = [node_order(src, lateral_excursion(mid.t, mid.xy, s.heading), cl.c)]
    fp = s.fix_path
    lat = np.array([-math.sin(s.heading), math.cos(s.heading)])
    side = fp @ lat
    A = np.stack([np.ones_like(s.tau), s.tau], axis=1)
    side = side - A @ np.linalg.lstsq(A, side, rcond=None)[0]
    speed = float(np.hypot(*np.linalg.lstsq(A, fp, rcond=None)[0][1]))
    warnings.append(speed_warning(src, speed, s.length))
    return WaveFit(samples=s, classic=cl, tabulated=tab.wave, tabulated_explained=tab.explained,
                   tabulated_rms=tab.rms, degree=K, harmonics=H, cycles=cycles, mismatch=mism,
                   sway=float(np.ptp(side)), speed=speed,
                   warnings=tuple(w for w in warnings if w), coef_sd=tab.stderr,
                   frame_sd=_frame_sd(s, tab, cl))


def _frame_sd(s: WaveSamples, tab: TabulatedFit, cl: ClassicWave) -> float:
    """Largest standard error (m) of the tabulated ``f`` at the samples' ``(X, t)``."""
    m = np.isfinite(s.W)
    t = cl.frequency * (np.broadcast_to(s.tau[:, None], s.X.shape) - cl.tau0)
    w = tab.wave
    A = tabulated_design(s.X[m], t[m], w.X_lo, w.X_hi, w.degree, w.harmonics)
    return float(np.sqrt(np.einsum("ij,jk,ik->i", A, tab.covariance, A).max()))


@dataclass(frozen=True)
class WaveFitCurves:
    """What the figure of a wave fit shows (metres, seconds), from :func:`wave_fit_curves`.

    Attributes
    ----------
    nodes : tuple of (int, ndarray, ndarray, ndarray, ndarray)
        Four nodes from the nose to the tail: the node's index, then at its samples
        present the times ``τ`` (s), the measured offsets ``w``, and the classic and
        the tabulated wave there (m).
    midlines : tuple of (float, ndarray, ndarray, ndarray, ndarray, ndarray)
        Four frames spread evenly over the cycle (those nearest the cycle times 0,
        1/4, 1/2 and 3/4): the cycle time ``t`` mod 1, the measured ``X`` and ``w`` of
        the nodes present (m), 200 axial coordinates over that frame's data (from its
        first to its last node, m), and the classic and the tabulated wave there (m):
        the waves are not drawn where no data constrain them.
    classic_explained, tabulated_explained : float
        Fractions of the data's variance each wave explains.
    length : float
        Body length ``L`` (m).
    frequency : float
        Cycle frequency ``F`` (Hz).
    """

    nodes: tuple
    midlines: tuple
    classic_explained: float
    tabulated_explained: float
    length: float
    frequency: float


def even_phase_frames(t: np.ndarray, n: int) -> list[int]:
    """The frames whose cycle phases are nearest ``0, 1/n, …, (n − 1)/n``, all different.

    Parameters
    ----------
    t : ndarray, shape (F,)
        Cycle time of each frame.
    n : int
        Frames wanted (at most ``F``).

    Returns
    -------
    list of int
        Frame indices in the order of the target phases; the earliest frame among equally
        near ones, so the frames come from the first cycles where they can.
    """
    phase = np.mod(t, 1.0)
    picked: list[int] = []
    for q in np.arange(n) / n:
        d = np.abs(np.mod(phase - q + 0.5, 1.0) - 0.5)
        d[picked] = np.inf
        picked.append(int(np.argmin(d)))
    return picked


def wave_fit_curves(fit: WaveFit) -> WaveFitCurves:
    """The data against both fits: the offsets over time at four nodes, and four midlines.

    Parameters
    ----------
    fit : WaveFit

    Returns
    -------
    WaveFitCurves
        Drawn by :func:`undulate.outputs.figures.fits.plot_wave_fit`.
    """
    s, cl, tab = fit.samples, fit.classic, fit.tabulated
    t = cl.frequency * (s.tau - cl.tau0)
    N = s.X.shape[1]
    picks = sorted({int(round(q * (N - 1))) for q in (0.0, 0.4, 0.7, 1.0)})
    nodes = []
    for i in picks:
        m = np.isfinite(s.W[:, i])
        nodes.append((i, s.tau[m], s.W[m, i], cl.f(s.X[m, i], t[m]), tab.f(s.X[m, i], t[m])))
    midlines = []
    for k in even_phase_frames(t, 4):
        m = np.isfinite(s.W[k])
        Xg = np.linspace(float(s.X[k, m].min()), float(s.X[k, m].max()), 200)
        midlines.append((t[k] % 1, s.X[k, m], s.W[k, m], Xg, cl.f(Xg, t[k]), tab.f(Xg, t[k])))
    return WaveFitCurves(nodes=tuple(nodes), midlines=tuple(midlines),
                         classic_explained=cl.explained,
                         tabulated_explained=fit.tabulated_explained, length=s.length,
                         frequency=cl.frequency)


def comment_text(text: str) -> str:
    """``text`` safe in a comment line of a configuration: no line end, no control character.

    Control characters and what is not UTF-8 (a file name's undecodable bytes) are shown
    as backslash escapes.
    """
    text = text.encode("utf-8", "backslashreplace").decode("utf-8")
    return "".join(c if c.isprintable() else c.encode("unicode_escape").decode() for c in text)


def toml_string(text: str) -> str:
    """``text`` as a TOML basic string (quotes, backslashes and control characters escaped)."""
    out = []
    for c in text:
        if c in '"\\':
            out.append("\\" + c)
        elif ord(c) < 0x20 or ord(c) == 0x7F:
            out.append(f"\\u{ord(c):04x}")
        else:
            out.append(c)
    return '"' + "".join(out) + '"'


def uncertainty_comments(fit: WaveFit) -> list[str]:
    """Comment lines of the fit's own uncertainty (one standard error, least squares).

    Parameters
    ----------
    fit : WaveFit

    Returns
    -------
    list of str
        The classic form's ``a``, ``b``, ``c`` and frequency with their standard errors,
        the tabulated wave's largest frame error, and its coefficients' standard errors
        (rows ``k = 1..K`` of the Chebyshev degree, columns ``1, cos 2πt, sin 2πt, …``).
    """
    cl, sd = fit.classic, fit.classic.sd
    out = [f"# uncertainty (1 standard error, least squares; assumes independent noise): "
           f"frequency {cl.frequency:.6g} ± {sd.get('frequency', math.nan):.2g} Hz, "
           f"c {cl.c:.5g} ± {sd.get('c', math.nan):.2g} 1/m, b {cl.b:.4g} ± "
           f"{sd.get('b', math.nan):.2g}, a {cl.a:.4g} ± {sd.get('a', math.nan):.2g} 1/m;",
           f"#   tabulated f within ± {1e3 * fit.frame_sd:.2g} mm at every sample; its "
           "coefficients' standard errors (m), rows k = 1..K, columns 1, cos, sin, ...:"]
    if fit.coef_sd is not None:
        out += ["#     [" + ", ".join(f"{v:.2g}" for v in row) + "]" for row in fit.coef_sd[1:]]
    return out


def wave_config_text(fit: WaveFit, table: str, *, source: str = "midlines") -> str:
    """A configuration (TOML text) that runs the fitted tabulated wave on the built-in fish.

    Parameters
    ----------
    fit : WaveFit
    table : str
        File name of the wave table (:func:`undulate.motion.fourier.write_wave_table`), relative
        to the configuration.
    source : str
        Name of the midline file, for the header comment.

    Returns
    -------
    str
        ``[body]`` the built-in fish at the midlines' length with the fix point at the
        fitted arc-length fraction; ``[motion]`` the table with its degree and harmonics
        and the frequency; the classic form as a commented alternative.
    """
    s, cl = fit.samples, fit.classic
    text, params = cl.expression()
    pars = ", ".join(f"{k} = {v:.10g}" for k, v in sorted(params.items()))
    lines = [
        f"# The fish wave fitted to {comment_text(source)} (undulate fit wave), METHODS §2:",
        f"#   tabulated f(X, t): Chebyshev degree {fit.degree} x {fit.harmonics} harmonic(s), "
        f"explains {fit.tabulated_explained:.1%} of the data",
        f"#   classic {text}: explains {cl.explained:.1%}",
        f"#   {fit.samples.tau.size} frames over {fit.cycles:.2f} cycles; the fix point's "
        f"sway ({fit.sway:.3g} m peak to peak) is not modelled",
        *uncertainty_comments(fit),
        "# The body is the built-in fish shape at the midlines' length.",
        "",
        "[body]",
        'kind = "fish"',
        f"length = {s.length:.10g}        # m, the midlines' median arc length",
        f"fix_point = [{s.fix_fraction * s.length:.10g}, 0.0, 0.0]   # m behind the nose "
        f"({s.fix_fraction:g} L)",
        "",
        "[motion]",
        f"frequency = {cl.frequency:.10g}   # Hz",
        f"table = {toml_string(table)}",
        f"degree = {fit.degree}",
        f"harmonics = {fit.harmonics}",
        "# the classic form instead (remove table, degree and harmonics):",
        f'# expression = "{text}"',
        f"# parameters = {{ {pars} }}",
    ]
    return "\n".join(lines) + "\n"
