"""Fins carried by the backbone's frame at their root (M22, M23; METHODS §2.7)."""

import numpy as np
import pytest
from finned_trout import finned_trout

from undulate.body.cetacean import cetacean_body
from undulate.body.trout import trout_body
from undulate.deform.fish.fins import Fins, carry, effective_offset, fin_stations
from undulate.deform.fish.fish import fish_deformation
from undulate.errors import ConfigError
from undulate.measure.defects import frame_defects
from undulate.measure.fish_summary import fold_summary
from undulate.measure.metrics import measure_pose, with_intersections
from undulate.measure.prone import ProneReference, prone_skeleton

#: The frames where the finned trout's right and left fin fold when bent (the concave side).
FOLDING_TIMES = (0.2, 0.7)


@pytest.fixture(scope="module")
def finned():
    return finned_trout()


def test_the_built_in_bodies_have_no_fin():
    # the built-in trout (default resolution) and the cetacean: their runs are the ones
    # without the carriage, bit for bit
    for body in (trout_body(), cetacean_body()):
        d = fish_deformation(body)
        assert d.fins.count == 0 and d.fins.vertices.size == 0


def test_the_fins_of_the_test_body_are_found(finned):
    d = fish_deformation(finned)
    f = d.fins
    assert f.count == 2 and sorted(f.side.tolist()) == [-1, 1]
    # both sheets, root along ξ ∈ [0.26, 0.40], reach 0.12 m beyond a 0.025 m side
    assert np.all(f.x_range[:, 0] > 0.25) and np.all(f.x_range[:, 1] < 0.41)
    assert f.reach == pytest.approx(finned.V[:, 1].max(), rel=1e-12)
    assert np.all(f.root_w < 0.5 * f.reach)


def test_a_fin_that_folds_bent_does_not_carried_and_the_remedy_says_so(finned):
    bent = fish_deformation(finned, fins="bent")
    carried = fish_deformation(finned)
    ref = ProneReference.of(finned, prone_skeleton(carried, finned))
    mb = [measure_pose(ref, finned, bent.pose(t), intersections=False) for t in FOLDING_TIMES]
    assert all(m.folds > 0 for m in mb)
    assert all(bent.fold_kw(t).max() > 1.1 for t in FOLDING_TIMES)
    _, lines = fold_summary(finned, bent, mb)
    # the frame's entry names the place, the side and the part too
    assert frame_defects(finned, bent, mb[0])["folds_where"].endswith(
        "right (+y) side, on the fin")
    assert "on the fin" in lines[0]
    assert lines[-1].startswith('to avoid it: carry the fin with the backbone\'s frame at its '
                                'root (method.fins = "carried"')
    # the remedy given, applied: no fold, no self-intersection, the volume as bent
    for t, m_bent in zip(FOLDING_TIMES, mb, strict=True):
        pose = carried.pose(t)
        m = measure_pose(ref, finned, pose, intersections=False)
        assert m.folds == 0 and carried.fold_kw(t).max() < 0.7  # 0.64 measured
        # 0.059 % carried, 0.057 % bent: the discretisation of the 19k-face body
        assert abs(m.volume_error_pct) < 0.1 and abs(m_bent.volume_error_pct) < 0.1
        assert abs(m.length_error_pct) < 1e-8
    m = with_intersections(ref, finned, m, pose.V)
    assert m.self_intersections_added == 0


def test_the_table_path_equals_the_numpy_reference(finned):
    d = fish_deformation(finned)
    moved = d.fins.mask(len(finned.V))
    for t in FOLDING_TIMES:
        a, b = d.pose(t), d.pose_reference(t)
        assert np.abs(a.V - b.V).max() < 1e-12
        assert np.abs(a.bend_angle - b.bend_angle).max() < 1e-11
        # and the carriage moved the fins off the normal map
        normal = fish_deformation(finned, fins="bent").pose(t).V
        assert np.abs(a.V[moved] - normal[moved]).max() > 1e-3
        assert np.array_equal(a.V[~moved], normal[~moved])


def _one_fin(root_X=0.01, root_w=0.02, ramp=0.03):
    return Fins(vertices=np.zeros(0, np.int64), label=np.zeros(0, np.int64),
                root_X=np.array([root_X]), root_w=np.array([root_w]), ramp=np.array([ramp]),
                reach=np.array([root_w + 2 * ramp]), side=np.array([1]),
                x_range=np.array([[0.0, 1.0]]))


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_the_area_jacobian_is_one_minus_kappa_w_eff(sign):
    # (M22) on a circular backbone of radius R (κ = 1/R, B(X) on the arc, T and N its
    # frame), differentiated numerically in (X0, w0), against (M23)'s 1 − κ w_eff.
    R = 0.2
    fins = _one_fin()
    rng = np.random.default_rng(5)
    X0 = rng.uniform(-0.02, 0.04, 200)
    w0 = sign * rng.uniform(0.0, 0.1, 200)
    fins = Fins(**{**fins.__dict__, "label": np.zeros(200, np.int64)})

    def mapped(X, w):
        Xm, _ = fin_stations(X, w, fins)
        th = Xm / R
        B = np.column_stack([R * np.sin(th), np.zeros_like(th), R * (1 - np.cos(th))])
        return carry(B, th, X - Xm, w, bend_axis=2)[:, [0, 2]]

    h = 1e-6
    dX = (mapped(X0 + h, w0) - mapped(X0 - h, w0)) / (2 * h)
    dw = (mapped(X0, w0 + h) - mapped(X0, w0 - h)) / (2 * h)
    J = dX[:, 0] * dw[:, 1] - dX[:, 1] * dw[:, 0]
    Xm, s = fin_stations(X0, w0, fins)
    assert np.ptp(s) > 0.9  # normal map, ramp and rigid part all sampled
    np.testing.assert_allclose(J, 1.0 - effective_offset(X0, w0, fins) / R, atol=1e-7)


def test_a_bad_fin_mode_is_refused(finned):
    with pytest.raises(ConfigError, match="fins = 'rigid'"):
        fish_deformation(finned, fins="rigid")
