"""The broad phase of each frame: face boxes, the hierarchy refitted, pairs sharing no vertex.

A frame's vertices gathered into the plan's numbering (:func:`gather_vertices`); the face
boxes and normals in hierarchy order and the node boxes refitted over the patches
(:func:`frame_faces`); the node pairs split into tasks (:func:`tasks`); and the traversal
that decides each pair of faces sharing no vertex whose boxes meet and which no patch
certificate settles (:func:`far_pairs`).
"""

import math

import numba as nb
import numpy as np

from undulate.mesh.intersect.plan_nb import PATCH
from undulate.mesh.intersect.predicates_nb import FALSE, UNKNOWN, far_pair

#: Result slots per traversal task before it is re-run alone.
TASK_CAP = 256


@nb.njit(nogil=True)
def _down32(x):
    # a float32 at most x: nearest rounding moves by at most 2^-24 |x| (and 2^-150
    # below float32's normal range), less than what is taken off first
    return np.float32(x - abs(x) * 2.0**-22 - 1e-44)


@nb.njit(nogil=True)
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


@nb.njit(nogil=True)
def _merge(NB, node):
    for k in range(3):
        NB[node, k] = min(NB[2 * node, k], NB[2 * node + 1, k])
        NB[node, 3 + k] = max(NB[2 * node, 3 + k], NB[2 * node + 1, 3 + k])


@nb.njit(nogil=True)
def _meet(NB, a, b):
    # closed boxes a and b overlap (branch-free)
    return ((NB[a, 0] <= NB[b, 3]) & (NB[b, 0] <= NB[a, 3]) & (NB[a, 1] <= NB[b, 4])
            & (NB[b, 1] <= NB[a, 4]) & (NB[a, 2] <= NB[b, 5]) & (NB[b, 2] <= NB[a, 5]))


@nb.njit(nogil=True)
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


@nb.njit(nogil=True)
def _share_vertex(Fo, p, q):
    a, b, c = Fo[p, 0], Fo[p, 1], Fo[p, 2]
    x, y, z = Fo[q, 0], Fo[q, 1], Fo[q, 2]
    return ((a == x) | (a == y) | (a == z) | (b == x) | (b == y) | (b == z) | (c == x)
            | (c == y) | (c == z))


@nb.njit(nogil=True)
def _halo_mask(nb_ptr, nb_q, nb_mask, i, j):
    # bits of patch j's faces in the halo of patch i
    for t in range(nb_ptr[i], nb_ptr[i + 1]):
        if nb_q[t] == j:
            return nb_mask[t]
    return np.int64(0)


@nb.njit(nogil=True)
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


@nb.njit(nogil=True)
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
    n_out = np.int64(0)  # not the literal 0: a callee compiled for it would be compiled twice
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
    cap = buf.shape[1]  # an int64, as ``c`` below: one compiled _traverse, not two
    for t in nb.prange(nt):
        counts[t] = _traverse(V, Fo, FB, NB, pptr, order, special, cert, nb_ptr, nb_q,
                              nb_mask, task_pairs[t, 0], task_pairs[t, 1], buf[t], cap)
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
