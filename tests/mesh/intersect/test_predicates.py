"""Filtered predicates and the far-pair decision, compiled, against exact references.

``orient3d_sign`` and ``orient2d_sign`` (called through a small compiled loop, as the
decision tree inlines them) are compared with the sign of the same determinant in exact
rational arithmetic (:class:`fractions.Fraction`): a certain sign must be the exact one,
and only near-degenerate inputs may be left uncertain.  ``far_pair`` (Guigue and
Devillers' test on those signs, rescued by ``separated``) is compared with libigl's
``find_self_intersections`` on triangle pairs that share no vertex; ``separated`` alone
must never separate a pair libigl reports.
"""

from fractions import Fraction

import numba as nb
import numpy as np
import pytest

from undulate.mesh.intersect import broad_nb, predicates_nb
from undulate.mesh.intersect.pairs import SelfIntersectionPlan
from undulate.mesh.intersect.predicates_nb import FALSE, TRUE, UNKNOWN, UNKNOWN_SIGN


@nb.njit
def _orient3d_all(P):
    # P (k, 4, 3): the compiled sign of orient3d(P[i, 0], P[i, 1], P[i, 2], P[i, 3])
    out = np.empty(P.shape[0], np.int64)
    for i in range(P.shape[0]):
        a, b = (P[i, 0, 0], P[i, 0, 1], P[i, 0, 2]), (P[i, 1, 0], P[i, 1, 1], P[i, 1, 2])
        c, d = (P[i, 2, 0], P[i, 2, 1], P[i, 2, 2]), (P[i, 3, 0], P[i, 3, 1], P[i, 3, 2])
        out[i] = predicates_nb.orient3d_sign(a, b, c, d)
    return out


@nb.njit
def _orient2d_all(P):
    # P (k, 3, 2): the compiled sign of orient2d(P[i, 0], P[i, 1], P[i, 2])
    out = np.empty(P.shape[0], np.int64)
    for i in range(P.shape[0]):
        a, b, c = (P[i, 0, 0], P[i, 0, 1]), (P[i, 1, 0], P[i, 1, 1]), (P[i, 2, 0], P[i, 2, 1])
        out[i] = predicates_nb.orient2d_sign(a, b, c)
    return out


def exact_sign3(a, b, c, d):
    """Sign of det[a - d; b - d; c - d] in exact rationals (Shewchuk's orient3d)."""
    (p, q, r), (s, t, u), (v, w, x) = ([Fraction(P[k]) - Fraction(d[k]) for k in range(3)]
                                       for P in (a, b, c))
    det = p * (t * x - u * w) - q * (s * x - u * v) + r * (s * w - t * v)
    return (det > 0) - (det < 0)


def exact_sign2(a, b, c):
    """Sign of (a - c) x (b - c) in exact rationals (Shewchuk's orient2d)."""
    det = ((Fraction(a[0]) - Fraction(c[0])) * (Fraction(b[1]) - Fraction(c[1]))
           - (Fraction(a[1]) - Fraction(c[1])) * (Fraction(b[0]) - Fraction(c[0])))
    return (det > 0) - (det < 0)


def orient3d_cases(rng, k=1500):
    """Point quadruples (k, 4, 3): generic, small integers, and (nearly) coplanar ones."""
    abc = rng.normal(size=(k, 3, 3))
    s, t = rng.random((2, k, 1))
    near = abc[:, 0] + s * (abc[:, 1] - abc[:, 0]) + t * (abc[:, 2] - abc[:, 0])  # rounded
    xy = rng.normal(size=(k, 4, 2))
    al, be, ga = rng.normal(size=(3, k, 1, 1))
    plane = np.concatenate([xy, al * xy[..., :1] + be * xy[..., 1:] + ga], -1)
    ixy = rng.integers(-8, 9, size=(k, 4, 2)).astype(float)
    on_int = np.concatenate([ixy, 2 * ixy[..., :1] - 3 * ixy[..., 1:] + 1], axis=-1)
    return {"generic": rng.normal(size=(k, 4, 3)),
            "integers": rng.integers(-3, 4, size=(k, 4, 3)).astype(float),
            "coplanar integers": on_int, "point on a plane, rounded": plane,
            "affine combination, rounded": np.concatenate([abc, near[:, None]], axis=1)}


def orient2d_cases(rng, k=1500):
    """Point triples (k, 3, 2): generic, small integers, and (nearly) collinear ones."""
    ab = rng.normal(size=(k, 2, 2))
    t = rng.random((k, 1))
    x = rng.normal(size=(k, 3, 1))
    al, be = rng.normal(size=(2, k, 1, 1))
    ix = rng.integers(-8, 9, size=(k, 3, 1)).astype(float)
    return {"generic": rng.normal(size=(k, 3, 2)),
            "integers": rng.integers(-3, 4, size=(k, 3, 2)).astype(float),
            "collinear integers": np.concatenate([ix, 3 * ix - 2], axis=-1),
            "point on a line, rounded": np.concatenate([x, al * x + be], axis=-1),
            "affine combination, rounded": np.concatenate(
                [ab, (ab[:, 0] + t * (ab[:, 1] - ab[:, 0]))[:, None]], axis=1)}


def assert_signs(name, got, want):
    """Certain signs exact; uncertain only where allowed; returns the uncertain count."""
    sure = got != UNKNOWN_SIGN
    bad = np.flatnonzero(sure & (got != want))
    assert len(bad) == 0, f"{name}: wrong certain sign at {bad[:5]}"
    if name == "generic":  # far from degenerate: the filter must decide all
        assert sure.all(), f"{name}: {np.count_nonzero(~sure)} undecided"
    if name.endswith("integers"):  # small integers: the float arithmetic is exact
        assert (sure | (want == 0)).all(), f"{name}: a nonzero exact sign left undecided"
    return int(np.count_nonzero(~sure))


def test_compiled_orient3d_sign_is_the_exact_rational_sign():
    for name, P in orient3d_cases(np.random.default_rng(11)).items():
        want = np.array([exact_sign3(*p) for p in P])
        undecided = assert_signs(name, _orient3d_all(np.ascontiguousarray(P)), want)
        if "rounded" in name:  # near-degenerate: the filter must engage
            assert undecided > 0.5 * len(P) and (want != 0).any(), name


def test_compiled_orient2d_sign_is_the_exact_rational_sign():
    for name, P in orient2d_cases(np.random.default_rng(12)).items():
        want = np.array([exact_sign2(*p) for p in P])
        undecided = assert_signs(name, _orient2d_all(np.ascontiguousarray(P)), want)
        if "rounded" in name:
            assert undecided > 0.5 * len(P) and (want != 0).any(), name


def pair_cases(rng, k=600):
    """Triangle pairs (k, 2, 3, 3) in [0, 3]^3: generic, coplanar, on small integers."""
    T = rng.random((k, 2, 3, 3))
    c = T.mean(axis=2, keepdims=True)
    generic = c + 0.8 * (T - c)
    flat = generic.copy()
    flat[..., 2] = 0.5
    tilted = flat.copy()
    tilted[..., 2] = 0.3 * flat[..., 0] + 0.7 * flat[..., 1]  # one plane, rounded
    grid = rng.integers(0, 3, size=(k, 2, 3, 3)).astype(float)
    return {"generic": generic, "coplanar": flat, "coplanar, rounded": tilted,
            "small integers": grid}


def pair_mesh(pairs):
    """Pair ``i`` as faces ``2 i, 2 i + 1`` of a soup, each pair in its own cell 8 apart."""
    cell = 8.0 * np.stack(np.unravel_index(np.arange(len(pairs)), (16, 16, 16)), axis=1)
    V = (pairs + cell[:, None, None, :]).reshape(-1, 3)
    return V, np.arange(len(V)).reshape(-1, 3)


def compiled_decisions(V, F):
    """Kleene decision per pair by the compiled ``far_pair`` (through the traversal)."""
    plan = SelfIntersectionPlan.build(V, F)
    Vr = plan.vertices(V)
    FB, _, NB, _ = broad_nb.frame_faces(Vr, plan.Fo, plan.patch_ptr, plan.leaves_pow2)
    none = np.zeros(len(plan.patch_ptr) - 1, np.bool_)  # no certificate: every pair decided
    rows = broad_nb.far_pairs(Vr, plan.Fo, FB, NB, plan.patch_ptr, plan.order, plan.special,
                              none, plan.near_ptr, plan.near_patch, plan.near_mask,
                              broad_nb.tasks(NB, 0))
    assert (rows[:, 0] % 2 == 0).all() and (rows[:, 1] == rows[:, 0] + 1).all()
    out = np.full(len(F) // 2, FALSE)
    out[rows[:, 0] // 2] = rows[:, 2]
    return out


def libigl_decisions(V, F):
    """Whether libigl reports each pair (faces ``2 i, 2 i + 1``)."""
    igl_predicates = pytest.importorskip("igl.predicates")
    got = np.asarray(igl_predicates.find_self_intersections(V, F, False)[1]).reshape(-1, 2)
    lo, hi = got.min(axis=1), got.max(axis=1)
    assert ((lo % 2 == 0) & (hi == lo + 1)).all()  # the cells keep pairs apart
    out = np.zeros(len(F) // 2, bool)
    out[lo // 2] = True
    return out


def test_compiled_far_pair_decisions_equal_libigl():
    for name, pairs in pair_cases(np.random.default_rng(13)).items():
        V, F = pair_mesh(pairs)
        got, want = compiled_decisions(V, F), libigl_decisions(V, F)
        sure = got != UNKNOWN
        wrong = np.flatnonzero(sure & ((got == TRUE) != want))
        assert len(wrong) == 0, f"{name}: pairs {wrong[:5]} decided unlike libigl"
        assert want[sure].any() and not want[sure].all(), name  # both outcomes decided
        if name == "generic":
            assert sure.all(), f"{name}: {np.count_nonzero(~sure)} undecided"
        else:  # degenerate: some left to libigl, a good share still decided
            assert sure.mean() > 0.4, f"{name}: {np.count_nonzero(~sure)} undecided"


def test_compiled_separating_axis_never_separates_a_pair_libigl_reports():
    pairs = pair_cases(np.random.default_rng(14), k=400)["generic"]
    V, F = pair_mesh(pairs)
    want = libigl_decisions(V, F)
    T = V[F].reshape(-1, 2, 3, 3)
    sep = np.array([predicates_nb.separated(*(tuple(map(float, p)) for p in t.reshape(6, 3)))
                    for t in T])
    assert not (sep & want).any()
    assert sep[~want].mean() > 0.5  # and it separates most of the disjoint ones
