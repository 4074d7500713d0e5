"""Straightening bent bodies: midline from cross-sections or a skeleton, inverse of (P6)."""

import numpy as np
import pytest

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
    with pytest.raises(MeshDefectError, match="skeleton"):
        # read in the wrong plane, the strongly bent body cannot be cut across x cleanly
        S.straighten(bend_along(V, arc_midline(0.5, 0.2, w=2), x0=-0.05), F, bend=2)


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
