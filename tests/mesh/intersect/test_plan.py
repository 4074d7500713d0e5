"""The compiled plan of the faces against numpy references built another way.

The face across each edge (``plan_twins``) against sorted directed-edge keys; the faces
around each vertex against a stable argsort; the patches against a plain-Python breadth
first search of the same rule; the vertex order against first appearances found by
``numpy.unique``; the edge pairs against faces grouped by undirected edge; the fans
against the faces themselves; the Morton codes against bits interleaved in numpy.  On
closed meshes (an icosphere, the built-in trout), an open one (a cap cut off) and one
with a flipped face, a fin on an edge and a duplicated face.
"""

import numpy as np
import pytest
import trimesh

from undulate.body.trout import trout_body
from undulate.mesh.intersect import plan_nb
from undulate.mesh.intersect.plan_nb import PATCH


def icosphere():
    s = trimesh.creation.icosphere(subdivisions=3)
    return np.asarray(s.vertices), np.asarray(s.faces, np.int64)


def trout():
    body = trout_body(triangles=3000)
    return np.asarray(body.V, np.float64), np.asarray(body.F, np.int64)


def open_cap():
    V, F = icosphere()
    return V, F[V[F].mean(axis=1)[:, 2] < 0.6]  # a boundary loop; top vertices unused


def odd():
    V, F = icosphere()
    F = F.copy()
    F[3] = F[3, ::-1]  # one face flipped: its edges run like its neighbours'
    V = np.vstack([V, [2.0, 0.0, 0.0]])
    fin = [F[10, 0], F[10, 1], len(V) - 1]  # a third face on an edge, in F[10]'s direction
    return V, np.vstack([F, [fin], F[20:21]])  # and a duplicate of face 20


MESHES = [icosphere, trout, open_cap, odd]


def twins_reference(F, n):
    """The face holding ``F[f, e + 1] -> F[f, e]`` when each direction is held once, else -1."""
    a, b = F.ravel(), np.roll(F, -1, axis=1).ravel()
    keys, inv, count = np.unique(a * n + b, return_inverse=True, return_counts=True)
    holder = np.empty(len(keys), np.int64)
    holder[inv] = np.arange(len(a)) // 3
    pos = np.minimum(np.searchsorted(keys, b * n + a), len(keys) - 1)
    ok = (keys[pos] == b * n + a) & (count[pos] == 1) & (count[inv] == 1)
    tw = np.where(ok, holder[pos], -1).reshape(-1, 3)
    tw[tw == np.arange(len(F))[:, None]] = -1
    return tw


@pytest.mark.parametrize("mesh", MESHES)
def test_compiled_vertex_faces_and_twins_equal_sorted_keys(mesh):
    V, F = mesh()
    n = len(V)
    ptr, idx, slot = plan_nb.plan_vertex_faces(F, n)
    deg = np.bincount(F.ravel(), minlength=n)
    np.testing.assert_array_equal(ptr, np.concatenate([[0], np.cumsum(deg)]))
    np.testing.assert_array_equal(idx, np.argsort(F.ravel(), kind="stable") // 3)
    np.testing.assert_array_equal(slot, np.concatenate([[0], np.cumsum(deg * (deg - 1) // 2)]))
    twin = plan_nb.plan_twins(F, ptr, idx)
    want = twins_reference(F, n)
    np.testing.assert_array_equal(twin, want)
    closed = mesh in (icosphere, trout)
    assert (want >= 0).all() == closed and (want >= 0).mean() > 0.9


def patches_reference(seeds, twin, size):
    """Breadth first over the twins from each unassigned seed, at most ``size`` faces."""
    patch = np.full(len(twin), -1)
    order, ptr = [], [0]
    for s in seeds:
        if patch[s] >= 0:
            continue
        members, head = [s], 0
        patch[s] = len(ptr) - 1
        while head < len(members) and len(members) < size:
            for g in twin[members[head]]:
                if g >= 0 and patch[g] < 0 and len(members) < size:
                    patch[g] = len(ptr) - 1
                    members.append(g)
            head += 1
        order += members
        ptr.append(len(order))
    return np.array(order), np.array(ptr), patch


@pytest.mark.parametrize("mesh", MESHES)
def test_compiled_patches_and_vertex_order_equal_plain_references(mesh):
    V, F = mesh()
    n = len(V)
    twin = plan_nb.plan_twins(F, *plan_nb.plan_vertex_faces(F, n)[:2])
    morton = np.argsort(plan_nb.morton_codes(V[F].mean(axis=1)), kind="stable")
    for seeds in (morton, np.random.default_rng(2).permutation(len(F))):
        got = plan_nb.plan_patches(seeds.astype(np.int64), twin, PATCH)
        for g, w in zip(got, patches_reference(seeds, twin, PATCH), strict=True):
            np.testing.assert_array_equal(g, w)
        order, ptr, patch = got
        np.testing.assert_array_equal(np.sort(order), np.arange(len(F)))  # each face once
        assert np.diff(ptr).max() <= PATCH
        perm = plan_nb.plan_vertex_order(F, order, n)
        used, first = np.unique(F[order].ravel(), return_index=True)
        want = np.concatenate([used[np.argsort(first)], np.setdiff1d(np.arange(n), used)])
        np.testing.assert_array_equal(perm, want)


@pytest.mark.parametrize("mesh", MESHES)
def test_compiled_edge_pairs_equal_faces_grouped_by_edge(mesh):
    V, F = mesh()
    ptr, idx, _ = plan_nb.plan_vertex_faces(F, len(V))
    pf, pg, pc = plan_nb.plan_edge_pairs(F, ptr, idx)
    got = {(int(f), int(g)): int(c) for f, g, c in zip(pf, pg, pc, strict=True)}
    assert len(got) == len(pf)  # each pair once
    E = np.sort(np.stack([F, np.roll(F, -1, axis=1)], axis=-1), axis=-1).reshape(-1, 2)
    key = E[:, 0] * len(V) + E[:, 1]
    face = np.arange(len(key)) // 3
    order = np.argsort(key, kind="stable")
    want = {}
    for group in np.split(face[order], np.flatnonzero(np.diff(key[order])) + 1):
        for i, f in enumerate(group):
            for g in group[i + 1:]:
                f1, g1 = int(min(f, g)), int(max(f, g))
                want[(f1, g1)] = next(c for c in range(3) if {F[f1, (c + 1) % 3],
                                                               F[f1, (c + 2) % 3]} <= set(F[g1]))
    assert got == want and len(want) > len(F)


@pytest.mark.parametrize("mesh", [icosphere, trout, open_cap])
def test_compiled_fans_follow_the_faces(mesh):
    V, F = mesh()
    ptr, idx, _ = plan_nb.plan_vertex_faces(F, len(V))
    ok, ring, faces = plan_nb.plan_fans(F, ptr, idx)
    on_boundary = np.zeros(len(V), bool)
    on_boundary[F[twins_reference(F, len(V)) < 0]] = True
    np.testing.assert_array_equal(ok, (np.diff(ptr) >= 3) & ~on_boundary)
    for v in np.flatnonzero(ok):
        r, f = ring[ptr[v]:ptr[v + 1]], faces[ptr[v]:ptr[v + 1]]
        assert len(set(r)) == len(r) and sorted(f) == sorted(idx[ptr[v]:ptr[v + 1]])
        # fan position q: face f[q] is (v, r[q], r[q + 1]) in its own orientation
        turned = [np.roll(F[g], -int(np.flatnonzero(F[g] == v)[0])).tolist() for g in f]
        assert turned == [[v, r[q], r[(q + 1) % len(r)]] for q in range(len(r))]


def test_compiled_morton_codes_equal_interleaved_bits():
    C = np.random.default_rng(4).normal(size=(2000, 3)) * [1.0, 3.0, 0.1]
    lo = C.min(axis=0)
    q = ((C - lo) * ((2**21 - 1) / (C.max(axis=0) - lo).max())).astype(np.int64)
    want = np.zeros(len(C), np.int64)
    for bit in range(21):
        for axis in range(3):  # x the highest of each triple of bits
            want |= ((q[:, axis] >> bit) & 1) << (3 * bit + 2 - axis)
    np.testing.assert_array_equal(plan_nb.morton_codes(C), want)
