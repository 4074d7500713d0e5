"""Nearly coincident vertices: the usual cause of an "open" surface that looks closed.

An exporter that writes a seam twice with rounding differences leaves two copies of
each seam vertex a few nanometres apart.  Vertex merging (METHODS §0) joins only
bitwise-equal positions, so the surface has boundary edges along the seam; the fix
is to weld by distance, not to close holes.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

__all__ = ["WELD_TOLERANCE", "nearly_coincident"]

#: Two vertices closer than this fraction of the bounding-box diagonal count as copies.
WELD_TOLERANCE = 1e-6


def nearly_coincident(V: np.ndarray, candidates: np.ndarray, *,
                      rel_tol: float = WELD_TOLERANCE) -> tuple[np.ndarray, np.ndarray]:
    """Pairs ``(i, j)`` of distinct vertices closer than ``rel_tol`` × the bounding-box diagonal.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (finite).
    candidates : ndarray of int, shape (k,)
        The vertices to look around (e.g. the ends of boundary edges).
    rel_tol : float
        Distance threshold as a fraction of the diagonal of ``V``'s bounding box.

    Returns
    -------
    pairs : ndarray of int64, shape (p, 2)
        ``i`` from ``candidates`` and its nearest other vertex ``j``, for each candidate
        that has one closer than the threshold.
    distance : ndarray of float64, shape (p,)
        Their distances, in the units of ``V``.
    """
    V = np.asarray(V, dtype=np.float64)
    idx = np.unique(np.asarray(candidates, dtype=np.int64))
    if len(V) < 2 or len(idx) == 0:
        return np.empty((0, 2), np.int64), np.empty(0)
    diag = float(np.linalg.norm(V.max(axis=0) - V.min(axis=0)))
    tol = rel_tol * diag
    d, j = cKDTree(V).query(V[idx], k=2)
    # k=2: the first neighbour is the vertex itself (or an exact copy at distance 0)
    d, j = d[:, 1], j[:, 1]
    keep = (d <= tol) & (j != idx)
    return np.column_stack([idx[keep], j[keep]]).astype(np.int64), d[keep]
