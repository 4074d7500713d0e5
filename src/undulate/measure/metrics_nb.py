"""Compiled passes of the per-frame measures (arrays and scalars only).

Reproduce :func:`undulate.measure.metrics.measure_pose_reference` (volume, area and
stretch to rounding, fold face sets identical).
"""

import math

import numba as nb
import numpy as np

#: The face pass's ``state`` of a face: certified, not certified, turned over.
FACE_CERTIFIED, FACE_OPEN, FACE_FLIPPED = 0, 1, 2
#: Vertices per block of the compiled measures' angle pass (each block keeps the cosine
#: and sine of its last angle: rigid parts repeat angles in runs).
_ANGLE_BLOCK = 4096


@nb.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def measure_faces(V, F, N0, ang, bend_axis, o, cos_turn, r2_spread,
                  state):  # pragma: no cover - compiled
    """Volume, area and flipped faces of one frame in one pass over the faces.

    ``N0``: prone unit normals; ``ang``: per-vertex bend angle; ``o``: origin of the volume
    sums.  Fills ``state``: :data:`FACE_FLIPPED` for a flipped face (normal turned by more
    than 90° against the prone one turned by the face's mean angle), :data:`FACE_OPEN` for
    a face whose normal lies more than ``acos(cos_turn)`` from that turned prone normal or
    whose corners' unit vectors ``(cos a, sin a)`` sum to a squared length below
    ``r2_spread`` (:func:`undulate.measure.metrics.spread_bound`), :data:`FACE_CERTIFIED`
    for the others.  Returns
    ``(volume, area, flipped, not certified)``.

    The fold test is the sign of ``n · R(θ) N0`` with ``n`` the face's cross product and
    ``R(θ)`` the turn by the circular mean of its corners' angles, taken as
    ``d = C (n_x a + n_w b) + S (n_w a − n_x b) + r n_o c``: the same dot product times
    ``|n| r > 0`` (``C``, ``S`` the sums of the corners' cosines and sines, ``r`` their
    length, ``(a, b, c)`` the prone normal's axial, bending and other components), so no
    division decides it; the face is certified when ``d ≥ cos_turn |n| r``.  No unit
    normal is written (the crease test recomputes the few it needs,
    :func:`candidate_creases`).  ``error_model="numpy"``: no division-by-zero test per
    face.
    """
    n = V.shape[0]
    cs = np.empty((n, 2))  # the cosine and sine of each vertex's angle, side by side
    for blk in nb.prange((n + _ANGLE_BLOCK - 1) // _ANGLE_BLOCK):
        prev = np.nan
        c0 = 1.0
        s0 = 0.0
        for k in range(blk * _ANGLE_BLOCK, min((blk + 1) * _ANGLE_BLOCK, n)):
            a = ang[k]
            if a != prev:
                c0, s0, prev = math.cos(a), math.sin(a), a
            cs[k, 0], cs[k, 1] = c0, s0
    w, q = bend_axis, 3 - bend_axis
    ox, oy, oz = o[0], o[1], o[2]
    vol = 0.0
    area = 0.0
    nflip = 0
    nopen = 0
    for f in nb.prange(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        ax, ay, az = V[i, 0], V[i, 1], V[i, 2]
        bx, by, bz = V[j, 0], V[j, 1], V[j, 2]
        cx, cy, cz = V[k, 0], V[k, 1], V[k, 2]
        ux, uy, uz = bx - ax, by - ay, bz - az
        vx, vy, vz = cx - ax, cy - ay, cz - az
        nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
        # v1 · (v2 × v3) about the centroid o equals (a − o) · n.
        vol += (ax - ox) * nx + (ay - oy) * ny + (az - oz) * nz
        L = math.sqrt(nx * nx + ny * ny + nz * nz)
        area += L
        C = cs[i, 0] + cs[j, 0] + cs[k, 0]
        S = cs[i, 1] + cs[j, 1] + cs[k, 1]
        r2 = C * C + S * S
        r = math.sqrt(r2)
        a, b, c = N0[f, 0], N0[f, w], N0[f, q]
        nw = ny if w == 1 else nz
        no = nz if w == 1 else ny
        if r > 0:
            d = C * (nx * a + nw * b) + S * (nw * a - nx * b) + r * no * c
        else:  # no mean angle: the prone normal itself
            d = nx * a + nw * b + no * c
        st = FACE_CERTIFIED
        if d < 0.0:
            st = FACE_FLIPPED
            nflip += 1
        elif not (r2 >= r2_spread and d >= cos_turn * L * r):
            st = FACE_OPEN
        nopen += 1 if st != FACE_CERTIFIED else 0
        state[f] = st
    return vol / 6.0, area / 2.0, nflip, nopen


@nb.njit(cache=True, nogil=True, parallel=True, error_model="numpy")
def edge_stretch(V, edges, l0):  # pragma: no cover - compiled
    """``(min, max)`` over the edges of the squared stretch ``|v_q − v_p|² / l0²``.

    The square roots of the extremes are taken once (the square root is monotonic), so
    no edge takes one; no edge: ``(inf, -inf)``.  A pass of its own: folded into the
    face pass (each face's three edges) the same sums took more time than this pass.
    """
    s2min = np.inf
    s2max = -np.inf
    for e in nb.prange(edges.shape[0]):
        p, q = edges[e, 0], edges[e, 1]
        dx, dy, dz = V[q, 0] - V[p, 0], V[q, 1] - V[p, 1], V[q, 2] - V[p, 2]
        L0 = l0[e]
        r2 = (dx * dx + dy * dy + dz * dz) / (L0 * L0)
        s2min = min(s2min, r2)
        s2max = max(s2max, r2)
    return s2min, s2max


@nb.njit(cache=True, nogil=True)
def _unit_normal(V, F, f, out, p):  # pragma: no cover - compiled
    """``out[p]`` = the unit normal of face ``f`` (its cross product where that is zero).

    The arithmetic of :func:`measure_faces`' cross product, so an edge's normals are the
    ones the face pass would have had.
    """
    i, j, k = F[f, 0], F[f, 1], F[f, 2]
    ax, ay, az = V[i, 0], V[i, 1], V[i, 2]
    ux, uy, uz = V[j, 0] - ax, V[j, 1] - ay, V[j, 2] - az
    vx, vy, vz = V[k, 0] - ax, V[k, 1] - ay, V[k, 2] - az
    nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
    L = math.sqrt(nx * nx + ny * ny + nz * nz)
    if L > 0:
        s = 1.0 / L
        nx, ny, nz = nx * s, ny * s, nz * s
    out[p, 0], out[p, 1], out[p, 2] = nx, ny, nz


@nb.njit(cache=True, nogil=True)
def _angle(a, b):  # pragma: no cover - compiled
    """Angle between the unit 3-vectors ``a`` and ``b``: ``atan2(|a × b|, a · b)``."""
    cx = a[1] * b[2] - a[2] * b[1]
    cy = a[2] * b[0] - a[0] * b[2]
    cz = a[0] * b[1] - a[1] * b[0]
    return math.atan2(math.sqrt(cx * cx + cy * cy + cz * cz),
                      a[0] * b[0] + a[1] * b[1] + a[2] * b[2])


@nb.njit(cache=True, nogil=True, error_model="numpy")
def crease_edges(Nf, Ng, N0f, N0g, creased, cos_crease, crease, margin,
                 new):  # pragma: no cover - compiled
    """Which of the edges are new creases, from their two faces' normals now and prone.

    Row ``q``: the unit normals ``Nf[q]``, ``Ng[q]`` of the edge's faces and their prone
    ones ``N0f[q]``, ``N0g[q]``.  An edge is newly creased when its faces' normals meet
    below ``cos_crease``, it was not creased prone, and its dihedral angle exceeds both
    ``crease`` and its prone one plus ``margin`` (radians; the angles are computed only for
    the edges past ``cos_crease``); ``new`` is filled, the count returned.
    """
    nnew = 0
    for e in range(Nf.shape[0]):
        d = Nf[e, 0] * Ng[e, 0] + Nf[e, 1] * Ng[e, 1] + Nf[e, 2] * Ng[e, 2]
        c = False
        if d < cos_crease and not creased[e]:
            th = _angle(Nf[e], Ng[e])
            c = th > crease and th - _angle(N0f[e], N0g[e]) > margin
        new[e] = c
        nnew += 1 if c else 0
    return nnew


@nb.njit(cache=True, nogil=True, error_model="numpy")
def candidate_creases(V, F, cand, EF, creased, N0, cos_crease, crease, margin,
                      new):  # pragma: no cover - compiled
    """:func:`crease_edges` of the edges ``cand``, their faces' normals taken from ``V``.

    ``EF`` (e, 2): each edge's two faces; ``creased``: the edges creased prone; ``N0``:
    the prone unit normals.  Fills ``new`` (one per candidate) and returns the count.
    """
    k = cand.shape[0]
    Nf, Ng = np.empty((k, 3)), np.empty((k, 3))
    N0f, N0g = np.empty((k, 3)), np.empty((k, 3))
    cr = np.empty(k, np.bool_)
    for q in range(k):
        e = cand[q]
        f, g = EF[e, 0], EF[e, 1]
        _unit_normal(V, F, f, Nf, q)
        _unit_normal(V, F, g, Ng, q)
        for c in range(3):
            N0f[q, c], N0g[q, c] = N0[f, c], N0[g, c]
        cr[q] = creased[e]
    return crease_edges(Nf, Ng, N0f, N0g, cr, cos_crease, crease, margin, new)


@nb.njit(cache=True, nogil=True)
def edges_of_faces(F, faces, edges, first, out):  # pragma: no cover - compiled
    """``out[3 q + c]`` = the edge of corners ``c, c + 1`` of face ``faces[q]``.

    ``edges`` (e, 2) sorted by their smaller vertex; ``first[v]``..``first[v + 1]`` the
    rows whose smaller vertex is ``v``.  −1 where a face's edge is not in the table.
    """
    for p in range(faces.shape[0]):
        f = faces[p]
        for c in range(3):
            a, b = F[f, c], F[f, (c + 1) % 3]
            lo, hi = min(a, b), max(a, b)
            out[3 * p + c] = -1
            for r in range(first[lo], first[lo + 1]):
                if max(edges[r, 0], edges[r, 1]) == hi:
                    out[3 * p + c] = r
                    break


@nb.njit(cache=True, nogil=True)
def polyline(P):  # pragma: no cover - compiled
    """Length of the polyline through the rows of ``P`` (k, 3)."""
    s = 0.0
    for k in range(P.shape[0] - 1):
        dx, dy, dz = P[k + 1, 0] - P[k, 0], P[k + 1, 1] - P[k, 1], P[k + 1, 2] - P[k, 2]
        s += math.sqrt(dx * dx + dy * dy + dz * dz)
    return s


@nb.njit(cache=True, nogil=True)
def gather_rows(V, a, order, V_out, a_out):  # pragma: no cover - compiled
    """``V_out = V[order]``, ``a_out = a[order]`` in one pass."""
    for k in range(order.shape[0]):
        i = order[k]
        V_out[k, 0], V_out[k, 1], V_out[k, 2] = V[i, 0], V[i, 1], V[i, 2]
        a_out[k] = a[i]
