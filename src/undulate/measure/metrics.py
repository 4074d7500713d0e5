"""Measures of one posed frame against the prone reference (METHODS §1).

The same code for every method: volume, area, skeleton length, folds, creases and
edge stretch by one compiled pass over the faces and a crease test on the few edges
that can crease (:class:`MeasureKernel`, kernels in
:mod:`undulate.measure.metrics_nb`), the exact self-intersection test separately;
:func:`measure_pose_reference` is the numpy path they are tested against.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from undulate.body.body import Body
from undulate.deform.pose import Pose
from undulate.errors import ConfigError
from undulate.measure import metrics_nb
from undulate.measure.folds import (
    CREASE_ANGLE,
    CREASE_MARGIN,
    expected_normals,
    fold_faces,
    new_crease_mask,
)
from undulate.measure.prone import (
    ProneReference,
    intersection_plan,
    pair_keys,
    written_vertices,
)
from undulate.mesh.arrays import unsigned_indices
from undulate.mesh.integrity import (
    dihedral_angles,
    face_normals,
    pairs_share_vertex,
    self_intersections,
)
from undulate.mesh.measures import area, polyline_length, sums_origin, volume

#: Columns of ``metrics.csv``, in order.
METRIC_COLUMNS = (
    "frame", "t", "length", "volume", "area", "length_error_pct", "volume_error_pct",
    "area_deviation_pct", "folds", "self_intersections", "self_intersections_added",
    "stretch_min", "stretch_max", "self_intersections_adjacent",
)
#: ``cos 150°``: a dihedral angle above 150° between unit normals is a dot product below it.
COS_CREASE = math.cos(CREASE_ANGLE)
#: A face is *certified* in a frame when its normal lies within this angle of its prone
#: normal turned by its mean bend angle (the fold test's expected normal) and its
#: corners' bend angles spread by at most :data:`CERTIFIED_SPREAD` (rad).
CERTIFIED_TURN = math.radians(30.0)
CERTIFIED_SPREAD = math.radians(10.0)
#: Only an edge steeper than this prone can become a new crease between two certified
#: faces (rad; see :meth:`MeasureKernel.measure`): 150° − 2 (30° + 10°) = 70°, less a
#: margin for rounding.
STEEP_PRONE = CREASE_ANGLE - 2.0 * (CERTIFIED_TURN + CERTIFIED_SPREAD) - 1e-9


def spread_bound(spread: float) -> float:
    """Squared resultant ``r²`` below which three unit vectors can spread by more than ``spread``.

    Three angles within an arc ``s`` (``a ≤ b ≤ c``, ``c − a = s < π``) give
    ``r² = 3 + 2 cos s + 2 (cos(b − a) + cos(c − b)) ≤ 3 + 2 cos s + 4 cos(s/2)``, which
    falls as ``s`` grows (beyond ``π`` the middle angle at an end gives the largest,
    ``r² ≤ 5 + 4 cos s ≤ 1``); so ``r² ≥ 3 + 2 cos S + 4 cos(S/2)`` means the smallest
    arc holding the three (their spread on the circle) is at most ``S``.
    """
    return 3.0 + 2.0 * math.cos(spread) + 4.0 * math.cos(0.5 * spread)


@dataclass(frozen=True)
class FrameMetrics:
    """Measures of one frame (METHODS §1); errors relative to the prone body, in percent."""

    frame: int
    t: float
    length: float
    volume: float
    area: float
    length_error_pct: float
    volume_error_pct: float
    area_deviation_pct: float
    folds: int
    self_intersections: int
    stretch_min: float
    stretch_max: float
    fold_faces: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, int))
    intersecting_faces: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, int))
    #: Self-intersecting pairs that the prone mesh does not have (-1: not checked).
    self_intersections_added: int = -1
    added_faces: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, int))
    #: Intersecting pairs of faces that share a vertex, which libigl also reports and
    #: ``self_intersections`` leaves out (-1: not checked): the two add up to libigl's
    #: count on the written frame.
    self_intersections_adjacent: int = -1
    #: The faces of ``fold_faces`` that turned over (the first part of the fold count,
    #: METHODS §1); the rest are the faces of new creases.
    flipped_faces: np.ndarray = field(repr=False, default_factory=lambda: np.zeros(0, int))
    #: The two faces (k, 2) of each new crease edge (the second part of the fold count).
    crease_face_pairs: np.ndarray = field(repr=False,
                                          default_factory=lambda: np.zeros((0, 2), int))

    def row(self) -> tuple:
        """Values in the order of :data:`METRIC_COLUMNS`."""
        return tuple(getattr(self, c) for c in METRIC_COLUMNS)


def measure_pose(
    ref: ProneReference, body: Body, pose: Pose, *, frame: int = 0, intersections: bool = True
) -> FrameMetrics:
    """Measure one posed frame against the prone reference (METHODS §1).

    Parameters
    ----------
    ref : ProneReference
        Prone measures and topology.
    body : Body
        The prone body (faces and bending axis).
    pose : Pose
        The frame as the method placed it.
    frame : int
        Frame index, for the record.
    intersections : bool
        Count self-intersecting face pairs (libigl's pair set on the frame as written,
        :func:`frame_intersections`); -1 is recorded when skipped.

    Returns
    -------
    FrameMetrics

    Notes
    -----
    Volume, area, length, folds, creases and stretch come from the compiled
    :class:`MeasureKernel` (a pass over the faces, then the edges that can crease; equal to
    :func:`measure_pose_reference` to rounding, fold face sets identical); the
    self-intersection test is separate.
    """
    m = measure_kernel(ref, body).measure(pose, frame=frame)
    if not intersections:
        return m
    return with_intersections(ref, body, m, pose.V)


def with_intersections(ref: ProneReference, body: Body, m: FrameMetrics,
                       V: np.ndarray) -> FrameMetrics:
    """``m`` with the frame's self-intersections counted (:func:`frame_intersections`).

    Parameters
    ----------
    ref : ProneReference
        Prone pairs, precision and plan.
    body : Body
        The body.
    m : FrameMetrics
        The frame's other measures.
    V : ndarray, shape (n, 3)
        Posed vertices in the body frame (m).

    Returns
    -------
    FrameMetrics
        With ``self_intersections``, ``intersecting_faces``, ``self_intersections_added``
        (pairs the prone mesh does not have, :func:`added_pairs`), ``added_faces`` and
        ``self_intersections_adjacent`` (libigl's pairs sharing a vertex).
    """
    _, every = frame_intersections(ref, body, V, include_adjacent=True)
    adjacent = pairs_share_vertex(body.F, every)
    pairs = every[~adjacent]
    si_faces = np.unique(pairs.ravel())
    added = added_pairs(ref, pairs, body.n_faces)
    return dataclasses.replace(m, self_intersections=len(pairs), intersecting_faces=si_faces,
                               self_intersections_added=len(added),
                               added_faces=np.unique(added.ravel()),
                               self_intersections_adjacent=int(adjacent.sum()))


def frame_intersections(ref: ProneReference, body: Body, V: np.ndarray, *,
                        include_adjacent: bool = False) -> tuple[int, np.ndarray]:
    """Self-intersecting pairs of non-adjacent faces of a frame as its files store it.

    Parameters
    ----------
    ref : ProneReference
        Its ``intersection_precision`` says how the frame is written; its plan of the
        faces (:func:`undulate.measure.prone.intersection_plan`) is built once and
        reused by every frame.
    body : Body
        The body (faces, and the frame into the input's coordinates).
    V : ndarray, shape (n, 3)
        Posed vertices in the body frame (m).
    include_adjacent : bool
        Also the pairs that share a vertex (libigl's whole set).

    Returns
    -------
    count : int
    pairs : ndarray of int64, shape (count, 2)
        As :func:`undulate.mesh.integrity.self_intersections` on
        :func:`undulate.measure.prone.written_vertices`: libigl's pairs on the written
        frame (METHODS §1).
    """
    W = written_vertices(body, V, ref.intersection_precision)
    return self_intersections(W, body.F, plan=intersection_plan(ref, body),
                              include_adjacent=include_adjacent)


def added_pairs(ref: ProneReference, pairs: np.ndarray, n_faces: int) -> np.ndarray:
    """The self-intersecting face pairs (k, 2) of a frame that the prone mesh does not have.

    Parameters
    ----------
    ref : ProneReference
        Its ``intersecting_pairs`` are the prone mesh's own (all pairs count as added
        when they were not checked).
    pairs : ndarray of int, shape (k, 2)
        The frame's self-intersecting face pairs.
    n_faces : int
        Number of faces.

    Returns
    -------
    ndarray of int64, shape (a, 2)
        The added pairs, each once.
    """
    P = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    keys = pair_keys(P, n_faces)
    if ref.intersecting_pairs is not None:
        keys = keys[~np.isin(keys, ref.intersecting_pairs)]
    return np.stack([keys // n_faces, keys % n_faces], axis=1)


def measure_pose_reference(
    ref: ProneReference, body: Body, pose: Pose, *, frame: int = 0, intersections: bool = True
) -> FrameMetrics:
    """:func:`measure_pose` by the vectorised numpy path (METHODS §1)."""
    V, F = pose.V, body.F
    L, vol, A = polyline_length(pose.skeleton), volume(V, F), area(V, F)
    normals = face_normals(V, F)
    N0 = np.empty_like(ref.normals)
    N0[ref.face_order] = ref.normals  # the body's face order
    expected = expected_normals(N0, F, pose.bend_angle, body.bend_axis)
    del N0
    flipped = fold_faces(normals, expected)
    edge_faces = ref.face_order[ref.edge_faces].astype(np.int64)  # body faces
    new_creases = new_crease_mask(dihedral_angles(normals, edge_faces),
                                  dihedral_angles(ref.normals, ref.edge_faces))
    folded = np.union1d(np.flatnonzero(flipped), edge_faces[new_creases].ravel())
    if intersections:
        n_all, every = frame_intersections(ref, body, V, include_adjacent=True)
        pairs = every[~pairs_share_vertex(F, every)]
        n_si, n_adj = len(pairs), n_all - len(pairs)
        si_faces = np.unique(pairs.ravel())
        added = added_pairs(ref, pairs, len(F))
        n_added, added_faces = len(added), np.unique(added.ravel())
    else:
        n_si, si_faces, n_adj = -1, np.zeros(0, np.int64), -1
        n_added, added_faces = -1, np.zeros(0, np.int64)
    edges = ref.vertex_order[ref.edges]  # body vertices
    lengths = np.linalg.norm(V[edges[:, 1]] - V[edges[:, 0]], axis=1) / ref.edge_length0
    return FrameMetrics(
        frame=frame, t=float(pose.t), length=L, volume=vol, area=A,
        length_error_pct=100.0 * (L - ref.L0) / ref.L0,
        volume_error_pct=100.0 * (vol - ref.V0) / ref.V0,
        area_deviation_pct=100.0 * (A - ref.A0) / ref.A0,
        folds=int(flipped.sum() + new_creases.sum()), self_intersections=int(n_si),
        stretch_min=float(lengths.min()), stretch_max=float(lengths.max()),
        fold_faces=folded, intersecting_faces=si_faces, self_intersections_added=n_added,
        added_faces=added_faces, self_intersections_adjacent=n_adj,
        flipped_faces=np.flatnonzero(flipped), crease_face_pairs=edge_faces[new_creases],
    )


@dataclass(frozen=True)
class MeasureKernel:
    """:func:`measure_pose` (without self-intersections): a face pass and a few edges.

    Attributes
    ----------
    ref : ProneReference
        Prone measures and topology, in the layout the passes read.
    F : ndarray of int, shape (m, 3)
        Faces in the layout order.
    bend_axis : int
        Column of the bending coordinate ``w``.
    face_order : ndarray of int, shape (m,)
        Body face of each layout face.
    normals, edge_faces, edges, creased, edge_length0 : ndarray
        The reference's arrays (shared, not copied).
    vertex_order : ndarray of int, shape (n,) or None
        Body vertex of each layout vertex, or None when ``F`` and ``edges`` are on the
        body's own vertex numbers.
    steep : ndarray of int
        The edges, not creased prone, whose prone dihedral angle exceeds
        :data:`STEEP_PRONE`, ascending.
    edge_table : tuple
        ``(first, edges sorted by smaller vertex, their edge numbers or None)``: the
        edges of a face by its vertices.
    """

    ref: ProneReference
    F: np.ndarray
    bend_axis: int
    face_order: np.ndarray
    normals: np.ndarray
    edge_faces: np.ndarray
    vertex_order: np.ndarray | None = None
    edges: np.ndarray | None = None
    creased: np.ndarray | None = None
    edge_length0: np.ndarray | None = None
    steep: np.ndarray | None = None
    edge_table: tuple | None = None

    @classmethod
    def build(cls, ref: ProneReference, body: Body, *, axial: bool = True) -> MeasureKernel:
        """Prepare the kernel for a body and its prone reference.

        With ``axial`` the work runs on the vertices in their order along the body
        axis (:func:`undulate.body.layout.axial_order`, the reference's layout): each frame's
        vertices are
        gathered once into that order, faces and edges refer to it, and faces are
        visited in the order of their smallest vertex, so the passes read memory nearly
        sequentially whatever the body's own vertex order (sums and counts do not
        depend on the order).  Without it faces and edges are renumbered to the body's
        vertices.  The reference's arrays are used as they are, not copied.
        """
        if len(ref.vertex_order) != len(body.V) or len(ref.face_order) != len(body.F):
            raise ConfigError(
                f"MeasureKernel: the reference has {len(ref.vertex_order)} vertices and "
                f"{len(ref.face_order)} faces, the body {len(body.V)} and {len(body.F)}; "
                "build the reference on this body (ProneReference.of)")
        F, edges, vorder = ref.faces, ref.edges, ref.vertex_order
        if not axial:
            F, edges = np.ascontiguousarray(vorder[F]), np.ascontiguousarray(vorder[edges])
            vorder = None
        elif np.array_equal(vorder, np.arange(len(vorder))):
            vorder = None  # a body laid out at load is in axial order already: no gather
        prone = dihedral_angles(ref.normals, ref.edge_faces)
        steep = np.flatnonzero(~ref.creased & (prone > STEEP_PRONE))
        return cls(ref=ref, F=F, bend_axis=int(body.bend_axis), face_order=ref.face_order,
                   normals=ref.normals, edge_faces=ref.edge_faces, vertex_order=vorder,
                   edges=edges, creased=ref.creased, edge_length0=ref.edge_length0,
                   steep=steep, edge_table=_edge_table(edges, len(body.V)))

    def measure(self, pose: Pose, *, frame: int = 0) -> FrameMetrics:
        """Measures of one frame, equal to ``measure_pose(..., intersections=False)``.

        Notes
        -----
        METHODS §1.  Equivalences used: a turn above 90° is a negative dot product
        with the expected normal; a dihedral angle above 150° between unit normals is
        a dot product below ``cos 150°`` (only such edges have their angles, now and
        prone, computed for the margin of :func:`~undulate.measure.folds.new_crease_mask`).

        One pass over the faces gives the volume, the area and the flipped faces, and
        certifies faces (:data:`CERTIFIED_TURN`, :data:`CERTIFIED_SPREAD`);
        the crease test then runs on the few edges that can be new creases.  For an
        edge of faces ``f`` and ``g`` with normals ``n̂``, expected normals
        ``m = R(θ̄) N0`` and corner angles spreading by ``s``, the triangle inequality
        on the sphere gives ``∠(n̂_f, n̂_g) ≤ ∠(n̂_f, m_f) + ∠(m_f, m_g) + ∠(m_g, n̂_g)``
        and ``∠(m_f, m_g) ≤ θ0 + |θ̄_f − θ̄_g| ≤ θ0 + s_f + s_g`` (a turn by ``φ`` moves a
        unit vector by at most ``φ``; a circular mean lies within its angles' range), so
        between two certified faces ``θ ≤ θ0 + 80°``: only an edge steeper than 70°
        prone (:attr:`steep`) or with a face not certified can pass 150°.  Those are
        tested exactly as every edge was, so the crease set is the same.  The stretch
        is a pass over the edges of its own.
        """
        ref = self.ref
        V = np.ascontiguousarray(pose.V, dtype=np.float64)
        ang = np.ascontiguousarray(pose.bend_angle, dtype=np.float64)
        o = sums_origin(V)  # conditions the volume sums
        if self.vertex_order is not None:
            Vr, ar = np.empty_like(V), np.empty_like(ang)
            metrics_nb.gather_rows(V, ang, self.vertex_order, Vr, ar)
            V, ang = Vr, ar
        state = np.empty(len(self.F), dtype=np.uint8)
        vol, A, nflip, nopen = metrics_nb.measure_faces(
            V, unsigned_indices(self.F), self.normals, ang, self.bend_axis, o,
            math.cos(CERTIFIED_TURN), spread_bound(CERTIFIED_SPREAD), state)
        s2min, s2max = metrics_nb.edge_stretch(V, unsigned_indices(self.edges), self.edge_length0)
        cand = self.steep
        if nopen:
            fe = _edges_of(self.F, np.flatnonzero(state != metrics_nb.FACE_CERTIFIED),
                           self.edge_table)
            cand = np.union1d(cand, fe[fe >= 0])
        new_edges = cand[self._new_creases(V, cand)]
        del V
        L = metrics_nb.polyline(np.ascontiguousarray(pose.skeleton, dtype=np.float64))
        if nflip or len(new_edges):  # body face numbers
            flipped = state == metrics_nb.FACE_FLIPPED
            flipped_faces = np.sort(self.face_order[flipped].astype(np.int64))
            pairs = self.face_order[self.edge_faces[new_edges]].astype(np.int64)
            fold_faces = np.union1d(flipped_faces, pairs)
        else:
            flipped_faces = fold_faces = np.zeros(0, np.int64)
            pairs = np.zeros((0, 2), np.int64)
        smin = math.sqrt(s2min)
        smax = math.sqrt(s2max) if s2max >= 0 else s2max  # no edge: (inf, -inf)
        return FrameMetrics(
            frame=frame, t=float(pose.t), length=L, volume=vol, area=A,
            length_error_pct=100.0 * (L - ref.L0) / ref.L0,
            volume_error_pct=100.0 * (vol - ref.V0) / ref.V0,
            area_deviation_pct=100.0 * (A - ref.A0) / ref.A0,
            folds=int(nflip + len(new_edges)), self_intersections=-1,
            stretch_min=float(smin), stretch_max=float(smax),
            fold_faces=fold_faces, intersecting_faces=np.zeros(0, np.int64),
            flipped_faces=flipped_faces, crease_face_pairs=pairs,
        )

    def _new_creases(self, V: np.ndarray, cand: np.ndarray) -> np.ndarray:
        """Mask of the edges ``cand`` that are new creases of the frame ``V`` (layout order)."""
        new = np.empty(len(cand), dtype=np.bool_)
        metrics_nb.candidate_creases(V, self.F, np.ascontiguousarray(cand), self.edge_faces,
                                     self.creased, self.normals, COS_CREASE, CREASE_ANGLE,
                                     CREASE_MARGIN, new)
        return new


def _edge_table(edges: np.ndarray, n: int) -> tuple:
    """``(first, sorted edges, their numbers or None)``: the edges by their smaller vertex."""
    lo = edges.min(axis=1) if len(edges) else np.zeros(0, edges.dtype)
    ids = None
    if np.any(lo[1:] < lo[:-1]):
        ids = np.argsort(lo, kind="stable")
        edges, lo = np.ascontiguousarray(edges[ids]), lo[ids]
    first = np.searchsorted(lo, np.arange(n + 1)).astype(np.int64)
    return first, edges, ids


def _edges_of(F: np.ndarray, faces: np.ndarray, table: tuple) -> np.ndarray:
    """The edge numbers (3 k,) of faces ``faces`` (corners 0–1, 1–2, 2–0); −1 if not found."""
    first, edges, ids = table
    out = np.empty(3 * len(faces), dtype=np.int64)
    metrics_nb.edges_of_faces(F, np.ascontiguousarray(faces), edges, first, out)
    if ids is not None:
        out = np.where(out >= 0, ids[np.maximum(out, 0)], -1)
    return out


def measure_kernel(ref: ProneReference, body: Body) -> MeasureKernel:
    """The compiled :class:`MeasureKernel` of ``ref`` on ``body``, built once, kept on ``ref``."""
    for F, bend_axis, k in ref._kernels:
        if F is body.F and bend_axis == body.bend_axis:
            return k
    k = MeasureKernel.build(ref, body)
    ref._kernels[:] = [(body.F, body.bend_axis, k)]  # one body at a time
    return k
