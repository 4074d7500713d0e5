"""Measures of a surface and a skeleton line (METHODS §1), the same for every method.

Volume and area are sums over faces of the closed, outward mesh ``(V, F)``;
length is the polyline length of skeleton points placed by the method.
"""

from __future__ import annotations

import numpy as np

from undulate.mesh.topology import edge_table

#: Faces per block of the per-face arithmetic: the (block, 3) temporaries stay in cache and
#: a large mesh needs no (m, 3) temporary besides the result.  Every operation in a block is
#: per face, so the results do not depend on the block size.
BLOCK = 1 << 16


def blocks(m: int, size: int = BLOCK):
    """Slices ``[k, k + size)`` covering ``range(m)``."""
    return (slice(k, min(k + size, m)) for k in range(0, m, size))


def face_cross(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Return ``(v2 − v1) × (v3 − v1)`` per face, shape (m, 3): twice the area-weighted normal."""
    F = np.asarray(F)
    out = None
    for s in blocks(max(len(F), 1)):
        a = V[F[s, 0]]
        c = np.cross(V[F[s, 1]] - a, V[F[s, 2]] - a)
        if out is None:
            out = c if len(c) == len(F) else np.empty((len(F), 3), dtype=c.dtype)
        if out is not c:
            out[s] = c
    return out


#: Vertices the origin of a pass's volume sums is averaged over (:func:`sums_origin`).
ORIGIN_SAMPLES = 256


def sums_origin(V: np.ndarray) -> np.ndarray:
    """A point near the body, the origin that conditions its volume sums: (3,) float64.

    The mean of at most :data:`ORIGIN_SAMPLES` evenly strided vertices.  Any point near
    the body keeps the sums' cancellation at the body's size; each strided row is a cache
    miss, so 4,096 of them cost 0.3 to 0.8 ms on a 500 k-vertex frame, a few per cent of
    a face pass, and 256 about a sixteenth of that.
    """
    V = np.asarray(V, dtype=np.float64)
    if not len(V):
        return np.zeros(3)
    return V[::max(len(V) // ORIGIN_SAMPLES, 1)].mean(axis=0)


def volume(V: np.ndarray, F: np.ndarray) -> float:
    """Enclosed volume of a closed, outward-oriented triangle mesh.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertex positions.
    F : ndarray of int, shape (m, 3)
        Faces, outward orientation.

    Returns
    -------
    float
        ``Σ_f v1 · (v2 × v3) / 6`` (METHODS §1), in the cube of V's unit.
    """
    # Shift to the centroid: the sum is translation invariant for a closed mesh and
    # this keeps round-off relative to the body size, not to its distance from the origin.
    o = V.mean(axis=0)
    F = np.asarray(F)
    a = V[F[:, 0]]
    a -= o
    bc = np.empty_like(a)  # (v2 − o) × (v3 − o), filled by blocks
    for s in blocks(len(F)):
        bc[s] = np.cross(V[F[s, 1]] - o, V[F[s, 2]] - o)
    return float(np.einsum("ij,ij->", a, bc) / 6.0)


def volume_centroid(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Centroid (3,) of the volume enclosed by a closed, outward mesh.

    Notes
    -----
    Sum over the tetrahedra (o, v1, v2, v3) of their signed volume times their
    centroid ``(o + v1 + v2 + v3) / 4``, with ``o`` the mean vertex.
    """
    o = V.mean(axis=0)
    a, b, c = V[F[:, 0]] - o, V[F[:, 1]] - o, V[F[:, 2]] - o
    v = np.einsum("ij,ij->i", a, np.cross(b, c)) / 6.0
    return o + (v[:, None] * (a + b + c)).sum(axis=0) / (4.0 * v.sum())


def solid_second_moment(V: np.ndarray, F: np.ndarray, c: np.ndarray) -> np.ndarray | None:
    r"""Second moment ``∫ (p − c)(p − c)^T dV`` of the solid a closed surface encloses.

    Summed over the signed tetrahedra ``(c, a, b, d)`` of the faces,

    .. math:: M = \sum_T \frac{|T|}{20} \Big(\sum_i v_i v_i^T
              + \big(\sum_i v_i\big)\big(\sum_i v_i\big)^T\Big),

    with ``v_i`` the three face corners relative to ``c`` and ``|T|`` the signed volume
    (an inward surface gives the same ``M``).

    Returns
    -------
    ndarray, shape (3, 3), or None
        ``None`` unless every edge is shared by two faces and the volume is not zero.
    """
    F = np.asarray(F, dtype=np.int64)
    if len(F) < 4 or not (edge_table(F)[2] == 2).all():
        return None
    a, b, d = V[F[:, 0]] - c, V[F[:, 1]] - c, V[F[:, 2]] - c
    vol = np.einsum("ij,ij->i", a, np.cross(b, d)) / 6.0
    if abs(vol.sum()) <= 1e-12 * float(np.ptp(V, axis=0).prod()):
        return None
    s = a + b + d
    M = sum(np.einsum("t,ti,tj->ij", vol, x, x) for x in (a, b, d, s)) / 20.0
    return M * np.sign(vol.sum())


def area(V: np.ndarray, F: np.ndarray) -> float:
    """Surface area ``Σ_f |(v2 − v1) × (v3 − v1)| / 2`` (METHODS §1)."""
    F = np.asarray(F)
    twice = np.empty(len(F))  # per-face |(v2 − v1) × (v3 − v1)|, filled by blocks
    for s in blocks(len(F)):
        twice[s] = np.linalg.norm(face_cross(V, F[s]), axis=1)
    return float(twice.sum() / 2.0)


def polyline_length(P: np.ndarray) -> float:
    """Length of the polyline through the points ``P`` (k, d) in order."""
    P = np.asarray(P, dtype=np.float64)
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())

