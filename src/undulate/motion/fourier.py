"""Periodic motions from measurements: Fourier series in time and a tabulated wave ``f(X, t)``.

Two building blocks for motions that come from data (METHODS §3, §2):

- :class:`FourierSeries`, ``q(t) = mean + Σ_h A_h sin(2π h t + φ_h)`` of the
  dimensionless cycle time ``t``, with exact derivatives in ``t``.  With one
  harmonic it is the joint angle (M6) (or the heave (M5)) to the last bit.
  :func:`fit_fourier` fits one to samples by linear least squares.
- :class:`TabulatedWave`, a backbone motion ``f(X, t)`` that is a Chebyshev
  series in ``X`` times a Fourier series in ``t``.  It has every derivative the
  fish methods ask of a motion exactly (``f``, ``f_X``, ``f_XX`` for the
  mappings and the table kernel, ``f_t`` and ``f_Xt`` for velocities, and the
  whole Taylor column ``f, f', …, f^(n)`` at a point for the Taylor solver of
  (M3)), and ``f(0, t) = 0`` holds by construction (to rounding).  :func:`fit_tabulated_wave`
  fits one to scattered samples ``(X_i, t_i, w_i)``, e.g. digitized midlines.

Only numpy is needed; the objects take and return plain arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import scipy.linalg
from numpy.polynomial import chebyshev as cheb
from scipy.optimize import minimize_scalar

from undulate.atomic import atomic_path
from undulate.errors import MotionError
from undulate.inputs import read_input_text

TWO_PI = 2.0 * math.pi


# --------------------------------------------------------------------------- series in t
@dataclass(frozen=True)
class FourierSeries:
    """A periodic function of the cycle time, ``q(t) = mean + Σ_h A_h sin(2π h t + φ_h)`` (M13).

    Attributes
    ----------
    mean : float
        Constant term (units of ``q``).
    amplitude : ndarray, shape (H,)
        ``A_1 … A_H`` (units of ``q``); harmonic ``h`` is entry ``h − 1``.
    phase : ndarray, shape (H,)
        ``φ_1 … φ_H`` in radians.

    Notes
    -----
    With ``H = 1`` this is (M6) ``θ_0 + A sin(2π t + φ)`` (and (M5) with ``mean = 0``),
    evaluated with the same floating-point operations, so the single-sinusoid motion is
    reproduced exactly.  ``H = 0`` is a constant.
    """

    mean: float = 0.0
    amplitude: np.ndarray = field(default_factory=lambda: np.zeros(0))
    phase: np.ndarray = field(default_factory=lambda: np.zeros(0))

    def __post_init__(self):
        try:
            mean = float(self.mean)
            amp = np.array(self.amplitude, dtype=np.float64).reshape(-1)
            ph = np.array(self.phase, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            raise MotionError(
                f"Fourier series: mean {self.mean!r}, amplitude {self.amplitude!r}, phase "
                f"{self.phase!r}: expected a number and two lists of numbers"
            ) from None
        if amp.shape != ph.shape:
            raise MotionError(
                f"Fourier series: {amp.size} amplitude(s) but {ph.size} phase(s); give one "
                f"phase per harmonic"
            )
        if not (math.isfinite(mean) and np.all(np.isfinite(amp)) and np.all(np.isfinite(ph))):
            raise MotionError("Fourier series: mean, amplitudes and phases must be finite")
        amp.setflags(write=False)
        ph.setflags(write=False)
        object.__setattr__(self, "mean", mean)
        object.__setattr__(self, "amplitude", amp)
        object.__setattr__(self, "phase", ph)

    @classmethod
    def sinusoid(cls, mean: float, amplitude: float, phase: float) -> FourierSeries:
        """The one-harmonic series ``mean + amplitude · sin(2π t + phase)``, phase in radians."""
        return cls(mean, [amplitude], [phase])

    @classmethod
    def from_cos_sin(cls, mean: float, a, b) -> FourierSeries:
        """From ``mean + Σ_h a_h cos(2π h t) + b_h sin(2π h t)`` (``a``, ``b`` of shape (H,))."""
        a = np.asarray(a, dtype=np.float64)
        b = np.asarray(b, dtype=np.float64)
        return cls(mean, np.hypot(a, b), np.arctan2(a, b))

    @property
    def harmonics(self) -> int:
        """Number of harmonics ``H``."""
        return int(self.amplitude.size)

    def __call__(self, t, order: int = 0) -> np.ndarray:
        """``d^order q / dt^order`` at cycle time(s) ``t`` (any shape), exact.

        Parameters
        ----------
        t : float or ndarray
            Cycle time(s).
        order : int
            Derivative order (0: the value).

        Returns
        -------
        ndarray
            Same shape as ``t``; derivatives are per unit cycle time (multiply by
            ``f_Hz^order`` for physical time).

        Notes
        -----
        ``d^k/dt^k A sin(2π h t + φ) = A (2π h)^k sin(2π h t + φ + kπ/2)``.
        """
        if order < 0:
            raise MotionError(f"Fourier series: derivative order must be >= 0, got {order}")
        tt = np.asarray(t, dtype=np.float64)
        out = np.full(tt.shape, self.mean if order == 0 else 0.0)
        for h in range(1, self.harmonics + 1):
            a, w = self.amplitude[h - 1], TWO_PI * h  # h = 1: w is 2π exactly, as in (M6)
            if order == 0:
                out = out + a * np.sin(w * tt + self.phase[h - 1])
            else:
                out = out + a * w**order * np.sin(w * tt + self.phase[h - 1] + order * math.pi / 2)
        return out

    def value(self, t) -> np.ndarray:
        """``q(t)`` (same as calling the series)."""
        return self(t)

    def derivative(self, t, order: int = 1) -> np.ndarray:
        """``d^order q / dt^order`` at ``t`` (per unit cycle time)."""
        return self(t, order)

    def peak_to_peak(self, samples: int = 2048) -> float:
        """``max q − min q`` over one cycle, from ``samples`` evenly spaced times."""
        q = self(np.arange(samples) / samples)
        return float(q.max() - q.min())

    def shifted(self, dt: float) -> FourierSeries:
        """The series of ``q(t + dt)`` (harmonic ``h`` gains phase ``2π h dt``)."""
        h = np.arange(1, self.harmonics + 1)
        return FourierSeries(self.mean, self.amplitude, _wrap(self.phase + TWO_PI * h * dt))

    def scaled(self, factor: float) -> FourierSeries:
        """The series of ``factor · q`` (mean and amplitudes scaled, phases kept)."""
        return FourierSeries(self.mean * factor, self.amplitude * factor, self.phase)


def csv_number(cell: str) -> float:
    """A number of a measurement CSV: empty, ``nan`` or ``na`` is a missing sample (NaN).

    Raises
    ------
    ValueError
        When the cell is neither a number nor a missing sample.
    """
    cell = cell.strip()
    if cell == "" or cell.lower() in ("nan", "na"):
        return math.nan
    try:
        return float(cell)
    except ValueError:
        raise ValueError(f"{cell!r} is not a number") from None


def _wrap(phase):
    """Phases wrapped to ``[0, 2π)``."""
    return np.mod(np.asarray(phase, dtype=np.float64), TWO_PI)


def fourier_design(t, harmonics: int) -> np.ndarray:
    """Least-squares design matrix ``[1, cos 2πt, sin 2πt, …, cos 2πHt, sin 2πHt]``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Cycle times.
    harmonics : int
        ``H``.

    Returns
    -------
    ndarray, shape (n, 2H + 1)
    """
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    cols = [np.ones_like(t)]
    for h in range(1, harmonics + 1):
        cols += [np.cos(TWO_PI * h * t), np.sin(TWO_PI * h * t)]
    return np.stack(cols, axis=1)


@dataclass(frozen=True)
class SeriesFit:
    """A Fourier series fitted to samples.

    Attributes
    ----------
    series : FourierSeries
        The fit.
    rms : float
        Root-mean-square residual (units of the samples).
    residual : ndarray, shape (n,)
        Sample minus fit.
    bic : float
        Bayesian information criterion ``n ln(RSS/n) + (2H + 1) ln n``.
    """

    series: FourierSeries
    rms: float
    residual: np.ndarray
    bic: float


def fit_fourier(t, y, harmonics: int) -> SeriesFit:
    """Fit ``mean + Σ_{h ≤ H} A_h sin(2π h t + φ_h)`` to samples by linear least squares.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Cycle times of the samples (any number of cycles, any spacing).
    y : ndarray, shape (n,)
        Sample values; NaN samples are ignored.
    harmonics : int
        ``H >= 0``.

    Returns
    -------
    SeriesFit

    Raises
    ------
    MotionError
        Fewer than ``2 (2H + 1)`` valid samples (twice the unknowns).
    """
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    y = np.asarray(y, dtype=np.float64).reshape(-1)
    ok = np.isfinite(t) & np.isfinite(y)
    t, y = t[ok], y[ok]
    unknowns = 2 * harmonics + 1
    if harmonics < 0 or t.size < 2 * unknowns:
        raise MotionError(
            f"Fourier fit: {t.size} valid sample(s) for {harmonics} harmonic(s); need at least "
            f"{2 * unknowns} (twice the {unknowns} unknowns); use fewer harmonics or more frames"
        )
    A = fourier_design(t, harmonics)
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    res = y - A @ coef
    rss = float(res @ res)
    n = t.size
    bic = n * math.log(max(rss / n, 1e-300)) + unknowns * math.log(n)
    series = FourierSeries.from_cos_sin(coef[0], coef[1::2], coef[2::2])
    return SeriesFit(series=series, rms=math.sqrt(rss / n), residual=res, bic=bic)


def sinusoid_fit(tau, Y, freq: float, *, trend: bool = False):
    """Per column of ``Y``: least-squares ``m [+ s τ] + a cos 2πFτ + b sin 2πFτ``.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Times (s).
    Y : ndarray, shape (n, c)
        Samples per channel; NaN samples carry weight 0.
    freq : float
        ``F`` (Hz).
    trend : bool
        Include a linear trend ``s τ``.

    Returns
    -------
    a, b : ndarray, shape (c,)
        Cosine and sine coefficients.
    rss : float
        Residual sum of squares over all channels.

    Notes
    -----
    The small normal equations of every channel are formed and solved at once.
    """
    tau = np.asarray(tau, dtype=np.float64)
    Y = np.asarray(Y, dtype=np.float64).reshape(tau.size, -1)
    om = TWO_PI * freq
    cols = [np.ones_like(tau)] + ([tau - tau.mean()] if trend else [])
    A = np.stack(cols + [np.cos(om * tau), np.sin(om * tau)], axis=1)
    M = np.isfinite(Y).astype(np.float64)
    y = np.where(M > 0, Y, 0.0)
    p = A.shape[1]
    G = (M.T @ (A[:, :, None] * A[:, None, :]).reshape(tau.size, p * p)).reshape(-1, p, p)
    r = y.T @ A
    coef = np.linalg.solve(G, r[..., None])[..., 0]
    res = (y - A @ coef.T) * M
    return coef[:, -2], coef[:, -1], float(np.sum(res * res))


def difference_noise(Y) -> float:
    """Noise of evenly sampled channels from fourth differences along axis 0 (units of ``Y``).

    Parameters
    ----------
    Y : ndarray, shape (n, ...)
        Samples in time order (NaN allowed).

    Returns
    -------
    float
        ``1.4826 median|Δ⁴Y| / √70``.

    Notes
    -----
    For white noise of deviation ``σ`` the fourth difference ``Y_{k+2} − 4Y_{k+1} + 6Y_k −
    4Y_{k−1} + Y_{k−2}`` has variance ``70σ²``; the median (times 1.4826, the normal
    scale) makes the estimate robust to outliers.  A smooth periodic signal adds only
    ``(2πF Δτ)⁴`` of its amplitude (4e-3 at 25 samples per cycle), and no fit enters, so a
    drifting motion does not raise the allowance it is judged by.
    """
    Y = np.asarray(Y, dtype=np.float64)
    d4 = Y[4:] - 4.0 * Y[3:-1] + 6.0 * Y[2:-2] - 4.0 * Y[1:-3] + Y[:-4]
    d4 = d4[np.isfinite(d4)]
    return float(1.4826 * np.median(np.abs(d4)) / math.sqrt(70.0)) if d4.size else 0.0


def dominant_frequency(tau, Y, *, trend: bool = False) -> float:
    """The frequency (Hz) of the one sinusoid that fits all columns of ``Y`` best.

    Parameters
    ----------
    tau : ndarray, shape (n,)
        Sample times (s), increasing.
    Y : ndarray, shape (n, c)
        Channels (NaN allowed); scale them alike (the residuals are summed).
    trend : bool
        Fit a linear trend with the sinusoid.

    Returns
    -------
    float
        ``F`` minimising the summed residual of :func:`sinusoid_fit`: searched on a grid
        from one cycle per record to the Nyquist frequency in steps of ``1/(8 T)``
        (``T`` the record length), then refined by a bounded scalar search between the
        neighbours of the best grid point.
    """
    tau = np.asarray(tau, dtype=np.float64)
    T = float(tau[-1] - tau[0])
    dt = float(np.median(np.diff(tau)))
    lo, hi = 1.0 / T, 0.5 / dt
    grid = np.arange(lo, hi, 1.0 / (8 * T))
    if grid.size < 3:
        raise MotionError(f"{tau.size} samples over {T:g} s cannot resolve a frequency; "
                          f"record more cycles")
    cost = np.array([sinusoid_fit(tau, Y, f, trend=trend)[2] for f in grid])
    j = int(np.argmin(cost))
    a, b = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
    res = minimize_scalar(lambda f: sinusoid_fit(tau, Y, f, trend=trend)[2], bounds=(a, b),
                          method="bounded", options={"xatol": 1e-10 * hi})
    return float(res.x)


# ------------------------------------------------------------------- tabulated wave
@dataclass(frozen=True)
class TabulatedWave:
    """A backbone motion ``f(X, t)``, Chebyshev in ``X`` × Fourier in ``t`` (M14).

    ``f(X, t) = Σ_k Σ_j C[k, j] (T_k(ξ) − T_k(ξ_0)) B_j(t)``,
    ``ξ = (2X − X_lo − X_hi)/(X_hi − X_lo)``, ``ξ_0`` the image of ``X = 0``
    and ``B = [1, cos 2πt, sin 2πt, …, cos 2πHt, sin 2πHt]``.

    Attributes
    ----------
    X_lo, X_hi : float
        Domain of the Chebyshev series in ``X`` (m from the fix point); outside it the
        polynomial is continued (keep the body inside it).
    coef : ndarray, shape (K + 1, 2H + 1)
        ``C``; row 0 is unused by the ``T_k − T_k(ξ_0)`` basis and kept zero.

    Notes
    -----
    Implements the motion interface of :class:`undulate.motion.Wave` (``f``, ``derivative``,
    ``dt``, ``partial``, ``derivatives_at``, ``is_zero``) so every fish method and both
    solvers of (M3) run on it.  Derivatives are exact: ``∂^n/∂X^n`` differentiates the
    Chebyshev coefficients (:func:`numpy.polynomial.chebyshev.chebder`) and scales by
    ``(2/(X_hi − X_lo))^n``; ``∂^m/∂t^m`` multiplies harmonic ``h`` by ``(2π h)^m`` and
    advances its phase by ``mπ/2``.  Subtracting ``T_k(ξ_0)`` makes ``f(0, t) = 0``
    for every ``t`` (to rounding) (METHODS §2: the fix point does not move); the derivatives are
    those of the Chebyshev series itself.
    """

    X_lo: float
    X_hi: float
    coef: np.ndarray
    _cache: dict = field(default_factory=dict, repr=False, compare=False, hash=False)

    def __post_init__(self):
        lo, hi = float(self.X_lo), float(self.X_hi)
        C = np.array(self.coef, dtype=np.float64)
        if not (math.isfinite(lo) and math.isfinite(hi) and lo < 0.0 < hi):
            raise MotionError(
                f"tabulated wave: domain [{self.X_lo}, {self.X_hi}] m must contain the fix "
                f"point X = 0 strictly inside"
            )
        if C.ndim != 2 or C.shape[1] % 2 != 1 or C.shape[0] < 2 or not np.all(np.isfinite(C)):
            raise MotionError(
                f"tabulated wave: coefficients must be a finite (K + 1, 2H + 1) table with "
                f"K >= 1, got shape {C.shape}"
            )
        C[0] = 0.0
        C.setflags(write=False)
        object.__setattr__(self, "X_lo", lo)
        object.__setattr__(self, "X_hi", hi)
        object.__setattr__(self, "coef", C)

    # ------------------------------------------------------------ properties
    @property
    def degree(self) -> int:
        """Chebyshev degree ``K`` in ``X``."""
        return self.coef.shape[0] - 1

    @property
    def harmonics(self) -> int:
        """Number of time harmonics ``H``."""
        return (self.coef.shape[1] - 1) // 2

    @property
    def _scale(self) -> float:
        return 2.0 / (self.X_hi - self.X_lo)

    def _xi(self, X) -> np.ndarray:
        return (2.0 * np.asarray(X, dtype=np.float64) - self.X_lo - self.X_hi) / (
            self.X_hi - self.X_lo)

    def _xcoef(self, nx: int) -> np.ndarray:
        """Chebyshev coefficients (K + 1 − nx or 1, 2H + 1) of ``∂^nx f/∂X^nx``, cached."""
        key = ("x", nx)
        if key not in self._cache:
            C = np.array(self.coef)
            if nx == 0:
                # The constant that makes f(0, t) = 0: −Σ_k C[k] T_k(ξ_0) goes into row 0.
                xi0 = self._xi(0.0)
                C[0] = -cheb.chebval(xi0, C)
                D = C
            else:
                D = cheb.chebder(C, m=nx, scl=self._scale, axis=0) if nx <= self.degree \
                    else np.zeros((1, C.shape[1]))
            self._cache[key] = D
        return self._cache[key]

    def _tbasis(self, t, nt: int) -> np.ndarray:
        """``∂^nt B_j / ∂t^nt`` at times ``t`` (shape (..., 2H + 1))."""
        t = np.asarray(t, dtype=np.float64)
        out = np.empty(t.shape + (2 * self.harmonics + 1,))
        out[..., 0] = 1.0 if nt == 0 else 0.0
        for h in range(1, self.harmonics + 1):
            w = TWO_PI * h
            s = w**nt
            arg = w * t + nt * math.pi / 2
            out[..., 2 * h - 1] = s * np.cos(arg)
            out[..., 2 * h] = s * np.sin(arg)
        return out

    # --------------------------------------------------------- interface
    def partial(self, nx: int, nt: int = 0):
        """Numpy function ``(X, t) -> ∂^{nx+nt} f / ∂X^nx ∂t^nt`` (vectorised, broadcast)."""
        if nx < 0 or nt < 0:
            raise MotionError(f"derivative orders must be >= 0, got ({nx}, {nt})")

        def fn(X_, t_, _nx=nx, _nt=nt):
            return self._evaluate(X_, t_, _nx, _nt)

        return fn

    def _evaluate(self, X_, t_, nx: int, nt: int) -> np.ndarray:
        X_ = np.asarray(X_, dtype=np.float64)
        t_ = np.asarray(t_, dtype=np.float64)
        D = self._xcoef(nx)
        if t_.ndim == 0:  # one time: collapse the time basis first
            return cheb.chebval(self._xi(X_), D @ self._tbasis(t_, nt))
        Xb, tb = np.broadcast_arrays(X_, t_)
        V = cheb.chebvander(self._xi(Xb.reshape(-1)), D.shape[0] - 1)
        B = self._tbasis(tb.reshape(-1), nt)
        return np.einsum("nk,kj,nj->n", V, D, B).reshape(Xb.shape)

    def f(self, X_, t_) -> np.ndarray:
        """Backbone displacement ``f(X, t)`` in metres (vectorised)."""
        return self._evaluate(X_, t_, 0, 0)

    def derivative(self, k: int):
        """Numpy function ``(X, t) -> ∂^k f / ∂X^k`` (exact)."""
        return self.partial(k, 0)

    def dt(self, X_, t_) -> np.ndarray:
        """Time derivative ``∂f/∂t`` per unit cycle time (vectorised)."""
        return self._evaluate(X_, t_, 0, 1)

    def derivatives_at(self, Xm: float, t_: float, n: int) -> np.ndarray:
        """``[f, f_X, …, ∂^n f/∂X^n]`` at the point ``(Xm, t)`` (exact, float64).

        Parameters
        ----------
        Xm : float
            Axial coordinate (m).
        t_ : float
            Cycle time.
        n : int
            Highest order; orders above the degree ``K`` are exactly 0.

        Returns
        -------
        ndarray, shape (n + 1,)
        """
        b = self._tbasis(float(t_), 0)
        xi = self._xi(float(Xm))
        return np.array([float(cheb.chebval(xi, self._xcoef(k) @ b)) for k in range(n + 1)])

    def is_zero(self) -> bool:
        """True if every coefficient is zero (no motion)."""
        return not np.any(self.coef)

    def samples(self, X, t) -> np.ndarray:
        """``f`` on the grid ``X`` (p,) × ``t`` (q,): an array (p, q) in metres."""
        return self.f(np.asarray(X, float)[:, None], np.asarray(t, float)[None, :])

    def scaled(self, length_ratio: float) -> TabulatedWave:
        """The same motion on a body ``length_ratio`` times as long: ``r f(X/r, t)``."""
        r = float(length_ratio)
        if not r > 0:
            raise MotionError(f"tabulated wave: length ratio {length_ratio!r} must be positive")
        return TabulatedWave(self.X_lo * r, self.X_hi * r, self.coef * r)


def tabulated_design(X, t, X_lo: float, X_hi: float, degree: int, harmonics: int) -> np.ndarray:
    """Design matrix of :class:`TabulatedWave` for samples ``(X_i, t_i)``.

    Returns
    -------
    ndarray, shape (n, K (2H + 1))
        Column ``(k − 1)(2H + 1) + j`` is ``(T_k(ξ_i) − T_k(ξ_0)) B_j(t_i)``, ``k = 1..K``.
    """
    X = np.asarray(X, dtype=np.float64).reshape(-1)
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    xi = (2.0 * X - X_lo - X_hi) / (X_hi - X_lo)
    xi0 = (-X_lo - X_hi) / (X_hi - X_lo)
    V = cheb.chebvander(xi, degree)[:, 1:] - cheb.chebvander(np.array([xi0]), degree)[:, 1:]
    B = fourier_design(t, harmonics)
    return (V[:, :, None] * B[:, None, :]).reshape(X.size, -1)


@dataclass(frozen=True)
class TabulatedFit:
    """A :class:`TabulatedWave` fitted to scattered samples.

    Attributes
    ----------
    wave : TabulatedWave
    rms : float
        Root-mean-square residual (m).
    explained : float
        ``1 − RSS/TSS`` with TSS about the samples' mean.
    bic : float
        ``n ln(RSS/n) + p ln n`` with ``p = K (2H + 1)`` unknowns.
    covariance : ndarray, shape (p, p), optional
        Least-squares covariance of the coefficients ``C[1:]`` (flattened row by row),
        ``σ² (AᵀA)⁻¹`` with ``σ² = RSS/(n − p)`` (m²): the fit's own uncertainty if the
        residuals are independent noise.
    """

    wave: TabulatedWave
    rms: float
    explained: float
    bic: float
    covariance: np.ndarray | None = None

    @property
    def stderr(self) -> np.ndarray:
        """Standard error of each coefficient, shape of ``wave.coef`` (row 0 zero), m."""
        out = np.zeros_like(self.wave.coef)
        out[1:] = np.sqrt(np.diag(self.covariance)).reshape(out[1:].shape)
        return out


def fit_tabulated_wave(X, t, w, *, X_lo: float, X_hi: float, degree: int,
                       harmonics: int) -> TabulatedFit:
    """Fit ``f(X, t)`` (Chebyshev degree ``K`` × ``H`` harmonics) to samples by least squares.

    Parameters
    ----------
    X : ndarray, shape (n,)
        Axial coordinates of the samples (m from the fix point).
    t : ndarray, shape (n,)
        Cycle times.
    w : ndarray, shape (n,)
        Lateral displacements (m).
    X_lo, X_hi : float
        Chebyshev domain (should cover the samples and the body); ``X_lo < 0 < X_hi``.
    degree : int
        ``K >= 1``.
    harmonics : int
        ``H >= 0``.

    Returns
    -------
    TabulatedFit

    Raises
    ------
    MotionError
        Fewer samples than twice the unknowns.
    """
    X = np.asarray(X, dtype=np.float64).reshape(-1)
    t = np.asarray(t, dtype=np.float64).reshape(-1)
    w = np.asarray(w, dtype=np.float64).reshape(-1)
    p = degree * (2 * harmonics + 1)
    if degree < 1 or harmonics < 0 or X.size < 2 * p:
        raise MotionError(
            f"tabulated wave fit: {X.size} sample(s) for degree {degree} x {harmonics} "
            f"harmonic(s) ({p} unknowns); need at least {2 * p}"
        )
    A = tabulated_design(X, t, X_lo, X_hi, degree, harmonics)
    # Column scaling keeps the normal equations well conditioned.
    scale = np.sqrt(np.mean(A * A, axis=0))
    scale[scale == 0] = 1.0
    # QR with column pivoting (LAPACK gelsy): an order faster than the SVD solver here.
    sol, *_ = scipy.linalg.lstsq(A / scale, w, lapack_driver="gelsy", check_finite=False)
    sol = sol / scale
    res = w - A @ sol
    rss = float(res @ res)
    tss = float(np.sum((w - w.mean()) ** 2))
    C = np.zeros((degree + 1, 2 * harmonics + 1))
    C[1:] = sol.reshape(degree, 2 * harmonics + 1)
    n = X.size
    # Covariance σ² (AᵀA)⁻¹ from the R factor of the scaled design (pseudo-inverse when
    # a column is not determined by the samples).
    Rf = scipy.linalg.qr(A / scale, mode="r", check_finite=False)[0][:p]
    Rinv = np.linalg.pinv(Rf)
    cov = (rss / max(n - p, 1)) * (Rinv @ Rinv.T) / np.outer(scale, scale)
    return TabulatedFit(
        wave=TabulatedWave(X_lo, X_hi, C), rms=math.sqrt(rss / n),
        explained=1.0 - rss / tss if tss > 0 else 1.0,
        bic=n * math.log(max(rss / n, 1e-300)) + p * math.log(n), covariance=cov,
    )


# ----------------------------------------------------------------------- table files
#: Header of a wave table file: one sample ``f(X, t)`` per row.
TABLE_HEADER = ("X", "t", "f")


def wave_table_samples(wave: TabulatedWave, *, x_points: int | None = None,
                       t_points: int | None = None) -> np.ndarray:
    """Samples ``(X, t, f)`` of a tabulated wave that determine it exactly.

    Parameters
    ----------
    wave : TabulatedWave
    x_points : int, optional
        Nodes in ``X``, Chebyshev–Lobatto points of the domain (its ends included, so the
        domain is read back); default ``2K + 1``.
    t_points : int, optional
        Evenly spaced cycle times in ``[0, 1)``; default ``4H + 4``.

    Returns
    -------
    ndarray, shape (x_points · t_points, 3)
        Columns ``X`` (m), ``t`` (cycle time), ``f`` (m).

    Notes
    -----
    With more nodes than ``K + 1`` and more times than ``2H + 1`` the least-squares fit
    of :func:`read_wave_table` with the same ``K`` and ``H`` returns the wave to rounding.
    """
    nx = 2 * wave.degree + 1 if x_points is None else int(x_points)
    nt = 4 * wave.harmonics + 4 if t_points is None else int(t_points)
    if nx < wave.degree + 1 or nt < 2 * wave.harmonics + 1:
        raise MotionError(f"wave table: {nx} x {nt} samples cannot hold degree {wave.degree} "
                          f"and {wave.harmonics} harmonic(s)")
    xi = np.cos(np.pi * np.arange(nx)[::-1] / (nx - 1))
    X = 0.5 * (wave.X_hi - wave.X_lo) * xi + 0.5 * (wave.X_hi + wave.X_lo)
    X[0], X[-1] = wave.X_lo, wave.X_hi
    t = np.arange(nt) / nt
    Xg, tg = np.meshgrid(X, t, indexing="ij")
    return np.stack([Xg.ravel(), tg.ravel(), wave.f(Xg, tg).ravel()], axis=1)


def write_wave_table(wave: TabulatedWave, path, **kwargs) -> Path:
    """Write :func:`wave_table_samples` as a CSV ``X,t,f`` (17 significant digits).

    Written under a temporary name and renamed (:func:`undulate.atomic.atomic_path`).

    Returns
    -------
    Path
    """
    rows = wave_table_samples(wave, **kwargs)
    text = ",".join(TABLE_HEADER) + "\n" + "".join(
        f"{x:.17g},{t:.17g},{f:.17g}\n" for x, t, f in rows)
    path = Path(path)
    with atomic_path(path) as tmp:
        tmp.write_text(text)
    return path


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _line_kind(line: str) -> str:
    """What a line holds, in words, without its content (the file may be any file)."""
    cells = line.split(",")
    if len(cells) == 1:
        return f"a line of {len(line):,} characters without a comma"
    if all(_is_number(c) for c in cells):
        return f"{len(cells)} numbers (the header line is missing?)"
    return f"{len(cells)} columns of other names"


def read_wave_table(path, *, degree: int, harmonics: int) -> TabulatedWave:
    """Read a wave table ``X,t,f`` (metres, cycle time, metres) and fit it.

    Parameters
    ----------
    path : str or Path
        CSV with the header ``X,t,f``; ``X`` from the fix point (``X < 0`` towards the
        head), ``t`` cycle time (any values; only ``t mod 1`` matters), ``f`` the lateral
        displacement.  Any scattered samples are accepted.
    degree, harmonics : int
        Chebyshev degree ``K`` in ``X`` and harmonics ``H`` in ``t``.

    Returns
    -------
    TabulatedWave
        The least-squares fit on the domain ``[min X, max X]``.

    Raises
    ------
    MotionError
        Not a regular text file (:func:`undulate.inputs.read_input_text`: a FIFO, a
        folder, a binary file...), empty, wrong header, non-numbers, a domain not
        containing ``X = 0``, too few samples, or samples the fit misses by more than
        1e-6 of their range (a table that the given degree and harmonics cannot hold).
    """
    path = Path(path)
    lines = read_input_text(path, what="wave table", error=MotionError,
                            hint="check motion.table").splitlines()
    if not any(line.strip() for line in lines):
        raise MotionError(f"{path}: the file is empty; a wave table is a CSV with the header "
                          f"{','.join(TABLE_HEADER)} and one sample per line")
    head = [h.strip() for h in lines[0].split(",")]
    if head != list(TABLE_HEADER):
        raise MotionError(f"{path}: not a wave table: its first line must be the column names "
                          f"{','.join(TABLE_HEADER)}, and it is {_line_kind(lines[0])}; give "
                          f"the CSV of 'undulate fit wave --table' (columns X,t,f)")
    vals = []
    for ln, line in enumerate(lines[1:], start=2):
        if not line.strip():
            continue
        cells = line.split(",")
        if len(cells) != 3:
            raise MotionError(f"{path}, line {ln}: {len(cells)} cells; expected three "
                              "numbers X,t,f")
        try:
            row = [float(c) for c in cells]
        except ValueError:
            bad = next(k for k, c in enumerate(cells) if not _is_number(c))
            raise MotionError(f"{path}, line {ln}: the {TABLE_HEADER[bad]} cell is not a "
                              "number; expected three numbers X,t,f") from None
        if not all(math.isfinite(v) for v in row):
            raise MotionError(f"{path}, line {ln}: expected three finite numbers X,t,f")
        vals.append(row)
    a = np.array(vals).reshape(-1, 3)
    if a.shape[0] == 0:
        raise MotionError(f"{path}: no samples")
    X_lo, X_hi = float(a[:, 0].min()), float(a[:, 0].max())
    if not X_lo < 0.0 < X_hi:
        raise MotionError(f"{path}: X runs from {X_lo:g} to {X_hi:g} m; it is measured from "
                          f"the fix point and must cover both sides of X = 0")
    fit = fit_tabulated_wave(a[:, 0], a[:, 1], a[:, 2], X_lo=X_lo, X_hi=X_hi, degree=int(degree),
                             harmonics=int(harmonics))
    span = float(np.ptp(a[:, 2])) or 1.0
    if fit.rms > 1e-6 * span:
        raise MotionError(
            f"{path}: degree {degree} x {harmonics} harmonic(s) miss the table by {fit.rms:.3g} m "
            f"RMS (more than 1e-6 of its range); raise motion.degree or motion.harmonics"
        )
    return fit.wave
