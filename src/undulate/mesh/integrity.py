"""Integrity of a surface: face normals, dihedral angles, self-intersections, edge stretch.

METHODS §1 "Mesh integrity" (paper Figs 11/12, "overlapping" and "over-stretching"):
``self_intersections`` counts intersecting pairs of non-adjacent faces (libigl's pair
set, found by :mod:`undulate.mesh.intersect.pairs`) and ``stretch``
is the min and max over edges of ``|e_t| / |e_0|``; the folds of a moving body, which
need its prone state, are measured in :mod:`undulate.measure.folds`.
"""

from __future__ import annotations

import numpy as np

from undulate.errors import MeshDefectError
from undulate.mesh.intersect.pairs import SelfIntersectionPlan, as_written
from undulate.mesh.intersect.pairs import self_intersections as find_self_intersections
from undulate.mesh.measures import blocks, face_cross
from undulate.mesh.topology import unique_rows


def face_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unit outward normals of the faces, shape (m, 3); zero-area faces get ``(0, 0, 0)``.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    ndarray of float64, shape (m, 3)
        ``n = (b − a) × (c − a) / |(b − a) × (c − a)|``.
    """
    F = np.asarray(F)
    out = None
    for s in blocks(max(len(F), 1)):  # per face: no (m, 3) temporary besides the result
        n = face_cross(V, F[s])
        norm = np.linalg.norm(n, axis=1, keepdims=True)
        if out is None:
            out = np.zeros((len(F), 3), dtype=n.dtype)
        np.divide(n, norm, out=out[s], where=norm > 0)
    return out


def dihedral_angles(normals: np.ndarray, edge_faces: np.ndarray) -> np.ndarray:
    """Angle between the normals of the two faces of each edge, radians in ``[0, π]``.

    Parameters
    ----------
    normals : ndarray, shape (m, 3)
        Unit face normals (:func:`face_normals`), computed once per frame.
    edge_faces : ndarray of int, shape (e, 2)
        The two faces of each edge, from :func:`edge_faces`.

    Returns
    -------
    ndarray, shape (e,)
        0 where the surface is flat across the edge, π where it folds back onto itself
        (METHODS §1 calls this the dihedral angle of the face pair).

    Notes
    -----
    ``atan2(|n1 × n2|, n1 · n2)`` is accurate near 0 and π, where ``arccos`` is not.
    """
    N, EF = np.asarray(normals, dtype=np.float64), np.asarray(edge_faces)
    out = np.empty(len(EF))
    for s in blocks(len(EF)):  # per edge: no (e, 3) temporaries
        n1, n2 = N[EF[s, 0]], N[EF[s, 1]]
        np.arctan2(np.linalg.norm(np.cross(n1, n2), axis=1), np.einsum("ij,ij->i", n1, n2),
                   out=out[s])
    return out


def self_intersections(
    V: np.ndarray, F: np.ndarray, *, include_adjacent: bool = False,
    plan: SelfIntersectionPlan | None = None, precision: str = "float64",
) -> tuple[int, np.ndarray]:
    """Intersecting pairs of non-adjacent faces (METHODS §1), libigl's pair set, fast.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    include_adjacent : bool
        Also count pairs that share a vertex but cross beyond it (default False: METHODS
        §1 counts non-adjacent pairs; such crossings are folds and counted there).
    plan : SelfIntersectionPlan, optional
        What the test needs of ``F`` alone (:meth:`SelfIntersectionPlan.build`), built
        once per body and reused across its frames; built here when not given.
    precision : {"float64", "float32"}
        The coordinates as a file stores them (:func:`as_written`): ``"float32"`` counts
        the pairs of the binary (or ASCII) STL frame, whose corners are float32.

    Returns
    -------
    count : int
        Number of intersecting face pairs.
    pairs : ndarray of int64, shape (count, 2)
        The pairs, smaller face index first, in lexicographic order.

    Notes
    -----
    The pairs are those of ``igl.predicates.find_self_intersections`` (libigl 2.6) on
    the same coordinates, found by :func:`undulate.mesh.intersect.pairs.self_intersections`
    (a bounded floating-point test, libigl's predicates only where the bound cannot
    decide; docs/self_intersections.md).  libigl does not report two faces whose only
    contact is their shared vertex or edge, but it does report faces sharing a vertex
    that also cross elsewhere, and faces folded flat onto a shared edge; those are
    removed here unless ``include_adjacent``.  :func:`libigl_self_intersections` is
    the same count by libigl alone, the independent reference of the tests.
    """
    pairs = find_self_intersections(V, F, plan=plan, precision=precision)
    return _non_adjacent(F, pairs, include_adjacent)


def libigl_self_intersections(
    V: np.ndarray, F: np.ndarray, *, include_adjacent: bool = False,
    precision: str = "float64",
) -> tuple[int, np.ndarray]:
    """:func:`self_intersections` by libigl's exact predicates alone (the reference).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    include_adjacent : bool
        As :func:`self_intersections`.
    precision : {"float64", "float32"}
        As :func:`self_intersections`.

    Returns
    -------
    count : int
        Number of intersecting face pairs.
    pairs : ndarray of int64, shape (count, 2)
        The pairs, smaller face index first, in lexicographic order.

    Notes
    -----
    ``igl.predicates.find_self_intersections(V, F, False)`` returns ``(found, IF, CP)``:
    the pair list ``IF`` and a coplanarity flag per pair.  It costs about 330 reference
    passes per frame at 1 M triangles (docs/performance.md), so the runs use
    :func:`self_intersections`.
    """
    import igl.predicates  # heavy import, only needed here

    Vc = as_written(V, precision)
    Fc = np.ascontiguousarray(F, dtype=np.int64)
    result = igl.predicates.find_self_intersections(Vc, Fc, False)
    pairs = np.asarray(result[1], dtype=np.int64).reshape(-1, 2)
    if pairs.size:
        pairs = unique_rows(np.sort(pairs, axis=1))[0]
    return _non_adjacent(Fc, pairs, include_adjacent)


def _non_adjacent(F: np.ndarray, pairs: np.ndarray,
                  include_adjacent: bool) -> tuple[int, np.ndarray]:
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) and not include_adjacent:
        pairs = pairs[~pairs_share_vertex(np.asarray(F), pairs)]
    return int(len(pairs)), pairs


def pairs_share_vertex(F: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """Mask (k,) of face pairs ``(f, g)`` that have at least one vertex in common."""
    A, B = F[pairs[:, 0]], F[pairs[:, 1]]
    return (A[:, :, None] == B[:, None, :]).any(axis=(1, 2))


def edge_stretch(V0: np.ndarray, V: np.ndarray, edges: np.ndarray) -> tuple[float, float]:
    """Smallest and largest edge length ratio ``|e_t| / |e_0|`` (METHODS §1, stretch).

    Parameters
    ----------
    V0 : ndarray, shape (n, 3)
        Prone vertices.
    V : ndarray, shape (n, 3)
        Deformed vertices.
    edges : ndarray of int, shape (e, 2)
        Edges, e.g. :func:`edges_unique`.

    Returns
    -------
    (float, float)
        ``min`` and ``max`` of the ratio over the edges.

    Raises
    ------
    MeshDefectError
        When a prone edge has zero length (the ratio is undefined).
    """
    l0 = np.linalg.norm(V0[edges[:, 1]] - V0[edges[:, 0]], axis=1)
    if (l0 <= 0).any():
        k = int(np.flatnonzero(l0 <= 0)[0])
        raise MeshDefectError(
            f"mesh: {int((l0 <= 0).sum())} prone edges have zero length (first: vertices "
            f"{edges[k, 0]}-{edges[k, 1]}); merge the duplicate vertices"
        )
    r = np.linalg.norm(V[edges[:, 1]] - V[edges[:, 0]], axis=1) / l0
    return float(r.min()), float(r.max())
