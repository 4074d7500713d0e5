"""A frame's measures (:mod:`undulate.measure.metrics`): the compiled kernel and the reference."""

import numpy as np
import pytest

from undulate.body.refine import refined_body
from undulate.body.swimmer import swimmer_body
from undulate.deform.fish.fish import fish_deformation
from undulate.measure.metrics import measure_pose, measure_pose_reference
from undulate.measure.prone import ProneReference, prone_skeleton
from undulate.mesh.integrity import face_normals


@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


@pytest.mark.parametrize("case", ["fish", "human"])
def test_measure_kernel_equals_measure_pose(shuffled_trout, swimmer, case):
    from undulate.deform.human.chain import rigid_deformation
    from undulate.measure.metrics import MeasureKernel

    body = shuffled_trout if case == "fish" else swimmer
    d = fish_deformation(shuffled_trout) if case == "fish" else rigid_deformation(swimmer)
    ref = ProneReference.of(body, prone_skeleton(d, body))
    k = MeasureKernel.build(ref, body)
    for t in (0.1, 0.6):
        pose = d.pose(t)
        a = measure_pose_reference(ref, body, pose, intersections=False)
        b = k.measure(pose)
        for name in ("length", "volume", "area", "stretch_min", "stretch_max"):
            assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-12, abs=0)
        assert b.folds == a.folds
        assert np.array_equal(np.sort(b.fold_faces), np.sort(a.fold_faces))
        # the two parts of the count: faces turned over, and the face pairs of new creases
        assert np.array_equal(b.flipped_faces, a.flipped_faces)
        assert np.array_equal(b.crease_face_pairs, a.crease_face_pairs)
        assert len(b.flipped_faces) + len(b.crease_face_pairs) == b.folds
        c = measure_pose(ref, body, pose, intersections=True)  # the shipped path
        a = measure_pose_reference(ref, body, pose, intersections=True)
        for name in ("length", "volume", "area", "stretch_min", "stretch_max"):
            assert getattr(c, name) == pytest.approx(getattr(a, name), rel=1e-12, abs=0)
        # errors in percent of quantities equal to 1e-12 relative: equal to 1e-10 percent
        for name in ("length_error_pct", "volume_error_pct", "area_deviation_pct"):
            assert getattr(c, name) == pytest.approx(getattr(a, name), rel=0, abs=1e-10)
        assert (c.folds, c.self_intersections, c.frame, c.t) == (
            a.folds, a.self_intersections, a.frame, a.t)
        assert np.array_equal(c.fold_faces, a.fold_faces)
        assert np.array_equal(c.intersecting_faces, a.intersecting_faces)
    if case == "human":  # the rigid kick folds at the joints: counts must be non-trivial
        kicked = [k.measure(d.pose(t)) for t in np.arange(8) / 8]
        assert max(len(m.flipped_faces) for m in kicked) > 0
        j = int(np.argmax([len(m.crease_face_pairs) for m in kicked]))
        assert len(kicked[j].crease_face_pairs) > 0
        a = measure_pose_reference(ref, body, d.pose(j / 8), intersections=False)
        assert np.array_equal(kicked[j].crease_face_pairs, a.crease_face_pairs)


def test_measure_kernel_shares_the_reference_arrays(swimmer):
    from undulate.deform.human.chain import rigid_deformation
    from undulate.measure.metrics import MeasureKernel, measure_kernel
    from undulate.mesh.topology import edge_face_table

    body = refined_body(swimmer, 2 * swimmer.n_faces, seed=5)  # shuffled vertices
    d = rigid_deformation(body)
    ref = ProneReference.of(body, prone_skeleton(d, body))
    k = measure_kernel(ref, body)
    for name in ("normals", "edge_faces", "edges", "creased", "edge_length0"):
        assert getattr(k, name) is getattr(ref, name), name  # one copy only
    assert ref.edges.dtype == np.int32 and ref.faces.dtype == np.int32
    # the layout is a renumbering of the body's own tables
    e, ef = edge_face_table(body.F)
    assert edge_face_table(body.F, compact=True)[0].dtype == np.int32
    got = np.sort(ref.vertex_order[ref.edges], axis=1)
    assert np.array_equal(got[np.lexsort(got.T[::-1])], e)
    assert np.array_equal(body.F[ref.face_order], ref.vertex_order[ref.faces])
    assert np.array_equal(ref.normals, face_normals(body.V, body.F)[ref.face_order])
    flat = MeasureKernel.build(ref, body, axial=False)  # the body's own vertex numbers
    for t in (0.2, 0.7):
        pose = d.pose(t)
        a, b = k.measure(pose), flat.measure(pose)
        assert a.folds == b.folds and np.array_equal(a.fold_faces, b.fold_faces)
        for name in ("volume", "area", "stretch_min", "stretch_max"):
            assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-12, abs=0)


def test_the_crease_test_counts_new_creases_as_the_numpy_rule():
    """metrics_nb.crease_edges against folds.new_crease_mask on edges at the thresholds."""
    from undulate.measure import metrics_nb
    from undulate.measure.folds import CREASE_ANGLE, CREASE_MARGIN, new_crease_mask
    from undulate.measure.metrics import COS_CREASE

    rng = np.random.default_rng(28)
    deg = np.deg2rad
    edge = deg(np.array([149.98, 150.0, 140.0, 140.0, 100.0, 155.0, 145.0]))
    th0 = np.concatenate([edge, deg(rng.uniform(120.0, 160.0, 400))])
    th = np.concatenate([deg(np.array([150.95, 160.5, 150.01, 149.9, 170.0, 179.0, 155.5])),
                         th0[len(edge):] + deg(rng.uniform(-5.0, 25.0, 400))])
    th = np.minimum(th, np.pi)

    def turned(theta):  # the second face of each edge: +z turned by theta about y
        return np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], axis=1)

    e = len(th)
    up = np.tile([0.0, 0.0, 1.0], (e, 1))
    creased = th0 > CREASE_ANGLE
    new = np.empty(e, dtype=np.bool_)
    nnew = metrics_nb.crease_edges(up, turned(th), up, turned(th0), creased, COS_CREASE,
                                   CREASE_ANGLE, CREASE_MARGIN, new)
    want = new_crease_mask(th, th0)
    assert np.array_equal(new, want) and nnew == want.sum()
    assert np.array_equal(want[:len(edge)], [False, True, True, False, True, False, True])
    assert 50 < nnew < 350  # both outcomes among the random edges


def _wedge(apex_deg: float = 40.0):
    """A closed triangular prism along x whose apex edge is ``180 − apex_deg`` prone."""
    import trimesh

    b = 0.5 * np.tan(np.radians(apex_deg / 2))
    tri = np.array([[0.0, 0.0], [b, -0.5], [-b, -0.5]])
    V = np.array([[x, y, z] for x in (-0.5, 0.5) for y, z in tri])
    F = np.array([[0, 1, 2], [3, 5, 4], [0, 3, 4], [0, 4, 1], [1, 4, 5], [1, 5, 2],
                  [2, 5, 3], [2, 3, 0]])
    m = trimesh.Trimesh(V, F, process=False).subdivide().subdivide().subdivide()
    m.fix_normals()
    return np.asarray(m.vertices), np.asarray(m.faces)


def test_the_kernel_finds_every_crease_the_full_edge_test_finds():
    """Random frames of a wedge (its apex edge 140° prone): the steep edges of certified
    faces and the edges of faces not certified carry every new crease the full edge test
    of :func:`measure_pose_reference` finds, and both kinds occur."""
    from undulate.body.body import Body
    from undulate.deform.pose import Pose
    from undulate.measure.metrics import (
        CERTIFIED_SPREAD,
        CERTIFIED_TURN,
        MeasureKernel,
        spread_bound,
    )

    V0, F = _wedge()
    body = Body(kind="fish", V=V0, F=F, name="wedge")
    sk = np.column_stack([np.linspace(-0.5, 0.5, 2001), np.zeros(2001), np.zeros(2001)])
    ref = ProneReference.of(body, sk)
    k = MeasureKernel.build(ref, body)
    rng = np.random.default_rng(31)
    creases = between_certified = 0
    for _ in range(80):
        amp = rng.uniform(0.0, 0.06)
        V = V0 + amp * rng.normal(size=V0.shape) * rng.uniform(0, 1, (len(V0), 1)) ** 4
        ang = rng.uniform(-0.4, 0.4) * V0[:, 0] + rng.normal(0, 0.01, len(V0))
        pose = Pose(t=0.0, V=V, skeleton=sk, bend_angle=ang)
        a = measure_pose_reference(ref, body, pose, intersections=False)
        b = k.measure(pose)
        assert np.array_equal(b.crease_face_pairs, a.crease_face_pairs)
        assert np.array_equal(b.flipped_faces, a.flipped_faces)
        for name in ("stretch_min", "stretch_max", "volume", "area"):
            assert getattr(b, name) == pytest.approx(getattr(a, name), rel=1e-14, abs=0)
        # which of the frame's new creases lie between two certified faces
        n, N0 = face_normals(V, F), face_normals(V0, F)
        C, S = np.cos(ang[F]).sum(1), np.sin(ang[F]).sum(1)
        mean = np.arctan2(S, C)
        c, s = np.cos(mean), np.sin(mean)
        m = np.column_stack([N0[:, 0] * c - N0[:, 1] * s, N0[:, 0] * s + N0[:, 1] * c,
                             N0[:, 2]])  # turned in the x-w plane, w = y (bend axis 1)
        turn = np.arccos(np.clip(np.einsum("ij,ij->i", n, m), -1, 1))
        ok = (turn <= CERTIFIED_TURN) & (C * C + S * S >= spread_bound(CERTIFIED_SPREAD))
        creases += len(a.crease_face_pairs)
        between_certified += int(np.all(ok[a.crease_face_pairs], axis=1).sum())
    assert between_certified > 0 and creases > between_certified  # both ways were met


def test_the_spread_bound_holds_for_three_angles():
    """metrics.spread_bound: a resultant at least the bound means a spread within it."""
    from undulate.measure.metrics import spread_bound

    S = np.radians(10.0)
    rng = np.random.default_rng(3)
    a = rng.uniform(-0.3, 0.3, (20000, 1)) + rng.uniform(0, 1, (20000, 3)) * rng.uniform(
        0, 2 * S, (20000, 1))
    r2 = np.cos(a).sum(1) ** 2 + np.sin(a).sum(1) ** 2
    spread = np.ptp(a, axis=1)
    passed = r2 >= spread_bound(S)
    assert np.all(spread[passed] <= S + 1e-12)
    # the bound is reached: a spread of S with the middle angle halfway
    three = np.array([0.0, S / 2, S])
    assert np.cos(three).sum() ** 2 + np.sin(three).sum() ** 2 == pytest.approx(
        spread_bound(S), rel=1e-14)
    assert passed.sum() > 1000 and (~passed & (spread <= S)).sum() > 0
