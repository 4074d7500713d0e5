"""Compiled kernels of :mod:`undulate.mesh.intersect.pairs` (plain arrays in and out).

The pair set to reproduce is libigl's ``igl.predicates.find_self_intersections(V, F)``
(libigl 2.6, ``find_intersections.cpp``): for every pair ``f1 < f2`` of faces whose
closed bounding boxes overlap,

- faces sharing an edge (in either direction) intersect when the angle between their
  normals is at least ``pi - 1e-8`` (``triangle_triangle_intersect_shared_edge``);
- faces sharing one vertex intersect when the edge of one opposite the shared vertex
  pierces the other, by a Moller-Trumbore ray test with tolerance ``1e-14`` and a
  barycentric test in the plane when the edge is parallel
  (``triangle_triangle_intersect_shared_vertex``);
- other faces intersect when their closed triangles meet, by Guigue and Devillers'
  test on Shewchuk's exact ``orient3d`` / ``orient2d``
  (``predicates::triangle_triangle_intersect``).

Here every one of those tests is evaluated in floating point together with a bound on
its rounding error, in three-valued (Kleene) logic: ``FALSE``, ``TRUE`` or ``UNKNOWN``
when a comparison falls within the bound of its threshold.  An ``UNKNOWN`` pair is
handed back for libigl to decide; every other pair is decided exactly as libigl
decides it.  Two certificates settle most pairs without the full test (see
``docs/self_intersections.md``): a fan certificate per vertex (the faces around it
project onto its tangent plane as disjoint wedges, far enough apart that neither
libigl's tolerances nor its rounding can make two of them meet) and, for faces
sharing an edge, normals less than 90 degrees apart.  Faces sharing no vertex are
found by a bounding-volume hierarchy over the faces in a fixed (Morton) order,
refitted at every frame.

Kernels:

- :func:`leaf_boxes`: face boxes in hierarchy order, by leaf;
- :func:`vertex_flags` (with :func:`fan_certificate`): the decision for every pair
  of faces sharing one vertex, and the fan edges settled on the way;
- :func:`edge_flags`: the decision for every other pair of faces sharing an edge;
- :func:`refit`, :func:`tasks`, :func:`far_pairs`: the hierarchy and the pairs of
  faces sharing no vertex;
- :func:`plan_vertex_faces`, :func:`plan_fans`, :func:`plan_edge_pairs`,
  :func:`plan_edge_slots`, :func:`morton_codes`, :func:`decode_slots`: topology
  prepared once per mesh, and slot decoding;
- the elementwise emulations (:data:`vertex_pair_np` / :data:`vertex_pair_nb`,
  :data:`edge_pair_np` / :data:`edge_pair_nb`), written once and run both on numpy
  arrays (the reference) and compiled on scalars.
"""

import math

import numba as nb
import numpy as np

#: Unit roundoff of float64.
UNIT = 2.0**-53
#: libigl's tolerance in the shared-vertex test (``find_intersections.cpp``).
EPS_VERTEX = 1e-14
#: libigl's tolerance on the dihedral angle in the shared-edge test.
EPS_EDGE = 1e-8
#: Kleene values.
FALSE, UNKNOWN, TRUE = 0, 1, 2
#: Shewchuk's filter constants for orient3d / orient2d (``predicates.c``).
O3D_BOUND = (7.0 + 56.0 * UNIT) * UNIT
O2D_BOUND = (3.0 + 16.0 * UNIT) * UNIT
#: Largest number of faces in a patch (a leaf of the hierarchy; bits of an int64 mask).
PATCH = 63
#: Vertex rings of faces around a patch in its halo.
HALO_RINGS = 2
#: Longest boundary loop of a halo that is certified.
MAX_LOOP = 512
#: Result slots per traversal task before it is re-run alone.
TASK_CAP = 256


# ---------------------------------------------------------------------------
# Elementwise emulations of libigl's floating-point tests.  Written once with
# operators and numpy ufuncs only, so that the same source runs on numpy arrays
# (the reference) and, compiled, on scalars.  Points are 3-tuples.


def _emulation(jit):  # noqa: C901 - one closure per test, built for numpy or numba
    U = UNIT

    def margin(e, thr):
        # both evaluations (ours, libigl's) lie within e of the exact value; a
        # nonzero e also covers the rounding of thr +- margin; e == 0 means exact.
        return 2.0 * e + 4.0 * U * np.abs(thr) * (e != 0)

    margin = jit(margin)

    def gt(x, e, thr):
        m = margin(e, thr)
        t = (x > thr + m) * 1
        f = ((x < thr - m) | ((m == 0) & (x <= thr))) * 1
        return 2 * t + (1 - t - f)

    def ge(x, e, thr):
        m = margin(e, thr)
        t = ((x > thr + m) | ((m == 0) & (x >= thr))) * 1
        f = (x < thr - m) * 1
        return 2 * t + (1 - t - f)

    def lt(x, e, thr):
        return gt(-x, e, -thr)

    def le(x, e, thr):
        return ge(-x, e, -thr)

    def k_if(c, a, b):
        same = (a == b) * 1
        return (c == 2) * a + (c == 0) * b + (c == 1) * (a * same + (1 - same))

    def quotient(n, en, d, ed):
        # n / d and its bound, given bounds en, ed on n and d (inf when d may vanish)
        q = n / d
        room = np.abs(d) - ed
        room = room * (room > 0)
        eq = (en + np.abs(q) * ed) / room + 4.0 * U * np.abs(q)
        return q, eq

    gt, ge, lt, le, k_if, quotient = (jit(gt), jit(ge), jit(lt), jit(le), jit(k_if),
                                      jit(quotient))

    def opposite_signs(a, ea, b, eb):
        # libigl's open_interval_contains_zero: false at an exact zero, else signs differ
        zero = (((ea == 0) & (a == 0)) | ((eb == 0) & (b == 0))) * 1
        ap = (a > 2.0 * ea) * 1
        an = (a < -2.0 * ea) * 1
        bp = (b > 2.0 * eb) * 1
        bn = (b < -2.0 * eb) * 1
        known = (ap + an) * (bp + bn)
        differ = ap * bn + an * bp
        return 2 * known * differ + (1 - known) * (1 - zero)

    def bary(P, A, B, C):
        # libigl's bary lambda: (u, v) of P's projection in triangle A, B, C
        v0x, v0y, v0z = B[0] - A[0], B[1] - A[1], B[2] - A[2]
        v1x, v1y, v1z = C[0] - A[0], C[1] - A[1], C[2] - A[2]
        v2x, v2y, v2z = P[0] - A[0], P[1] - A[1], P[2] - A[2]
        d00 = v0x * v0x + v0y * v0y + v0z * v0z
        d01 = v0x * v1x + v0y * v1y + v0z * v1z
        d11 = v1x * v1x + v1y * v1y + v1z * v1z
        d20 = v2x * v0x + v2y * v0y + v2z * v0z
        d21 = v2x * v1x + v2y * v1y + v2z * v1z
        a0 = (np.abs(v0x), np.abs(v0y), np.abs(v0z))
        a1 = (np.abs(v1x), np.abs(v1y), np.abs(v1z))
        a2 = (np.abs(v2x), np.abs(v2y), np.abs(v2z))
        p00 = a0[0] * a0[0] + a0[1] * a0[1] + a0[2] * a0[2]
        p01 = a0[0] * a1[0] + a0[1] * a1[1] + a0[2] * a1[2]
        p11 = a1[0] * a1[0] + a1[1] * a1[1] + a1[2] * a1[2]
        p20 = a2[0] * a0[0] + a2[1] * a0[1] + a2[2] * a0[2]
        p21 = a2[0] * a1[0] + a2[1] * a1[1] + a2[2] * a1[2]
        denom = d00 * d11 - d01 * d01
        e_den = 32.0 * U * (p00 * p11 + p01 * p01)
        nu = d11 * d20 - d01 * d21
        nv = d00 * d21 - d01 * d20
        u, eu = quotient(nu, 32.0 * U * (p11 * p20 + p01 * p21), denom, e_den)
        v, ev = quotient(nv, 32.0 * U * (p00 * p21 + p01 * p20), denom, e_den)
        return u, eu, v, ev

    opposite_signs, bary = jit(opposite_signs), jit(bary)

    def inside_unit(x, ex, y, ey):
        s = x + y
        return np.minimum(np.minimum(ge(x, ex, 0.0), ge(y, ey, 0.0)),
                          le(s, ex + ey + 2.0 * U * np.abs(s), 1.0))

    def in_unit_interval(x, ex):
        return np.minimum(ge(x, ex, 0.0), le(x, ex, 1.0))

    inside_unit, in_unit_interval = jit(inside_unit), jit(in_unit_interval)

    def segment_unit(a0, ea0, a1, ea1, b0, eb0, b1, eb1):
        # libigl's intersect_unit_helper: does segment A-B meet the unit triangle?
        r = np.maximum(inside_unit(a0, ea0, a1, ea1), inside_unit(b0, eb0, b1, eb1))
        # the x axis
        d = a1 - b1
        t, et = quotient(a1, ea1, d, ea1 + eb1 + 2.0 * U * np.abs(d))
        w = b0 - a0
        ew = ea0 + eb0 + 2.0 * U * np.abs(w)
        x = a0 + t * w
        ex = ea0 + np.abs(t) * ew + et * np.abs(w) + 4.0 * U * (np.abs(x) + np.abs(t * w))
        r = np.maximum(r, np.minimum(opposite_signs(a1, ea1, b1, eb1),
                                     in_unit_interval(x, ex)))
        # the y axis
        d = a0 - b0
        t, et = quotient(a0, ea0, d, ea0 + eb0 + 2.0 * U * np.abs(d))
        w = b1 - a1
        ew = ea1 + eb1 + 2.0 * U * np.abs(w)
        y = a1 + t * w
        ey = ea1 + np.abs(t) * ew + et * np.abs(w) + 4.0 * U * (np.abs(y) + np.abs(t * w))
        r = np.maximum(r, np.minimum(opposite_signs(a0, ea0, b0, eb0),
                                     in_unit_interval(y, ey)))
        # the line x + y = 1
        sa = a0 + a1 - 1.0
        esa = ea0 + ea1 + 4.0 * U * (np.abs(a0) + np.abs(a1) + 1.0)
        sb = b0 + b1 - 1.0
        esb = eb0 + eb1 + 4.0 * U * (np.abs(b0) + np.abs(b1) + 1.0)
        num = 1.0 - a0 - a1
        den = b0 - a0 + b1 - a1
        eden = ea0 + ea1 + eb0 + eb1 + 6.0 * U * (np.abs(a0) + np.abs(a1) + np.abs(b0)
                                                  + np.abs(b1))
        t, et = quotient(num, esa, den, eden)
        w = b1 - a1
        ew = ea1 + eb1 + 2.0 * U * np.abs(w)
        y = a1 + t * w
        ey = ea1 + np.abs(t) * ew + et * np.abs(w) + 4.0 * U * (np.abs(y) + np.abs(t * w))
        return np.maximum(r, np.minimum(opposite_signs(sa, esa, sb, esb),
                                        in_unit_interval(y, ey)))

    segment_unit = jit(segment_unit)

    def ray(S, Q, T0, T1, T2):
        # libigl's ray_triangle_intersect(S, Q - S, T, 1e-14) and what
        # triangle_triangle_intersect_shared_vertex makes of it
        eps = EPS_VERTEX
        dx, dy, dz = Q[0] - S[0], Q[1] - S[1], Q[2] - S[2]
        e1x, e1y, e1z = T1[0] - T0[0], T1[1] - T0[1], T1[2] - T0[2]
        e2x, e2y, e2z = T2[0] - T0[0], T2[1] - T0[1], T2[2] - T0[2]
        tx, ty, tz = S[0] - T0[0], S[1] - T0[1], S[2] - T0[2]
        ad = (np.abs(dx), np.abs(dy), np.abs(dz))
        a1 = (np.abs(e1x), np.abs(e1y), np.abs(e1z))
        a2 = (np.abs(e2x), np.abs(e2y), np.abs(e2z))
        at = (np.abs(tx), np.abs(ty), np.abs(tz))
        # pvec = D x e2, det = e1 . pvec
        px, py, pz = dy * e2z - dz * e2y, dz * e2x - dx * e2z, dx * e2y - dy * e2x
        pp = (ad[1] * a2[2] + ad[2] * a2[1], ad[2] * a2[0] + ad[0] * a2[2],
              ad[0] * a2[1] + ad[1] * a2[0])
        det = e1x * px + e1y * py + e1z * pz
        edet = 16.0 * U * (a1[0] * pp[0] + a1[1] * pp[1] + a1[2] * pp[2])
        parallel = np.minimum(gt(det, edet, -eps), lt(det, edet, eps))
        # not parallel: u, v, t
        qx, qy, qz = ty * e1z - tz * e1y, tz * e1x - tx * e1z, tx * e1y - ty * e1x
        pq = (at[1] * a1[2] + at[2] * a1[1], at[2] * a1[0] + at[0] * a1[2],
              at[0] * a1[1] + at[1] * a1[0])
        u, eu = quotient(tx * px + ty * py + tz * pz,
                         16.0 * U * (at[0] * pp[0] + at[1] * pp[1] + at[2] * pp[2]), det, edet)
        v, ev = quotient(dx * qx + dy * qy + dz * qz,
                         16.0 * U * (ad[0] * pq[0] + ad[1] * pq[1] + ad[2] * pq[2]), det, edet)
        t, et = quotient(e2x * qx + e2y * qy + e2z * qz,
                         16.0 * U * (a2[0] * pq[0] + a2[1] * pq[1] + a2[2] * pq[2]), det, edet)
        uv = u + v
        u_out = np.maximum(lt(u, eu, -eps), gt(u, eu, 1.0 + eps))
        v_out = np.maximum(lt(v, ev, -eps), gt(uv, eu + ev + 2.0 * U * np.abs(uv), 1.0 + eps))
        hit = np.minimum(2 - u_out, 2 - v_out)
        found_ray = np.minimum(hit, np.minimum(gt(t, et, 0.0), lt(t, et, 1.0 + eps)))
        # parallel: S on the plane of T, then the segment in T's barycentric coordinates
        nx, ny, nz = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
        pn = (a1[1] * a2[2] + a1[2] * a2[1], a1[2] * a2[0] + a1[0] * a2[2],
              a1[0] * a2[1] + a1[1] * a2[0])
        dist = np.abs(nx * tx + ny * ty + nz * tz)
        edist = 16.0 * U * (pn[0] * at[0] + pn[1] * at[1] + pn[2] * at[2])
        norm = np.sqrt(nx * nx + ny * ny + nz * nz)
        enorm = 8.0 * U * np.sqrt(pn[0] * pn[0] + pn[1] * pn[1] + pn[2] * pn[2])
        on_plane = lt(dist, edist + eps * enorm, eps * norm)
        su, esu, sv, esv = bary(S, T0, T1, T2)
        du, edu, dv, edv = bary(Q, T0, T1, T2)
        found_flat = np.minimum(on_plane, segment_unit(su, esu, sv, esv, du, edu, dv, edv))
        return k_if(parallel, found_flat, found_ray)

    ray = jit(ray)

    def vertex_pair(F0, F1, F2, G0, G1, G2, FS, FD, GS, GD):
        """Libigl's shared-vertex decision for faces F (the smaller index) and G.

        ``FS, FD`` are F's corners after the shared one, ``GS, GD`` G's.
        """
        first = ray(FS, FD, G0, G1, G2)
        second = ray(GS, GD, F0, F1, F2)
        return np.maximum(first, second)

    def edge_pair(P, Q1, Q2, G0, G1, G2):
        """The shared-edge decision of libigl for faces F (the smaller index) and G.

        ``P`` is the corner of F opposite the shared edge, ``Q1, Q2`` the next two
        corners of F; ``G0, G1, G2`` the corners of G.
        """
        ax, ay, az = G1[0] - G0[0], G1[1] - G0[1], G1[2] - G0[2]
        bx, by, bz = G2[0] - G0[0], G2[1] - G0[1], G2[2] - G0[2]
        gx, gy, gz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
        pg = (np.abs(ay) * np.abs(bz) + np.abs(az) * np.abs(by),
              np.abs(az) * np.abs(bx) + np.abs(ax) * np.abs(bz),
              np.abs(ax) * np.abs(by) + np.abs(ay) * np.abs(bx))
        cx, cy, cz = Q1[0] - P[0], Q1[1] - P[1], Q1[2] - P[2]
        dx, dy, dz = Q2[0] - P[0], Q2[1] - P[1], Q2[2] - P[2]
        fx, fy, fz = cy * dz - cz * dy, cz * dx - cx * dz, cx * dy - cy * dx
        pf = (np.abs(cy) * np.abs(dz) + np.abs(cz) * np.abs(dy),
              np.abs(cz) * np.abs(dx) + np.abs(cx) * np.abs(dz),
              np.abs(cx) * np.abs(dy) + np.abs(cy) * np.abs(dx))
        ox, oy, oz = Q2[0] - Q1[0], Q2[1] - Q1[1], Q2[2] - Q1[2]
        on = np.sqrt(ox * ox + oy * oy + oz * oz)
        scale = on + (on == 0)  # stableNormalized leaves a zero vector alone
        ox, oy, oz = ox / scale, oy / scale, oz / scale
        x = gx * fx + gy * fy + gz * fz
        ex = 16.0 * U * (pg[0] * pf[0] + pg[1] * pf[1] + pg[2] * pf[2])
        wx, wy, wz = gy * fz - gz * fy, gz * fx - gx * fz, gx * fy - gy * fx
        pw = (pg[1] * pf[2] + pg[2] * pf[1], pg[2] * pf[0] + pg[0] * pf[2],
              pg[0] * pf[1] + pg[1] * pf[0])
        y = ox * wx + oy * wy + oz * wz
        ey = (16.0 * U * (np.abs(ox) * pw[0] + np.abs(oy) * pw[1] + np.abs(oz) * pw[2])
              + 8.0 * U * np.abs(y))
        r = np.sqrt(x * x + y * y)
        es = ex + ey
        valid = (4.0 * es < r) * 1.0
        theta = np.abs(np.arctan2(y, x))
        etheta = (2.0 * es / r + 8.0 * U * math.pi) / valid
        return ge(theta, etheta, math.pi - EPS_EDGE)

    return jit(vertex_pair), jit(edge_pair)


def _identity(f):
    return f


vertex_pair_np, edge_pair_np = _emulation(_identity)
_jit_scalar = nb.njit(nogil=True, error_model="numpy")
vertex_pair_nb, edge_pair_nb = _emulation(_jit_scalar)


# ---------------------------------------------------------------------------
# Filtered exact predicates (Shewchuk's static filter); UNKNOWN_SIGN when the
# floating-point value cannot be trusted.

UNKNOWN_SIGN = 9


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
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


# ---------------------------------------------------------------------------
# Guigue and Devillers' test as libigl writes it (predicates/triangle_triangle_intersect),
# on filtered signs: TRUE, FALSE or UNKNOWN.


@nb.njit(nogil=True, inline="always")
def _k_not_positive(s):
    if s == UNKNOWN_SIGN:
        return UNKNOWN
    return FALSE if s == 1 else TRUE


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
def _pt(V, i):
    return (V[i, 0], V[i, 1], V[i, 2])


@nb.njit(nogil=True)
def far_pair(V, F, i1, i2):
    """Decision for faces ``F[i1]``, ``F[i2]`` sharing no vertex (``i1`` the smaller face)."""
    p1, q1, r1 = _pt(V, F[i2, 0]), _pt(V, F[i2, 1]), _pt(V, F[i2, 2])
    p2, q2, r2 = _pt(V, F[i1, 0]), _pt(V, F[i1, 1]), _pt(V, F[i1, 2])
    k = guigue_devillers(p1, q1, r1, p2, q2, r2)
    if k == UNKNOWN and separated(p1, q1, r1, p2, q2, r2):
        return FALSE
    return k


# ---------------------------------------------------------------------------
# Per-frame passes.


@nb.njit(nogil=True, inline="always")
def _shared_edge_corner(F, f, g):
    # libigl's shared_edge lambda: corner of f opposite an edge of g, else -1
    for c in range(3):
        s = F[f, (c + 1) % 3]
        d = F[f, (c + 2) % 3]
        for e in range(3):
            if (F[g, e] == d and F[g, (e + 1) % 3] == s) or (
                    F[g, e] == s and F[g, (e + 1) % 3] == d):
                return c
    return -1


@nb.njit(cache=True, nogil=True, parallel=True)
def edge_flags(V, F, pair_f, pair_g, pair_c, pair_slot, slot_done, special):
    """Decision (int8, Kleene) for each pair of faces sharing an edge (``pair_f < pair_g``).

    ``pair_c`` is the corner of ``pair_f`` opposite the shared edge (libigl's);
    pairs whose fan slot ``pair_slot`` (or -1) is marked in ``slot_done`` by
    :func:`vertex_flags` are FALSE; the others get the full emulation.
    """
    k = pair_f.shape[0]
    out = np.zeros(k, np.int8)
    for i in nb.prange(k):
        q = pair_slot[i]
        if q >= 0 and slot_done[q]:
            continue
        f, g = pair_f[i], pair_g[i]
        if special[f] or special[g]:
            out[i] = UNKNOWN
            continue
        c = pair_c[i]
        out[i] = edge_pair_nb(_pt(V, F[f, c]), _pt(V, F[f, (c + 1) % 3]),
                              _pt(V, F[f, (c + 2) % 3]),
                              _pt(V, F[g, 0]), _pt(V, F[g, 1]), _pt(V, F[g, 2]))
    return out


@nb.njit(nogil=True, inline="always")  # a call passes every array field: ~25 % of the pass
def fan_certificate(V, s, ring, edge_done, W, Nf, M, base2):  # noqa: C901 - written out
    """Certify the fan around ``s``: True when no two non-consecutive faces can meet for libigl.

    Face ``j`` of the fan is ``(s, ring[j], ring[j + 1])`` (cyclic, the faces'
    orientation).  Also marks ``edge_done[j]`` when faces ``j - 1`` and ``j`` (sharing
    the edge ``s, ring[j]``) have normals certainly less than 90 degrees apart, which
    libigl's shared-edge test cannot report.  ``W``, ``Nf`` (k, 3), ``M``, ``base2``
    (k,) are scratch.  See ``docs/self_intersections.md``.
    """
    k = ring.shape[0]
    sx, sy, sz = V[s, 0], V[s, 1], V[s, 2]
    for j in range(k):
        r = ring[j]
        W[j, 0] = V[r, 0] - sx
        W[j, 1] = V[r, 1] - sy
        W[j, 2] = V[r, 2] - sz
    # M: twice the squared longest edge of each face, a bound on its normal's permanent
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
    bound = 2.0 * 48.0 * UNIT
    for j in range(k):
        h = j - 1 if j > 0 else k - 1
        x = Nf[h, 0] * Nf[j, 0] + Nf[h, 1] * Nf[j, 1] + Nf[h, 2] * Nf[j, 2]
        edge_done[j] = x > bound * M[h] * M[j]
    if k < 4:  # every pair of faces shares an edge: no vertex pair here
        return True
    nn = math.sqrt(nx * nx + ny * ny + nz * nz)
    if not nn > 0.0:
        return False
    rn = 1.0 / nn
    nx, ny, nz = nx * rn, ny * rn, nz * rn
    # least (height * cos beta)^2 = d^2 / base2, kept as a fraction (no division a face)
    h2_num, h2_den = 1.0, 0.0
    a2_min = math.inf
    for j in range(k):
        a2 = Nf[j, 0] ** 2 + Nf[j, 1] ** 2 + Nf[j, 2] ** 2
        d = Nf[j, 0] * nx + Nf[j, 1] * ny + Nf[j, 2] * nz
        if not (d > 0.0 and 16.0 * d * d >= a2):  # cos(beta) >= 1/4
            return False
        if d * d * h2_den < h2_num * base2[j]:
            h2_num, h2_den = d * d, base2[j]
        a2_min = min(a2_min, a2)
    h2_min = h2_num / h2_den
    # tangent basis: t1 along the first ring vertex, t2 = n x t1
    wx, wy, wz = W[0, 0], W[0, 1], W[0, 2]
    d = wx * nx + wy * ny + wz * nz
    t1x, t1y, t1z = wx - d * nx, wy - d * ny, wz - d * nz
    tl = math.sqrt(t1x * t1x + t1y * t1y + t1z * t1z)
    if not 16.0 * tl * tl > wx * wx + wy * wy + wz * wz:
        return False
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
                return False
            if yp < 0.0 and y > 0.0:  # wound round a second time
                return False
        else:
            x, y, l2 = tl, 0.0, tl * tl
        cr = xp * y - yp * x
        if not (cr > 0.0 and cr * cr > 1e-12 * lp2 * l2):
            return False
        if xp * x + yp * y > 0.0 and cr * cr * sin2_den < sin2_num * (lp2 * l2):
            sin2_num, sin2_den = cr * cr, lp2 * l2
        xp, yp, lp2 = x, y, l2
    sin2_min = sin2_num / sin2_den
    # libigl's tolerances and rounding, as distances (docs/self_intersections.md)
    big = math.sqrt(big2)
    L3 = big * big2
    if 16.0 * 48.0 * UNIT * 8.0 * L3 > 0.5 * EPS_VERTEX:
        return False
    a_min = math.sqrt(a2_min)
    h_min = math.sqrt(h2_min)
    e_uv = 1e4 * UNIT * L3 / EPS_VERTEX
    rho_ray = 4.0 * big * (EPS_VERTEX + e_uv)
    e_flat = 1e4 * UNIT * big2 * big2 / a2_min + 1e3 * UNIT * (1.0 + 4.0 * big2 / a_min)
    rho_flat = (2.0 * EPS_VERTEX + 4.0 * EPS_VERTEX / a_min + 400.0 * UNIT * L3 / a_min
                + 2.0 * big * e_flat)
    slack = 8.0 * (EPS_VERTEX + e_uv) * big / h_min
    room = (math.sqrt(sin2_min) - slack) * h_min
    if not room > 4.0 * rho_ray:
        return False
    if room > 4.0 * rho_flat:
        return True
    # else libigl's parallel branch must report nothing: it needs the start of the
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


@nb.njit(nogil=True, inline="always")
def _shared_count(F, f, g):
    n = 0
    for a in range(3):
        for b in range(3):
            if F[f, a] == F[g, b]:
                n += 1
    return n


@nb.njit(cache=True, nogil=True, parallel=True)
def vertex_flags(V, F, vf_ptr, vf_idx, fan_ok, fan_ring, slot_ptr, special):
    """Decisions for every pair of faces sharing exactly one vertex, and fan edge marks.

    Returns
    -------
    flags : ndarray of int8
        Kleene value per pair slot: pair ``(i, j)`` (``i < j``) of the faces around
        vertex ``s`` (``vf_idx[vf_ptr[s]:vf_ptr[s + 1]]``, ascending) has slot
        ``slot_ptr[s] + i * k - i * (i + 1) // 2 + j - i - 1``; slots of pairs sharing
        more than one vertex, or at a certified vertex, stay FALSE.
    edge_done : ndarray of bool, shape (3 m,)
        Per fan position (CSR like ``vf_idx``): the edge from ``s`` to
        ``fan_ring[q]`` certainly not reported by libigl (see :func:`fan_certificate`).
    looked : ndarray of bool, shape (n,)
        Vertices whose pairs were each decided (the others' slots are all FALSE).
    """
    n = vf_ptr.shape[0] - 1
    out = np.zeros(slot_ptr[n], np.int8)
    edge_done = np.zeros(vf_idx.shape[0], np.bool_)
    looked = np.zeros(n, np.bool_)
    kmax = 1
    for s in range(n):
        kmax = max(kmax, vf_ptr[s + 1] - vf_ptr[s])
    block = 2048
    for blk in nb.prange((n + block - 1) // block):
        W = np.empty((kmax, 3))
        Nf = np.empty((kmax, 3))
        M = np.empty(kmax)
        base2 = np.empty(kmax)
        for s in range(blk * block, min((blk + 1) * block, n)):
            a, b = vf_ptr[s], vf_ptr[s + 1]
            k = b - a
            if k < 2:
                continue
            if fan_ok[s] and fan_certificate(V, s, fan_ring[a:b], edge_done[a:b], W, Nf, M,
                                             base2):
                continue
            looked[s] = True
            _vertex_pairs(V, F, s, vf_idx[a:b], slot_ptr[s], special, out)
    return out, edge_done, looked


@nb.njit(cache=True, nogil=True)
def slots_of(flags, looked, slot_ptr, value):
    """Slots (ascending) of the ``looked`` vertices whose flag is ``value``."""
    k = 0
    for s in range(looked.shape[0]):
        if looked[s]:
            for t in range(slot_ptr[s], slot_ptr[s + 1]):
                k += flags[t] == value
    out = np.empty(k, np.int64)
    k = 0
    for s in range(looked.shape[0]):
        if looked[s]:
            for t in range(slot_ptr[s], slot_ptr[s + 1]):
                if flags[t] == value:
                    out[k] = t
                    k += 1
    return out


@nb.njit(nogil=True)
def _vertex_pairs(V, F, s, faces, base, special, out):
    k = faces.shape[0]
    for i in range(k):
        f = faces[i]
        for j in range(i + 1, k):
            g = faces[j]
            if _shared_count(F, f, g) != 1:
                continue
            slot = base + i * k - i * (i + 1) // 2 + j - i - 1
            if special[f] or special[g]:
                out[slot] = UNKNOWN
                continue
            sf = 0
            sg = 0
            for p in range(3):
                for q in range(3):
                    if F[f, p] == F[g, q]:
                        sf, sg = p, q
            out[slot] = vertex_pair_nb(
                _pt(V, F[f, 0]), _pt(V, F[f, 1]), _pt(V, F[f, 2]),
                _pt(V, F[g, 0]), _pt(V, F[g, 1]), _pt(V, F[g, 2]),
                _pt(V, F[f, (sf + 1) % 3]), _pt(V, F[f, (sf + 2) % 3]),
                _pt(V, F[g, (sg + 1) % 3]), _pt(V, F[g, (sg + 2) % 3]))


@nb.njit(nogil=True, inline="always")
def _down32(x):
    # a float32 at most x: nearest rounding moves by at most 2^-24 |x| (and 2^-150
    # below float32's normal range), less than what is taken off first
    return np.float32(x - abs(x) * 2.0**-22 - 1e-44)


@nb.njit(nogil=True, inline="always")
def _up32(x):
    return np.float32(x + abs(x) * 2.0**-22 + 1e-44)


@nb.njit(cache=True, nogil=True, parallel=True)
def frame_faces(V, Fo, pptr, leaves_pow2):
    """Face boxes, normals and the hierarchy's node boxes, in hierarchy order.

    Returns
    -------
    FB : ndarray of float32, shape (m, 6)
        Box of face position ``p`` (``Fo[p]``): ``lo x, y, z, hi x, y, z``, each bound
        rounded outward to float32 (a box that holds the face's: the hierarchy only
        skips pairs whose boxes are apart, and half the memory to read).
    FN : ndarray, shape (m, 4)
        Its normal ``(b - a) x (c - a)`` in floating point and the largest permanent
        of the three components (``|a_y b_z| + |a_z b_y|`` ...), a bound scale for the
        rounding of each component.
    NB : ndarray, shape (2 P, 6)
        Node boxes in heap order (root 1, leaf ``P + i`` the box of patch ``i``; leaves
        past the last patch empty).
    PD : ndarray, shape (patches, 4)
        Sum of the normals of each patch's faces, and the mean of their centroids.
    """
    m = Fo.shape[0]
    npch = pptr.shape[0] - 1
    P = leaves_pow2
    FB = np.empty((m, 6), np.float32)
    FN = np.empty((m, 4))
    NB = np.empty((2 * P, 6))
    PD = np.zeros((max(npch, 1), 6))
    for i in nb.prange(P):
        lo0 = lo1 = lo2 = math.inf
        hi0 = hi1 = hi2 = -math.inf
        if i < npch:
            sx = sy = sz = 0.0
            gx = gy = gz = 0.0
            for p in range(pptr[i], pptr[i + 1]):
                a, b, c = Fo[p, 0], Fo[p, 1], Fo[p, 2]
                ax, ay, az = V[a, 0], V[a, 1], V[a, 2]
                bx, by, bz = V[b, 0], V[b, 1], V[b, 2]
                cx, cy, cz = V[c, 0], V[c, 1], V[c, 2]
                x0, x1 = min(ax, min(bx, cx)), max(ax, max(bx, cx))
                y0, y1 = min(ay, min(by, cy)), max(ay, max(by, cy))
                z0, z1 = min(az, min(bz, cz)), max(az, max(bz, cz))
                FB[p, 0], FB[p, 1], FB[p, 2] = _down32(x0), _down32(y0), _down32(z0)
                FB[p, 3], FB[p, 4], FB[p, 5] = _up32(x1), _up32(y1), _up32(z1)
                lo0, lo1, lo2 = min(lo0, x0), min(lo1, y0), min(lo2, z0)
                hi0, hi1, hi2 = max(hi0, x1), max(hi1, y1), max(hi2, z1)
                ux, uy, uz = bx - ax, by - ay, bz - az
                vx, vy, vz = cx - ax, cy - ay, cz - az
                nx, ny, nz = uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx
                FN[p, 0], FN[p, 1], FN[p, 2] = nx, ny, nz
                FN[p, 3] = max(abs(uy * vz) + abs(uz * vy),
                               max(abs(uz * vx) + abs(ux * vz), abs(ux * vy) + abs(uy * vx)))
                sx += nx
                sy += ny
                sz += nz
                gx += ax + bx + cx
                gy += ay + by + cy
                gz += az + bz + cz
            PD[i, 0], PD[i, 1], PD[i, 2] = sx, sy, sz
            w = 1.0 / (3.0 * (pptr[i + 1] - pptr[i]))
            PD[i, 3], PD[i, 4], PD[i, 5] = gx * w, gy * w, gz * w
        node = P + i
        NB[node, 0], NB[node, 1], NB[node, 2] = lo0, lo1, lo2
        NB[node, 3], NB[node, 4], NB[node, 5] = hi0, hi1, hi2
    width = P // 2
    while width >= 1024:
        for i in nb.prange(width):
            _merge(NB, width + i)
        width //= 2
    while width >= 1:
        for node in range(width, 2 * width):
            _merge(NB, node)
        width //= 2
    NB[0] = NB[1]
    return FB, FN, NB, PD


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
def _cross_dot(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2):
    # d . (x - 0) x (y - 0), with x, y rounded differences, and a bound on its
    # rounding; the bound is the same for -d
    cx, cy, cz = x1 * y2 - x2 * y1, x2 * y0 - x0 * y2, x0 * y1 - x1 * y0
    pm = max(abs(x1 * y2) + abs(x2 * y1),
             max(abs(x2 * y0) + abs(x0 * y2), abs(x0 * y1) + abs(x1 * y0)))
    s = dx * cx + dy * cy + dz * cz
    e = 16.0 * UNIT * pm * d1 + 6.0 * UNIT * (abs(dx * cx) + abs(dy * cy) + abs(dz * cz))
    return s, e


@nb.njit(nogil=True, inline="always")
def _cross_dot_sign(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2):
    # certainly d . (x - 0) x (y - 0) > 0 (the value and True), or not
    s, e = _cross_dot(dx, dy, dz, d1, x0, x1, x2, y0, y1, y2)
    return s, s > e


@nb.njit(nogil=True, inline="always")
def _o3_along(dx, dy, dz, d1, P, Q, R):
    # sign of d . (Q - P) x (R - P): the orientation of P, Q, R seen along d (9: uncertain)
    s, e = _cross_dot(dx, dy, dz, d1, Q[0] - P[0], Q[1] - P[1], Q[2] - P[2],
                      R[0] - P[0], R[1] - P[1], R[2] - P[2])
    if s > e:
        return 1
    if -s > e:  # along -d: the value -s, the same bound
        return -1
    return UNKNOWN_SIGN


@nb.njit(nogil=True, inline="always")
def _dot_along(dx, dy, dz, dd, a0, a1, a2, b0, b1, b2):
    # a . b of the components normal to d, and a bound on its rounding (a, b rounded
    # differences, whose own error is covered by the factor)
    s = a0 * b0 + a1 * b1 + a2 * b2 - (a0 * dx + a1 * dy + a2 * dz) * (b0 * dx + b1 * dy
                                                                       + b2 * dz) / dd
    e = 64.0 * UNIT * (abs(a0) + abs(a1) + abs(a2)) * (abs(b0) + abs(b1) + abs(b2))
    return s, e


@nb.njit(nogil=True, inline="always")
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


@nb.njit(nogil=True, inline="always")
def _merge(NB, node):
    for k in range(3):
        NB[node, k] = min(NB[2 * node, k], NB[2 * node + 1, k])
        NB[node, 3 + k] = max(NB[2 * node, 3 + k], NB[2 * node + 1, 3 + k])


@nb.njit(nogil=True, inline="always")
def _meet(NB, a, b):
    # closed boxes a and b overlap (branch-free)
    return ((NB[a, 0] <= NB[b, 3]) & (NB[b, 0] <= NB[a, 3]) & (NB[a, 1] <= NB[b, 4])
            & (NB[b, 1] <= NB[a, 4]) & (NB[a, 2] <= NB[b, 5]) & (NB[b, 2] <= NB[a, 5]))


@nb.njit(nogil=True, inline="always")
def _meet2(A, a, B, b):
    return ((A[a, 0] <= B[b, 3]) & (B[b, 0] <= A[a, 3]) & (A[a, 1] <= B[b, 4])
            & (B[b, 1] <= A[a, 4]) & (A[a, 2] <= B[b, 5]) & (B[b, 2] <= A[a, 5]))


@nb.njit(cache=True, nogil=True)
def tasks(NB, depth):
    """Node pairs (a <= b) at ``depth`` below the root whose traversal can find pairs."""
    P = NB.shape[0] // 2
    cur = np.empty((1, 2), np.int64)
    cur[0, 0] = 1
    cur[0, 1] = 1
    for _ in range(depth):
        nxt = np.empty((4 * cur.shape[0], 2), np.int64)
        n = 0
        for t in range(cur.shape[0]):
            a, b = cur[t, 0], cur[t, 1]
            if a >= P:
                nxt[n, 0], nxt[n, 1] = a, b
                n += 1
            elif a == b:
                nxt[n, 0], nxt[n, 1] = 2 * a, 2 * a
                nxt[n + 1, 0], nxt[n + 1, 1] = 2 * a + 1, 2 * a + 1
                n += 2
                if _meet(NB, 2 * a, 2 * a + 1):
                    nxt[n, 0], nxt[n, 1] = 2 * a, 2 * a + 1
                    n += 1
            else:
                for ca in (2 * a, 2 * a + 1):
                    for cb in (2 * b, 2 * b + 1):
                        if _meet(NB, ca, cb):
                            nxt[n, 0], nxt[n, 1] = ca, cb
                            n += 1
        cur = nxt[:n].copy()
    return cur


@nb.njit(nogil=True, inline="always")
def _share_vertex(Fo, p, q):
    a, b, c = Fo[p, 0], Fo[p, 1], Fo[p, 2]
    x, y, z = Fo[q, 0], Fo[q, 1], Fo[q, 2]
    return ((a == x) | (a == y) | (a == z) | (b == x) | (b == y) | (b == z) | (c == x)
            | (c == y) | (c == z))


@nb.njit(nogil=True, inline="always")
def _halo_mask(nb_ptr, nb_q, nb_mask, i, j):
    # bits of patch j's faces in the halo of patch i
    for t in range(nb_ptr[i], nb_ptr[i + 1]):
        if nb_q[t] == j:
            return nb_mask[t]
    return np.int64(0)


@nb.njit(nogil=True, inline="always")
def _decide(V, Fo, order, special, p, q, out, n_out, cap):
    f, g = order[p], order[q]
    if f < g:
        f1, f2, r1, r2 = f, g, p, q
    else:
        f1, f2, r1, r2 = g, f, q, p
    if special[f1] or special[f2]:
        k = UNKNOWN
    else:
        k = far_pair(V, Fo, r1, r2)
    if k != FALSE:
        if n_out < cap:
            out[n_out, 0] = f1
            out[n_out, 1] = f2
            out[n_out, 2] = k
        n_out += 1
    return n_out


@nb.njit(nogil=True, inline="always")
def _patch_pair(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q, nb_mask, i, j,
                out, n_out, cap, near_i):
    # faces of patches i <= j sharing no vertex, boxes overlapping, not settled by a halo
    if j >= pptr.shape[0] - 1:  # a leaf past the last patch
        return n_out
    if i == j:
        if cert[i]:
            return n_out
        for p in range(pptr[i], pptr[i + 1]):
            for q in range(p + 1, pptr[i + 1]):
                if _meet(FB, p, q) and not _share_vertex(Fo, p, q):
                    n_out = _decide(V, Fo, order, special, p, q, out, n_out, cap)
        return n_out
    L = NB.shape[0] // 2
    m_j = _halo_mask(nb_ptr, nb_q, nb_mask, i, j) if cert[i] else np.int64(0)
    m_i = _halo_mask(nb_ptr, nb_q, nb_mask, j, i) if cert[j] else np.int64(0)
    a_i, a_j = pptr[i], pptr[j]
    # the faces of i outside j's halo whose boxes meet j's box (patches hold at most
    # PATCH faces), each then tested against the faces of j that meet i's box;
    # ``near_i`` is scratch of PATCH entries
    k = 0
    for p in range(a_i, pptr[i + 1]):
        if not (m_i >> (p - a_i)) & 1 and _meet2(FB, p, NB, L + j):
            near_i[k] = p
            k += 1
    if k == 0:
        return n_out
    for q in range(a_j, pptr[j + 1]):
        if (m_j >> (q - a_j)) & 1:
            continue
        if not _meet2(FB, q, NB, L + i):
            continue
        for t in range(k):
            p = near_i[t]
            if _meet(FB, p, q) and not _share_vertex(Fo, p, q):
                n_out = _decide(V, Fo, order, special, p, q, out, n_out, cap)
    return n_out


@nb.njit(nogil=True)
def _traverse(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q, nb_mask, a, b, out,
              cap):
    L = NB.shape[0] // 2
    stack = np.empty((512, 2), np.int64)
    near_i = np.empty(PATCH, np.int64)
    stack[0, 0], stack[0, 1] = a, b
    top = 1
    n_out = 0
    while top > 0:
        top -= 1
        a, b = stack[top, 0], stack[top, 1]
        if a >= L:
            n_out = _patch_pair(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q,
                                nb_mask, a - L, b - L, out, n_out, cap, near_i)
            continue
        if top + 4 > stack.shape[0]:
            bigger = np.empty((2 * stack.shape[0], 2), np.int64)
            bigger[:top] = stack[:top]
            stack = bigger
        if a == b:
            stack[top, 0], stack[top, 1] = 2 * a, 2 * a
            stack[top + 1, 0], stack[top + 1, 1] = 2 * a + 1, 2 * a + 1
            top += 2
            if _meet(NB, 2 * a, 2 * a + 1):
                stack[top, 0], stack[top, 1] = 2 * a, 2 * a + 1
                top += 1
        else:
            for ca in (2 * a, 2 * a + 1):
                for cb in (2 * b, 2 * b + 1):
                    if _meet(NB, ca, cb):
                        stack[top, 0], stack[top, 1] = ca, cb
                        top += 1
    return n_out


@nb.njit(cache=True, nogil=True, parallel=True)
def far_pairs(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q, nb_mask, task_pairs):
    """Pairs of faces sharing no vertex that libigl may report: rows ``(f1, f2, kleene)``.

    Patches are the leaves of the hierarchy (``NB``, :func:`frame_faces`); a pair of
    faces of one certified halo (:func:`patch_certificates`) is not examined.
    ``kleene`` is TRUE or UNKNOWN (FALSE pairs are not listed); ``f1 < f2`` are face
    indices.
    """
    nt = task_pairs.shape[0]
    buf = np.empty((nt, TASK_CAP, 3), np.int64)
    counts = np.zeros(nt, np.int64)
    for t in nb.prange(nt):
        counts[t] = _traverse(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q,
                              nb_mask, task_pairs[t, 0], task_pairs[t, 1], buf[t], TASK_CAP)
    total = counts.sum()
    res = np.empty((total, 3), np.int64)
    n = 0
    for t in range(nt):
        c = counts[t]
        if c <= TASK_CAP:
            res[n:n + c] = buf[t, :c]
        else:
            tmp = np.empty((c, 3), np.int64)
            _traverse(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q, nb_mask,
                      task_pairs[t, 0], task_pairs[t, 1], tmp, c)
            res[n:n + c] = tmp
        n += c
    return res


# ---------------------------------------------------------------------------
# Topology, prepared once per mesh.


@nb.njit(cache=True, nogil=True)
def plan_twins(F, ptr, idx):
    """``twin[f, e]``: the face holding the edge ``F[f, e + 1] -> F[f, e]``, else -1.

    -1 also when that edge or ``F[f, e] -> F[f, e + 1]`` is held by more than one
    face, so that ``twin[twin[f, e], .] == f`` across the same edge (symmetric).
    """
    m = F.shape[0]
    tw = np.full((m, 3), -1, np.int64)
    for f in range(m):
        for e in range(3):
            a, b = F[f, e], F[f, (e + 1) % 3]
            found = -1
            cnt = 0
            same = 0
            for i in range(ptr[b], ptr[b + 1]):
                g = idx[i]
                for q in range(3):
                    if F[g, q] == b and F[g, (q + 1) % 3] == a:
                        found = g
                        cnt += 1
                    if F[g, q] == a and F[g, (q + 1) % 3] == b:
                        same += 1
            if cnt == 1 and same == 1 and found != f:
                tw[f, e] = found
    return tw


@nb.njit(cache=True, nogil=True)
def plan_patches(seeds, twin, size):
    """Faces in patches of at most ``size``: breadth first over edge neighbours from each seed.

    Returns the faces in patch order, the patch offsets (CSR) and each face's patch.
    """
    m = twin.shape[0]
    patch = np.full(m, -1, np.int64)
    order = np.empty(m, np.int64)
    ptr = np.zeros(m + 1, np.int64)
    k = 0
    n = 0
    for s in seeds:
        if patch[s] >= 0:
            continue
        start = k
        order[k] = s
        patch[s] = n
        k += 1
        head = start
        while head < k and k - start < size:
            f = order[head]
            head += 1
            for e in range(3):
                g = twin[f, e]
                if g >= 0 and patch[g] < 0 and k - start < size:
                    patch[g] = n
                    order[k] = g
                    k += 1
        n += 1
        ptr[n] = k
    return order, ptr[:n + 1].copy(), patch


@nb.njit(nogil=True)
def _grow(a, n):
    if n < a.shape[0]:
        return a
    b = np.empty(2 * a.shape[0] + 16, a.dtype)
    b[:a.shape[0]] = a
    return b


@nb.njit(nogil=True)
def _corner(F, f, v):
    for c in range(3):
        if F[f, c] == v:
            return c
    return -1


@nb.njit(nogil=True)
def _one_fan(F, twin, vf_ptr, vf_idx, stamp_f, i, v, f):
    # the faces of halo i around vertex v are one fan: all reached from face f by
    # crossing the edges at v (a disk or a half-disk about v)
    k = 0
    for s in range(vf_ptr[v], vf_ptr[v + 1]):
        g = vf_idx[s]
        if stamp_f[g] == i:
            if _corner(F, g, v) < 0 or (F[g, 0] == F[g, 1]) or (F[g, 1] == F[g, 2]) or (
                    F[g, 0] == F[g, 2]):
                return False
            k += 1
    reached = 1
    for way in range(2):
        g = f
        while True:
            c = _corner(F, g, v)
            h = twin[g, (c + 2) % 3] if way == 0 else twin[g, c]
            if h < 0 or stamp_f[h] != i or h == f:
                break
            reached += 1
            if reached > k:
                return False
            g = h
        if h == f:  # a closed fan
            return reached == k
    return reached == k


@nb.njit(cache=True, nogil=True)
def plan_halos(F, order, pptr, fpatch, twin, vf_ptr, vf_idx, rings, max_loop):  # noqa: C901
    """The halo of each patch: its faces and those within ``rings`` vertex rings.

    Returns ``ok`` (the halo is a topological disk: the halo's faces around each of
    its vertices form one fan, joined across edges of consistent orientation; one
    boundary loop of at most ``max_loop`` edges; Euler characteristic 1), the halo
    faces as hierarchy positions (CSR ``h_ptr``, ``h_idx``), the boundary loop in
    the faces' orientation (``b_ptr``, ``b_idx``, vertices) and, per patch ``i``, the
    patches ``j`` its halo reaches with the bit mask of their faces in it (``n_ptr``,
    ``n_q``, ``n_mask``; bit ``p - pptr[j]`` for position ``p``).
    """
    m = F.shape[0]
    npch = pptr.shape[0] - 1
    n = vf_ptr.shape[0] - 1
    pos = np.empty(m, np.int64)
    for p in range(m):
        pos[order[p]] = p
    stamp_f = np.full(m, -1, np.int64)
    stamp_v = np.full(n, -1, np.int64)
    nextb = np.full(n, -1, np.int64)
    cur = np.empty(m, np.int64)
    ok = np.zeros(npch, np.bool_)
    h_ptr = np.zeros(npch + 1, np.int64)
    h_idx = np.empty(3 * m + 16, np.int64)
    b_ptr = np.zeros(npch + 1, np.int64)
    b_idx = np.empty(m + 16, np.int64)
    n_ptr = np.zeros(npch + 1, np.int64)
    n_q = np.empty(npch + 16, np.int64)
    n_mask = np.empty(npch + 16, np.int64)
    nh = 0
    nbd = 0
    nn = 0
    for i in range(npch):
        cnt = 0
        for p in range(pptr[i], pptr[i + 1]):
            f = order[p]
            stamp_f[f] = i
            cur[cnt] = f
            cnt += 1
        lo = 0
        for _ in range(rings):
            hi = cnt
            for t in range(lo, hi):
                f = cur[t]
                for c in range(3):
                    v = F[f, c]
                    for s in range(vf_ptr[v], vf_ptr[v + 1]):
                        g = vf_idx[s]
                        if stamp_f[g] != i:
                            stamp_f[g] = i
                            cur[cnt] = g
                            cnt += 1
            lo = hi
        # close notches: add outside faces with two or more edges on the halo, twice
        for _ in range(2):
            hi = cnt
            for t in range(hi):
                f = cur[t]
                for e in range(3):
                    g = twin[f, e]
                    if g < 0 or stamp_f[g] == i:
                        continue
                    inside = 0
                    for q in range(3):
                        h = twin[g, q]
                        if h >= 0 and stamp_f[h] == i:
                            inside += 1
                    if inside >= 2:
                        stamp_f[g] = i
                        cur[cnt] = g
                        cnt += 1
        # the halo's faces and the patches they belong to
        for t in range(cnt):
            f = cur[t]
            h_idx = _grow(h_idx, nh)
            h_idx[nh] = pos[f]
            nh += 1
            j = fpatch[f]
            bit = np.int64(1) << (pos[f] - pptr[j])
            hit = False
            for u in range(n_ptr[i], nn):
                if n_q[u] == j:
                    n_mask[u] |= bit
                    hit = True
                    break
            if not hit:
                n_q = _grow(n_q, nn)
                n_mask = _grow(n_mask, nn)
                n_q[nn] = j
                n_mask[nn] = bit
                nn += 1
        h_ptr[i + 1] = nh
        n_ptr[i + 1] = nn
        # is it a disk?
        good = True
        nv = 0
        for t in range(cnt):
            f = cur[t]
            for c in range(3):
                v = F[f, c]
                if stamp_v[v] != i:
                    stamp_v[v] = i
                    nextb[v] = -1
                    nv += 1
                    if good and not _one_fan(F, twin, vf_ptr, vf_idx, stamp_f, i, v, f):
                        good = False
        nbe = 0
        start = -1
        if good:
            for t in range(cnt):
                f = cur[t]
                for e in range(3):
                    g = twin[f, e]
                    if g < 0 or stamp_f[g] != i:
                        a, b = F[f, e], F[f, (e + 1) % 3]
                        if nextb[a] != -1:
                            good = False
                        nextb[a] = b
                        start = a
                        nbe += 1
        if good:
            twice = 3 * cnt + nbe
            if twice % 2 != 0 or nv - twice // 2 + cnt != 1 or nbe < 3 or nbe > max_loop:
                good = False
        if good:
            v = start
            steps = 0
            while True:
                b_idx = _grow(b_idx, nbd + steps)
                b_idx[nbd + steps] = v
                steps += 1
                v = nextb[v]
                if v < 0 or v == start or steps > nbe:
                    break
            if v != start or steps != nbe:
                good = False
        if good:
            nbd += nbe
        b_ptr[i + 1] = nbd
        ok[i] = good
    return (ok, h_ptr, h_idx[:nh].copy(), b_ptr, b_idx[:nbd].copy(), n_ptr, n_q[:nn].copy(),
            n_mask[:nn].copy())


@nb.njit(cache=True, nogil=True)
def plan_vertex_order(F, face_order, n):
    """Vertices in the order they first appear in ``F[face_order]``, then the unused ones.

    Returns ``perm`` (n,): plan vertex ``i`` is input vertex ``perm[i]``, so that the
    vertices of faces near each other in ``face_order`` lie near each other in memory.
    """
    perm = np.empty(n, np.int64)
    seen = np.zeros(n, np.bool_)
    k = 0
    for t in range(face_order.shape[0]):
        f = face_order[t]
        for c in range(3):
            v = F[f, c]
            if not seen[v]:
                seen[v] = True
                perm[k] = v
                k += 1
    for v in range(n):
        if not seen[v]:
            perm[k] = v
            k += 1
    return perm


@nb.njit(cache=True, nogil=True, parallel=True)
def gather_vertices(V, perm, to_float32):
    """``V[perm]`` as float64, each coordinate rounded to float32 first when ``to_float32``.

    Returns the gathered (n, 3) array and the number of its non-finite coordinates
    (after rounding: a value beyond float32's range becomes infinite, as in a file).
    """
    n = perm.shape[0]
    out = np.empty((n, 3))
    bad = 0
    for i in nb.prange(n):
        j = perm[i]
        for c in range(3):
            x = V[j, c]
            if to_float32:
                x = np.float64(np.float32(x))
            out[i, c] = x
            bad += not math.isfinite(x)
    return out, bad


@nb.njit(cache=True, nogil=True)
def plan_vertex_faces(F, n):
    """Faces around each vertex (CSR, ascending face index) and the pair-slot offsets."""
    m = F.shape[0]
    deg = np.zeros(n + 1, np.int64)
    for f in range(m):
        for c in range(3):
            deg[F[f, c] + 1] += 1
    for v in range(n):
        deg[v + 1] += deg[v]
    ptr = deg.copy()
    idx = np.empty(3 * m, np.int64)
    fill = ptr[:-1].copy()
    for f in range(m):
        for c in range(3):
            v = F[f, c]
            idx[fill[v]] = f
            fill[v] += 1
    slot = np.zeros(n + 1, np.int64)
    for v in range(n):
        k = ptr[v + 1] - ptr[v]
        slot[v + 1] = slot[v] + k * (k - 1) // 2
    return ptr, idx, slot


@nb.njit(cache=True, nogil=True)
def plan_fans(F, ptr, idx):  # noqa: C901 - one walk per vertex
    """Each vertex's faces in fan order and the ring vertex starting each face.

    ``ok[v]`` is False unless the faces around ``v`` form one closed fan with
    consistently oriented faces and distinct ring vertices.
    """
    n = ptr.shape[0] - 1
    ring = np.full(idx.shape[0], -1, np.int64)
    faces = np.full(idx.shape[0], -1, np.int64)
    ok = np.zeros(n, np.bool_)
    for v in range(n):
        a, b = ptr[v], ptr[v + 1]
        k = b - a
        if k < 3:
            continue
        good = True
        nxt = np.empty(k, np.int64)  # for each face: (after v, before v) vertices
        first = np.empty(k, np.int64)
        for i in range(k):
            f = idx[a + i]
            c = -1
            cnt = 0
            for q in range(3):
                if F[f, q] == v:
                    c = q
                    cnt += 1
            if cnt != 1:
                good = False
                break
            first[i] = F[f, (c + 1) % 3]
            nxt[i] = F[f, (c + 2) % 3]
        if not good:
            continue
        used = np.zeros(k, np.bool_)
        cur = 0
        for j in range(k):
            used[cur] = True
            ring[a + j] = first[cur]
            faces[a + j] = idx[a + cur]
            want = nxt[cur]
            found = -1
            for i in range(k):
                if first[i] == want and not used[i]:
                    if found >= 0:
                        good = False
                    found = i
            if j < k - 1:
                if found < 0:
                    good = False
                    break
                cur = found
            else:
                if want != first[0]:
                    good = False
        if not good:
            continue
        for i in range(k):
            for j in range(i + 1, k):
                if ring[a + i] == ring[a + j]:
                    good = False
        ok[v] = good
    return ok, ring, faces


@nb.njit(cache=True, nogil=True)
def plan_edge_pairs(F, ptr, idx):
    """Pairs ``f < g`` sharing two or more vertices, each once, with libigl's corner."""
    n = ptr.shape[0] - 1
    cap = 2 * F.shape[0] + 16
    pf = np.empty(cap, np.int64)
    pg = np.empty(cap, np.int64)
    pc = np.empty(cap, np.int64)
    k = 0
    for v in range(n):
        a, b = ptr[v], ptr[v + 1]
        for i in range(a, b):
            f = idx[i]
            for j in range(i + 1, b):
                g = idx[j]
                if f == g:
                    continue
                lowest = n
                cnt = 0
                for p in range(3):
                    for q in range(3):
                        if F[f, p] == F[g, q]:
                            cnt += 1
                            lowest = min(lowest, F[f, p])
                if cnt < 2 or lowest != v:
                    continue
                if k == cap:
                    cap *= 2
                    pf2, pg2, pc2 = (np.empty(cap, np.int64), np.empty(cap, np.int64),
                                     np.empty(cap, np.int64))
                    pf2[:k], pg2[:k], pc2[:k] = pf[:k], pg[:k], pc[:k]
                    pf, pg, pc = pf2, pg2, pc2
                pf[k], pg[k], pc[k] = f, g, _shared_edge_corner(F, f, g)  # f < g: idx ascends
                k += 1
    return pf[:k].copy(), pg[:k].copy(), pc[:k].copy()


@nb.njit(cache=True, nogil=True)
def plan_edge_slots(F, ptr, pf, pg, fan_ok, fan_ring):
    """Fan position of each edge pair at its lowest shared vertex, or -1.

    The position ``q`` (CSR like ``fan_ring``) has ``fan_ring[q]`` the other end of the
    shared edge; only for pairs of exactly two faces on a closed fan.
    """
    out = np.full(pf.shape[0], -1, np.int64)
    for i in range(pf.shape[0]):
        f, g = pf[i], pg[i]
        common = np.empty(3, np.int64)
        c = 0
        for p in range(3):
            for q in range(3):
                if F[f, p] == F[g, q]:
                    if c < 3:
                        common[c] = F[f, p]
                    c += 1
        if c != 2:
            continue
        v, w = min(common[0], common[1]), max(common[0], common[1])
        if not fan_ok[v]:
            continue
        for q in range(ptr[v], ptr[v + 1]):
            if fan_ring[q] == w:
                out[i] = q
    return out


@nb.njit(cache=True, nogil=True)
def _spread(x):
    x = x & 0x1FFFFF
    x = (x | (x << 32)) & 0x1F00000000FFFF
    x = (x | (x << 16)) & 0x1F0000FF0000FF
    x = (x | (x << 8)) & 0x100F00F00F00F00F
    x = (x | (x << 4)) & 0x10C30C30C30C30C3
    x = (x | (x << 2)) & 0x1249249249249249
    return x


@nb.njit(cache=True, nogil=True)
def morton_codes(C):
    """63-bit Morton codes of points ``C`` (m, 3) on a 2^21 grid over their box."""
    m = C.shape[0]
    lo = np.empty(3)
    span = 0.0
    for k in range(3):
        lo[k] = C[:, k].min()
        span = max(span, C[:, k].max() - lo[k])
    scale = (2**21 - 1) / span if span > 0 else 0.0
    out = np.empty(m, np.int64)
    for i in range(m):
        x = np.int64((C[i, 0] - lo[0]) * scale)
        y = np.int64((C[i, 1] - lo[1]) * scale)
        z = np.int64((C[i, 2] - lo[2]) * scale)
        out[i] = (_spread(x) << 2) | (_spread(y) << 1) | _spread(z)
    return out


@nb.njit(cache=True, nogil=True)
def decode_slots(slots, slot_ptr, vf_ptr, vf_idx):
    """Face pairs ``(f, g)`` (k, 2) of vertex-pair slots (see :func:`vertex_flags`)."""
    out = np.empty((slots.shape[0], 2), np.int64)
    for t in range(slots.shape[0]):
        slot = slots[t]
        s = np.searchsorted(slot_ptr, slot, side="right") - 1
        while slot_ptr[s + 1] <= slot:  # skip vertices with no slots
            s += 1
        local = slot - slot_ptr[s]
        k = vf_ptr[s + 1] - vf_ptr[s]
        i = 0
        while (i + 1) * k - (i + 1) * (i + 2) // 2 <= local:
            i += 1
        j = local - (i * k - i * (i + 1) // 2) + i + 1
        out[t, 0] = vf_idx[vf_ptr[s] + i]
        out[t, 1] = vf_idx[vf_ptr[s] + j]
    return out
