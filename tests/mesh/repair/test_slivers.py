"""Near-degenerate slivers: a needle and a cap built into a closed sphere are removed."""

import numpy as np
import trimesh

from undulate.mesh.measures import volume
from undulate.mesh.repair.prepare import drop_slivers
from undulate.mesh.repair.slivers import (
    SLIVER_QUALITY,
    SLIVER_TOLERANCE,
    face_quality,
    remove_near_slivers,
)
from undulate.mesh.repair.verdict import surface_defects


def _sphere():
    s = trimesh.creation.icosphere(subdivisions=2)
    return np.asarray(s.vertices, dtype=np.float64), np.asarray(s.faces, dtype=np.int64)


def _with_needles(V, F, t=1e-4):
    """Split the edge a-b of face 0 at ``t`` from ``a`` (its two faces become four)."""
    a, b, c = F[0]
    g = int(np.flatnonzero(((F == b) & (np.roll(F, -1, axis=1) == a)).any(axis=1))[0])
    d = int(np.setdiff1d(F[g], [a, b])[0])
    m = len(V)
    V = np.vstack([V, (1 - t) * V[a] + t * V[b]])
    keep = np.ones(len(F), dtype=bool)
    keep[[0, g]] = False
    new = np.array([[a, m, c], [m, b, c], [b, m, d], [m, a, d]])
    return V, np.vstack([F[keep], new])


def _with_cap(V, F, t=1e-4):
    """Split face 0 at a point ``t`` of the way from the midpoint of a-b to c (a cap on a-b)."""
    a, b, c = F[0]
    mid = 0.5 * (V[a] + V[b])
    m = len(V)
    V = np.vstack([V, mid + t * (V[c] - mid)])
    return V, np.vstack([F[1:], [[a, b, m], [b, c, m], [c, a, m]]])


def _check_removed(V, F):
    assert (face_quality(V, F) < 1e-3).any()
    W, G, removed, left = remove_near_slivers(V, F)
    assert removed >= 1 and left == 0
    assert face_quality(W, G).min() >= SLIVER_QUALITY
    assert surface_defects(W, G) == ()
    v0 = volume(V, F)
    assert abs(volume(W, G) - v0) <= SLIVER_TOLERANCE * abs(v0)


def test_needles_are_collapsed():
    _check_removed(*_with_needles(*_sphere()))


def test_a_cap_is_flipped():
    _check_removed(*_with_cap(*_sphere()))


def test_a_clean_mesh_passes_unchanged():
    V, F = _sphere()
    W, G, step = drop_slivers(V, F)
    assert W is V and G is F and not step.changed


def test_the_operations_tried_are_bounded_and_the_rest_reported(monkeypatch):
    import undulate.mesh.repair.slivers as slivers

    V, F = _sphere()
    for _ in range(3):  # three needles, each at its own face 0 of the surface before
        V, F = _with_needles(V, F)
    found = int((face_quality(V, F) < SLIVER_QUALITY).sum())
    monkeypatch.setattr(slivers, "MAX_SLIVER_ATTEMPTS", 1)
    W, G, removed, left = remove_near_slivers(V, F)
    # one collapse takes both needles of one split edge; the other splits are left
    assert removed == 2 and left == found - 2 > 0
    assert int((face_quality(W, G) < SLIVER_QUALITY).sum()) == left
