"""A standing body moved into the swimmer's streamline pose (METHODS §3.4, M10a–M10c).

Every joint ``j`` (elbow, shoulder, ankle, hip, each side) turns the part beyond it by
one rotation ``R(ω_j, θ_j)`` about its centre ``P_j``.  The skin near the joint follows
by the rotation blending of skin-stretched (M9): a point at zone coordinate ``d``
(positive towards the distal end) is turned by ``β(d) θ_j`` with the smoothstep ``β``
of :func:`undulate.deform.human.skin.smoothstep` over ``|d| < h_j``.  The zone
coordinate of the arm and hip joints is a geodesic one, ``d = g_j − g(p)``, with ``g`` the
distance along the mesh edges from the limb's tip and ``g_j`` its value at the joint, so
that the blend zone is a ring around the limb and reaches only the trunk skin next to
the limb (a plane through the shoulder would cut the chest); at the ankle it is the
distance ``(p − P_a) · u`` beyond the plane across the shank (so that the heel turns
with the foot).  Distal joints are applied first, in the standing coordinates, and each
proximal one then carries them (M10a).

The volume is then restored exactly as (M10) does per frame: every point in the
shoulder and hip zones is displaced by ``N γ_j(d) q``, ``q`` its offset from the blended
bone line through the posed joint, and the cubic ``V(N) = V_0`` is solved for the root
of smallest ``|N|`` (:func:`undulate.deform.human.volume.smallest_root`) (M10c).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial import cKDTree

from undulate.body.pose_check import posable
from undulate.body.standing import (
    ANKLES,
    ELBOWS,
    FINGERTIPS,
    FOREARM,
    HAND,
    HIPS,
    KNEES,
    SHOULDERS,
    TOES,
    UPPER_ARM,
    WRISTS,
    band_radius,
    ring_radius,
    slab_centre,
    standing_landmarks,
)
from undulate.deform.human.skin import smoothstep
from undulate.deform.human.volume import gamma, smallest_root, volume_cubic
from undulate.mesh.intersect.pairs import SelfIntersectionPlan
from undulate.mesh.measures import volume
from undulate.vocabulary import JOINT_NAMES

#: Smallest angle of the upper arm from the trunk towards the feet, degrees (METHODS §3.4).
ARM_ANGLE = 170.0
#: Angle of the foot (ankle → toe tip) from the body axis towards the belly in the kick's
#: streamline: the built-in swimmer's (its landmarks: 11°).
FOOT_ANGLE = 11.0
#: Blend factors ``k_j`` (half-width ``h_j = k_j r_j``) and volume factors ``k2_j``.
#: Keyed by the joint names of the vocabulary (elbow beside them: no joint of the kick).
SHOULDER_NAME, HIP_NAME, ANKLE_NAME = (JOINT_NAMES[i] for i in (0, 1, 3))
K_BLEND = {SHOULDER_NAME: 2.5, "elbow": 1.0, "wrist": 1.0, HIP_NAME: 2.0, "knee": 1.0,
           ANKLE_NAME: 1.0}
K2 = {SHOULDER_NAME: 1.0, "elbow": 0.0, "wrist": 0.0, HIP_NAME: 0.0, "knee": 0.0,
      ANKLE_NAME: 0.0}
#: Least gap kept between an arm and the head, between the hands, between the legs, m.
GAP = 0.002
#: Step of the search for the arm and leg angles that keep :data:`GAP`, degrees.
ANGLE_STEP = 1.0
#: Widest the legs are left apart (each leg from ``+x``) when closer ones would cross, degrees.
LEG_APART = 6.0
#: The wrist bend (M10d): each hand turns at the wrist, towards the other, by the smallest
#: angle that brings it within :data:`HAND_GAP` of the mid-plane between the hips, at most
#: :data:`WRIST_MAX` degrees (a wrist's radial deviation is about 20-25°, but the hand's
#: flexion-extension plane turns with the forearm: the bend is a turn of the whole hand).
#: The mid-plane lies between the hands, so they cannot pass through each other.
HAND_GAP = 0.003
WRIST_MAX = 50.0
#: Step of the wrist-angle search, degrees.
WRIST_STEP = 0.25
#: Half-width of the fade of each hip's blend towards the mid-plane, in hip radii: the
#: blend is 0 on the mid-plane and full from ``2 CROTCH_FADE r_h`` beside it.
CROTCH_FADE = 0.25
#: The fewest vertices a limb's ring is measured on (a coarse limb: its nearest ones).
RING_LEAST = 8


def rotate(P: np.ndarray, axis: np.ndarray, angle: np.ndarray) -> np.ndarray:
    """Rotate vectors ``P`` (n, 3) about the unit ``axis`` by ``angle`` (n,) (Rodrigues)."""
    a = np.asarray(angle, np.float64)[..., None]
    c, s = np.cos(a), np.sin(a)
    k = np.asarray(axis, np.float64)
    return P * c + np.cross(k, P) * s + np.outer(P @ k, k) * (1.0 - c)


def between(u: np.ndarray, t: np.ndarray, fallback: np.ndarray) -> tuple[np.ndarray, float]:
    """Axis and angle of the smallest rotation taking the unit ``u`` onto the unit ``t``.

    ``fallback`` is the axis when ``u`` and ``t`` are (anti)parallel.
    """
    c = float(np.clip(u @ t, -1.0, 1.0))
    w = np.cross(u, t)
    n = np.linalg.norm(w)
    if n < 1e-9:
        return np.asarray(fallback, float), (0.0 if c > 0 else math.pi)
    return w / n, math.atan2(n, c)


def unit(v: np.ndarray) -> np.ndarray:
    """``v`` over its length."""
    return v / np.linalg.norm(v)


@dataclass(frozen=True)
class Joint:
    """One joint of the pose change.

    Attributes
    ----------
    name : str
        ``"shoulder"``, ``"elbow"``, ``"wrist"``, ``"hip"``, ``"knee"`` or ``"ankle"``.
    side : int
        0 left, 1 right.
    pivot : ndarray, shape (3,)
        Joint centre, standing coordinates.
    axis : ndarray, shape (3,)
        Unit rotation axis.
    angle : float
        Rotation angle, radians.
    d : ndarray, shape (n,)
        Zone coordinate of every vertex, positive towards the distal end, m.
    h : float
        Half-width of the blend zone, m.
    mask : ndarray, shape (n,)
        1 where the joint may move a vertex, 0 elsewhere.
    bone : ndarray, shape (3,)
        Unit direction of the distal bone, standing.
    """

    name: str
    side: int
    pivot: np.ndarray
    axis: np.ndarray
    angle: float
    d: np.ndarray
    h: float
    mask: np.ndarray
    bone: np.ndarray

    def weights(self) -> np.ndarray:
        """Blend weight ``β(d)`` of every vertex (M9), masked."""
        return smoothstep(self.d, self.h) * self.mask

    def with_angle(self, axis: np.ndarray, angle: float) -> Joint:
        """The same joint turning by another rotation."""
        return Joint(self.name, self.side, self.pivot, np.asarray(axis, float), float(angle),
                     self.d, self.h, self.mask, self.bone)


def apply_joint(P: np.ndarray, joint: Joint, w: np.ndarray) -> np.ndarray:
    """Turn every point about the joint by its weight times the joint angle (M10a)."""
    m = np.flatnonzero(w > 0)
    out = P.copy()
    out[m] = joint.pivot + rotate(P[m] - joint.pivot, joint.axis, w[m] * joint.angle)
    return out


def chain_positions(V: np.ndarray, joints: list[Joint], idx: np.ndarray | None = None
                    ) -> np.ndarray:
    """Posed positions: the joints applied in order (distal first), each with its blend.

    With ``idx``, of those vertices only (the joints' zones index all of ``V``).
    """
    P = np.asarray(V if idx is None else V[idx], np.float64).copy()
    for j in joints:
        w = j.weights()
        P = apply_joint(P, j, w if idx is None else w[idx])
    return P


def carried(p: np.ndarray, joints: list[Joint]) -> np.ndarray:
    """Where the joints move a point that turns fully with every joint it lies beyond."""
    q = np.atleast_2d(np.asarray(p, float)).copy()
    for j in joints:
        q = j.pivot + rotate(q - j.pivot, j.axis, np.full(len(q), j.angle))
    return q.reshape(np.shape(p))


def correction(Pp: np.ndarray, joints: list[Joint], posed_pivot: dict) -> np.ndarray:
    """Displacements per unit ``N`` of (M10) at the shoulder and hip zones (M10c)."""
    D = np.zeros_like(Pp)
    for j in joints:
        k2 = K2[j.name]
        if k2 == 0.0:
            continue
        w = j.weights()
        m = np.flatnonzero((np.abs(j.d) < j.h) & (j.mask > 0))
        u = rotate(np.tile(j.bone, (len(m), 1)), j.axis, w[m] * j.angle)
        r = Pp[m] - posed_pivot[(j.name, j.side)]
        q = r - np.einsum("ij,ij->i", r, u)[:, None] * u
        D[m] += (k2 * gamma(j.d[m], j.h))[:, None] * q
    return D


@dataclass
class PoseResult:
    """The posed body and what the pose change measured.

    Attributes
    ----------
    V : ndarray, shape (n, 3)
        Posed vertices, body frame, m.
    landmarks : dict
        The standing landmarks moved with the body (pairs (2, 3), points (3,)).
    N : float
        Volume factor of (M10) solved.
    volume_before, volume_after : float
        Enclosed volumes, m³.
    arm_angle, leg_angle : ndarray, shape (2,)
        Angle of each upper arm from ``+x`` (180 = straight over the head) and of each
        leg (hip → ankle) from ``+x``, degrees, posed.
    gaps : dict of str to float
        Smallest vertex distances arm–head, hand–hand and leg–leg, posed, m.
    joints : list of Joint
        The joints applied.
    """

    V: np.ndarray
    landmarks: dict
    N: float
    volume_before: float
    volume_after: float
    arm_angle: np.ndarray
    leg_angle: np.ndarray
    gaps: dict
    joints: list = field(default_factory=list)


def _gap(A: np.ndarray, B: np.ndarray) -> float:
    if len(A) == 0 or len(B) == 0:
        return math.inf
    return float(cKDTree(B).query(A, k=1)[0].min())


def _arm_joints(V, lm, y0):
    """Elbow and shoulder joints of both arms, the shoulder aimed over the head."""
    H, geo = lm["height"], lm["geodesic"]
    band = 0.008 * H
    out = []
    for s in (0, 1):
        g = geo[s]
        S, E, W = lm[SHOULDERS][s], lm[ELBOWS][s], lm[WRISTS][s]
        up, fore = unit(E - S), unit(W - E)
        side = np.sign(S[1] - y0)
        lateral = np.array([0.0, side, 0.0])
        ax_e, th_e = between(fore, up, np.cross(fore, lateral))
        r_e = ring_radius(V, g, (HAND + FOREARM) * H, band)
        r_s = ring_radius(V, g, (HAND + FOREARM + 0.5 * UPPER_ARM) * H, band)
        gE, gS = (HAND + FOREARM) * H, float(lm["shoulder_geodesic"][s])
        elbow = Joint("elbow", s, E, ax_e, th_e, gE - g, K_BLEND["elbow"] * r_e,
                      np.isfinite(g).astype(float), fore)
        shoulder = Joint("shoulder", s, S, np.zeros(3), 0.0, gS - g, K_BLEND["shoulder"] * r_s,
                         np.isfinite(g).astype(float), up)
        out.append((elbow, shoulder, side, r_e))
    return out


def _bend_wrist(V, lm, s: int, elbow: Joint, shoulder: Joint, y0: float,
                hand: np.ndarray) -> Joint:
    """The wrist joint of arm ``s``: its hand turned towards the mid-plane (M10d).

    Once the elbow and the shoulder have turned, the hand turns about the axis across
    the posed forearm and the lateral direction (so its fingertips move towards the
    mid-plane ``y = y0``), taken back into standing coordinates through the elbow's and
    the shoulder's rotations, by the largest angle on a :data:`WRIST_STEP` grid that
    keeps the hand's innermost vertex :data:`HAND_GAP` or more from the mid-plane (the
    hand stops there), at most :data:`WRIST_MAX`.
    """
    H, g = lm["height"], lm["geodesic"][s]
    W = lm[WRISTS][s]
    r_w = ring_radius(V, g, HAND * H, 0.008 * H)
    side = float(np.sign(lm[SHOULDERS][s, 1] - y0))
    wrist = Joint("wrist", s, W, np.zeros(3), 0.0, HAND * H - g, K_BLEND["wrist"] * r_w,
                  np.isfinite(g).astype(float), unit(lm[FINGERTIPS][s] - W))
    fore = rotate(rotate(elbow.bone[None], elbow.axis, np.array([elbow.angle])),
                  shoulder.axis, np.array([shoulder.angle]))[0]
    inward = unit(np.cross(np.array([0.0, side, 0.0]), fore))
    axis = rotate(rotate(inward[None], shoulder.axis, np.array([-shoulder.angle])),
                  elbow.axis, np.array([-elbow.angle]))[0]

    def inner(deg: float) -> float:
        P = chain_positions(V, [wrist.with_angle(axis, math.radians(deg)), elbow, shoulder],
                            hand)
        return float((side * (P[:, 1] - y0)).min())

    if len(hand) == 0 or inner(0.0) <= HAND_GAP:
        return wrist
    best = 0.0
    for deg in np.arange(WRIST_STEP, WRIST_MAX + WRIST_STEP / 2, WRIST_STEP):
        if inner(deg) < HAND_GAP:
            break
        best = float(deg)
    return wrist.with_angle(axis, math.radians(best))


def _aim_arm(shoulder: Joint, side: float, alpha: float) -> Joint:
    t = np.array([-math.cos(alpha), -side * math.sin(alpha), 0.0])
    lateral = np.array([0.0, side, 0.0])
    axis, angle = between(shoulder.bone, t, np.cross(shoulder.bone, lateral))
    if angle > math.pi - 1e-9:          # arms down: raise them sideways
        axis = unit(np.cross(shoulder.bone, lateral))
    return shoulder.with_angle(axis, angle)


def _leg_joints(V, lm, y0):
    """Ankle, knee and hip joints of both legs."""
    H, geo = lm["height"], lm["geodesic"]
    nearest = np.argmin(geo, axis=0)
    out = []
    for s in (0, 1):
        g = geo[2 + s]
        Hp, K, A, T = lm[HIPS][s], lm[KNEES][s], lm[ANKLES][s], lm[TOES][s]
        leg = nearest == 2 + s
        shank = unit(A - K)
        r_a = np.linalg.norm(
            V[leg & (np.abs((V - A) @ shank) < 0.008 * H)] - A, axis=1).mean()
        gK = float(np.median(g[leg & (np.abs(V[:, 0] - K[0]) < 0.008 * H)]))
        below = (leg & (g < gK)).astype(float)
        # the ankle's zone ends at its plane: the foot turns whole, the blend is on the
        # lower shank (a zone centred on the plane turned the foot in part, unevenly)
        h_a = K_BLEND["ankle"] * r_a
        ankle = Joint("ankle", s, A, np.zeros(3), 0.0, (V - A) @ shank + h_a, h_a, below,
                      unit(T - A))
        ring = leg & (np.abs(V[:, 0] - Hp[0]) < 0.008 * H)
        gH = float(np.median(g[ring]))
        c = slab_centre(V, leg, Hp[0] + 0.1 * H, 0.008 * H)
        r_h = float(np.linalg.norm(V[leg & (np.abs(V[:, 0] - c[0]) < 0.008 * H)] - c,
                                   axis=1).mean())
        h_h = K_BLEND["hip"] * r_h
        # the hip's blend fades out towards the mid-plane (zero on it and beyond): the
        # two hips' zones meet at the crotch, where both would turn the same skin
        side = float(np.sign(Hp[1] - y0))
        fade = smoothstep(side * (V[:, 1] - y0) - CROTCH_FADE * r_h, CROTCH_FADE * r_h)
        knee = _straight_knee(V, leg & (g < gH), s, Hp, K, A, shank, H)
        A_straight = K + rotate((A - K)[None], knee.axis, np.array([knee.angle]))[0]
        hip = Joint("hip", s, Hp, np.zeros(3), 0.0, gH - g, h_h,
                    np.isfinite(g).astype(float) * fade, unit(A_straight - Hp))
        out.append((ankle, hip, side, r_a, knee))
    return out


def _straight_knee(V, mask, s: int, Hp, K, A, shank, H) -> Joint:
    """The knee joint that turns the shank onto the thigh in the side view (``x``-``z``).

    A standing knee is bent a few degrees backwards or forwards in the sagittal plane
    (hyperextended or flexed: 173-175° on the SMPL templates); the knee turns the shank
    about the lateral axis ``y`` by that side-view angle, blended over the knee's ring
    (blend factor 1.0), so that the posed leg is straight seen from the side.  Its
    sideways angle (the legs' spread) is the hip's to correct.
    """
    t, u = (K - Hp) * [1.0, 0.0, 1.0], (A - K) * [1.0, 0.0, 1.0]
    angle = math.atan2(float(np.cross(u, t)[1]), float(u @ t))
    r_k = band_radius(V, np.where(mask, np.abs((V - K) @ shank), np.inf), 0.008 * H,
                      least=RING_LEAST)
    return Joint("knee", s, K, np.array([0.0, 1.0, 0.0]), angle, (V - K) @ shank,
                 K_BLEND["knee"] * r_k, mask.astype(float), shank)


def _aim_leg(hip: Joint, side: float, beta: float) -> Joint:
    t = np.array([math.cos(beta), -side * math.sin(beta), 0.0])
    axis, angle = between(hip.bone, t, np.array([0.0, 0.0, 1.0]))
    return hip.with_angle(axis, angle)


def _point_foot(ankle: Joint, knee: Joint, hip: Joint) -> Joint:
    """The ankle turned so that the posed foot points :data:`FOOT_ANGLE` from ``+x``."""
    g = math.radians(FOOT_ANGLE)
    posed = np.array([math.cos(g), 0.0, -math.sin(g)])
    target = rotate(rotate(posed[None], hip.axis, np.array([-hip.angle])),   # standing axes
                    knee.axis, np.array([-knee.angle]))[0]
    axis, angle = between(ankle.bone, unit(target), np.array([0.0, 1.0, 0.0]))
    return ankle.with_angle(axis, angle)


def _keys(pairs: np.ndarray, m: int) -> np.ndarray:
    P = np.asarray(pairs, np.int64).reshape(-1, 2)
    return np.unique(P.min(axis=1) * np.int64(m) + P.max(axis=1))


class Crossings:
    """Face pairs that cross between two sets of faces and did not cross standing.

    Parameters
    ----------
    V, F : ndarray
        Standing vertices and faces.
    """

    def __init__(self, V: np.ndarray, F: np.ndarray):
        self.F = np.asarray(F)
        self.plan = SelfIntersectionPlan.build(np.asarray(V, np.float64), self.F)
        self.before = _keys(self.plan.pairs(np.asarray(V, np.float64)), len(self.F))

    def added(self, P: np.ndarray) -> np.ndarray:
        """Added pairs (k, 2) at the vertices ``P``."""
        k = np.setdiff1d(_keys(self.plan.pairs(P), len(self.F)), self.before)
        m = np.int64(len(self.F))
        return np.stack([k // m, k % m], axis=1)

    def between(self, P: np.ndarray, a: np.ndarray, b: np.ndarray) -> int:
        """Added pairs with one face in the face mask ``a`` and the other in ``b``."""
        k = self.added(P)
        return int(np.sum((a[k[:, 0]] & b[k[:, 1]]) | (b[k[:, 0]] & a[k[:, 1]])))


def _search(angles, build, defects) -> tuple:
    """The first angle of ``angles`` whose posed body has no defect, else the one with fewest.

    ``defects(joints)`` counts them: crossings added between the parts watched, plus one
    when a gap is below :data:`GAP`.
    """
    best = None
    for a in angles:
        js = build(a)
        n = defects(js)
        if n == 0:
            return a, js
        if best is None or n < best[0]:
            best = (n, a, js)
    return best[1], best[2]


def pose_streamline(V: np.ndarray, F: np.ndarray, lm: dict) -> PoseResult:
    """Move a standing body into streamline (METHODS §3.4, M10a–M10c).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Standing vertices, body frame (``x`` head → feet, ``z`` to the back), m.
    F : ndarray of int, shape (m, 3)
        Faces, closed and outward.
    lm : dict
        Standing landmarks (:func:`undulate.body.standing.standing_landmarks`).

    Returns
    -------
    PoseResult
    """
    V = np.asarray(V, np.float64)
    y0 = 0.5 * (lm[HIPS][0, 1] + lm[HIPS][1, 1])
    arms = _arm_joints(V, lm, y0)
    legs = _leg_joints(V, lm, y0)
    x_neck = min(lm[SHOULDERS][:, 0]) - 0.02 * lm["height"]
    head = np.flatnonzero(V[:, 0] < x_neck)
    # arms: straight, then over the head, as close to the hands meeting as the head allows
    cross = Crossings(V, F)
    elbows = [e for e, *_ in arms]
    Pe = chain_positions(V, elbows)
    arm_pts = [np.flatnonzero(sh.weights() >= 1.0) for _, sh, _, _ in arms]
    hand_pts = [np.flatnonzero(lm["geodesic"][s] < HAND * lm["height"]) for s in (0, 1)]
    moved = np.any([sh.weights() > 0 for _, sh, _, _ in arms], axis=0)
    head = np.flatnonzero((V[:, 0] < x_neck) & ~moved)
    on_arm = np.any(np.isin(F, np.concatenate(arm_pts)), axis=1)
    on_head = np.all((V[F, 0] < x_neck) & ~moved[F], axis=1)
    L = [np.linalg.norm(carried(lm[FINGERTIPS][s], [elbows[s]]) - lm[SHOULDERS][s])
         for s in (0, 1)]
    half = [abs(lm[SHOULDERS][s, 1] - y0) for s in (0, 1)]
    reach = min(math.asin(min(1.0, max(0.0, (half[s] - arms[s][3] - GAP) / L[s])))
                for s in (0, 1))
    top = min(math.radians(180.0 - ARM_ANGLE), reach)
    tries = np.arange(math.degrees(top), -(180.0 - ARM_ANGLE) - ANGLE_STEP / 2, -ANGLE_STEP)

    def build_arms(a_deg):
        return [_aim_arm(arms[s][1], arms[s][2], math.radians(a_deg)) for s in (0, 1)]

    def arm_gaps(P):
        g_head = min(_gap(P[p], P[head]) for p in arm_pts) if len(head) else math.inf
        return g_head, _gap(P[hand_pts[0]], P[hand_pts[1]])

    def arm_defects(js):
        P = chain_positions(Pe, js)
        return cross.between(P, on_arm, on_head) + int(min(arm_gaps(P)) < GAP)

    _, shoulders = _search(tries, build_arms, arm_defects)
    wrists = [_bend_wrist(V, lm, s, elbows[s], shoulders[s], y0, hand_pts[s]) for s in (0, 1)]
    # legs: parallel, then together as far as a gap between them allows; feet pointed
    half_l = [abs(lm[HIPS][s, 1] - y0) for s in (0, 1)]
    Ll = [np.linalg.norm(lm[ANKLES][s] - lm[HIPS][s]) for s in (0, 1)]
    reach_l = min(math.asin(min(1.0, max(0.0, (half_l[s] - legs[s][3] - GAP) / Ll[s])))
                  for s in (0, 1))
    tries_l = np.arange(math.degrees(reach_l), -LEG_APART - ANGLE_STEP / 2, -ANGLE_STEP)
    leg_pts = [np.flatnonzero(leg[1].weights() >= 1.0) for leg in legs]
    on_leg = [np.any(leg[1].weights()[F] > 0, axis=1) for leg in legs]
    knees = [legs[s][4] for s in (0, 1)]

    def build_legs(b_deg):
        hips = [_aim_leg(legs[s][1], legs[s][2], math.radians(b_deg)) for s in (0, 1)]
        return [_point_foot(legs[s][0], knees[s], hips[s]) for s in (0, 1)] + knees + hips

    def leg_defects(js):
        P = chain_positions(V, js)
        return (cross.between(P, on_leg[0], on_leg[1])
                + int(_gap(P[leg_pts[0]], P[leg_pts[1]]) < GAP))

    _, leg_js = _search(tries_l, build_legs, leg_defects)
    joints = wrists + elbows + shoulders + leg_js
    P = chain_positions(V, joints)
    pivots = {("shoulder", s): shoulders[s].pivot for s in (0, 1)}
    pivots.update({("hip", s): leg_js[4 + s].pivot for s in (0, 1)})
    V0 = volume(V, F)
    D = correction(P, joints, pivots)
    N = smallest_root(volume_cubic(P, D, F), V0)
    Vp = P + N * D
    lm_out = _moved_landmarks(lm, elbows, shoulders, leg_js)
    tips = np.asarray(lm["tip_vertices"])          # the tips are vertices: where they went
    lm_out[FINGERTIPS], lm_out[TOES] = Vp[tips[:2]], Vp[tips[2:]]
    ex = np.array([1.0, 0.0, 0.0])

    def angle(a, b):
        return math.degrees(math.acos(float(np.clip(unit(b - a) @ ex, -1.0, 1.0))))

    g_head, g_hands = arm_gaps(Vp)
    return PoseResult(
        V=Vp, landmarks=lm_out, N=float(N), volume_before=V0, volume_after=volume(Vp, F),
        arm_angle=np.array([angle(lm_out[SHOULDERS][s], lm_out[ELBOWS][s]) for s in (0, 1)]),
        leg_angle=np.array([angle(lm_out[HIPS][s], lm_out[ANKLES][s]) for s in (0, 1)]),
        gaps={"arm_head": g_head, "hands": g_hands,
              "legs": _gap(Vp[leg_pts[0]], Vp[leg_pts[1]])},
        joints=joints)


def _moved_landmarks(lm: dict, elbows, shoulders, leg_js) -> dict:
    """The standing landmarks carried by the joints they lie beyond."""
    out = {}
    for s in (0, 1):
        arm = [elbows[s], shoulders[s]]
        ankle, knee, hip = leg_js[s], leg_js[2 + s], leg_js[4 + s]
        for key, js in ((FINGERTIPS, arm), (WRISTS, arm), (ELBOWS, [shoulders[s]]),
                        (SHOULDERS, []), (HIPS, []), (KNEES, [hip]), (ANKLES, [knee, hip]),
                        (TOES, [ankle, knee, hip])):
            out.setdefault(key, np.zeros((2, 3)))[s] = carried(lm[key][s], js)
    for key, v in lm.items():
        if key not in out and isinstance(v, np.ndarray) and v.shape == (3,):
            out[key] = v.copy()
    return out


def streamline_vertices(V: np.ndarray, F: np.ndarray, where: str = "mesh") -> np.ndarray:
    """A standing body's vertices moved into streamline, for ``body.pose = "streamline"``.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Standing vertices, body frame, m.
    F : ndarray of int, shape (m, 3)
        Faces.
    where : str
        Name of the mesh for messages.

    Returns
    -------
    ndarray, shape (n, 3)
        Posed vertices (:func:`pose_streamline`), the volume unchanged to rounding; a
        body in streamline already (:func:`undulate.body.pose_check.check_pose` would
        pass it) is returned as it is.

    Raises
    ------
    LandmarkError
        Not a human body, or a pose posing cannot fix (:func:`undulate.body.pose_check.posable`).
    """
    F = np.asarray(F, np.int64)
    if not posable(V, F, where=where).problems():
        return np.asarray(V, np.float64)       # in streamline already: left as it is
    return pose_streamline(V, F, standing_landmarks(V, F, where=where)).V
