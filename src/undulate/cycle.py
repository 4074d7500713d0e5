"""Run a deformation over the frames of one cycle and measure every frame (METHODS §1, §7).

The measures are one piece of code for every method: a :class:`ProneReference`
holds what is computed once from the prone body (its volume, area, skeleton
length, face normals, edges and creases), and :func:`measure_pose` compares a
posed frame with it.  :func:`run_cycle` streams the frames: each is measured,
handed to an optional sink (the writers) and dropped, so memory does not grow
with the number of frames.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from undulate.body.body import Body
from undulate.deform.pose import Deformation, Pose
from undulate.mesh import integrity
from undulate.mesh.measures import area, blocks, polyline_length, volume

#: Columns of ``metrics.csv``, in order.
METRIC_COLUMNS = (
    "frame", "t", "length", "volume", "area", "length_error_pct", "volume_error_pct",
    "area_deviation_pct", "folds", "self_intersections", "stretch_min", "stretch_max",
)

CREASE_ANGLE = integrity.CREASE_ANGLE


@dataclass(frozen=True)
class ProneReference:
    """What every frame is measured against: the prone body's measures and topology.

    The arrays are stored once, in the layout the compiled measure pass reads
    (:class:`undulate.kernels.MeasureKernel`, which keeps no copies of them):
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
    #: Compiled measure kernels built for this reference, keyed by the faces array.
    _kernels: list = field(default_factory=list, repr=False, compare=False)

    def kernel(self, body: Body):
        """The compiled :class:`undulate.kernels.MeasureKernel` of this reference on ``body``."""
        from undulate.kernels import MeasureKernel

        for F, w, k in self._kernels:
            if F is body.F and w == body.bend_axis:
                return k
        k = MeasureKernel.build(self, body)
        self._kernels[:] = [(body.F, body.bend_axis, k)]  # one body at a time
        return k

    @classmethod
    def of(cls, body: Body, prone_skeleton: np.ndarray) -> ProneReference:
        """Compute the reference of ``body`` with the method's prone skeleton line (k, 3)."""
        from undulate.kernels import axial_order, edge_face_table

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
        # integrity.edge_faces with less memory, then the layout numbers, edges in the
        # order of their smaller vertex
        edges, ef = edge_face_table(F, compact=True)
        edges = vrank[edges]
        del vrank
        eorder = np.argsort(edges.min(axis=1), kind="stable")
        edges = np.ascontiguousarray(edges[eorder])
        ef = np.ascontiguousarray(frank[ef[eorder]])
        del eorder, frank
        # per face and per edge: the same values as on the body's own numbering
        N0 = integrity.face_normals(V, F[forder])
        creased = integrity.dihedral_angles(N0, ef) > CREASE_ANGLE
        length0 = np.empty(len(edges))
        for s in blocks(len(edges)):  # no (e, 3) temporaries
            e = vorder[edges[s]]
            length0[s] = np.linalg.norm(V[e[:, 1]] - V[e[:, 0]], axis=1)
        return cls(
            V0=volume(V, F), A0=area(V, F), L0=polyline_length(prone_skeleton),
            vertex_order=vorder, face_order=forder, faces=faces, normals=N0, edges=edges,
            edge_faces=ef, creased=creased, edge_length0=length0,
        )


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
        Count self-intersecting face pairs (exact, libigl); -1 is recorded when skipped.

    Returns
    -------
    FrameMetrics

    Notes
    -----
    Volume, area, length, folds, creases and stretch come from the compiled
    :class:`undulate.kernels.MeasureKernel` (two passes, faces then edges; equal to
    :func:`measure_pose_reference` to rounding, fold face sets identical); the
    self-intersection test is separate.
    """
    m = ref.kernel(body).measure(pose, frame=frame)
    if not intersections:
        return m
    n_si, pairs = integrity.self_intersections(pose.V, body.F)
    si_faces = np.unique(np.asarray(pairs, dtype=np.int64).ravel())
    return dataclasses.replace(m, self_intersections=int(n_si), intersecting_faces=si_faces)


def measure_pose_reference(
    ref: ProneReference, body: Body, pose: Pose, *, frame: int = 0, intersections: bool = True
) -> FrameMetrics:
    """:func:`measure_pose` by the vectorised numpy path (METHODS §1)."""
    V, F = pose.V, body.F
    L, vol, A = polyline_length(pose.skeleton), volume(V, F), area(V, F)
    N = integrity.face_normals(V, F)
    N0 = np.empty_like(ref.normals)
    N0[ref.face_order] = ref.normals  # the body's face order
    expected = integrity.expected_normals(N0, F, pose.bend_angle, body.bend_axis)
    del N0
    flipped = integrity.fold_faces(N, expected)
    edge_faces = ref.face_order[ref.edge_faces].astype(np.int64)  # body faces
    dihedral = integrity.dihedral_angles(N, edge_faces)
    new_creases = (dihedral > CREASE_ANGLE) & ~ref.creased
    fold_faces = np.union1d(np.flatnonzero(flipped), edge_faces[new_creases].ravel())
    if intersections:
        n_si, pairs = integrity.self_intersections(V, F)
        si_faces = np.unique(np.asarray(pairs, dtype=np.int64).ravel())
    else:
        n_si, si_faces = -1, np.zeros(0, np.int64)
    edges = ref.vertex_order[ref.edges]  # body vertices
    lengths = np.linalg.norm(V[edges[:, 1]] - V[edges[:, 0]], axis=1) / ref.edge_length0
    return FrameMetrics(
        frame=frame, t=float(pose.t), length=L, volume=vol, area=A,
        length_error_pct=100.0 * (L - ref.L0) / ref.L0,
        volume_error_pct=100.0 * (vol - ref.V0) / ref.V0,
        area_deviation_pct=100.0 * (A - ref.A0) / ref.A0,
        folds=int(flipped.sum() + new_creases.sum()), self_intersections=int(n_si),
        stretch_min=float(lengths.min()), stretch_max=float(lengths.max()),
        fold_faces=fold_faces, intersecting_faces=si_faces,
    )


@dataclass(frozen=True)
class CycleResult:
    """Measures of every frame of a cycle and the cycle summary (paper Tables 2–4).

    Attributes
    ----------
    method : str
        Method name.
    body : Body
        The body that was moved.
    reference : ProneReference
        Prone measures.
    metrics : list of FrameMetrics
        One entry per frame, frame k at ``t = k / K``.
    seconds : float
        Wall time of the deformation and measures, without output writing.
    interrupted : bool
        True when the run was stopped before the last frame.
    """

    method: str
    body: Body
    reference: ProneReference
    metrics: list
    seconds: float
    interrupted: bool = False
    defects: list = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        """One metric over the frames as an array."""
        return np.array([getattr(m, name) for m in self.metrics])

    def summary(self) -> dict:
        """Cycle summary with the keys of METHODS §7 (errors as mean/max of |e| in %)."""
        out = {
            "method": self.method, "body": self.body.name, "frames": len(self.metrics),
            "vertices": self.body.n_vertices, "faces": self.body.n_faces,
            "L0": self.reference.L0, "V0": self.reference.V0, "A0": self.reference.A0,
        }
        for key, col in (("length_error", "length_error_pct"), ("volume_error", "volume_error_pct"),
                         ("area_deviation", "area_deviation_pct")):
            a = np.abs(self.column(col)) if self.metrics else np.zeros(1)
            out[f"{key}_mean_pct"] = float(a.mean())
            out[f"{key}_max_pct"] = float(a.max())
        si = self.column("self_intersections") if self.metrics else np.zeros(1)
        out["folds_max"] = int(self.column("folds").max()) if self.metrics else 0
        out["self_intersections_max"] = int(si.max())
        out["self_intersections_checked_frames"] = int((si >= 0).sum())
        out["stretch_min"] = float(self.column("stretch_min").min()) if self.metrics else 1.0
        out["stretch_max"] = float(self.column("stretch_max").max()) if self.metrics else 1.0
        out["folded_frames"] = [int(m.frame) for m in self.metrics if m.folds > 0]
        out["intersecting_frames"] = [
            int(m.frame) for m in self.metrics if m.self_intersections > 0
        ]
        out["defects"] = self.defects
        out["seconds"] = self.seconds
        out["interrupted"] = self.interrupted
        return out


_PART_NAMES = ("torso", "arms", "thighs", "shanks", "feet")


_JOINT_NAMES = ("shoulder", "hip", "knee", "ankle")


def defect_location(body: Body, faces: np.ndarray) -> str:
    """Say where on the body the faces ``faces`` lie, for reports.

    A fish gets the range of the faces' axial position as a fraction of the body
    length from the nose; a human gets the face count near each joint (the pivot
    nearest along the body axis) and per body part.
    """
    faces = np.asarray(faces, dtype=np.int64)
    if faces.size == 0:
        return ""
    x = body.V[body.F[faces], 0].mean(axis=1)
    if body.kind == "human" and all(j in body.landmarks for j in _JOINT_NAMES):
        pivots = np.array([body.landmarks[j][0] for j in _JOINT_NAMES])
        near = np.bincount(np.abs(x[:, None] - pivots).argmin(axis=1), minlength=len(pivots))
        text = ", ".join(f"{_JOINT_NAMES[i]} {c}" for i, c in enumerate(near) if c)
        if body.vertex_parts is not None:
            counts = np.bincount(body.vertex_parts[body.F[faces, 0]], minlength=len(_PART_NAMES))
            text += " (" + ", ".join(f"{_PART_NAMES[i]} {c}" for i, c in enumerate(counts)
                                     if c) + ")"
        return "near " + text
    lo, hi = body.V[:, 0].min(), body.V[:, 0].max()
    a, b = (x.min() - lo) / (hi - lo), (x.max() - lo) / (hi - lo)
    return f"x/L {a:.2f}-{b:.2f} from the nose"


def frame_defects(body: Body, deformation: Deformation, m: FrameMetrics) -> dict | None:
    """A report entry for a frame that folds or self-intersects, else None.

    Besides the mesh checks of :func:`measure_pose`, a method may offer a
    continuum check ``fold_check(t)`` (the fish's ``κ w0 >= 1``, METHODS §2.2).
    """
    entry = {}
    check = getattr(deformation, "fold_check", None)
    if callable(check):
        fc = check(m.t)
        if fc.folded:
            L = body.landmarks["tail"][0] - body.landmarks["nose"][0]
            x_f = body.landmarks["fix_point"][0] - body.landmarks["nose"][0]
            a, b = ((x_f + x) / L for x in fc.X_range)
            entry["curvature_fold"] = (
                f"kappa*w0 >= 1 at {fc.n_vertices} vertices, x/L {a:.2f}-{b:.2f} from the "
                f"nose (max kappa*w0 = {fc.max_kw:.2f})"
            )
    if m.folds > 0:
        entry["folds"] = m.folds
        entry["folds_where"] = defect_location(body, m.fold_faces)
    if m.self_intersections > 0:
        entry["self_intersections"] = m.self_intersections
        entry["self_intersections_where"] = defect_location(body, m.intersecting_faces)
    if not entry:
        return None
    return {"frame": m.frame, "t": m.t, **entry}


def frame_times(frames: int) -> np.ndarray:
    """Cycle times ``t_k = k / K`` for ``k = 0..K-1`` (METHODS §0)."""
    return np.arange(frames) / frames


def prone_skeleton(deformation: Deformation, body: Body) -> np.ndarray:
    """Prone skeleton line (k, 3) of a method (METHODS §1).

    A method may define its own ``prone_skeleton`` (the hybrid's curved spine);
    otherwise a fish has the straight backbone from nose to tail (2001 points)
    and a human the bone chain through its pivot landmarks.
    """
    sk = getattr(deformation, "prone_skeleton", None)
    if sk is not None:
        return np.asarray(sk, dtype=np.float64)
    lm = body.landmarks
    if body.kind == "fish":
        s = np.linspace(0.0, 1.0, 2001)[:, None]
        return lm["nose"] + s * (lm["tail"] - lm["nose"])
    names = ("fingertips", "shoulder", "hip", "knee", "ankle", "toe")
    return np.array([lm[n] for n in names], dtype=np.float64)


#: Largest body (in triangles) whose self-intersections ``intersections="auto"`` checks on
#: every frame; larger bodies get the 8 sampled frames.  The check (libigl exact
#: predicates) costs about 600 reference passes per frame at 1 M triangles
#: (``undulate bench``), so on large scans it would dominate the run, while the built-in
#: bodies (tens of thousands of triangles) stay cheap to check on every frame, as the
#: project's earlier results were.
ALL_FRAMES_MAX_FACES = 200_000


def intersection_rule(intersections: str, n_faces: int) -> str:
    """The self-intersection rule applied: ``"auto"`` resolved by the body's size.

    Parameters
    ----------
    intersections : {"auto", "all", "sampled", "none"}
        The requested rule.
    n_faces : int
        Triangles of the body.

    Returns
    -------
    str
        ``"all"``, ``"sampled"`` or ``"none"``; ``"auto"`` is ``"all"`` up to
        :data:`ALL_FRAMES_MAX_FACES` triangles and ``"sampled"`` above.

    Raises
    ------
    ValueError
        For any other value.
    """
    from undulate.config import SELF_INTERSECTIONS

    if intersections not in SELF_INTERSECTIONS:
        raise ValueError(
            f"intersections={intersections!r}: expected "
            f"{', '.join(map(repr, SELF_INTERSECTIONS[:-1]))} or {SELF_INTERSECTIONS[-1]!r}"
        )
    if intersections == "auto":
        return "all" if n_faces <= ALL_FRAMES_MAX_FACES else "sampled"
    return intersections


def run_cycle(
    body: Body,
    deformation: Deformation,
    *,
    frames: int = 40,
    intersections: str = "auto",
    sink: Callable[[int, Pose, FrameMetrics], None] | None = None,
    progress: bool | None = None,
) -> CycleResult:
    """Pose, measure and hand on every frame of one cycle.

    Parameters
    ----------
    body : Body
        The prepared prone body.
    deformation : Deformation
        A method prepared on ``body``.
    frames : int
        Number of frames K; frame k is at ``t = k / K``.
    intersections : {"auto", "all", "sampled", "none"}
        Self-intersection check on every frame (``"all"``), on 8 evenly spread frames
        (``"sampled"``), or never (``"none"``).  ``"auto"`` (default) is ``"all"`` for a
        body of at most :data:`ALL_FRAMES_MAX_FACES` triangles and ``"sampled"`` above.
        Frames not checked have ``self_intersections = -1``.
    sink : callable, optional
        ``sink(k, pose, metrics)`` called after each frame (writers); its time is not counted.
    progress : bool, optional
        Show a progress bar; default only when stderr is a terminal.

    Returns
    -------
    CycleResult
        Per-frame metrics and the wall time of deformation plus measures.  A
        ``KeyboardInterrupt`` ends the cycle early with ``interrupted=True``.
    """
    from undulate.progress import progress_bar

    intersections = intersection_rule(intersections, body.n_faces)
    t0 = time.perf_counter()
    ref = ProneReference.of(body, prone_skeleton(deformation, body))
    if intersections == "sampled":
        checked = set(np.unique(np.linspace(0, frames - 1, min(frames, 8)).round().astype(int)))
    else:
        checked = set(range(frames)) if intersections == "all" else set()
    metrics, defects, spent, interrupted = [], [], time.perf_counter() - t0, False
    bar = progress_bar(total=frames, desc=f"{body.name} {deformation.name}", enabled=progress)
    try:
        for k, t in enumerate(frame_times(frames)):
            t1 = time.perf_counter()
            pose = deformation.pose(float(t))
            m = measure_pose(ref, body, pose, frame=k, intersections=k in checked)
            spent += time.perf_counter() - t1
            entry = frame_defects(body, deformation, m)
            if sink is not None:
                sink(k, pose, m)
            # counted only once its outputs are complete: an interrupt inside the sink
            # leaves the frame out of the record as it is out of the folder
            metrics.append(m)
            if entry is not None:
                defects.append(entry)
            bar.update(1)
    except KeyboardInterrupt:
        interrupted = True
    finally:
        bar.close()
    return CycleResult(method=deformation.name, body=body, reference=ref, metrics=metrics,
                       seconds=spent, interrupted=interrupted, defects=defects)
