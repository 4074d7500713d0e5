"""Compiled decisions of faces sharing a vertex or an edge against libigl.

``vertex_flags`` (pairs sharing one vertex, or a certified fan), ``edge_flags`` (pairs
sharing an edge) and the slot decoding (``slots_of``, ``decode_slots``) give each pair of
neighbouring faces TRUE, FALSE or UNKNOWN; libigl's ``find_self_intersections`` on the
same coordinates is the reference: every TRUE pair is one libigl reports, every pair it
reports among neighbours is TRUE or UNKNOWN.  Meshes: hand-made folded and pierced
pairs, and grids whose vertices are moved so that faces fold flat onto their neighbours
(exactly, and tilted about the ``pi - 1e-8`` threshold) or pierce them.
"""

import numpy as np
import pytest

from undulate.mesh.intersect import adjacent_nb
from undulate.mesh.intersect.pairs import SelfIntersectionPlan
from undulate.mesh.intersect.predicates_nb import TRUE, UNKNOWN

igl_predicates = pytest.importorskip("igl.predicates")


def grid(n=10):
    """A flat n x n grid of unit squares split in two (z = 0)."""
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.zeros(x.size)], axis=1)
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    a, b, c, d = i, i + n + 1, i + n + 2, i + 1
    return V, np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                              np.stack([a, c, d], -1).reshape(-1, 3)])


def folded(seed, tilt=0.0, lift=0.0):
    """A grid with interior vertices moved across their neighbours, in the plane.

    ``tilt`` lifts the moved vertices by that much (about the angle, in rad, by which
    folded faces miss antiparallel); ``lift`` raises every vertex at random (crumpled).
    """
    rng = np.random.default_rng(seed)
    V, F = grid()
    inner = np.flatnonzero((V[:, :2] > 0).all(axis=1) & (V[:, :2] < 10).all(axis=1))
    moved = rng.choice(inner, 16, replace=False)
    V[moved, :2] += rng.choice([-1.0, 1.0], (16, 2)) * rng.uniform(0.6, 1.4, (16, 2))
    V[moved, 2] += tilt * rng.normal(size=16)
    V[:, 2] += lift * rng.normal(size=len(V))
    return V, F


def hand_made():
    """The folded, unfolded, pierced and coplanar-wedge pairs of ``test_pairs``, side by side."""
    parts = [
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.2, 0]], [[0, 1, 2], [1, 0, 3]]),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, -1, 0]], [[0, 1, 2], [1, 0, 3]]),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0.3, -1], [0.3, 0.3, 1]],
         [[0, 1, 2], [0, 3, 4]]),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.2, 1, 0]], [[0, 1, 2], [0, 3, 4]]),
    ]
    V, F, n = [], [], 0
    for k, (v, f) in enumerate(parts):
        V.append(np.asarray(v, float) + [5.0 * k, 0, 0])
        F.append(np.asarray(f) + n)
        n += len(v)
    return np.vstack(V), np.vstack(F)


def compiled_neighbour_pairs(V, F, certify):
    """``{(f, g): kleene}`` of the TRUE and UNKNOWN neighbour pairs, by the kernels.

    ``certify=False`` withholds every fan certificate, so that each pair sharing one
    vertex gets the full emulation.
    """
    p = SelfIntersectionPlan.build(V, F)
    Vr = p.vertices(V)
    fan_ok = p.fan_ok if certify else np.zeros_like(p.fan_ok)
    flags, edge_done, looked = adjacent_nb.vertex_flags(Vr, p.Fr, p.vf_ptr, p.vf_idx, fan_ok,
                                                        p.fan_ring, p.slot_ptr, p.special)
    ef = adjacent_nb.edge_flags(Vr, p.Fr, p.edge_f, p.edge_g, p.edge_c, p.edge_slot,
                                edge_done, p.special)
    out = {}
    for value in (TRUE, UNKNOWN):
        slots = adjacent_nb.slots_of(flags, looked, p.slot_ptr, value)
        for f, g in adjacent_nb.decode_slots(slots, p.slot_ptr, p.vf_ptr, p.vf_idx):
            out[(int(f), int(g))] = value
        for i in np.flatnonzero(ef == value):
            out[(int(p.edge_f[i]), int(p.edge_g[i]))] = value
    return out


def libigl_neighbour_pairs(V, F):
    """The pairs libigl reports among faces sharing at least one vertex."""
    got = igl_predicates.find_self_intersections(V, F, False)[1]
    pairs = np.sort(np.asarray(got, np.int64).reshape(-1, 2), axis=1)
    near = (F[pairs[:, 0]][:, :, None] == F[pairs[:, 1]][:, None, :]).any(axis=(1, 2))
    return {(int(f), int(g)) for f, g in pairs[near]}


def shared(F, pairs):
    """How many vertices each pair shares."""
    return [len(set(F[f]) & set(F[g])) for f, g in pairs]


#: Mesh, and how many vertices the pairs libigl reports share (1, 2 or both kinds).
CASES = {"hand made": (hand_made, {1, 2}), "folded flat": (lambda: folded(0), {1, 2}),
         "folded, tilted 1e-9": (lambda: folded(1, tilt=1e-9), {1, 2}),
         "folded, tilted 1e-8": (lambda: folded(2, tilt=1e-8), {1, 2}),  # about the threshold
         "folded, tilted 1e-7": (lambda: folded(3, tilt=1e-7), {1}),  # no longer folded flat
         "crumpled": (lambda: folded(4, lift=0.4), {1})}


@pytest.mark.parametrize("name", list(CASES))
def test_compiled_neighbour_decisions_equal_libigl(name):
    mesh, kinds = CASES[name]
    V, F = mesh()
    want = libigl_neighbour_pairs(V, F)
    assert set(shared(F, want)) == kinds, name
    for certify in (True, False):
        got = compiled_neighbour_pairs(V, F, certify)
        sure = {p for p, k in got.items() if k == TRUE}
        assert sure <= want, f"{name}: {sorted(sure - want)[:5]} reported, libigl does not"
        assert want <= set(got), f"{name}: {sorted(want - set(got))[:5]} missed"
        assert len(got) - len(sure) <= 0.25 * len(want) + 2  # few left to libigl
