"""Self-intersecting pairs: the compiled path, the numpy reference and libigl agree exactly.

Every test compares three pair sets on the same coordinates: libigl's
``igl.predicates.find_self_intersections(V, F, False)`` (the definition),
:func:`self_intersections` (hierarchy, certificates, compiled Kleene emulation) and
:func:`self_intersections_reference` (sweep, no certificates, vectorised emulation).
"""

import numpy as np
import pytest

igl_predicates = pytest.importorskip("igl.predicates")

from undulate.body.swimmer import swimmer_body  # noqa: E402
from undulate.body.trout import trout_body  # noqa: E402
from undulate.deform.fish.fish import fish_deformation  # noqa: E402
from undulate.deform.human.chain import rigid_deformation  # noqa: E402
from undulate.errors import MeshDefectError  # noqa: E402
from undulate.mesh.intersect import adjacent_nb, broad_nb, certificates_nb  # noqa: E402
from undulate.mesh.intersect import pairs as pairs_module  # noqa: E402
from undulate.mesh.intersect.pairs import (  # noqa: E402
    LibiglPlan,
    SelfIntersectionPlan,
    as_written,
    run_plan,
    self_intersections,
    self_intersections_reference,
)
from undulate.mesh.intersect.predicates_nb import FALSE  # noqa: E402


def libigl(V, F):
    got = igl_predicates.find_self_intersections(
        np.ascontiguousarray(V, np.float64), np.ascontiguousarray(F, np.int64), False)[1]
    pairs = np.sort(np.asarray(got, np.int64).reshape(-1, 2), axis=1)
    return pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))] if len(pairs) else pairs


def assert_three_agree(V, F, plan=None):
    """Return libigl's pairs after checking both of ours against them."""
    want = libigl(V, F)
    got = self_intersections(V, F, plan=plan)
    ref = self_intersections_reference(V, F)
    np.testing.assert_array_equal(got, want)
    np.testing.assert_array_equal(ref, want)
    return want


def soup(rng, n, scale):
    """``n`` random triangles in the unit cube, each shrunk to ``scale`` about its centroid."""
    T = rng.random((n, 3, 3))
    c = T.mean(axis=1, keepdims=True)
    T = c + scale * (T - c)
    return T.reshape(-1, 3), np.arange(3 * n).reshape(-1, 3)


@pytest.mark.parametrize("seed", range(4))
def test_random_soups(seed):
    rng = np.random.default_rng(seed)
    V, F = soup(rng, 250, 0.25)
    assert len(assert_three_agree(V, F)) > 50  # crossings of every kind are present


def grid(n, z=0.0):
    """A flat n x n grid of squares split in two: exactly coplanar neighbours."""
    x, y = np.meshgrid(np.arange(n + 1.0), np.arange(n + 1.0), indexing="ij")
    V = np.stack([x.ravel(), y.ravel(), np.full(x.size, z)], axis=1)
    i = np.arange(n)[:, None] * (n + 1) + np.arange(n)[None, :]
    a, b, c, d = i, i + n + 1, i + n + 2, i + 1
    F = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                        np.stack([a, c, d], -1).reshape(-1, 3)])
    return V, F


def test_flat_grid_has_no_pairs_and_a_shifted_copy_touches():
    V, F = grid(6)
    assert len(assert_three_agree(V, F)) == 0
    # a second grid in the same plane, shifted by half a cell: coplanar overlaps
    V2, F2 = grid(6)
    V2 = V2 + [0.5, 0.25, 0.0]
    V3, F3 = np.vstack([V, V2]), np.vstack([F, F2 + len(V)])
    assert len(assert_three_agree(V3, F3)) > 0
    # the copy lifted to touch at z = 0 only along edges of a tilted grid
    V4 = V2.copy()
    V4[:, 2] = V4[:, 0] - 0.5
    assert len(assert_three_agree(np.vstack([V, V4]), F3)) > 0


def test_neighbours_folded_and_pierced():
    # shared edge: the second face folded flat onto the first (libigl reports it)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.5, 0.2, 0.0]], float)
    F = np.array([[0, 1, 2], [1, 0, 3]])
    np.testing.assert_array_equal(assert_three_agree(V, F), [[0, 1]])
    # the same pair unfolded: not reported
    V[3] = [0.5, -1.0, 0.0]
    assert len(assert_three_agree(V, F)) == 0
    # shared vertex only: the opposite edge of one pierces the other
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0.3, -1], [0.3, 0.3, 1]], float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    np.testing.assert_array_equal(assert_three_agree(V, F), [[0, 1]])
    # shared vertex, coplanar overlapping wedges (the parallel branch)
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.2, 1, 0]], float)
    F = np.array([[0, 1, 2], [0, 3, 4]])
    np.testing.assert_array_equal(assert_three_agree(V, F), [[0, 1]])


def test_degenerate_faces_go_to_libigl():
    V = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0.5, -1, 0], [0.5, 1, 0], [0, 0, 1]],
                 float)
    F = np.array([[0, 1, 2],   # collinear, zero area
                  [3, 4, 5],   # crosses it
                  [1, 1, 5],   # repeated index
                  [0, 3, 5]])
    assert_three_agree(V, F)


def tube(n_around=16, n_along=120, turns=1.15, R=1.0, r=0.2):
    """An open tube along a circle of radius ``R`` through ``turns`` turns."""
    u = np.linspace(0.0, 2 * np.pi * turns, n_along)
    v = np.linspace(0.0, 2 * np.pi, n_around, endpoint=False)
    U, W = np.meshgrid(u, v, indexing="ij")
    rho = R + r * np.cos(W)
    V = np.stack([rho * np.cos(U), rho * np.sin(U), r * np.sin(W)], -1).reshape(-1, 3)
    i = np.arange(n_along - 1)[:, None] * n_around + np.arange(n_around)[None, :]
    j = np.arange(n_along - 1)[:, None] * n_around + (np.arange(n_around)[None, :] + 1) % n_around
    F = np.concatenate([np.stack([i, i + n_around, j], -1).reshape(-1, 3),
                        np.stack([j, i + n_around, j + n_around], -1).reshape(-1, 3)])
    return V, F, u


def test_bent_tube_overlaps_only_where_it_comes_round_again():
    V, F, u = tube()
    pairs = assert_three_agree(V, F)
    assert len(pairs) > 0
    # the tube passes angle 2 pi again after 2 pi: every pair joins a face of the first
    # 0.15 turn to a face of the last 0.15 turn (the same circle, the same radius)
    step = u[1] - u[0]
    ring = np.concatenate([np.arange(len(u) - 1).repeat(16)] * 2)  # ring of each face
    first, last = u[ring[pairs[:, 0]]], u[ring[pairs[:, 1]]]
    lo, hi = np.minimum(first, last), np.maximum(first, last)
    assert (lo <= 2 * np.pi * 0.15 + step).all() and (hi >= 2 * np.pi - 2 * step).all()
    # one turn exactly: the ends meet without overlap, nothing beyond them
    V1, F1, _ = tube(turns=0.9)
    assert len(assert_three_agree(V1, F1)) == 0


def test_trout_frames_float64_and_float32():
    body = trout_body(triangles=4000)
    d = fish_deformation(body)
    plan = SelfIntersectionPlan.build(body.V, body.F)
    for t in (0.0, 0.3, 0.7):
        V = d.pose(t).V
        assert_three_agree(V, body.F, plan=plan)
        assert_three_agree(as_written(V, "float32"), body.F, plan=plan)


def test_rigid_swimmer_frames_have_pairs_at_the_joints():
    # frames 0, 3 and 6 of 8 (pairs at the joints in both precisions); libigl only, the
    # numpy reference is checked on the other bodies
    body = swimmer_body()
    d = rigid_deformation(body)
    plan = SelfIntersectionPlan.build(body.V, body.F)
    counts = []
    for t in (0.0, 3 / 8, 6 / 8):
        V = d.pose(float(t)).V
        want = libigl(V, body.F)
        np.testing.assert_array_equal(self_intersections(V, body.F, plan=plan), want)
        counts.append(len(want))
        w = as_written(V, "float32")
        np.testing.assert_array_equal(self_intersections(V, body.F, plan=plan,
                                                         precision="float32"), libigl(w, body.F))
    assert min(counts) > 0


def test_libigl_plan_while_cold_finds_the_compiled_plans_pairs():
    # a frame with pairs at the joints: the plan a cold run takes gives the same set
    body = swimmer_body()
    V = rigid_deformation(body).pose(3 / 8).V
    cold, warm = (run_plan(body.V, body.F, compiled=c) for c in (False, True))
    assert isinstance(cold, LibiglPlan) and isinstance(warm, SelfIntersectionPlan)
    for precision in ("float64", "float32"):
        got = self_intersections(V, body.F, plan=cold, precision=precision)
        np.testing.assert_array_equal(got, self_intersections(V, body.F, plan=warm,
                                                              precision=precision))
    assert len(got) > 0
    with pytest.raises(MeshDefectError):
        cold.pairs(np.full_like(V, np.nan))


def test_a_large_mesh_is_compiled_even_while_cold(monkeypatch):
    V, F = soup(np.random.default_rng(0), 11, 0.1)
    monkeypatch.setattr(pairs_module, "LIBIGL_COLD_FACES", 10)
    assert isinstance(run_plan(V, F, compiled=False), SelfIntersectionPlan)
    assert isinstance(run_plan(V, F[:10], compiled=False), LibiglPlan)


def test_certificates_settle_most_of_a_smooth_body():
    body = trout_body(triangles=4000)
    V, F = np.ascontiguousarray(body.V), np.ascontiguousarray(body.F, np.int64)
    plan = SelfIntersectionPlan.build(V, F)
    Vr = plan.vertices(V)
    found, undecided = plan.decisions(Vr)
    assert len(undecided) < 0.01 * len(F)
    flags, edge_done, looked = adjacent_nb.vertex_flags(Vr, plan.Fr, plan.vf_ptr, plan.vf_idx,
                                                        plan.fan_ok, plan.fan_ring, plan.slot_ptr,
                                                        plan.special)
    assert plan.fan_ok.mean() > 0.99 and edge_done.mean() > 0.99
    # a vertex not looked at has every slot FALSE (decisions reads only the looked ones)
    per_vertex = np.add.reduceat(flags != FALSE, plan.slot_ptr[:-1])
    has_slots = np.diff(plan.slot_ptr) > 0
    assert not (per_vertex[has_slots] & ~looked[has_slots]).any()
    assert looked.mean() < 0.05


def _cone(apex_height, ring_angles, radius=5e-4, depth=4e-4):
    """A closed cone: apex 0 over a ring in z = 0, closed by a second apex below."""
    a = np.asarray(ring_angles)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a), np.zeros_like(a)], axis=1)
    V = np.vstack([[0.0, 0.0, apex_height], ring, [0.0, 0.0, -depth]])
    k = len(a)
    top = [(0, 1 + j, 1 + (j + 1) % k) for j in range(k)]
    bottom = [(k + 1, 1 + (j + 1) % k, 1 + j) for j in range(k)]
    return V, np.array(top + bottom, np.int64)


def _fan_certified(V, k):
    ring = np.arange(1, k + 1, dtype=np.int64)
    W, Nf = np.empty((k, 3)), np.empty((k, 3))
    return certificates_nb.fan_certificate(V, 0, ring, np.zeros(k, np.bool_), W, Nf,
                                           np.empty(k), np.empty(k))


def test_fan_with_a_sliver_is_certified_by_the_parallel_branch_condition():
    """The fan certificate's last resort: libigl's parallel branch cannot report a pair.

    A wedge whose outer edge is 1 micrometre long (ring angles 300 degrees and 0.002 rad
    more, radius 0.5 mm) has so small an area that the distance libigl's parallel
    branch may be off by (``rho_flat``, docs/self_intersections.md) exceeds the room
    between the fan's faces: the certificate then holds only if every ring vertex is
    off the plane of every face not next to it.  On a cone it is; on the same fan laid
    flat it is not, and the fan is handed to the full test, while the flat fan without
    the sliver is certified by the room alone.  libigl, the detector and the reference
    agree on all four closed meshes.
    """
    regular = np.radians(np.arange(0, 360, 60))
    sliver = np.append(regular, regular[-1] + 2e-3)
    cases = {("cone", "regular"): (3e-4, regular, True), ("cone", "sliver"): (3e-4, sliver, True),
             ("flat", "regular"): (0.0, regular, True), ("flat", "sliver"): (0.0, sliver, False)}
    for name, (height, angles, certified) in cases.items():
        V, F = _cone(height, angles)
        assert _fan_certified(V, len(angles)) is certified, name
        assert_three_agree(V, F)


def test_bad_input():
    V, F = grid(2)
    V[0, 0] = np.nan
    with pytest.raises(MeshDefectError, match="non-finite"):
        self_intersections(V, F)
    V, F = grid(2)
    with pytest.raises(ValueError, match="other faces"):
        self_intersections(V, F, plan=SelfIntersectionPlan.build(V, F[:-1]))
    with pytest.raises(ValueError, match="precision"):
        as_written(V, "float16")
    with pytest.raises(ValueError, match="shape"):
        self_intersections(V[:, :2], F)


def ribbon(n_theta=14, turns=1.5, cut=0.1):
    """A strip winding ``turns`` times about z, rising, then falling through its first turn.

    Every face faces +z, so only the boundary tells that its projection along z is
    not one to one: the certificate must refuse it (one patch, the halo the whole strip).
    """
    th = np.linspace(0.0, 2 * np.pi * turns, n_theta + 1)
    z = 0.02 * th - cut * np.maximum(0.0, th - 2 * np.pi)
    r0 = 1.0 + 0.02 * th
    V = np.concatenate([np.stack([r0 * np.cos(th), r0 * np.sin(th), z], -1),
                        np.stack([(r0 + 0.3) * np.cos(th), (r0 + 0.3) * np.sin(th), z], -1)])
    i = np.arange(n_theta)
    o = i + n_theta + 1
    F = np.concatenate([np.stack([i, o, o + 1], -1), np.stack([i, o + 1, i + 1], -1)])
    return V, F


def test_self_overlapping_strip_is_not_certified():
    V, F = ribbon()
    pairs = assert_three_agree(V, F)
    assert len(pairs) > 0  # the falling turn cuts through the first one
    plan = SelfIntersectionPlan.build(V, F)
    assert len(plan.patch_ptr) == 2 and plan.halo_ok[0]
    Vr = plan.vertices(V)
    FB, FN, NB, PD = broad_nb.frame_faces(Vr, plan.Fo, plan.patch_ptr, plan.leaves_pow2)
    assert (FN[:, :3] @ [0.0, 0.0, 1.0] > 0).all()
    cert = certificates_nb.patch_certificates(Vr, FN, PD, plan.halo_ok, plan.halo_ptr,
                                              plan.halo_idx, plan.loop_ptr, plan.loop_idx)
    assert not cert[0]
    # less than one turn: nothing meets, and the one patch is certified
    V1, F1 = ribbon(n_theta=8, turns=0.8)
    assert len(assert_three_agree(V1, F1)) == 0
    plan1 = SelfIntersectionPlan.build(V1, F1)
    Vr1 = plan1.vertices(V1)
    FB, FN, NB, PD = broad_nb.frame_faces(Vr1, plan1.Fo, plan1.patch_ptr, plan1.leaves_pow2)
    assert certificates_nb.patch_certificates(Vr1, FN, PD, plan1.halo_ok, plan1.halo_ptr,
                                              plan1.halo_idx, plan1.loop_ptr,
                                              plan1.loop_idx).all()
