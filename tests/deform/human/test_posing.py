"""Posing a standing body into streamline (METHODS §3.4) on the built-in swimmer in a T-pose.

The T-pose body is the built-in swimmer with its arm vertices (reference part labels)
turned about the reference shoulders to 90° (as the pose check's tests build it), so it
is a standing-like body of the repository whose pose is known.
"""

import numpy as np
import pytest

from undulate.body.frame import BodyFrame
from undulate.body.pose_check import ARM_ANGLE_MIN, measure_pose
from undulate.body.standing import HAND, standing_landmarks
from undulate.body.swimmer import bundled_swimmer_dir, read_landmarks, vertex_labels
from undulate.deform.human.posing import (
    ARM_ANGLE,
    FOOT_ANGLE,
    GAP,
    HAND_GAP,
    WRIST_MAX,
    Crossings,
    between,
    pose_streamline,
    rotate,
    streamline_vertices,
)
from undulate.mesh.measures import volume
from undulate.mesh.repair.load import load_body_mesh

DATA = bundled_swimmer_dir()
FRAME = BodyFrame.from_axes("-z", "+y")


@pytest.fixture(scope="module")
def swimmer_body_frame():
    V, F = load_body_mesh(DATA / "female_streamline.stl")
    return FRAME.to_body(V), np.asarray(F, np.int64)


@pytest.fixture(scope="module")
def t_posed(swimmer_body_frame):
    """The swimmer with both arms turned rigidly to 90° from ``+x`` in the frontal plane."""
    V, F = swimmer_body_frame
    pts, _ = read_landmarks(DATA / "female_streamline.landmarks.json")
    ref = {k: FRAME.to_body(np.atleast_2d(v)) for k, v in pts.items()}
    labels = vertex_labels(F, np.load(DATA / "female_streamline.face_parts.npy"), len(V))
    W = V.copy()
    for s, sign in ((0, -1.0), (1, 1.0)):
        sel = (labels == 1) & (np.sign(V[:, 1]) == sign)
        S = ref["shoulders"][s]
        d = ref["fingertips"][s] - S
        th = sign * np.pi / 2 - np.arctan2(d[1], d[0])
        W[sel] = S + rotate(V[sel] - S, np.array([0.0, 0.0, 1.0]), np.full(sel.sum(), th))
    return V, F, W


def test_rotate_and_between_invert():
    rng = np.random.default_rng(3)
    u = rng.normal(size=3)
    u /= np.linalg.norm(u)
    t = rng.normal(size=3)
    t /= np.linalg.norm(t)
    axis, angle = between(u, t, np.array([0.0, 0.0, 1.0]))
    assert np.allclose(rotate(u[None], axis, np.array([angle]))[0], t, atol=1e-12)


def test_streamline_body_left_as_it_is(swimmer_body_frame):
    V, F = swimmer_body_frame
    assert np.array_equal(streamline_vertices(V, F), V)


def test_t_pose_posed(t_posed):
    V, F, W = t_posed
    lm = standing_landmarks(W, F)
    res = pose_streamline(W, F, lm)
    v0 = volume(W, F)
    assert abs(res.volume_after - v0) <= 1e-12 * v0
    assert np.all(res.arm_angle >= ARM_ANGLE - 1e-9)
    assert res.gaps["arm_head"] >= GAP and res.gaps["legs"] >= GAP
    # each hand turned at its wrist towards the other until it is HAND_GAP from the
    # mid-plane, or by WRIST_MAX: never through the mid-plane, so never through each other
    wrists = [j for j in res.joints if j.name == "wrist"]
    y0 = 0.5 * (lm["hips"][0, 1] + lm["hips"][1, 1])
    for j in wrists:
        hand = np.flatnonzero(lm["geodesic"][j.side] < HAND * lm["height"])
        side = np.sign(lm["shoulders"][j.side, 1] - y0)
        inner = float((side * (res.V[hand, 1] - y0)).min())
        assert 0 < np.degrees(j.angle) <= WRIST_MAX + 1e-9
        assert inner >= HAND_GAP - 1e-6 * lm["height"]  # the volume correction's N moves it
        assert np.degrees(j.angle) >= WRIST_MAX - 1e-9 or inner <= HAND_GAP + 0.01
    # no face of a fully turned arm crosses a face of the head it did not cross standing
    # (the T-posed body's shoulders, turned rigidly, cross already: those pairs move)
    sh = [j for j in res.joints if j.name == "shoulder"]
    moved = np.any([j.weights() > 0 for j in sh], axis=0)
    arm = np.any(np.isin(F, np.flatnonzero(np.any([j.weights() >= 1 for j in sh], axis=0))),
                 axis=1)
    head = np.all((W[F, 0] < lm["shoulders"][:, 0].min() - 0.02 * lm["height"]) & ~moved[F],
                  axis=1)
    assert Crossings(W, F).between(res.V, arm, head) == 0
    # each knee turns the shank onto the thigh in the side view: the shank it turns is
    # parallel to the thigh in x-z, and the posed leg is at least as straight as standing
    for j in (j for j in res.joints if j.name == "knee"):
        K, Hp, A = lm["knees"][j.side], lm["hips"][j.side], lm["ankles"][j.side]
        A2 = K + rotate((A - K)[None], j.axis, np.array([j.angle]))[0]
        t, u = (K - Hp)[[0, 2]], (A2 - K)[[0, 2]]
        assert abs(t[0] * u[1] - t[1] * u[0]) <= 1e-12 * np.linalg.norm(t) * np.linalg.norm(u)
        assert t @ u > 0

        def bend(L, s=j.side):
            a, b = L["hips"][s] - L["knees"][s], L["ankles"][s] - L["knees"][s]
            return np.degrees(np.arccos(a @ b / np.linalg.norm(a) / np.linalg.norm(b)))
        assert bend(res.landmarks) >= bend(lm) - 1e-9
    # each foot turns whole about its ankle (the zone ends at the ankle's plane) and
    # points FOOT_ANGLE from the axis towards the belly, as the built-in swimmer's
    for j in (j for j in res.joints if j.name == "ankle"):
        K, A = lm["knees"][j.side], lm["ankles"][j.side]
        foot = (j.mask > 0) & ((W - A) @ (A - K) >= 0.0)      # beyond the ankle's plane
        assert foot.sum() > 50 and np.all(j.weights()[foot] == 1.0)
        v = res.landmarks["toes"][j.side] - res.landmarks["ankles"][j.side]
        assert np.degrees(np.arctan2(-v[2], v[0])) == pytest.approx(FOOT_ANGLE, abs=0.5)
    tips = lm["tip_vertices"]   # the posed tips are the posed tip vertices
    assert np.array_equal(res.landmarks["fingertips"], res.V[tips[:2]])
    assert np.array_equal(res.landmarks["toes"], res.V[tips[2:]])
    rep = measure_pose(res.V, F)
    assert np.all(rep.arm_angle >= ARM_ANGLE_MIN)
    assert rep.pose == "streamline"


def test_the_wrist_bend_is_the_smallest_angle_that_brings_the_hand_to_the_mid_plane():
    """An arm already over the head (along -x), 0.05 m from the mid-plane y = 0, its hand a
    cylinder of radius 0.01 and length 0.15: turned rigidly about the wrist, the hand's
    innermost point is at y(θ) = 0.05 - 0.15 sin θ - 0.01 cos θ (the tip's inner edge), so
    the angle is the largest grid angle with y(θ) >= HAND_GAP."""
    from undulate.deform.human.posing import WRIST_STEP, Joint, _bend_wrist

    r, ell, y_arm = 0.01, 0.15, 0.05
    t = np.linspace(0.0, 0.5, 501)  # distance from the fingertip up the arm
    phi = np.linspace(0.0, 2 * np.pi, 48, endpoint=False)
    T, PH = np.meshgrid(t, phi, indexing="ij")
    V = np.column_stack([-1.15 + T.ravel(), y_arm + r * np.cos(PH.ravel()),
                         r * np.sin(PH.ravel())])
    g = T.ravel()
    H = ell / HAND
    lm = {"height": H, "geodesic": np.vstack([g, g]),
          "wrists": np.array([[-1.15 + ell, y_arm, 0.0]] * 2),
          "shoulders": np.array([[-0.65, 0.1, 0.0]] * 2),
          "fingertips": np.array([[-1.15, y_arm, 0.0]] * 2)}
    still = Joint("elbow", 0, np.zeros(3), np.array([0.0, 0.0, 1.0]), 0.0, np.zeros(len(V)),
                  0.0, np.zeros(len(V)), np.array([-1.0, 0.0, 0.0]))
    hand = np.flatnonzero(g < HAND * H)
    wrist = _bend_wrist(V, lm, 0, still, still, 0.0, hand)
    theta = np.radians(np.arange(0.0, WRIST_MAX + 1e-9, 1e-3))
    inner = y_arm - ell * np.sin(theta) - r * np.cos(theta)
    exact = np.degrees(theta[inner >= HAND_GAP].max())
    assert exact - WRIST_STEP - 0.01 <= np.degrees(wrist.angle) <= exact + 0.01
    assert np.allclose(wrist.axis, [0.0, 0.0, 1.0], atol=1e-12)  # towards the mid-plane


def test_a_coarse_limbs_ring_falls_back_to_its_nearest_vertices():
    from undulate.body.standing import band_radius
    from undulate.deform.human.posing import RING_LEAST

    # a square prism of 4 vertices per level, levels 0.1 apart: no vertex within the
    # 0.01 band of the plane at 0.05, so the ring is the nearest RING_LEAST (2 levels)
    levels = np.arange(0.0, 1.01, 0.1)
    sq = np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]]) * 0.05
    V = np.array([[x, a, b] for x in levels for a, b in sq])
    d = np.abs(V[:, 0] - 0.05)
    assert np.isnan(band_radius(V, d, 0.01))                      # the ring as it was
    r = band_radius(V, d, 0.01, least=RING_LEAST)
    assert RING_LEAST == 8 and r == pytest.approx(np.hypot(0.05, 0.05))
    # vertices of another limb (inf) are never taken: a limb of 4 vertices is its 4
    limb = np.where(np.abs(V[:, 0] - 0.3) < 1e-9, d, np.inf)
    assert band_radius(V, limb, 0.01, least=RING_LEAST) == pytest.approx(0.05)
    # eight vertices a level (an octagon): the band's own ring
    phi = np.arange(8) * np.pi / 4
    W = np.array([[x, 0.05 * np.cos(p), 0.05 * np.sin(p)] for x in levels for p in phi])
    assert band_radius(W, np.abs(W[:, 0] - 0.5), 0.01, least=RING_LEAST) == pytest.approx(0.05)
