"""The midline curve and the map along it (:mod:`undulate.body.midline.curve`): exact inverses."""

import numpy as np
import pytest

from undulate.body.midline.curve import arc_midline, bend_along, unbend


def test_unbend_inverts_bend_along_exactly():
    rng = np.random.default_rng(3)
    P = np.column_stack([rng.uniform(0.0, 0.4, 500), rng.uniform(-0.05, 0.05, 500),
                         rng.uniform(-0.05, 0.05, 500)])
    arc = arc_midline(0.5, 0.3)  # κ n ≤ 0.05/0.3 < 1
    Q = bend_along(P, arc, x0=-0.05)
    U, kn, _ = unbend(Q, arc)
    U[:, 0] -= 0.05
    assert np.max(np.abs(U - P)) <= 1e-12
    assert kn.max() < 1.0


def test_arc_midline_is_closed_form():
    arc = arc_midline(1.0, 0.5)
    assert np.allclose(np.hypot(arc.B[:, 0], arc.B[:, 1] - 0.5), 0.5, atol=1e-15)
    assert arc.polyline_length() == pytest.approx(1.0, rel=1e-9)
