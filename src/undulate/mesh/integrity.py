"""Mesh integrity of a deformed surface: folds, creases, self-intersections, stretch.

METHODS §1 "Mesh integrity" (paper Figs 11/12, "overlapping" and "over-stretching"):

- ``folds``: faces whose normal turns by more than 90° against the normal the face would
  have if it moved rigidly with its body part (:func:`fold_faces`), plus edges whose
  dihedral angle exceeds 150° and did not in the prone mesh (:func:`crease_edges`);
- ``self_intersections``: intersecting pairs of non-adjacent faces;
- ``stretch``: min and max over edges of ``|e_t| / |e_0|``.

The edge tables depend on the faces only, so they are computed once from the prone mesh
and passed to every frame.
"""

from __future__ import annotations

import numpy as np

from undulate.deform.pose import rotate_in_plane
from undulate.errors import MeshDefectError
from undulate.mesh.measures import blocks, face_cross

# Tolerances of METHODS §1, in one place.
FOLD_ANGLE = np.pi / 2  # a face normal turned by more than this (against expected) is folded
CREASE_ANGLE = np.deg2rad(150.0)  # normals of edge neighbours further apart than this: crease


def unique_rows(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Distinct rows of an integer array, by one stable lexicographic sort.

    Parameters
    ----------
    A : ndarray of int, shape (k, c)
        Rows.

    Returns
    -------
    rows : ndarray, shape (u, c)
        Distinct rows in lexicographic order.
    first : ndarray of int64, shape (u,)
        Index in ``A`` of the first occurrence of each distinct row.
    inverse : ndarray of int64, shape (k,)
        ``rows[inverse] == A``.
    counts : ndarray of int64, shape (u,)
        Occurrences of each distinct row.
    """
    A = np.asarray(A)
    order = np.lexsort(A.T[::-1])  # stable: equal rows keep their input order
    S = A[order]
    new = np.ones(len(A), dtype=bool)
    new[1:] = (S[1:] != S[:-1]).any(axis=1)
    group = np.cumsum(new) - 1
    inverse = np.empty(len(A), dtype=np.int64)
    inverse[order] = group
    counts = np.diff(np.flatnonzero(np.append(new, True)))
    return S[new], order[new].astype(np.int64), inverse, counts


def half_edges(F: np.ndarray) -> np.ndarray:
    """Directed edges ``(F[f,0],F[f,1]), (F[f,1],F[f,2]), (F[f,2],F[f,0])``, shape (3m, 2).

    Half-edge ``h`` belongs to face ``h // 3``.
    """
    F = np.asarray(F, dtype=np.int64)
    return F[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)


def edge_table(F: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Undirected edges of ``F`` and the map from half-edges to them.

    Parameters
    ----------
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    edges : ndarray of int64, shape (e, 2)
        Distinct undirected edges, smaller vertex first, in lexicographic order.
    inverse : ndarray of int64, shape (3m,)
        Edge of each half-edge of :func:`half_edges`.
    counts : ndarray of int64, shape (e,)
        Faces using each edge (2 everywhere on a closed manifold surface).
    """
    he = np.sort(half_edges(F), axis=1)
    edges, _, inverse, counts = unique_rows(he)
    return edges, inverse, counts


def edges_unique(F: np.ndarray) -> np.ndarray:
    """Distinct undirected edges ``(e, 2)`` of ``F``, smaller vertex index first."""
    return edge_table(F)[0]


def edge_faces(F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The edges of a closed manifold mesh and the two faces on each.

    Parameters
    ----------
    F : ndarray of int, shape (m, 3)
        Faces of a closed manifold surface.

    Returns
    -------
    edges : ndarray of int64, shape (e, 2)
        :func:`edges_unique` of ``F``.
    faces : ndarray of int64, shape (e, 2)
        ``faces[k]`` are the two faces sharing ``edges[k]``, in face order.

    Raises
    ------
    MeshDefectError
        When some edge is used by one face (open surface) or more than two (non-manifold).

    Notes
    -----
    Depends on ``F`` only: compute it once on the prone mesh and pass it to every frame.
    """
    edges, inverse, counts = edge_table(F)
    if (counts != 2).any():
        n_open, n_nm = int((counts == 1).sum()), int((counts > 2).sum())
        raise MeshDefectError(
            f"mesh: edge-face table needs a closed manifold surface, but {n_open} edges are "
            f"on a boundary and {n_nm} are shared by more than two faces; repair the mesh"
        )
    order = np.argsort(inverse, kind="stable")  # half-edges grouped by edge, two each
    return edges, (order // 3).reshape(-1, 2)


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


def crease_edges(
    V: np.ndarray,
    F: np.ndarray,
    edge_faces: np.ndarray,
    *,
    normals: np.ndarray | None = None,
    threshold: float = CREASE_ANGLE,
) -> np.ndarray:
    """Mask (e,) of edges whose dihedral angle exceeds ``threshold`` (default 150°)."""
    N = face_normals(V, F) if normals is None else normals
    return dihedral_angles(N, edge_faces) > threshold


def crease_pairs(
    V: np.ndarray,
    F: np.ndarray,
    edge_faces: np.ndarray,
    prone_creased: np.ndarray,
    *,
    normals: np.ndarray | None = None,
) -> np.ndarray:
    """Indices of edges creased beyond 150° that were not creased in the prone mesh.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Deformed vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    edge_faces : ndarray of int, shape (e, 2)
        The faces of each edge, from :func:`edge_faces`.
    prone_creased : ndarray of bool, shape (e,)
        :func:`crease_edges` of the prone mesh (a real scan has creases already).
    normals : ndarray, shape (m, 3), optional
        Unit face normals of ``V``, if already computed.

    Returns
    -------
    ndarray of int64, shape (k,)
        New crease edges (METHODS §1, folds, second part).
    """
    prone_creased = np.asarray(prone_creased, dtype=bool)
    if prone_creased.shape != (len(edge_faces),):
        raise ValueError(
            f"prone_creased must have shape ({len(edge_faces)},), got {prone_creased.shape}"
        )
    now = crease_edges(V, F, edge_faces, normals=normals)
    return np.flatnonzero(now & ~prone_creased)


def expected_normals(N0: np.ndarray, F: np.ndarray, bend_angle: np.ndarray, w: int) -> np.ndarray:
    """Prone face normals turned by the local rotation of the deformation.

    Parameters
    ----------
    N0 : ndarray, shape (m, 3)
        Unit normals of the prone faces.
    F : ndarray of int, shape (m, 3)
        Faces.
    bend_angle : ndarray, shape (n,)
        Per-vertex rotation in the bending plane, radians (:class:`~undulate.deform.pose.Pose`).
    w : int
        Bending coordinate (1 fish, 2 human).

    Returns
    -------
    ndarray, shape (m, 3)
        ``R_w(θ_f) N0_f`` with ``θ_f`` the circular mean of the angles of the face's three
        vertices (METHODS §1: "after removing the rigid rotation of its body part").
    """
    th = np.asarray(bend_angle, dtype=np.float64)[F]
    theta = np.arctan2(np.sin(th).mean(axis=1), np.cos(th).mean(axis=1))
    return rotate_in_plane(N0, theta, w)


def fold_faces(normals: np.ndarray, expected_normals: np.ndarray) -> np.ndarray:
    """Mask (m,) of faces whose normal turned by more than 90° against the expected one.

    Parameters
    ----------
    normals : ndarray, shape (m, 3)
        Unit normals of the deformed faces (:func:`face_normals`).
    expected_normals : ndarray, shape (m, 3)
        Normals the faces would have after a rigid motion (:func:`expected_normals`).

    Returns
    -------
    ndarray of bool, shape (m,)
        Angle between ``n_f`` and ``ê_f`` above 90° (METHODS §1, folds, first part).
        A face collapsed to zero area has no normal and is not counted here.
    """
    N, E = np.asarray(normals, dtype=np.float64), expected_normals
    E = np.asarray(E, dtype=np.float64)
    if E.shape != N.shape:
        raise ValueError(f"expected_normals must have shape {N.shape}, got {E.shape}")
    out = np.empty(len(N), dtype=bool)
    for s in blocks(len(N)):  # per face: no (m, 3) temporaries
        n, e = N[s], E[s]
        out[s] = np.arctan2(np.linalg.norm(np.cross(n, e), axis=1),
                            np.einsum("ij,ij->i", n, e)) > FOLD_ANGLE
    return out


def count_folds(
    V: np.ndarray,
    F: np.ndarray,
    expected_normals: np.ndarray,
    edge_faces: np.ndarray,
    prone_creased: np.ndarray,
) -> tuple[int, np.ndarray]:
    """Folds of a deformed surface: folded faces plus new crease edges (METHODS §1).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Deformed vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    expected_normals : ndarray, shape (m, 3)
        From :func:`expected_normals`.
    edge_faces : ndarray of int, shape (e, 2)
        The faces of each edge, from :func:`edge_faces` of the prone mesh.
    prone_creased : ndarray of bool, shape (e,)
        From :func:`crease_edges` of the prone mesh.

    Returns
    -------
    count : int
        Number of folded faces plus number of new crease edges.
    faces : ndarray of int64
        Sorted indices of the faces involved (folded faces and both faces of each new
        crease edge), to say where the surface folds.
    """
    N = face_normals(V, F)
    folded = np.flatnonzero(fold_faces(N, expected_normals))
    creased = crease_pairs(V, F, edge_faces, prone_creased, normals=N)
    faces = np.union1d(folded, edge_faces[creased].ravel()).astype(np.int64)
    return int(len(folded) + len(creased)), faces


def self_intersections(
    V: np.ndarray, F: np.ndarray, *, include_adjacent: bool = False
) -> tuple[int, np.ndarray]:
    """Intersecting pairs of faces, by exact predicates (libigl).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    include_adjacent : bool
        Also count pairs that share a vertex but cross beyond it (default False: METHODS
        §1 counts non-adjacent pairs; such crossings are folds and counted there).

    Returns
    -------
    count : int
        Number of intersecting face pairs.
    pairs : ndarray of int64, shape (count, 2)
        The pairs, smaller face index first.

    Notes
    -----
    ``igl.predicates.find_self_intersections`` (libigl 2.6) returns ``(found, IF, CP)``:
    the pair list ``IF`` and a coplanarity flag per pair.  It does not report two faces
    whose only contact is their shared vertex or edge, but it does report faces sharing a
    vertex that also cross elsewhere; those are removed here unless ``include_adjacent``.
    """
    import igl.predicates  # heavy import, only needed here

    Vc = np.ascontiguousarray(V, dtype=np.float64)
    Fc = np.ascontiguousarray(F, dtype=np.int64)
    result = igl.predicates.find_self_intersections(Vc, Fc, False)
    pairs = np.asarray(result[1], dtype=np.int64).reshape(-1, 2)
    if pairs.size == 0:
        return 0, np.empty((0, 2), dtype=np.int64)
    pairs = unique_rows(np.sort(pairs, axis=1))[0]
    if not include_adjacent:
        pairs = pairs[~pairs_share_vertex(Fc, pairs)]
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
