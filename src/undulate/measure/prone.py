"""What every frame is measured against: the prone body's measures, topology and skeleton line.

METHODS §1: volume, area and skeleton length of the prone body, its face normals,
edges, creases and edge lengths, computed once per run.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from undulate.body.body import Body
from undulate.body.layout import axial_order
from undulate.deform.pose import Deformation
from undulate.kernel_cache import cold
from undulate.measure.folds import CREASE_ANGLE
from undulate.mesh.integrity import dihedral_angles, face_normals, self_intersections
from undulate.mesh.intersect.pairs import as_written, check_precision, detector_kernels, run_plan
from undulate.mesh.measures import area, blocks, polyline_length, volume
from undulate.mesh.topology import edge_face_table
from undulate.vocabulary import PIVOT_NAMES


@dataclass(frozen=True)
class ProneReference:
    """What every frame is measured against: the prone body's measures and topology.

    The arrays are stored once, in the layout the compiled measure pass reads
    (:class:`undulate.measure.metrics.MeasureKernel`, which keeps no copies of them):
    vertices numbered by their rank along the body axis, faces in the order of
    their smallest such rank, edges likewise.  Indices are int32 where they fit.

    Attributes
    ----------
    V0, A0, L0 : float
        Prone volume (m³), area (m²) and skeleton length (m).
    vertex_order : ndarray of int, shape (n,)
        Layout vertex ``k`` is body vertex ``vertex_order[k]``.
    face_order : ndarray of int, shape (m,)
        Layout face ``k`` is body face ``face_order[k]``.
    faces : ndarray of int, shape (m, 3)
        ``F[face_order]`` on layout vertex numbers.
    normals : ndarray, shape (m, 3)
        Prone unit normals of the layout faces.
    edges : ndarray of int, shape (e, 2)
        Unique edges on layout vertex numbers (body vertices ``vertex_order[edges]``).
    edge_faces : ndarray of int, shape (e, 2)
        The two layout faces of each edge (body faces ``face_order[edge_faces]``).
    creased : ndarray of bool, shape (e,)
        Edges whose prone dihedral angle already exceeds 150°.
    edge_length0 : ndarray, shape (e,)
        Prone edge lengths.
    intersecting_pairs : ndarray of int64, shape (k,), optional
        The prone mesh's own self-intersecting face pairs (body face numbers) as
        sorted keys :func:`pair_keys`; None when not checked.  A frame's pairs not
        among them are the ones the motion added.
    intersection_precision : {"float64", "float32"}
        The coordinates the self-intersection test runs on: the frame in the input's
        coordinates as the run's files store it (:func:`written_vertices`); the prone
        pairs are counted the same way.
    """

    V0: float
    A0: float
    L0: float
    vertex_order: np.ndarray
    face_order: np.ndarray
    faces: np.ndarray
    normals: np.ndarray
    edges: np.ndarray
    edge_faces: np.ndarray
    creased: np.ndarray
    edge_length0: np.ndarray
    intersecting_pairs: np.ndarray | None = None
    intersection_precision: str = "float64"
    #: Self-intersection plans built for this reference (one body at a time): what the
    #: test needs of the faces alone, built once and reused by every frame.
    _plans: list = field(default_factory=list, repr=False, compare=False)
    #: Compiled measure kernels built for this reference, keyed by the faces array.
    _kernels: list = field(default_factory=list, repr=False, compare=False)

    @classmethod
    def of(cls, body: Body, prone_skeleton: np.ndarray) -> ProneReference:
        """Compute the reference of ``body`` with the method's prone skeleton line (k, 3)."""
        V, F = body.V, np.asarray(body.F)
        n, m = len(V), len(F)
        it = np.int32 if max(n, m) < 2**31 - 1 else np.int64
        vorder = axial_order(V).astype(it)
        vrank = np.empty(n, dtype=it)
        vrank[vorder] = np.arange(n, dtype=it)
        faces = vrank[F]
        forder = np.argsort(faces.min(axis=1), kind="stable").astype(it)
        faces = np.ascontiguousarray(faces[forder])
        frank = np.empty(m, dtype=it)
        frank[forder] = np.arange(m, dtype=it)
        # edge_faces with less memory, then the layout numbers, edges in the
        # order of their smaller vertex
        edges, ef = edge_face_table(F, compact=True)
        edges = vrank[edges]
        del vrank
        eorder = np.argsort(edges.min(axis=1), kind="stable")
        edges = np.ascontiguousarray(edges[eorder])
        ef = np.ascontiguousarray(frank[ef[eorder]])
        del eorder, frank
        # per face and per edge: the same values as on the body's own numbering
        N0 = face_normals(V, F[forder])
        creased = dihedral_angles(N0, ef) > CREASE_ANGLE
        length0 = np.empty(len(edges))
        for s in blocks(len(edges)):  # no (e, 3) temporaries
            e = vorder[edges[s]]
            length0[s] = np.linalg.norm(V[e[:, 1]] - V[e[:, 0]], axis=1)
        return cls(
            V0=volume(V, F), A0=area(V, F), L0=polyline_length(prone_skeleton),
            vertex_order=vorder, face_order=forder, faces=faces, normals=N0, edges=edges,
            edge_faces=ef, creased=creased, edge_length0=length0,
        )


def pair_keys(pairs: np.ndarray, n_faces: int) -> np.ndarray:
    """Sorted unique int64 keys ``min · m + max`` of face pairs (k, 2), order-free.

    Parameters
    ----------
    pairs : ndarray of int, shape (k, 2)
        Face index pairs.
    n_faces : int
        Number of faces ``m``.

    Returns
    -------
    ndarray of int64, shape (k',)
        One key per distinct unordered pair.
    """
    P = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    return np.unique(P.min(axis=1) * np.int64(n_faces) + P.max(axis=1))


def with_prone_intersections(ref: ProneReference, body: Body, *,
                             precision: str = "float64") -> ProneReference:
    """The reference with the prone mesh's own self-intersecting pairs counted (METHODS §1).

    Parameters
    ----------
    ref : ProneReference
        The prone reference of ``body``.
    body : Body
        The prone body.
    precision : {"float64", "float32"}
        Coordinates as the run writes them (:func:`written_vertices`); every frame is
        then checked at the same precision.

    Returns
    -------
    ProneReference
        ``ref`` with ``intersecting_pairs`` and ``intersection_precision`` set; the
        self-intersection plan of ``body`` is built here and kept for the frames.
    """
    check_precision(precision)
    ref = dataclasses.replace(ref, intersection_precision=precision)
    _, pairs = self_intersections(written_vertices(body, body.V, precision), body.F,
                                  plan=intersection_plan(ref, body))
    return dataclasses.replace(ref, intersecting_pairs=pair_keys(pairs, body.n_faces))


def written_vertices(body: Body, V: np.ndarray, precision: str = "float64") -> np.ndarray:
    """Vertices ``V`` (n, 3) of ``body`` as a frame file stores them, float64.

    Parameters
    ----------
    body : Body
        The body (its ``frame`` maps body-frame metres to the input's coordinates).
    V : ndarray, shape (n, 3)
        Posed vertices in the body frame (m).
    precision : {"float64", "float32"}
        ``"float32"`` for STL, glTF and USD, ``"float64"`` for VTK and OpenFOAM
        (:data:`undulate.vocabulary.FORMAT_PRECISION`).

    Returns
    -------
    ndarray, shape (n, 3), float64
        ``body.frame.to_input(V)`` rounded to ``precision``: every writer passes the
        frame through the same ``to_input`` (input units, axes and origin, METHODS §7)
        and stores that, so these are the corners a reader of the file gets.
    """
    return as_written(body.frame.to_input(V), precision)


def intersection_plan(ref: ProneReference, body: Body):
    """The self-intersection plan of ``body``'s faces, built once, kept on ``ref``.

    Compiled (:class:`SelfIntersectionPlan`), or libigl's while the compiled detector is
    not in numba's cache and the mesh is small (:func:`~undulate.mesh.intersect.pairs.run_plan`).
    """
    for F, plan in ref._plans:
        if F is body.F:
            return plan
    compiled = not cold(detector_kernels())
    plan = run_plan(written_vertices(body, body.V), body.F, compiled=compiled)
    ref._plans[:] = [(body.F, plan)]  # one body at a time
    return plan


def prone_skeleton(deformation: Deformation, body: Body) -> np.ndarray:
    """Prone skeleton line (k, 3) of a method (METHODS §1).

    A method may define its own :attr:`~undulate.deform.pose.Deformation.prone_skeleton`
    (the hybrid's curved spine); otherwise a fish has the straight backbone from nose
    to tail (2001 points) and a human the bone chain through its pivot landmarks.
    """
    sk = deformation.prone_skeleton
    if sk is not None:
        return np.asarray(sk, dtype=np.float64)
    lm = body.landmarks
    if body.kind == "fish":
        s = np.linspace(0.0, 1.0, 2001)[:, None]
        return lm["nose"] + s * (lm["tail"] - lm["nose"])
    return np.array([lm[n] for n in PIVOT_NAMES], dtype=np.float64)
