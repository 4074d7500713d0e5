"""The fish methods' frame tables (:mod:`undulate.deform.fish.table`) and their compiled passes."""

import numpy as np
import pytest

from undulate.deform.fish.fish import fish_deformation
from undulate.deform.fish.table import map_line, map_points


@pytest.mark.parametrize("method", ["length-corrected", "simple", "shift"])
@pytest.mark.parametrize("t", [0.0, 0.3, 0.77])
def test_fish_kernel_equals_fish_deformation(shuffled_trout, t, method):
    d = fish_deformation(shuffled_trout, method=method)
    a, b = d.pose_reference(t), d.pose(t)
    # both solve (M3) to 1e-12 of the 0.4 m span; the table adds ~1e-14 m
    assert np.abs(a.V - b.V).max() < 1e-12
    assert np.abs(a.skeleton - b.skeleton).max() < 1e-12
    # angles follow X_t with slope |f_XX|/g² (< ~20 1/m here): the solver's 4e-13 m becomes ~1e-11
    assert np.abs(a.bend_angle - b.bend_angle).max() < 1e-10
    if method != "length-corrected":  # no solve: only the table's own error is left
        assert np.abs(a.V - b.V).max() < 1e-13
        assert np.abs(a.bend_angle - b.bend_angle).max() < 1e-11  # atan f_X: 5e-12 rad seen


def test_fish_kernel_independent_of_vertex_order(shuffled_trout):
    from undulate.body.layout import axial_order, renumbered

    order = axial_order(shuffled_trout.V)
    a = fish_deformation(shuffled_trout).pose(0.4)
    b = fish_deformation(renumbered(shuffled_trout, order)).pose(0.4)
    assert np.array_equal(a.V[order], b.V)


@pytest.mark.parametrize("method", ["length-corrected", "simple", "shift"])
def test_compiled_passes_equal_the_table_look_up_in_numpy(shuffled_trout, method):
    """map_points and map_line (table_nb) against the same cell, Horner steps and (P6) in numpy."""
    d = fish_deformation(shuffled_trout, method=method)
    table = d.frame_table(0.3)
    P0, w = d.V0, d.bend_axis
    v = (P0[:, 0] - d.x_f - table.lo) * table.inv_h
    i = np.clip(np.floor(v).astype(np.int64), 0, len(table.coef) - 1)
    u = (v - i)[:, None]
    c = table.coef[i]  # (n, 5, 4): dX, f, f_X/g, (g - 1)/g, atan f_X
    q = ((c[..., 3] * u + c[..., 2]) * u + c[..., 1]) * u + c[..., 0]
    expect = P0.copy()
    expect[:, 0] = P0[:, 0] + q[:, 0] - P0[:, w] * q[:, 2]
    expect[:, w] = P0[:, w] + q[:, 1] - P0[:, w] * q[:, 3]
    P, angle = map_points(P0, d.x_f, w, table)
    # the kernel may fuse a Horner step (one rounding instead of two): 1 ulp of 0.4 m seen
    assert np.abs(P - expect).max() <= 4 * np.spacing(0.4)
    assert np.abs(angle - q[:, 4]).max() <= 4 * np.spacing(np.pi)
    assert np.abs(q[:, 0] - table.correction(P0[:, 0] - d.x_f)).max() == 0.0
    line = d.prone_skeleton
    assert np.array_equal(map_line(line, d.x_f, w, table), map_points(line, d.x_f, w, table)[0])
