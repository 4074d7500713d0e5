"""Straightening bent bodies: midline from cross-sections or a skeleton, inverse of (P6)."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import undulate
from undulate.body import straighten as S
from undulate.body.cetacean import cetacean_mesh
from undulate.body.midline.curve import Midline, arc_midline, bend_along
from undulate.body.midline.find import find_midline
from undulate.body.midline.sections import section_centroids
from undulate.body.trout import trout_half_width
from undulate.config import validate
from undulate.errors import ConfigError, MeshDefectError
from undulate.mesh.io.read import load_mesh
from undulate.motion.build import fish_wave

L = 0.40


@pytest.fixture(scope="module")
def trout():
    body = undulate.trout_body(triangles=5000)
    return body.V, body.F, body


def _err(U, V0):
    e = np.linalg.norm(U - V0, axis=1) / L
    return float(e.max()), float(np.sqrt((e**2).mean()))


# --------------------------------------------------------------- straighten
def test_straight_body_is_left_as_it_is(trout):
    V, F, _ = trout
    r = S.straighten(V, F)
    assert np.max(np.abs(r.V - V)) <= 1e-12 * L
    assert r.curvature_before * L <= 1e-9 and r.curvature_after * L <= 1e-9
    assert r.clean and abs(r.volume_change) <= 1e-12


@pytest.mark.parametrize("t", [0.0, 0.125, 0.25, 0.375])
def test_wave_bent_trout_straightens_back(trout, t):
    # A straight body bent by a known length-preserving curve ((M3)/(P6), the trout wave,
    # backbone angles up to about 50°), then straightened, its midline refined by mirror
    # symmetry (M20): every vertex within 2e-4 L of where it was (measured 3.5e-6 to
    # 8.1e-5 L at 5000 triangles; cross-sections alone gave 1.5e-4 to 6.2e-4 L), rms
    # within 3e-5 L, volume within 5e-4 of the input's.
    V, F, body = trout
    pose = undulate.fish_deformation(body, undulate.trout_wave()).pose(t)
    r = S.straighten(pose.V, F)
    worst, rms = _err(r.V, V)
    assert r.midline.source == "mirror" and r.midline.mirror_residual <= 1e-5 * L
    assert worst <= 2e-4 and rms <= 3e-5
    assert abs(r.volume_change) <= 5e-4
    assert abs(r.length_change) <= 1e-6
    assert r.length_after == pytest.approx(L, rel=1e-3)
    assert r.curvature_before * L > 4.0 and r.curvature_after * L < 0.25 * r.curvature_before * L
    assert r.clean


@pytest.mark.parametrize("t", [0.0, 0.25])
def test_skeleton_given_is_exact_to_discretisation(trout, t):
    V, F, body = trout
    pose = undulate.fish_deformation(body, undulate.trout_wave()).pose(t)
    r = S.straighten(pose.V, F, skeleton=pose.skeleton[::100])
    worst, _ = _err(r.V, V)
    assert worst <= 2e-5


@pytest.mark.parametrize("R", [1.0, 0.6])
def test_arc_bent_trout_straightens_back(trout, R):
    # constant curvature: the found midline turns by Δs/R over its middle 60 %
    V, F, _ = trout
    arc = arc_midline(0.5, R)
    r = S.straighten(bend_along(V, arc, x0=-0.05), F)
    worst, rms = _err(r.V, V)
    assert worst <= 1e-4 and rms <= 2e-5  # measured 4.5e-7 and 9.2e-6 L
    u = (r.midline.s - r.midline.s[0]) / r.midline.length
    mid = np.abs(u - 0.5) < 0.3
    i, j = np.flatnonzero(mid)[[0, -1]]
    T = r.midline.T
    turn = np.arctan2(T[j, 1], T[j, 0]) - np.arctan2(T[i, 1], T[i, 0])
    assert turn == pytest.approx((r.midline.s[j] - r.midline.s[i]) / R, rel=0.01)


@pytest.fixture(scope="module")
def hammerhead(external):
    """The VTK hammerhead at 3.5 m in the body frame (faces turned outward, as prepare does).

    Its cephalofoil spans 0.26 L across the body over 0.04 L of its length: cuts normal
    to the midline meet it obliquely for the slightest error of the midline's angle, and
    the midline from cross-sections turned into one of its arms (0.13 to 0.18 L off).
    """
    V, F = load_mesh(external / "vtk_shark.ply")
    F = F[:, ::-1]  # the file is wound inward (shared/data/external/README.md)
    body = undulate.fish_body(V, F, axial="+x", dorsal="+y", unit=3.5 / np.ptp(V[:, 0]))
    return body


@pytest.mark.parametrize("bend", ["wave", "arc"])
def test_finned_real_body_straightens_back(hammerhead, bend):
    # The hammerhead bent by the default wave at 3.5 m (t = 1/4) or along a C-start-like
    # arc of radius 0.7 L (the body turns 82°), then straightened: every vertex back
    # within 2e-4 L (measured 3.1e-5 and 1.5e-5 L; cross-sections alone: 0.135 L and a
    # refusal), the length within 1e-4.
    b = hammerhead
    Lh = 3.5
    V0 = b.V - [b.V[:, 0].min(), 0.0, 0.0]
    if bend == "wave":
        P = undulate.fish_deformation(b, fish_wave(validate({}), b)).pose(0.25).V
    else:
        P = bend_along(V0, arc_midline(1.2 * Lh, 0.7 * Lh), x0=-0.05 * Lh)
    r = S.straighten(P, b.F)
    e = np.linalg.norm(r.V - V0, axis=1) / Lh
    assert r.midline.source == "mirror"
    assert e.max() <= 2e-4
    assert abs(r.length_after / Lh - 1.0) <= 1e-4
    # no fold; the file's 4 zero-area slivers (which prepare removes) have no normal to keep
    assert not r.folds and r.flipped_faces <= 4


def test_dorsoventral_bend(trout):
    V, F, _ = trout
    arc = arc_midline(0.5, 0.8, w=2)
    bent = bend_along(V, arc, x0=-0.05)
    assert np.ptp(bent[:, 1]) == pytest.approx(np.ptp(V[:, 1]))  # y carried unchanged
    r = S.straighten(bent, F, bend="dorsoventral")
    worst, _ = _err(r.V, V)
    assert worst <= 1e-3
    # a C turning 129° up and down: cut across x it was refused; its principal axis lies
    # 67° off x, and cut across that it comes back within 5e-3 L (measured 2.7e-3 L)
    r = S.straighten(bend_along(V, arc_midline(0.5, 0.2, w=2), x0=-0.05), F, bend=2)
    worst, _ = _err(r.V, V)
    assert worst <= 5e-3 and np.degrees(r.tilt) == pytest.approx(66.6, abs=1.0)


def test_c_shaped_bend_without_a_skeleton(trout):
    # An arc of radius 0.2 m over the body: it turns 0.4/0.2 rad = 115°, beyond what cuts
    # across the axis follow (60°); the mirror refinement follows it from a first estimate
    # cut across the chord nose tip -> tail tip (measured 9.1e-5 L)
    V, F, _ = trout
    r = S.straighten(bend_along(V, arc_midline(0.5, 0.2), x0=-0.05), F)
    worst, _ = _err(r.V, V)
    assert r.midline.source == "mirror" and worst <= 2e-4
    with pytest.raises(MeshDefectError, match="skeleton"):
        find_midline(bend_along(V, arc_midline(0.5, 0.2), x0=-0.05), F, symmetric=False)


def test_strong_bend_needs_a_skeleton_and_works_with_one(trout):
    V, F, _ = trout
    arc = arc_midline(0.5, 0.14)  # the tail turns 170°: a U
    bent = bend_along(V, arc, x0=-0.05)
    with pytest.raises(MeshDefectError, match="skeleton"):
        S.straighten(bent, F)
    sk = bend_along(np.column_stack([np.linspace(-0.01, 0.41, 211), np.zeros((211, 2))]),
                      arc, x0=-0.05)
    r = S.straighten(bent, F, skeleton=sk)
    worst, _ = _err(r.V, V)
    assert worst <= 1e-8 and r.clean


def test_the_curvature_after_a_skeleton_is_not_the_sections_misreading(trout):
    # A straight trout with a fin reaching 0.2 L out on its right side only: the sections'
    # centroids follow the fin, so the midline they find is not the body's. Along the
    # straight skeleton given the body is left as it is, and the curvature "after" is not
    # the sections' misreading (it read 1.15 / L, on a straight body, at 0.1 L of reach).
    V, F, _ = trout
    xi = V[:, 0] / L
    fin = np.clip(1.0 - np.abs(xi - 0.5) / 0.25, 0.0, 1.0)
    wide = V.copy()
    right = wide[:, 1] > 0
    half = np.maximum(trout_half_width(xi) * L, 1e-9)
    wide[right, 1] *= 1.0 + fin[right] * (0.2 * L / half[right] - 1.0)
    sk = np.column_stack([np.linspace(V[:, 0].min(), V[:, 0].max(), 50), np.zeros((50, 2))])
    r = S.straighten(wide, F, skeleton=sk)
    assert _err(r.V, wide)[0] <= 1e-9 and r.clean
    assert np.isnan(r.curvature_after)
    assert "→ not measured (the cross-sections find no midline on the result)" in r.summary
    assert "not measured" in r.report()[0]


def test_where_it_cannot_unbend_without_folding(trout):
    # A lateral fin (half-width 0.1 L over x/L 0.70-0.80) on a body bent along an arc of
    # radius 0.075 L: the fin reaches κ n = 0.1/0.075 = 1.33 past the centre of curvature
    # on the concave (+y) side, so unbending it folds there and nowhere else.
    V, F, _ = trout
    xi = V[:, 0] / L
    fin = np.clip(1.0 - np.abs(xi - 0.75) / 0.05, 0.0, 1.0)
    wide = V.copy()
    half = trout_half_width(xi) * L
    scale = 1.0 + fin * (0.1 * L / np.maximum(half, 1e-9) - 1.0)
    wide[:, 1] *= scale
    R = 0.075 * L
    # bend only the fin region tightly: midline straight, then an arc around x/L = 0.75
    s = np.linspace(-0.01, 0.41, 4201)
    theta = np.where(s < 0.29, 0.0, np.where(s < 0.31, (s - 0.29) / R, 0.02 / R))
    B = np.column_stack([np.concatenate([[0], np.cumsum(np.cos(theta[:-1]) * np.diff(s))]),
                         np.concatenate([[0], np.cumsum(np.sin(theta[:-1]) * np.diff(s))])])
    T = np.column_stack([np.cos(theta), np.sin(theta)])
    kappa = np.where((s >= 0.29) & (s < 0.31), 1.0 / R, 0.0)
    mid = Midline(w=1, s=s - s[0], B=B, T=T, kappa=kappa)
    bent = bend_along(wide, mid, x0=-0.01)
    r = S.straighten(bent, F, skeleton=np.column_stack([B[::20], np.zeros(len(B[::20]))]))
    assert r.folds, "the fin past the centre of curvature must be reported"
    assert all(f.side == 1 for f in r.folds)
    assert all(0.70 <= f.x_over_L <= 0.80 for f in r.folds)
    assert max(f.kn for f in r.folds) >= 1.0
    text = "\n".join(r.report())
    assert "cannot unbend without folding at x/L = 0.7" in text and "+y side" in text
    # the same body bent gently (radius 2.5 L, κ n = 0.04) unbends cleanly
    gentle = S.straighten(bend_along(wide, arc_midline(0.5, 2.5 * L), x0=-0.05), F)
    assert not gentle.folds


# ---------------------------------------------------------------- bad input
@pytest.mark.parametrize("bad", ["sideways", 0, 3])
def test_bad_bend_plane(trout, bad):
    V, F, _ = trout
    with pytest.raises(ConfigError, match="lateral"):
        S.straighten(V, F, bend=bad)


def test_bad_shapes_and_skeleton(trout):
    V, F, _ = trout
    with pytest.raises(ConfigError, match=r"\(n, 3\)"):
        S.straighten(V[:, :2], F)
    with pytest.raises(ConfigError, match="skeleton"):
        S.straighten(V, F, skeleton=np.zeros((3, 3)))
    with pytest.raises(ConfigError, match="repeated"):
        S.straighten(V, F, skeleton=np.zeros((5, 3)))
    with pytest.raises(MeshDefectError, match="finite"):
        S.straighten(np.where(np.arange(len(V))[:, None] == 3, np.nan, V), F)


def _finned_cetacean(length):
    """The cetacean test body with a dorsal fin: a plate in the dorsoventral bend plane.

    The fin rises 0.054 L above the back over x/L 0.42-0.58 and is thin (the ring's top
    vertices only, ``sin(θ)^64``), so cuts across the body centre far above the axis
    where it stands; the sections are otherwise symmetric about ``z = 0``, the axis.
    """
    V, F = cetacean_mesh(length=length, n_axial=40, n_around=64)
    bump = np.clip((V[:, 0] / length - 0.42) / 0.16, 0.0, 1.0)
    fin = np.sin(np.pi * bump) ** 2 * (1.0 - 0.7 * bump)
    up = np.maximum(np.sin(np.arctan2(V[:, 2], V[:, 1])), 0.0) ** 64
    V = V.copy()
    V[:, 2] += 0.08 * length * fin * up
    return V, F


def test_dorsal_fin_in_the_bend_plane():
    # The finned cetacean (2,562 triangles) bent dorsoventrally along an arc of radius 1 L,
    # then straightened from 80 sections: every vertex back within 1e-3 L (measured
    # 3.3e-4 L; the sections' area centroids used before the fin-robust centre (M21) gave
    # 1.4e-2 L: the fin pulled the midline up), the found midline's curvature after below
    # a tenth of that before.  Takes 10-25 s.
    Lc = 2.5
    V0, F = _finned_cetacean(Lc)
    arc = arc_midline(1.2 * Lc, Lc, w=2)
    r = S.straighten(bend_along(V0, arc, x0=-0.05 * Lc), F, bend="dorsoventral", stations=80)
    e = np.linalg.norm(r.V - V0, axis=1) / Lc
    assert r.midline.source == "sections"
    assert e.max() <= 1e-3
    assert r.curvature_after < 0.1 * r.curvature_before and r.clean
    # cuts across the straight body where the fin stands: the area centroid is pulled up
    # (the fin's area over the section's; measured 2.4e-3 to 6.5e-3 L), the thick part's
    # centre (M21) stays on the axis to 1.0e-4 L (the sections without the fin are
    # symmetric about z = 0; cuts between the rings interpolate the fin's raised vertices)
    o = np.zeros((5, 3))
    o[:, 0] = np.linspace(0.46, 0.54, 5) * Lc
    sec = section_centroids(V0, F, o, np.tile([1.0, 0, 0], (5, 1)),
                              np.tile([0, 0, 1.0], (5, 1)), core=True)
    assert np.all(sec.offset > 2e-3 * Lc) and np.all(np.abs(sec.core) <= 2e-4 * Lc)


# ------------------------------------------------- tilted bodies, never a traceback
def _turn(V, w, phi):
    """``V`` rotated by ``phi`` (rad) in the ``(x, w)`` plane about the origin."""
    c, s = np.cos(phi), np.sin(phi)
    P = V.copy()
    P[:, 0], P[:, w] = c * V[:, 0] - s * V[:, w], s * V[:, 0] + c * V[:, w]
    return P


def _angle_midline(theta, length, *, w, samples=4001):
    """The midline whose tangent angle is ``theta(s)`` (rad), arc length from 0 to ``length``."""
    s = np.linspace(0.0, length, samples)
    th = theta(s)
    ds = np.diff(s)
    B = np.column_stack([
        np.concatenate([[0.0], np.cumsum(0.5 * (np.cos(th[1:]) + np.cos(th[:-1])) * ds)]),
        np.concatenate([[0.0], np.cumsum(0.5 * (np.sin(th[1:]) + np.sin(th[:-1])) * ds)])])
    T = np.column_stack([np.cos(th), np.sin(th)])
    return Midline(w=w, s=s, B=B, T=T, kappa=np.gradient(th, s))


def test_principal_tilt_is_the_rotation_given(trout):
    V, F, _ = trout
    assert abs(S.principal_tilt(V, F, 1)) <= 1e-9
    for phi in (0.3, -0.5, 0.7):
        assert S.principal_tilt(_turn(V, 2, phi), F, 2) == pytest.approx(phi, abs=1e-9)


@pytest.mark.parametrize("degrees", [30.0, -40.0])
def test_tilted_bent_trout_is_rotated_onto_its_axis(trout, degrees):
    # The wave-bent trout turned 30° or 40° in its bend plane: the midline is sought on the
    # body rotated onto its principal axis, the angle reported, and the result is the same
    # straight body as without the tilt (within the untilted test's 2e-4 L).
    V, F, body = trout
    pose = undulate.fish_deformation(body, undulate.trout_wave()).pose(0.125)
    r = S.straighten(_turn(pose.V, 1, np.radians(degrees)), F)
    worst, _ = _err(r.V, V)
    assert worst <= 2e-4
    assert abs(np.degrees(r.tilt) - degrees) <= 10.0  # the wave tilts its own chord too
    assert "rotated onto its own axis" in "\n".join(r.report())


def test_tilted_arched_cetacean_straightens():
    # The finned cetacean arched dorsoventrally (radius 1 L) and tilted 30° in the x-z
    # plane, as the arched dolphin lies in its file: cut across x it read κL = 484 and
    # was refused; rotated onto its axis it comes back within 1e-3 L, as untilted.
    Lc = 2.5
    V0, F = _finned_cetacean(Lc)
    bent = bend_along(V0, arc_midline(1.2 * Lc, Lc, w=2), x0=-0.05 * Lc)
    r = S.straighten(_turn(bent, 2, np.radians(30.0)), F, bend="dorsoventral", stations=80)
    e = np.linalg.norm(r.V - V0, axis=1) / Lc
    assert e.max() <= 1e-3 and r.clean and r.tilt != 0.0
    assert r.curvature_after < 0.1 * r.curvature_before


def test_midline_from_points_with_gaps_and_bad_points():
    # Sections that cut nothing leave gaps (and NaN) in the points; uniform knots then
    # have empty intervals and the least-squares spline was singular: NaN arc lengths,
    # the CubicSpline traceback of SGI's fish.  Now the knots follow the points.
    from undulate.body.midline.curve import midline_from_points

    x = np.concatenate([np.linspace(0.0, 0.1, 30), np.linspace(0.9, 1.0, 30)])
    W = 0.1 * np.sin(x)
    W[5] = np.nan
    m = midline_from_points(1, x, x, W)
    assert np.all(np.isfinite(m.B)) and np.all(np.isfinite(m.kappa))
    assert m.length == pytest.approx(np.hypot(1.0, 0.1 * (np.sin(1.0))), rel=1e-2)
    with pytest.raises(MeshDefectError, match="cut too little"):
        midline_from_points(1, x[:6], x[:6], W[:6] * 0)
    same = np.repeat(np.linspace(0, 1, 20), 2)  # repeated abscissae: one point each kept
    assert np.all(np.isfinite(midline_from_points(1, same, same, 0 * same).B))


def test_numerical_failure_is_one_line(trout, monkeypatch):
    V, F, body = trout
    pose = undulate.fish_deformation(body, undulate.trout_wave()).pose(0.25)

    def broken(*a, **k):
        raise ValueError("`y` must contain only finite values.")

    monkeypatch.setattr(S, "find_midline", broken)
    with pytest.raises(MeshDefectError, match="skeleton") as exc:
        S.straighten(pose.V, F)
    assert "\n" not in str(exc.value) and "--skeleton" in str(exc.value)


def test_skeleton_off_the_body_is_refused(trout):
    V, F, body = trout
    pose = undulate.fish_deformation(body, undulate.trout_wave()).pose(0.25)
    sk = pose.skeleton[::100]
    with pytest.raises(ConfigError, match="does not lie along the body"):
        S.straighten(pose.V, F, skeleton=1000.0 * sk)  # in millimetres
    with pytest.raises(ConfigError, match="does not lie along the body"):
        S.straighten(pose.V, F, skeleton=sk + [0.0, 0.0, 0.2])  # beside the body


def test_read_skeleton(tmp_path):
    pts = [[0.0, 0, 0], [0.1, 0.01, 0], [0.2, 0.02, 0], [0.3, 0.01, 0], [0.4, 0, 0]]
    txt = tmp_path / "sk.txt"
    txt.write_text("# x y z\n" + "\n".join(" ".join(map(str, p)) for p in pts) + "\n")
    assert np.array_equal(S.read_skeleton(txt), pts)
    csv = tmp_path / "sk.csv"
    csv.write_text("\n".join(",".join(map(str, p)) for p in pts))
    assert np.array_equal(S.read_skeleton(csv), pts)
    toml = tmp_path / "sk.toml"
    toml.write_text(f"[body]\nskeleton = {pts}\n")
    assert np.array_equal(S.read_skeleton(toml), pts)
    bad = tmp_path / "bad.txt"
    bad.write_text("0 0\n1 1\n")
    import os

    os.mkfifo(tmp_path / "pipe.txt")  # refused, not read (a read would block)
    for path, match in [(bad, "at least 4"), (tmp_path / "none.txt", "no such file"),
                        (tmp_path / "pipe.txt", "not a regular file")]:
        with pytest.raises(ConfigError, match=match) as exc:
            S.read_skeleton(path)
        assert str(path) in str(exc.value)
    (tmp_path / "k.toml").write_text("[body]\nkind = 'fish'\n")
    with pytest.raises(ConfigError, match="no 'skeleton'"):
        S.read_skeleton(tmp_path / "k.toml")


def _bent_test_body(kind, faces, shape, amplitude, waves, phase, tilt):
    """A built-in body bent along a C or an S of tangent angle up to ``amplitude`` (rad),
    then tilted by ``tilt`` (rad) in its bend plane: trout sideways, cetacean up and down."""
    from undulate.body.trout import trout_mesh

    if kind == "trout":
        Lb, w = 0.4, 1
        V, F = trout_mesh(length=Lb, triangles=faces)
    else:
        Lb, w = 2.5, 2
        n_around = int(np.clip(4 * round(np.sqrt(faces / 2 / 5) / 4 * 1.0), 8, 64))
        n_axial = max(8, faces // (2 * n_around))
        V, F = cetacean_mesh(length=Lb, n_axial=n_axial, n_around=n_around)
    if shape == "C":
        def theta(s):
            return amplitude * (2.0 * s / (1.1 * Lb) - 1.0)
    else:
        def theta(s):
            return amplitude * np.sin(2 * np.pi * waves * s / (1.1 * Lb) + phase)
    mid = _angle_midline(theta, 1.1 * Lb, w=w)
    return _turn(bend_along(V, mid, x0=-0.05 * Lb), w, tilt), F, Lb, w


@settings(max_examples=12, deadline=None, database=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(["trout", "cetacean"]), faces=st.integers(500, 6000),
       shape=st.sampled_from(["C", "S"]), amplitude=st.floats(0.0, 1.2),
       waves=st.floats(0.5, 2.0), phase=st.floats(0.0, 2 * np.pi),
       tilt=st.floats(-np.radians(40), np.radians(40)))
def test_straightening_succeeds_or_refuses_in_one_line(kind, faces, shape, amplitude, waves,
                                                        phase, tilt):
    # Whatever the bend, tilt and resolution: either a straight body of the same length
    # with its curvature reduced and its volume change reported, or a MeshDefectError of
    # one line that names the skeleton as the way forward; never another exception.
    P, F, Lb, w = _bent_test_body(kind, faces, shape, amplitude, waves, phase, tilt)
    try:
        r = S.straighten(P, F, bend=w, stations=80)
    except MeshDefectError as exc:
        text = str(exc)
        assert "\n" not in text and "skeleton" in text
        return
    assert np.all(np.isfinite(r.V))
    assert abs(r.length_change) <= 1e-3
    assert r.length_after == pytest.approx(Lb, rel=0.02)
    assert r.curvature_after * Lb <= max(1.0, r.curvature_before * Lb)
    assert np.isfinite(r.volume_change) and f"volume {100 * r.volume_change:+.2g} %" in r.summary


# ------------------------------------------------------------------ how arched (prepare)
def _chord_sagitta(arc, P):
    """Largest distance of the midline ``arc`` from its chord over the middle 90 % of the
    ``x`` extent of ``P``, over that extent: :func:`arch` read off the curve itself."""
    x0, x1 = P[:, 0].min(), P[:, 0].max()
    xs = np.linspace(x0 + 0.05 * (x1 - x0), x1 - 0.05 * (x1 - x0), 2001)
    c = np.interp(xs, arc.B[:, 0], arc.B[:, 1])
    chord = np.array([xs[-1] - xs[0], c[-1] - c[0]])
    d = np.abs(chord[0] * (c - c[0]) - chord[1] * (xs - xs[0])) / np.linalg.norm(chord)
    return d.max() / (x1 - x0)


def test_arch_of_straight_and_tilted_bodies_is_under_the_bound(trout):
    # Mirror-symmetric sections centre on the axis exactly; a straight body tilted in the
    # bend plane has its cut centres on a line (the tapering bends it slightly: measured
    # 0.0017, 0.0038, 0.0065 L at 10°, 20°, 30°); the finned cetacean's dorsal fin, in the
    # bend plane, is left out by the thick-part centre (M21): 1.0e-4 L.
    V, F, _ = trout
    assert S.arch(V, F) <= 1e-12
    for degrees in (10.0, 30.0):
        assert S.arch(_turn(V, 1, np.radians(degrees)), F) <= 0.5 * S.ARCH_BOUND
    Vc, Fc = _finned_cetacean(2.5)
    assert S.arch(Vc, Fc, bend="dorsoventral") <= 1e-3


@pytest.mark.parametrize("R", [2.0, 1.0, 0.6])
def test_arch_of_an_arc_bent_trout_is_the_arcs_sagitta(trout, R):
    # Two measures of one bend: the cut centres of the bent surface against the circular
    # midline it was bent along (measured within 3.2 %; 0.021, 0.043, 0.076 L).
    V, F, _ = trout
    arc = arc_midline(0.5, R)
    P = bend_along(V, arc, x0=-0.05)
    assert S.arch(P, F) == pytest.approx(_chord_sagitta(arc, P), rel=0.05)


def test_arch_of_an_arched_cetacean_is_its_midlines_sagitta():
    # dorsoventral: the thick-part centres of the finned cetacean against its midline
    # (measured within 7 %: 0.125 L against 0.117 L at radius 1 L)
    Lc = 2.5
    V0, F = _finned_cetacean(Lc)
    arc = arc_midline(1.2 * Lc, Lc, w=2)
    P = bend_along(V0, arc, x0=-0.05 * Lc)
    assert S.arch(P, F, bend="dorsoventral") == pytest.approx(_chord_sagitta(arc, P), rel=0.1)
