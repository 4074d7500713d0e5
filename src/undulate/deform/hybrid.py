"""Hybrid dolphin kick: rigid limbs on a flexible spine (METHODS §4, (M11), (M12)).

The torso backbone runs in the ``x–z`` plane from the shoulder ``S`` through the
seventh thoracic vertebra ``T7`` and the third lumbar vertebra ``L3`` to the hip
``H``.  It is written in the **torso frame**: origin at ``S(t)`` (the heave of
(M5)), axis ``e_u`` along the rigid torso line (the prone line ``S → H`` turned by
``α_1(t)``), normal ``e_δ`` (``e_u`` turned by +90° in the ``x → z`` sense, i.e.
towards the back).  The backbone is the graph ``δ(u)`` over that line:

    δ(u) = δ_i + (δ_i+1 − δ_i) σ(τ),  σ(τ) = 3τ² − 2τ³,  τ = (u − u_i)/(u_i+1 − u_i)   (M12)

on ``[u_S, u_7]``, ``[u_7, u_3]``, ``[u_3, u_H]`` with ``δ_S = δ_H = 0`` — the
cubic with zero slope at both ends of every piece (the "maximum condition" at
T7 and L3, tangent to the rigid torso line at S and H).  Beyond the ends the
curve continues straight (``δ = 0``): head and pelvis move with the rigid torso.
The vertebrae move by (M11), ``δ_7(t) = δ_7,0 + A_7 sin(2πt + φ_7)`` and likewise
``δ_3``; ``u_7`` and ``u_3`` are fixed, ``u_H(t)`` is solved so that the arc
length ``l_1 + l_2 + l_3`` equals the prone backbone length.

Torso vertices are mapped like the fish (§2.2): the foot point of each prone
vertex on the prone backbone gives its arc-length coordinate ``s`` and signed
normal offset ``n_0``; at time ``t`` it is placed at ``B_t(s) + n_0 N_t(s)``
with the lateral coordinate unchanged.  ``B_t(s)`` comes from the inversion
(M3) of the moving curve's arc length, done twice, independently:

- the reference (:meth:`HybridDeformation.pose_reference`): with
  :mod:`undulate.deform.backbone` on a backbone grid
  (:class:`~undulate.deform.backbone.ArcLengthMap`) and the placement by
  :func:`~undulate.deform.backbone.bend_points`, with ``δ_t(u)`` as the slope
  function in the torso frame.  Because ``δ''`` jumps at the knots, the arc length
  is tabulated per cubic piece (a smooth integrand on each) and the pieces are
  joined by a small solver handed to ``ArcLengthMap.build``;
- the compiled pass (:meth:`HybridDeformation.pose`): per piece, uniform tables in
  ``s`` of ``u_t``, ``δ_t``, ``cos ψ``, ``sin ψ`` and ``ψ`` (:class:`undulate.kernels.SpineTable`),
  so that a vertex costs five cubic look-ups: ``(u − n_0 sin ψ, δ + n_0 cos ψ)``.

Limbs are the rigid chain of §3: the hip sits on the rigid torso line at
``u_H(t)``, ``H(t) = S(t) + u_H(t) e_u(t)``, and the legs hang from it by (M7);
the arms turn about ``S(t)``.  Skin stretching (M9) uses the blend zones of
:mod:`undulate.deform.skin` with the flexible torso as the proximal map at the
shoulder and the hip:

    p = T_t(p_0) + [R(α_1 + β θ_j) − R(α_1)] (p_0 − P_j,0)

``T_t`` is the torso map; for points beyond the hip it is the rigid torso
motion about ``H(t)``, so the formula is the rigid rotation blend of (M9) when
the spine is straight.  The volume correction (M10) is that of
:mod:`undulate.deform.volume`, its prone vectors turned with each point's
local rotation; modes ``exact`` (cubic ``V(N)`` per frame), ``wave``, ``static``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

from undulate.atomic import atomic_write_bytes
from undulate.body.body import Body
from undulate.body.swimmer import ARMS
from undulate.deform.backbone import (
    ArcLengthMap,
    ArcLengthTable,
    arc_length_table,
    bend_points,
    solve_axial_correction,
)
from undulate.deform.chain import (
    ANKLE,
    FINGERTIPS,
    HIP,
    KNEE,
    SHOULDER,
    TOE,
    ChainWeights,
    DolphinKick,
    _nearest_labels,
    _require_human,
    chain_positions,
    prone_pivots,
)
from undulate.deform.pose import Pose, rotate_in_plane
from undulate.deform.skin import (
    DEFAULT_K,
    JOINTS,
    blend_half_widths,
    blend_zones,
    joint_radii,
    label_plane_conflicts,
    skin_weights,
)
from undulate.deform.volume import (
    CALIBRATION_FRAMES,
    MODES,
    correction_vectors,
    k2_vector,
    smallest_root,
    volume_cubic,
    volume_wave,
)
from undulate.errors import ConfigError, LandmarkError, SolverError
from undulate.mesh.measures import volume

__all__ = [
    "HybridDeformation", "SpineCurve", "SpineMotion", "SpineState", "backbone_curves",
    "foot_points", "hybrid_deformation", "piece_lengths", "piecewise_solver",
    "solve_hip_end", "spine_motion", "spine_state", "step_table", "torso_frame",
    "write_backbone_table",
]

W = 2  # human bending coordinate: z
#: Vertebrae of the flexible spine and their default motion (METHODS §6.3):
#: amplitude (m) and phase (degrees) of (M11).
VERTEBRAE = ("T7", "L3")
DEFAULT_SPINE = {"T7": (0.010, 20.0), "L3": (0.015, 40.0)}
#: Points of the backbone in the skeleton line (METHODS §1 asks for ≥ 2001); the
#: polyline's chord error, ``∝ κ² Δs²``, then changes the length by < 1e-10.
BACKBONE_SAMPLES = 8001
#: Relative tolerance of the arc-length solves (METHODS §2.2).
TOL = 1e-12
_FOOT_ITER = 60


# --------------------------------------------------------------------------- spine motion


@dataclass(frozen=True)
class SpineMotion:
    """Deviation of T7 and L3 from the rigid torso line over the cycle (M11).

    Attributes
    ----------
    offset : ndarray, shape (2,)
        Prone deviations ``δ_7,0``, ``δ_3,0`` (m), positive towards the back.
    amplitude : ndarray, shape (2,)
        ``A_7``, ``A_3`` (m).
    phase : ndarray, shape (2,)
        ``φ_7``, ``φ_3`` (rad), relative to the shoulder heave.
    """

    offset: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def deviations(self, t: float) -> np.ndarray:
        """``(δ_7(t), δ_3(t)) = δ_0 + A sin(2πt + φ)`` (M11), metres, shape (2,)."""
        return self.offset + self.amplitude * np.sin(2 * np.pi * float(t) + self.phase)


def spine_motion(table: Mapping | None, prone_deviations: np.ndarray) -> SpineMotion:
    """Read the spine motion from the ``[kick]`` table (its ``T7`` and ``L3`` sub-tables).

    Parameters
    ----------
    table : mapping or None
        The ``[kick]`` table; only ``T7`` and ``L3`` are read, each with optional
        ``offset`` (m, default the body's own prone deviation), ``amplitude`` (m) and
        ``phase`` (degrees); defaults METHODS §6.3.
    prone_deviations : ndarray, shape (2,)
        The body's prone ``δ_7,0``, ``δ_3,0`` from its landmarks (m).

    Returns
    -------
    SpineMotion
    """
    table = {} if table is None else table
    if not isinstance(table, Mapping):
        raise ConfigError(f"kick = {table!r}: expected a table with T7 and L3 sub-tables")
    rows = []
    for i, name in enumerate(VERTEBRAE):
        sub = table.get(name, {})
        if not isinstance(sub, Mapping):
            raise ConfigError(f"kick.{name} = {sub!r}: expected a table "
                              "{offset (m), amplitude (m), phase (deg)}")
        unknown = sorted(set(sub) - {"offset", "amplitude", "phase"})
        if unknown:
            raise ConfigError(f"kick.{name}: unknown key(s) {', '.join(unknown)}; "
                              "known: offset, amplitude, phase")
        amp, phase = DEFAULT_SPINE[name]
        row = []
        for key, default in (("offset", prone_deviations[i]), ("amplitude", amp),
                             ("phase", phase)):
            v = sub.get(key, default)
            try:
                x = float(v)
            except (TypeError, ValueError):
                x = float("nan")
            if not np.isfinite(x) or isinstance(v, bool):
                raise ConfigError(f"kick.{name}.{key} = {v!r}: expected a finite number")
            row.append(x)
        rows.append(row)
    a = np.array(rows)
    return SpineMotion(offset=a[:, 0], amplitude=a[:, 1], phase=np.radians(a[:, 2]))


# --------------------------------------------------------------------------- backbone curve


@dataclass(frozen=True)
class SpineCurve:
    """The backbone ``δ(u)`` in the torso frame: three cubic steps with zero end slopes (M12).

    Attributes
    ----------
    knots : ndarray, shape (4,)
        ``u_S = 0, u_7, u_3, u_H`` (m), increasing.
    values : ndarray, shape (4,)
        ``0, δ_7, δ_3, 0`` (m).
    """

    knots: np.ndarray
    values: np.ndarray

    def _local(self, u):
        u = np.asarray(u, dtype=np.float64)
        i = np.clip(np.searchsorted(self.knots, u, side="right") - 1, 0, 2)
        a = self.knots[i]
        h = self.knots[i + 1] - a
        tau = np.clip((u - a) / h, 0.0, 1.0)
        dy = self.values[i + 1] - self.values[i]
        inside = (u > self.knots[0]) & (u < self.knots[3])
        return i, h, tau, dy, inside

    def value(self, u) -> np.ndarray:
        """``δ(u)`` (m); 0 beyond the ends."""
        i, _, tau, dy, _ = self._local(u)
        return self.values[i] + dy * (tau * tau * (3.0 - 2.0 * tau))

    def slope(self, u) -> np.ndarray:
        """``δ'(u)``; 0 at the knots and beyond the ends."""
        _, h, tau, dy, _ = self._local(u)
        return dy * 6.0 * tau * (1.0 - tau) / h

    def second(self, u) -> np.ndarray:
        """``δ''(u)`` (1/m), one-sided at the knots, 0 beyond the ends."""
        _, h, tau, dy, inside = self._local(u)
        return np.where(inside, dy * 6.0 * (1.0 - 2.0 * tau) / (h * h), 0.0)

    def curvature(self, u) -> np.ndarray:
        """Signed curvature ``κ = δ'' / (1 + δ'²)^{3/2}`` (positive: turning towards ``+δ``)."""
        fx = self.slope(u)
        return self.second(u) / (1.0 + fx * fx) ** 1.5

    def slope_function(self, u, t=0.0) -> np.ndarray:
        """``δ'`` with the ``(X, t)`` signature of :mod:`undulate.deform.backbone`."""
        return self.slope(u)

    def piece_table(self, i: int, t: float = 0.0, *, tol: float = TOL) -> ArcLengthTable:
        """Arc-length table of piece ``i`` in its own coordinate ``X = u − u_i`` (M3 quadrature)."""
        h = float(self.knots[i + 1] - self.knots[i])
        if not h > 0:
            raise SolverError(f"backbone piece {i + 1} has length {h:.3g} m along the torso "
                              "line; the spine landmarks S, T7, L3, H must be in order")
        return step_table(h, float(self.values[i + 1] - self.values[i]), t, tol=tol)

    def tables(self, t: float = 0.0, *, tol: float = TOL) -> tuple:
        """The three piece tables."""
        return tuple(self.piece_table(i, t, tol=tol) for i in range(3))


def step_table(h: float, dy: float, t: float = 0.0, *, tol: float = TOL) -> ArcLengthTable:
    """Arc-length table of one cubic step of run ``h`` and rise ``dy`` (zero end slopes).

    The slope ``δ'(X) = 6 dy τ(1 − τ)/h``, ``τ = X/h``, is a polynomial on the piece,
    so the composite Gauss–Legendre of :func:`undulate.deform.backbone.arc_length_table`
    converges spectrally on it.
    """

    def fx(X, _t):
        tau = X / h
        return dy * 6.0 * tau * (1.0 - tau) / h

    return arc_length_table(fx, 0.0, h, t, tol=tol)


def piece_lengths(curve: SpineCurve, tables) -> np.ndarray:
    """Arc lengths ``l_1, l_2, l_3`` of the pieces (m), from their tables."""
    return np.array([tb.arc_length(curve.knots[i + 1] - curve.knots[i])
                     for i, tb in enumerate(tables)], dtype=np.float64)


def solve_hip_end(u3: float, delta3: float, target: float, t: float = 0.0, *,
                  tol: float = TOL) -> float:
    """The free end ``u_H`` of the third piece with arc length ``l_3 = target`` (M12).

    Parameters
    ----------
    u3 : float
        ``u_3`` (m).
    delta3 : float
        ``δ_3(t)`` (m); the piece runs from ``(u_3, δ_3)`` to ``(u_H, 0)`` with zero end slopes.
    target : float
        Required arc length of the piece (m): the prone backbone length minus ``l_1 + l_2``.
    t : float
        Cycle time (for messages).
    tol : float
        Relative tolerance of the length.

    Returns
    -------
    float
        ``u_H`` (m).

    Notes
    -----
    ``l_3(Δ) = ∫_0^1 sqrt(Δ² + (6 δ_3 τ(1 − τ))²) dτ`` grows with ``Δ = u_H − u_3``,
    and ``Δ ≤ l_3 ≤ Δ + |δ_3|``, which brackets the root; Brent's method on the
    quadrature of :func:`undulate.deform.backbone.arc_length_table`.
    """
    _check_lumbar_piece(target, delta3, t)

    def excess(D):
        return float(step_table(D, -delta3, t, tol=tol).arc_length(D)) - target

    lo, hi = target - abs(delta3), target
    if delta3 == 0.0:
        return u3 + target
    f_lo, f_hi = excess(lo), excess(hi)
    if f_hi <= 0.0:
        return u3 + hi
    if f_lo >= 0.0:
        return u3 + lo
    D = brentq(excess, lo, hi, xtol=1e-3 * tol * target, rtol=4 * np.finfo(float).eps,
               maxiter=200)
    return u3 + D


def _check_lumbar_piece(target: float, delta3: float, t: float) -> None:
    """The third piece can reach the hip only if its arc length exceeds ``|δ_3|``."""
    if not target > abs(delta3):
        raise SolverError(
            f"t = {t:.4f}: the lumbar piece needs arc length {target:.4g} m but L3 deviates "
            f"{delta3:.4g} m from the torso line; reduce kick.L3.amplitude or offset"
        )


def piecewise_solver(curve: SpineCurve, tables, lengths: np.ndarray, *, tol: float = TOL):
    """``s -> D = u_t(s) − s``: (M3) on the moving backbone, piece by piece.

    Parameters
    ----------
    curve : SpineCurve
        The backbone at time t.
    tables : tuple of 3 ArcLengthTable
        Its piece tables (:meth:`SpineCurve.tables`).
    lengths : ndarray, shape (3,)
        Piece arc lengths.
    tol : float
        Relative tolerance of the Newton polish.

    Returns
    -------
    callable
        Maps prone arc lengths ``s`` (any shape, m) to the axial correction ``D`` (m);
        ``D = 0`` for ``s ≤ 0`` and ``u_H − L`` for ``s ≥ L`` (the straight ends).
    """
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    knots = curve.knots

    def solver(s):
        s = np.asarray(s, dtype=np.float64)
        D = np.zeros_like(s)
        D[s >= cum[3]] = knots[3] - cum[3]
        for i in range(3):
            m = (s > cum[i]) & (s < cum[i + 1])
            if np.any(m):
                sl = np.minimum(s[m] - cum[i], lengths[i])
                X = sl + solve_axial_correction(sl, tables[i], tol=tol)
                D[m] = (knots[i] + X) - s[m]
        return D

    return solver


@dataclass(frozen=True)
class SpineState:
    """The backbone at one time: the curve with its end ``u_H`` and two forms of ``u_t(s)``.

    Attributes
    ----------
    t : float
        Cycle time.
    curve : SpineCurve
        ``δ_t(u)``.
    lengths : ndarray, shape (3,)
        ``l_1, l_2, l_3`` (m).
    tol : float
        Relative tolerance of the arc-length solves.
    """

    t: float
    curve: SpineCurve
    lengths: np.ndarray
    tol: float = TOL

    @cached_property
    def arc_map(self) -> ArcLengthMap:
        """``u_t(s)`` on ``[0, L]`` (M3) by the quadrature of :mod:`undulate.deform.backbone`.

        The reference form: the piece tables of :meth:`SpineCurve.tables` joined by
        :func:`piecewise_solver`, on a backbone grid refined to the tolerance.
        """
        tables = self.curve.tables(self.t, tol=self.tol)
        solver = piecewise_solver(self.curve, tables, self.lengths, tol=self.tol)
        return ArcLengthMap.build(self.curve.slope_function, self.t, 0.0, self.length,
                                  tol=self.tol, solver=solver)

    @cached_property
    def table(self):
        """The backbone as tables in ``s`` (:class:`undulate.kernels.SpineTable`).

        Solved independently of :attr:`arc_map`: (M3) by marching Newton on each
        piece, ``u``, ``δ``, ``cos ψ``, ``sin ψ``, ``ψ`` by cubic Hermite with exact slopes.
        """
        from undulate.kernels import spine_table

        return spine_table(self.curve.knots, self.curve.values, self.lengths, tol=self.tol)

    @property
    def length(self) -> float:
        """Backbone arc length ``l_1 + l_2 + l_3`` (m)."""
        return float(self.lengths.sum())

    @property
    def u_hip(self) -> float:
        """``u_H(t)`` (m)."""
        return float(self.curve.knots[3])

    def correction(self, s) -> np.ndarray:
        """``D(s) = u_t(s) − s`` (m) anywhere: interpolated on the backbone, constant beyond."""
        s = np.asarray(s, dtype=np.float64)
        L = self.length
        inner = self.arc_map.correction(np.clip(s, 0.0, L))
        return np.where(s <= 0.0, 0.0, np.where(s >= L, self.u_hip - L, inner))


def spine_state(u7: float, u3: float, deviations: np.ndarray, target: float, t: float, *,
                tol: float = TOL) -> SpineState:
    """Solve the backbone at time ``t``: ``u_H`` by length consistency, then ``u_t(s)``.

    Parameters
    ----------
    u7, u3 : float
        Fixed knots (m) along the torso line.
    deviations : ndarray, shape (2,)
        ``δ_7(t)``, ``δ_3(t)`` (m), (M11).
    target : float
        Prone backbone length (m).
    t : float
        Cycle time.
    tol : float
        Relative tolerance.

    Returns
    -------
    SpineState

    Notes
    -----
    (M12): ``l_1 + l_2 + l_3 = L_0`` fixes ``u_H``.  Each piece's length is
    ``l(h) = ∫_0^1 sqrt(h² + (6 Δδ τ(1 − τ))²) dτ`` (:data:`~undulate.kernels.SPINE_GL`
    Gauss–Legendre points, exact to rounding for this analytic integrand), and
    ``u_H − u_3`` solves ``l(h) = L_0 − l_1 − l_2`` by Newton
    (:func:`undulate.kernels.step_run`; :func:`solve_hip_end` is the bracketing
    reference).  (M3) on the moving curve is done on demand, as
    :attr:`SpineState.arc_map` or :attr:`SpineState.table`.
    """
    from undulate.kernels import SPINE_GL, step_length, step_run

    d7, d3 = (float(v) for v in deviations)
    x, w = _unit_rule(SPINE_GL)
    l12 = np.array([step_length(u7, d7, x, w)[0], step_length(u3 - u7, d3 - d7, x, w)[0]])
    rest = target - float(l12.sum())
    _check_lumbar_piece(rest, d3, t)
    h3, steps = step_run(rest, -d3, x, w, 1e-3 * tol)
    if steps < 0:
        raise SolverError(f"t = {t:.4f}: the hip end u_H did not converge; check the T7 and L3 "
                          "motion (kick.T7, kick.L3)")
    curve = SpineCurve(knots=np.array([0.0, u7, u3, u3 + h3]),
                       values=np.array([0.0, d7, d3, 0.0]))
    lengths = np.append(l12, step_length(h3, -d3, x, w)[0])
    return SpineState(t=float(t), curve=curve, lengths=lengths, tol=tol)


def _unit_rule(nodes: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points and weights on ``[0, 1]``."""
    from undulate.deform.backbone import legendre_rule

    x, w = legendre_rule(nodes)
    return 0.5 * (x + 1.0), 0.5 * w


def torso_frame(P: np.ndarray, origin: np.ndarray, angle: float
                ) -> tuple[np.ndarray, np.ndarray]:
    """Torso-frame coordinates ``(u, v)`` of body-frame points.

    Parameters
    ----------
    P : ndarray, shape (n, 3)
        Points, body frame (m).
    origin : ndarray, shape (3,)
        The shoulder ``S``.
    angle : float
        Angle of the torso line in the ``x → z`` sense (rad).

    Returns
    -------
    u, v : ndarray, shape (n,)
        Coordinate along the torso line and deviation from it towards the back (m).
    """
    Q = rotate_in_plane(np.asarray(P, np.float64) - origin, -angle, W)
    return Q[:, 0], Q[:, W]


def foot_points(u: np.ndarray, v: np.ndarray, curve: SpineCurve, *,
                tol: float = 1e-15) -> np.ndarray:
    """Foot ``u*`` of the perpendicular from points ``(u, v)`` onto the curve ``δ`` (straight ends).

    Parameters
    ----------
    u, v : ndarray, shape (n,)
        Points in the torso frame (m).
    curve : SpineCurve
        Prone backbone.
    tol : float
        Step size (m) at which Newton stops.

    Returns
    -------
    ndarray, shape (n,)
        ``u*`` with ``(u − u*) + (v − δ(u*)) (−δ'(u*)) = 0``.

    Notes
    -----
    Newton on ``φ(u*) = u* − u + (δ(u*) − v) δ'(u*)``, ``φ' = 1 + δ'² − (v − δ) δ''``,
    from the straight-line guess ``u* = u`` (exact beyond the ends).  ``φ' ≤ 0`` means
    the point lies beyond the centre of curvature of the prone backbone: the normal
    coordinates are not unique there and the method cannot place it.
    """
    us = np.array(u, dtype=np.float64, copy=True)
    scale = max(float(np.max(np.abs(u))) if u.size else 1.0, 1.0)
    for _ in range(_FOOT_ITER):
        d, d1, d2 = curve.value(us), curve.slope(us), curve.second(us)
        dphi = 1.0 + d1 * d1 - (v - d) * d2
        if np.any(dphi <= 0.0):
            bad = np.flatnonzero(dphi <= 0.0)
            raise SolverError(
                f"{bad.size} torso point(s) lie beyond the centre of curvature of the prone "
                f"backbone (first at u = {us[bad[0]]:.4g} m, offset {v[bad[0]]:.4g} m); "
                "reduce kick.T7/L3 offset or check the T7 and L3 landmarks"
            )
        step = ((us - u) + (d - v) * d1) / dphi
        us -= step
        if not np.any(np.abs(step) > tol * scale):
            return us
    raise SolverError(f"foot points on the prone backbone did not converge (last step "
                      f"{np.max(np.abs(step)):.3g} m)")


def prone_arc_length(u: np.ndarray, curve: SpineCurve, tables, lengths: np.ndarray
                     ) -> np.ndarray:
    """Arc length ``S_0(u)`` from the shoulder along the prone backbone (straight ends), m."""
    u = np.asarray(u, dtype=np.float64)
    cum = np.concatenate([[0.0], np.cumsum(lengths)])
    s = np.where(u <= 0.0, u, cum[3] + (u - curve.knots[3]))
    for i in range(3):
        m = (u > curve.knots[i]) & (u < curve.knots[i + 1])
        s[m] = cum[i] + tables[i].arc_length(u[m] - curve.knots[i])
    return s


# --------------------------------------------------------------------------- deformation


@dataclass(frozen=True)
class PreparedPoints:
    """Per-point data of the hybrid map, computed once from prone points.

    Attributes
    ----------
    weights : ChainWeights
        Skin-blended chain weights (M9).
    rel : ndarray, shape (n, 3)
        ``p_0 − P_j,0`` with ``j`` the point's pivot.
    flex : ndarray of int, shape (f,)
        Points carried by the torso map (torso, arms, hip zone).
    s, y, n0 : ndarray, shape (f,)
        Prone arc-length coordinate, lateral coordinate and signed normal offset of
        those points (m).
    psi0 : ndarray, shape (f,)
        Prone backbone angle ``atan δ_0'`` at their foot points (rad).
    D0 : ndarray, shape (n, 3)
        Prone volume-correction vectors (M10).
    """

    weights: ChainWeights
    rel: np.ndarray
    flex: np.ndarray
    s: np.ndarray
    y: np.ndarray
    n0: np.ndarray
    psi0: np.ndarray
    D0: np.ndarray


@dataclass(frozen=True)
class HybridDeformation:
    """Rigid limbs on a flexible spine (METHODS §4): method ``"hybrid"``.

    Attributes
    ----------
    body : Body
        The prone swimmer.
    kick : DolphinKick
        Limb kinematics (M5)–(M7).
    spine : SpineMotion
        T7/L3 motion (M11).
    half_widths : ndarray, shape (4,)
        Blend half-widths at shoulder, hip, knee, ankle (m).
    radii : ndarray, shape (4,)
        Local radii ``r_j`` (m).
    k2 : ndarray, shape (4,)
        Volume-correction factors.
    mode : {"exact", "static", "wave"}
        How ``N(t)`` is chosen.
    wave : tuple of float or None
        ``(A_N, φ_N, N_0)`` for the modes wave/static.
    """

    body: Body
    kick: DolphinKick
    spine: SpineMotion
    half_widths: np.ndarray
    radii: np.ndarray
    k2: np.ndarray
    mode: str = "exact"
    wave: tuple | None = None
    name: str = "hybrid"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    # ---- prone geometry
    @cached_property
    def prone(self) -> np.ndarray:
        """Prone pivots (6, 3)."""
        return prone_pivots(self.body)

    @cached_property
    def line_angle(self) -> float:
        """Angle ``α_l`` of the prone torso line ``S → H`` in the ``x → z`` sense (rad)."""
        d = self.prone[HIP] - self.prone[SHOULDER]
        return float(np.arctan2(d[W], d[0]))

    def torso_frame(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Prone torso-frame coordinates ``(u, v)`` of body-frame points ``P`` (n, 3)."""
        return torso_frame(P, self.prone[SHOULDER], self.line_angle)

    @cached_property
    def knots0(self) -> tuple[float, float, float]:
        """``u_7``, ``u_3``, ``u_H,0`` (m): the landmarks projected on the prone line."""
        lm = self.body.landmarks
        u, _ = self.torso_frame(np.array([lm["T7"], lm["L3"], self.prone[HIP]]))
        return float(u[0]), float(u[1]), float(u[2])

    @cached_property
    def prone_curve(self) -> SpineCurve:
        """The prone backbone ``δ_0`` through the prone deviations."""
        u7, u3, uH = self.knots0
        d7, d3 = self.spine.offset
        return SpineCurve(knots=np.array([0.0, u7, u3, uH]), values=np.array([0.0, d7, d3, 0.0]))

    @cached_property
    def prone_tables(self) -> tuple:
        """Piece tables of the prone backbone."""
        return self.prone_curve.tables()

    @cached_property
    def prone_lengths(self) -> np.ndarray:
        """``l_1, l_2, l_3`` of the prone backbone (m)."""
        return piece_lengths(self.prone_curve, self.prone_tables)

    @cached_property
    def backbone_length(self) -> float:
        """Prone backbone length ``L_0`` from S to H (m)."""
        return float(self.prone_lengths.sum())

    @cached_property
    def samples(self) -> np.ndarray:
        """Arc lengths of the backbone skeleton points (m), :data:`BACKBONE_SAMPLES` from S to H."""
        return np.linspace(0.0, self.backbone_length, BACKBONE_SAMPLES)

    @cached_property
    def prone_backbone(self) -> np.ndarray:
        """Prone backbone points (k, 3) at :attr:`samples` (ends: the pivots S and H)."""
        solver = piecewise_solver(self.prone_curve, self.prone_tables, self.prone_lengths)
        s = self.samples
        P = self._backbone_points(self.prone_curve, s, s + solver(s), self.prone[SHOULDER],
                                  self.line_angle)
        P[0], P[-1] = self.prone[SHOULDER], self.prone[HIP]
        return P

    @cached_property
    def prone_skeleton(self) -> np.ndarray:
        """Prone skeleton (k, 3): fingertips, the backbone S → H, knee, ankle, toe (METHODS §1)."""
        P = self.prone
        return np.vstack([P[FINGERTIPS][None], self.prone_backbone, P[[KNEE, ANKLE, TOE]]])

    # ---- per-point preparation
    def prepare(self, P0: np.ndarray, arms: np.ndarray) -> PreparedPoints:
        """Weights, torso coordinates ``(s, n_0)`` and correction vectors of prone points."""
        P0 = np.asarray(P0, dtype=np.float64)
        h = self.half_widths
        w = skin_weights(P0, arms, self.prone, h)
        zones = blend_zones(P0, arms, self.prone, h)
        flex = np.flatnonzero((w.pivot == SHOULDER) | ((w.pivot == HIP) & (zones.zone == 1)))
        u, v = self.torso_frame(P0[flex])
        us = foot_points(u, v, self.prone_curve)
        c = self.prone_curve
        fx = c.slope(us)
        n0 = (v - c.value(us)) * np.sqrt(1.0 + fx * fx)
        s = prone_arc_length(us, c, self.prone_tables, self.prone_lengths)
        D0 = correction_vectors(P0, arms, self.body, h, self.k2)
        return PreparedPoints(weights=w, rel=P0 - self.prone[w.pivot], flex=flex, s=s,
                              y=P0[flex, 1], n0=n0, psi0=np.arctan(fx), D0=D0)

    @cached_property
    def points(self) -> PreparedPoints:
        """:class:`PreparedPoints` of the body's vertices."""
        return self.prepare(self.body.V, self.body.vertex_parts == ARMS)

    @cached_property
    def faces(self) -> np.ndarray:
        """Faces with a volume-corrected corner."""
        moved = np.any(self.points.D0 != 0, axis=1)
        return np.flatnonzero(moved[self.body.F].any(axis=1))

    @cached_property
    def V0(self) -> float:
        """Prone volume (m³)."""
        return volume(self.body.V, self.body.F)

    # ---- time steps
    def state(self, t: float) -> SpineState:
        """The backbone at ``t`` (kept for the last few times asked)."""
        t = float(t)
        st = self._cache.get(t)
        if st is None:
            u7, u3, _ = self.knots0
            st = spine_state(u7, u3, self.spine.deviations(t), self.backbone_length, t)
            if len(self._cache) >= 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[t] = st
        return st

    def hip_end(self, t: float) -> float:
        """``u_H(t)`` (m)."""
        return self.state(t).u_hip

    def pivots(self, t: float) -> np.ndarray:
        """Pivots (6, 3) at ``t``: (M5)–(M7) with the hip at ``u_H(t)`` on the rigid torso line."""
        Pt = self.kick.pivots(t, self.prone)
        a1 = float(self.kick.absolute_angles(t)[0])
        shift = rotate_in_plane(np.array([[self.hip_end(t) - self.knots0[2], 0.0, 0.0]]),
                                a1 + self.line_angle, W)[0]
        Pt[HIP:TOE + 1] += shift  # (M7) is translation covariant: the legs follow the hip
        return Pt

    def _backbone_points(self, curve: SpineCurve, s, u, origin, angle) -> np.ndarray:
        D = np.asarray(u) - np.asarray(s)
        Q0 = np.zeros((len(s), 3))
        Q0[:, 0] = s
        Q, _ = bend_points(Q0, D, curve.value(u), curve.slope(u), w=W)
        return rotate_in_plane(Q, angle, W) + origin

    def backbone(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Backbone points ``B_t(s)`` (k, 3) at :attr:`samples` ``s`` (k,), S to H.

        From the spine's :attr:`SpineState.table`, the map of the torso vertices.
        """
        s = self.samples
        Pt = self.pivots(t)
        a1 = float(self.kick.absolute_angles(t)[0])
        u, d = self.state(t).table.evaluate(s)[:2]
        P = rotate_in_plane(np.column_stack([u, np.zeros_like(u), d]), a1 + self.line_angle,
                            W) + Pt[SHOULDER]
        P[0], P[-1] = Pt[SHOULDER], Pt[HIP]
        return s, P

    @cached_property
    def plan(self):
        """Compiled one-pass chain layout of the vertices (:class:`undulate.kernels.ChainPlan`)."""
        from undulate.kernels import ChainPlan

        return ChainPlan.build(self.points.weights)

    def _place(self, pp: PreparedPoints, t: float, *, compiled: bool = True
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions (M9 with the flexible torso), local rotation angles and pivots at ``t``.

        ``compiled``: the chain plan and the backbone's tables (the compiled pass's
        maths); otherwise the numpy chain and (M3) by quadrature, the reference.
        """
        st = self.state(t)
        Pt = self.pivots(t)
        theta = self.kick.joint_angles(t)
        a1 = float(self.kick.absolute_angles(t)[0])
        if compiled and pp is self.points:
            V, angle = self.plan.positions(pp.rel, Pt, theta)
        else:
            V, angle = chain_positions(pp.rel, pp.weights, Pt, theta)
        f = pp.flex
        if f.size == 0:
            return V, angle, Pt
        if compiled:  # the backbone tables, as the compiled pass
            u, d, c, sn, psi = st.table.evaluate(pp.s)
            Q = np.column_stack([u - pp.n0 * sn, pp.y, d + pp.n0 * c])
        else:  # reference: (M3) by quadrature, (P6) by bend_points
            D = st.correction(pp.s)
            u = pp.s + D
            Q, psi = bend_points(np.column_stack([pp.s, pp.y, pp.n0]), D, st.curve.value(u),
                                 st.curve.slope(u), w=W)
        T = rotate_in_plane(Q, a1 + self.line_angle, W) + Pt[SHOULDER]
        rel = pp.rel[f]
        V[f] = T + (rotate_in_plane(rel, angle[f], W) - rotate_in_plane(rel, a1, W))
        angle[f] += psi - pp.psi0
        return V, angle, Pt

    def N(self, t: float, coeffs: np.ndarray | None = None) -> float:
        """``N(t)`` of the volume correction (M10) in the deformation's mode."""
        if self.mode == "exact":
            return smallest_root(coeffs if coeffs is not None else self.coefficients(t), self.V0)
        A, phi, N0 = self.wave
        if self.mode == "static":
            return float(N0)
        return float(A * np.sin(2 * np.pi * t + phi) + N0)

    def skeleton(self, t: float) -> np.ndarray:
        """Skeleton line at ``t`` (k, 3), point for point that of :attr:`prone_skeleton`."""
        Pt = self.pivots(t)
        return np.vstack([Pt[FINGERTIPS][None], self.backbone(t)[1], Pt[[KNEE, ANKLE, TOE]]])

    @cached_property
    def compiled_plan(self):
        """Per-vertex data of the compiled pass (:class:`undulate.kernels.HybridPlan`)."""
        from undulate.kernels import HybridPlan

        return HybridPlan.build(self)

    def coefficients(self, t: float) -> np.ndarray:
        """``(c0, c1, c2, c3)`` of the frame's volume ``V(N)`` (M10), by the compiled pass."""
        return self.compiled_plan.frame(self, t)[3]

    def pose(self, t: float) -> Pose:
        """Return the body at cycle time ``t`` (METHODS §4 with (M9), (M10)).

        Notes
        -----
        One compiled pass over the vertices places them through the backbone's
        tables and turns their correction vectors, two over the faces sum the cubic
        ``V(N)``, and ``N R(a) D_0`` is added to the corrected vertices in place
        (:class:`undulate.kernels.HybridPlan`); :meth:`pose_reference` is the numpy
        path with (M3) by quadrature.
        """
        plan = self.compiled_plan
        V, angle, Dt, c = plan.frame(self, t)
        plan.correct(V, Dt, self.N(t, c))
        return Pose(t=float(t), V=V, skeleton=self.skeleton(t), bend_angle=angle)

    def pose_reference(self, t: float) -> Pose:
        """:meth:`pose` by the numpy chain and the full correction field (no compiled pass)."""
        V, angle, _ = self._place(self.points, t, compiled=False)
        Dt = rotate_in_plane(self.points.D0, angle, W)
        c = volume_cubic(V, Dt, self.body.F, self.faces) if self.mode == "exact" else None
        N = self.N(t, c)
        return Pose(t=float(t), V=V + N * Dt, skeleton=self.skeleton(t), bend_angle=angle)

    def map_points(self, P0: np.ndarray, t: float) -> np.ndarray:
        """Move prone points ``P0`` (p, 3) with the body's ``N(t)``; arms by the nearest label."""
        P0 = np.asarray(P0, dtype=np.float64).reshape(-1, 3)
        pp = self.prepare(P0, _nearest_labels(self.body, P0) == ARMS)
        V, angle, _ = self._place(pp, t)
        return V + self.N(t) * rotate_in_plane(pp.D0, angle, W)

    def report(self, frames: int = 40) -> dict:
        """Spine, blend and volume set-up and the backbone's behaviour over a cycle.

        Returns
        -------
        dict of str to float
            Excursions of the pivots (hybrid hip), ``u_H`` prone/min/max (m), the
            largest relative error of the backbone arc length ``l_1 + l_2 + l_3``,
            the largest ``κ n_0`` of a torso vertex on the concave side (folds at 1),
            the blend radii/half-widths and the volume-correction factors.
        """
        t = np.arange(frames) / frames
        uH, err, kn = [], [], []
        for tk in t:
            st = self.state(float(tk))
            uH.append(st.u_hip)
            err.append(abs(st.length - self.backbone_length) / self.backbone_length)
            u = st.table.evaluate(self.points.s)[0]
            kn.append(float(np.max(st.curve.curvature(u) * self.points.n0, initial=0.0)))
        z = np.array([self.pivots(float(tk))[:, W] for tk in t])
        names = ("shoulder", "hip", "knee", "ankle", "toe")
        out = {f"excursion_{n}_m": float(np.ptp(z[:, i]))
               for n, i in zip(names, (SHOULDER, HIP, KNEE, ANKLE, TOE), strict=True)}
        out.update(
            backbone_length_m=self.backbone_length,
            u_hip_prone_m=self.knots0[2], u_hip_min_m=float(min(uH)), u_hip_max_m=float(max(uH)),
            backbone_length_error_max=float(max(err)), spine_kappa_n0_max=float(max(kn)),
            T7_offset_m=float(self.spine.offset[0]), L3_offset_m=float(self.spine.offset[1]),
            T7_amplitude_m=float(self.spine.amplitude[0]),
            L3_amplitude_m=float(self.spine.amplitude[1]),
            T7_phase_deg=float(np.degrees(self.spine.phase[0])),
            L3_phase_deg=float(np.degrees(self.spine.phase[1])),
        )
        for name, r, h, k2 in zip(JOINTS, self.radii, self.half_widths, self.k2, strict=True):
            out[f"radius_{name}_m"] = float(r)
            out[f"blend_half_width_{name}_m"] = float(h)
            out[f"k2_{name}"] = float(k2)
        out["label_plane_conflicts"] = float(len(label_plane_conflicts(self.body,
                                                                       self.half_widths)))
        if self.wave is not None:
            A, phi, N0 = self.wave
            out.update(N_amplitude=float(A), N_phase_deg=float(np.degrees(phi)),
                       N_offset=float(N0))
        return out


def hybrid_deformation(body: Body, kick: DolphinKick | None = None, *, spine=None,
                       k=DEFAULT_K, k2=None, mode: str = "exact", N=None,
                       calibration_frames: int = CALIBRATION_FRAMES) -> HybridDeformation:
    """Prepare the hybrid motion (METHODS §4) on a human body: method ``"hybrid"``.

    Parameters
    ----------
    body : Body
        A human body with landmarks ``T7`` and ``L3`` (:func:`undulate.body.swimmer.swimmer_body`).
    kick : DolphinKick, optional
        Limb kinematics (default METHODS §6.3).
    spine : mapping, optional
        The ``[kick]`` table: ``T7`` and ``L3`` sub-tables with ``offset`` (m, default the
        body's own prone deviation), ``amplitude`` (m) and ``phase`` (deg).
    k : float, sequence of 4 or mapping joint → float
        Blend factors of (M9) at shoulder, hip, knee, ankle.
    k2 : float, sequence of 4 or mapping joint → float, optional
        Volume-correction factors (default those of :mod:`undulate.deform.volume`).
    mode : {"exact", "static", "wave"}
        Volume-correction mode (M10).
    N : float or tuple of 3 floats, optional
        ``static``: the constant; ``wave``: ``(A_N, φ_N in degrees, N_0)``; default calibrated.
    calibration_frames : int
        Frames of the calibration cycle (modes static/wave).

    Returns
    -------
    HybridDeformation

    Notes
    -----
    (M11) moves T7 and L3, (M12) shapes the backbone and fixes ``u_H(t)`` by length
    consistency, (M3) maps the torso, (M7) hangs the limbs, (M9) and (M10) blend and
    correct the joints.  With the spine straight (offsets and amplitudes 0) the
    method is the volume-corrected chain motion.
    """
    _require_human(body)
    if mode not in MODES:
        raise ConfigError(f"method.volume_mode = {mode!r}: choose one of {', '.join(MODES)}")
    missing = [n for n in VERTEBRAE if n not in body.landmarks]
    if missing:
        raise LandmarkError(f"body {body.name!r}: the hybrid method needs the landmark(s) "
                            f"{', '.join(missing)} in body.landmarks")
    kick = kick or DolphinKick()
    k2v = k2_vector(k2)
    prone = prone_pivots(body)
    radii = joint_radii(body)
    h = blend_half_widths(prone, radii, k)
    lm = body.landmarks
    angle = float(np.arctan2(*(prone[HIP] - prone[SHOULDER])[[W, 0]]))
    (u7, u3, uH), (dev7, dev3, _) = torso_frame(np.array([lm["T7"], lm["L3"], prone[HIP]]),
                                                prone[SHOULDER], angle)
    if not 0.0 < u7 < u3 < uH:
        raise LandmarkError(
            f"body {body.name!r}: T7 (u = {u7:.4g} m) and L3 (u = {u3:.4g} m) must lie in this "
            f"order between shoulder (0) and hip ({uH:.4g} m) along the torso; check the landmarks"
        )
    dev = np.array([dev7, dev3])
    dfm = HybridDeformation(body=body, kick=kick, spine=spine_motion(spine, dev),
                            half_widths=h, radii=radii, k2=k2v, mode=mode)
    wave = volume_wave(mode, N, dfm.coefficients, dfm.V0, calibration_frames)
    if wave is not None:
        dfm = HybridDeformation(body=body, kick=kick, spine=dfm.spine, half_widths=h,
                                radii=radii, k2=k2v, mode=mode, wave=wave)
    return dfm


# --------------------------------------------------------------------------- Fig 14C


def backbone_curves(deformation_hybrid: HybridDeformation, deformation_rigid,
                    times=(0.0, 0.25, 0.5, 0.75)) -> dict:
    """Backbones S → H of a rigid chain and of the hybrid at the given times (paper Fig 14C).

    Parameters
    ----------
    deformation_hybrid : HybridDeformation
        The hybrid method.
    deformation_rigid : Deformation
        A chain method (rigid, skin-stretched or volume-corrected) on the same body; its
        torso is the straight bone from the shoulder to the hip pivot.
    times : sequence of float
        Cycle times.

    Returns
    -------
    dict
        ``{"rigid": {t: P}, "hybrid": {t: P}}`` with ``P`` (k, 3) body-frame points from
        S to H (the rigid bone sampled at the same arc lengths), the format of
        :func:`undulate.outputs.plots.plot_backbones`.
    """
    out = {"rigid": {}, "hybrid": {}}
    for t in times:
        t = float(t)
        s, P = deformation_hybrid.backbone(t)
        out["hybrid"][t] = P
        sk = getattr(deformation_rigid, "skeleton", None)
        piv = sk(t) if callable(sk) else deformation_rigid.pose(t).skeleton
        S, H = piv[SHOULDER], piv[HIP]
        out["rigid"][t] = S + (s / s[-1])[:, None] * (H - S)
    return out


def write_backbone_table(path, curves: Mapping) -> Path:
    """Write backbone curves as CSV with columns ``model, t, s, x, z`` (s: arc length from S, m).

    Parameters
    ----------
    path : str or os.PathLike
        CSV file to write.
    curves : mapping
        Model → time → points (k, 3), as from :func:`backbone_curves`.

    Returns
    -------
    Path
        ``path``.
    """
    lines = ["model,t,s,x,z"]
    for model, by_t in curves.items():
        for t, P in by_t.items():
            P = np.asarray(P, dtype=np.float64)
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
            rows = np.column_stack([s, P[:, 0], P[:, W]])
            lines += [f"{model},{float(t):.6g},{a:.9g},{b:.9g},{c:.9g}" for a, b, c in rows]
    return atomic_write_bytes(path, ("\n".join(lines) + "\n").encode())

