"""A mesh as two arrays, checked once at a public boundary.

Every stage takes a surface as ``V`` (n, 3) float64 vertices and ``F`` (m, 3) integer
faces; :func:`mesh_arrays` checks both shapes (and that every index names a vertex) where
a mesh enters, with an error that names what was received.
"""

from __future__ import annotations

import numpy as np


def mesh_arrays(V, F, *, check_indices: bool = True, cast: bool = True
                ) -> tuple[np.ndarray, np.ndarray]:
    """Check the shapes of a mesh at a public boundary: ``V`` (n, 3) float, ``F`` (m, 3) int.

    Parameters
    ----------
    V, F : array_like
        Vertices and faces.
    check_indices : bool
        Also check that every index of ``F`` names a vertex.
    cast : bool
        Return ``F`` as int64 (otherwise in its own integer type).

    Returns
    -------
    (ndarray, ndarray)
        ``V`` as float64 and ``F``.

    Raises
    ------
    ValueError
        Naming what was received.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"V must have shape (n, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or not np.issubdtype(F.dtype, np.integer):
        raise ValueError(f"F must be an integer array of shape (m, 3), got {F.dtype} {F.shape}")
    if check_indices and F.size and (F.min() < 0 or F.max() >= len(V)):
        raise ValueError(f"F indexes vertices outside 0..{len(V) - 1}")
    return V, (F.astype(np.int64, copy=False) if cast else F)


def unsigned_indices(a: np.ndarray) -> np.ndarray:
    """A non-negative integer index array viewed as unsigned of the same width (no copy).

    A compiled pass that indexes with unsigned integers skips the wrap-around test of
    negative indices on every access (5 to 10 % of a pass over the faces that gathers
    their corners).  Only for arrays with no negative entry (no ``-1`` sentinels).
    """
    a = np.asarray(a)
    if a.dtype.kind not in "iu":
        raise TypeError(f"unsigned_indices: expected an integer array, got {a.dtype}")
    return a.view(np.dtype(f"u{a.dtype.itemsize}"))
