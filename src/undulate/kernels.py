"""Compiled per-frame kernels: the same results as the reference modules, in one pass over memory.

Each kernel here reproduces a function of another module to 1e-12 (tests compare
them) with the work arranged for speed:

- :func:`fish_pose` — the length-corrected fish (M3)/(P6) of
  :class:`undulate.deform.fish.FishDeformation`.  (M3) is solved once per frame
  on the backbone, and every vertex is mapped through a uniform table in the
  prone coordinate ``X0`` (cubic Hermite with exact slopes), so the cost per
  vertex is one table look-up, independent of the vertex order.
- :class:`ChainKernel` — the rigid and skin-stretched chain motions (M8), (M9) of
  :mod:`undulate.deform.chain` / :mod:`undulate.deform.skin`.  Vertices are
  ordered once by body part (:func:`part_order`, :func:`undulate.body.layout.renumbered`), so each
  rigid part is a contiguous slice moved by one rotation; only blend-zone
  vertices need their own angle.
- :class:`MeasureKernel` — :func:`undulate.cycle.measure_pose` without the
  self-intersection test: volume, area, folds and stretch in one pass over the
  faces and one over the edges.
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
    """The length-corrected map of one frame tabulated in the prone coordinate ``X0``.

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


def fish_table(deformation, t: float, *, cells: int = TABLE_CELLS,
               panels: int = ARC_PANELS, X_lo: float | None = None,
               X_hi: float | None = None) -> FishTable:
    """Solve (M3) on the backbone at time ``t`` and tabulate the vertex map.

    Parameters
    ----------
    deformation : FishDeformation
        A ``"length-corrected"`` fish method.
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
    """
    if deformation.name != "length-corrected":
        raise ConfigError(f"fish_pose: method {deformation.name!r}; the kernel is length-corrected")
    wave, t = deformation.wave, float(t)
    fx, fxx = wave.derivative(1), wave.derivative(2)
    lo, hi = deformation.X_lo, deformation.X_hi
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


@nb.njit(cache=True, nogil=True, fastmath=_CONTRACT)
def _fish_apply(P0, x_f, w, lo, inv_h, coef, out, angle):  # pragma: no cover - compiled
    n = P0.shape[0]
    last = coef.shape[0] - 1
    o = 3 - w
    for k in range(n):
        x0 = P0[k, 0]
        v = (x0 - x_f - lo) * inv_h
        i = int(math.floor(v))
        i = 0 if i < 0 else (last if i > last else i)
        u = v - i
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
        v = (x0 - x_f - lo) * inv_h
        i = int(math.floor(v))
        i = 0 if i < 0 else (last if i > last else i)
        u = v - i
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
    """The length-corrected fish at time ``t``, as ``FishDeformation.pose(t)`` (to 1e-12 m).

    Parameters
    ----------
    deformation : FishDeformation
        A ``"length-corrected"`` fish method.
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
    (M3)/(P6) through :func:`fish_table`; one backbone solve per frame.
    """
    table = fish_table(deformation, t, cells=cells)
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


@nb.njit(cache=True, nogil=True)
def _measure_faces(V, F, N0, ang, w, o, N, flipped):  # pragma: no cover - compiled
    n = V.shape[0]
    cb = np.empty(n)
    sb = np.empty(n)
    prev = np.nan
    c0 = 1.0
    s0 = 0.0
    for k in range(n):
        a = ang[k]
        if a != prev:
            c0, s0, prev = math.cos(a), math.sin(a), a
        cb[k], sb[k] = c0, s0
    vol = 0.0
    area = 0.0
    nflip = 0
    for f in range(F.shape[0]):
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
        nflip += fl
    return vol / 6.0, area / 2.0, nflip


@nb.njit(cache=True, nogil=True)
def _measure_edges(V, N, edges, EF, creased, l0, new):  # pragma: no cover - compiled
    smin = np.inf
    smax = -np.inf
    nnew = 0
    for e in range(edges.shape[0]):
        f, g = EF[e, 0], EF[e, 1]
        d = N[f, 0] * N[g, 0] + N[f, 1] * N[g, 1] + N[f, 2] * N[g, 2]
        c = (d < _COS_CREASE) and not creased[e]
        new[e] = c
        nnew += c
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
        o = V.mean(axis=0)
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


@nb.njit(cache=True, nogil=True)
def volume_cubic_terms(V, F, faces, slot, D):  # pragma: no cover - compiled
    """``6 (c0, c1, c2, c3)`` of ``volume(V + N D)`` as :func:`undulate.deform.volume.volume_cubic`.

    ``c0`` sums every face of ``F``; ``c1..c3`` the faces ``faces`` only, with the
    displacement of vertex ``i`` ``D[slot[i]]`` (zero where ``slot[i] < 0``).  Positions
    are taken about the mean vertex.
    """
    n = V.shape[0]
    ox = oy = oz = 0.0
    for i in range(n):
        ox += V[i, 0]
        oy += V[i, 1]
        oz += V[i, 2]
    ox, oy, oz = ox / n, oy / n, oz / n
    c0 = 0.0
    for f in range(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        c0 += _tri(V[i, 0] - ox, V[i, 1] - oy, V[i, 2] - oz, V[j, 0] - ox, V[j, 1] - oy,
                   V[j, 2] - oz, V[k, 0] - ox, V[k, 1] - oy, V[k, 2] - oz)
    c1 = c2 = c3 = 0.0
    d = np.zeros((3, 3))
    p = np.empty((3, 3))
    for q in range(faces.shape[0]):
        f = faces[q]
        for r in range(3):
            i = F[f, r]
            p[r, 0], p[r, 1], p[r, 2] = V[i, 0] - ox, V[i, 1] - oy, V[i, 2] - oz
            s = slot[i]
            if s >= 0:
                d[r, 0], d[r, 1], d[r, 2] = D[s, 0], D[s, 1], D[s, 2]
            else:
                d[r, 0] = d[r, 1] = d[r, 2] = 0.0
        a, b, c = p[0], p[1], p[2]
        da, db, dc = d[0], d[1], d[2]
        c1 += (_tri(da[0], da[1], da[2], b[0], b[1], b[2], c[0], c[1], c[2])
               + _tri(a[0], a[1], a[2], db[0], db[1], db[2], c[0], c[1], c[2])
               + _tri(a[0], a[1], a[2], b[0], b[1], b[2], dc[0], dc[1], dc[2]))
        c2 += (_tri(a[0], a[1], a[2], db[0], db[1], db[2], dc[0], dc[1], dc[2])
               + _tri(da[0], da[1], da[2], db[0], db[1], db[2], c[0], c[1], c[2])
               + _tri(da[0], da[1], da[2], b[0], b[1], b[2], dc[0], dc[1], dc[2]))
        c3 += _tri(da[0], da[1], da[2], db[0], db[1], db[2], dc[0], dc[1], dc[2])
    return c0, c1, c2, c3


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


# ------------------------------------------------------------------ hybrid (§4, M9, M10)
@nb.njit(cache=True, nogil=True, parallel=True)
def _hybrid_place(rel, slot, cos_a, sin_a, ang, piv, Pt, fslot, dslot, fdat, D0, grid, knots,
                  values, consts, V, angle, Dt):  # pragma: no cover - compiled
    # Vertices in plan order.  fslot: row of fdat (s, y, n0, psi0) of a torso-map vertex,
    # dslot: row of D0 of a volume-corrected vertex (-1: none).  grid rows (s, D, dD) of
    # the arc-length map.
    s_lo, h, L, D_end = consts[0], consts[1], consts[2], consts[3]
    cb, sb, ca1, sa1 = consts[4], consts[5], consts[6], consts[7]
    S0, S1, S2 = consts[8], consts[9], consts[10]
    last = grid.shape[0] - 2
    ox = oy = oz = 0.0
    for k in nb.prange(rel.shape[0]):
        q = slot[k]
        c, s = cos_a[q], sin_a[q]
        p = piv[q]
        rx, ry, rz = rel[k, 0], rel[k, 1], rel[k, 2]
        a = ang[q]
        jf = fslot[k]
        if jf >= 0:
            sv, yv, n0, psi0 = fdat[jf, 0], fdat[jf, 1], fdat[jf, 2], fdat[jf, 3]
            # D(s): ArcLengthMap.correction (cubic Hermite) inside, constant beyond.
            if sv <= 0.0:
                D = 0.0
            elif sv >= L:
                D = D_end
            else:
                i = int(math.floor((sv - s_lo) / h))
                i = 0 if i < 0 else (last if i > last else i)
                u = (sv - grid[i, 0]) / h
                u2 = u * u
                u3 = u2 * u
                D = ((2 * u3 - 3 * u2 + 1) * grid[i, 1] + (-2 * u3 + 3 * u2) * grid[i + 1, 1]
                     + h * ((u3 - 2 * u2 + u) * grid[i, 2] + (u3 - u2) * grid[i + 1, 2]))
            ut = sv + D
            # SpineCurve.value / slope at ut (M12)
            i = 0
            for r in range(1, 3):
                if ut >= knots[r]:
                    i = r
            a0 = knots[i]
            hk = knots[i + 1] - a0
            tau = (ut - a0) / hk
            tau = 0.0 if tau < 0.0 else (1.0 if tau > 1.0 else tau)
            dy = values[i + 1] - values[i]
            f = values[i] + dy * (tau * tau * (3.0 - 2.0 * tau))
            fx = dy * 6.0 * tau * (1.0 - tau) / hk
            g = math.sqrt(1.0 + fx * fx)
            gm1 = fx * fx / (1.0 + g)
            # bend_points in the torso frame, then the torso rotation about S(t)
            Qx = sv + D - n0 * fx / g
            Qw = n0 + f - n0 * gm1 / g
            tx = cb * Qx - sb * Qw + S0
            ty = yv + S1
            tz = sb * Qx + cb * Qw + S2
            X = tx + ((c * rx - s * rz) - (ca1 * rx - sa1 * rz))
            Y = ty + (ry - ry)
            Z = tz + ((s * rx + c * rz) - (sa1 * rx + ca1 * rz))
            a = a + (math.atan(fx) - psi0)
        else:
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
def _hybrid_cubic(V, F, touched, dslot, Dt, ox, oy, oz):  # pragma: no cover - compiled
    # 6 (c0..c3) of volume(V + N D): c0 over all faces, c1..c3 where a corner moves.
    c0 = c1 = c2 = c3 = 0.0
    for f in nb.prange(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        ax, ay, az = V[i, 0] - ox, V[i, 1] - oy, V[i, 2] - oz
        bx, by, bz = V[j, 0] - ox, V[j, 1] - oy, V[j, 2] - oz
        cx, cy, cz = V[k, 0] - ox, V[k, 1] - oy, V[k, 2] - oz
        c0 += _tri(ax, ay, az, bx, by, bz, cx, cy, cz)
        if touched[f]:
            da = db = dc = (0.0, 0.0, 0.0)
            q = dslot[i]
            if q >= 0:
                da = (Dt[q, 0], Dt[q, 1], Dt[q, 2])
            q = dslot[j]
            if q >= 0:
                db = (Dt[q, 0], Dt[q, 1], Dt[q, 2])
            q = dslot[k]
            if q >= 0:
                dc = (Dt[q, 0], Dt[q, 1], Dt[q, 2])
            c1 += (_tri(da[0], da[1], da[2], bx, by, bz, cx, cy, cz)
                   + _tri(ax, ay, az, db[0], db[1], db[2], cx, cy, cz)
                   + _tri(ax, ay, az, bx, by, bz, dc[0], dc[1], dc[2]))
            c2 += (_tri(ax, ay, az, db[0], db[1], db[2], dc[0], dc[1], dc[2])
                   + _tri(da[0], da[1], da[2], db[0], db[1], db[2], cx, cy, cz)
                   + _tri(da[0], da[1], da[2], bx, by, bz, dc[0], dc[1], dc[2]))
            c3 += _tri(da[0], da[1], da[2], db[0], db[1], db[2], dc[0], dc[1], dc[2])
    return c0, c1, c2, c3


@nb.njit(cache=True, nogil=True, parallel=True)
def _hybrid_scatter(Vax, aax, order, dslot, Dt, N, V, angle):  # pragma: no cover - compiled
    for k in nb.prange(order.shape[0]):
        i = order[k]
        x, y, z = Vax[k, 0], Vax[k, 1], Vax[k, 2]
        jm = dslot[k]
        if jm >= 0:
            x += N * Dt[jm, 0]
            y += N * Dt[jm, 1]
            z += N * Dt[jm, 2]
        V[i, 0], V[i, 1], V[i, 2] = x, y, z
        angle[i] = aax[k]


@dataclass(frozen=True)
class HybridPlan:
    """The hybrid method's vertices in axial order, for one pass per frame (METHODS §4).

    Every per-vertex input (chain slot, ``p_0 − P_j,0``, torso coordinates
    ``(s, y, n_0, ψ_0)``, correction vectors ``D_0``) is stored with the vertices
    grouped by kind (chain or torso map, corrected or not) and each group in order
    along the body axis, faces by their smallest ranked vertex, so
    the frame pass and the volume cubic read memory nearly sequentially whatever
    the body's own vertex order; one scatter writes the body's order at the end.

    Attributes
    ----------
    order : ndarray of int64, shape (n,)
        Axial position ``k`` holds body vertex ``order[k]``.
    slot, rel : ndarray
        Chain slot (:class:`ChainPlan`) and ``p_0 − P_j,0`` per axial vertex.
    fslot : ndarray, shape (n,)
        Row in ``torso`` of each vertex carried by the torso map, −1 for the others.
    torso : ndarray, shape (f, 4)
        ``s, y, n_0, ψ_0`` of the torso vertices in axial order.
    D0 : ndarray, shape (c, 3)
        Correction vectors of the corrected vertices in axial order.
    F : ndarray, shape (m, 3)
        Faces on axial indices, ordered by smallest vertex.
    touched : ndarray of bool, shape (m,)
        Faces with a corrected corner.
    dslot : ndarray, shape (n,)
        Row in ``D0`` of each vertex, −1 if not corrected.
    """

    order: np.ndarray
    slot: np.ndarray
    rel: np.ndarray
    fslot: np.ndarray
    torso: np.ndarray
    D0: np.ndarray
    F: np.ndarray
    touched: np.ndarray
    dslot: np.ndarray

    @classmethod
    def build(cls, deformation) -> HybridPlan:
        """Lay out a :class:`~undulate.deform.hybrid.HybridDeformation`'s vertices."""
        pts = deformation.points
        V = deformation.body.V
        n = len(V)
        it = np.int32 if max(n, deformation.body.n_faces) < 2**31 - 1 else np.int64
        flex = np.zeros(n, dtype=bool)
        flex[pts.flex] = True
        moved = np.any(pts.D0 != 0, axis=1)
        # by kind (chain / torso map, corrected or not), each kind along the axis: the
        # pass's branches are taken in long runs
        order = np.lexsort((V[:, 0], flex.astype(np.int8) | (moved.astype(np.int8) << 1)))
        rank = np.empty(n, dtype=np.int64)
        rank[order] = np.arange(n)
        fpos = np.full(n, -1, dtype=np.int64)
        fpos[pts.flex] = np.arange(len(pts.flex))
        fsel = fpos[order]
        fsel = fsel[fsel >= 0]
        fslot = np.full(n, -1, dtype=it)
        fslot[np.flatnonzero(flex[order])] = np.arange(len(fsel), dtype=it)
        torso = np.ascontiguousarray(np.column_stack([pts.s, pts.y, pts.n0, pts.psi0])[fsel])
        mo = order[moved[order]]
        dslot = np.full(n, -1, dtype=it)
        dslot[np.flatnonzero(moved[order])] = np.arange(len(mo), dtype=it)
        F = rank[deformation.body.F]
        fo = np.argsort(F.min(axis=1), kind="stable")
        F = np.ascontiguousarray(F[fo], dtype=it)
        touched = np.ascontiguousarray(moved[order][F].any(axis=1))
        return cls(order=order, slot=np.ascontiguousarray(deformation.plan.slot[order]),
                   rel=np.ascontiguousarray(pts.rel[order]), fslot=fslot, torso=torso,
                   D0=np.ascontiguousarray(pts.D0[mo]), F=F, touched=touched, dslot=dslot)

    def frame(self, deformation, t: float):
        """Axial positions, angles, rotated ``D_0`` and the cubic ``(c0..c3)`` at ``t``.

        Notes
        -----
        The torso map of :meth:`HybridDeformation._place` per vertex: ``D(s)`` by
        the arc-length map's cubic Hermite, ``δ_t``, ``δ_t'`` of (M12) at
        ``u = s + D``, (P6) in the torso frame, the torso rotation, the (M9) blend
        term; then ``R(a) D_0`` (M10) and the cubic of :func:`volume_cubic_terms`.
        """
        d = deformation
        st = d.state(t)
        Pt = np.ascontiguousarray(d.pivots(t), dtype=np.float64)
        theta = d.kick.joint_angles(t)
        a1 = float(d.kick.absolute_angles(t)[0])
        plan = d.plan
        ang = plan.coeff @ np.asarray(theta, dtype=np.float64)
        am = st.arc_map
        grid = np.ascontiguousarray(np.column_stack([am.s, am.D, am.dD]))
        beta = a1 + d.line_angle
        L = st.length
        consts = np.array([am.s[0], am.s[1] - am.s[0], L, st.u_hip - L, np.cos(beta),
                           np.sin(beta), np.cos(a1), np.sin(a1), *Pt[SHOULDER]])
        n = len(self.order)
        Vax = np.empty((n, 3))
        aax = np.empty(n)
        Dt = np.empty_like(self.D0)
        o = _hybrid_place(self.rel, self.slot, np.cos(ang), np.sin(ang), ang, plan.pivot, Pt,
                          self.fslot, self.dslot, self.torso, self.D0, grid, st.curve.knots,
                          st.curve.values, consts, Vax, aax, Dt)
        c = np.array(_hybrid_cubic(Vax, self.F, self.touched, self.dslot, Dt, *o)) / 6.0
        return Vax, aax, Dt, c

    def scatter(self, Vax, aax, Dt, N: float) -> tuple[np.ndarray, np.ndarray]:
        """Body-order vertices ``V + N R(a) D_0`` and angles from the axial arrays."""
        V = np.empty_like(Vax)
        angle = np.empty_like(aax)
        _hybrid_scatter(Vax, aax, self.order, self.dslot, Dt, float(N), V, angle)
        return V, angle
