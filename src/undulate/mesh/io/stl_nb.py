"""Compiled binary STL records (arrays only): the bytes of :func:`undulate.mesh.io.stl.write_stl`.

Reproduces :func:`undulate.mesh.io.stl.stl_normals` and the record layout of
:data:`undulate.mesh.io.stl.RECORD_DTYPE` (tested byte for byte).
"""

import math

import numba as nb
import numpy as np

#: Binary STL record (50 bytes, no padding) as twelve float32 scalars and the attribute:
#: the byte layout of :data:`undulate.mesh.io.stl.RECORD_DTYPE`, in a form the compiled
#: pass can store into field by field.
STL_RECORD_FLAT = np.dtype({
    "names": [f"v{i}" for i in range(12)] + ["attr"],
    "formats": ["<f4"] * 12 + ["<u2"],
    "offsets": [4 * i for i in range(12)] + [48],
    "itemsize": 50,
})


@nb.njit(cache=True, nogil=True, parallel=True)
def stl_records(V, F, out):  # pragma: no cover - compiled
    """Fill binary STL records ``out`` (:data:`STL_RECORD_FLAT`) of faces ``F`` of ``V``.

    Per face: the corners rounded to float32, the unit normal (float64 cross product
    of those float32 corners over its norm, rounded to float32; zero for a zero-area
    face) and attribute 0, exactly as :func:`undulate.mesh.io.stl.stl_normals`.  Faces
    are independent, so the pass runs in parallel.  Returns the number of faces with
    a vertex index outside ``0..n-1`` (left unwritten).
    """
    n = V.shape[0]
    bad = 0
    for f in nb.prange(F.shape[0]):
        i, j, k = F[f, 0], F[f, 1], F[f, 2]
        if i < 0 or j < 0 or k < 0 or i >= n or j >= n or k >= n:
            bad += 1
            continue
        ax, ay, az = np.float32(V[i, 0]), np.float32(V[i, 1]), np.float32(V[i, 2])
        bx, by, bz = np.float32(V[j, 0]), np.float32(V[j, 1]), np.float32(V[j, 2])
        cx, cy, cz = np.float32(V[k, 0]), np.float32(V[k, 1]), np.float32(V[k, 2])
        ux, uy, uz = np.float64(bx) - ax, np.float64(by) - ay, np.float64(bz) - az
        vx, vy, vz = np.float64(cx) - ax, np.float64(cy) - ay, np.float64(cz) - az
        nx = uy * vz - uz * vy
        ny = uz * vx - ux * vz
        nz = ux * vy - uy * vx
        L = math.sqrt(nx * nx + ny * ny + nz * nz)
        r = out[f]
        if L > 0:
            r.v0, r.v1, r.v2 = nx / L, ny / L, nz / L
        else:
            r.v0, r.v1, r.v2 = 0.0, 0.0, 0.0
        r.v3, r.v4, r.v5 = ax, ay, az
        r.v6, r.v7, r.v8 = bx, by, bz
        r.v9, r.v10, r.v11 = cx, cy, cz
        r.attr = 0
    return bad


