"""Landmarks of a standing human body: T-pose, A-pose, arms down, legs apart (METHODS §3.4).

The body is given in the body frame (``x`` from the head to the feet, ``z`` to the back,
``y`` from the body's left to its right), standing: its height ``H`` is its extent
along ``x``.  The four limb tips are those of the pose check
(:func:`undulate.body.pose_check.measure_pose`); from each tip the geodesic distance
along the mesh edges is computed once (:func:`edge_geodesics`), so an arm that touches
the trunk is not joined to it by the distance.

Arms: the vertices at geodesic distance ``s`` from the fingertip form a ring around the
arm; its mean is the arm's axis point at ``s``.  The wrist and the elbow are the rings at
the hand length and at hand plus forearm length (:data:`HAND`, :data:`FOREARM`, shares of
the height); the shoulder is the centre of the last arm ring before the rings widen into
the trunk (the armpit, :func:`armpit`) moved one upper-arm radius further along the
upper arm's axis.

Legs: the vertices of one leg (nearer, along the surface, to its own toe tip than to the
other limb tips) cut by the slab at a height above the sole; the centre of the slab's
box is the leg's axis point.  Ankle, knee and hip at the heights :data:`ANKLE_HEIGHT`,
:data:`KNEE_HEIGHT`, :data:`HIP_HEIGHT`; the ankle's centre is taken from the cut just
above the malleoli (:data:`SHANK_HEIGHT`) so that the foot does not pull it forward; the
hip lies on the line of the thigh's centres extended upwards, at the depth of the trunk's
centre.  The shares are segment lengths of an adult (Winter, *Biomechanics and Motor
Control of Human Movement*, 4th ed., table 4.1, as shares of height).
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra

from undulate.body.pose_check import measure_pose
from undulate.errors import LandmarkError
from undulate.vocabulary import (
    ANKLE,
    HIP,
    KNEE,
    LANDMARK_SPELLINGS,
    PIVOT_NAMES,
    TOE,
)

#: Hand, forearm and upper-arm lengths, shares of the height (fingertip → wrist → elbow →
#: shoulder).
HAND, FOREARM, UPPER_ARM = 0.108, 0.146, 0.186
#: Heights of the joint centres above the sole, shares of the height: ankle, knee, hip.
ANKLE_HEIGHT, KNEE_HEIGHT, HIP_HEIGHT = 0.039, 0.285, 0.500
#: Height of the shank cut that gives the ankle's centre (above the malleoli), and of the
#: two thigh cuts whose line is extended to the hip.
SHANK_HEIGHT = 0.07
THIGH_HEIGHTS = (0.36, 0.43)
#: Half-width of a ring or a slab, share of the height.
BAND = 0.008
#: Rings of the upper arm whose mean line gives its axis: geodesic distance from the
#: fingertip, shares of the height.
UPPER_RINGS = (0.28, 0.36)

#: A ring wider than this many upper-arm radii has reached the trunk (the armpit).
MERGE = 1.15

#: Names of the pairs and points found, as a landmarks file spells them.
FINGERTIPS = LANDMARK_SPELLINGS["fingertips"][0]
SHOULDERS, ELBOWS, WRISTS = (LANDMARK_SPELLINGS[k][0] for k in ("shoulder", "elbow", "wrist"))
HIPS, KNEES, ANKLES, TOES = (LANDMARK_SPELLINGS[PIVOT_NAMES[i]][0] for i in (HIP, KNEE, ANKLE, TOE))
HEAD_TOP = LANDMARK_SPELLINGS["head_top"][0]


def edge_geodesics(V: np.ndarray, F: np.ndarray, sources: np.ndarray) -> np.ndarray:
    """Shortest distances along the mesh edges from each source vertex.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    sources : ndarray of int, shape (k,)
        Source vertices.

    Returns
    -------
    ndarray, shape (k, n)
        Distances (units of ``V``), ``inf`` where not connected.
    """
    E = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    E = np.unique(np.sort(E, axis=1), axis=0)
    w = np.linalg.norm(V[E[:, 0]] - V[E[:, 1]], axis=1)
    n = len(V)
    G = coo_matrix((w, (E[:, 0], E[:, 1])), shape=(n, n)).tocsr()
    return np.atleast_2d(dijkstra(G, directed=False, indices=np.asarray(sources)))


def ring_centre(V: np.ndarray, g: np.ndarray, s: float, band: float) -> np.ndarray:
    """Mean of the vertices whose geodesic distance ``g`` lies within ``band`` of ``s``."""
    m = np.abs(g - s) < band
    if not m.any():
        return np.full(3, np.nan)
    return V[m].mean(axis=0)


def slab_centre(V: np.ndarray, mask: np.ndarray, x0: float, band: float) -> np.ndarray:
    """Centre of the box of the vertices of ``mask`` within ``band`` of the level ``x = x0``."""
    m = mask & (np.abs(V[:, 0] - x0) < band)
    if not m.any():
        return np.full(3, np.nan)
    P = V[m]
    return 0.5 * (P.min(axis=0) + P.max(axis=0))


def ring_radius(V: np.ndarray, g: np.ndarray, s: float, band: float) -> float:
    """Mean distance of the ring's vertices (:func:`ring_centre`) from their mean, or nan."""
    return band_radius(V, np.abs(g - s), band)


def band_radius(V: np.ndarray, d: np.ndarray, band: float, *, least: int = 0) -> float:
    """Mean distance from their mean of the vertices within ``band`` of a level, or nan.

    ``d`` is each vertex's distance from the level (``inf`` for a vertex of another
    limb).  With ``least``, a band holding fewer vertices (a coarse limb) is taken as the
    ``least`` vertices nearest the level instead.
    """
    m = np.flatnonzero(d < band)
    if len(m) < least:
        m = np.argsort(d)[:least]
        m = m[np.isfinite(d[m])]
    if len(m) == 0:
        return float("nan")
    return float(np.linalg.norm(V[m] - V[m].mean(axis=0), axis=1).mean())


def armpit(V: np.ndarray, g: np.ndarray, H: float) -> tuple[float, float, np.ndarray]:
    """Where the arm's rings join the trunk, the upper arm's radius and axis.

    The rings at :data:`UPPER_RINGS` give the upper arm's radius ``r`` (their mean) and
    its axis ``u`` (unit, towards the shoulder); the armpit is the first ring beyond
    them, in steps of 0.01 H, whose radius exceeds :data:`MERGE` times ``r``.

    Returns
    -------
    s : float
        Geodesic distance of that ring from the fingertip, m.
    r : float
        Upper-arm radius, m.
    u : ndarray, shape (3,)
        Unit axis of the upper arm, pointing to the shoulder.
    """
    band = BAND * H
    a, b = (ring_centre(V, g, f * H, band) for f in UPPER_RINGS)
    u = (b - a) / np.linalg.norm(b - a)
    r = float(np.nanmean([ring_radius(V, g, f * H, band) for f in UPPER_RINGS]))
    steps = np.arange(UPPER_RINGS[1], 0.7, 0.01) * H
    radii = np.array([ring_radius(V, g, s, band) for s in steps])
    wide = np.flatnonzero(radii > MERGE * r)
    s = float(steps[wide[0]]) if len(wide) else (HAND + FOREARM + UPPER_ARM) * H
    return s, r, u


def _tip_index(V: np.ndarray, p: np.ndarray) -> int:
    return int(np.argmin(np.linalg.norm(V - p, axis=1)))


def standing_landmarks(V: np.ndarray, F: np.ndarray, *, where: str = "mesh") -> dict:
    """Joint centres and tips of a standing body.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (``x`` head → feet, ``z`` to the back), metres.
    F : ndarray of int, shape (m, 3)
        Faces, closed.
    where : str
        Name of the mesh for messages.

    Returns
    -------
    dict
        ``fingertips``, ``wrists``, ``elbows``, ``shoulders``, ``hips``, ``knees``,
        ``ankles``, ``toes`` as (2, 3) ``[left, right]`` (left at the smaller ``y``),
        ``head_top`` (3,), and ``tip_vertices`` (4,) the vertex indices of the
        fingertips and toe tips [left, right, left, right], ``geodesic`` (4, n) their
        edge distances, ``height`` the height ``H`` (m).

    Raises
    ------
    LandmarkError
        When a limb's rings or cuts are empty (the mesh is not a standing human body).
    """
    V = np.asarray(V, np.float64)
    F = np.asarray(F, np.int64)
    rep = measure_pose(V, F)
    tips = rep.tips
    order = np.argsort(tips["fingertips"][:, 1])        # left (smaller y) first
    fingers = tips["fingertips"][order]
    toes = tips["toes"][np.argsort(tips["toes"][:, 1])]
    idx = np.array([_tip_index(V, p) for p in (*fingers, *toes)])
    geo = edge_geodesics(V, F, idx)
    x_top, x_sole = V[:, 0].min(), V[:, 0].max()
    H = x_sole - x_top
    band = BAND * H
    out: dict = {k: np.zeros((2, 3)) for k in (FINGERTIPS, WRISTS, ELBOWS, SHOULDERS, HIPS,
                                               KNEES, ANKLES, TOES)}
    nearest = np.argmin(geo, axis=0)                    # which tip each vertex is nearest to
    reach = np.zeros(2)
    centre_z = slab_centre(V, np.ones(len(V), bool), x_sole - HIP_HEIGHT * H, band)[2]
    for s in (0, 1):
        g = geo[s]
        out[FINGERTIPS][s] = V[idx[s]]
        out[WRISTS][s] = ring_centre(V, g, HAND * H, band)
        out[ELBOWS][s] = ring_centre(V, g, (HAND + FOREARM) * H, band)
        s_m, r_up, u = armpit(V, g, H)
        out[SHOULDERS][s] = ring_centre(V, g, s_m, band) + r_up * u
        reach[s] = s_m + r_up
        leg = nearest == 2 + s
        out[TOES][s] = V[idx[2 + s]]
        shank = slab_centre(V, leg, x_sole - SHANK_HEIGHT * H, band)
        out[ANKLES][s] = [x_sole - ANKLE_HEIGHT * H, shank[1], shank[2]]
        out[KNEES][s] = slab_centre(V, leg, x_sole - KNEE_HEIGHT * H, band)
        t1, t2 = (slab_centre(V, leg, x_sole - h * H, band) for h in THIGH_HEIGHTS)
        xh = x_sole - HIP_HEIGHT * H
        yh = t2[1] + (t2[1] - t1[1]) * (xh - t2[0]) / (t2[0] - t1[0])
        out[HIPS][s] = [xh, yh, centre_z]
    out[HEAD_TOP] = np.asarray(tips["head_top"], float)
    bad = sorted(k for k, v in out.items() if not np.all(np.isfinite(v)))
    if bad:
        raise LandmarkError(
            f"{where}: the standing body's {', '.join(bad)} were not found (no vertex in the "
            "ring or cut at the expected share of the height); give a closed mesh of a "
            "standing human body, head to feet along mesh.axial"
        )
    out["tip_vertices"] = idx
    out["shoulder_geodesic"] = reach
    out["geodesic"] = geo
    out["height"] = float(H)
    return out
