"""Thin parts far from the backbone (fins), carried by the frame at their root (METHODS §2.7).

A point at offset ``w0`` from a backbone of curvature ``κ`` is mapped with the area
Jacobian ``1 − κ w0`` (METHODS §2.2): a pectoral fin that reaches further from the
backbone than the bending radius folds.  Such a part is found on the prone body
without hand work (:func:`find_fins`): at each station along the body the section's
*core* is where the surface is thick across the bend plane; a fin is a connected
piece of surface beyond the core that is thin across the bend plane and reaches far
beyond it.  Each of its vertices is then mapped about a station ``X_m`` of the
backbone instead of its own ``X0`` (:func:`fin_stations`),

    P = B(X_t(X_m)) + (X0 − X_m) T(X_m) + w0 N(X_m),
    X_m = X0 + s (X_c − X0),   s = S((|w0| − u_r)/δ),                            (M22)

``S`` the cubic smoothstep, ``X_c`` the mean ``X0`` of the fin's root (where it
meets the core), ``u_r`` the largest ``|w0|`` on the root, ``δ`` the ramp.  ``s = 0``
is the normal map exactly; ``s = 1`` carries the point rigidly with the frame of the
backbone at ``X_c``.  Its area Jacobian is ``1 − κ(X_m) w_eff`` with

    w_eff = sgn(w0) [ |w0| (1 − s) + s S'(q) (X0 − X_c)² / δ ],                 (M23)

which :func:`effective_offset` gives for the fold measure.

Plain arrays in and out; nothing here depends on the wave or the method.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

#: Axial stations of the section analysis along the body (at least two edge lengths each).
STATIONS = 100
#: Lateral cells per body length (at least 1.5 edge lengths each).
CELLS_PER_LENGTH = 200
#: A cell is part of the core where the surface is at least this fraction of the section's
#: depth across the bend plane thick.
CORE_THICKNESS = 0.3
#: A fin reaches at least this far beyond its root, as a fraction of the root's offset ...
MIN_REACH_ROOT = 0.3
#: ... and of the body length.
MIN_REACH_LENGTH = 0.02
#: Fewest vertices of a fin.
MIN_VERTICES = 12
#: The ramp ``δ`` of (M22) as a fraction of the fin's reach beyond its root.
RAMP = 1.0


@dataclass(frozen=True)
class Fins:
    """The fins of a prone fish body and how each vertex of theirs is carried (M22).

    Attributes
    ----------
    vertices : ndarray of int64, shape (m,)
        Vertices of all fins.
    label : ndarray of int64, shape (m,)
        Fin index of each of them.
    root_X : ndarray, shape (k,)
        Per fin, the root station ``X_c`` (m from the fix point).
    root_w : ndarray, shape (k,)
        Per fin, the root offset ``u_r`` (m).
    ramp : ndarray, shape (k,)
        Per fin, the ramp ``δ`` (m).
    reach : ndarray, shape (k,)
        Per fin, the largest ``|w0|`` (m).
    side : ndarray of int64, shape (k,)
        Per fin, the sign of ``w0`` of its vertices (0 for a piece on both sides).
    x_range : ndarray, shape (k, 2)
        Per fin, the range of prone ``x/L`` from the nose.
    """

    vertices: np.ndarray
    label: np.ndarray
    root_X: np.ndarray
    root_w: np.ndarray
    ramp: np.ndarray
    reach: np.ndarray
    side: np.ndarray
    x_range: np.ndarray

    @property
    def count(self) -> int:
        """Number of fins."""
        return len(self.root_X)

    def mask(self, n: int) -> np.ndarray:
        """Boolean mask (n,) of the fin vertices among ``n`` body vertices."""
        out = np.zeros(int(n), dtype=bool)
        out[self.vertices] = True
        return out


def _core_reach(x, w, v, L, x_nose, edge):
    """Per vertex, how far the section's core reaches on its side (m), and the cell size."""
    hx = max(L / STATIONS, 2.0 * edge)
    hw = max(L / CELLS_PER_LENGTH, 2.0 * edge)
    nx = int(np.ceil(L / hx)) + 1
    ix = np.clip(np.floor((x - x_nose) / hx).astype(np.int64), 0, nx - 1)
    side = (w >= 0.0).astype(np.int64)
    iw = np.floor(np.abs(w) / hw).astype(np.int64)
    nw = int(iw.max()) + 3
    top = np.full(nx, -np.inf)
    bot = np.full(nx, np.inf)
    np.maximum.at(top, ix, v)
    np.minimum.at(bot, ix, v)
    depth = top - bot
    cell = (ix * 2 + side) * nw + iw + 1
    ctop = np.full(nx * 2 * nw, -np.inf)
    cbot = np.full(nx * 2 * nw, np.inf)
    np.maximum.at(ctop, cell, v)
    np.minimum.at(cbot, cell, v)
    ctop = ctop.reshape(nx * 2, nw)
    cbot = cbot.reshape(nx * 2, nw)
    thick = (ctop - cbot)[:, 1:-1] >= CORE_THICKNESS * np.repeat(depth, 2)[:, None]
    row = ix * 2 + side
    core = np.zeros(nx * 2)
    sel = thick[row, np.minimum(iw, nw - 3)]
    np.maximum.at(core, row[sel], np.abs(w[sel]))
    return core[row], hw


def find_fins(V0: np.ndarray, F: np.ndarray, *, bend_axis: int, x_nose: float, x_tail: float,
              x_f: float) -> Fins:
    """Find the thin parts of a prone fish that stick out from its core across the bend plane.

    Parameters
    ----------
    V0 : ndarray, shape (n, 3)
        Prone vertices, body frame (m); ``V0[:, bend_axis]`` is the offset ``w0``.
    F : ndarray of int, shape (f, 3)
        Faces.
    bend_axis : int
        Column of ``w`` (1 lateral, 2 dorsoventral); the other of 1, 2 is carried.
    x_nose, x_tail : float
        Axial positions of nose and tail tip (m).
    x_f : float
        Fix point ``x`` (m).

    Returns
    -------
    Fins
        Possibly with no fin (``count == 0``).

    Notes
    -----
    A vertex is *outside the core* where its ``|w0|`` is beyond the largest ``|w0|`` of
    the thick cells of its station and side (cells ``L/200`` wide, thick when the
    surface is at least 0.3 of the station's depth across the bend plane thick) by
    more than a cell.  The faces whose three vertices are outside form pieces
    (connected components); a piece is a fin when it reaches beyond its root (its
    vertices next to the core) by at least 0.3 of the root's offset and 0.02 L.  An
    elliptic section (the built-in trout) has only slivers at its rim that reach a
    few per cent beyond the core: no fin.
    """
    V0 = np.asarray(V0, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    n = len(V0)
    L = float(x_tail - x_nose)
    empty = Fins(vertices=np.zeros(0, np.int64), label=np.zeros(0, np.int64),
                 root_X=np.zeros(0), root_w=np.zeros(0), ramp=np.zeros(0), reach=np.zeros(0),
                 side=np.zeros(0, np.int64), x_range=np.zeros((0, 2)))
    if n == 0 or len(F) == 0 or not L > 0:
        return empty
    w = V0[:, bend_axis]
    v = V0[:, 3 - bend_axis]
    # the faces' edges, each interior edge twice (no sort for unique edges needed here)
    E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    edge = float(np.median(np.linalg.norm(V0[E[:, 0]] - V0[E[:, 1]], axis=1)))
    core, hw = _core_reach(V0[:, 0], w, v, L, x_nose, edge)
    out = np.abs(w) > core + hw
    inside_faces = out[F].all(axis=1)
    if not inside_faces.any():
        return empty
    # vertices outside the core joined by faces wholly outside it
    Fin = F[inside_faces]
    Ein = np.concatenate([Fin[:, [0, 1]], Fin[:, [1, 2]], Fin[:, [2, 0]]])
    graph = coo_matrix((np.ones(len(Ein)), (Ein[:, 0], Ein[:, 1])), shape=(n, n))
    _, comp = connected_components(graph, directed=False)
    in_piece = np.zeros(n, dtype=bool)
    in_piece[Ein.ravel()] = True
    comp = np.where(in_piece, comp, -1)
    # the root: piece vertices on an edge to a vertex not in the piece
    crosses = comp[E[:, 0]] != comp[E[:, 1]]
    root = np.zeros(n, dtype=bool)
    root[E[crosses].ravel()] = True
    root &= in_piece
    labels, inverse = np.unique(comp[in_piece], return_inverse=True)
    k = len(labels)
    if k == 0:
        return empty
    idx = np.flatnonzero(in_piece)
    a = np.abs(w[idx])
    count = np.bincount(inverse, minlength=k)
    r = root[idx]
    root_n = np.bincount(inverse[r], minlength=k)
    root_w = np.zeros(k)
    np.maximum.at(root_w, inverse[r], a[r])
    root_X = np.bincount(inverse[r], weights=V0[idx[r], 0] - x_f, minlength=k) / np.maximum(
        root_n, 1)
    reach = np.zeros(k)
    np.maximum.at(reach, inverse, a)
    beyond = reach - root_w
    keep = ((count >= MIN_VERTICES) & (root_n > 0) & (beyond >= MIN_REACH_ROOT * root_w)
            & (beyond >= MIN_REACH_LENGTH * L))
    if not keep.any():
        return empty
    new = np.cumsum(keep) - 1
    sel = keep[inverse]
    vertices, lab = idx[sel], new[inverse[sel]]
    kk = int(keep.sum())
    xl = (V0[vertices, 0] - x_nose) / L
    lo = np.full(kk, np.inf)
    hi = np.full(kk, -np.inf)
    np.minimum.at(lo, lab, xl)
    np.maximum.at(hi, lab, xl)
    smin = np.full(kk, 2)
    smax = np.full(kk, -2)
    sg = np.sign(w[vertices]).astype(np.int64)
    np.minimum.at(smin, lab, sg)
    np.maximum.at(smax, lab, sg)
    side = np.where(smin == smax, smin, 0)
    return Fins(vertices=vertices, label=lab, root_X=root_X[keep], root_w=root_w[keep],
                ramp=RAMP * beyond[keep], reach=reach[keep], side=side,
                x_range=np.column_stack([lo, hi]))


def _smoothstep(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q = np.clip(q, 0.0, 1.0)
    return q * q * (3.0 - 2.0 * q), 6.0 * q * (1.0 - q)


def fin_stations(X0: np.ndarray, w0: np.ndarray, fins: Fins) -> tuple[np.ndarray, np.ndarray]:
    """The station ``X_m`` of (M22) and the blend ``s`` of each fin vertex.

    Parameters
    ----------
    X0, w0 : ndarray, shape (m,)
        Prone axial coordinate from the fix point and offset of the fin vertices
        ``fins.vertices`` (m).
    fins : Fins
        From :func:`find_fins`.

    Returns
    -------
    Xm : ndarray, shape (m,)
        Station whose frame carries each vertex (m from the fix point); ``X0`` where
        ``s = 0``.
    s : ndarray, shape (m,)
        Blend, 0 at the root (the normal map) to 1 (rigid with the root's frame).
    """
    lab = fins.label
    s, _ = _smoothstep((np.abs(w0) - fins.root_w[lab]) / fins.ramp[lab])
    return X0 + s * (fins.root_X[lab] - X0), s


def effective_offset(X0: np.ndarray, w0: np.ndarray, fins: Fins) -> np.ndarray:
    """``w_eff`` of (M23): the area Jacobian of (M22) is ``1 − κ(X_m) w_eff`` (m).

    Parameters
    ----------
    X0, w0 : ndarray, shape (m,)
        As in :func:`fin_stations`.
    fins : Fins
        From :func:`find_fins`.

    Returns
    -------
    ndarray, shape (m,)
        ``w0`` where ``s = 0`` (the root), ``0`` where ``s = 1`` (carried rigidly),
        (M23) on the ramp between.
    """
    lab = fins.label
    delta = fins.ramp[lab]
    s, ds = _smoothstep((np.abs(w0) - fins.root_w[lab]) / delta)
    a = np.abs(w0)
    return np.sign(w0) * (a * (1.0 - s) + s * ds * (X0 - fins.root_X[lab]) ** 2 / delta)


def carry(B: np.ndarray, angle: np.ndarray, d: np.ndarray, w0: np.ndarray, *, bend_axis: int
          ) -> np.ndarray:
    """Place fin vertices about their stations: ``B + d T + w0 N`` (M22).

    Parameters
    ----------
    B : ndarray, shape (m, 3)
        The moved station points ``B(X_t(X_m))`` (the carried coordinate already the
        vertex's own).
    angle : ndarray, shape (m,)
        Bend angle ``θ = atan f_X`` at the stations (rad).
    d : ndarray, shape (m,)
        ``X0 − X_m`` (m).
    w0 : ndarray, shape (m,)
        Offsets (m).
    bend_axis : int
        Column of ``w``.

    Returns
    -------
    ndarray, shape (m, 3)
        Moved vertices; ``T = (cos θ, sin θ)``, ``N = (−sin θ, cos θ)`` in ``(x, w)``.
    """
    c, sn = np.cos(angle), np.sin(angle)
    P = np.array(B, dtype=np.float64, copy=True)
    P[:, 0] = B[:, 0] + d * c - w0 * sn
    P[:, bend_axis] = B[:, bend_axis] + d * sn + w0 * c
    return P
