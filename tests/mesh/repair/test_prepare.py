"""undulate prepare on generated defective meshes: each step, then the integrity checks.

Every repaired surface is judged twice: by the one verdict (`mesh.repair.verdict`, which
includes libigl's exact self-intersection predicates) and independently by trimesh
(watertight, consistent winding, one body, positive volume).
"""

from pathlib import Path

import numpy as np
import pytest
import trimesh

from undulate.body.orientation import check_orientation, guess_orientation
from undulate.errors import MeshDefectError
from undulate.mesh.io.read import load_mesh
from undulate.mesh.measures import volume
from undulate.mesh.repair import prepare as P
from undulate.mesh.repair import repair as repair_module
from undulate.mesh.repair.load import surface_defects as io_defects
from undulate.mesh.repair.repair import repair_surface
from undulate.mesh.repair.verdict import count_self_intersections, defect_message, surface_defects
from undulate.mesh.sampling import hausdorff, sample_surface
from undulate.mesh.topology import face_components

SWIMMER = (Path(__file__).resolve().parents[3] / "src" / "undulate" / "data" / "swimmer-female"
           / "female_streamline.stl")


def sphere(subdivisions=3, radius=1.0, center=(0.0, 0.0, 0.0)):
    s = trimesh.creation.icosphere(subdivisions=subdivisions, radius=radius)
    return np.asarray(s.vertices, float) + np.asarray(center), np.asarray(s.faces, np.int64)


def assert_cfd_clean(V, F):
    """Both integrity checks agree the surface is closed, outward, one piece, no crossings."""
    assert surface_defects(V, F) == ()
    assert count_self_intersections(V, F) == (0, 0)
    tm = trimesh.Trimesh(V, F, process=False)
    assert tm.is_watertight and tm.is_winding_consistent and tm.body_count == 1
    assert tm.volume > 0 and volume(V, F) == pytest.approx(tm.volume, rel=1e-9)
    assert face_components(F)[0] == 1


def rotations_equal(F1, F2):
    """Same triangles with the same winding, each possibly starting at another corner."""
    def canon(F):
        k = np.argmin(F, axis=1)[:, None]
        return np.take_along_axis(F, (k + np.arange(3)) % 3, axis=1)

    return np.array_equal(canon(np.asarray(F1)), canon(np.asarray(F2)))


def step_named(result, name):
    return next(s for s in result.steps if s.name == name)


def test_clean_mesh_passes_unchanged():
    V, F = sphere()
    assert_cfd_clean(V, F)
    r = P.prepare(V, F)
    assert np.array_equal(r.V, V) and np.array_equal(r.F, F)
    assert not r.changed and r.clean and r.hausdorff == 0.0
    assert all(not s.changed for s in r.steps)
    assert [s.name for s in r.steps] == ["weld", "degenerate faces", "keep body", "close holes",
                                         "self-intersections", "orient outward"]


def test_weld_closes_a_triangle_soup():
    V, F = sphere(2)
    rng = np.random.default_rng(0)
    soup = V[F].reshape(-1, 3) + rng.normal(scale=1e-9, size=(3 * len(F), 3))
    Fs = np.arange(3 * len(F)).reshape(-1, 3)
    assert any("open surface" in d for d in io_defects(soup, Fs))
    V2, F2, step = P.weld(soup, Fs)
    assert step.changed and f"merged {3 * len(F) - len(V)} vertices" in step.summary
    assert len(V2) == len(V)
    assert_cfd_clean(V2, F2)
    # Nothing to weld: the very same arrays come back.
    V3, F3, step = P.weld(V, F)
    assert V3 is not None and np.array_equal(V3, V) and np.array_equal(F3, F) and not step.changed


def test_sliver_is_removed_without_moving_the_surface():
    """A zero-area face filling the crack of a T-junction, as in the VTK hammerhead."""
    V, F = sphere(2)
    a, b = F[0, 0], F[0, 1]  # edge a->b of face 0 = (a, b, c)
    c = F[0, 2]
    other = np.flatnonzero(((F == b) | (F == a)).sum(axis=1) == 2)
    other = [k for k in other if k != 0][0]  # the face (b, a, d) across the edge
    m = len(V)
    V2 = np.vstack([V, 0.5 * (V[a] + V[b])])
    F2 = np.vstack([np.delete(F, 0, axis=0), [[a, m, c], [m, b, c], [a, b, m]]])
    assert other != 0
    assert "degenerate" in " ".join(io_defects(V2, F2))
    r = P.prepare(V2, F2)
    step = step_named(r, "degenerate faces")
    assert step.changed and "1 zero-area faces removed" in step.summary
    assert_cfd_clean(r.V, r.F)
    assert r.hausdorff < 1e-12  # edge swaps and collapses along the crack: nothing moves
    assert abs(volume(r.V, r.F) - volume(V, F)) < 1e-12


def test_duplicates_and_internal_wall():
    """Two boxes sharing a face: the two copies of it are an internal wall and go; a
    repeated face and a face with a repeated vertex go too."""
    box = trimesh.creation.box(extents=(1.0, 1.0, 1.0))
    Va, Fa = np.asarray(box.vertices, float), np.asarray(box.faces, np.int64)
    Vb = Va * [-1.0, 1.0, 1.0] + [1.0, 0.0, 0.0]  # the mirror image in the plane x = 0.5
    Fb = Fa[:, ::-1] + len(Va)  # so the shared square has the same diagonal, wound back
    V = np.vstack([Va, Vb])
    F = np.vstack([Fa, Fb, Fa[:1], [[0, 0, 1]]])
    V, F, _ = P.weld(V, F)  # the shared square's corners become one
    r = P.prepare(V, F)
    s = step_named(r, "degenerate faces").summary
    assert "1 faces with a repeated vertex" in s and "1 duplicate faces" in s
    assert "4 faces in pairs wound against each other" in s  # the shared square, twice
    assert_cfd_clean(r.V, r.F)
    assert volume(r.V, r.F) == pytest.approx(2.0, rel=1e-12)


def test_inverted_shell_is_turned_outward():
    V, F = sphere()
    Fi = F[:, ::-1].copy()
    assert volume(V, Fi) < 0
    r = P.prepare(V, Fi)
    assert step_named(r, "orient outward").changed
    assert np.array_equal(r.V, V) and rotations_equal(r.F, F)  # flipped back exactly
    assert_cfd_clean(r.V, r.F)


def test_keeps_the_component_of_largest_volume():
    """The body is the largest volume, not the most faces: a finely meshed small part loses."""
    Vb, Fb = sphere(2, radius=1.0)
    Vt, Ft = sphere(4, radius=0.1, center=(3.0, 0.0, 0.0))  # 5120 faces, 1/1000 the volume
    Ve, Fe = sphere(1, radius=0.2, center=(0.0, 3.0, 0.0))
    V = np.vstack([Vt, Vb, Ve])
    F = np.vstack([Ft, Fb + len(Vt), Fe + len(Vt) + len(Vb)])
    r = P.prepare(V, F)
    step = step_named(r, "keep body")
    assert "largest of 3 components" in step.summary and len(step.details) == 2
    assert "5120 faces" in step.details[1] and "80 faces" in step.details[0]
    assert np.array_equal(r.V, Vb) and np.array_equal(r.F, Fb)
    assert_cfd_clean(r.V, r.F)
    with pytest.raises(MeshDefectError, match="3 separate components.*does not merge"):
        P.prepare(V, F, keep="all")


def test_holes_are_closed():
    V, F = sphere(4)
    C = V[F].mean(axis=1)
    drop = np.zeros(len(F), bool)
    for c in ([0, 0, 1.0], [1.0, 0, 0], [0, -1.0, 0]):
        drop[np.argsort(np.linalg.norm(C - c, axis=1))[:60]] = True
    Vh, Fh, _ = P.weld(V, F[~drop])
    assert any("open surface" in d for d in io_defects(Vh, Fh))
    r = P.prepare(Vh, Fh)
    step = step_named(r, "close holes")
    assert step.changed and "filled 3 holes" in step.summary
    assert_cfd_clean(r.V, r.F)
    # The patches stay near the sphere: its volume to 0.2 %, the surface within 2 % of R.
    assert volume(r.V, r.F) == pytest.approx(volume(V, F), rel=2e-3)
    assert hausdorff(V, F, r.V, r.F).distance < 0.02


def test_inconsistent_band_is_flipped_back():
    """A band of faces wound against the rest: flips alone make it consistent again."""
    V, F = sphere(3)
    Fi = F.copy()
    band = np.abs(V[F].mean(axis=1)[:, 2]) < 0.2
    Fi[band] = Fi[band][:, ::-1]
    assert any("inconsistent orientation" in d for d in io_defects(V, Fi))
    r = P.prepare(V, Fi)
    assert np.array_equal(r.V, V) and rotations_equal(r.F, F)
    assert_cfd_clean(r.V, r.F)


def klein_sphere():
    """A sphere with a tube through its inside joining two holes with a twist: closed,
    manifold, not orientable (and so self-intersecting), like the great white shark."""
    V, F = sphere(2)
    c = V[F].mean(axis=1)[:, 2]
    top, bottom = int(np.argmax(c)), int(np.argmin(c))
    (a, b, cc), (d, e, f) = F[top], F[bottom]
    rest = np.delete(F, [top, bottom], axis=0)
    hole1 = [(a, b), (b, cc), (cc, a)]
    for ring in ([d, e, f], [d, f, e]):
        for shift in range(3):
            r2 = ring[shift:] + ring[:shift]
            tube = []
            for k, (p, q) in enumerate(hole1):
                x, y = r2[k], r2[(k + 1) % 3]
                tube += [[p, q, y], [p, y, x]]
            Fk = np.vstack([rest, tube])
            if io_defects(V, Fk) and not any("open" in s or "non-manifold" in s
                                             for s in io_defects(V, Fk)):
                if any("not orientable" in n for n in repair_surface(V, Fk)[2]):
                    return V, Fk
    raise AssertionError("no twisted tube found")


def test_non_orientable_shell_is_cut_and_closed():
    V, F = klein_sphere()
    kinds = [d.kind for d in surface_defects(V, F)]
    assert "not orientable" in kinds
    r = P.prepare(V, F)
    assert "non-orientable" in step_named(r, "close holes").summary
    assert_cfd_clean(r.V, r.F)


def test_self_intersections_are_removed():
    """A spike: the north pole pushed through the south side of the sphere."""
    V, F = sphere(3)
    V2 = V.copy()
    top = int(np.argmax(V[:, 2]))
    V2[top] = [0.0, 0.0, -1.4]
    before, _ = count_self_intersections(V2, F)
    assert before > 0
    r = P.prepare(V2, F)
    step = step_named(r, "self-intersections")
    assert step.changed and f"{before} intersecting face pairs" in step.summary
    assert_cfd_clean(r.V, r.F)


def _libigl_counts(V, F):
    import igl.predicates

    P = np.asarray(igl.predicates.find_self_intersections(
        np.ascontiguousarray(V, float), np.ascontiguousarray(F, np.int64), False)[1],
        np.int64).reshape(-1, 2)
    P = np.unique(np.sort(P, axis=1), axis=0)
    shared = (F[P[:, 0]][:, :, None] == F[P[:, 1]][:, None, :]).any(axis=(1, 2))
    return len(P), int(shared.sum())


def test_input_check_counts_libigls_pairs(external):
    """`undulate check` and `prepare` count with the fast detector: libigl's count.

    The spiked sphere (a pole pushed through the far side) and the hammerhead as
    published (wound inward, with slivers and crossing faces).
    """
    spiked, Fp = sphere(3)
    spiked[int(np.argmax(spiked[:, 2]))] = [0.0, 0.0, -1.4]
    shark, Fs = load_mesh(external / "vtk_shark.ply")
    for V, F in ((spiked, Fp), (shark, np.asarray(Fs))):
        want = _libigl_counts(V, F)
        assert want[0] > 0
        assert count_self_intersections(V, F) == want


def test_resample_refines_and_decimates_on_the_same_shape():
    V, F = sphere(1)  # 80 faces
    V1, F1, step = P.resample(V, F, 2000)
    assert len(F1) == 2000 and "refined" in step.summary
    assert_cfd_clean(V1, F1)
    # Refining a polyhedron must not move it: every new point lies on the old surface.
    assert hausdorff(V, F, V1, F1).distance < 1e-3
    assert volume(V1, F1) == pytest.approx(volume(V, F), rel=1e-4)
    V2, F2, step = P.resample(*sphere(4), 500)
    assert 490 <= len(F2) <= 500 and "decimated" in step.summary
    assert_cfd_clean(V2, F2)
    # Inscribed polyhedron of 500 faces: volume within 2 % of the sphere's 4/3 pi.
    assert volume(V2, F2) == pytest.approx(4 / 3 * np.pi, rel=0.02)
    Vs, Fs = sphere(2)
    V3, F3, step = P.resample(Vs, Fs, len(Fs))
    assert V3 is Vs and F3 is Fs and not step.changed


def test_prepare_faces_and_transform_hook():
    V, F = sphere(2)
    calls = []

    def scale_by_two(V, F):
        calls.append(len(F))
        return 2 * V, F, [P.Step("transform", True, "scaled by 2")]

    r = P.prepare(V, F, faces=100, transform=scale_by_two)
    assert calls == [len(F)]
    assert [s.name for s in r.steps][-2:] == ["transform", "resample"]
    assert len(r.F) <= 100 and r.clean
    assert np.ptp(r.V[:, 0]) == pytest.approx(4.0, rel=0.05)


def test_defect_message_suggests_only_fixes_that_work():
    V, F = sphere(2)
    inward = surface_defects(V, F[:, ::-1])
    assert [d.kind for d in inward] == ["inward"]
    assert "use --repair" in defect_message(inward, path="a.stl")
    Fh = F[5:]
    msg = defect_message(surface_defects(V, Fh), path="a.stl")
    assert "open surface" in msg and "undulate prepare a.stl" in msg and "--repair" not in msg
    Vn = V.copy()
    Vn[0] = np.nan
    msg = defect_message(surface_defects(Vn, F), path="a.stl")
    assert "non-finite" in msg and "fix the export" in msg and "prepare" not in msg


# ------------------------------------------------------------------------- orientation


def fish(n_u=60, n_v=32):
    """A fish-like closed body along +x (head at x = 0), back at +z: thick head, thin
    tail, laterally compressed, a dorsal fin on the back."""
    u = np.linspace(0, 1, n_u)[1:-1]
    v = np.linspace(0, 2 * np.pi, n_v, endpoint=False)
    U, T = np.meshgrid(u, v, indexing="ij")
    r = 0.12 * np.sqrt(U) * (1 - U) ** 0.8
    fin = 0.08 * np.exp(-((U - 0.4) / 0.08) ** 2) * np.clip(np.cos(T), 0, None) ** 8
    Y = 0.7 * r * np.sin(T)
    Z = (r + fin) * np.cos(T)
    V = np.vstack([[0, 0, 0], np.stack([U, Y, Z], -1).reshape(-1, 3), [1, 0, 0]])
    idx = 1 + np.arange(len(u) * n_v).reshape(len(u), n_v)
    nxt = np.roll(idx, -1, axis=1)
    quads_a = np.stack([idx[:-1], idx[1:], nxt[1:]], -1).reshape(-1, 3)
    quads_b = np.stack([idx[:-1], nxt[1:], nxt[:-1]], -1).reshape(-1, 3)
    head = np.stack([np.zeros(n_v, int), idx[0], nxt[0]], -1)
    tail = np.stack([np.full(n_v, len(V) - 1), nxt[-1], idx[-1]], -1)
    F = np.vstack([head, quads_a, quads_b, tail])
    return repair_surface(V, F)[:2]  # consistent outward winding


AXIS_MAPS = [("+x", "+z"), ("-z", "+y"), ("+y", "-x"), ("-x", "-y"), ("+z", "+x")]


@pytest.mark.parametrize("axial,dorsal", AXIS_MAPS)
def test_orientation_of_a_generated_fish_in_any_axes(axial, dorsal):
    V, F = fish()
    assert_cfd_clean(V, F)
    # Put body x along `axial` and body z along `dorsal` in the file's frame.
    e = {"x": 0, "y": 1, "z": 2}
    ex = np.zeros(3)
    ex[e[axial[1]]] = 1 if axial[0] == "+" else -1
    ez = np.zeros(3)
    ez[e[dorsal[1]]] = 1 if dorsal[0] == "+" else -1
    R = np.vstack([ex, np.cross(ez, ex), ez])  # rows: file vectors of body x, y, z
    W = V @ R
    g = guess_orientation(W, F, kind="fish")
    assert (g.axial, g.dorsal) == (axial, dorsal) and g.confident, g.summary()
    assert check_orientation(W, F, axial, dorsal, guess=g) == ()
    # Wrong axes are warned about with the suggestion.
    other = next(a for a in ("+x", "+y", "+z") if a[1] not in (axial[1], dorsal[1]))
    warn = check_orientation(W, F, other, axial, guess=g)
    assert len(warn) == 1 and f"axial = {axial!r}, dorsal = {dorsal!r}" in warn[0]
    assert "less than a tenth" in warn[0] or "not the longest extent" in warn[0]
    flipped = ("-" if axial[0] == "+" else "+") + axial[1]
    warn = check_orientation(W, F, flipped, dorsal, guess=g)
    assert len(warn) == 1 and "contradict the geometry" in warn[0]


def test_axial_across_a_thin_body_warns_less_than_a_tenth():
    V, F = fish()  # 1 long, 0.06 wide (y)
    warn = check_orientation(V, F, "+y", "+z")
    assert any("less than a tenth as long as it is wide" in w for w in warn)


def test_orientation_of_the_built_in_swimmer():
    V, F = load_mesh(SWIMMER)
    g = guess_orientation(V, F, kind="human")
    assert (g.axial, g.dorsal) == ("-z", "+y")  # the landmarks file's axes


def test_orientation_of_the_vtk_hammerhead(external):
    V, F = load_mesh(external / "vtk_shark.ply")
    g = guess_orientation(V, F, kind="fish")
    assert (g.axial, g.dorsal) == ("+x", "+y") and g.confident


def test_sample_surface_is_uniform_by_area():
    """Two triangles of areas 1 and 3: a quarter of the samples on the first."""
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 2, 0], [10, 0, 0], [13, 0, 0], [10, 2, 0]], float)
    F = np.array([[0, 1, 2], [3, 4, 5]])
    S = sample_surface(V, F, 40000, seed=3)
    share = (S[:, 0] < 5).mean()
    assert share == pytest.approx(0.25, abs=0.01)  # binomial sd 0.002
    # and inside the triangles: barycentric coordinates in [0, 1]
    a = S[S[:, 0] < 5]
    assert (a[:, 0] >= 0).all() and (a[:, 1] >= 0).all()
    assert (a[:, 0] + a[:, 1] / 2 <= 1 + 1e-12).all()


def _coarse_spike():
    """An 80-face sphere with its north pole pushed through the south side: few faces, each
    large, so that removing the intersecting ones with a neighbourhood takes most of it."""
    V, F = sphere(1)
    V = V.copy()
    V[int(np.argmax(V[:, 2]))] = [0.0, 0.0, -1.4]
    return V, F


def test_refine_coarse_only_when_coarse_and_intersecting():
    V, F = sphere(1)
    V1, F1, step = P.refine_coarse(V, F)  # coarse, but nothing to repair
    assert V1 is V and F1 is F and not step.changed
    Vs, Fs = _coarse_spike()
    V2, F2, step = P.refine_coarse(Vs, Fs, below=100)
    assert step.changed and len(F2) == 320 and "80 faces" in step.summary
    # split at edge midpoints: the same polyhedron (volume, intersections kept)
    assert volume(V2, F2) == pytest.approx(volume(Vs, Fs), rel=1e-12)
    assert count_self_intersections(V2, F2)[0] > 0
    V3, F3, step = P.refine_coarse(Vs, Fs, below=50)  # fine enough already
    assert F3 is Fs and not step.changed


def test_coarse_self_intersecting_mesh_is_refined_then_repaired(monkeypatch):
    # A sphere is compact, so the resurfacing grid would take all RESURFACE_SAMPLES (4 M
    # signed distances, a minute); what is tested here is the order of the steps and a clean
    # result, which 60³ samples give as well.
    monkeypatch.setattr(repair_module, "RESURFACE_SAMPLES", 60 ** 3)
    Vs, Fs = _coarse_spike()
    r = P.prepare(Vs, Fs)
    step = step_named(r, "refine")
    assert step.changed and len(r.F) >= 0.5 * P.REFINE_BELOW
    assert [s.name for s in r.steps][3:6] == ["close holes", "refine", "self-intersections"]
    assert_cfd_clean(r.V, r.F)
