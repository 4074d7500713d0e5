"""Exact decision of faces sharing no vertex: filtered predicates, libigl's triangle test.

Compiled kernels of :mod:`undulate.mesh.intersect.pairs` (plain arrays in and out).
Shewchuk's ``orient3d`` and ``orient2d`` behind his static filter, :data:`UNKNOWN_SIGN`
when the floating-point value cannot be trusted; on those signs, Guigue and Devillers'
test of two closed triangles as libigl writes it (``predicates::triangle_triangle_intersect``,
libigl 2.6) in three-valued (Kleene) logic, ``FALSE``, ``TRUE`` or ``UNKNOWN``; and a
separating-axis certificate for the pairs the signs leave undecided (:func:`far_pair`).
An ``UNKNOWN`` pair is handed back for libigl to decide.
"""

import math

import numba as nb

#: Unit roundoff of float64.
UNIT = 2.0**-53
#: Kleene values.
FALSE, UNKNOWN, TRUE = 0, 1, 2
#: Shewchuk's filter constants for orient3d / orient2d (``predicates.c``).
O3D_BOUND = (7.0 + 56.0 * UNIT) * UNIT
O2D_BOUND = (3.0 + 16.0 * UNIT) * UNIT
#: The sign of a filtered predicate whose floating-point value cannot be trusted.
UNKNOWN_SIGN = 9


@nb.njit(nogil=True)
def orient3d_sign(a, b, c, d):
    """Sign of Shewchuk's ``orient3d(a, b, c, d)``, or ``UNKNOWN_SIGN`` (points as 3-tuples)."""
    adx, bdx, cdx = a[0] - d[0], b[0] - d[0], c[0] - d[0]
    ady, bdy, cdy = a[1] - d[1], b[1] - d[1], c[1] - d[1]
    adz, bdz, cdz = a[2] - d[2], b[2] - d[2], c[2] - d[2]
    bdxcdy = bdx * cdy
    cdxbdy = cdx * bdy
    cdxady = cdx * ady
    adxcdy = adx * cdy
    adxbdy = adx * bdy
    bdxady = bdx * ady
    det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady)
    perm = ((abs(bdxcdy) + abs(cdxbdy)) * abs(adz) + (abs(cdxady) + abs(adxcdy)) * abs(bdz)
            + (abs(adxbdy) + abs(bdxady)) * abs(cdz))
    bound = O3D_BOUND * perm
    if det > bound:
        return 1
    if -det > bound:
        return -1
    if perm == 0.0:
        return 0
    return UNKNOWN_SIGN


@nb.njit(nogil=True)
def orient2d_sign(a, b, c):
    """Sign of Shewchuk's ``orient2d(a, b, c)``, or ``UNKNOWN_SIGN`` (points as 2-tuples)."""
    detleft = (a[0] - c[0]) * (b[1] - c[1])
    detright = (a[1] - c[1]) * (b[0] - c[0])
    det = detleft - detright
    if detleft > 0.0:
        if detright <= 0.0:
            return 1 if det > 0.0 else (-1 if det < 0.0 else 0)
        detsum = detleft + detright
    elif detleft < 0.0:
        if detright >= 0.0:
            return 1 if det > 0.0 else (-1 if det < 0.0 else 0)
        detsum = -detleft - detright
    else:
        return 1 if det > 0.0 else (-1 if det < 0.0 else 0)
    bound = O2D_BOUND * detsum
    if det > bound:
        return 1
    if -det > bound:
        return -1
    return UNKNOWN_SIGN


@nb.njit(nogil=True)
def _k_not_positive(s):
    if s == UNKNOWN_SIGN:
        return UNKNOWN
    return FALSE if s == 1 else TRUE


@nb.njit(nogil=True)
def _k_and(a, b):
    return min(a, b)


@nb.njit(nogil=True)
def _check_min_max(p1, q1, r1, p2, q2, r2):
    a = _k_not_positive(orient3d_sign(p2, p1, q1, q2))
    b = _k_not_positive(orient3d_sign(p2, r1, p1, r2))
    return _k_and(a, b)


@nb.njit(nogil=True)
def _ccw_2d(p1, q1, r1, p2, q2, r2):  # noqa: C901 - a transcription of the decision tree
    # returns TRUE / FALSE, or UNKNOWN when a sign it needs is not certain
    o = orient2d_sign
    NEG, POS = -1, 1
    s = o(p2, q2, p1)
    if s == UNKNOWN_SIGN:
        return UNKNOWN
    t = o(q2, r2, p1)
    if t == UNKNOWN_SIGN:
        return UNKNOWN
    if s != NEG:
        if t != NEG:
            w = o(r2, p2, p1)
            if w == UNKNOWN_SIGN:
                return UNKNOWN
            if w != NEG:
                return TRUE
            return _edge_2d(p1, q1, r1, p2, q2, r2)
        w = o(r2, p2, p1)
        if w == UNKNOWN_SIGN:
            return UNKNOWN
        if w != NEG:
            return _edge_2d(p1, q1, r1, r2, p2, q2)
        return _vertex_2d(p1, q1, r1, p2, q2, r2)
    if t != NEG:
        w = o(r2, p2, p1)
        if w == UNKNOWN_SIGN:
            return UNKNOWN
        if w != NEG:
            return _edge_2d(p1, q1, r1, q2, r2, p2)
        return _vertex_2d(p1, q1, r1, q2, r2, p2)
    _ = POS
    return _vertex_2d(p1, q1, r1, r2, p2, q2)


@nb.njit(nogil=True)
def _vertex_2d(P1, Q1, R1, P2, Q2, R2):  # noqa: C901 - a transcription of the decision tree
    o = orient2d_sign
    a = o(R2, P2, Q1)
    if a == UNKNOWN_SIGN:
        return UNKNOWN
    if a != -1:
        b = o(R2, Q2, Q1)
        if b == UNKNOWN_SIGN:
            return UNKNOWN
        if b != 1:
            c = o(P1, P2, Q1)
            if c == UNKNOWN_SIGN:
                return UNKNOWN
            if c == 1:
                d = o(P1, Q2, Q1)
                if d == UNKNOWN_SIGN:
                    return UNKNOWN
                return TRUE if d != 1 else FALSE
            d = o(P1, P2, R1)
            if d == UNKNOWN_SIGN:
                return UNKNOWN
            if d != -1:
                e = o(Q1, R1, P2)
                if e == UNKNOWN_SIGN:
                    return UNKNOWN
                return TRUE if e != -1 else FALSE
            return FALSE
        c = o(P1, Q2, Q1)
        if c == UNKNOWN_SIGN:
            return UNKNOWN
        if c != 1:
            d = o(R2, Q2, R1)
            if d == UNKNOWN_SIGN:
                return UNKNOWN
            if d != 1:
                e = o(Q1, R1, Q2)
                if e == UNKNOWN_SIGN:
                    return UNKNOWN
                return TRUE if e != -1 else FALSE
            return FALSE
        return FALSE
    b = o(R2, P2, R1)
    if b == UNKNOWN_SIGN:
        return UNKNOWN
    if b != -1:
        c = o(Q1, R1, R2)
        if c == UNKNOWN_SIGN:
            return UNKNOWN
        if c != -1:
            d = o(P1, P2, R1)
            if d == UNKNOWN_SIGN:
                return UNKNOWN
            return TRUE if d != -1 else FALSE
        d = o(Q1, R1, Q2)
        if d == UNKNOWN_SIGN:
            return UNKNOWN
        if d != -1:
            e = o(R2, R1, Q2)
            if e == UNKNOWN_SIGN:
                return UNKNOWN
            return TRUE if e != -1 else FALSE
        return FALSE
    return FALSE


@nb.njit(nogil=True)
def _edge_2d(P1, Q1, R1, P2, Q2, R2):  # noqa: C901 - a transcription of the decision tree
    o = orient2d_sign
    a = o(R2, P2, Q1)
    if a == UNKNOWN_SIGN:
        return UNKNOWN
    if a != -1:
        b = o(P1, P2, Q1)
        if b == UNKNOWN_SIGN:
            return UNKNOWN
        if b != -1:
            c = o(P1, Q1, R2)
            if c == UNKNOWN_SIGN:
                return UNKNOWN
            return TRUE if c != -1 else FALSE
        c = o(Q1, R1, P2)
        if c == UNKNOWN_SIGN:
            return UNKNOWN
        if c != -1:
            d = o(R1, P1, P2)
            if d == UNKNOWN_SIGN:
                return UNKNOWN
            return TRUE if d != -1 else FALSE
        return FALSE
    b = o(R2, P2, R1)
    if b == UNKNOWN_SIGN:
        return UNKNOWN
    if b != -1:
        c = o(P1, P2, R1)
        if c == UNKNOWN_SIGN:
            return UNKNOWN
        if c != -1:
            d = o(P1, R1, R2)
            if d == UNKNOWN_SIGN:
                return UNKNOWN
            if d != -1:
                return TRUE
            e = o(Q1, R1, R2)
            if e == UNKNOWN_SIGN:
                return UNKNOWN
            return TRUE if e != -1 else FALSE
        return FALSE
    return FALSE


@nb.njit(nogil=True)
def _overlap_2d(p1, q1, r1, p2, q2, r2):
    a = orient2d_sign(p1, q1, r1)
    b = orient2d_sign(p2, q2, r2)
    if a == UNKNOWN_SIGN or b == UNKNOWN_SIGN:
        return UNKNOWN
    if a == -1:
        if b == -1:
            return _ccw_2d(p1, r1, q1, p2, r2, q2)
        return _ccw_2d(p1, r1, q1, p2, q2, r2)
    if b == -1:
        return _ccw_2d(p1, q1, r1, p2, r2, q2)
    return _ccw_2d(p1, q1, r1, p2, q2, r2)


@nb.njit(nogil=True)
def _certain_greater(a, ea, b, eb):
    # Kleene value of a > b for computed a, b with bounds ea, eb (exact when both 0)
    if ea == 0.0 and eb == 0.0:
        return TRUE if a > b else FALSE
    m = 2.0 * (ea + eb) + 4.0 * UNIT * (abs(a) + abs(b))
    if a - b > m:
        return TRUE
    if a - b < -m:
        return FALSE
    return UNKNOWN


@nb.njit(nogil=True)
def _coplanar(p1, q1, r1, p2, q2, r2):
    ax, ay, az = q1[0] - p1[0], q1[1] - p1[1], q1[2] - p1[2]
    bx, by, bz = r1[0] - p1[0], r1[1] - p1[1], r1[2] - p1[2]
    nx = abs(ay * bz - az * by)
    ny = abs(az * bx - ax * bz)
    nz = abs(ax * by - ay * bx)
    ex = 4.0 * UNIT * (abs(ay) * abs(bz) + abs(az) * abs(by))
    ey = 4.0 * UNIT * (abs(az) * abs(bx) + abs(ax) * abs(bz))
    ez = 4.0 * UNIT * (abs(ax) * abs(by) + abs(ay) * abs(bx))
    x_gt_z = _certain_greater(nx, ex, nz, ez)
    y_gt_x = _certain_greater(ny, ey, nx, ex)  # x >= y is not (y > x)
    y_gt_z = _certain_greater(ny, ey, nz, ez)
    if x_gt_z == UNKNOWN or y_gt_x == UNKNOWN:
        return UNKNOWN
    if x_gt_z == TRUE and y_gt_x == FALSE:  # project onto yz
        return _overlap_2d((q1[2], q1[1]), (p1[2], p1[1]), (r1[2], r1[1]),
                           (q2[2], q2[1]), (p2[2], p2[1]), (r2[2], r2[1]))
    if y_gt_z == UNKNOWN:
        return UNKNOWN
    x_gt_y = _certain_greater(nx, ex, ny, ey)  # y >= x is not (x > y)
    if x_gt_y == UNKNOWN:
        return UNKNOWN
    if y_gt_z == TRUE and x_gt_y == FALSE:  # project onto xz
        return _overlap_2d((q1[0], q1[2]), (p1[0], p1[2]), (r1[0], r1[2]),
                           (q2[0], q2[2]), (p2[0], p2[2]), (r2[0], r2[2]))
    return _overlap_2d((p1[0], p1[1]), (q1[0], q1[1]), (r1[0], r1[1]),
                       (p2[0], p2[1]), (q2[0], q2[1]), (r2[0], r2[1]))


@nb.njit(nogil=True)
def _tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2):  # noqa: C901 - decision tree
    POS, NEG = 1, -1
    if dp2 == POS:
        if dq2 == POS:
            return _check_min_max(p1, r1, q1, r2, p2, q2)
        if dr2 == POS:
            return _check_min_max(p1, r1, q1, q2, r2, p2)
        return _check_min_max(p1, q1, r1, p2, q2, r2)
    if dp2 == NEG:
        if dq2 == NEG:
            return _check_min_max(p1, q1, r1, r2, p2, q2)
        if dr2 == NEG:
            return _check_min_max(p1, q1, r1, q2, r2, p2)
        return _check_min_max(p1, r1, q1, p2, q2, r2)
    if dq2 == NEG:
        if dr2 == POS or dr2 == 0:
            return _check_min_max(p1, r1, q1, q2, r2, p2)
        return _check_min_max(p1, q1, r1, p2, q2, r2)
    if dq2 == POS:
        if dr2 == POS:
            return _check_min_max(p1, r1, q1, p2, q2, r2)
        return _check_min_max(p1, q1, r1, q2, r2, p2)
    if dr2 == POS:
        return _check_min_max(p1, q1, r1, r2, p2, q2)
    if dr2 == NEG:
        return _check_min_max(p1, r1, q1, r2, p2, q2)
    return _coplanar(p1, q1, r1, p2, q2, r2)


@nb.njit(nogil=True)
def _same_strict(a, b, c):
    return (a == 1 and b == 1 and c == 1) or (a == -1 and b == -1 and c == -1)


@nb.njit(nogil=True)
def guigue_devillers(p1, q1, r1, p2, q2, r2):  # noqa: C901 - decision tree
    """Libigl's exact triangle-triangle test on filtered signs: TRUE, FALSE or UNKNOWN."""
    dp1 = orient3d_sign(p2, q2, r2, p1)
    dq1 = orient3d_sign(p2, q2, r2, q1)
    dr1 = orient3d_sign(p2, q2, r2, r1)
    if _same_strict(dp1, dq1, dr1):
        return FALSE
    if dp1 == UNKNOWN_SIGN or dq1 == UNKNOWN_SIGN or dr1 == UNKNOWN_SIGN:
        return UNKNOWN
    dp2 = orient3d_sign(p1, q1, r1, p2)
    dq2 = orient3d_sign(p1, q1, r1, q2)
    dr2 = orient3d_sign(p1, q1, r1, r2)
    if _same_strict(dp2, dq2, dr2):
        return FALSE
    if dp2 == UNKNOWN_SIGN or dq2 == UNKNOWN_SIGN or dr2 == UNKNOWN_SIGN:
        return UNKNOWN
    POS, NEG = 1, -1
    if dp1 == POS:
        if dq1 == POS:
            return _tri_tri_3d(r1, p1, q1, p2, r2, q2, dp2, dr2, dq2)
        if dr1 == POS:
            return _tri_tri_3d(q1, r1, p1, p2, r2, q2, dp2, dr2, dq2)
        return _tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2)
    if dp1 == NEG:
        if dq1 == NEG:
            return _tri_tri_3d(r1, p1, q1, p2, q2, r2, dp2, dq2, dr2)
        if dr1 == NEG:
            return _tri_tri_3d(q1, r1, p1, p2, q2, r2, dp2, dq2, dr2)
        return _tri_tri_3d(p1, q1, r1, p2, r2, q2, dp2, dr2, dq2)
    if dq1 == NEG:
        if dr1 == POS or dr1 == 0:
            return _tri_tri_3d(q1, r1, p1, p2, r2, q2, dp2, dr2, dq2)
        return _tri_tri_3d(p1, q1, r1, p2, q2, r2, dp2, dq2, dr2)
    if dq1 == POS:
        if dr1 == POS:
            return _tri_tri_3d(p1, q1, r1, p2, r2, q2, dp2, dr2, dq2)
        return _tri_tri_3d(q1, r1, p1, p2, q2, r2, dp2, dq2, dr2)
    if dr1 == POS:
        return _tri_tri_3d(r1, p1, q1, p2, q2, r2, dp2, dq2, dr2)
    if dr1 == NEG:
        return _tri_tri_3d(r1, p1, q1, p2, r2, q2, dp2, dr2, dq2)
    return _coplanar(p1, q1, r1, p2, q2, r2)


@nb.njit(nogil=True)
def _axis_separates(ax, ay, az, A0, A1, A2, B0, B1, B2):
    # projections onto (ax, ay, az) relative to A0, each within its rounding bound
    lo_a, hi_a, lo_b, hi_b = math.inf, -math.inf, math.inf, -math.inf
    for k in range(6):
        P = A0 if k == 0 else (A1 if k == 1 else (A2 if k == 2 else
                                                  (B0 if k == 3 else (B1 if k == 4 else B2))))
        dx, dy, dz = P[0] - A0[0], P[1] - A0[1], P[2] - A0[2]
        s = ax * dx + ay * dy + az * dz
        e = 8.0 * UNIT * (abs(ax) * abs(dx) + abs(ay) * abs(dy) + abs(az) * abs(dz))
        if k < 3:
            lo_a = min(lo_a, s - e)
            hi_a = max(hi_a, s + e)
        else:
            lo_b = min(lo_b, s - e)
            hi_b = max(hi_b, s + e)
    return hi_a < lo_b or hi_b < lo_a


@nb.njit(nogil=True)
def _certainly_nondegenerate(P0, P1, P2):
    ax, ay, az = P1[0] - P0[0], P1[1] - P0[1], P1[2] - P0[2]
    bx, by, bz = P2[0] - P0[0], P2[1] - P0[1], P2[2] - P0[2]
    n = (abs(ay * bz - az * by) - 8.0 * UNIT * (abs(ay * bz) + abs(az * by)),
         abs(az * bx - ax * bz) - 8.0 * UNIT * (abs(az * bx) + abs(ax * bz)),
         abs(ax * by - ay * bx) - 8.0 * UNIT * (abs(ax * by) + abs(ay * bx)))
    return n[0] > 0.0 or n[1] > 0.0 or n[2] > 0.0


@nb.njit(nogil=True)
def separated(A0, A1, A2, B0, B1, B2):
    """True when a separating axis (either normal, or an in-plane edge normal) is certain.

    Only used on triangles of certainly nonzero area, for which libigl's exact test
    is the geometric one.
    """
    if not (_certainly_nondegenerate(A0, A1, A2) and _certainly_nondegenerate(B0, B1, B2)):
        return False
    for tri in range(2):
        P0, P1, P2 = (A0, A1, A2) if tri == 0 else (B0, B1, B2)
        ax, ay, az = P1[0] - P0[0], P1[1] - P0[1], P1[2] - P0[2]
        bx, by, bz = P2[0] - P0[0], P2[1] - P0[1], P2[2] - P0[2]
        nx, ny, nz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        if _axis_separates(nx, ny, nz, A0, A1, A2, B0, B1, B2):
            return True
        for k in range(3):
            S = P0 if k == 0 else (P1 if k == 1 else P2)
            E = P1 if k == 0 else (P2 if k == 1 else P0)
            ex, ey, ez = E[0] - S[0], E[1] - S[1], E[2] - S[2]
            mx, my, mz = ny * ez - nz * ey, nz * ex - nx * ez, nx * ey - ny * ex
            if _axis_separates(mx, my, mz, A0, A1, A2, B0, B1, B2):
                return True
    return False


@nb.njit(nogil=True)
def point(V, i):
    """Vertex ``i`` of ``V`` (n, 3) as a 3-tuple."""
    return (V[i, 0], V[i, 1], V[i, 2])


@nb.njit(nogil=True)
def far_pair(V, F, i1, i2):
    """Decision for faces ``F[i1]``, ``F[i2]`` sharing no vertex (``i1`` the smaller face)."""
    p1, q1, r1 = point(V, F[i2, 0]), point(V, F[i2, 1]), point(V, F[i2, 2])
    p2, q2, r2 = point(V, F[i1, 0]), point(V, F[i1, 1]), point(V, F[i1, 2])
    k = guigue_devillers(p1, q1, r1, p2, q2, r2)
    if k == UNKNOWN and separated(p1, q1, r1, p2, q2, r2):
        return FALSE
    return k
