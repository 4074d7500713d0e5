"""Compiled per-frame kernels: the same results as the reference modules, in one pass over memory.

Each kernel here reproduces a function of another module to 1e-12 (tests compare
them) with the work arranged for speed:

- :func:`fish_pose` — the fish methods of :class:`undulate.deform.fish.FishDeformation`
  ((M3)/(P6), (M2), the lateral shift).  (M3) is solved once per frame on the
  backbone, and every vertex is mapped through a uniform table in the prone
  coordinate ``X0`` (cubic Hermite with exact slopes), so the cost per vertex is
  one table look-up, independent of the vertex order.
- :class:`ChainKernel` — the rigid and skin-stretched chain motions (M8), (M9) of
  :mod:`undulate.deform.chain` / :mod:`undulate.deform.skin`.  Vertices are
  ordered once by body part (:func:`part_order`,
  :func:`undulate.body.layout.renumbered`), so each rigid part is a contiguous
  slice moved by one rotation; only blend-zone vertices need their own angle.
- :class:`MeasureKernel` — :func:`undulate.cycle.measure_pose` without the
  self-intersection test: volume, area, folds and stretch in one parallel pass
  over the faces and one over the edges.
- :func:`stl_records` — the binary STL records of :mod:`undulate.mesh.stl`.
- :func:`volume_cubic_terms` — the cubic ``V(N)`` of the volume correction (M10).
- :class:`SpineTable`, :class:`HybridPlan` — the hybrid's spine (M12), (M3) as
  arc-length tables and its one pass over the vertices (METHODS §4).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb
import numpy as np

from undulate.body.body import Body
from undulate.cycle import CREASE_ANGLE, FrameMetrics, ProneReference
from undulate.deform.backbone import GL_NODES, excess_density, legendre_rule
from undulate.deform.chain import SHOULDER
from undulate.deform.pose import Pose
from undulate.errors import ConfigError

#: Cells of the per-frame table in ``X0``.  Cubic Hermite error ``h⁴ max|q''''| / 384``:
#: for the trout (wave number 15 1/m, 0.4 m) 2048 cells give ~1e-14 m, far below the
#: 1e-12 tolerance of (M3).
TABLE_CELLS = 2048
#: Panels of the arc-length quadrature per table (Gauss–Legendre, :data:`GL_NODES` points).
ARC_PANELS = 2048
_NEWTON = 8
#: Fused multiply-add in the Horner steps of the table look-ups: 1 ulp per step, ~30 % faster.
_CONTRACT = {"contract"}


# ------------------------------------------------------------------ fish (M3)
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
        Per cell, cubic coefficients in ``u`` of ``D = X_t − X0``, ``f(X_t)``,
        ``a = f_X/g``, ``b = (g − 1)/g`` and ``θ = atan f_X``.
    """

    lo: float
    inv_h: float
    coef: np.ndarray

    def correction(self, X0: np.ndarray) -> np.ndarray:
        """``D = X_t − X0`` (m) at prone coordinates ``X0`` (m from the fix point)."""
        X0 = np.asarray(X0, dtype=np.float64)
        v = (X0 - self.lo) * self.inv_h
        i = np.clip(np.floor(v).astype(np.int64), 0, len(self.coef) - 1)
        u = v - i
        c = self.coef[i, 0]
        return ((c[..., 3] * u + c[..., 2]) * u + c[..., 1]) * u + c[..., 0]


def fish_table(deformation, t: float, *, cells: int = TABLE_CELLS,
               panels: int = ARC_PANELS, X_lo: float | None = None,
               X_hi: float | None = None) -> FishTable:
    """Tabulate a fish method's vertex map at time ``t`` in the prone coordinate ``X0``.

    Parameters
    ----------
    deformation : FishDeformation
        A fish method: ``"length-corrected"``, ``"simple"`` or ``"shift"``.
    t : float
        Cycle time.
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
    ``X0`` follow from ``dX_t/dX0 = 1/g``: ``D' = −(g − 1)/g``, ``f' = f_X/g``,
    ``a' = f_XX/g⁴``, ``b' = f_X f_XX/g⁴``, ``θ' = f_XX/g³``.

    ``"simple"`` (M2) is the same map with ``X_t = X0`` (``D = 0``; slopes ``f' = f_X``,
    ``a' = f_XX/g³``, ``b' = f_X f_XX/g³``, ``θ' = f_XX/g²``) and no solve; ``"shift"``
    keeps ``x`` and adds ``f`` to ``w`` (``a = b = 0``).  A straight backbone tabulates
    as exact zeros, so zero motion is still the identity exactly.
    """
    if deformation.name not in ("length-corrected", "simple", "shift"):
        raise ConfigError(f"fish_table: unknown fish method {deformation.name!r}")
    wave, t = deformation.wave, float(t)
    fx, fxx = wave.derivative(1), wave.derivative(2)
    lo, hi = deformation.X_lo, deformation.X_hi
    if deformation.name != "length-corrected":
        lo = lo if X_lo is None else min(float(X_lo), lo)
        hi = hi if X_hi is None else max(float(X_hi), hi)
        grow = max((hi - lo) / (deformation.X_hi - deformation.X_lo), 1.0)
        return _explicit_fish_table(deformation.name, wave.f, fx, fxx, t, lo, hi,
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
    x, wts = legendre_rule(GL_NODES)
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
    D = Xt - s
    D[np.abs(s) == 0.0] = 0.0
    f = wave.f(Xt, t)
    f1, f2 = fx(Xt, t), fxx(Xt, t)
    gt, gtm1 = excess_density(f1)
    vals = np.stack([D, f, f1 / gt, gtm1 / gt, np.arctan(f1)], axis=1)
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


@nb.njit(cache=True, nogil=True, inline="always")
def _fish_cell(x0, x_f, lo, inv_h, last):  # pragma: no cover - compiled
    # table cell of prone x0 and the local coordinate u in [0, 1] (clamped at the ends)
    v = (x0 - x_f - lo) * inv_h
    i = int(math.floor(v))
    i = 0 if i < 0 else (last if i > last else i)
    return i, v - i


@nb.njit(cache=True, nogil=True, fastmath=_CONTRACT)
def _fish_apply(P0, x_f, w, lo, inv_h, coef, out, angle):  # pragma: no cover - compiled
    n = P0.shape[0]
    last = coef.shape[0] - 1
    o = 3 - w
    for k in range(n):
        x0 = P0[k, 0]
        i, u = _fish_cell(x0, x_f, lo, inv_h, last)
        c = coef[i]
        D = ((c[0, 3] * u + c[0, 2]) * u + c[0, 1]) * u + c[0, 0]
        f = ((c[1, 3] * u + c[1, 2]) * u + c[1, 1]) * u + c[1, 0]
        a = ((c[2, 3] * u + c[2, 2]) * u + c[2, 1]) * u + c[2, 0]
        b = ((c[3, 3] * u + c[3, 2]) * u + c[3, 1]) * u + c[3, 0]
        th = ((c[4, 3] * u + c[4, 2]) * u + c[4, 1]) * u + c[4, 0]
        w0 = P0[k, w]
        out[k, 0] = x0 + D - w0 * a
        out[k, w] = w0 + f - w0 * b
        out[k, o] = P0[k, o]
        angle[k] = th


@nb.njit(cache=True, nogil=True, fastmath=_CONTRACT)
def _fish_line(P0, x_f, w, lo, inv_h, coef, out):  # pragma: no cover - compiled
    # Points on the prone backbone (w0 = 0): only D and f are needed.
    n = P0.shape[0]
    last = coef.shape[0] - 1
    o = 3 - w
    for k in range(n):
        x0 = P0[k, 0]
        i, u = _fish_cell(x0, x_f, lo, inv_h, last)
        c = coef[i]
        D = ((c[0, 3] * u + c[0, 2]) * u + c[0, 1]) * u + c[0, 0]
        f = ((c[1, 3] * u + c[1, 2]) * u + c[1, 1]) * u + c[1, 0]
        out[k, 0] = x0 + D
        out[k, w] = f
        out[k, o] = P0[k, o]


def map_fish_line(deformation, P0: np.ndarray, table: FishTable) -> np.ndarray:
    """Map prone backbone points (``w0 = 0``, p × 3) through a :class:`FishTable`: ``B(X_t)``.

    Equal to ``map_fish_points(...)[0]`` for such points (the ``w0`` terms vanish)
    at two of the five table look-ups per point.
    """
    P0 = np.ascontiguousarray(P0, dtype=np.float64)
    w = int(deformation.w)
    if np.any(P0[:, w] != 0.0):
        raise ConfigError("map_fish_line: points off the prone backbone (w0 != 0); "
                          "use map_fish_points")
    out = np.empty_like(P0)
    _fish_line(P0, float(deformation.x_f), w, table.lo, table.inv_h, table.coef, out)
    return out


def map_fish_points(deformation, P0: np.ndarray, table: FishTable) -> tuple[np.ndarray, np.ndarray]:
    """Map prone points ``P0`` (p, 3) through a :class:`FishTable`: ``B(X_t) + w0 N(X_t)`` (P6).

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
    _fish_apply(P0, float(deformation.x_f), int(deformation.w), table.lo, table.inv_h,
                table.coef, out, angle)
    return out, angle


def fish_pose(deformation, t: float, *, cells: int = TABLE_CELLS) -> Pose:
    """A fish at time ``t``, as ``FishDeformation.pose_reference(t)`` (to 1e-12 m).

    Parameters
    ----------
    deformation : FishDeformation
        A fish method (length-corrected, simple or shift).
    t : float
        Cycle time.
    cells : int
        Table cells in ``X0``.

    Returns
    -------
    Pose
        Vertices, skeleton line and bend angles.

    Notes
    -----
    (M3)/(P6), (M2) or the shift through :func:`fish_table`; one backbone solve
    (length-corrected) or one evaluation of the wave on the table nodes per frame.
    """
    frame_table = getattr(deformation, "frame_table", None)
    table = (frame_table(t) if frame_table is not None and cells == TABLE_CELLS
             else fish_table(deformation, t, cells=cells))
    V, angle = map_fish_points(deformation, deformation.V0, table)
    sk = map_fish_line(deformation, deformation.prone_skeleton, table)
    return Pose(t=float(t), V=V, skeleton=sk, bend_angle=angle)


# ------------------------------------------------------------ chain (M8), (M9)
def axial_order(V: np.ndarray) -> np.ndarray:
    """Vertex order along the body axis ``x`` (for :func:`undulate.body.layout.renumbered`)."""
    return np.argsort(np.asarray(V)[:, 0], kind="stable").astype(np.int64)


def part_order(weights, x: np.ndarray, *, min_group: int = 64) -> np.ndarray:
    """A vertex order in which each rigid part is a contiguous slice, blend-zone vertices last.

    Parameters
    ----------
    weights : ChainWeights
        Pivot and angle coefficients per vertex.
    x : ndarray, shape (n,)
        Axial coordinate of the vertices.
    min_group : int
        A (pivot, coefficient row) shared by at least this many vertices is a rigid part.

    Returns
    -------
    ndarray of int64, shape (n,)
        New vertex ``i`` is old vertex ``order[i]`` (:func:`undulate.body.layout.renumbered`);
        within a part vertices run along ``x``, so that faces touch nearby memory.
    """
    gid, _ = _groups(weights, min_group)
    return np.lexsort((x, gid)).astype(np.int64)


def _groups(weights, min_group):
    key = np.column_stack([weights.pivot.astype(np.float64), weights.coeff])
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    rigid = cnt[inv] >= min_group
    gid = np.where(rigid, inv, len(cnt))  # blended vertices share the last id
    return gid, len(cnt)


@nb.njit(cache=True, nogil=True)
def _chain_apply(rel, starts, cs, trans, b0, b_ang, b_trans, out, angle):  # pragma: no cover
    w = 2
    for g in range(starts.shape[0] - 1):
        c, s, a = cs[g, 0], cs[g, 1], cs[g, 2]
        tx, ty, tz = trans[g, 0], trans[g, 1], trans[g, 2]
        for k in range(starts[g], starts[g + 1]):
            x, y = rel[k, 0], rel[k, w]
            out[k, 0] = c * x - s * y + tx
            out[k, 1] = rel[k, 1] + ty
            out[k, w] = s * x + c * y + tz
            angle[k] = a
    for j in range(b_ang.shape[0]):
        k = b0 + j
        a = b_ang[j]
        c, s = math.cos(a), math.sin(a)
        x, y = rel[k, 0], rel[k, w]
        out[k, 0] = c * x - s * y + b_trans[j, 0]
        out[k, 1] = rel[k, 1] + b_trans[j, 1]
        out[k, w] = s * x + c * y + b_trans[j, 2]
        angle[k] = a


@dataclass(frozen=True)
class ChainKernel:
    """A chain motion (rigid or skin-stretched) prepared for one-pass frames.

    Attributes
    ----------
    deformation : ChainDeformation
        The method, on a body ordered by :func:`part_order`.
    starts : ndarray of int64, shape (g + 1,)
        Slice bounds of the rigid parts.
    group_pivot : ndarray of int64, shape (g,)
        Pivot of each rigid part.
    group_coeff : ndarray, shape (g, 5)
        Angle coefficients of each rigid part.
    blend_start : int
        First blend-zone vertex (they run to the end).
    """

    deformation: object
    starts: np.ndarray
    group_pivot: np.ndarray
    group_coeff: np.ndarray
    blend_start: int

    @classmethod
    def build(cls, deformation, *, min_group: int = 64) -> ChainKernel:
        """Prepare the kernel; the body must be ordered by :func:`part_order`."""
        w = deformation.weights
        gid, blend_id = _groups(w, min_group)
        if np.any(np.diff(gid) < 0):
            raise ConfigError(
                "ChainKernel: the body's vertices are not ordered by part; build the method on "
                "renumbered(body, part_order(weights)) (undulate.body.layout) first"
            )
        blend_start = int(np.searchsorted(gid, blend_id))
        change = np.flatnonzero(np.diff(gid[:blend_start])) + 1
        starts = np.concatenate([[0], change, [blend_start]]).astype(np.int64)
        if blend_start == 0:
            starts = np.zeros(1, dtype=np.int64)
        return cls(deformation=deformation, starts=starts, group_pivot=w.pivot[starts[:-1]],
                   group_coeff=np.ascontiguousarray(w.coeff[starts[:-1]]), blend_start=blend_start)

    def pose(self, t: float) -> Pose:
        """Vertices, skeleton and bend angles at ``t``, as the method's ``pose(t)``."""
        d = self.deformation
        Pt = d.kick.pivots(t, d.prone)
        theta = d.kick.joint_angles(t)
        w = d.weights
        ga = self.group_coeff @ theta
        cs = np.column_stack([np.cos(ga), np.sin(ga), ga])
        b = self.blend_start
        b_ang = w.coeff[b:] @ theta
        rel = d.rel
        out = np.empty_like(rel)
        angle = np.empty(len(rel))
        _chain_apply(rel, self.starts, cs, np.ascontiguousarray(Pt[self.group_pivot]), b,
                     b_ang, np.ascontiguousarray(Pt[w.pivot[b:]]), out, angle)
        return Pose(t=float(t), V=out, skeleton=Pt, bend_angle=angle)


@nb.njit(cache=True, nogil=True)
def _chain_slots(rel, slot, cos_a, sin_a, ang, piv, Pt, out, angle):  # pragma: no cover
    # Vertices in their own order; each reads its slot (rigid part or own blend angle).
    for k in range(rel.shape[0]):
        q = slot[k]
        c, s = cos_a[q], sin_a[q]
        p = piv[q]
        x, y = rel[k, 0], rel[k, 2]
        out[k, 0] = c * x - s * y + Pt[p, 0]
        out[k, 1] = rel[k, 1] + Pt[p, 1]
        out[k, 2] = s * x + c * y + Pt[p, 2]
        angle[k] = ang[q]


@dataclass(frozen=True)
class ChainPlan:
    """A chain motion (M8)/(M9) prepared for one-pass frames in the body's own vertex order.

    Vertices that share a pivot and an angle-coefficient row (a rigid part) share
    one slot: its angle, cosine and sine are computed once per frame.  Every other
    (blend-zone) vertex has a slot of its own, numbered in vertex order so that
    the per-frame tables are read forwards.  The output keeps the input order (no
    reordering of the body, no scatter).

    Attributes
    ----------
    slot : ndarray of int64, shape (n,)
        Slot of each vertex.
    coeff : ndarray, shape (s, 5)
        Angle coefficients per slot.
    pivot : ndarray of int64, shape (s,)
        Pivot index per slot.
    """

    slot: np.ndarray
    coeff: np.ndarray
    pivot: np.ndarray

    @classmethod
    def build(cls, weights, *, min_group: int = 64) -> ChainPlan:
        """Slots of a :class:`~undulate.deform.chain.ChainWeights` (rigid parts ≥ ``min_group``)."""
        gid, n_groups = _groups(weights, min_group)
        rigid = gid < n_groups
        ids, first = np.unique(gid[rigid], return_index=True)
        rigid_idx = np.flatnonzero(rigid)[first]  # one vertex per rigid part
        blend_idx = np.flatnonzero(~rigid)
        slot = np.empty(len(gid), dtype=np.int64)
        slot[rigid] = np.searchsorted(ids, gid[rigid])
        slot[blend_idx] = len(ids) + np.arange(len(blend_idx))
        src = np.concatenate([rigid_idx, blend_idx])
        return cls(slot=slot, coeff=np.ascontiguousarray(weights.coeff[src]),
                   pivot=np.ascontiguousarray(weights.pivot[src].astype(np.int64)))

    def positions(self, rel: np.ndarray, Pt: np.ndarray,
                  theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`undulate.deform.chain.chain_positions` of the planned points (M8), (M9).

        Parameters
        ----------
        rel : ndarray, shape (n, 3)
            ``p_0 − P_j,0`` per point.
        Pt : ndarray, shape (6, 3)
            Pivots at time t.
        theta : ndarray, shape (5,)
            Joint angles at time t, radians.

        Returns
        -------
        V : ndarray, shape (n, 3)
            ``R(c · θ) (p_0 − P_j,0) + P_j,t``.
        angle : ndarray, shape (n,)
            Rotation angle per point.
        """
        ang = self.coeff @ np.asarray(theta, dtype=np.float64)
        rel = np.ascontiguousarray(rel, dtype=np.float64)
        out = np.empty_like(rel)
        angle = np.empty(len(rel))
        _chain_slots(rel, self.slot, np.cos(ang), np.sin(ang), ang, self.pivot,
                     np.ascontiguousarray(Pt, dtype=np.float64), out, angle)
        return out, angle


# ------------------------------------------------------------------ measures
_COS_CREASE = math.cos(CREASE_ANGLE)


#: Vertices per block of the compiled measures' angle pass (each block keeps the cosine
#: and sine of its last angle: rigid parts repeat angles in runs).
_ANGLE_BLOCK = 4096


@nb.njit(cache=True, nogil=True, parallel=True)
def _measure_faces(V, F, N0, ang, w, o, N, flipped):  # pragma: no cover - compiled
    n = V.shape[0]
    cb = np.empty(n)
    sb = np.empty(n)
    for blk in nb.prange((n + _ANGLE_BLOCK - 1) // _ANGLE_BLOCK):
        prev = np.nan
        c0 = 1.0
        s0 = 0.0
        for k in range(blk * _ANGLE_BLOCK, min((blk + 1) * _ANGLE_BLOCK, n)):
            a = ang[k]
            if a != prev:
                c0, s0, prev = math.cos(a), math.sin(a), a
            cb[k], sb[k] = c0, s0
    vol = 0.0
    area = 0.0
    nflip = 0
    for f in nb.prange(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        ax, ay, az = V[i, 0], V[i, 1], V[i, 2]
        ux, uy, uz = V[j, 0] - ax, V[j, 1] - ay, V[j, 2] - az
        vx, vy, vz = V[k, 0] - ax, V[k, 1] - ay, V[k, 2] - az
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        # v1 · (v2 × v3) about the centroid o equals (a − o) · n.
        vol += (ax - o[0]) * nx + (ay - o[1]) * ny + (az - o[2]) * nz
        L = math.sqrt(nx * nx + ny * ny + nz * nz)
        area += L
        if L > 0:
            nx, ny, nz = nx / L, ny / L, nz / L
        N[f, 0], N[f, 1], N[f, 2] = nx, ny, nz
        C = cb[i] + cb[j] + cb[k]
        S = sb[i] + sb[j] + sb[k]
        r = math.sqrt(C * C + S * S)
        if r > 0:
            ct, st = C / r, S / r
        else:
            ct, st = 1.0, 0.0
        ex = ct * N0[f, 0] - st * N0[f, w]
        ew = st * N0[f, 0] + ct * N0[f, w]
        eo = N0[f, 3 - w]
        d = nx * ex + (ny * ew + nz * eo if w == 1 else ny * eo + nz * ew)
        fl = d < 0.0
        flipped[f] = fl
        nflip += 1 if fl else 0
    return vol / 6.0, area / 2.0, nflip


@nb.njit(cache=True, nogil=True, parallel=True)
def _measure_edges(V, N, edges, EF, creased, l0, new):  # pragma: no cover - compiled
    smin = np.inf
    smax = -np.inf
    nnew = 0
    for e in nb.prange(edges.shape[0]):
        f, g = EF[e, 0], EF[e, 1]
        d = N[f, 0] * N[g, 0] + N[f, 1] * N[g, 1] + N[f, 2] * N[g, 2]
        c = (d < _COS_CREASE) and not creased[e]
        new[e] = c
        nnew += 1 if c else 0
        p, q = edges[e, 0], edges[e, 1]
        dx, dy, dz = V[q, 0] - V[p, 0], V[q, 1] - V[p, 1], V[q, 2] - V[p, 2]
        r = math.sqrt(dx * dx + dy * dy + dz * dz) / l0[e]
        smin = min(smin, r)
        smax = max(smax, r)
    return smin, smax, nnew


@nb.njit(cache=True, nogil=True)
def _polyline(P):  # pragma: no cover - compiled
    s = 0.0
    for k in range(P.shape[0] - 1):
        dx, dy, dz = P[k + 1, 0] - P[k, 0], P[k + 1, 1] - P[k, 1], P[k + 1, 2] - P[k, 2]
        s += math.sqrt(dx * dx + dy * dy + dz * dz)
    return s


@nb.njit(cache=True, nogil=True)
def _gather_rows(V, a, order, V_out, a_out):  # pragma: no cover - compiled
    for k in range(order.shape[0]):
        i = order[k]
        V_out[k, 0], V_out[k, 1], V_out[k, 2] = V[i, 0], V[i, 1], V[i, 2]
        a_out[k] = a[i]


@dataclass(frozen=True)
class MeasureKernel:
    """:func:`undulate.cycle.measure_pose` (without self-intersections) in two compiled passes.

    Attributes
    ----------
    ref : ProneReference
        Prone measures and topology, in the layout the passes read.
    F : ndarray of int, shape (m, 3)
        Faces in the layout order.
    w : int
        Bend axis.
    face_order : ndarray of int, shape (m,)
        Body face of each layout face.
    normals, edge_faces, edges, creased, edge_length0 : ndarray
        The reference's arrays (shared, not copied).
    vertex_order : ndarray of int, shape (n,) or None
        Body vertex of each layout vertex, or None when ``F`` and ``edges`` are on the
        body's own vertex numbers.
    """

    ref: ProneReference
    F: np.ndarray
    w: int
    face_order: np.ndarray
    normals: np.ndarray
    edge_faces: np.ndarray
    vertex_order: np.ndarray | None = None
    edges: np.ndarray | None = None
    creased: np.ndarray | None = None
    edge_length0: np.ndarray | None = None

    @classmethod
    def build(cls, ref: ProneReference, body: Body, *, axial: bool = True) -> MeasureKernel:
        """Prepare the kernel for a body and its prone reference.

        With ``axial`` the work runs on the vertices in their order along the body
        axis (:func:`axial_order`, the reference's layout): each frame's vertices are
        gathered once into that order, faces and edges refer to it, and faces are
        visited in the order of their smallest vertex, so the passes read memory nearly
        sequentially whatever the body's own vertex order (sums and counts do not
        depend on the order).  Without it faces and edges are renumbered to the body's
        vertices.  The reference's arrays are used as they are, not copied.
        """
        if len(ref.vertex_order) != len(body.V) or len(ref.face_order) != len(body.F):
            raise ConfigError(
                f"MeasureKernel: the reference has {len(ref.vertex_order)} vertices and "
                f"{len(ref.face_order)} faces, the body {len(body.V)} and {len(body.F)}; "
                "build the reference on this body (ProneReference.of)")
        F, edges, vorder = ref.faces, ref.edges, ref.vertex_order
        if not axial:
            F, edges = np.ascontiguousarray(vorder[F]), np.ascontiguousarray(vorder[edges])
            vorder = None
        elif np.array_equal(vorder, np.arange(len(vorder))):
            vorder = None  # a body laid out at load is in axial order already: no gather
        return cls(ref=ref, F=F, w=int(body.bend_axis), face_order=ref.face_order,
                   normals=ref.normals, edge_faces=ref.edge_faces, vertex_order=vorder,
                   edges=edges, creased=ref.creased, edge_length0=ref.edge_length0)

    def measure(self, pose: Pose, *, frame: int = 0) -> FrameMetrics:
        """Measures of one frame, equal to ``measure_pose(..., intersections=False)``.

        Notes
        -----
        METHODS §1.  Equivalences used: a turn above 90° is a negative dot product
        with the expected normal; a dihedral angle above 150° between unit normals is
        a dot product below ``cos 150°``.
        """
        ref = self.ref
        V = np.ascontiguousarray(pose.V, dtype=np.float64)
        ang = np.ascontiguousarray(pose.bend_angle, dtype=np.float64)
        # origin of the volume sums: a strided sample's mean conditions them as well as
        # the full mean, which costs more than the face pass on an (n, 3) array
        o = V[::max(len(V) // 4096, 1)].mean(axis=0) if len(V) else np.zeros(3)
        edges, creased, length0 = self.edges, self.creased, self.edge_length0
        if self.vertex_order is not None:
            Vr, ar = np.empty_like(V), np.empty_like(ang)
            _gather_rows(V, ang, self.vertex_order, Vr, ar)
            V, ang = Vr, ar
        m = len(self.F)
        N = np.empty((m, 3))
        flipped = np.empty(m, dtype=np.bool_)
        vol, A, nflip = _measure_faces(V, self.F, self.normals, ang, self.w, o, N, flipped)
        new = np.empty(len(edges), dtype=np.bool_)
        smin, smax, nnew = _measure_edges(V, N, edges, self.edge_faces, creased, length0, new)
        del N, V
        L = _polyline(np.ascontiguousarray(pose.skeleton, dtype=np.float64))
        if nflip or nnew:  # body face numbers
            fold_faces = np.union1d(self.face_order[flipped].astype(np.int64),
                                    self.face_order[self.edge_faces[new]].astype(np.int64))
        else:
            fold_faces = np.zeros(0, np.int64)
        return FrameMetrics(
            frame=frame, t=float(pose.t), length=L, volume=vol, area=A,
            length_error_pct=100.0 * (L - ref.L0) / ref.L0,
            volume_error_pct=100.0 * (vol - ref.V0) / ref.V0,
            area_deviation_pct=100.0 * (A - ref.A0) / ref.A0,
            folds=int(nflip + nnew), self_intersections=-1,
            stretch_min=float(smin), stretch_max=float(smax),
            fold_faces=fold_faces, intersecting_faces=np.zeros(0, np.int64),
        )


# ------------------------------------------------------------------ STL records
#: Binary STL record (50 bytes, no padding) as twelve float32 scalars and the attribute:
#: the byte layout of :data:`undulate.mesh.stl.RECORD_DTYPE`, in a form the compiled
#: pass can store into field by field.
STL_RECORD_FLAT = np.dtype({
    "names": [f"v{i}" for i in range(12)] + ["attr"],
    "formats": ["<f4"] * 12 + ["<u2"],
    "offsets": [4 * i for i in range(12)] + [48],
    "itemsize": 50,
})


@nb.njit(cache=True, nogil=True, parallel=True)
def stl_records(V, F, out):  # pragma: no cover - compiled
    """Fill binary STL records ``out`` (:data:`STL_RECORD_FLAT`) of faces ``F`` of ``V``.

    Per face: the corners rounded to float32, the unit normal (float64 cross product
    of those float32 corners over its norm, rounded to float32; zero for a zero-area
    face) and attribute 0, exactly as :func:`undulate.mesh.stl.stl_normals`.  Faces
    are independent, so the pass runs in parallel.  Returns the number of faces with
    a vertex index outside ``0..n-1`` (left unwritten).
    """
    n = V.shape[0]
    bad = 0
    for f in nb.prange(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        if i < 0 or j < 0 or k < 0 or i >= n or j >= n or k >= n:
            bad += 1
            continue
        ax, ay, az = np.float32(V[i, 0]), np.float32(V[i, 1]), np.float32(V[i, 2])
        bx, by, bz = np.float32(V[j, 0]), np.float32(V[j, 1]), np.float32(V[j, 2])
        cx, cy, cz = np.float32(V[k, 0]), np.float32(V[k, 1]), np.float32(V[k, 2])
        ux, uy, uz = np.float64(bx) - ax, np.float64(by) - ay, np.float64(bz) - az
        vx, vy, vz = np.float64(cx) - ax, np.float64(cy) - ay, np.float64(cz) - az
        nx = uy * vz - uz * vy
        ny = uz * vx - ux * vz
        nz = ux * vy - uy * vx
        L = math.sqrt(nx * nx + ny * ny + nz * nz)
        r = out[f]
        if L > 0:
            r.v0, r.v1, r.v2 = nx / L, ny / L, nz / L
        else:
            r.v0, r.v1, r.v2 = 0.0, 0.0, 0.0
        r.v3, r.v4, r.v5 = ax, ay, az
        r.v6, r.v7, r.v8 = bx, by, bz
        r.v9, r.v10, r.v11 = cx, cy, cz
        r.attr = 0
    return bad


# ------------------------------------------------------------------ volume cubic (M10)
@nb.njit(cache=True, nogil=True)
def _tri(ax, ay, az, bx, by, bz, cx, cy, cz):  # pragma: no cover - compiled
    return ax * (by * cz - bz * cy) + ay * (bz * cx - bx * cz) + az * (bx * cy - by * cx)


def cubic_faces(F: np.ndarray, slot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Faces laid out for :func:`volume_cubic_terms`: by smallest vertex, and the touched ones.

    Parameters
    ----------
    F : ndarray of int, shape (m, 3)
        Faces.
    slot : ndarray of int, shape (n,)
        Row of each vertex's correction vector, −1 where it has none.

    Returns
    -------
    F_sorted : ndarray, shape (m, 3)
        The faces in order of their smallest vertex (contiguous, int32 when it fits):
        on a body laid out along its axis the corners are then read nearly in order.
    touched : ndarray of int, shape (k,)
        Rows of ``F_sorted`` with a corrected corner.
    """
    F = np.asarray(F)
    it = np.int32 if max(len(slot), len(F)) < 2**31 - 1 else np.int64
    Fs = np.ascontiguousarray(F[np.argsort(F.min(axis=1), kind="stable")], dtype=it)
    touched = np.flatnonzero((np.asarray(slot)[Fs] >= 0).any(axis=1)).astype(it)
    return Fs, touched


def volume_cubic_terms(V, F, faces, slot, D) -> tuple[float, float, float, float]:
    """``6 (c0, c1, c2, c3)`` of ``volume(V + N D)`` as :func:`undulate.deform.volume.volume_cubic`.

    ``c0`` sums every face of ``F`` (:func:`face_volume6`); ``c1..c3`` the faces
    ``faces`` only (:func:`cubic_terms6`), with the displacement of vertex ``i``
    ``D[slot[i]]`` (zero where ``slot[i] < 0``).  Positions are taken about the mean
    of at most 4096 evenly strided vertices (any point near the body conditions the
    sums; a full mean over an (n, 3) array costs more than the face pass).
    """
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F)
    o = V[::max(len(V) // 4096, 1)].mean(axis=0) if len(V) else np.zeros(3)
    ox, oy, oz = float(o[0]), float(o[1]), float(o[2])
    c1, c2, c3 = cubic_terms6(V, F, np.ascontiguousarray(faces), np.ascontiguousarray(slot),
                              np.ascontiguousarray(D, dtype=np.float64), ox, oy, oz)
    return face_volume6(V, F, ox, oy, oz), c1, c2, c3


# ------------------------------------------------------------------ edge table
def edge_face_table(F: np.ndarray, *, compact: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """:func:`undulate.mesh.integrity.edge_faces` with one int64 key per half-edge.

    Parameters
    ----------
    F : ndarray of int, shape (m, 3)
        Faces of a closed manifold surface.
    compact : bool
        Return int32 indices when the vertex and face counts fit (half the memory).

    Returns
    -------
    edges : ndarray of int64 (int32 with ``compact``), shape (e, 2)
        Distinct edges, smaller vertex first, in lexicographic order.
    faces : ndarray of int64 (int32 with ``compact``), shape (e, 2)
        The two faces of each edge, in face order.

    Notes
    -----
    The key ``lo · n + hi`` orders edges lexicographically; a stable sort of the
    keys keeps the two half-edges of an edge in face order.  Any other use count
    than two falls back to the integrity module, which raises its error.
    """
    from undulate.mesh.integrity import edge_faces

    F = np.asarray(F)
    m = len(F)
    n = int(F.max()) + 1 if m else 0
    it = np.int32 if compact and max(n, m) < 2**31 - 1 else np.int64
    a = F.ravel()
    b = np.roll(F, -1, axis=1).ravel()  # (F[f,1], F[f,2], F[f,0])
    key = np.minimum(a, b).astype(np.int64)
    key *= n
    key += np.maximum(a, b)
    del a, b
    order = np.argsort(key, kind="stable")
    key = key[order]
    k0, k1 = key[0::2], key[1::2]
    if len(key) % 2 or not (np.array_equal(k0, k1) and np.all(k0[1:] > k1[:-1])):
        del key, order, k0, k1
        edges, faces = edge_faces(np.asarray(F, dtype=np.int64))
        return edges.astype(it, copy=False), faces.astype(it, copy=False)
    edges = np.empty((len(k0), 2), dtype=it)
    if n:
        np.floor_divide(k0, n, out=edges[:, 0], casting="unsafe")
        np.remainder(k0, n, out=edges[:, 1], casting="unsafe")
    del key, k0, k1
    faces = np.empty((len(edges), 2), dtype=it)
    np.floor_divide(order[0::2], 3, out=faces[:, 0], casting="unsafe")
    np.floor_divide(order[1::2], 3, out=faces[:, 1], casting="unsafe")
    return edges, faces


# ------------------------------------------------------------------ hybrid spine (M12, M3)
#: Gauss–Legendre points of a whole piece's arc length.  The integrand is analytic and
#: its nearest complex singularity lies far from [0, 1] for slopes of a few tenths.
SPINE_GL = 32
#: Gauss–Legendre points of one table step (steps of ~1e-3 of a piece: exact to rounding).
SPINE_STEP_GL = 4
#: Table cells per backbone piece to start from; doubled until every tabulated
#: quantity's error at the cell midpoints is below the tolerance.
SPINE_CELLS = 128
_SPINE_MAX_CELLS = 1 << 14


@nb.njit(cache=True, nogil=True)
def step_length(h, dy, x, w):  # pragma: no cover - compiled
    """Arc length of the cubic step of run ``h`` and rise ``dy`` (M12), and ``dl/dh``.

    ``l(h) = ∫_0^1 sqrt(h² + (6 dy τ(1 − τ))²) dτ`` by the Gauss–Legendre rule ``x, w``
    on ``[0, 1]``, and ``dl/dh = ∫_0^1 h / sqrt(h² + (6 dy τ(1 − τ))²) dτ``.
    """
    length = 0.0
    slope = 0.0
    for j in range(x.shape[0]):
        q = 6.0 * dy * x[j] * (1.0 - x[j])
        r = math.sqrt(h * h + q * q)
        length += w[j] * r
        slope += w[j] * h / r
    return length, slope


@nb.njit(cache=True, nogil=True)
def step_run(target, dy, x, w, rtol):  # pragma: no cover - compiled
    """Run ``h`` of the cubic step of rise ``dy`` with arc length ``target`` (Newton).

    ``l(h)`` is increasing and convex with ``l(target) ≥ target``: Newton from
    ``h = target`` decreases monotonically onto the root.  Returns ``(h, steps)``,
    ``steps = -1`` when 60 were not enough.
    """
    h = target
    for it in range(60):
        length, slope = step_length(h, dy, x, w)
        step = (length - target) / slope
        h -= step
        if abs(step) <= rtol * target:
            return h, it + 1
    return h, -1


@nb.njit(cache=True, nogil=True)
def spine_nodes(u0, h, d0, dy, length, nodes, xs, ws):  # pragma: no cover - compiled
    """The backbone piece at ``nodes + 1`` equally spaced arc lengths, with their slopes.

    On the piece from ``(u0, d0)`` of run ``h``, rise ``dy`` and arc length ``length``
    (M12), node ``k`` is the point ``X_k`` with ``S(X_k) = k length / nodes`` (M3),
    solved by Newton marching from node to node, each step's arc length by the rule
    ``xs, ws`` on ``[-1, 1]``; the last node is the piece's end.  Row ``k``:
    ``u, du/ds, δ, dδ/ds, cos ψ, d cos ψ/ds, sin ψ, d sin ψ/ds, ψ, dψ/ds`` with
    ``tan ψ = δ'``, ``du/ds = cos ψ``, ``dδ/ds = sin ψ``, ``dψ/ds = κ = δ''/(1 + δ'²)^{3/2}``.
    """
    out = np.empty((nodes + 1, 10))
    ds = length / nodes
    X = 0.0
    for k in range(nodes + 1):
        if k > 0:
            a = X
            X = a + ds * out[k - 1, 1]
            if k == nodes:
                X = h
            else:
                for _ in range(12):
                    half = 0.5 * (X - a)
                    acc = 0.0
                    for j in range(xs.shape[0]):
                        tj = (a + half * (1.0 + xs[j])) / h
                        fj = 6.0 * dy * tj * (1.0 - tj) / h
                        acc += ws[j] * math.sqrt(1.0 + fj * fj)
                    tau = X / h
                    fx = 6.0 * dy * tau * (1.0 - tau) / h
                    step = (half * acc - ds) / math.sqrt(1.0 + fx * fx)
                    X -= step
                    if abs(step) <= 1e-16 * length:
                        break
        tau = X / h
        fx = 6.0 * dy * tau * (1.0 - tau) / h
        fxx = 6.0 * dy * (1.0 - 2.0 * tau) / (h * h)
        g = math.sqrt(1.0 + fx * fx)
        c = 1.0 / g
        sn = fx / g
        kappa = fxx * c * c * c
        out[k, 0], out[k, 1] = u0 + X, c
        out[k, 2], out[k, 3] = d0 + dy * tau * tau * (3.0 - 2.0 * tau), sn
        out[k, 4], out[k, 5] = c, -sn * kappa
        out[k, 6], out[k, 7] = sn, c * kappa
        out[k, 8], out[k, 9] = math.atan(fx), kappa
    return out


@dataclass(frozen=True)
class SpineTable:
    """The torso backbone at one time as tables in the prone arc length ``s`` (M12, M3).

    Per piece a uniform grid in ``s`` with, per cell, the cubic Hermite coefficients
    (exact slopes) of ``u_t(s)``, ``δ_t(u_t(s))``, ``cos ψ``, ``sin ψ`` and ``ψ``, the
    backbone angle; beyond the shoulder and the hip the backbone is straight.  The
    torso map of a point ``(s, y, n_0)`` is then ``(u − n_0 sin ψ, y, δ + n_0 cos ψ)``
    in the torso frame (P6) without a solve, a square root or an arctangent.

    Attributes
    ----------
    starts : ndarray, shape (4,)
        Arc lengths ``0, l_1, l_1 + l_2, L`` of the knots (m).
    inv_h : ndarray, shape (3,)
        Cells per metre of arc length of each piece.
    cells : int
        Cells per piece.
    coef : ndarray, shape (3 · cells, 20)
        Row ``p · cells + i``: four coefficients in ``w ∈ [0, 1]`` of each quantity.
    u_hip : float
        ``u_H(t)`` (m).
    error : float
        Largest cell-midpoint error of the tables (m, angles times 1 m).
    """

    starts: np.ndarray
    inv_h: np.ndarray
    cells: int
    coef: np.ndarray
    u_hip: float
    error: float

    def evaluate(self, s: np.ndarray) -> np.ndarray:
        """``(u, δ, cos ψ, sin ψ, ψ)`` (5, k) at prone arc lengths ``s`` (k,), m / rad."""
        s = np.ascontiguousarray(s, dtype=np.float64)
        out = np.empty((5, s.size))
        _spine_eval(s, self.starts, self.inv_h, self.cells, self.coef, self.u_hip, out)
        return out


def spine_table(knots: np.ndarray, values: np.ndarray, lengths: np.ndarray, *,
                tol: float = 1e-12) -> SpineTable:
    """Tabulate the backbone ``δ`` through ``knots``/``values`` with piece lengths ``lengths``.

    Parameters
    ----------
    knots, values : ndarray, shape (4,)
        ``u_S = 0, u_7, u_3, u_H`` and ``0, δ_7, δ_3, 0`` (m), as
        :class:`undulate.deform.hybrid.SpineCurve`.
    lengths : ndarray, shape (3,)
        Arc lengths of the pieces (m).
    tol : float
        Relative tolerance (of the backbone length) of the tables at cell midpoints.

    Returns
    -------
    SpineTable

    Raises
    ------
    SolverError
        When :data:`_SPINE_MAX_CELLS` cells per piece do not reach ``tol``.
    """
    from undulate.errors import SolverError

    xs, ws = legendre_rule(SPINE_STEP_GL)
    starts = np.concatenate([[0.0], np.cumsum(lengths)])
    goal = tol * float(starts[-1])
    cells = SPINE_CELLS
    while True:
        coef, err = _spine_coefficients(knots, values, lengths, cells, xs, ws)
        if err <= goal:
            break
        if cells >= _SPINE_MAX_CELLS:
            raise SolverError(f"backbone tables reach {err:.3g} at cell midpoints with {cells} "
                              f"cells per piece, above {goal:.3g}; the spine bends too sharply")
        # cubic Hermite: error ~ cells⁻⁴; aim at a quarter of the goal, powers of two
        grow = max(2.0, (4.0 * err / goal) ** 0.25)
        cells = min(int(2 ** math.ceil(math.log2(cells * grow))), _SPINE_MAX_CELLS)
    return SpineTable(starts=starts, inv_h=cells / np.asarray(lengths, dtype=np.float64),
                      cells=cells, coef=coef, u_hip=float(knots[3]), error=err)


def _spine_coefficients(knots, values, lengths, cells, xs, ws) -> tuple[np.ndarray, float]:
    # per piece: nodes at the cell ends and midpoints (spine_nodes), Hermite from the
    # ends, checked at the midpoints
    coef = np.empty((3 * cells, 20))
    err = 0.0
    for p in range(3):
        data = spine_nodes(float(knots[p]), float(knots[p + 1] - knots[p]), float(values[p]),
                           float(values[p + 1] - values[p]), float(lengths[p]), 2 * cells,
                           xs, ws)
        err = max(err, _spine_cells(data, float(lengths[p]) / cells, coef, p * cells))
    return coef, err


@nb.njit(cache=True, nogil=True)
def _spine_cells(data, hs, coef, base):  # pragma: no cover - compiled
    # rows 2i, 2i + 2 of data are the ends of cell i, row 2i + 1 its midpoint
    err = 0.0
    for i in range((data.shape[0] - 1) // 2):
        for q in range(5):
            q0, m0 = data[2 * i, 2 * q], data[2 * i, 2 * q + 1]
            q1, m1 = data[2 * i + 2, 2 * q], data[2 * i + 2, 2 * q + 1]
            c1 = hs * m0
            c2 = 3.0 * (q1 - q0) - hs * (2.0 * m0 + m1)
            c3 = 2.0 * (q0 - q1) + hs * (m0 + m1)
            r = base + i
            coef[r, 4 * q], coef[r, 4 * q + 1] = q0, c1
            coef[r, 4 * q + 2], coef[r, 4 * q + 3] = c2, c3
            e = abs(q0 + 0.5 * (c1 + 0.5 * (c2 + 0.5 * c3)) - data[2 * i + 1, 2 * q])
            if e > err:
                err = e
    return err


@nb.njit(cache=True, nogil=True, inline="always")
def _spine_at(sv, starts, inv_h, cells, coef, u_hip):  # pragma: no cover - compiled
    # (u, δ, cos ψ, sin ψ, ψ) at prone arc length sv; straight beyond the ends
    L = starts[3]
    if sv <= 0.0:
        return sv, 0.0, 1.0, 0.0, 0.0
    if sv >= L:
        return u_hip + (sv - L), 0.0, 1.0, 0.0, 0.0
    p = 0 if sv < starts[1] else (1 if sv < starts[2] else 2)
    x = (sv - starts[p]) * inv_h[p]
    i = int(x)
    i = 0 if i < 0 else (cells - 1 if i > cells - 1 else i)
    w = x - i
    r = coef[p * cells + i]
    u = r[0] + w * (r[1] + w * (r[2] + w * r[3]))
    d = r[4] + w * (r[5] + w * (r[6] + w * r[7]))
    c = r[8] + w * (r[9] + w * (r[10] + w * r[11]))
    sn = r[12] + w * (r[13] + w * (r[14] + w * r[15]))
    psi = r[16] + w * (r[17] + w * (r[18] + w * r[19]))
    return u, d, c, sn, psi


@nb.njit(cache=True, nogil=True)
def _spine_eval(s, starts, inv_h, cells, coef, u_hip, out):  # pragma: no cover - compiled
    for k in range(s.shape[0]):
        u, d, c, sn, psi = _spine_at(s[k], starts, inv_h, cells, coef, u_hip)
        out[0, k], out[1, k], out[2, k], out[3, k], out[4, k] = u, d, c, sn, psi


# ------------------------------------------------------------------ hybrid (§4, M9, M10)
@nb.njit(cache=True, nogil=True, parallel=True)
def _hybrid_place(rel, slot, cos_a, sin_a, ang, piv, Pt, fslot, dslot, fdat, D0, starts, inv_h,
                  cells, coef, u_hip, consts, V, angle, Dt):  # pragma: no cover - compiled
    # Vertices in the body's order.  fslot: row of fdat (s, y, n0, psi0) of a torso-map
    # vertex, dslot: row of D0 of a volume-corrected vertex (-1: none); the backbone at
    # t by its SpineTable (starts, inv_h, cells, coef, u_hip).
    cb, sb, ca1, sa1 = consts[0], consts[1], consts[2], consts[3]
    S0, S1, S2 = consts[4], consts[5], consts[6]
    ox = oy = oz = 0.0
    for k in nb.prange(rel.shape[0]):
        q = slot[k]
        c, s = cos_a[q], sin_a[q]
        rx, ry, rz = rel[k, 0], rel[k, 1], rel[k, 2]
        a = ang[q]
        jf = fslot[k]
        if jf >= 0:
            sv, yv, n0, psi0 = fdat[jf, 0], fdat[jf, 1], fdat[jf, 2], fdat[jf, 3]
            u, d, cp, sp, psi = _spine_at(sv, starts, inv_h, cells, coef, u_hip)
            # (P6) in the torso frame, then the torso rotation about S(t), then the
            # (M9) blend term
            Qx = u - n0 * sp
            Qw = d + n0 * cp
            X = cb * Qx - sb * Qw + S0 + ((c * rx - s * rz) - (ca1 * rx - sa1 * rz))
            Y = yv + S1
            Z = sb * Qx + cb * Qw + S2 + ((s * rx + c * rz) - (sa1 * rx + ca1 * rz))
            a = a + (psi - psi0)
        else:
            p = piv[q]
            X = c * rx - s * rz + Pt[p, 0]
            Y = ry + Pt[p, 1]
            Z = s * rx + c * rz + Pt[p, 2]
        V[k, 0], V[k, 1], V[k, 2] = X, Y, Z
        angle[k] = a
        ox += X
        oy += Y
        oz += Z
        jm = dslot[k]
        if jm >= 0:
            cm, sm = math.cos(a), math.sin(a)
            dx, dz = D0[jm, 0], D0[jm, 2]
            Dt[jm, 0] = cm * dx - sm * dz
            Dt[jm, 1] = D0[jm, 1]
            Dt[jm, 2] = sm * dx + cm * dz
    n = rel.shape[0]
    return ox / n, oy / n, oz / n


@nb.njit(cache=True, nogil=True, parallel=True)
def face_volume6(V, F, ox, oy, oz):  # pragma: no cover - compiled
    """``6 ·`` the volume enclosed by faces ``F`` of ``V``, positions about ``(ox, oy, oz)``."""
    c0 = 0.0
    for f in nb.prange(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        c0 += _tri(V[i, 0] - ox, V[i, 1] - oy, V[i, 2] - oz, V[j, 0] - ox, V[j, 1] - oy,
                   V[j, 2] - oz, V[k, 0] - ox, V[k, 1] - oy, V[k, 2] - oz)
    return c0


@nb.njit(cache=True, nogil=True, parallel=True)
def cubic_terms6(V, F, faces, slot, D, ox, oy, oz):  # pragma: no cover - compiled
    """``6 (c1, c2, c3)`` of ``volume(V + N D)`` over the faces ``faces`` of ``F`` (M10).

    Vertex ``i`` moves by ``D[slot[i]]`` (not at all where ``slot[i] < 0``); positions
    about ``(ox, oy, oz)``.
    """
    c1 = c2 = c3 = 0.0
    for q in nb.prange(faces.shape[0]):
        f = faces[q]
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        ax, ay, az = V[i, 0] - ox, V[i, 1] - oy, V[i, 2] - oz
        bx, by, bz = V[j, 0] - ox, V[j, 1] - oy, V[j, 2] - oz
        cx, cy, cz = V[k, 0] - ox, V[k, 1] - oy, V[k, 2] - oz
        ex = ey = ez = fx = fy = fz = gx = gy = gz = 0.0
        r = slot[i]
        if r >= 0:
            ex, ey, ez = D[r, 0], D[r, 1], D[r, 2]
        r = slot[j]
        if r >= 0:
            fx, fy, fz = D[r, 0], D[r, 1], D[r, 2]
        r = slot[k]
        if r >= 0:
            gx, gy, gz = D[r, 0], D[r, 1], D[r, 2]
        c1 += (_tri(ex, ey, ez, bx, by, bz, cx, cy, cz) + _tri(ax, ay, az, fx, fy, fz, cx, cy, cz)
               + _tri(ax, ay, az, bx, by, bz, gx, gy, gz))
        c2 += (_tri(ax, ay, az, fx, fy, fz, gx, gy, gz) + _tri(ex, ey, ez, fx, fy, fz, cx, cy, cz)
               + _tri(ex, ey, ez, bx, by, bz, gx, gy, gz))
        c3 += _tri(ex, ey, ez, fx, fy, fz, gx, gy, gz)
    return c1, c2, c3


@nb.njit(cache=True, nogil=True)
def _add_scaled_rows(V, rows, D, N):  # pragma: no cover - compiled
    for q in range(rows.shape[0]):
        i = rows[q]
        V[i, 0] += N * D[q, 0]
        V[i, 1] += N * D[q, 1]
        V[i, 2] += N * D[q, 2]


@dataclass(frozen=True)
class HybridPlan:
    """The hybrid method's per-vertex data for one compiled pass per frame (METHODS §4).

    The pass runs over the vertices in the body's own order (on a body laid out at
    load, :mod:`undulate.body.layout`, that is along the axis) and writes the pose
    directly: no reordering and no scatter.  Faces are kept sorted by their
    smallest vertex for the volume cubic, so that it reads nearly sequential memory.

    Attributes
    ----------
    slot, rel : ndarray
        Chain slot (:class:`ChainPlan`) and ``p_0 − P_j,0`` per vertex.
    fslot : ndarray, shape (n,)
        Row in ``torso`` of each vertex carried by the torso map, −1 for the others.
    torso : ndarray, shape (f, 4)
        ``s, y, n_0, ψ_0`` of the torso-map vertices, in vertex order.
    moved : ndarray, shape (c,)
        The volume-corrected vertices (non-zero ``D_0``), ascending.
    D0 : ndarray, shape (c, 3)
        Their correction vectors.
    dslot : ndarray, shape (n,)
        Row in ``D0`` of each vertex, −1 if not corrected.
    F : ndarray, shape (m, 3)
        The body's faces sorted by smallest vertex.
    touched : ndarray of int, shape (k,)
        Rows of ``F`` with a corrected corner.
    """

    slot: np.ndarray
    rel: np.ndarray
    fslot: np.ndarray
    torso: np.ndarray
    moved: np.ndarray
    D0: np.ndarray
    dslot: np.ndarray
    F: np.ndarray
    touched: np.ndarray

    @classmethod
    def build(cls, deformation) -> HybridPlan:
        """Lay out a :class:`~undulate.deform.hybrid.HybridDeformation`'s vertices."""
        pts = deformation.points
        F0 = np.asarray(deformation.body.F)
        n = len(deformation.body.V)
        it = np.int32 if max(n, len(F0)) < 2**31 - 1 else np.int64
        fslot = np.full(n, -1, dtype=it)
        fslot[pts.flex] = np.arange(len(pts.flex), dtype=it)  # flex is ascending
        moved = np.flatnonzero(np.any(pts.D0 != 0, axis=1))
        dslot = np.full(n, -1, dtype=it)
        dslot[moved] = np.arange(len(moved), dtype=it)
        F, touched = cubic_faces(F0, dslot)
        return cls(slot=np.ascontiguousarray(deformation.plan.slot),
                   rel=np.ascontiguousarray(pts.rel, dtype=np.float64), fslot=fslot,
                   torso=np.ascontiguousarray(np.column_stack([pts.s, pts.y, pts.n0, pts.psi0])),
                   moved=moved.astype(it), D0=np.ascontiguousarray(pts.D0[moved]), dslot=dslot,
                   F=F, touched=touched)

    def frame(self, deformation, t: float):
        """Placed vertices, angles, rotated ``D_0`` and the cubic ``(c0..c3)`` of (M10) at ``t``.

        Notes
        -----
        The torso map of :meth:`HybridDeformation._place` per vertex from the
        backbone's :class:`SpineTable`: ``(u, δ, cos ψ, sin ψ, ψ)`` at the vertex's
        ``s``, (P6) in the torso frame, the torso rotation, the (M9) blend term;
        then ``R(a) D_0`` (M10), ``c0`` over all faces and ``c1..c3`` over the
        touched ones (:func:`face_volume6`, :func:`cubic_terms6`).
        """
        d = deformation
        tb = d.state(t).table
        Pt = np.ascontiguousarray(d.pivots(t), dtype=np.float64)
        theta = d.kick.joint_angles(t)
        a1 = float(d.kick.absolute_angles(t)[0])
        plan = d.plan
        ang = plan.coeff @ np.asarray(theta, dtype=np.float64)
        beta = a1 + d.line_angle
        consts = np.array([np.cos(beta), np.sin(beta), np.cos(a1), np.sin(a1), *Pt[SHOULDER]])
        n = len(self.rel)
        V = np.empty((n, 3))
        angle = np.empty(n)
        Dt = np.empty_like(self.D0)
        o = _hybrid_place(self.rel, self.slot, np.cos(ang), np.sin(ang), ang, plan.pivot, Pt,
                          self.fslot, self.dslot, self.torso, self.D0, tb.starts, tb.inv_h,
                          tb.cells, tb.coef, tb.u_hip, consts, V, angle, Dt)
        c = np.array([face_volume6(V, self.F, *o),
                      *cubic_terms6(V, self.F, self.touched, self.dslot, Dt, *o)]) / 6.0
        return V, angle, Dt, c

    def correct(self, V: np.ndarray, Dt: np.ndarray, N: float) -> np.ndarray:
        """Add ``N R(a) D_0`` (M10) to the corrected vertices of ``V`` in place; returns ``V``."""
        _add_scaled_rows(V, self.moved, Dt, float(N))
        return V
