"""libigl's shared-vertex and shared-edge tests, emulated: one source, on arrays and compiled."""

import numpy as np

from undulate.mesh.intersect import emulation_nb


def test_compiled_emulation_equals_the_array_emulation():
    # the compiled scalar decisions against the same source run on numpy arrays
    rng = np.random.default_rng(3)
    P = rng.normal(size=(10, 500, 3))
    P[9] = P[8] + 1e-9 * rng.normal(size=(500, 3))  # nearly degenerate second edge
    # shared edge P[1] P[2]: the second half of the pairs folded (nearly) flat onto F,
    # G = (P[2], P[1], G2) with G2 beside P[0], lifted off F's plane by 1e-12 to 1e-4
    n = np.cross(P[1] - P[0], P[2] - P[0])
    tilt = np.logspace(-12, -4, 250)[:, None] * n[250:] / np.linalg.norm(n[250:], axis=1)[:, None]
    P[3, 250:], P[4, 250:] = P[2, 250:], P[1, 250:]
    P[5, 250:] = P[0, 250:] + 0.3 * (P[1, 250:] - P[0, 250:]) + tilt
    pts = [tuple(P[k, :, c] for c in range(3)) for k in range(10)]
    with np.errstate(all="ignore"):
        vec = emulation_nb.vertex_pair_np(*pts)
        edge = emulation_nb.edge_pair_np(*pts[:6])
    for i in range(500):
        args = [tuple(float(P[k, i, c]) for c in range(3)) for k in range(10)]
        assert emulation_nb.vertex_pair_nb(*args) == vec[i]
        assert emulation_nb.edge_pair_nb(*args[:6]) == edge[i]
