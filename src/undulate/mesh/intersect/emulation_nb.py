"""Exact decision of faces sharing a vertex or an edge: libigl's floating-point tests, bounded.

libigl (2.6, ``find_intersections.cpp``) reports two faces sharing an edge (in either
direction) when the angle between their normals is at least ``pi - 1e-8``
(``triangle_triangle_intersect_shared_edge``), and two sharing one vertex when the edge
of one opposite the shared vertex pierces the other, by a Moller-Trumbore ray test with
tolerance ``1e-14`` and a barycentric test in the plane when the edge is parallel
(``triangle_triangle_intersect_shared_vertex``).  Here each of those tests is evaluated
in floating point together with a bound on its rounding error, in three-valued (Kleene)
logic: ``UNKNOWN`` when a comparison falls within the bound of its threshold, every other
pair decided exactly as libigl decides it.

The emulations are written once with operators and numpy ufuncs only, so that the same
source runs on numpy arrays (the reference: :data:`vertex_pair_np`, :data:`edge_pair_np`)
and, compiled, on scalars (:data:`vertex_pair_nb`, :data:`edge_pair_nb`); points are
3-tuples.
"""

import math

import numba as nb
import numpy as np

from undulate.mesh.intersect.predicates_nb import UNIT

#: libigl's tolerance in the shared-vertex test (``find_intersections.cpp``).
EPS_VERTEX = 1e-14
#: libigl's tolerance on the dihedral angle in the shared-edge test.
EPS_EDGE = 1e-8


def _comparisons(jit):
    """Three-valued comparisons of a computed value with a threshold, and a bounded quotient.

    ``gt(x, e, thr)`` (and ``ge``, ``lt``, ``le``) is TRUE (2) or FALSE (0) when ``x``,
    computed within ``e`` of its exact value, is certainly on one side of ``thr`` for
    libigl's evaluation too, else UNKNOWN (1); ``k_if`` is the three-valued ``if``;
    ``quotient`` divides two bounded values and bounds the result.
    """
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
    return gt, ge, lt, le, k_if, quotient


def _barycentric(jit, quotient):
    """The sign test and the barycentric coordinates of libigl's shared-vertex test, bounded."""
    U = UNIT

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
    return opposite_signs, bary


def _segment(jit, ge, le, quotient, opposite_signs):
    """Whether a segment in barycentric coordinates meets the unit triangle, three-valued."""
    U = UNIT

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
    return segment_unit


def _ray(jit, gt, lt, k_if, quotient, bary, segment_unit):
    """The ray test libigl applies to an edge and a triangle (both branches), three-valued."""
    U = UNIT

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
    return ray


def _pairs(jit, ge, ray):
    """The shared-vertex and shared-edge decisions themselves."""
    U = UNIT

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


def _emulation(jit):
    """The decisions libigl makes for faces sharing a vertex or an edge, for numpy or numba.

    ``jit`` is applied to every function (the identity for numpy arrays, numba's
    ``njit`` for scalars); returns ``(vertex_pair, edge_pair)``.
    """
    gt, ge, lt, le, k_if, quotient = _comparisons(jit)
    opposite_signs, bary = _barycentric(jit, quotient)
    segment_unit = _segment(jit, ge, le, quotient, opposite_signs)
    ray = _ray(jit, gt, lt, k_if, quotient, bary, segment_unit)
    return _pairs(jit, ge, ray)


def _identity(f):
    return f


vertex_pair_np, edge_pair_np = _emulation(_identity)
_jit_scalar = nb.njit(nogil=True, error_model="numpy")
vertex_pair_nb, edge_pair_nb = _emulation(_jit_scalar)
