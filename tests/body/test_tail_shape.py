"""The tail's measures: a cetacean's flukes span across the depth of its tail stock."""

import numpy as np

from undulate.body.cetacean import cetacean_mesh
from undulate.body.orientation import TAIL_BLADE, TAIL_STOCK, _midline
from undulate.body.tail_shape import tail_shape
from undulate.body.trout import trout_mesh
from undulate.mesh.sampling import sample_surface


def _measures(V, F):
    P = sample_surface(V, F, 6000, seed=1)
    c = P.mean(axis=0)
    a = np.eye(3)[0]
    return tail_shape(P, _midline(P, c, a, float(np.ptp(P[:, 0]))), 1.0, TAIL_BLADE, TAIL_STOCK)


def test_flukes_span_across_the_stock_and_a_tail_fin_along_it():
    f, af, p, ap = _measures(*cetacean_mesh(n_axial=120, n_around=32))
    assert abs(f[1]) > 0.99 and abs(p[2]) > 0.99 and af > 3.0 and ap > 1.3, (f, af, p, ap)
    f, af, p, ap = _measures(*trout_mesh(triangles=4000))
    assert abs(f @ p) > 0.99 and abs(p[2]) > 0.99, (f, p)
