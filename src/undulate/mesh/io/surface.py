"""The triangles of one surface file, and polygons and strips split into them.

:class:`SurfaceData` is what the reader of each of :data:`FORMATS` returns: the file's
triangles as stored (no vertex merging, no face dropped), with a group id per triangle
when the file says which part a face belongs to.  :func:`fan` and :func:`strips` turn the
polygons and triangle strips of OFF and VTK files into triangles.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from undulate.errors import MeshReadError

FORMATS = {
    ".off": "OFF",
    ".gltf": "glTF",
    ".glb": "GLB",
    ".vtp": "VTK XML PolyData",
    ".vtu": "VTK XML UnstructuredGrid",
    ".vtk": "VTK legacy",
}


@dataclass(frozen=True)
class SurfaceData:
    """The triangles of one surface file.

    Attributes
    ----------
    V : ndarray of float64, shape (n, 3)
        Vertex positions in the file's units and axes (glTF node transforms applied).
    F : ndarray of int64, shape (m, 3)
        Triangles, in file order; polygons split into fans.
    groups : ndarray of int64, shape (m,), or None
        Group (part) of each triangle when the file has groups, numbered from 0.
    group_names : tuple of str
        Name of each group (``groups.max() + 1`` names), empty without groups.
    format : str
        The format read, e.g. ``"VTK XML PolyData"``.
    """

    V: np.ndarray
    F: np.ndarray
    groups: np.ndarray | None
    group_names: tuple[str, ...]
    format: str


def fan(offsets: np.ndarray, connectivity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of polygons given as VTK offsets/connectivity, and each one's polygon.

    ``offsets`` has one entry per polygon (its end in ``connectivity``) or, with a
    leading 0, one more.  Polygon ``k`` of ``c`` corners gives ``c − 2`` triangles
    ``(p0, p_j, p_{j+1})``.
    """
    offsets = np.asarray(offsets, dtype=np.int64)
    conn = np.asarray(connectivity, dtype=np.int64)
    ends = offsets[1:] if len(offsets) and offsets[0] == 0 else offsets
    starts = np.concatenate([[0], ends[:-1]])
    counts = ends - starts
    if len(counts) and (counts.min() < 0 or ends[-1] > len(conn)):
        raise MeshReadError("polygon offsets do not fit the connectivity list")
    ntri = np.maximum(counts - 2, 0)
    poly = np.repeat(np.arange(len(counts)), ntri)
    j = np.arange(int(ntri.sum())) - np.repeat(np.cumsum(ntri) - ntri, ntri)
    first = starts[poly]
    F = np.stack([conn[first], conn[first + j + 1], conn[first + j + 2]], axis=1)
    return F, poly


def strips(offsets: np.ndarray, connectivity: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of triangle strips (every second triangle reversed to keep the winding)."""
    offsets = np.asarray(offsets, dtype=np.int64)
    conn = np.asarray(connectivity, dtype=np.int64)
    ends = offsets[1:] if len(offsets) and offsets[0] == 0 else offsets
    starts = np.concatenate([[0], ends[:-1]])
    ntri = np.maximum(ends - starts - 2, 0)
    strip = np.repeat(np.arange(len(ntri)), ntri)
    j = np.arange(int(ntri.sum())) - np.repeat(np.cumsum(ntri) - ntri, ntri)
    i = starts[strip] + j
    a, b, c = conn[i], conn[i + 1], conn[i + 2]
    odd = (j % 2) == 1
    F = np.stack([a, np.where(odd, c, b), np.where(odd, b, c)], axis=1)
    return F, strip
