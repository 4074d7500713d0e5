"""Each frame's decisions of the pairs of faces that share a vertex or an edge.

:func:`vertex_flags` certifies the fan of each vertex or decides every pair of faces that
share only that vertex; :func:`edge_flags` decides the pairs sharing an edge that their
fan did not settle; :func:`slots_of` and :func:`decode_slots` turn the vertex-pair slots
back into face pairs.
"""

import numba as nb
import numpy as np

from undulate.mesh.intersect.certificates_nb import fan_certificate
from undulate.mesh.intersect.emulation_nb import edge_pair_nb, vertex_pair_nb
from undulate.mesh.intersect.predicates_nb import UNKNOWN, point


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
        out[i] = edge_pair_nb(point(V, F[f, c]), point(V, F[f, (c + 1) % 3]),
                              point(V, F[f, (c + 2) % 3]),
                              point(V, F[g, 0]), point(V, F[g, 1]), point(V, F[g, 2]))
    return out


@nb.njit(nogil=True)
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
                point(V, F[f, 0]), point(V, F[f, 1]), point(V, F[f, 2]),
                point(V, F[g, 0]), point(V, F[g, 1]), point(V, F[g, 2]),
                point(V, F[f, (sf + 1) % 3]), point(V, F[f, (sf + 2) % 3]),
                point(V, F[g, (sg + 1) % 3]), point(V, F[g, (sg + 2) % 3]))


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
