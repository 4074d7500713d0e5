"""The parametric cetacean test body: closed, symmetric, flukes wide laterally and thin."""

import numpy as np
import pytest

from undulate.body.cetacean import (
    STATIONS,
    cetacean_body,
    cetacean_continuum_volume,
    cetacean_half_depth,
    cetacean_half_width,
    cetacean_mesh,
)
from undulate.errors import ConfigError, LandmarkError
from undulate.mesh.measures import volume
from undulate.mesh.repair.load import surface_defects


def test_profiles_pass_through_the_stations():
    for xi, b, h in STATIONS:
        assert cetacean_half_width(xi) == pytest.approx(b, rel=1e-12)
        assert cetacean_half_depth(xi) == pytest.approx(h, rel=1e-12)
    assert cetacean_half_width(0.0) == 0.0 == cetacean_half_depth(1.0)
    xi = np.linspace(0.0, 1.0, 2001)
    assert np.all(cetacean_half_width(xi) >= 0) and np.all(cetacean_half_depth(xi) >= 0)


def test_flukes_wide_laterally_thin_dorsoventrally():
    xi = np.linspace(0.91, 0.99, 50)
    assert np.all(cetacean_half_width(xi) > 3 * cetacean_half_depth(xi))
    assert cetacean_half_width(0.96) / cetacean_half_depth(0.96) > 10
    # the tail stock is laterally compressed
    assert cetacean_half_depth(0.83) > 2 * cetacean_half_width(0.83)


def test_mesh_closed_outward_symmetric_and_volume_converges():
    V, F = cetacean_mesh(length=2.5, n_axial=120, n_around=32)
    assert surface_defects(V, F) == []
    assert len(V) - len(np.unique(np.sort(np.concatenate(
        [F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)) + len(F) == 2
    for axis in (1, 2):  # mirror symmetric in y and z
        M = V.copy()
        M[:, axis] *= -1
        d = np.min(np.linalg.norm(M[:, None, :] - V[None, ::7, :], axis=2), axis=0)
        assert d.max() <= 1e-12
    exact = cetacean_continuum_volume(2.5)
    errs = [abs(volume(*cetacean_mesh(length=2.5, n_axial=n, n_around=m)) / exact - 1)
            for n, m in ((60, 16), (120, 32), (240, 64))]
    assert errs[0] > errs[1] > errs[2] and errs[2] < 2e-3


def test_body_landmarks():
    b = cetacean_body(length=3.0, n_axial=40, n_around=16)
    assert b.kind == "fish" and b.name == "cetacean"
    assert np.allclose(b.landmarks["tail"], [3.0, 0, 0])
    assert b.landmarks["fix_point"][0] == pytest.approx(0.9)
    assert b.V[:, 0].max() == pytest.approx(3.0)


@pytest.mark.parametrize("kw", [dict(length=0), dict(n_around=30), dict(n_axial=2),
                                dict(length=float("inf"))])
def test_bad_settings(kw):
    with pytest.raises(ConfigError):
        cetacean_mesh(**kw)


def test_bad_fix_point():
    with pytest.raises(LandmarkError):
        cetacean_body(fix_point=3.0)
