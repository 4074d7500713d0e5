"""The hybrid's spine (:mod:`undulate.deform.human.spine`): compiled tables and the reference."""

import numpy as np
import pytest

from undulate.deform.human.spine import piece_lengths, solve_hip_end, spine_state

#: Deviations (δ_7, δ_3) of T7 and L3 (m) on a 0.545 m backbone, knots at 0.14 and 0.34 m:
#: straight, the default prone spine and strong bends either way.
BENDS = ((0.0, 0.0), (0.015, 0.024), (-0.02, 0.05), (0.04, -0.03))


@pytest.mark.parametrize("d7, d3", BENDS)
def test_compiled_tables_equal_the_quadrature_reference(d7, d3):
    """(M3) twice: marching Newton into Hermite cells (spine_nb) and the quadrature map."""
    st = spine_state(0.14, 0.34, np.array([d7, d3]), 0.545, 0.0)
    s = np.linspace(-0.02, st.length + 0.02, 20001)  # straight beyond either end
    u, delta, c, sn, psi = st.table.evaluate(s)
    u_ref = s + st.correction(s)
    fx = st.curve.slope(u_ref)
    assert np.abs(u - u_ref).max() < 1e-12  # both solve to 1e-12 of the backbone: 3e-13 m seen
    assert np.abs(delta - st.curve.value(u_ref)).max() < 1e-12
    # an error in u turns the angle by the curvature times it (2.4e-12 rad at κ = 10.5 1/m)
    turn = 1e-12 * (1.0 + np.abs(st.curve.curvature(u_ref)).max())
    assert np.abs(psi - np.arctan(fx)).max() < turn
    assert np.abs(c - 1 / np.sqrt(1 + fx * fx)).max() < turn
    assert np.abs(sn - fx / np.sqrt(1 + fx * fx)).max() < turn
    assert st.table.error <= 1e-12 * st.length


@pytest.mark.parametrize("d7, d3", BENDS)
def test_compiled_hip_end_equals_the_bracketing_reference(d7, d3):
    """u_H by Newton on the Gauss–Legendre length (step_run) and by Brent on the quadrature."""
    st = spine_state(0.14, 0.34, np.array([d7, d3]), 0.545, 0.0)
    tables = st.curve.tables()
    assert np.abs(piece_lengths(st.curve, tables) - st.lengths).max() < 1e-15
    assert abs(st.length - 0.545) < 1e-15
    rest = 0.545 - st.lengths[:2].sum()
    assert abs(solve_hip_end(0.34, d3, rest) - st.u_hip) < 1e-14
