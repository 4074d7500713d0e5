import numpy as np
import pytest

from undulate.body.refine import refined_body
from undulate.body.swimmer import swimmer_body
from undulate.deform.human.chain import excursions, prone_pivots, rigid_deformation
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.errors import ConfigError
from undulate.motion.kick import DolphinKick
from undulate.vocabulary import ANKLE, FEET, KNEE, THIGHS, TOE

STILL = dict(heave_amplitude=0.0, torso=(0, 0, 0), hip=(0, 0, 0), knee=(0, 0, 0),
             ankle=(0, 0, 0), arms=(0, 0, 0))


@pytest.fixture(scope="module")
def body():
    return swimmer_body()


def _R(a):  # rotation in the x–z plane, x towards z, written out independently
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, -s], [0, 1, 0], [s, 0, c]])


def test_segment_lengths_constant(body):
    d = rigid_deformation(body)
    P0 = prone_pivots(body)
    L0 = np.linalg.norm(np.diff(P0, axis=0), axis=1)
    for t in np.arange(8) / 8:
        sk = d.pose(t).skeleton
        L = np.linalg.norm(np.diff(sk, axis=0), axis=1)
        assert np.max(np.abs(L / L0 - 1)) < 1e-12


def test_zero_amplitudes_is_identity(body):
    d = rigid_deformation(body, DolphinKick(**STILL))
    p = d.pose(0.37)
    assert np.max(np.abs(p.V - body.V)) < 1e-15
    assert np.all(p.bend_angle == 0)


def test_positive_knee_angle_lifts_the_shank(body):
    th = np.radians(20.0)
    kick = DolphinKick(**{**STILL, "knee": (20.0, 0.0, 0.0)})
    P0 = prone_pivots(body)
    Pt = kick.pivots(0.0, P0)
    assert np.allclose(Pt[:KNEE + 1], P0[:KNEE + 1])
    assert np.allclose(Pt[ANKLE], P0[KNEE] + _R(th) @ (P0[ANKLE] - P0[KNEE]), atol=1e-15)
    assert np.allclose(Pt[TOE], P0[KNEE] + _R(th) @ (P0[TOE] - P0[KNEE]), atol=1e-15)
    assert Pt[ANKLE, 2] > P0[ANKLE, 2] + 0.1  # distal end towards the back (+z)
    # feet vertices move as the ankle–toe bone does
    d = rigid_deformation(body, kick)
    feet = body.vertex_parts == FEET
    V = d.pose(0.0).V
    assert np.allclose(V[feet], P0[KNEE] + (body.V[feet] - P0[KNEE]) @ _R(th).T, atol=1e-14)
    thighs = (body.vertex_parts == THIGHS) & (body.V[:, 0] < P0[KNEE, 0])
    assert np.allclose(V[thighs], body.V[thighs], atol=1e-15)


def test_torso_angle_and_heave_move_the_arms_along(body):
    kick = DolphinKick(**{**STILL, "heave_amplitude": 0.03, "torso": (10.0, 0.0, 0.0)})
    d = rigid_deformation(body, kick)
    t = 0.25  # heave at its peak
    V = d.pose(t).V
    expect = body.V @ _R(np.radians(10.0)).T + [0.0, 0.0, 0.03]
    assert np.allclose(V, expect, atol=1e-14)


def test_parts_are_rigid(body):
    d = rigid_deformation(body)
    V = d.pose(0.6).V
    P0 = prone_pivots(body)
    x = body.V[:, 0]
    shank = (x > P0[KNEE, 0]) & (x < P0[ANKLE, 0])
    idx = np.flatnonzero(shank)[::50]
    D0 = np.linalg.norm(body.V[idx, None] - body.V[None, idx], axis=-1)
    D1 = np.linalg.norm(V[idx, None] - V[None, idx], axis=-1)
    assert np.max(np.abs(D1 - D0)) < 1e-12


def test_excursions(body):
    ex = excursions(DolphinKick(), body, frames=200)
    assert ex["shoulder"] == pytest.approx(0.07, abs=1e-12)
    assert 0.4 <= ex["toe"] <= 0.65
    assert ex["shoulder"] < ex["hip"] < ex["knee"] < ex["ankle"] < ex["toe"]


def test_map_points_matches_pose(body):
    d = rigid_deformation(body)
    idx = np.arange(0, body.n_vertices, 97)
    assert np.allclose(d.map_points(body.V[idx], 0.3), d.pose(0.3).V[idx], atol=1e-15)


def test_bad_kick():
    with pytest.raises(ConfigError, match="motion.knee"):
        DolphinKick(knee=(1.0, 2.0))
    with pytest.raises(ConfigError, match="frequency"):
        DolphinKick(frequency=0.0)
    with pytest.raises(ConfigError, match="unknown"):
        DolphinKick.from_mapping({"kne": (0, 0, 0)})


def test_angles_in_degrees_radians_inside():
    k = DolphinKick()
    th = k.joint_angles(0.0)
    assert th[2] == pytest.approx(np.radians(30.0 + 31.8 * np.sin(np.radians(116.0))))
    assert k.absolute_angles(0.0)[3] == pytest.approx(th[:4].sum())


@pytest.mark.parametrize("method", ["rigid", "skin-stretched"])
def test_compiled_chain_pose_in_input_order_equals_numpy_path(body, method):
    fine = refined_body(body, 2 * body.n_faces, seed=4)  # shuffled vertices
    make = rigid_deformation if method == "rigid" else skin_stretched_deformation
    d = make(fine)
    assert len(d.plan.pivot) < fine.n_vertices  # rigid parts share a slot
    for t in (0.0, 0.35, 0.8):
        a, b = d.pose_reference(t), d.pose(t)
        assert np.abs(a.V - b.V).max() < 1e-14
        assert np.abs(a.bend_angle - b.bend_angle).max() < 1e-15
        assert np.array_equal(a.skeleton, b.skeleton)
