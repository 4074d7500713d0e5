"""The compiled broad phase of each frame against numpy and brute-force references.

``gather_vertices`` against numpy fancy indexing and float32 rounding; ``frame_faces``
against numpy face boxes (the float32 boxes must hold the float64 ones and be at most a
few float32 steps wider), normals and the node boxes merged up the heap; ``far_pairs``
against every pair of faces, found by a brute-force all-pairs box test in numpy, sharing
no vertex, decided by libigl's ``find_self_intersections``, with and without the patch
certificates, in one traversal task or many.  Meshes: two overlapping spheres (pairs
across patches), a soup of loose triangles and a crumpled grid (pairs within a patch).
"""

import numpy as np
import pytest
import trimesh

from undulate.mesh.intersect import broad_nb, certificates_nb
from undulate.mesh.intersect.pairs import TASK_DEPTH, SelfIntersectionPlan
from undulate.mesh.intersect.predicates_nb import TRUE, UNKNOWN


def two_spheres():
    """Two icospheres (320 faces each) overlapping: pairs across them meet on a circle."""
    s = trimesh.creation.icosphere(subdivisions=2)
    V, F = np.asarray(s.vertices), np.asarray(s.faces, np.int64)
    return np.vstack([V, V + [0.6, 0.1, 0.05]]), np.vstack([F, F + len(V)])


def soup(seed=0, n=400, scale=0.25):
    """``n`` random triangles, shrunk about their centroids, sharing no vertex."""
    T = np.random.default_rng(seed).random((n, 3, 3))
    c = T.mean(axis=1, keepdims=True)
    return (c + scale * (T - c)).reshape(-1, 3), np.arange(3 * n).reshape(-1, 3)


def crumpled(seed=5, n=16):
    """A grid of n x n squares jittered until faces of one patch pass through each other."""
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    a, b, c, d = i, i + n + 1, i + n + 2, i + 1
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                        np.stack([a, c, d], -1).reshape(-1, 3)])
    return V + np.random.default_rng(seed).normal(size=V.shape) * [0.9, 0.9, 0.3], F


MESHES = [two_spheres, soup, crumpled]


def test_compiled_gather_vertices_equals_numpy_indexing_and_float32_rounding():
    rng = np.random.default_rng(1)
    V = rng.normal(size=(500, 3)) * 10.0 ** rng.integers(-30, 30, size=(500, 3))
    V[7, 1], V[9, 2], V[11, 0] = np.nan, np.inf, 1e300  # 1e300: infinite as float32
    perm = rng.permutation(500)
    with np.errstate(over="ignore"):
        V32 = V.astype(np.float32)
    for X in (V, V32):
        for to32 in (False, True):
            with np.errstate(over="ignore"):
                want = (X[perm].astype(np.float32) if to32 else X[perm]).astype(np.float64)
            got, bad = broad_nb.gather_vertices(X, perm, to32)
            np.testing.assert_array_equal(got, want)  # bit for bit, NaN where NaN
            assert bad == np.count_nonzero(~np.isfinite(want))


def plan_frame(V, F):
    plan = SelfIntersectionPlan.build(V, F)
    Vr = plan.vertices(V)
    return plan, Vr, broad_nb.frame_faces(Vr, plan.Fo, plan.patch_ptr, plan.leaves_pow2)


@pytest.mark.parametrize("mesh", MESHES)
def test_compiled_frame_faces_equal_numpy_boxes_normals_and_heap(mesh):
    plan, Vr, (FB, FN, NB, PD) = plan_frame(*mesh())
    T = Vr[plan.Fo]  # (m, 3 corners, 3) in hierarchy order
    lo, hi = T.min(axis=1), T.max(axis=1)
    box = FB.astype(np.float64)
    step = 2.0**-21 * np.abs(np.hstack([lo, hi])) + 1e-43  # two float32 steps and a bit
    assert (box[:, :3] <= lo).all() and (box[:, 3:] >= hi).all()  # outward, holds the face
    assert (np.hstack([lo - box[:, :3], box[:, 3:] - hi]) <= step).all()  # and tight
    u, v = T[:, 1] - T[:, 0], T[:, 2] - T[:, 0]
    n = np.cross(u, v)
    perm = np.abs(u[:, [1, 2, 0]] * v[:, [2, 0, 1]]) + np.abs(u[:, [2, 0, 1]] * v[:, [1, 2, 0]])
    np.testing.assert_allclose(FN[:, 3], perm.max(axis=1), rtol=0, atol=1e-15 * perm.max())
    assert (np.abs(FN[:, :3] - n) <= 4 * 2.0**-53 * perm).all()
    # heap: leaf P + i the box of patch i, each node the union of its two children
    ptr, P = plan.patch_ptr, plan.leaves_pow2
    k = len(ptr) - 1
    leaf = np.hstack([np.minimum.reduceat(lo, ptr[:-1]), np.maximum.reduceat(hi, ptr[:-1])])
    np.testing.assert_array_equal(NB[P:P + k], leaf)
    assert np.isinf(NB[P + k:]).all()
    kids = NB[2:2 * P].reshape(P - 1, 2, 6)
    np.testing.assert_array_equal(NB[1:P], np.hstack([kids[:, :, :3].min(axis=1),
                                                      kids[:, :, 3:].max(axis=1)]))
    np.testing.assert_array_equal(NB[0], NB[1])
    # per patch: the sum of the normals and the mean centroid
    size = np.diff(ptr)[:, None]
    scale = np.add.reduceat(np.abs(n), ptr[:-1]).max() + 1.0
    np.testing.assert_allclose(PD[:k, :3], np.add.reduceat(n, ptr[:-1]), rtol=0,
                               atol=1e-13 * scale)
    np.testing.assert_allclose(PD[:k, 3:], np.add.reduceat(T.mean(axis=1), ptr[:-1]) / size,
                               rtol=0, atol=1e-13 * (np.abs(Vr).max() + 1.0))


def brute_force_candidates(V, F):
    """All pairs ``f < g`` sharing no vertex whose closed float64 boxes meet (numpy)."""
    T = V[F]
    lo, hi = T.min(axis=1), T.max(axis=1)
    f, g = np.triu_indices(len(F), k=1)
    meet = ((lo[f] <= hi[g]) & (lo[g] <= hi[f])).all(axis=1)
    f, g = f[meet], g[meet]
    apart = ~(F[f][:, :, None] == F[g][:, None, :]).any(axis=(1, 2))
    return {(int(a), int(b)) for a, b in zip(f[apart], g[apart], strict=True)}


def far_rows(plan, Vr, FB, NB, cert, depth):
    rows = broad_nb.far_pairs(Vr, plan.Fo, FB, NB, plan.patch_ptr, plan.order, plan.special,
                              cert, plan.near_ptr, plan.near_patch, plan.near_mask,
                              broad_nb.tasks(NB, depth))
    found = {(int(a), int(b)): int(k) for a, b, k in rows}
    assert len(found) == len(rows) and (rows[:, 0] < rows[:, 1]).all()  # each pair once
    return found


@pytest.mark.parametrize("mesh", MESHES)
def test_compiled_far_pairs_equal_brute_force_pairs_decided_by_libigl(mesh):
    igl_predicates = pytest.importorskip("igl.predicates")
    V, F = mesh()
    plan, Vr, (FB, FN, NB, PD) = plan_frame(V, F)
    cand = brute_force_candidates(V, F)
    got = np.asarray(igl_predicates.find_self_intersections(V, F, False)[1], np.int64)
    want = {p for p in map(tuple, np.sort(got.reshape(-1, 2), axis=1).tolist()) if p in cand}
    assert len(want) > 50  # pairs of faces sharing no vertex cross
    none = np.zeros(len(plan.patch_ptr) - 1, np.bool_)
    cert = certificates_nb.patch_certificates(Vr, FN, PD, plan.halo_ok, plan.halo_ptr,
                                              plan.halo_idx, plan.loop_ptr, plan.loop_idx)
    depths = {0, min(TASK_DEPTH, int(np.log2(plan.leaves_pow2)))}  # one task, or many
    for c in (none, cert):
        for depth in depths:
            rows = far_rows(plan, Vr, FB, NB, c, depth)
            assert set(rows) <= cand  # only pairs whose boxes meet and share no vertex
            assert {p for p, k in rows.items() if k == TRUE} == want  # decided as libigl
            assert all(k in (TRUE, UNKNOWN) for k in rows.values())
            assert sum(k == UNKNOWN for k in rows.values()) == 0  # none left on these
