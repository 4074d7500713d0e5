"""Orientation from the shape of bodies drawn bent (rule 2 of ``body.orientation``), and
of a fish whose rostrum makes its tail the thick end (rule 3)."""

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

import undulate
from undulate.body.midline.curve import arc_midline, bend_along
from undulate.body.orientation import (
    HEAD_OFFSET,
    Orientation,
    _midline,
    _solid_spread,
    axes_from_shape,
    axis_vector,
    candidates,
    guess_orientation,
)
from undulate.body.orientation_frame import frame_rotation, tilt_angle
from undulate.body.trout import trout_mesh
from undulate.errors import ConfigError
from undulate.mesh.io.read import load_mesh

# A file's frame: one proper rotation of the axes, tilted by 6° so that no
# axis lies exactly on a coordinate axis.
TURN = (Rotation.from_rotvec(np.radians(6.0) * np.array([0.6, -0.48, 0.64]))
        * Rotation.from_matrix([[0, 0, -1], [1, 0, 0], [0, -1, 0]]))


def _angle(u, v):
    return float(np.degrees(np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v),
                                              -1.0, 1.0))))


def _in_file(P, ends):
    """Body frame of a bent body (x along its nose-tail chord, z back), then turned by TURN.

    Returns the vertices and the true axial and dorsal directions in the file's frame.
    """
    a = (ends[1] - ends[0]) / np.linalg.norm(ends[1] - ends[0])
    d = np.array([0.0, 0.0, 1.0]) - a[2] * a
    d /= np.linalg.norm(d)
    R = TURN.as_matrix() @ np.vstack([a, np.cross(d, a), d])
    return (P - ends[0]) @ R.T, R @ a, R @ d


@pytest.fixture(scope="module")
def trout():
    return undulate.trout_body(triangles=5000)


@pytest.fixture(scope="module")
def hammerhead(external):
    V, F = load_mesh(external / "vtk_shark.ply")
    b = undulate.fish_body(V, F[:, ::-1], axial="+x", dorsal="+y", unit=3.5 / np.ptp(V[:, 0]))
    return b.V - [b.V[:, 0].min(), 0.0, 0.0], b.F


def _bent(V, how):
    L = np.ptp(V[:, 0])
    kind, deg = how
    m = arc_midline(1.1 * L, L / np.radians(deg), w=1 if kind == "lateral" else 2)
    ends = np.array([[0.0, 0, 0], [L, 0, 0]])
    return bend_along(V, m, x0=-0.05 * L), bend_along(ends, m, x0=-0.05 * L)


@pytest.mark.parametrize("how", [("lateral", 120), ("dorsoventral", 90)])
def test_bent_hammerhead_gets_its_axes(hammerhead, how):
    # Bent along an arc turning 120° sideways (a C-start) or 90° up, then turned and tilted
    # in its file: the snapped axes are the true ones and the unsnapped directions lie
    # within 6° of them (measured: axial 4.1° / 2.1°; dorsal 1.8°, and for the arch the
    # snapped axis, as the flat plane wins; the flat mirror of the earlier rule took the
    # sideways bend plane for the plane of symmetry, dorsal off 90°).
    V, F = hammerhead
    W, ta, td = _in_file(*_bent(V, how))
    g = guess_orientation(W, F)
    assert _angle(axis_vector(g.axial), ta) < 10 and _angle(axis_vector(g.dorsal), td) < 10
    assert _angle(g.axial_vector, ta) < 6 and _angle(g.dorsal_vector, td) < 6
    assert g.bent == (how[0] == "lateral")


def test_wave_bent_trout_gets_its_plane_of_symmetry(trout):
    # The default wave at t = 1/4: the lateral axis is the one the body bends in.  The
    # built-in trout is elliptic (mirror symmetric across both planes, no dorsal fin), so
    # only the plane is decided, by depth (0.084 against 0.050 m), and it says so.
    pose = undulate.fish_deformation(trout, undulate.trout_wave()).pose(0.25)
    W, ta, td = _in_file(pose.V, pose.skeleton[[0, -1]])
    g = guess_orientation(W, trout.F)
    assert _angle(axis_vector(g.axial), ta) < 10
    assert min(_angle(axis_vector(g.dorsal), td), _angle(axis_vector(g.dorsal), -td)) < 10
    assert _angle(g.axial_vector, ta) < 10  # measured 7.4°: the wave's mean direction
    assert min(_angle(g.dorsal_vector, td), _angle(g.dorsal_vector, -td)) < 3
    assert not g.confident and "nearly as symmetric across both planes" in g.summary()
    assert not g.decision("back").decided


def test_straight_hammerhead_as_before(external):
    # The file as found (+x, +y): same answer, high confidence, not taken for bent.
    V, F = load_mesh(external / "vtk_shark.ply")
    g = guess_orientation(V, F)
    assert (g.axial, g.dorsal) == ("+x", "+y") and g.confident and not g.bent


def test_mirror_across_a_straight_midline_is_the_plane_reflection():
    # A midline with no bend: the curved mirror is the reflection in the plane through c
    # spanned by the axis and n (closed form), and mirroring twice is the identity.
    rng = np.random.default_rng(1)
    P = rng.normal(size=(200, 3)) * [1.0, 0.1, 0.05]
    mid = _midline(P, P.mean(axis=0), np.array([1.0, 0.0, 0.0]), 4.0)
    flat = type(mid)(c=mid.c, a=mid.a, basis=mid.basis, coef=0 * mid.coef, L=mid.L)
    n = np.array([0.0, 0.6, 0.8])
    m = np.cross([1.0, 0.0, 0.0], n)
    expect = P - 2.0 * ((P - flat.c) @ m)[:, None] * m
    assert np.allclose(flat.mirror(P, n), expect, atol=1e-12)
    assert np.allclose(flat.mirror(flat.mirror(P, n), n), P, atol=1e-12)


def test_unit_does_not_change_the_curved_midline_tangent():
    # The tangent of a midline is a direction: the same for the same body in m and in mm.
    rng = np.random.default_rng(2)
    t = rng.uniform(-0.5, 0.5, 3000)
    P = np.stack([t, 0.1 * np.sin(3 * t), 0.02 * rng.normal(size=t.size)], 1)
    tangents = []
    for s in (1.0, 1000.0):
        Q = s * P
        mid = _midline(Q, Q.mean(axis=0), np.array([1.0, 0.0, 0.0]), float(np.ptp(Q[:, 0])))
        tangents.append(mid.at(Q)[1])
    assert np.abs(tangents[0] - tangents[1]).max() < 1e-9


def test_straight_body_turned_off_the_axes_keeps_its_frame(hammerhead):
    # Rotated 20° about a skew axis: the unsnapped directions follow the body (the
    # coordinate-plane mirror of the earlier rule rolled it 90°), and how far they lie
    # from the input axes is reported.
    V, F = hammerhead
    R = Rotation.from_rotvec(np.radians(20.0) * np.array([0.3, 0.5, 0.81]) / 1.0).as_matrix()
    g = guess_orientation(V @ R.T + [3.0, -2.0, 1.0], F)
    assert _angle(g.axial_vector, R[:, 0]) < 6 and _angle(g.dorsal_vector, R[:, 2]) < 6
    assert g.axial_off > 10 and g.confident


def test_symmetric_trout_refuses_only_its_back(trout):
    # The built-in trout is mirror symmetric top to bottom: the body axis, the plane (by
    # depth) and the head are decided, the back is not; a run without mesh.dorsal is
    # refused in one line naming the file, the axis, its candidates and the fix, and a
    # given dorsal axis is kept while the decided axial one is found.
    g = guess_orientation(trout.V, trout.F)
    assert [d.decided for d in g.decisions] == [True, True, True, False], g.verdicts()
    assert (g.axial, g.dorsal[1]) == ("+x", "z")
    give = lambda k, c: f"give mesh.{k} = " + " or ".join(c)  # noqa: E731
    with pytest.raises(ConfigError) as e:
        axes_from_shape(g, {"axial": None, "dorsal": None}, source="fish.stl", give=give)
    text = str(e.value)
    assert "\n" not in text and text.startswith("fish.stl: the shape does not decide the dorsal")
    assert "back: undecided between" in text and "give mesh.dorsal = " in text
    assert set(candidates(g, "dorsal")) == {"+z", "-z"}
    pick = axes_from_shape(g, {"axial": None, "dorsal": "-z"}, source="fish.stl", give=give)
    assert pick == {"axial": "+x", "dorsal": "-z"}


def test_frame_rotation_is_proper_and_its_angle_is_the_tilt():
    R = Rotation.from_rotvec([0.0, 0.0, np.radians(12.0)]).as_matrix()
    g = Orientation(axial="+x", dorsal="+z", confident=True, reasons=(), tilt=12.0,
                    extents=np.ones(3), axial_vector=R[:, 0], dorsal_vector=R[:, 2])
    M = frame_rotation(g)
    assert np.allclose(M @ M.T, np.eye(3), atol=1e-12) and np.linalg.det(M) > 0
    assert np.allclose(M, R.T, atol=1e-12)
    assert tilt_angle(g) == pytest.approx(12.0, abs=1e-9)


def _box(extents, centre):
    b = trimesh.creation.box(extents=extents)
    b.apply_translation(centre)
    return np.asarray(b.vertices, float), np.asarray(b.faces, np.int64)


def _joined(*meshes):
    V = np.vstack([v for v, _ in meshes])
    offsets = np.cumsum([0] + [len(v) for v, _ in meshes[:-1]])
    return V, np.vstack([f + o for (_, f), o in zip(meshes, offsets, strict=True)])


def saw_trout(saw: float):
    """The trout (head at x = 0) with a vertical caudal fin and, when ``saw`` > 0, a flat
    horizontal rostrum ``saw`` L long in front of its head, as a sawshark's."""
    V, F = trout_mesh(triangles=6000)
    L, H = float(np.ptp(V[:, 0])), float(np.ptp(V[:, 2]))
    parts = [(V, F), _box((0.10 * L, 0.004 * L, 1.6 * H), (1.03 * L, 0.0, 0.0))]
    if saw:
        parts.append(_box((saw * L, 0.08 * L, 0.004 * L), (-saw * L / 2 + 0.02 * L, 0.0, 0.0)))
    return _joined(*parts)


@pytest.mark.parametrize("seed", [None, 0, 1, 2])
def test_a_tail_fin_at_the_end_called_the_head_leaves_the_head_undecided(seed):
    """A rostrum half a length long puts the volume centroid behind the middle: the thick
    end rule alone calls the tail the head (margin above HEAD_OFFSET, wrong); the caudal
    fin found at the end it calls the head leaves the head undecided instead."""
    R = np.eye(3) if seed is None else Rotation.random(random_state=seed).as_matrix()
    scale = 1.0 if seed is None else (100.0, 1000.0, 39.37)[seed]
    V, F = saw_trout(0.0)
    g = guess_orientation(V @ R.T * scale, F, kind="fish")
    assert g.decision("head").decided and _angle(g.axial_vector, R @ [1.0, 0, 0]) < 10
    V, F = saw_trout(0.5)
    g = guess_orientation(V @ R.T * scale, F, kind="fish")
    head = g.decision("head")
    assert head.margin >= HEAD_OFFSET and _angle(g.axial_vector, R @ [1.0, 0, 0]) > 170
    assert not head.decided and "carries a tail fin" in head.reason
    assert not g.confident


def streamer_disc():
    """A deep, short fish body (an ellipsoid 1 long, 0.9 deep, 0.3 wide) with a thin
    streamer 2 long rising at 45° from its back, as a Moorish idol's: the surface spreads
    most along the streamer (12.5×), the solid does not (1.29×)."""
    body = trimesh.creation.icosphere(subdivisions=4)
    body.apply_scale([0.5, 0.15, 0.45])
    streamer = trimesh.creation.box(extents=(2.0, 0.002, 0.3))
    turn = Rotation.from_euler("y", -45, degrees=True).as_matrix()
    Vs = np.asarray(streamer.vertices) @ turn.T + turn @ [1.0, 0.0, 0.0] + [0.0, 0.0, 0.35]
    return _joined((np.asarray(body.vertices, float), np.asarray(body.faces, np.int64)),
                   (Vs, np.asarray(streamer.faces, np.int64)))


def test_solid_spread_is_the_second_moment_of_the_solid():
    """Against trimesh's inertia tensor of the same closed surface (M = tr(I)/2 - I)."""
    V, F = streamer_disc()
    R = Rotation.random(random_state=7).as_matrix()
    W = V @ R.T * 39.37 + [3.0, -1.0, 2.0]
    m = trimesh.Trimesh(W, F, process=False)
    c = np.asarray(m.center_mass)
    M = np.trace(m.moment_inertia) / 2 * np.eye(3) - m.moment_inertia
    for e in np.eye(3) @ R.T:
        Q = np.linalg.svd(np.eye(3) - np.outer(e, e))[0][:, :2]
        expected = (e @ M @ e) / np.linalg.eigvalsh(Q.T @ M @ Q)[-1]
        assert _solid_spread(W, F, c, e) == pytest.approx(expected, rel=1e-9)
    assert _solid_spread(W, F[:-1], c, R @ [1.0, 0, 0]) is None  # open: no solid


def test_a_streamer_spreads_the_surface_but_not_the_solid():
    V, F = streamer_disc()
    for seed in (None, 3):
        R = np.eye(3) if seed is None else Rotation.random(random_state=seed).as_matrix()
        g = guess_orientation(V @ R.T * 100.0, F, kind="fish")
        axis = g.decision("body axis")
        surface = float(axis.reason.split("spreads ")[1].split("×")[0])
        assert surface >= 2.0  # the surface alone would decide it, along the streamer
        assert not axis.decided and axis.margin < 2.0 and "the solid it encloses" in axis.reason
        assert not g.confident
    V, F = trout_mesh(triangles=6000)  # a long body: the solid decides as the surface does
    axis = guess_orientation(V, F, kind="fish").decision("body axis")
    assert axis.decided and "the solid it encloses" not in axis.reason
