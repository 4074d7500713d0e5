"""A fish method's map of one frame tabulated along the prone backbone (METHODS §2).

(M3) is solved once per frame on the backbone (or, for (M2) and the lateral shift,
the wave is evaluated once on the table nodes); every vertex is then mapped by one
cubic Hermite look-up in its prone coordinate ``X0`` (the compiled passes of
:mod:`undulate.deform.fish.table_nb`), so the cost per vertex is independent of the
vertex order.  :func:`fish_table` prepares the arrays; :func:`map_points` and
:func:`map_line` run the passes.  The numpy reference they reproduce (to 1e-13 m) is
:meth:`undulate.deform.fish.fish.FishDeformation.pose_reference`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from undulate.deform.backbone import excess_density, legendre_rule
from undulate.deform.fish import table_nb
from undulate.errors import ConfigError
from undulate.vocabulary import FISH_METHODS

#: Cells of the per-frame table in ``X0``.  Cubic Hermite error ``h⁴ max|q''''| / 384``:
#: for the trout (wave number 15 1/m, 0.4 m) 2048 cells give ~1e-14 m, far below the
#: 1e-12 tolerance of (M3).
TABLE_CELLS = 2048
#: Panels of the arc-length quadrature per table (Gauss–Legendre, :data:`TABLE_GL_NODES`
#: points).
ARC_PANELS = 2048
#: Gauss–Legendre points per panel of the table's quadrature (the adaptive backbone map's
#: are :data:`undulate.deform.backbone.GL_NODES`).  The inversion of ``S`` is
#: a cubic Hermite on the panel edges, error ``h⁴ max|E⁗| / 384``; the rule's error per
#: panel with ``k`` points falls as ``h^(2k+1)``, so with ``k = 4`` it is below the
#: Hermite error by about ``(2 h κ)⁵`` (``κ`` the wave number) wherever that error is
#: small.  On the trout the table's coefficients change by at most 3.8e-15 from 10
#: points to 4 (or 3), and a frame takes about 5 % less CPU.
TABLE_GL_NODES = 4
_NEWTON = 8


def _hermite_coefficients(q0, q1, m0, m1, h):
    """Coefficients ``c0..c3`` in ``u ∈ [0, 1]`` of the cubic with values ``q`` and slopes ``m``."""
    return np.stack([q0, h * m0, 3.0 * (q1 - q0) - h * (2.0 * m0 + m1),
                     2.0 * (q0 - q1) + h * (m0 + m1)], axis=-1)


@dataclass(frozen=True)
class FishTable:
    """A fish method's map of one frame tabulated in the prone coordinate ``X0``.

    Attributes
    ----------
    lo : float
        ``X0`` of the first node (m).
    inv_h : float
        Inverse cell size (1/m).
    coef : ndarray, shape (K, 5, 4)
        Per cell, cubic coefficients in ``u`` of ``dX = X_t − X0``, ``f(X_t)``,
        ``a = f_X/g``, ``b = (g − 1)/g`` and ``θ = atan f_X``.
    """

    lo: float
    inv_h: float
    coef: np.ndarray

    def correction(self, X0: np.ndarray) -> np.ndarray:
        """``dX = X_t − X0`` (m) at prone coordinates ``X0`` (m from the fix point)."""
        X0 = np.asarray(X0, dtype=np.float64)
        v = (X0 - self.lo) * self.inv_h
        i = np.clip(np.floor(v).astype(np.int64), 0, len(self.coef) - 1)
        u = v - i
        c = self.coef[i, 0]
        return ((c[..., 3] * u + c[..., 2]) * u + c[..., 1]) * u + c[..., 0]


def fish_table(method: str, wave, t: float, body_lo: float, body_hi: float, *,
               cells: int = TABLE_CELLS, panels: int = ARC_PANELS, X_lo: float | None = None,
               X_hi: float | None = None) -> FishTable:
    """Tabulate a fish method's vertex map at time ``t`` in the prone coordinate ``X0``.

    Parameters
    ----------
    method : {"length-corrected", "simple", "shift"}
        The fish method.
    wave : Wave
        Backbone motion ``f(X, t)`` (:class:`undulate.motion.wave.Wave`).
    t : float
        Cycle time.
    body_lo, body_hi : float
        The body's range of prone ``X`` (m from the fix point).
    cells, panels : int
        Table cells in ``X0`` and quadrature panels in ``X`` over the body's range.
    X_lo, X_hi : float, optional
        Extend the range (m from the fix point) beyond the body's ``[X_lo, X_hi]``;
        cells and panels grow in proportion, so the cell size stays that of the body.

    Returns
    -------
    FishTable

    Notes
    -----
    (M3): ``S(X) = X + E(X)``, ``E = ∫_0^X (g − 1)`` by composite Gauss–Legendre on
    panels with ``X = 0`` as an edge; ``S`` is inverted at the table nodes by Newton
    on its cubic Hermite (slope ``g``).  The slopes of the tabulated quantities in
    ``X0`` follow from ``dX_t/dX0 = 1/g``: ``dX' = −(g − 1)/g``, ``f' = f_X/g``,
    ``a' = f_XX/g⁴``, ``b' = f_X f_XX/g⁴``, ``θ' = f_XX/g³``.

    ``"simple"`` (M2) is the same map with ``X_t = X0`` (``dX = 0``; slopes ``f' = f_X``,
    ``a' = f_XX/g³``, ``b' = f_X f_XX/g³``, ``θ' = f_XX/g²``) and no solve; ``"shift"``
    keeps ``x`` and adds ``f`` to ``w`` (``a = b = 0``).  A straight backbone tabulates
    as exact zeros, so zero motion is still the identity exactly.
    """
    if method not in FISH_METHODS:
        raise ConfigError(f"fish_table: unknown fish method {method!r}")
    t = float(t)
    fx, fxx = wave.derivative(1), wave.derivative(2)
    lo, hi = float(body_lo), float(body_hi)
    if method != "length-corrected":
        lo = lo if X_lo is None else min(float(X_lo), lo)
        hi = hi if X_hi is None else max(float(X_hi), hi)
        grow = max((hi - lo) / (float(body_hi) - float(body_lo)), 1.0)
        return _explicit_fish_table(method, wave.f, fx, fxx, t, lo, hi,
                                    int(math.ceil(cells * grow)))
    body_span = hi - lo
    lo = lo if X_lo is None else min(float(X_lo), lo)
    hi = hi if X_hi is None else max(float(X_hi), hi)
    span = hi - lo
    if span > body_span:
        grow = span / body_span
        cells, panels = int(math.ceil(cells * grow)), int(math.ceil(panels * grow))
    # Arc length table on panels with 0 as an edge.
    h = span / panels
    n_neg = max(int(math.ceil(-lo / h - 1e-9)), 1)
    n_pos = max(int(math.ceil(hi / h - 1e-9)), 1)
    X = h * np.arange(-n_neg, n_pos + 1, dtype=np.float64)
    x, wts = legendre_rule(TABLE_GL_NODES)
    mid = 0.5 * (X[:-1] + X[1:])
    _, q = excess_density(fx(mid[:, None] + 0.5 * h * x, t))
    panel = 0.5 * h * (q @ wts)
    E = np.zeros_like(X)
    E[n_neg + 1:] = np.cumsum(panel[n_neg:])
    E[:n_neg] = -np.cumsum(panel[:n_neg][::-1])[::-1]
    g, gm1 = excess_density(fx(X, t))
    # Invert S(X) = s at the table nodes (S is increasing; |X_t| <= |s| keeps X_t in range).
    s = np.linspace(lo, hi, cells + 1)
    S = X + E
    i = np.clip(np.searchsorted(S, s) - 1, 0, len(X) - 2)
    cE = _hermite_coefficients(E[i], E[i + 1], gm1[i], gm1[i + 1], h)
    u = np.clip((s - S[i]) / (S[i + 1] - S[i]), 0.0, 1.0)
    for _ in range(_NEWTON):
        Eu = ((cE[:, 3] * u + cE[:, 2]) * u + cE[:, 1]) * u + cE[:, 0]
        dE = ((3.0 * cE[:, 3] * u + 2.0 * cE[:, 2]) * u + cE[:, 1]) / h
        r = X[i] + h * u + Eu - s
        u = u - r / (h * (1.0 + dE))
    Xt = X[i] + h * u
    dX = Xt - s
    dX[np.abs(s) == 0.0] = 0.0
    f = wave.f(Xt, t)
    f1, f2 = fx(Xt, t), fxx(Xt, t)
    gt, gtm1 = excess_density(f1)
    vals = np.stack([dX, f, f1 / gt, gtm1 / gt, np.arctan(f1)], axis=1)
    slopes = np.stack([-gtm1 / gt, f1 / gt, f2 / gt**4, f1 * f2 / gt**4, f2 / gt**3], axis=1)
    hs = span / cells
    coef = _hermite_coefficients(vals[:-1], vals[1:], slopes[:-1], slopes[1:], hs)
    return FishTable(lo=lo, inv_h=1.0 / hs, coef=np.ascontiguousarray(coef))


def _explicit_fish_table(name: str, f0, fx, fxx, t: float, lo: float, hi: float, cells: int
                         ) -> FishTable:
    # (M2) and the lateral shift: the wave f0 and its slopes at X0 itself, no solve
    s = np.linspace(lo, hi, cells + 1)
    f, f1, f2 = f0(s, t), fx(s, t), fxx(s, t)
    f, f1, f2 = (np.broadcast_to(np.asarray(v, dtype=np.float64), s.shape) for v in (f, f1, f2))
    zero = np.zeros_like(s)
    if name == "shift":
        vals = np.stack([zero, f, zero, zero, np.arctan(f1)], axis=1)
        slopes = np.stack([zero, f1, zero, zero, f2 / (1.0 + f1 * f1)], axis=1)
    else:
        g, gm1 = excess_density(f1)
        vals = np.stack([zero, f, f1 / g, gm1 / g, np.arctan(f1)], axis=1)
        slopes = np.stack([zero, f1, f2 / g**3, f1 * f2 / g**3, f2 / g**2], axis=1)
    hs = (hi - lo) / cells
    coef = _hermite_coefficients(vals[:-1], vals[1:], slopes[:-1], slopes[1:], hs)
    return FishTable(lo=lo, inv_h=1.0 / hs, coef=np.ascontiguousarray(coef))



def map_line(P0: np.ndarray, x_f: float, bend_axis: int, table: FishTable) -> np.ndarray:
    """Map prone backbone points (``w0 = 0``) through a :class:`FishTable`: ``B(X_t)``.

    Parameters
    ----------
    P0 : ndarray, shape (p, 3)
        Points on the prone backbone, body frame (m).
    x_f : float
        Fix point ``x`` (m).
    bend_axis : int
        Column of the bending coordinate ``w``.
    table : FishTable
        The frame's table.

    Returns
    -------
    ndarray, shape (p, 3)
        Equal to ``map_points(...)[0]`` for such points (the ``w0`` terms vanish), at
        two of the five table look-ups per point.
    """
    P0 = np.ascontiguousarray(P0, dtype=np.float64)
    if np.any(P0[:, bend_axis] != 0.0):
        raise ConfigError("map_line: points off the prone backbone (w0 != 0); use map_points")
    out = np.empty_like(P0)
    table_nb.fish_line(P0, float(x_f), int(bend_axis), table.lo, table.inv_h, table.coef, out)
    return out


def map_points(P0: np.ndarray, x_f: float, bend_axis: int, table: FishTable
               ) -> tuple[np.ndarray, np.ndarray]:
    """Map prone points through a :class:`FishTable`: ``B(X_t) + w0 N(X_t)`` (P6).

    Parameters
    ----------
    P0 : ndarray, shape (p, 3)
        Prone points, body frame (m).
    x_f : float
        Fix point ``x`` (m).
    bend_axis : int
        Column of the bending coordinate ``w``.
    table : FishTable
        The frame's table.

    Returns
    -------
    P : ndarray, shape (p, 3)
        Moved points.
    angle : ndarray, shape (p,)
        Bend angle ``atan f_X(X_t)``.
    """
    P0 = np.ascontiguousarray(P0, dtype=np.float64)
    out = np.empty_like(P0)
    angle = np.empty(len(P0))
    table_nb.fish_points(P0, float(x_f), int(bend_axis), table.lo, table.inv_h, table.coef,
                         out, angle)
    return out, angle
