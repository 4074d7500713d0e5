"""Certificates that settle most pairs without the full test: a vertex's fan, a patch's halo.

A fan certificate per vertex (:func:`fan_certificate`): the faces around it project onto
its tangent plane as disjoint wedges, far enough apart that neither libigl's tolerances
nor its rounding can make two of them meet; on the way it marks the fan's edges whose
faces have normals less than 90 degrees apart, which libigl's shared-edge test cannot
report.  A patch certificate per patch of faces (:func:`patch_certificates`): its halo, a
topological disk, projects one to one along the sum of its normals (every face certainly
facing that way, the boundary loop certainly simple), so that no two of its faces sharing
no vertex meet.  The bounds are derived in ``docs/self_intersections.md``.
"""

import math

import numba as nb
import numpy as np

from undulate.mesh.intersect.emulation_nb import EPS_VERTEX
from undulate.mesh.intersect.predicates_nb import UNIT, UNKNOWN_SIGN


@nb.njit(nogil=True)
def _fan_faces(V, s, ring, W, Nf, M, base2, k):
    # ring vertices relative to s (W), each face's normal (Nf) and squared base (base2),
    # M: twice the squared longest edge of each face, a bound on its normal's permanent;
    # returns the sum of the normals and the largest squared edge from s or of a base
    sx, sy, sz = V[s, 0], V[s, 1], V[s, 2]
    for j in range(k):
        r = ring[j]
        W[j, 0] = V[r, 0] - sx
        W[j, 1] = V[r, 1] - sy
        W[j, 2] = V[r, 2] - sz
    nx = ny = nz = 0.0
    big2 = 0.0
    for j in range(k):
        i = j + 1 if j + 1 < k else 0  # no integer division in the loops
        ax, ay, az = W[j, 0], W[j, 1], W[j, 2]
        bx, by, bz = W[i, 0], W[i, 1], W[i, 2]
        Nf[j, 0] = ay * bz - az * by
        Nf[j, 1] = az * bx - ax * bz
        Nf[j, 2] = ax * by - ay * bx
        nx += Nf[j, 0]
        ny += Nf[j, 1]
        nz += Nf[j, 2]
        la = ax * ax + ay * ay + az * az
        lb = bx * bx + by * by + bz * bz
        lc = (bx - ax) ** 2 + (by - ay) ** 2 + (bz - az) ** 2
        base2[j] = lc
        M[j] = 2.0 * max(la, max(lb, lc))
        big2 = max(big2, max(la, lc))
    return nx, ny, nz, big2


@nb.njit(nogil=True)
def _mark_flat_edges(Nf, M, edge_done, k):
    # the edge between faces j - 1 and j: normals certainly less than 90 degrees apart
    bound = 2.0 * 48.0 * UNIT
    for j in range(k):
        h = j - 1 if j > 0 else k - 1
        x = Nf[h, 0] * Nf[j, 0] + Nf[h, 1] * Nf[j, 1] + Nf[h, 2] * Nf[j, 2]
        edge_done[j] = x > bound * M[h] * M[j]


@nb.njit(nogil=True)
def _fan_heights(Nf, base2, nx, ny, nz, k):
    # the fan's unit normal n (from the sum of the faces'), every face within acos(1/4)
    # of it, the least (height * cos beta)^2 and the least squared face normal;
    # (False, ...) when a face turns too far from n
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if not nn > 0.0:
        return False, nx, ny, nz, 0.0, 0.0
    rn = 1.0 / nn
    nx, ny, nz = nx * rn, ny * rn, nz * rn
    # least (height * cos beta)^2 = d^2 / base2, kept as a fraction (no division a face)
    h2_num, h2_den = 1.0, 0.0
    a2_min = math.inf
    for j in range(k):
        a2 = Nf[j, 0] ** 2 + Nf[j, 1] ** 2 + Nf[j, 2] ** 2
        d = Nf[j, 0] * nx + Nf[j, 1] * ny + Nf[j, 2] * nz
        if not (d > 0.0 and 16.0 * d * d >= a2):  # cos(beta) >= 1/4
            return False, nx, ny, nz, 0.0, 0.0
        if d * d * h2_den < h2_num * base2[j]:
            h2_num, h2_den = d * d, base2[j]
        a2_min = min(a2_min, a2)
    h2_min = h2_num / h2_den
    return True, nx, ny, nz, h2_min, a2_min


@nb.njit(nogil=True)
def _fan_wedges(W, nx, ny, nz, k):
    # seen on the tangent plane, the ring turns once about s, each wedge certainly
    # opening: (True, least sin^2 of a wedge), else (False, 0)
    # tangent basis: t1 along the first ring vertex, t2 = n x t1
    wx, wy, wz = W[0, 0], W[0, 1], W[0, 2]
    d = wx * nx + wy * ny + wz * nz
    t1x, t1y, t1z = wx - d * nx, wy - d * ny, wz - d * nz
    tl = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    if not 16.0 * tl * tl > wx * wx + wy * wy + wz * wz:
        return False, 0.0
    rt = 1.0 / tl
    t1x, t1y, t1z = t1x * rt, t1y * rt, t1z * rt
    t2x, t2y, t2z = ny * t1z - nz * t1y, nz * t1x - nx * t1z, nx * t1y - ny * t1x
    sin2_num, sin2_den = 1.0, 1.0  # least sin^2 of a wedge, as a fraction
    xp, yp = tl, 0.0
    lp2 = tl * tl
    for j in range(1, k + 1):
        if j < k:
            x = W[j, 0] * t1x + W[j, 1] * t1y + W[j, 2] * t1z
            y = W[j, 0] * t2x + W[j, 1] * t2y + W[j, 2] * t2z
            l2 = x * x + y * y
            if x > 0.0 and not y * y > 1e-18 * l2:  # too near the first ray to count turns
                return False, 0.0
            if yp < 0.0 and y > 0.0:  # wound round a second time
                return False, 0.0
        else:
            x, y, l2 = tl, 0.0, tl * tl
        cr = xp * y - yp * x
        if not (cr > 0.0 and cr * cr > 1e-12 * lp2 * l2):
            return False, 0.0
        if xp * x + yp * y > 0.0 and cr * cr * sin2_den < sin2_num * (lp2 * l2):
            sin2_num, sin2_den = cr * cr, lp2 * l2
        xp, yp, lp2 = x, y, l2
    sin2_min = sin2_num / sin2_den
    return True, sin2_min


@nb.njit(nogil=True)
def _fan_room(big, big2, L3, a2_min, h2_min, sin2_min):
    # the room between the fan's wedges and what libigl's ray and parallel branches may
    # be off by, as distances (docs/self_intersections.md)
    a_min = math.sqrt(a2_min)
    h_min = math.sqrt(h2_min)
    e_uv = 1e4 * UNIT * L3 / EPS_VERTEX
    rho_ray = 4.0 * big * (EPS_VERTEX + e_uv)
    e_flat = 1e4 * UNIT * big2 * big2 / a2_min + 1e3 * UNIT * (1.0 + 4.0 * big2 / a_min)
    rho_flat = (2.0 * EPS_VERTEX + 4.0 * EPS_VERTEX / a_min + 400.0 * UNIT * L3 / a_min
                + 2.0 * big * e_flat)
    slack = 8.0 * (EPS_VERTEX + e_uv) * big / h_min
    room = (math.sqrt(sin2_min) - slack) * h_min
    return room, rho_ray, rho_flat


@nb.njit(nogil=True)
def _off_planes(W, Nf, L3, k):
    # libigl's parallel branch must report nothing: it needs the start of the
    # outer edge (ring[j], the corner after s) within 1e-14 of the other face's plane,
    # |n . (S - T0)| < 1e-14 |n|; certainly not when every ring vertex is farther from
    # the plane of every face not next to it (our value and libigl's each within
    # 192 u L^3 of the exact one, norms within a relative 1e-12)
    near = 400.0 * UNIT * L3 + 1e-300
    for q in range(k):
        nk = math.sqrt(Nf[q, 0] ** 2 + Nf[q, 1] ** 2 + Nf[q, 2] ** 2)
        lim = EPS_VERTEX * nk * (1.0 + 1e-12) + near
        for j in range(k):
            if j == q or j == (q + 1 if q + 1 < k else 0) or j == (q - 1 if q > 0 else k - 1):
                continue
            if not abs(Nf[q, 0] * W[j, 0] + Nf[q, 1] * W[j, 1] + Nf[q, 2] * W[j, 2]) > lim:
                return False
    return True


@nb.njit(nogil=True, inline="always")  # a call passes every array field: ~25 % of the pass
def fan_certificate(V, s, ring, edge_done, W, Nf, M, base2):
    """Certify the fan around ``s``: True when no two non-consecutive faces can meet for libigl.

    Face ``j`` of the fan is ``(s, ring[j], ring[j + 1])`` (cyclic, the faces'
    orientation).  Also marks ``edge_done[j]`` when faces ``j - 1`` and ``j`` (sharing
    the edge ``s, ring[j]``) have normals certainly less than 90 degrees apart, which
    libigl's shared-edge test cannot report.  ``W``, ``Nf`` (k, 3), ``M``, ``base2``
    (k,) are scratch.  See ``docs/self_intersections.md``.
    """
    k = ring.shape[0]
    nx, ny, nz, big2 = _fan_faces(V, s, ring, W, Nf, M, base2, k)
    _mark_flat_edges(Nf, M, edge_done, k)
    if k < 4:  # every pair of faces shares an edge: no vertex pair here
        return True
    good, nx, ny, nz, h2_min, a2_min = _fan_heights(Nf, base2, nx, ny, nz, k)
    if not good:
        return False
    good, sin2_min = _fan_wedges(W, nx, ny, nz, k)
    if not good:
        return False
    # libigl's tolerances and rounding, as distances (docs/self_intersections.md)
    big = math.sqrt(big2)
    L3 = big * big2
    if 16.0 * 48.0 * UNIT * 8.0 * L3 > 0.5 * EPS_VERTEX:
        return False
    room, rho_ray, rho_flat = _fan_room(big, big2, L3, a2_min, h2_min, sin2_min)
    if not room > 4.0 * rho_ray:
        return False
    if room > 4.0 * rho_flat:
        return True
    return _off_planes(W, Nf, L3, k)


@nb.njit(nogil=True)
def _atan2_upper(y, x):
    # the angle of (x, y), y > 0, within 0.002 rad (a polynomial atan on [0, 1])
    ax, ay = abs(x), y
    if ax >= ay:
        r = ay / ax
        a = 0.25 * math.pi * r - r * (r - 1.0) * (0.2447 + 0.0663 * r)
    else:
        r = ax / ay
        a = 0.5 * math.pi - (0.25 * math.pi * r - r * (r - 1.0) * (0.2447 + 0.0663 * r))
    if x < 0.0:
        a = math.pi - a
    return a


#: Largest error (rad) of :func:`_atan2_upper` taken into account (0.0015 measured).
ATAN_ERROR = 0.002


@nb.njit(nogil=True)
def _cross_dot(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2):
    # d . (x - 0) x (y - 0), with x, y rounded differences, and a bound on its
    # rounding; the bound is the same for -d
    cx, cy, cz = x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0
    pm = max(abs(x1 * y2) + abs(x2 * y1),
             max(abs(x2 * y0) + abs(x0 * y2), abs(x0 * y1) + abs(x1 * y0)))
    s = dx * cx + dy * cy + dz * cz
    e = 16.0 * UNIT * pm * d1 + 6.0 * UNIT * (abs(dx * cx) + abs(dy * cy) + abs(dz * cz))
    return s, e


@nb.njit(nogil=True)
def _cross_dot_sign(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2):
    # certainly d . (x - 0) x (y - 0) > 0 (the value and True), or not
    s, e = _cross_dot(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2)
    return s, s > e


@nb.njit(nogil=True)
def _o3_along(dx, dy, dz, d1, P, Q, R):
    # sign of d . (Q - P) x (R - P): the orientation of P, Q, R seen along d (9: uncertain)
    s, e = _cross_dot(dx, dy, dz, d1, Q[0] - P[0], Q[1] - P[1], Q[2] - P[2],
                      R[0] - P[0], R[1] - P[1], R[2] - P[2])
    if s > e:
        return 1
    if -s > e:  # along -d: the value -s, the same bound
        return -1
    return UNKNOWN_SIGN


@nb.njit(nogil=True)
def _dot_along(dx, dy, dz, dd, a0, a1, a2, b0, b1, b2):
    # a . b of the components normal to d, and a bound on its rounding (a, b rounded
    # differences, whose own error is covered by the factor)
    s = a0 * b0 + a1 * b1 + a2 * b2 - (a0 * dx + a1 * dy + a2 * dz) * (b0 * dx + b1 * dy
                                                                       + b2 * dz) / dd
    e = 64.0 * UNIT * (abs(a0) + abs(a1) + abs(a2)) * (abs(b0) + abs(b1) + abs(b2))
    return s, e


@nb.njit(nogil=True)
def _pt3(V, idx, t):
    w = idx[t]
    return (V[w, 0], V[w, 1], V[w, 2])


@nb.njit(nogil=True)
def _segments_apart(dx, dy, dz, d1, dd, P, Q, R, S):
    # seen along d, segments PQ and RS certainly share no point: one lies strictly on
    # one side of the other's line, or beyond an end of it along its direction
    u = _o3_along(dx, dy, dz, d1, P, Q, R)
    if u != UNKNOWN_SIGN and u != 0 and u == _o3_along(dx, dy, dz, d1, P, Q, S):
        return True
    u = _o3_along(dx, dy, dz, d1, R, S, P)
    if u != UNKNOWN_SIGN and u != 0 and u == _o3_along(dx, dy, dz, d1, R, S, Q):
        return True
    for side in range(2):
        A, B, C, D = (P, Q, R, S) if side == 0 else (R, S, P, Q)
        a0, a1, a2 = B[0] - A[0], B[1] - A[1], B[2] - A[2]
        L, eL = _dot_along(dx, dy, dz, dd, a0, a1, a2, a0, a1, a2)
        tc, ec = _dot_along(dx, dy, dz, dd, C[0] - A[0], C[1] - A[1], C[2] - A[2], a0, a1, a2)
        td, ed = _dot_along(dx, dy, dz, dd, D[0] - A[0], D[1] - A[1], D[2] - A[2], a0, a1, a2)
        if (tc < -ec and td < -ed) or (tc > L + eL + ec and td > L + eL + ed):
            return True
    return False


@nb.njit(cache=True, nogil=True)
def _loop_simple(V, dx, dy, dz, b_idx, a, b, X, Y):  # noqa: C901 - every pair of edges
    """True when the loop ``b_idx[a:b]`` seen along ``d`` is certainly a simple polygon.

    Non-adjacent edges are certainly apart (:func:`_segments_apart`); adjacent edges
    certainly do not fold back onto each other (their points are not collinear, or
    the second goes on forward).  Edges whose boxes in approximate in-plane
    coordinates are apart by more than those coordinates' error are skipped: the edges
    are swept in the order of their boxes' lower ``X`` bound, so only the pairs whose
    ``X`` ranges overlap are looked at.  ``X``, ``Y`` are scratch of at least
    ``2 (b - a)``.
    """
    k = b - a
    d1 = abs(dx) + abs(dy) + abs(dz)
    dd = dx * dx + dy * dy + dz * dz
    # in-plane basis (approximate: only used to skip far edges, with a margin)
    if abs(dx) <= abs(dy) and abs(dx) <= abs(dz):
        ex, ey, ez = 0.0, -dz, dy
    elif abs(dy) <= abs(dz):
        ex, ey, ez = dz, 0.0, -dx
    else:
        ex, ey, ez = -dy, dx, 0.0
    fx, fy, fz = dy * ez - dz * ey, dz * ex - dx * ez, dx * ey - dy * ex
    re = 1.0 / math.sqrt(ex * ex + ey * ey + ez * ez)
    rf = 1.0 / math.sqrt(fx * fx + fy * fy + fz * fz)
    big = 0.0
    for t in range(k):
        w = b_idx[a + t]
        X[t] = (V[w, 0] * ex + V[w, 1] * ey + V[w, 2] * ez) * re
        Y[t] = (V[w, 0] * fx + V[w, 1] * fy + V[w, 2] * fz) * rf
        big = max(big, max(abs(V[w, 0]), max(abs(V[w, 1]), abs(V[w, 2]))))
    tol = 1e-12 * big + 1e-300
    # each edge's box (edge t from vertex t to t + 1): lower bounds at t, upper at k + t
    x_first, y_first = X[0], Y[0]
    for t in range(k):
        xn, yn = (X[t + 1], Y[t + 1]) if t + 1 < k else (x_first, y_first)
        xt, yt = X[t], Y[t]
        X[t], X[k + t] = min(xt, xn) - tol, max(xt, xn) + tol
        Y[t], Y[k + t] = min(yt, yn) - tol, max(yt, yn) + tol
    for s in range(k):
        s1 = s + 1 if s + 1 < k else 0
        s2 = s1 + 1 if s1 + 1 < k else 0
        P = _pt3(V, b_idx, a + s)
        Q = _pt3(V, b_idx, a + s1)
        R = _pt3(V, b_idx, a + s2)
        o = _o3_along(dx, dy, dz, d1, P, Q, R)
        if o == UNKNOWN_SIGN or o == 0:
            fwd, e = _dot_along(dx, dy, dz, dd, Q[0] - P[0], Q[1] - P[1], Q[2] - P[2],
                                R[0] - Q[0], R[1] - Q[1], R[2] - Q[2])
            if not fwd > e:
                return False
    # pairs of edges whose boxes meet: a sweep along X over the edges sorted by their
    # lower X bound (insertion sort: loops are short); both boxes carry the margin, so
    # boxes apart are apart by more than 2 tol
    by_x = np.empty(k, np.int64)
    for t in range(k):
        j = t
        while j > 0 and X[by_x[j - 1]] > X[t]:
            by_x[j] = by_x[j - 1]
            j -= 1
        by_x[j] = t
    for u in range(k):
        s = by_x[u]
        x1, y0, y1 = X[k + s], Y[s], Y[k + s]
        for v in range(u + 1, k):
            t = by_x[v]
            if X[t] > x1:
                break
            if (Y[k + t] < y0) | (Y[t] > y1):
                continue
            if t == s + 1 or s == t + 1 or (s == 0 and t == k - 1) or (t == 0 and s == k - 1):
                continue  # adjacent edges share a vertex (checked above)
            s1 = s + 1 if s + 1 < k else 0
            t1 = t + 1 if t + 1 < k else 0
            P = _pt3(V, b_idx, a + s)
            Q = _pt3(V, b_idx, a + s1)
            if not _segments_apart(dx, dy, dz, d1, dd, P, Q, _pt3(V, b_idx, a + t),
                                   _pt3(V, b_idx, a + t1)):
                return False
    return True


@nb.njit(cache=True, nogil=True, parallel=True)
def patch_certificates(V, FN, PD, halo_ok, h_ptr, h_idx, b_ptr, b_idx):
    """For each patch: True when no two faces of its halo sharing no vertex can meet.

    The halo (faces ``h_idx[h_ptr[i]:h_ptr[i + 1]]``, hierarchy positions) is a
    topological disk (``halo_ok``) with boundary loop ``b_idx[b_ptr[i]:b_ptr[i + 1]]``
    (vertices, in the faces' orientation).  Along ``d`` (the sum of the patch's
    normals, ``PD[i, :3]``) every face is certainly positively oriented, ``d . n > 0``, and the
    boundary, seen along ``d``, is certainly a simple polygon: it turns certainly
    counterclockwise about the mean of the patch's face centroids (``PD[i, 3:]``) at
    every edge and once in all, or else :func:`_loop_simple` shows it.  The projection
    along ``d`` is then one to one on the disk, so two closed triangles without a
    common vertex are disjoint (``docs/self_intersections.md``).
    """
    npch = halo_ok.shape[0]
    cert = np.zeros(npch, np.bool_)
    for i in nb.prange(npch):
        if not halo_ok[i]:
            continue
        dx, dy, dz = PD[i, 0], PD[i, 1], PD[i, 2]
        d1 = abs(dx) + abs(dy) + abs(dz)
        dd = dx * dx + dy * dy + dz * dz
        if not dd > 0.0:
            continue
        good = True
        for t in range(h_ptr[i], h_ptr[i + 1]):
            q = h_idx[t]
            nx, ny, nz = FN[q, 0], FN[q, 1], FN[q, 2]
            s = dx * nx + dy * ny + dz * nz
            e = (16.0 * UNIT * FN[q, 3] * d1
                 + 6.0 * UNIT * (abs(dx * nx) + abs(dy * ny) + abs(dz * nz)))
            if not s > e:
                good = False
                break
        if not good:
            continue
        cx, cy, cz = PD[i, 3], PD[i, 4], PD[i, 5]
        a, b = b_ptr[i], b_ptr[i + 1]
        dn = math.sqrt(dd)
        turn = 0.0
        star = True
        w = b_idx[b - 1]
        x0, x1, x2 = V[w, 0] - cx, V[w, 1] - cy, V[w, 2] - cz
        for t in range(a, b):
            w = b_idx[t]
            y0, y1, y2 = V[w, 0] - cx, V[w, 1] - cy, V[w, 2] - cz
            s, sure = _cross_dot_sign(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2)
            if not sure:
                star = False
                break
            # the turn atan2(s / |d|, x . y - (x . d)(y . d) / |d|^2), both arguments
            # scaled by |d|^3
            dot = ((x0 * y0 + x1 * y1 + x2 * y2) * dd
                   - (x0 * dx + x1 * dy + x2 * dz) * (y0 * dx + y1 * dy + y2 * dz))
            turn += _atan2_upper(s * dn, dot)
            x0, x1, x2 = y0, y1, y2
        if star and abs(turn - 2.0 * math.pi) < 0.5 * math.pi:
            cert[i] = True
        else:
            X = np.empty(2 * (b - a))
            Y = np.empty(2 * (b - a))
            cert[i] = _loop_simple(V, dx, dy, dz, b_idx, a, b, X, Y)
    return cert
