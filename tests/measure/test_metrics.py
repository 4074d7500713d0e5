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


def test_the_edge_pass_counts_new_creases_as_the_numpy_rule():
    """metrics_nb.measure_edges against folds.new_crease_mask on edges at the thresholds."""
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

    def pairs(theta):  # face 2e is +z, face 2e+1 turned by theta about y
        N = np.zeros((2 * len(theta), 3))
        N[0::2, 2] = 1.0
        N[1::2] = np.stack([np.sin(theta), np.zeros_like(theta), np.cos(theta)], axis=1)
        return N

    e = len(th)
    EF = np.arange(2 * e).reshape(e, 2)
    V = np.array([[0.0, 0, 0], [1, 0, 0]])
    edges = np.zeros((e, 2), dtype=np.int64)
    edges[:, 1] = 1
    creased = th0 > CREASE_ANGLE
    new = np.empty(e, dtype=np.bool_)
    smin, smax, nnew = metrics_nb.measure_edges(V, pairs(th), edges, EF, creased, np.ones(e),
                                                new, COS_CREASE, pairs(th0), CREASE_ANGLE,
                                                CREASE_MARGIN)
    want = new_crease_mask(th, th0)
    assert np.array_equal(new, want) and nnew == want.sum()
    assert np.array_equal(want[:len(edge)], [False, True, True, False, True, False, True])
    assert 50 < nnew < 350 and smin == smax == 1.0  # both outcomes among the random edges
