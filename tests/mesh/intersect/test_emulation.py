"""libigl's shared-vertex and shared-edge tests, emulated: one source, on arrays and compiled."""

import numpy as np

from undulate.mesh.intersect import emulation_nb


def test_emulation_runs_the_same_on_arrays_and_scalars():
    rng = np.random.default_rng(3)
    P = rng.normal(size=(10, 500, 3))
    P[9] = P[8] + 1e-9 * rng.normal(size=(500, 3))  # nearly degenerate second edge
    pts = [tuple(P[k, :, c] for c in range(3)) for k in range(10)]
    with np.errstate(all="ignore"):
        vec = emulation_nb.vertex_pair_np(*pts)
        edge = emulation_nb.edge_pair_np(*pts[:6])
    for i in range(500):
        args = [tuple(float(P[k, i, c]) for c in range(3)) for k in range(10)]
        assert emulation_nb.vertex_pair_nb(*args) == vec[i]
        assert emulation_nb.edge_pair_nb(*args[:6]) == edge[i]
