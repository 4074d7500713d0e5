"""Measures of a surface and a skeleton line (METHODS §1), the same for every method.

Volume and area are sums over faces of the closed, outward mesh ``(V, F)``;
length is the polyline length of skeleton points placed by the method.
"""

from __future__ import annotations

import numpy as np


def face_cross(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Return ``(v2 − v1) × (v3 − v1)`` per face, shape (m, 3): twice the area-weighted normal."""
    a = V[F[:, 0]]
    return np.cross(V[F[:, 1]] - a, V[F[:, 2]] - a)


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
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    # Shift to the centroid: the sum is translation invariant for a closed mesh and
    # this keeps round-off relative to the body size, not to its distance from the origin.
    o = V.mean(axis=0)
    return float(np.einsum("ij,ij->", a - o, np.cross(b - o, c - o)) / 6.0)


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


def area(V: np.ndarray, F: np.ndarray) -> float:
    """Surface area ``Σ_f |(v2 − v1) × (v3 − v1)| / 2`` (METHODS §1)."""
    return float(np.linalg.norm(face_cross(V, F), axis=1).sum() / 2.0)


def polyline_length(P: np.ndarray) -> float:
    """Length of the polyline through the points ``P`` (k, d) in order."""
    P = np.asarray(P, dtype=np.float64)
    return float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum())


def relative_error(value, reference):
    """Return ``(value − reference) / reference`` (METHODS §0), elementwise."""
    return (np.asarray(value, dtype=np.float64) - reference) / reference
