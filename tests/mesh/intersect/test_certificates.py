"""The certificates' own parts: the polynomial angle of the patch turn, the loop simplicity test."""

import numpy as np

from undulate.mesh.intersect import certificates_nb
from undulate.mesh.intersect.certificates_nb import ATAN_ERROR
from undulate.mesh.intersect.plan_nb import MAX_LOOP


def test_compiled_polynomial_angle_is_within_its_stated_error_of_arctan2():
    # the compiled angle of (x, y), y > 0, against numpy.arctan2 on the same points: the
    # upper half circle, and points of every scale and direction
    theta = np.linspace(1e-6, np.pi - 1e-6, 20001)
    rng = np.random.default_rng(8)
    r = 10.0 ** rng.uniform(-12, 12, 5000)
    x = np.concatenate([np.cos(theta), r * rng.normal(size=5000)])
    y = np.concatenate([np.sin(theta), np.abs(r * rng.normal(size=5000)) + 1e-300])
    got = np.array([certificates_nb._atan2_upper(b, a)
                    for a, b in zip(x.tolist(), y.tolist(), strict=True)])
    assert np.abs(got - np.arctan2(y, x)).max() < ATAN_ERROR
    # the turn of a loop of MAX_LOOP edges stays closer to 2 pi than to 4 pi
    assert MAX_LOOP * ATAN_ERROR < 0.5 * np.pi


def loop(points):
    P = np.array([[x, y, 0.0] for x, y in points])
    return P, np.arange(len(P))


def test_loop_simplicity_certificate():
    # seen along +z: a square (star-shaped), a comb (simple, not star-shaped about any
    # one point of the middle), a figure eight and a square wound twice (not simple)
    square = [(0, 0), (1, 0), (1, 1), (0, 1)]
    comb = [(0, 0), (5, 0), (5, 3), (4, 3), (4, 1), (3, 1), (3, 3), (2, 3), (2, 1), (1, 1),
            (1, 3), (0, 3)]
    eight = [(0, 0), (1, 1), (1, 0), (0, 1)]
    twice = square + [(0.1, 0.1), (0.9, 0.1), (0.9, 0.9), (0.1, 0.9)]
    collinear = [(0, 0), (0.5, 0), (1, 0), (1, 1), (0, 1)]  # a straight run: still simple
    back = [(0, 0), (1, 0), (0.5, 0), (0.5, 1)]  # folds back onto itself
    for pts, simple in ((square, True), (comb, True), (eight, False), (twice, False),
                        (collinear, True), (back, False)):
        P, idx = loop(pts)
        X, Y = np.empty(2 * len(idx)), np.empty(2 * len(idx))
        assert certificates_nb._loop_simple(P, 0.0, 0.0, 1.0, idx, 0, len(idx), X, Y) == simple, pts
