"""Is a human body in the streamline pose the method needs?  Checked before anything moves.

The dolphin-kick chain (METHODS §3) runs fingertips → shoulder → hip → knee → ankle →
toe along the body axis ``+x``: the arms must be stretched over the head, the legs
together and straight, the body prone along the axis with its back at ``+z``.  A body
in another pose (a T-pose or A-pose template, a scan standing with its arms down) is
refused with the pose found and what the method needs.

First the body must look like a human one at all (:func:`separate_pieces`): cut
across each of its three principal axes, some cut must cross two or more separate
pieces, each at least :data:`PIECE_SHARE` of the largest cut's area (the legs, or an
arm beside the trunk).  A sphere, a cube or a fish is one piece in every cut, and is
refused as not a human body before any pose is named.

The measures need no landmarks: the four limb tips are the two vertices of each side
of the mid-plane that lie farthest, along the surface, from the trunk (farthest-point
sampling of graph geodesics on the vertices' nearest-neighbour graph, so an open or
clothed mesh of several pieces can be checked too; when that graph falls apart, as on a
limb sampled in rings, the mesh's own edges join it, the faces being given and every
vertex measured).  The arm's direction is the
principal axis of the vertices geodesically near the fingertip (the share
:data:`LIMB_SHARE` of the fingertip's distance to the trunk centre); the arm angle at
the shoulder is its angle to the body axis ``+x``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from undulate.body.landmarks_auto import cross_sections
from undulate.errors import LandmarkError
from undulate.limits import MAX_LENGTH, MIN_LENGTH

#: Smallest arm angle at the shoulder the method accepts, degrees (0 = arms along the
#: sides towards the feet, 90 = T-pose, 180 = straight over the head; the built-in
#: swimmer measures 173°).
ARM_ANGLE_MIN = 150.0
#: Largest angle between the two legs (trunk centre → toe tip), degrees (built-in: 5°).
LEG_SPREAD_MAX = 20.0
#: Largest bend of a leg along its surface path, degrees (built-in: 7°).
LEG_BEND_MAX = 35.0
#: Largest angle between the body (toe tips' mid-point → head top) and the axis ``−x``,
#: degrees (built-in: 3°).
AXIS_ANGLE_MAX = 25.0
#: Share of the geodesic path fingertip → trunk centre at which the shoulder lies
#: (arm 0.44 of stature, shoulder to pelvis about 0.25: 0.44 / 0.69 = 0.64).
SHOULDER_SHARE = 0.64
#: Shares of the geodesic path toe tip → trunk centre at which the knee and the ankle lie
#: (the bend is measured between trunk centre → knee and knee → ankle, so that a flat
#: foot of a standing body does not count).
KNEE_SHARE, ANKLE_SHARE = 0.45, 0.15
#: Share of the geodesic distance fingertip → trunk centre within which vertices are
#: the arm (below :data:`SHOULDER_SHARE`, so that no trunk is counted).
LIMB_SHARE = 0.55
#: Cuts across each principal axis, and the least share of the largest cut's area of a
#: separate piece, in the check that the body has limbs: the built-in swimmer's cuts
#: cross up to 3 such pieces (two legs; two arms and the head), in the streamline pose,
#: a T-pose or an A-pose and in any axes; a sphere's and the built-in trout's 1.
PIECE_CUTS = 60
PIECE_SHARE = 0.05
#: Fewest vertices of a mesh measured for its pose.
MIN_POINTS = 50
#: At most this many vertices are measured (every k-th vertex of a larger mesh).
MAX_POINTS = 60_000
#: Neighbours per vertex in the geodesic graph.
NEIGHBOURS = 8
#: The neighbour graph is whole when its largest piece holds this share of the vertices;
#: otherwise (a limb sampled in rings far closer within a ring than apart) the mesh's
#: edges are added to it.
WHOLE = 0.99


@dataclass(frozen=True)
class PoseReport:
    """What the pose check measured.

    Attributes
    ----------
    pose : str
        ``"streamline"``, ``"T-pose"``, ``"A-pose"``, ``"arms down"`` or
        ``"arms raised part-way"`` from the arm angle.
    arm_angle : ndarray, shape (2,)
        Angle at the shoulder between the arm (shoulder → fingertip) and the trunk
        towards the feet (``+x``), left and right, degrees.
    leg_spread : float
        Angle between the two legs (trunk centre → toe tips), degrees.
    leg_bend : ndarray, shape (2,)
        Bend of each leg at the knee along its surface path, degrees.
    axis_angle : float
        Angle between the toe tips' mid-point → head top and ``−x``, degrees.
    prone : bool
        The toe tips point to the belly side (``−z``) of the lower legs, as in a prone
        body with its back at ``+z``.
    tips : dict of str to ndarray
        ``fingertips``, ``toes`` (2, 3) [left, right], ``head_top``, ``centre`` and
        ``shoulders`` (2, 3, the point of the geodesic path fingertip → centre at
        :data:`SHOULDER_SHARE`): the points found, in the coordinates given.
    """

    pose: str
    arm_angle: np.ndarray
    leg_spread: float
    leg_bend: np.ndarray
    axis_angle: float
    prone: bool
    tips: dict

    def problems(self) -> list[str]:
        """What keeps the body from the streamline pose, one sentence each (empty if none)."""
        out = []
        if self.axis_angle > AXIS_ANGLE_MAX:
            out.append(
                f"the body (toes → head top) is {self.axis_angle:.0f}° from the body axis "
                f"(at most {AXIS_ANGLE_MAX:.0f}°); check mesh.axial, the axis from the "
                "fingertips to the toes"
            )
        if np.min(self.arm_angle) < ARM_ANGLE_MIN:
            out.append(
                f"the body is {_phrase(self.pose)} (arm angle at the shoulder "
                f"{self.arm_angle[0]:.0f}° left, {self.arm_angle[1]:.0f}° right, 0° along the "
                "sides, 90° T-pose, 180° over the head); the method needs the streamline pose: "
                f"arms stretched over the head beside it, at least {ARM_ANGLE_MIN:.0f}°"
            )
        if self.leg_spread > LEG_SPREAD_MAX:
            out.append(
                f"the legs are {self.leg_spread:.0f}° apart (at most {LEG_SPREAD_MAX:.0f}°); "
                "the method needs the legs together"
            )
        if np.max(self.leg_bend) > LEG_BEND_MAX:
            out.append(
                f"the legs are bent by {self.leg_bend[0]:.0f}° left, {self.leg_bend[1]:.0f}° "
                f"right (at most {LEG_BEND_MAX:.0f}°); the method needs straight legs"
            )
        if not self.prone:
            out.append(
                "the toes point to the back (+z) of the legs, so the body lies on its back; "
                "check mesh.dorsal, the axis from the belly to the back"
            )
        return out


    def unfixable(self) -> list[str]:
        """The problems of :meth:`problems` that ``undulate pose`` cannot fix (axes, knees)."""
        out = []
        if self.axis_angle > AXIS_ANGLE_MAX:
            out.append(
                f"the body (feet → head top) is {self.axis_angle:.0f}° from the head → feet "
                f"axis given (at most {AXIS_ANGLE_MAX:.0f}°); give the axis from the head to "
                "the feet (--axial, mesh.axial)"
            )
        if np.max(self.leg_bend) > LEG_BEND_MAX:
            out.append(
                f"the knees are bent by {self.leg_bend[0]:.0f}° left, {self.leg_bend[1]:.0f}° "
                f"right (at most {LEG_BEND_MAX:.0f}°): posing straightens only the few degrees a "
                "standing knee is bent; "
                "give a body standing with straight legs"
            )
        if not self.prone:
            out.append(
                "the toes point to the back (+z), so the belly → back axis is reversed; "
                "give the axis from the belly to the back (--dorsal, mesh.dorsal)"
            )
        return out


def _phrase(pose: str) -> str:
    return {"T-pose": "in a T-pose", "A-pose": "in an A-pose", "arms down": "with the arms down",
            "arms raised part-way": "with the arms raised part-way"}.get(pose, pose)


def name_pose(arm_angle: float) -> str:
    """Name of the arm pose for an arm angle at the shoulder (degrees).

    ``< 20``: arms down; ``20–65``: A-pose; ``65–115``: T-pose; ``115–150``: arms
    raised part-way; from :data:`ARM_ANGLE_MIN`: streamline.
    """
    if arm_angle >= ARM_ANGLE_MIN:
        return "streamline"
    if arm_angle >= 115.0:
        return "arms raised part-way"
    if arm_angle >= 65.0:
        return "T-pose"
    if arm_angle >= 20.0:
        return "A-pose"
    return "arms down"


def _graph(V: np.ndarray, k: int, F: np.ndarray | None = None):
    """Symmetric nearest-neighbour graph of the points, edge weights their distances.

    With faces ``F`` (indices into ``V``) the mesh's edges are added: where a limb's
    vertices lie in rings much closer to each other than to the next ring (the MakeHuman
    base mesh's shanks and feet), the ``k`` nearest neighbours of every vertex lie in its
    own ring and the graph falls apart into rings; the surface's edges keep it whole.
    """
    tree = cKDTree(V)
    d, j = tree.query(V, k=k + 1)
    i = np.repeat(np.arange(len(V)), k)
    d, j = d[:, 1:].ravel(), j[:, 1:].ravel()
    n = len(V)
    if F is None:
        ok = d > 0
        return coo_matrix((d[ok], (i[ok], j[ok])), shape=(n, n)).tocsr()
    E = np.concatenate([np.stack([i, j], 1), F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    E = np.unique(np.sort(E, axis=1), axis=0)      # each edge once: a csr sums repeats
    w = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)
    ok = w > 0
    return coo_matrix((w[ok], (E[ok, 0], E[ok, 1])), shape=(n, n)).tocsr()


def _angle(u: np.ndarray, v: np.ndarray) -> float:
    c = float(u @ v / (np.linalg.norm(u) * np.linalg.norm(v)))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def _axis(V: np.ndarray, d_tip: np.ndarray, length: float, tip: int) -> np.ndarray:
    """Principal direction of the limb near a tip, pointing to the tip.

    The limb is the vertices within :data:`LIMB_SHARE` of ``length`` (the geodesic
    distance tip → trunk centre) of the tip.
    """
    P = V[d_tip < LIMB_SHARE * length]
    c = P.mean(axis=0)
    _, _, vt = np.linalg.svd(P - c, full_matrices=False)
    a = vt[0]
    return a if a @ (V[tip] - c) > 0 else -a


def _path_point(pred: np.ndarray, dist: np.ndarray, end: int, share: float) -> int:
    """Vertex of the shortest path root → ``end`` at ``share`` of its length from ``end``."""
    path = [end]
    while pred[path[-1]] >= 0:
        path.append(int(pred[path[-1]]))
    path = np.array(path)
    target = (1.0 - share) * dist[end]
    return int(path[np.argmin(np.abs(dist[path] - target))])


def measure_pose(V: np.ndarray, F: np.ndarray | None = None) -> PoseReport:
    """Measure the pose of a human body given in the body frame.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame up to a shift (``x`` head → feet, ``z`` to the
        back), any unit.
    F : ndarray of int, shape (m, 3), optional
        Faces; when given the trunk centre is the area-weighted surface centroid,
        else the vertices' mean.

    Returns
    -------
    PoseReport
    """
    V = np.asarray(V, np.float64)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) < MIN_POINTS:
        raise ValueError(f"V: expected (n, 3) vertices with n >= {MIN_POINTS}, got shape "
                         f"{V.shape}")
    if F is not None:
        F = np.asarray(F, np.int64)
        a = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                                 axis=1)
        c = (a[:, None] * V[F].mean(axis=1)).sum(axis=0) / a.sum()
    else:
        c = V.mean(axis=0)
    stride = -(-len(V) // MAX_POINTS)
    V = V[::stride]          # every stride-th vertex: the pose, not the detail, is measured
    G = _graph(V, NEIGHBOURS)
    _, comp = connected_components(G, directed=False)
    if F is not None and stride == 1 and np.bincount(comp).max() < WHOLE * len(V):
        G = _graph(V, NEIGHBOURS, F)       # fallen apart into rings: join by the mesh's edges
        _, comp = connected_components(G, directed=False)
    main = comp == np.argmax(np.bincount(comp))
    idx = np.flatnonzero(main)
    root = int(idx[np.argmin(np.linalg.norm(V[idx] - c, axis=1))])
    d0, pred = dijkstra(G, directed=False, indices=root, return_predecessors=True)
    y0 = V[root, 1]
    tips = np.zeros((2, 2), np.int64)          # side × (first, second) extremity
    dist = {}
    for s, sign in enumerate((-1.0, 1.0)):
        on = np.flatnonzero(np.isfinite(d0) & (sign * (V[:, 1] - y0) > 0))
        first = int(on[np.argmax(d0[on])])
        dist[first] = dijkstra(G, directed=False, indices=first)
        second = int(on[np.argmax(np.minimum(d0[on], dist[first][on]))])
        dist[second] = dijkstra(G, directed=False, indices=second)
        tips[s] = (first, second)
    toe = np.where(V[tips[:, 0], 0] > V[tips[:, 1], 0], tips[:, 0], tips[:, 1])
    finger = np.where(toe == tips[:, 0], tips[:, 1], tips[:, 0])
    # head top: the farthest vertex from the trunk centre and the four limb tips
    dmin = d0.copy()
    for t in (*toe, *finger):
        dmin = np.minimum(dmin, dist[int(t)])
    ok = np.isfinite(dmin)
    head = int(np.flatnonzero(ok)[np.argmax(dmin[ok])])
    ex = np.array([1.0, 0.0, 0.0])
    sh = np.array([_path_point(pred, d0, int(f), SHOULDER_SHARE) for f in finger])
    arm = np.array([_angle(_axis(V, dist[int(f)], d0[f], int(f)), ex) for f in finger])
    spread = _angle(V[toe[0]] - V[root], V[toe[1]] - V[root])
    bend = []
    for t in toe:
        k = _path_point(pred, d0, int(t), KNEE_SHARE)
        a = _path_point(pred, d0, int(t), ANKLE_SHARE)
        bend.append(_angle(V[k] - V[root], V[a] - V[k]))
    axis = _angle(V[head] - V[toe].mean(axis=0), -ex)
    prone = True
    span = V[:, 0].max() - V[:, 0].min()
    votes = []
    for t in toe:
        side = np.sign(V[t, 1] - y0)
        band = ((V[:, 0] > V[t, 0] - 0.12 * span) & (V[:, 0] < V[t, 0] - 0.08 * span)
                & (np.sign(V[:, 1] - y0) == side))
        if band.any():
            votes.append(V[t, 2] < V[band, 2].mean())
    if votes:
        prone = bool(np.mean(votes) >= 0.5)
    angle = float(np.min(arm))
    return PoseReport(
        pose=name_pose(angle), arm_angle=arm, leg_spread=spread, leg_bend=np.array(bend),
        axis_angle=axis, prone=prone,
        tips={"fingertips": V[finger], "toes": V[toe], "head_top": V[head], "centre": V[root],
              "shoulders": V[sh]},
    )


def separate_pieces(V: np.ndarray, F: np.ndarray, *, cuts: int = PIECE_CUTS,
                    share: float = PIECE_SHARE) -> int:
    """The most separate pieces a cut across the body crosses, along its principal axes.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices, any frame and unit.
    F : ndarray of int, shape (m, 3)
        Faces of the closed surface.
    cuts : int
        Planes across each of the three principal axes of the vertices, evenly spaced.
    share : float
        Least area of a piece as a share of the largest cut's total area.

    Returns
    -------
    int
        The largest number of loops of one cut each enclosing at least ``share`` of the
        largest cut's area: 2 or more for a body with limbs (legs, arms beside the trunk),
        1 for a round or a fish-like body.
    """
    P = np.asarray(V, np.float64)
    P = P - P.mean(axis=0)
    _, _, vt = np.linalg.svd(P, full_matrices=False)
    most = 0
    for k in range(3):
        R = np.vstack([vt[k], vt[(k + 1) % 3], np.cross(vt[k], vt[(k + 1) % 3])])
        W = P @ R.T
        lo, hi = W[:, 0].min(), W[:, 0].max()
        secs = cross_sections(W, F, lo + (np.arange(cuts) + 0.5) * ((hi - lo) / cuts))
        big = max(float(np.abs(s.area).sum()) for s in secs)
        if big > 0:
            most = max(most, *(int(np.sum(s.area > share * big)) for s in secs))
    return most


def check_pose(V: np.ndarray, F: np.ndarray | None = None, *, where: str = "mesh") -> PoseReport:
    """Refuse a body that is not in the streamline pose.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (``x`` head → feet, ``z`` to the back).
    F : ndarray of int, shape (m, 3), optional
        Faces (see :func:`measure_pose`).
    where : str
        Name of the mesh for the message.

    Returns
    -------
    PoseReport
        When the pose is streamline.

    Raises
    ------
    LandmarkError
        Naming the pose found (arm angle at the shoulder), the other defects and what
        the method needs; or that the body does not look like a human body (fewer than
        :data:`MIN_POINTS` vertices, no cut crossing separate limbs:
        :func:`separate_pieces`), or is not :data:`~undulate.limits.MIN_LENGTH` to
        :data:`~undulate.limits.MAX_LENGTH` long.
    """
    V = np.asarray(V, np.float64)
    _is_human(V, F, where)
    report = measure_pose(V, F)
    problems = report.problems()
    if problems:
        fixable = not report.unfixable()
        fix = (f"; undulate pose {where} --out STREAMLINE.stl moves a standing body into it"
               if fixable else "")
        raise LandmarkError(f"{where}: not in the streamline pose: " + "; ".join(problems) + fix)
    return report


def _is_human(V: np.ndarray, F: np.ndarray | None, where: str) -> None:
    """Refuse a mesh that is not a human body of a human's size (see :func:`check_pose`)."""
    if len(V) < MIN_POINTS:
        raise LandmarkError(f"{where}: does not look like a human body: {len(V)} vertices (at "
                            f"least {MIN_POINTS} are measured, a scanned body has thousands); "
                            "give the mesh of a human body")
    size = float(np.max(np.ptp(V, axis=0))) if np.all(np.isfinite(V)) else math.inf
    if not MIN_LENGTH <= size <= MAX_LENGTH:
        raise LandmarkError(
            f"{where}: the body is {size:.3g} m long (its largest extent in the body frame, "
            f"the file's numbers times the unit); a body is {MIN_LENGTH:g} to {MAX_LENGTH:g} m "
            "long: check the unit (mesh.unit, or --unit of undulate landmarks)"
        )
    if F is not None and separate_pieces(V, F) < 2:
        raise LandmarkError(
            f"{where}: does not look like a human body: no arms or legs found (every cut "
            "across the body, along each of its three principal axes, is one piece; the legs "
            "or the arms of a human body show as separate pieces); give the mesh of a human "
            "body (a fish or another body needs no landmarks: undulate fish)"
        )


def posable(V: np.ndarray, F: np.ndarray, *, where: str = "mesh") -> PoseReport:
    """Refuse a body that ``undulate pose`` cannot move into streamline, with the reason.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (``x`` head → feet, ``z`` to the back), m.
    F : ndarray of int, shape (m, 3)
        Faces.
    where : str
        Name of the mesh for the message.

    Returns
    -------
    PoseReport
        The pose measured, when posing can fix it (or it is streamline already).

    Raises
    ------
    LandmarkError
        Not a human body (as :func:`check_pose`), or a defect posing does not change:
        the body's axis is not the head → feet axis given, it lies on its back (the
        toes point to ``+z``), or its knees are bent more than :data:`LEG_BEND_MAX` (posing
        straightens only the few degrees a standing knee is bent, in the side view).
    """
    V = np.asarray(V, np.float64)
    _is_human(V, F, where)
    report = measure_pose(V, F)
    bad = report.unfixable()
    if bad:
        raise LandmarkError(f"{where}: cannot be posed into streamline: " + "; ".join(bad))
    return report


def pose_warning(V: np.ndarray, F: np.ndarray, *, where: str = "mesh") -> str | None:
    """A warning for a prepared human body that is not in the streamline pose, or None.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (any unit).
    F : ndarray of int, shape (m, 3)
        Faces.
    where : str
        Name of the mesh for the message.

    Returns
    -------
    str or None
        The pose found and ``undulate pose`` as the fix; None in streamline or when the
        pose cannot be measured (too few vertices).
    """
    try:
        report = measure_pose(V, F)
    except ValueError:
        return None
    problems = report.problems()
    if not problems:
        return None
    return (f"{where}: not in the streamline pose a run needs: " + "; ".join(problems)
            + f"; undulate pose {where} --out STREAMLINE.stl moves a standing body into it")
