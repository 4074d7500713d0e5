"""A planar midline in the bend plane, and the length-preserving map along it (P6) both ways.

:class:`Midline` is the curve ``B(s)`` by arc length with its tangents and curvature;
it is fitted to points by least-squares quintic splines (knots every
:data:`KNOT_SPACING` of the parameter range; every point weighs the same, so that the
large sections of a wide fin do not outweigh the thin body behind it) and
reparametrised by arc length (:func:`midline_from_points`).  :func:`bend_along` bends a
straight body along it, ``(x, w) ↦ B(x − x0) + w N``, and :func:`unbend` is the inverse,
``P ↦ (s, n)`` with ``P = B(s) + n N(s)`` (METHODS §2.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline, make_lsq_spline
from scipy.spatial import cKDTree

from undulate.errors import ConfigError, MeshDefectError

#: Samples of the dense arc-length table of the midline.
DENSE = 20001
#: Interior knot spacing of the midline's least-squares spline, as a fraction of its
#: parameter range (20 knot intervals resolve waves down to about half a body length
#: with a quintic's error of order (k h)⁶).
KNOT_SPACING = 1.0 / 20
#: Newton steps of the closest-point projection (quadratic convergence from the
#: nearest dense sample, whose distance is at most half a sample spacing).
NEWTON_STEPS = 4


@dataclass(frozen=True)
class Midline:
    """A planar midline ``B(s)`` in the bend plane, parametrised by arc length.

    Attributes
    ----------
    w : int
        Body-frame index of the bend coordinate.
    s : ndarray, shape (k,)
        Dense arc-length samples from the first point (m).
    B : ndarray, shape (k, 2)
        ``(x, w)`` of the samples (m).
    T : ndarray, shape (k, 2)
        Unit tangents.
    kappa : ndarray, shape (k,)
        Signed curvature (1/m), positive when the curve turns towards ``+N``,
        ``N = (−T_w, T_x)``.
    source : str
        How it was found: ``"sections"``, ``"mirror"`` (mirror symmetry, (M20)),
        ``"skeleton"`` or ``"given"``.
    mirror_residual : float
        Area-weighted rms distance of the mirror images from the surface (m) when
        ``source`` is ``"mirror"`` (or the mirror refinement was tried), else NaN.
    """

    w: int
    s: np.ndarray
    B: np.ndarray
    T: np.ndarray
    kappa: np.ndarray
    source: str = "given"
    mirror_residual: float = math.nan

    @property
    def length(self) -> float:
        """Arc length of the sampled midline (m)."""
        return float(self.s[-1] - self.s[0])

    @property
    def N(self) -> np.ndarray:
        """Unit normals ``(−T_w, T_x)``, shape (k, 2)."""
        return np.column_stack([-self.T[:, 1], self.T[:, 0]])

    def polyline_length(self) -> float:
        """Length of the polyline through the samples (m): an independent check of ``length``."""
        return float(np.linalg.norm(np.diff(self.B, axis=0), axis=1).sum())

    def at(self, s: np.ndarray):
        """Position, tangent and curvature at ``s``, extended along the end tangents."""
        s = np.asarray(s, dtype=np.float64)
        h = self.s[1] - self.s[0]
        i = np.clip(np.floor((s - self.s[0]) / h).astype(np.int64), 0, len(self.s) - 2)
        u = np.clip((s - self.s[i]) / h, 0.0, 1.0)[:, None]
        T = (1 - u) * self.T[i] + u * self.T[i + 1]
        T /= np.linalg.norm(T, axis=1, keepdims=True)
        k = ((1 - u[:, 0]) * self.kappa[i] + u[:, 0] * self.kappa[i + 1])
        # position: cubic Hermite between samples (exact tangents), linear beyond the ends
        uu = (s - self.s[i]) / h
        inside = (uu >= 0) & (uu <= 1)
        v = np.clip(uu, 0, 1)[:, None]
        h00, h10 = 2 * v**3 - 3 * v**2 + 1, v**3 - 2 * v**2 + v
        h01, h11 = -2 * v**3 + 3 * v**2, v**3 - v**2
        B = (h00 * self.B[i] + h01 * self.B[i + 1]
             + h * (h10 * self.T[i] + h11 * self.T[i + 1]))
        lo, hi = s < self.s[0], s > self.s[-1]
        B = np.where(lo[:, None], self.B[0] + (s - self.s[0])[:, None] * self.T[0], B)
        B = np.where(hi[:, None], self.B[-1] + (s - self.s[-1])[:, None] * self.T[-1], B)
        T = np.where(lo[:, None], self.T[0], np.where(hi[:, None], self.T[-1], T))
        k = np.where(inside, k, 0.0)
        return B, T, k

    def normal_planes(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The planes normal to the midline at arc lengths ``s`` (k,), in the body frame.

        Returns
        -------
        origins, normals, bend_dirs : ndarray, shape (k, 3)
            ``B(s)``, ``T(s)`` and ``N(s)`` in the bend plane, the third coordinate 0
            (the arguments of :func:`undulate.body.midline.sections.section_centroids`).
        """
        B, T, _ = self.at(s)
        N = np.column_stack([-T[:, 1], T[:, 0]])
        w = self.w
        org = np.zeros((len(s), 3))
        org[:, 0], org[:, w] = B[:, 0], B[:, 1]
        nrm = np.zeros_like(org)
        nrm[:, 0], nrm[:, w] = T[:, 0], T[:, 1]
        bd = np.zeros_like(org)
        bd[:, 0], bd[:, w] = N[:, 0], N[:, 1]
        return org, nrm, bd

    def project(self, Q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Arc length ``s``, normal offset ``n`` and ``κ(s)`` of points ``Q`` (p, 2).

        Notes
        -----
        Closest point on the midline: the nearest dense sample, then Newton on
        ``(Q − B(s))·T(s) = 0``, ``Δs = (Q − B)·T / (1 − κ n)``; ``n = (Q − B)·N``.
        Beyond the ends the midline continues along its end tangents.
        """
        Q = np.asarray(Q, dtype=np.float64)
        _, j = cKDTree(self.B).query(Q)
        s = self.s[j].astype(np.float64)
        for _ in range(NEWTON_STEPS):
            B, T, k = self.at(s)
            r = Q - B
            n = r[:, 0] * -T[:, 1] + r[:, 1] * T[:, 0]
            den = np.where(np.abs(1.0 - k * n) > 1e-3, 1.0 - k * n, 1e-3)
            s = s + (r * T).sum(axis=1) / den
        B, T, k = self.at(s)
        r = Q - B
        n = r[:, 0] * -T[:, 1] + r[:, 1] * T[:, 0]
        return s, n, k


#: Fewest points a midline is fitted to (a quintic spline needs six, and each knot interval
#: of :func:`_fit` at least one).
MIN_POINTS = 8


def _knots(u: np.ndarray, spacing: float | None) -> np.ndarray:
    """Interior knots of :func:`_fit` on the points ``u`` in [0, 1] (sorted).

    Uniform at ``spacing`` (default :data:`KNOT_SPACING`), at most one interval per four
    points.  When some uniform interval holds fewer than two points (the points leave a
    gap: sections that cut nothing), the knots go to the points' quantiles instead, so
    that every interval holds about four points and the least-squares system stays
    regular (the Schoenberg–Whitney condition); for points evenly spread both agree.
    """
    n_int = max(1, min(int(round(1.0 / (spacing or KNOT_SPACING))), len(u) // 4))
    inner = np.linspace(0.0, 1.0, n_int + 2)[1:-1]
    counts = np.histogram(u, bins=np.concatenate([[0.0], inner, [1.0]]))[0]
    if counts.min() < 2:
        inner = np.quantile(u, np.linspace(0.0, 1.0, n_int + 1)[1:-1])
    return inner


def _fit(sigma: np.ndarray, values: np.ndarray, weights, spacing: float = None) -> object:
    """Least-squares quintic B-spline through points ``values(σ)``, ``σ`` normalised to [0, 1].

    :data:`KNOT_SPACING` sets the interior knots (uniform in ``σ`` where the points
    allow it, :func:`_knots`); a quintic keeps the curvature smooth.  Returns a
    callable spline of the original ``σ``.
    """
    lo, span = float(sigma[0]), float(sigma[-1] - sigma[0])
    u = (np.asarray(sigma, dtype=np.float64) - lo) / span
    k = 5
    knots = np.concatenate([np.zeros(k + 1), _knots(u, spacing), np.ones(k + 1)])
    spl = make_lsq_spline(u, values, knots, k=k, w=weights)

    class _Scaled:
        def __init__(self, f, order=0):
            self.f, self.order = f, order

        def __call__(self, x):
            return self.f((np.asarray(x, dtype=np.float64) - lo) / span) / span**self.order

        def derivative(self, n=1):
            return _Scaled(self.f.derivative(n), self.order + n)

    return _Scaled(spl)


def _fit_points(sigma, X, W, weights) -> tuple[np.ndarray, np.ndarray, np.ndarray, object]:
    """The points a midline can be fitted to: finite, ``σ`` strictly increasing, enough.

    Raises
    ------
    MeshDefectError
        Fewer than :data:`MIN_POINTS` usable points (the sections found too little of
        the body).
    """
    sigma = np.asarray(sigma, dtype=np.float64).ravel()
    X = np.asarray(X, dtype=np.float64).ravel()
    W = np.asarray(W, dtype=np.float64).ravel()
    wt = None if weights is None else np.asarray(weights, dtype=np.float64).ravel()
    ok = np.isfinite(sigma) & np.isfinite(X) & np.isfinite(W)
    if wt is not None:
        ok &= np.isfinite(wt) & (wt > 0)
    order = np.argsort(sigma[ok], kind="stable")
    sigma, X, W = sigma[ok][order], X[ok][order], W[ok][order]
    wt = None if wt is None else wt[ok][order]
    first = np.concatenate([[True], np.diff(sigma) > 0])  # one point per abscissa
    sigma, X, W = sigma[first], X[first], W[first]
    wt = None if wt is None else wt[first]
    if len(sigma) < MIN_POINTS or not sigma[-1] > sigma[0]:
        raise MeshDefectError(
            f"only {len(sigma)} points of the midline could be placed (at least {MIN_POINTS} "
            "needed): the cross-sections cut too little of the body")
    return sigma, X, W, wt


def midline_from_points(w: int, sigma, X, W, weights=None, spacing: float = None,
                         dense: int = DENSE, source: str = "sections") -> Midline:
    """Fit parametric points ``(X(σ), W(σ))`` by splines and resample them by arc length.

    Points that are not finite and repeated ``σ`` are left out (:func:`_fit_points`).

    Raises
    ------
    MeshDefectError
        Too few points, or a fit that is not finite or stops (zero speed): the points
        do not describe one curve.
    """
    sigma, X, W, weights = _fit_points(sigma, X, W, weights)
    sx = _fit(sigma, X, weights, spacing)
    sw = _fit(sigma, W, weights, spacing)
    sg = np.linspace(sigma[0], sigma[-1], int(dense))
    dx, dw = sx.derivative()(sg), sw.derivative()(sg)
    speed = np.hypot(dx, dw)
    if not (np.all(np.isfinite(speed)) and speed.min() > 1e-9 * speed.max()):
        raise MeshDefectError(
            "the midline fitted to the cross-sections is not a regular curve (it stops or "
            "is not finite): the sections do not follow one body axis")
    # arc length by the trapezoid rule on the dense grid (the integrand is smooth)
    s_of = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(sg))])
    s_u = np.linspace(0.0, s_of[-1], int(dense))
    sig_u = np.interp(s_u, s_of, sg)
    # one Newton polish of σ(s) on the cubic-spline arc length
    arc = CubicSpline(sg, s_of)
    sig_u = sig_u - (arc(sig_u) - s_u) / np.hypot(sx.derivative()(sig_u), sw.derivative()(sig_u))
    sig_u = np.clip(sig_u, sigma[0], sigma[-1])
    B = np.column_stack([sx(sig_u), sw(sig_u)])
    d1 = np.column_stack([sx.derivative()(sig_u), sw.derivative()(sig_u)])
    d2 = np.column_stack([sx.derivative(2)(sig_u), sw.derivative(2)(sig_u)])
    sp = np.linalg.norm(d1, axis=1)
    T = d1 / sp[:, None]
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / sp**3
    return Midline(w=w, s=s_u, B=B, T=T, kappa=kappa, source=source)


def unbend(V, midline: Midline) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Apply the inverse of (P6): ``(x, w) ↦ (s, n)``, the third coordinate unchanged.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m).
    midline : Midline
        The midline in the bend plane.

    Returns
    -------
    U : ndarray, shape (n, 3)
        ``x = s`` (arc length along the midline from its first sample), ``w = n``.
    kn : ndarray, shape (n,)
        ``κ(s) n`` per vertex.
    s : ndarray, shape (n,)
        Arc length per vertex (m).
    """
    V = np.asarray(V, dtype=np.float64)
    w = midline.w
    s, n, k = midline.project(V[:, [0, w]])
    U = V.copy()
    U[:, 0] = s
    U[:, w] = n
    return U, k * n, s


def bend_along(V, midline: Midline, *, x0: float = 0.0) -> np.ndarray:
    """Bend a straight body along a midline: the forward map (P6) ``(x, w) ↦ B(x − x0) + w N``.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Straight body, midline on ``w = 0`` (m).
    midline : Midline
        Target midline, arc length from its first sample.
    x0 : float
        ``x`` of the straight body that goes to the midline's first sample (m).

    Returns
    -------
    ndarray, shape (n, 3)
        Bent vertices; the third coordinate unchanged.

    Notes
    -----
    The exact inverse of :func:`unbend` where ``κ n < 1``; used to test it and
    to re-bend a straightened body for comparison.
    """
    V = np.asarray(V, dtype=np.float64)
    w = midline.w
    B, T, _ = midline.at(V[:, 0] - x0)
    N = np.column_stack([-T[:, 1], T[:, 0]])
    P = V.copy()
    Q = B + V[:, w][:, None] * N
    P[:, 0], P[:, w] = Q[:, 0], Q[:, 1]
    return P


def arc_midline(length: float, radius: float, *, w: int = 1, samples: int = DENSE) -> Midline:
    """A circular-arc midline of the given length and radius, starting at the origin along ``+x``.

    Parameters
    ----------
    length : float
        Arc length (m).
    radius : float
        Radius of curvature (m); positive turns towards ``+w``.
    w : int
        Bend coordinate index.
    samples : int
        Dense samples.

    Returns
    -------
    Midline
        Closed form: ``B(s) = R (sin(s/R), 1 − cos(s/R))``, ``κ = 1/R``.
    """
    s = np.linspace(0.0, float(length), int(samples))
    R = float(radius)
    if not math.isfinite(R) or R == 0:
        raise ConfigError(f"arc radius = {radius!r}: must be finite and non-zero")
    th = s / R
    B = np.column_stack([R * np.sin(th), R * (1.0 - np.cos(th))])
    T = np.column_stack([np.cos(th), np.sin(th)])
    return Midline(w=int(w), s=s, B=B, T=T, kappa=np.full_like(s, 1.0 / R))
