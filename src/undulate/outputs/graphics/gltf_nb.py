"""Compiled kernel of :mod:`undulate.outputs.graphics.gltf`: a frame's vertex normals in one pass.

:func:`vertex_normals` gives the same result as the numpy reference
:func:`undulate.outputs.graphics.gltf.vertex_normals` (to rounding; the tests compare them):
the face vectors ``e1 × e2`` are added to their three corners as the faces are
visited, instead of being gathered into arrays and summed by ``bincount``.
"""

import math

import numba as nb
import numpy as np

__all__ = ["vertex_normals"]


@nb.njit(cache=True, nogil=True)
def _normals(V, F, N):
    N[:] = 0.0
    for f in range(F.shape[0]):
        a, b, c = F[f, 0], F[f, 1], F[f, 2]
        e1x, e1y, e1z = V[b, 0] - V[a, 0], V[b, 1] - V[a, 1], V[b, 2] - V[a, 2]
        e2x, e2y, e2z = V[c, 0] - V[a, 0], V[c, 1] - V[a, 1], V[c, 2] - V[a, 2]
        nx = e1y * e2z - e1z * e2y
        ny = e1z * e2x - e1x * e2z
        nz = e1x * e2y - e1y * e2x
        for v in (a, b, c):
            N[v, 0] += nx
            N[v, 1] += ny
            N[v, 2] += nz
    for v in range(N.shape[0]):
        s = math.sqrt(N[v, 0] ** 2 + N[v, 1] ** 2 + N[v, 2] ** 2)
        if s > 0.0:
            N[v, 0] /= s
            N[v, 1] /= s
            N[v, 2] /= s
        else:
            N[v, 0], N[v, 1], N[v, 2] = 0.0, 0.0, 1.0


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unit area-weighted vertex normals, as :func:`undulate.outputs.graphics.gltf.vertex_normals`.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (any length unit); computed in float64.
    F : ndarray of int, shape (m, 3)
        Triangles, outward, indices in ``0..n-1`` (not checked here).

    Returns
    -------
    ndarray of float64, shape (n, 3)
        Unit normals; ``(0, 0, 1)`` where the face vectors at a vertex sum to zero.
    """
    V = np.ascontiguousarray(V, dtype=np.float64)
    N = np.empty((len(V), 3))
    _normals(V, np.ascontiguousarray(F, dtype=np.int64), N)
    return N
