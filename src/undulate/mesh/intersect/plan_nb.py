"""The broad phase, prepared once per mesh: topology and the hierarchy's face order.

From the faces alone: the faces around each vertex and the offsets of their pair slots,
the face across each edge, patches of at most :data:`PATCH` faces grown breadth first from
seeds in Morton order (the leaves of the hierarchy; the seeds from one frame's
centroids), each patch's halo, each vertex's closed fan, the pairs of faces sharing an
edge with libigl's corner, and a vertex order that keeps the vertices of neighbouring
faces near each other in memory.
"""

import numba as nb
import numpy as np

#: Largest number of faces in a patch (a leaf of the hierarchy; bits of an int64 mask).
PATCH = 63
#: Vertex rings of faces around a patch in its halo.
HALO_RINGS = 2
#: Longest boundary loop of a halo that is certified.
MAX_LOOP = 512


@nb.njit(nogil=True)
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


@nb.njit(nogil=True)
def _gather_halo(F, order, pptr, twin, vf_ptr, vf_idx, stamp_f, cur, i, rings):
    # the faces of patch i, then those within ``rings`` vertex rings, stamped i and
    # listed in ``cur``; returns their count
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
    return cnt


@nb.njit(nogil=True)
def _list_halo(pos, pptr, fpatch, cur, cnt, i, h_idx, nh, n_ptr, n_q, n_mask, nn):
    # append halo i's faces (hierarchy positions) and, per patch they belong to, the bit
    # mask of those faces; returns the arrays (grown if need be) and their new lengths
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
    return h_idx, nh, n_q, n_mask, nn


@nb.njit(nogil=True)
def _halo_boundary(F, twin, vf_ptr, vf_idx, stamp_f, stamp_v, nextb, cur, cnt, i, max_loop):
    # whether halo i is a topological disk (its boundary edges in ``nextb``); returns
    # (good, a vertex of the boundary, the number of boundary edges)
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
    return good, start, nbe


@nb.njit(nogil=True)
def _boundary_loop(nextb, start, nbe, b_idx, nbd):
    # the boundary from ``start`` into ``b_idx[nbd:]``: good when it is one loop of
    # ``nbe`` edges; returns (good, b_idx grown if need be)
    good = True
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
    return good, b_idx


@nb.njit(cache=True, nogil=True)
def plan_halos(F, order, pptr, fpatch, twin, vf_ptr, vf_idx, rings, max_loop):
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
    # int64 from the start: a literal 0 passed on would compile each callee twice
    nh, nbd, nn = np.int64(0), np.int64(0), np.int64(0)
    for i in range(npch):
        cnt = _gather_halo(F, order, pptr, twin, vf_ptr, vf_idx, stamp_f, cur, i, rings)
        h_idx, nh, n_q, n_mask, nn = _list_halo(pos, pptr, fpatch, cur, cnt, i, h_idx, nh,
                                                n_ptr, n_q, n_mask, nn)
        h_ptr[i + 1] = nh
        n_ptr[i + 1] = nn
        good, start, nbe = _halo_boundary(F, twin, vf_ptr, vf_idx, stamp_f, stamp_v, nextb,
                                          cur, cnt, i, max_loop)
        if good:
            good, b_idx = _boundary_loop(nextb, start, nbe, b_idx, nbd)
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
