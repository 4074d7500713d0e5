"""Nearly coincident vertices are found; a clean mesh has none."""

import numpy as np

from undulate.body.trout import trout_mesh
from undulate.mesh.repair.near import nearly_coincident


def test_a_split_vertex_is_found_with_its_distance():
    V, F = trout_mesh(triangles=2000)
    k = int(F[7, 0])
    V2 = np.vstack([V, V[k] + [1e-9, 0.0, 0.0]])
    pairs, d = nearly_coincident(V2, [k, len(V2) - 1])
    assert sorted(map(tuple, pairs.tolist())) == [(k, len(V2) - 1), (len(V2) - 1, k)]
    np.testing.assert_allclose(d, 1e-9, rtol=1e-6)


def test_the_clean_trout_has_none():
    V, _ = trout_mesh(triangles=2000)
    pairs, d = nearly_coincident(V, np.arange(len(V)))
    assert pairs.shape == (0, 2) and d.shape == (0,)
