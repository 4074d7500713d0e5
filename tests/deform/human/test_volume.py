import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.deform.human.volume import (
    calibrate_wave,
    gamma,
    smallest_root,
    volume_corrected_deformation,
    volume_cubic,
)
from undulate.errors import ConfigError, SolverError
from undulate.mesh.measures import volume
from undulate.motion.kick import DolphinKick
from undulate.planar import rotate_in_plane

STILL = dict(heave_amplitude=0.0, torso=(0, 0, 0), hip=(0, 0, 0), knee=(0, 0, 0),
             ankle=(0, 0, 0), arms=(0, 0, 0))


@pytest.fixture(scope="module")
def body():
    return swimmer_body()


@pytest.fixture(scope="module")
def exact(body):
    return volume_corrected_deformation(body)


def test_gamma():
    h = 0.2
    assert gamma(0.0, h) == 1.0
    assert gamma(np.array([-h, h, 0.3]), h).tolist() == [0.0, 0.0, 0.0]
    assert gamma(h / 2, h) == pytest.approx(0.5625)


def test_volume_cubic_against_direct_volume(body, exact):
    p = exact.skin.pose(0.3)
    Dt = rotate_in_plane(exact.D0, p.bend_angle, 2)
    c = volume_cubic(p.V, Dt, body.F, exact.faces)
    for N in (-3.0, 0.5, 7.0):
        poly = c[0] + c[1] * N + c[2] * N**2 + c[3] * N**3
        assert poly == pytest.approx(volume(p.V + N * Dt, body.F), rel=1e-12)


def test_smallest_root():
    # (N − 1)(N + 0.5)(N − 3) = N³ − 3.5 N² + N + 1.5
    assert smallest_root(np.array([1.5, 1.0, -3.5, 1.0]), 0.0) == pytest.approx(-0.5)
    with pytest.raises(SolverError):
        smallest_root(np.array([1.0, 0.0, 0.0, 0.0]), 2.0)


def test_exact_mode_restores_volume(body, exact):
    V0 = volume(body.V, body.F)
    skin = skin_stretched_deformation(body)
    for t in (0.0, 0.3, 0.7):
        p = exact.pose(t)
        assert abs(volume(p.V, body.F) / V0 - 1) < 1e-6
        assert abs(volume(skin.pose(t).V, body.F) / V0 - 1) > 1e-4  # there was an error
        assert np.array_equal(p.skeleton, skin.pose(t).skeleton)


def test_still_body_needs_no_correction(body):
    d = volume_corrected_deformation(body, DolphinKick(**STILL))
    assert d.exact_N(0.2) == pytest.approx(0.0, abs=1e-9)
    assert np.max(np.abs(d.pose(0.2).V - body.V)) < 1e-12


def test_static_N_is_affine(body, exact):
    t = 0.45
    skin = exact.skin.pose(t)
    d0 = volume_corrected_deformation(body, mode="static", N=0.0)
    assert np.max(np.abs(d0.pose(t).V - skin.V)) < 1e-15
    d1 = volume_corrected_deformation(body, mode="static", N=0.01)
    d2 = volume_corrected_deformation(body, mode="static", N=0.02)
    assert np.allclose(d2.pose(t).V - skin.V, 2 * (d1.pose(t).V - skin.V), atol=1e-15)
    # feet keep their shape (k2 = 0 at the ankle)
    feet = body.V[:, 0] > body.landmarks["ankle"][0] + exact.skin.half_widths[3]
    assert np.array_equal(d1.pose(t).V[feet], skin.V[feet])


def test_calibrate_wave_recovers_a_sine():
    t = np.arange(32) / 32
    A, phi, c = 0.3, 1.1, -0.05
    N = A * np.sin(2 * np.pi * t + phi) + c
    s = 2.0  # V(N) = V0 + s (N − N_k): exact root N_k, mean cubic root mean(N_k)
    coeffs = np.column_stack([1.0 - s * N, np.full_like(t, s), 0 * t, 0 * t])
    A_fit, phi_fit, N0 = calibrate_wave(t, N, coeffs, 1.0)
    assert (A_fit, phi_fit, N0) == pytest.approx((A, phi, c), abs=1e-12)


def test_wave_mode_small_error(body):
    d = volume_corrected_deformation(body, mode="wave", calibration_frames=8)
    V0 = volume(body.V, body.F)
    err = [abs(volume(d.pose(t).V, body.F) / V0 - 1) for t in (0.1, 0.6)]
    assert max(err) < 5e-4
    assert d.report()["volume_mode"] == "wave"


def test_bad_settings(body):
    with pytest.raises(ConfigError, match="volume_mode"):
        volume_corrected_deformation(body, mode="dynamic")
    with pytest.raises(ConfigError, match="wave"):
        volume_corrected_deformation(body, mode="wave", N=1.0)
    with pytest.raises(ConfigError, match="k2"):
        volume_corrected_deformation(body, k2={"elbow": 1.0})


def test_compiled_volume_correction_equals_numpy_path():
    from undulate.body.refine import refined_body
    from undulate.body.swimmer import swimmer_body
    from undulate.deform.human.volume import volume_corrected_deformation

    base = swimmer_body()
    body = refined_body(base, 2 * base.n_faces, seed=1)  # shuffled vertices
    d = volume_corrected_deformation(body)
    assert 0 < len(d.moved) < body.n_vertices
    for t in (0.0, 0.3, 0.85):
        a, b = d.pose_reference(t), d.pose(t)
        assert np.abs(a.V - b.V).max() < 1e-13
        assert np.array_equal(a.bend_angle, b.bend_angle)
        outside = np.setdiff1d(np.arange(body.n_vertices), d.moved)
        assert np.array_equal(b.V[outside], d.skin.pose(t).V[outside])
