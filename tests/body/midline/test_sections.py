"""Plane cuts of a closed mesh (:mod:`undulate.body.midline.sections`): exact polygons."""

import numpy as np
import pytest

import undulate
from undulate.body.midline.sections import section_centroids

L = 0.40


@pytest.fixture(scope="module")
def trout():
    body = undulate.trout_body(triangles=5000)
    return body.V, body.F, body


def test_section_at_a_ring_is_the_ring_polygon(trout):
    # Cutting the trout mesh through one of its rings gives exactly that ring's polygon:
    # area by the shoelace formula, centroid at the ring's centre (y = 0).
    V, F, _ = trout
    xs = np.unique(np.round(V[1:-1, 0], 12))
    ring_x = xs[len(xs) // 3]
    ring = V[np.isclose(V[:, 0], ring_x, atol=1e-12)]
    th = np.arctan2(ring[:, 2], ring[:, 1])
    ring = ring[np.argsort(th)]
    y, z = ring[:, 1], ring[:, 2]
    area = 0.5 * abs(np.dot(y, np.roll(z, -1)) - np.dot(np.roll(y, -1), z))
    # cut just behind the ring plane (the plane through it leaves the ring on one side)
    sec = section_centroids(V, F, [[ring_x + 1e-13, 0, 0]], [[1, 0, 0]], [[0, 1, 0]])
    assert sec.area[0] == pytest.approx(area, rel=1e-9)
    assert abs(sec.offset[0]) <= 1e-12 * L
    assert sec.hi[0] == pytest.approx(y.max(), rel=1e-9)


def test_section_centroid_follows_a_translation(trout):
    V, F, _ = trout
    shifted = V + np.array([0.0, 0.0123, 0.0])
    o = np.zeros((5, 3))
    o[:, 0] = np.linspace(0.05, 0.35, 5)
    sec = section_centroids(shifted, F, o, np.tile([1.0, 0, 0], (5, 1)),
                              np.tile([0, 1.0, 0], (5, 1)))
    assert np.allclose(sec.offset, 0.0123, atol=1e-12)
