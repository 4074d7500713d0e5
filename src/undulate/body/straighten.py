"""Straighten a bent body: find its midline in the bend plane and unbend it (METHODS §2.5).

A model drawn mid-stroke, or an arched dolphin, is not the straight prone body the
flexible methods start from.  Bending maps a prone point at arc length ``s`` along
the backbone and normal offset ``n`` to ``B(s) + n N(s)`` (P6); a bent body is
unbent by the inverse of that length-preserving map,

    P  ↦  (x_0 + s, n),        s, n  such that  P = B(s) + n N(s),

in the bend plane ``(x, w)`` (``w`` is ``y`` for a lateral bend, ``z`` for a
dorsoventral one), the third coordinate carried unchanged.  The midline keeps its
length, and the volume element changes by ``1/(1 − κ n)``, odd in ``n`` to first
order, so a body whose sections are symmetric about the midline keeps its volume.

Finding the midline ``B``:

1. **Mirror symmetry** (lateral bends).  A fish is mirror symmetric about its median
   plane, so a body bent sideways by (P6) is mirror symmetric about its midline in
   that midline's coordinates.  :func:`mirror_midline` refines an estimate by
   Gauss–Newton on the distances of the mirror images of the vertices from the
   surface (M20), coarse to fine.  The first estimate comes from cuts across the
   middle 80 % of the axis (item 2).  Unlike plane cuts, this is best conditioned
   where a wide, thin part (a hammerhead's cephalofoil, a pectoral fin) sticks out
   sideways: its two ends fix the normal.
2. **Cross-sections** (dorsoventral bends, or a body that is not mirror symmetric).
   Cut the closed mesh by planes and take the area centroid
   of each section in the bend plane.  The centroid of a planar cut of a closed,
   outward-oriented mesh follows from its boundary segments alone (the shoelace
   sums of Green's theorem), once each segment is oriented by its face normal, so
   no chaining of segments into polygons is needed (:func:`section_centroids`).
   The first pass cuts across the axis ``x = const``; later passes cut normal to
   the previous midline, keeping only segments within a radius of the midline
   point (so that a strongly bent body is not cut twice).
   For a dorsoventral bend a dorsal fin stands in the bend plane: each section is
   centred on its thick part instead (:func:`core_centre`, (M21)), from the chords
   across the median line (the body stays mirror symmetric left–right).
3. **Skeleton.**  Alternatively the caller gives the midline as a polyline (a rig's
   spine), nose to tail.

The centroids are fitted by least-squares quintic splines (knots every
:data:`KNOT_SPACING` of the parameter range; every station weighs the same, so
that the large sections of a wide fin do not outweigh the thin body behind it)
and the curve is reparametrised by arc length.

Where it cannot unbend without folding: the inverse map stretches a concave-side
fibre by ``1/(1 − κ n)``; where a section reaches ``κ n ≥ 1`` (the part sticks
out beyond the centre of curvature) no unbending is one-to-one.  The module
reports those stations, and the faces whose orientation flips in the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import igl
import numpy as np
from scipy.interpolate import BSpline, CubicSpline, make_lsq_spline
from scipy.spatial import cKDTree

from undulate.errors import ConfigError, MeshDefectError
from undulate.mesh.measures import volume

#: Bend planes and the body-frame index of their ``w`` coordinate (METHODS §0).
BEND_AXES = {"lateral": 1, "dorsoventral": 2}
#: Cross-section stations along the body in each pass.
STATIONS = 160
#: Fin-robust section centre (M21) for dorsoventral bends: chords across the median line
#: shorter than this fraction of their median weigh nothing (a fin thinner than that adds
#: nothing), and longer ones weigh at most the median less this fraction.
CORE_TRIM = 0.5
#: Levels along the bend direction at which the chord across the median line is taken.
CORE_LEVELS = 200
#: Passes normal to the midline, and the fraction of each pass's correction applied, for
#: dorsoventral bends.  The fin-robust centre of a cut tilted against a section whose
#: depth changes fast along the body (a cetacean's melon) moves with the tilt, so that
#: full corrections stall at ~1e-3 L; half corrections contract (measured on the finned
#: cetacean test body, METHODS §2.5).
DV_PASSES = 14
DV_RELAX = 0.5
#: Samples of the dense arc-length table of the midline.
DENSE = 20001
#: Stations within this fraction of the length from either tip are not cut (tiny,
#: noisy sections); the midline is extended to the tips along its end tangents.
TIP_MARGIN = 0.005
#: Largest distance (fraction of L) of the midline found again on a body straightened
#: from its cross-sections from the straight line ``w = 0`` (middle 90 %); beyond it the
#: result is refused.  Cuts across the axis of a straight body symmetric in ``w`` centre
#: exactly, so this measures what the straightening left bent.
STRAIGHT_RESIDUAL = 0.02
#: Fraction of the midline (centred) over which the reported curvature is taken.
CURVATURE_SPAN = 0.9
#: A cut across the axis wider than this fraction of the length meets the body twice.
MAX_CUT_SPREAD = 0.5
#: Interior knot spacing of the midline's least-squares spline, as a fraction of its
#: parameter range (20 knot intervals resolve waves down to about half a body length
#: with a quintic's error of order (k h)⁶).
KNOT_SPACING = 1.0 / 20
#: Knot spacing of the first estimate from cuts across the axis: coarse, because such
#: cuts meet a wide fin obliquely and shift its centroid (the later cuts, normal to the
#: midline, do not).
INITIAL_KNOT_SPACING = 1.0 / 8
#: Fraction of the x extent at each end left out of the first estimate (cuts across the
#: axis) when the midline is then refined by mirror symmetry: a hammerhead's cephalofoil or
#: a tail fork cut obliquely would bend the first estimate there; the ends follow the
#: end tangents until the refinement reaches them.
INITIAL_TRIM = 0.1
#: Knot intervals of the correction spline, coarse to fine, of the mirror-symmetry
#: refinement (M20): a coarse correction first turns a whole head or tail as one, so
#: that the fine stages start inside their basin.
MIRROR_STAGES = (4, 8, 16, 30)
#: Gauss–Newton iterations per stage (fewer once the correction is below MIRROR_TOLERANCE).
MIRROR_ITERATIONS = 5
#: A stage stops when the largest correction |c| is below this fraction of the length.
MIRROR_TOLERANCE = 1e-6
#: Second-difference penalty of the correction spline's coefficients, relative to the
#: total weight of the equations (keeps the correction straight where the surface says
#: little, e.g. at a blunt nose); a ridge of 1e-3 of it keeps the system regular.
MIRROR_SMOOTHING = 1e-3
#: Largest turn (rad) and shift (fraction of L) of the midline in one iteration.
MIRROR_MAX_TURN = 0.3
MIRROR_MAX_SHIFT = 0.01
#: Bins along the length for weighting: every 1/MIRROR_BINS of the length weighs the same
#: (the vertex areas are divided by their bin's area), so a thin tail counts as much as
#: the thick trunk.
MIRROR_BINS = 100
#: Mirror images farther than this fraction of L from the surface are left out (the
#: linearised equation does not hold for them).
MIRROR_REACH = 0.05
#: A body whose mirror images stay farther than this rms fraction of L from its surface
#: after the refinement is taken as not mirror symmetric: its midline comes from
#: cross-sections instead.
MIRROR_RESIDUAL = 1e-3
#: Samples of the midline during the refinement's iterations (the last one has DENSE).
MIRROR_DENSE = 4001
#: Newton steps of the closest-point projection (quadratic convergence from the
#: nearest dense sample, whose distance is at most half a sample spacing).
NEWTON_STEPS = 4


def _check(V, F) -> tuple[np.ndarray, np.ndarray]:
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ConfigError(f"vertices must have shape (n, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or not np.issubdtype(F.dtype, np.integer):
        raise ConfigError(f"faces must be integers of shape (m, 3), got {F.dtype} {F.shape}")
    if F.size and (F.min() < 0 or F.max() >= len(V)):
        raise ConfigError("faces refer to vertices that do not exist")
    if not np.all(np.isfinite(V)):
        raise MeshDefectError("vertices are not all finite; repair the mesh first")
    return V, F


def bend_axis(bend: str | int) -> int:
    """Body-frame index of the bend coordinate ``w``: 1 ``"lateral"``, 2 ``"dorsoventral"``."""
    if bend in (1, 2):
        return int(bend)
    if bend not in BEND_AXES:
        raise ConfigError(f"body.bend = {bend!r}: choose 'lateral' or 'dorsoventral'")
    return BEND_AXES[bend]


# ----------------------------------------------------------------- sections
@dataclass(frozen=True)
class Sections:
    """Area centroids of plane cuts of a closed mesh.

    Attributes
    ----------
    offset : ndarray, shape (K,)
        Centroid coordinate along the in-plane bend direction (m), relative to
        each plane's origin; NaN where a plane cut nothing.
    area : ndarray, shape (K,)
        Section area (m²), 0 where empty.
    lo, hi : ndarray, shape (K,)
        Smallest and largest extent of the section along the bend direction (m).
    core : ndarray, shape (K,) or None
        Fin-robust centre along the bend direction (m, relative to the plane's
        origin, :func:`core_centre`) when asked for, else None.
    """

    offset: np.ndarray
    area: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    core: np.ndarray | None = None


def core_centre(pa, pb, qa, qb, b_mid: float, *,
                trim: float = None, levels: int = None) -> float:
    """Fin-robust centre of a section along ``a`` (M21): the centroid of its thick part.

    Parameters
    ----------
    pa, pb, qa, qb : ndarray, shape (c,)
        Ends of the section's boundary segments in the plane's coordinates ``(a, b)`` (m),
        in any orientation.
    b_mid : float
        ``b`` of the median line (m): the chord at each level is the one through it.
    trim : float, optional
        Fraction ``τ`` of the median chord below which a level weighs nothing
        (default :data:`CORE_TRIM`).
    levels : int, optional
        Levels along ``a`` (default :data:`CORE_LEVELS`).

    Returns
    -------
    float
        ``∫ a g(a) da / ∫ g(a) da`` (m) with ``g = clip(t, τ m, m) − τ m`` (M21):
        ``t(a)`` the length of the chord across the median line at height ``a`` (0
        where the median line is outside the section), ``m`` the median of ``t`` over
        the levels inside; NaN when nothing is left.

    Notes
    -----
    A fin in the bend plane is a plate thinner than ``τ m``: it adds nothing.
    Flippers joined to the body lengthen the chords at their height; the cap at
    ``m`` keeps those levels from weighing more than the body's (a cap at the largest
    chord let the low-poly dolphin's flippers pull the midline down, METHODS §2.5).
    A section symmetric about ``a = ā`` gives ``ā`` (up to the midpoint rule over
    ``levels`` levels).
    """
    trim = CORE_TRIM if trim is None else float(trim)
    m = CORE_LEVELS if levels is None else int(levels)
    lo = float(min(pa.min(), qa.min()))
    hi = float(max(pa.max(), qa.max()))
    if not hi > lo:
        return math.nan
    h = (hi - lo) / m
    a = lo + (np.arange(m) + 0.5) * h  # (m,)
    da = (qa - pa)[:, None]
    crosses = (pa[:, None] - a[None, :]) * (qa[:, None] - a[None, :]) < 0  # (c, m)
    lam = np.where(crosses, (a[None, :] - pa[:, None]) / np.where(crosses, da, 1.0), 0.0)
    b = pb[:, None] + lam * (qb - pb)[:, None]
    above = crosses & (b > b_mid)
    up = np.where(above, b, np.inf).min(axis=0)
    down = np.where(crosses & (b <= b_mid), b, -np.inf).max(axis=0)
    inside = (above.sum(axis=0) % 2 == 1) & np.isfinite(up) & np.isfinite(down)
    t = np.where(inside, up - down, 0.0)
    inner = t[t > 0]
    if not inner.size:
        return math.nan
    med = float(np.median(inner))
    g = np.clip(t, trim * med, med) - trim * med
    tot = g.sum()
    return float((a * g).sum() / tot) if tot > 0 else math.nan


def section_centroids(V, F, origins, normals, bend_dirs, *, radius: float | None = None,
                      core: bool = False) -> Sections:
    """Centroids of the cuts of a closed, outward mesh by planes, from boundary segments.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (m).
    F : ndarray of int, shape (m, 3)
        Faces, closed and outward.
    origins : ndarray, shape (K, 3)
        A point on each plane (m).
    normals : ndarray, shape (K, 3)
        Unit plane normals.
    bend_dirs : ndarray, shape (K, 3)
        Unit in-plane directions along which the centroid offset is returned
        (perpendicular to the normals).
    radius : float, optional
        Keep only segments whose midpoint lies within this distance of the
        plane's origin (m); default all.
    core : bool
        Also give the fin-robust centre of each section (:func:`core_centre`, (M21)),
        the median line at the section's area centroid across the bend direction.

    Returns
    -------
    Sections

    Notes
    -----
    With in-plane coordinates ``(a, b)`` (``a`` along ``bend_dirs``, ``b`` =
    normal × a), a segment of a cut face is oriented so that the in-plane part
    ``m`` of the face's outward normal lies on its right: direction
    ``(−m_b, m_a)``.  Then Green's theorem gives the section's area
    ``A = ½ Σ (a_p b_q − a_q b_p)`` and first moment
    ``A ā = ⅙ Σ (a_p + a_q)(a_p b_q − a_q b_p)`` exactly for the polygonal cut.
    One pass over the faces per plane (the planes are few, the faces vectorised).
    """
    V, F = _check(V, F)
    origins = np.atleast_2d(np.asarray(origins, dtype=np.float64))
    normals = np.atleast_2d(np.asarray(normals, dtype=np.float64))
    bend_dirs = np.atleast_2d(np.asarray(bend_dirs, dtype=np.float64))
    K = len(origins)
    out = np.full(K, np.nan), np.zeros(K), np.full(K, np.nan), np.full(K, np.nan)
    cores = np.full(K, np.nan)
    for k in range(K):
        nrm, a_dir = normals[k], bend_dirs[k]
        b_dir = np.cross(nrm, a_dir)
        pos = (V @ nrm - origins[k] @ nrm) > 0  # side of each vertex
        pf = pos[F]
        cut = np.flatnonzero(pf.any(axis=1) & ~pf.all(axis=1))
        if not cut.size:
            continue
        Pc = V[F[cut]]  # (c, 3, 3)
        dc = (Pc - origins[k]) @ nrm
        nc = np.cross(Pc[:, 1] - Pc[:, 0], Pc[:, 2] - Pc[:, 0])
        pts = []
        # the two edges whose ends lie on different sides give the segment's ends
        for i, j in ((0, 1), (1, 2), (2, 0)):
            di, dj = dc[:, i], dc[:, j]
            crosses = (di > 0) != (dj > 0)
            lam = np.where(crosses, di / np.where(crosses, di - dj, 1.0), np.nan)
            pts.append(Pc[:, i] + lam[:, None] * (Pc[:, j] - Pc[:, i]))
        pts = np.stack(pts, axis=1)  # (c, 3, 3), NaN on the edge that does not cross
        ok = ~np.isnan(pts[:, :, 0])
        order = np.argsort(~ok, axis=1, kind="stable")[:, :2]
        p = np.take_along_axis(pts, order[:, :1, None], axis=1)[:, 0]
        q = np.take_along_axis(pts, order[:, 1:2, None], axis=1)[:, 0]
        if radius is not None:
            near = np.linalg.norm(0.5 * (p + q) - origins[k], axis=1) <= radius
            p, q, nc = p[near], q[near], nc[near]
            if not len(p):
                continue
        pa, pb = (p - origins[k]) @ a_dir, (p - origins[k]) @ b_dir
        qa, qb = (q - origins[k]) @ a_dir, (q - origins[k]) @ b_dir
        ma, mb = nc @ a_dir, nc @ b_dir
        flip = (qa - pa) * (-mb) + (qb - pb) * ma < 0
        pa, qa = np.where(flip, qa, pa), np.where(flip, pa, qa)
        pb, qb = np.where(flip, qb, pb), np.where(flip, pb, qb)
        cross = pa * qb - qa * pb
        area = 0.5 * cross.sum()
        if not abs(area) > 0:
            continue
        out[0][k] = ((pa + qa) * cross).sum() / (6.0 * area)
        out[1][k] = abs(area)
        ext = np.concatenate([pa, qa])
        out[2][k], out[3][k] = ext.min(), ext.max()
        if core:
            b_bar = ((pb + qb) * cross).sum() / (6.0 * area)
            cores[k] = core_centre(pa, pb, qa, qb, b_bar)
    return Sections(offset=out[0], area=out[1], lo=out[2], hi=out[3],
                    core=cores if core else None)


# ------------------------------------------------------------------ midline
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

    def _at(self, s: np.ndarray):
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
            B, T, k = self._at(s)
            r = Q - B
            n = r[:, 0] * -T[:, 1] + r[:, 1] * T[:, 0]
            den = np.where(np.abs(1.0 - k * n) > 1e-3, 1.0 - k * n, 1e-3)
            s = s + (r * T).sum(axis=1) / den
        B, T, k = self._at(s)
        r = Q - B
        n = r[:, 0] * -T[:, 1] + r[:, 1] * T[:, 0]
        return s, n, k


def _fit(sigma: np.ndarray, values: np.ndarray, weights, spacing: float = None) -> object:
    """Least-squares quintic B-spline through points ``values(σ)``, ``σ`` normalised to [0, 1].

    :data:`KNOT_SPACING` sets the interior knots (uniform in ``σ``); a quintic keeps
    the curvature smooth.  Returns a callable spline of the original ``σ``.
    """
    lo, span = float(sigma[0]), float(sigma[-1] - sigma[0])
    u = (np.asarray(sigma, dtype=np.float64) - lo) / span
    k = 5
    n_int = max(1, min(int(round(1.0 / (spacing or KNOT_SPACING))), len(u) // 4))
    inner = np.linspace(0.0, 1.0, n_int + 2)[1:-1]
    knots = np.concatenate([np.zeros(k + 1), inner, np.ones(k + 1)])
    spl = make_lsq_spline(u, values, knots, k=k, w=weights)

    class _Scaled:
        def __init__(self, f, order=0):
            self.f, self.order = f, order

        def __call__(self, x):
            return self.f((np.asarray(x, dtype=np.float64) - lo) / span) / span**self.order

        def derivative(self, n=1):
            return _Scaled(self.f.derivative(n), self.order + n)

    return _Scaled(spl)


def _midline_from_points(w: int, sigma, X, W, weights=None, spacing: float = None,
                         dense: int = DENSE, source: str = "sections") -> Midline:
    """Fit parametric points ``(X(σ), W(σ))`` by splines and resample them by arc length."""
    sigma = np.asarray(sigma, dtype=np.float64)
    sx = _fit(sigma, np.asarray(X, dtype=np.float64), weights, spacing)
    sw = _fit(sigma, np.asarray(W, dtype=np.float64), weights, spacing)
    sg = np.linspace(sigma[0], sigma[-1], int(dense))
    dx, dw = sx.derivative()(sg), sw.derivative()(sg)
    speed = np.hypot(dx, dw)
    # arc length by the trapezoid rule on the dense grid (the integrand is smooth)
    s_of = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(sg))])
    s_u = np.linspace(0.0, s_of[-1], int(dense))
    sig_u = np.interp(s_u, s_of, sg)
    # one Newton polish of σ(s) on the cubic-spline arc length
    arc = CubicSpline(sg, s_of)
    sig_u = sig_u - (arc(sig_u) - s_u) / np.hypot(sx.derivative()(sig_u), sw.derivative()(sig_u))
    B = np.column_stack([sx(sig_u), sw(sig_u)])
    d1 = np.column_stack([sx.derivative()(sig_u), sw.derivative()(sig_u)])
    d2 = np.column_stack([sx.derivative(2)(sig_u), sw.derivative(2)(sig_u)])
    sp = np.linalg.norm(d1, axis=1)
    T = d1 / sp[:, None]
    kappa = (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / sp**3
    return Midline(w=w, s=s_u, B=B, T=T, kappa=kappa, source=source)


def _initial_midline_x(V, F, w: int, stations: int, trim: float = 0.0,
                       steep: bool = True) -> tuple[Midline, float]:
    """First midline estimate from cuts across the axis, ``x = const``, and a section radius.

    With ``trim > 0`` only the cuts between ``trim`` and ``1 − trim`` of the x extent
    are used (and judged); the midline then ends there.  ``steep = False`` skips the
    60° test (a first estimate for :func:`mirror_midline`, which corrects it).

    Raises
    ------
    MeshDefectError
        When the midline turns more than 60° from the axis, or a cut is wider
        along ``w`` than :data:`MAX_CUT_SPREAD` times the length (it meets the
        body twice): cuts across the axis cannot follow such a bend, a skeleton
        can.
    """
    x0, x1 = float(V[:, 0].min()), float(V[:, 0].max())
    L = x1 - x0
    if not L > 0:
        raise MeshDefectError("the mesh has no extent along x; check mesh.axial")
    xs = np.linspace(x0 + TIP_MARGIN * L, x1 - TIP_MARGIN * L, stations)
    ex = np.zeros((len(xs), 3))
    ex[:, 0] = 1.0
    ew = np.zeros((len(xs), 3))
    ew[:, w] = 1.0
    origins = np.zeros((len(xs), 3))
    origins[:, 0] = xs
    sec = section_centroids(V, F, origins, ex, ew, core=w == 2)
    centre = sec.core if w == 2 else sec.offset
    good = np.isfinite(centre)
    if good.sum() < 8:
        raise MeshDefectError("fewer than 8 cross-sections cut the mesh; is it closed?")
    if trim > 0:
        good &= np.abs((xs - x0) / L - 0.5) <= 0.5 - trim
    spread = float(np.max(sec.hi[good] - sec.lo[good]))
    # steepness of the centroid line itself (its 90th percentile, so that a wide fin cut
    # obliquely does not decide): beyond tan 60° the cuts are too oblique to follow it
    slope = np.abs(np.diff(centre[good]) / np.diff(xs[good]))
    too_steep = steep and np.quantile(slope, 0.9) > math.tan(math.radians(60))
    if spread > MAX_CUT_SPREAD * L or too_steep:
        raise MeshDefectError(
            "the body is bent more than 60° from its axis (or back on itself): cross-sections "
            "across the axis cannot find its midline; give the midline as a skeleton "
            "(body.skeleton, nose to tail) or check mesh.axial"
        )
    mid = _midline_from_points(w, xs[good], xs[good], centre[good],
                               weights=None, spacing=INITIAL_KNOT_SPACING)
    return mid, 0.75 * spread + 1e-12


def _vertex_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """A third of the area of the faces around each vertex (m²)."""
    a = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    return np.bincount(F.ravel(), weights=np.repeat(a / 3.0, 3), minlength=len(V))


def mirror_midline(V, F, midline: Midline, *, stages=None, iterations: int | None = None
                   ) -> Midline:
    """Refine a midline so that the body is mirror symmetric about it (M20).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices of the bent body (body frame, m).
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    midline : Midline
        First estimate (in the bend plane ``(x, w)``); beyond its ends it continues
        along its end tangents.
    stages : sequence of int, optional
        Knot intervals of the correction spline, coarse to fine (default
        :data:`MIRROR_STAGES`).
    iterations : int, optional
        Most Gauss–Newton iterations per stage (default :data:`MIRROR_ITERATIONS`).

    Returns
    -------
    Midline
        With ``source = "mirror"`` and ``mirror_residual`` (m), the area-weighted
        rms distance of the mirror images (about the result) from the surface.

    Notes
    -----
    A body mirror symmetric about its median plane ``w = 0`` and bent by (P6) in
    the ``(x, w)`` plane is mirror symmetric about its midline in the coordinates
    ``(s, n)`` of that midline.  In the coordinates of an estimate, let the true
    midline be ``n = c(s)``.  To first order in ``c`` and ``c'`` the mirror image
    of a surface point ``(s, n)`` about the true midline is
    ``(s + 2 (n − c) c', 2c − n)``, so the image ``(s, −n)`` about the estimate
    lies off the surface by ``r = 2 c ν_n + 2 n c' ν_s`` along the surface
    normal ``ν`` at its closest point (M20).  ``c`` is a cubic B-spline over the
    arc-length range of the vertices, fitted to all vertices by weighted least
    squares (the vertex area divided by the area in its 1/:data:`MIRROR_BINS` of
    the length, a second-difference penalty :data:`MIRROR_SMOOTHING`); the step
    is cut so that it turns the midline by at most :data:`MIRROR_MAX_TURN` and
    moves it by at most :data:`MIRROR_MAX_SHIFT` L; the midline becomes
    ``B + c N``, refitted and parametrised by arc length.  Closest points by
    libigl's ``point_mesh_squared_distance`` on the body unbent along the
    estimate.
    """
    V, F = _check(V, F)
    F = np.ascontiguousarray(F, dtype=np.int64)
    w = midline.w
    mid = midline
    stages = tuple(int(k) for k in (MIRROR_STAGES if stages is None else stages))
    iterations = MIRROR_ITERATIONS if iterations is None else int(iterations)
    for stage, n_int in enumerate(stages):
        last_stage = stage == len(stages) - 1
        for it in range(int(iterations)):
            U, _, s = unbend(V, mid)
            lo, hi = float(s.min()), float(s.max())
            Lb = hi - lo
            Um = U.copy()
            Um[:, w] = -Um[:, w]
            d2, fi, Q = igl.point_mesh_squared_distance(Um, U, F)
            nu = np.cross(U[F[fi, 1]] - U[F[fi, 0]], U[F[fi, 2]] - U[F[fi, 0]])
            nu /= np.maximum(np.linalg.norm(nu, axis=1, keepdims=True), 1e-300)
            r = ((Q - Um) * nu).sum(axis=1)
            n = U[:, w]
            keep = np.sqrt(d2) <= MIRROR_REACH * Lb
            a = _vertex_areas(U, F) * keep
            b = np.clip(((s - lo) / Lb * MIRROR_BINS).astype(np.int64), 0, MIRROR_BINS - 1)
            per_bin = np.bincount(b, weights=a, minlength=MIRROR_BINS)
            wt = np.where(per_bin[b] > 0, a / np.where(per_bin[b] > 0, per_bin[b], 1.0), 0.0)
            # cubic B-spline basis of c and c' at the vertices
            knots = np.concatenate([np.full(4, lo), np.linspace(lo, hi, n_int + 1)[1:-1],
                                    np.full(4, hi)])
            nb = len(knots) - 4
            basis = BSpline(knots, np.eye(nb), 3)
            C0, C1 = basis(s), basis.derivative()(s)
            A = 2.0 * (nu[:, w][:, None] * C0 + (n * nu[:, 0])[:, None] * C1)
            D = np.diff(np.eye(nb), n=2, axis=0)
            M = A.T @ (wt[:, None] * A) + MIRROR_SMOOTHING * wt.sum() * (
                D.T @ D + 1e-3 * np.eye(nb))
            coef = np.linalg.solve(M, A.T @ (wt * r))
            grid = np.linspace(lo, hi, 2001)
            c_max = float(np.abs(basis(grid) @ coef).max())
            turn = float(np.abs(basis.derivative()(grid) @ coef).max())
            step = min(1.0, MIRROR_MAX_TURN / max(turn, 1e-300),
                       MIRROR_MAX_SHIFT * Lb / max(c_max, 1e-300))
            s_k = np.linspace(lo, hi, 4 * STATIONS)
            Bk, Tk, _ = mid._at(s_k)
            P = Bk + (step * (basis(s_k) @ coef))[:, None] * np.column_stack([-Tk[:, 1], Tk[:, 0]])
            done = step * c_max <= MIRROR_TOLERANCE * Lb or it == int(iterations) - 1
            mid = _midline_from_points(w, s_k, P[:, 0], P[:, 1],
                                       dense=DENSE if (last_stage and done) else MIRROR_DENSE,
                                       source="mirror")
            if done:
                break
    U, _, _ = unbend(V, mid)
    Um = U.copy()
    Um[:, w] = -Um[:, w]
    d2, _, _ = igl.point_mesh_squared_distance(Um, U, F)
    a = _vertex_areas(U, F)
    residual = float(np.sqrt((a * d2).sum() / a.sum()))
    return Midline(w=w, s=mid.s, B=mid.B, T=mid.T, kappa=mid.kappa, source="mirror",
                   mirror_residual=residual)


def find_midline(V, F, *, bend: str | int = "lateral", skeleton=None, stations: int = STATIONS,
                 passes: int | None = None, symmetric: bool | None = None) -> Midline:
    """The midline of a (possibly bent) body in its bend plane.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m): ``x`` roughly nose → tail.
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    bend : {"lateral", "dorsoventral"} or int
        Bend plane (``w`` = ``y`` or ``z``).
    skeleton : array_like, shape (k, 3) or (k, 2), optional
        A midline given as a polyline nose → tail (body frame, or ``(x, w)``
        pairs); used instead of cross-sections.
    stations : int
        Cross-section planes per pass.
    passes : int, optional
        Most cross-section passes (default 6, :data:`DV_PASSES` for a dorsoventral
        bend, whose passes apply :data:`DV_RELAX` of each correction and whose
        sections are centred by :func:`core_centre`): the first across the axis, the others normal
        to the previous midline; they stop when the largest correction no longer
        shrinks.
    symmetric : bool, optional
        Whether the straight body is mirror symmetric about ``w = 0`` (a fish or
        a whale bent sideways): then the midline is refined by mirror symmetry
        (:func:`mirror_midline`, (M20)) from a first estimate by cuts across the
        middle 80 % of the axis; if the mirror images then stay more than
        :data:`MIRROR_RESIDUAL` L (rms) from the surface, the body is taken as
        not symmetric and cross-sections decide.  Default: True for a lateral
        bend, False for a dorsoventral one (a back and a belly are not mirror
        images).

    Returns
    -------
    Midline
        Spanning the vertices' projections (mirror symmetry), from ``TIP_MARGIN``
        L behind the nose to ``TIP_MARGIN`` L before the tail (cross-sections),
        or the skeleton's ends; :meth:`Midline.project` extends it.
    """
    V, F = _check(V, F)
    w = bend_axis(bend)
    if skeleton is not None:
        sk = np.asarray(skeleton, dtype=np.float64)
        if sk.ndim != 2 or sk.shape[1] not in (2, 3) or len(sk) < 4:
            raise ConfigError(f"skeleton: expected (k, 3) or (k, 2) points, k >= 4, got {sk.shape}")
        xw = sk if sk.shape[1] == 2 else sk[:, [0, w]]
        seg = np.linalg.norm(np.diff(xw, axis=0), axis=1)
        if not np.all(seg > 0):
            raise ConfigError("skeleton: repeated consecutive points; remove them")
        sigma = np.concatenate([[0.0], np.cumsum(seg)])
        return _midline_from_points(w, sigma, xw[:, 0], xw[:, 1], source="skeleton")
    tried = math.nan
    if (w == 1) if symmetric is None else symmetric:
        # first estimate by cuts across the axis; if that cannot be made or does not lead
        # to a symmetric result, by cuts across the chord from nose tip to tail tip (a C
        # turning 115° or 135° is then cut within 60° of its midline)
        i0, i1 = int(np.argmin(V[:, 0])), int(np.argmax(V[:, 0]))
        chord = V[i1, [0, w]] - V[i0, [0, w]]
        L = float(V[:, 0].max() - V[:, 0].min())
        for phi in (0.0, math.atan2(chord[1], chord[0])):
            c, sn = math.cos(phi), math.sin(phi)
            Vr = V.copy()
            Vr[:, 0], Vr[:, w] = c * V[:, 0] + sn * V[:, w], -sn * V[:, 0] + c * V[:, w]
            try:
                first, _ = _initial_midline_x(Vr, F, w, int(stations), trim=INITIAL_TRIM,
                                              steep=False)
            except MeshDefectError:
                continue
            rot = np.array([[c, -sn], [sn, c]])
            first = Midline(w=w, s=first.s, B=first.B @ rot.T, T=first.T @ rot.T,
                            kappa=first.kappa)
            mid = mirror_midline(V, F, first)
            if mid.mirror_residual <= MIRROR_RESIDUAL * L:
                return mid
            tried = min(mid.mirror_residual, tried) if tried == tried else mid.mirror_residual
    mid, radius = _initial_midline_x(V, F, w, int(stations))
    best, previous = np.inf, mid
    if passes is None:
        passes = DV_PASSES if w == 2 else 6
    relax = DV_RELAX if w == 2 else 1.0
    for _ in range(int(passes) - 1):
        # stations from tip to tip of the body as projected on the current midline
        # (which continues along its end tangents), less the tip margins
        s_v, _, _ = mid.project(V[:, [0, w]])
        lo, hi = float(s_v.min()), float(s_v.max())
        margin = TIP_MARGIN * (hi - lo)
        s_k = np.linspace(lo + margin, hi - margin, int(stations))
        B, T, _ = mid._at(s_k)
        N = np.column_stack([-T[:, 1], T[:, 0]])
        org = np.zeros((len(s_k), 3))
        org[:, 0], org[:, w] = B[:, 0], B[:, 1]
        nrm = np.zeros_like(org)
        nrm[:, 0], nrm[:, w] = T[:, 0], T[:, 1]
        bd = np.zeros_like(org)
        bd[:, 0], bd[:, w] = N[:, 0], N[:, 1]
        sec = section_centroids(V, F, org, nrm, bd, radius=radius, core=w == 2)
        centre = sec.core if w == 2 else sec.offset
        good = np.isfinite(centre)
        if good.sum() < 8:
            break
        # The largest correction away from the tips (the middle 80 %) measures how far the
        # current midline is off; once it stops shrinking (the tip sections are tiny and
        # noisy) keep the midline that was measured best.
        interior = good & (np.abs(np.linspace(-1.0, 1.0, len(s_k))) <= 0.8)
        change = float(np.abs(centre[interior]).max()) if interior.any() else np.inf
        if change >= best:
            mid = previous
            break
        best, previous = change, mid
        P = B[good] + (relax * centre[good])[:, None] * N[good]
        mid = _midline_from_points(w, s_k[good], P[:, 0], P[:, 1],
                                   weights=None)
        if change <= 1e-7 * mid.length:
            break
    return Midline(w=w, s=mid.s, B=mid.B, T=mid.T, kappa=mid.kappa, source="sections",
                   mirror_residual=tried)


# ------------------------------------------------------------- straightening
@dataclass(frozen=True)
class FoldStation:
    """A place where unbending would fold: ``κ n ≥ 1`` on the concave side.

    Attributes
    ----------
    x_over_L : float
        Position along the straightened body (0 nose, 1 tail).
    side : int
        +1 if the part reaching past the centre of curvature is on the ``+w``
        side, −1 on the ``−w`` side.
    kn : float
        Largest ``κ n`` there.
    """

    x_over_L: float
    side: int
    kn: float


@dataclass(frozen=True)
class Straightening:
    """A straightened body and what changed.

    Attributes
    ----------
    V : ndarray, shape (n, 3)
        Straightened vertices: nose tip at ``x = 0``, the midline on ``w = 0``.
    w : int
        Bend coordinate index.
    midline : Midline
        The midline found on the input.
    curvature_before : float
        Largest ``|κ|`` of the input's midline over its middle 90 % (1/m).
    curvature_after : float
        The same for the midline found again on the result (1/m); NaN when the
        result folds so much that no midline is found.
    length_before : float
        Polyline length of the input's midline between the projections of the
        nose and tail tips (m).
    length_after : float
        Nose-to-tail extent of the result along ``x`` (m).
    volume_before, volume_after : float
        Enclosed volumes (m³).
    folds : tuple of FoldStation
        Stations with ``κ n ≥ 1`` (merged runs), empty when it unbends cleanly.
    fold_vertices : ndarray of bool, shape (n,)
        Vertices with ``κ n ≥ 1`` at their own projection.
    flipped_faces : int
        Faces whose normal turned by more than 90° relative to the input after
        removing the midline's local rotation.
    """

    V: np.ndarray
    w: int
    midline: Midline
    curvature_before: float
    curvature_after: float
    length_before: float
    length_after: float
    volume_before: float
    volume_after: float
    folds: tuple
    fold_vertices: np.ndarray
    flipped_faces: int

    @property
    def length_change(self) -> float:
        """Relative length change ``(L_after − L_before)/L_before``."""
        return (self.length_after - self.length_before) / self.length_before

    @property
    def volume_change(self) -> float:
        """Relative volume change ``(V_after − V_before)/V_before``."""
        return (self.volume_after - self.volume_before) / self.volume_before

    @property
    def clean(self) -> bool:
        """True when no station folds and no face flipped."""
        return not self.folds and self.flipped_faces == 0

    @property
    def summary(self) -> str:
        """One line: curvature before → after, length and volume change, folds."""
        L = self.length_before
        folds = "no folds" if self.clean else (
            f"{len(self.folds)} fold place(s), {self.flipped_faces} flipped faces")
        return (f"straightened: max |κ|·L {self.curvature_before * L:.3g} → "
                f"{self.curvature_after * L:.3g}, length {100 * self.length_change:+.2g} %, "
                f"volume {100 * self.volume_change:+.2g} %, {folds}")

    @property
    def details(self) -> tuple[str, ...]:
        """The lines of :meth:`report` as a tuple."""
        return tuple(self.report())

    def report(self) -> list[str]:
        """Lines for the terminal: curvature, length and volume change, folds."""
        L = self.length_before
        lines = [
            f"midline curvature max |κ|·L: {self.curvature_before * L:.4g} before, "
            f"{self.curvature_after * L:.4g} after",
            f"length {self.length_before:.6g} m → {self.length_after:.6g} m "
            f"({100 * self.length_change:+.3g} %), volume {self.volume_before:.6g} m³ → "
            f"{self.volume_after:.6g} m³ ({100 * self.volume_change:+.3g} %)",
        ]
        m = self.midline
        if m.source == "mirror":
            lines.append(f"midline from mirror symmetry (M20): the mirror images lie within "
                         f"{m.mirror_residual / L:.2g} L (rms) of the surface")
        elif m.source == "sections":
            tried = ("" if not math.isfinite(m.mirror_residual) else
                     f" (mirror symmetry left {m.mirror_residual / L:.2g} L rms: not symmetric)")
            lines.append(f"midline from cross-sections{tried}")
        elif m.source == "skeleton":
            lines.append("midline from the skeleton given")
        if self.clean:
            lines.append("unbent without folding")
        for f in self.folds:
            lines.append(
                f"cannot unbend without folding at x/L = {f.x_over_L:.3f} "
                f"({'+' if f.side > 0 else '-'}{'yz'[self.w - 1]} side): κ·n = {f.kn:.3g} ≥ 1, "
                "the part reaches past the centre of curvature"
            )
        if self.flipped_faces:
            lines.append(f"{self.flipped_faces} faces flipped in the straightened mesh")
        return lines


def _fold_runs(xl: np.ndarray, side: np.ndarray, kn: np.ndarray, gap: float = 0.01) -> tuple:
    """Merge fold vertices into stations: per side, runs of ``x/L`` closer than ``gap``."""
    out = []
    for sd in (-1, 1):
        m = side == sd
        if not m.any():
            continue
        order = np.argsort(xl[m])
        x, k = xl[m][order], kn[m][order]
        breaks = np.flatnonzero(np.diff(x) > gap) + 1
        for run_x, run_k in zip(np.split(x, breaks), np.split(k, breaks), strict=True):
            j = int(np.argmax(run_k))
            out.append(FoldStation(x_over_L=float(run_x[j]), side=sd, kn=float(run_k[j])))
    return tuple(sorted(out, key=lambda f: f.x_over_L))


def concave_reach(V, F, midline: Midline, *, radius: float, stations: int = STATIONS
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How far each section normal to the midline reaches on its concave side, times ``κ``.

    Parameters
    ----------
    V, F : ndarray
        The bent mesh (body frame, m) and its faces.
    midline : Midline
        Its midline.
    radius : float
        Segments further than this from the midline point are ignored (m).
    stations : int
        Sections along the midline.

    Returns
    -------
    s : ndarray, shape (K,)
        Arc length of the sections (m).
    side : ndarray of int, shape (K,)
        ``+1`` when the concave side is ``+N`` (``κ > 0``), ``−1`` otherwise.
    kn : ndarray, shape (K,)
        ``κ · n_reach`` with ``n_reach`` the section's extent on the concave side
        (0 for empty sections).  Unbending folds where ``kn >= 1`` (METHODS §2.2).
    """
    s_k = np.linspace(midline.s[0], midline.s[-1], int(stations))
    B, T, k = midline._at(s_k)
    N = np.column_stack([-T[:, 1], T[:, 0]])
    w = midline.w
    org = np.zeros((len(s_k), 3))
    org[:, 0], org[:, w] = B[:, 0], B[:, 1]
    nrm = np.zeros_like(org)
    nrm[:, 0], nrm[:, w] = T[:, 0], T[:, 1]
    bd = np.zeros_like(org)
    bd[:, 0], bd[:, w] = N[:, 0], N[:, 1]
    sec = section_centroids(V, F, org, nrm, bd, radius=radius)
    reach = np.where(k > 0, sec.hi, -sec.lo)
    kn = np.where(np.isfinite(reach), np.abs(k) * np.nan_to_num(reach), 0.0)
    return s_k, np.where(k > 0, 1, -1), kn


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


def _inner_curvature(midline: Midline) -> float:
    """Largest ``|κ|`` over the middle :data:`CURVATURE_SPAN` of the midline (1/m).

    The fitted curve's last few per cent at each tip rest on tiny sections and
    carry spurious curvature; the report leaves them out.
    """
    u = (midline.s - midline.s[0]) / midline.length
    inner = np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN
    return float(np.abs(midline.kappa[inner]).max())


def straighten(V, F, *, bend: str | int = "lateral", skeleton=None, stations: int = STATIONS,
               passes: int | None = None) -> Straightening:
    """Unbend a bent body into a straight prone one of the same length (METHODS §2.2).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m), ``x`` roughly nose → tail.
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    bend : {"lateral", "dorsoventral"} or int
        Plane of the bend.
    skeleton : array_like, optional
        The midline as a polyline nose → tail instead of cross-sections
        (:func:`find_midline`).
    stations, passes : int
        Cross-section stations and passes (:func:`find_midline`).

    Returns
    -------
    Straightening
        The straight body (nose at ``x = 0``, midline on ``w = 0``) with the
        curvature, length and volume before and after and where it folds.

    Notes
    -----
    Inverse of (M3)/(P6): a point at arc length ``s`` and normal offset ``n`` of
    the midline goes to ``(s − s_nose, n)``; ``s_nose`` is the smallest ``s``
    over the vertices (the nose tip).  Fold criterion ``κ n ≥ 1`` per vertex,
    and a face check: a face's normal, rotated back by the midline angle at its
    centroid, against the straightened face's normal.
    """
    V, F = _check(V, F)
    w = bend_axis(bend)
    mid = find_midline(V, F, bend=w, skeleton=skeleton, stations=stations, passes=passes)
    U, kn, s = unbend(V, mid)
    s_nose = float(s.min())
    U[:, 0] -= s_nose
    L_after = float(U[:, 0].max())
    # length before: the midline's polyline between the nose and tail projections
    sl = np.linspace(s_nose, float(s.max()), DENSE)
    Bl, _, _ = mid._at(sl)
    L_before = float(np.linalg.norm(np.diff(Bl, axis=0), axis=1).sum())
    # folds: sections reaching past the centre of curvature, vertices, and flipped faces
    bad = kn >= 1.0
    side = np.sign(U[:, w]).astype(int)
    st_s, st_side, st_kn = concave_reach(V, F, mid, radius=1.5 * float(np.abs(U[:, w]).max()),
                                         stations=stations)
    # the spline's tips carry spurious curvature: judge the middle CURVATURE_SPAN only
    u = (st_s - mid.s[0]) / mid.length
    hit = (st_kn >= 1.0) & (np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN)
    xl = np.concatenate([U[bad, 0] / L_after, (st_s[hit] - s_nose) / L_after])
    folds = _fold_runs(xl, np.concatenate([side[bad], st_side[hit]]),
                       np.concatenate([kn[bad], st_kn[hit]])) if xl.size else ()
    n0 = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n1 = np.cross(U[F[:, 1]] - U[F[:, 0]], U[F[:, 2]] - U[F[:, 0]])
    sc = s[F].mean(axis=1)
    _, T, _ = mid._at(sc)
    c, sn = T[:, 0], T[:, 1]  # rotation by −θ in the (x, w) plane
    r = n0.copy()
    r[:, 0] = c * n0[:, 0] + sn * n0[:, w]
    r[:, w] = -sn * n0[:, 0] + c * n0[:, w]
    flipped = int(((r * n1).sum(axis=1) < 0).sum())
    try:
        again = find_midline(U, F, bend=w, stations=stations, passes=1, symmetric=False)
        curvature_after = _inner_curvature(again)
        u = (again.s - again.s[0]) / again.length
        residual = float(np.abs(again.B[np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN, 1]).max())
    except MeshDefectError:  # the result folds too much to be cut across its axis
        curvature_after = residual = math.nan
    if skeleton is None and not residual <= STRAIGHT_RESIDUAL * L_after:
        raise MeshDefectError(
            f"straightening from cross-sections failed: the midline of the result still "
            f"departs {residual / L_after:.3g} L from a straight line (more than "
            f"{STRAIGHT_RESIDUAL} L); wide fins or a head cut obliquely mislead the sections: "
            "give the midline as a skeleton (body.skeleton, nose to tail)"
        )
    return Straightening(
        V=U, w=w, midline=mid,
        curvature_before=_inner_curvature(mid),
        curvature_after=curvature_after,
        length_before=L_before, length_after=L_after,
        volume_before=volume(V, F), volume_after=volume(U, F),
        folds=folds, fold_vertices=bad, flipped_faces=flipped,
    )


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
    B, T, _ = midline._at(V[:, 0] - x0)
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


def straighten_mesh(V, F, *, bend: str | int = "lateral", skeleton=None
                    ) -> tuple[np.ndarray, np.ndarray, Straightening]:
    """:func:`straighten` as a mesh transform: ``(V, F) -> (V', F, report)``.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m).
    F : ndarray of int, shape (m, 3)
        Faces (unchanged).
    bend : {"lateral", "dorsoventral"} or int
        Bend plane.
    skeleton : array_like, optional
        Midline polyline nose → tail.

    Returns
    -------
    V : ndarray, shape (n, 3)
        Straightened vertices.
    F : ndarray
        The faces, as given.
    report : Straightening
        With ``summary`` (one line) and ``details`` (lines).
    """
    r = straighten(V, F, bend=bend, skeleton=skeleton)
    return r.V, np.asarray(F), r
