"""``undulate prepare`` on the command line: what it prints, writes and refuses."""

import re
from pathlib import Path

import numpy as np
import pytest
import trimesh

from undulate.body import straighten as S
from undulate.body.orientation import guess_orientation
from undulate.cli import main
from undulate.errors import MeshDefectError
from undulate.mesh.io.formats import read_surface
from undulate.mesh.io.stl import deduplicate, read_stl, write_stl
from undulate.mesh.repair.verdict import surface_defects

BLUB = Path(__file__).resolve().parents[2] / "examples" / "blub" / "blub_fish.obj"


def fish_in(tmp_path, name="fish.stl", defects=True):
    """A fish-like body with its nose at +z and back at +y (Blub's axes), 2.0 long, with
    the hammerhead's defects: wound inward, plus a separate small piece (an eye)."""
    u = np.linspace(0, 1, 40)[1:-1]
    v = np.linspace(0, 2 * np.pi, 24, endpoint=False)
    U, T = np.meshgrid(u, v, indexing="ij")
    r = 0.24 * np.sqrt(U) * (1 - U) ** 0.8
    fin = 0.16 * np.exp(-((U - 0.4) / 0.08) ** 2) * np.clip(np.cos(T), 0, None) ** 8
    x, y, z = 2 * U, 0.7 * r * np.sin(T), (r + fin) * np.cos(T)
    V = np.vstack([[0, 0, 0], np.stack([x, y, z], -1).reshape(-1, 3), [2, 0, 0]])
    idx = 1 + np.arange(len(u) * len(v)).reshape(len(u), len(v))
    nxt = np.roll(idx, -1, axis=1)
    F = np.vstack([np.stack([np.zeros(len(v), int), idx[0], nxt[0]], -1),
                   np.stack([idx[:-1], idx[1:], nxt[1:]], -1).reshape(-1, 3),
                   np.stack([idx[:-1], nxt[1:], nxt[:-1]], -1).reshape(-1, 3),
                   np.stack([np.full(len(v), len(V) - 1), nxt[-1], idx[-1]], -1)])
    from undulate.mesh.repair.repair import repair_surface

    V, F = repair_surface(V, F)[:2]
    # body x -> file -z (nose at +z), body z (back) -> file +y, body y -> file -x (a
    # rotation: the winding stays outward)
    W = np.stack([-V[:, 1], V[:, 2], -V[:, 0]], 1)
    if defects:
        eye = trimesh.creation.icosphere(1, radius=0.01)
        W = np.vstack([W, np.asarray(eye.vertices) + [0.3, 0.3, -0.2]])  # a loose part
        F = np.vstack([F[:, ::-1], np.asarray(eye.faces) + len(V)])
    return write_stl(tmp_path / name, W, F)


def prepare(*argv, capsys):
    code = main(["prepare", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_prepare_repairs_orients_and_writes_a_clean_body(tmp_path, capsys):
    src = fish_in(tmp_path)
    V0, F0 = deduplicate(read_stl(src).triangles)
    assert {d.kind for d in surface_defects(V0, F0)} == {"components", "inward"}
    out = tmp_path / "fixed.stl"
    code, text, err = prepare(src, "--out", out, "--unit", "0.2", capsys=capsys)
    assert code == 0, err
    assert "found: 2 separate components" in text and "found: inward orientation" in text
    assert "keep body: kept the largest of 2 components" in text
    assert "orient outward: flipped" in text
    assert "orientation: found from the shape: axial = '-z', dorsal = '+y'" in text
    assert "body frame: input -z -> x (head to tail), +y -> z (back), scaled by 0.2" in text
    assert "body length: 0.4 m" in text and "CFD-clean: yes" in text
    V, F = deduplicate(read_stl(out).triangles)
    assert surface_defects(V, F) == ()
    # In the body frame, in metres: 2.0 model units * 0.2 m = 0.40 m along +x, nose at x=0,
    # the dorsal fin at +z.
    assert np.ptp(V[:, 0]) == pytest.approx(0.4, rel=1e-6)
    g = guess_orientation(V, F)
    assert (g.axial, g.dorsal) == ("+x", "+z")


def test_clean_mesh_in_the_body_frame_is_written_unchanged(tmp_path, capsys):
    src = fish_in(tmp_path, defects=False)
    V0, F0 = deduplicate(read_stl(src).triangles)
    moved = write_stl(tmp_path / "body.stl", np.stack([-V0[:, 2], -V0[:, 0], V0[:, 1]], 1), F0)
    Vb, Fb = deduplicate(read_stl(moved).triangles)
    out = tmp_path / "same.stl"
    code, text, _ = prepare(moved, "--out", out, capsys=capsys)
    assert code == 0 and "found: no defects" in text
    assert "body frame: already x head -> tail, z back" in text
    assert "model units (give --unit or --length for metres)" in text
    V, F = deduplicate(read_stl(out).triangles)
    assert np.array_equal(V, Vb) and np.array_equal(F, Fb)


def test_given_axes_that_contradict_the_shape_are_warned(tmp_path, capsys):
    src = fish_in(tmp_path, defects=False)
    code, text, _ = prepare(src, "--out", tmp_path / "o.stl", "--axial", "+x", "--dorsal",
                            "+y", capsys=capsys)
    assert code == 0
    assert re.search(r"warning: mesh.axial = '\+x'.*less than a tenth.*suggests axial = '-z', "
                     r"dorsal = '\+y'", text)


def test_faces_refines_a_coarse_fish(tmp_path, capsys):
    if not BLUB.is_file():
        pytest.skip("examples/blub not present")
    coarse = tmp_path / "coarse.stl"
    # Blub's plane of symmetry is undecided from its shape (its tail is posed bent
    # sideways): its axes are given, as in examples/blub.toml
    code, _, err = prepare(BLUB, "--out", coarse, "--faces", "150", "--axial", "-z",
                           "--dorsal", "+y", capsys=capsys)
    assert code == 0, err
    fine = tmp_path / "fine.stl"
    code, text, err = prepare(coarse, "--out", fine, "--faces", "3000", "--axial", "+x",
                              "--dorsal", "+z", capsys=capsys)
    assert code == 0, err
    m = re.search(r"resample: 150 -> 3000 faces \(refined.*volume ([-+.\d]+) %, Hausdorff "
                  r"distance ([\d.e+-]+) \(input to output\) and ([\d.e+-]+)", text)
    assert m, text
    assert abs(float(m.group(1))) < 0.01 and float(m.group(2)) < 1e-3
    V, F = deduplicate(read_stl(fine).triangles)
    assert len(F) == 3000 and surface_defects(V, F) == ()


def test_faces_without_meshlab_is_refused_before_the_mesh_is_read(tmp_path, capsys, monkeypatch):
    # pymeshlab is an extra (prepare): without it --faces stops at once with the command
    # that installs it, before the mesh (here a file that does not exist) is looked at
    import sys

    from undulate.commands.prepare import MESHLAB_HINT, have_meshlab

    monkeypatch.setitem(sys.modules, "pymeshlab", None)  # import pymeshlab raises ImportError
    assert not have_meshlab()
    missing = tmp_path / "nowhere.stl"
    code, text, err = prepare(missing, "--out", tmp_path / "o.stl", "--faces", "500",
                              capsys=capsys)
    assert code == MeshDefectError.exit_code and text == ""
    assert err.count("\n") == 1 and "--faces" in err and MESHLAB_HINT in err
    assert "nowhere.stl" not in err and not (tmp_path / "o.stl").exists()
    src = fish_in(tmp_path)  # and without --faces prepare needs no MeshLab
    code, _, err = prepare(src, "--out", tmp_path / "o.stl", capsys=capsys)
    assert code == 0, err


def test_keep_all_refuses_several_components_and_nothing_is_written(tmp_path, capsys):
    src = fish_in(tmp_path)
    out = tmp_path / "no.stl"
    code, _, err = prepare(src, "--out", out, "--keep", "all", capsys=capsys)
    assert code == MeshDefectError.exit_code
    assert "2 separate components" in err and "does not merge" in err
    assert not out.exists()


@pytest.mark.parametrize("argv,match", [
    (["--axial", "+x"], "both --axial and --dorsal"),
    (["--faces", "2"], "at least 4"),
    (["--faces", "1000000000000"], "at most 5,000,000"),  # the memory of the resampling
])
def test_refusals(tmp_path, capsys, argv, match):
    src = fish_in(tmp_path)
    code, _, err = prepare(src, "--out", tmp_path / "o.stl", *argv, capsys=capsys)
    assert code == MeshDefectError.exit_code and match in err


def test_straighten_unbends_a_bent_fish(tmp_path, capsys):
    """The fish bent sideways along a circular arc (length kept): --straighten brings its
    length back and leaves it straight (the midline's lateral spread shrinks)."""
    src = fish_in(tmp_path, defects=False)
    V0, F0 = deduplicate(read_stl(src).triangles)
    x, y = -V0[:, 2], -V0[:, 0]  # body x (head -> tail) and y of the file's axes
    R = 2.0  # bend radius: the 2.0 long body spans 57 degrees
    th = x / R
    xb, yb = (R - y) * np.sin(th), R - (R - y) * np.cos(th)
    bent = write_stl(tmp_path / "bent.stl", np.stack([-yb, V0[:, 1], -xb], 1), F0)
    out = tmp_path / "straight.stl"
    code, text, err = prepare(bent, "--out", out, "--axial", "-z", "--dorsal", "+y",
                              "--straighten", capsys=capsys)
    assert code == 0, err
    assert "straighten:" in text
    V, F = deduplicate(read_stl(out).triangles)
    assert np.ptp(V[:, 0]) == pytest.approx(2.0, rel=0.02)
    assert np.ptp(V[:, 1]) < 0.5 * np.ptp(yb)


def test_out_must_be_a_new_stl(tmp_path, capsys):
    src = fish_in(tmp_path)
    code, _, err = prepare(src, "--out", tmp_path / "o.obj", capsys=capsys)
    assert code == 9 and ".stl" in err
    code, _, err = prepare(src, "--out", src, capsys=capsys)
    assert code == 9 and "overwrite" in err


def test_every_format_prepare_reads_runs_as_a_fish(tmp_path, capsys):
    """The prepared body saved as VTP, OFF and GLB runs with `undulate run` (2 frames)."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray

    src = fish_in(tmp_path)
    fixed = tmp_path / "fixed.stl"
    assert prepare(src, "--out", fixed, "--unit", "0.2", capsys=capsys)[0] == 0
    V, F = deduplicate(read_stl(fixed).triangles)
    tm = trimesh.Trimesh(V, F, process=False)
    tm.export(tmp_path / "fish.off")
    tm.export(tmp_path / "fish.glb")
    pd = vtk.vtkPolyData()
    pts = vtk.vtkPoints()
    pts.SetData(numpy_to_vtk(V, deep=True))
    pd.SetPoints(pts)
    cells = vtk.vtkCellArray()
    cells.SetData(numpy_to_vtkIdTypeArray(np.arange(0, 3 * len(F) + 1, 3).astype(np.int64)),
                  numpy_to_vtkIdTypeArray(F.ravel().astype(np.int64)))
    pd.SetPolys(cells)
    w = vtk.vtkXMLPolyDataWriter()
    w.SetInputData(pd)
    w.SetFileName(str(tmp_path / "fish.vtp"))
    w.Write()
    for name in ("fish.vtp", "fish.off", "fish.glb"):
        s = read_surface(tmp_path / name)
        assert len(s.F) == len(F)
        cfg = tmp_path / f"{name}.toml"
        cfg.write_text(f'[mesh]\npath = "{name}"\n[body]\nkind = "fish"\n')
        code = main(["run", str(cfg), "--frames", "2", "--out", str(tmp_path / f"out_{name}")])
        text = capsys.readouterr()
        assert code in (0, 10), text.err
        # the run says the length it ended up with: prepare wrote metres (--unit 0.2)
        assert "body length: 0.4 m (mesh.unit not given: the file is taken to be in metres)" \
            in text.out
        assert (tmp_path / f"out_{name}" / "frames" / "frame_0001.stl").is_file()


# ------------------------------------------------------------------ the record, the length
def run_body(cfg_mesh: dict, body=None):
    from undulate.body.build import read_body
    from undulate.config import validate

    return read_body(validate({"mesh": cfg_mesh, "body": {"kind": "fish", **(body or {})}}))


def test_prepare_writes_its_record_and_preview_and_a_run_does_not_guess(tmp_path, capsys,
                                                                        monkeypatch):
    from undulate.body.prepared import file_sha256, read_record
    from undulate.outputs.figures.preview import PREVIEW_DPI, PREVIEW_SIZE

    src = fish_in(tmp_path)
    out = tmp_path / "fish_b.stl"
    code, text, err = prepare(src, "--out", out, "--length", "0.5", capsys=capsys)
    assert code == 0, err
    assert "length: scaled by 0.25 to a nose-to-tail length of 0.5 m" in text
    assert "body length: 0.5 m (x extent of the written surface; --length 0.5)" in text
    assert "its record fish_b.undulate.json" in text and "the preview fish_b.png" in text
    rec = read_record(out)
    assert rec is not None and rec.source == str(src) and rec.source_sha256 == file_sha256(src)
    assert (rec.axial, rec.dorsal, rec.frame_from, rec.metres) == ("-z", "+y", "shape", True)
    assert rec.unit == pytest.approx(0.25) and rec.length == pytest.approx(0.5, rel=1e-6)
    assert np.allclose(rec.R, [[0, 0, -1], [-1, 0, 0], [0, 1, 0]])
    from matplotlib.image import imread
    img = imread(tmp_path / "fish_b.png")
    assert img.shape[:2] == (round(PREVIEW_SIZE[1] * PREVIEW_DPI),
                             round(PREVIEW_SIZE[0] * PREVIEW_DPI))
    assert img[..., :3].std() > 0.05 and not list(tmp_path.glob(".*.tmp"))
    # a run on the prepared file reads the record: no guess, the record's unit and length
    import undulate.body.build as bb

    def no_guess(*a, **kw):
        raise AssertionError("the orientation was guessed again")

    monkeypatch.setattr(bb, "guess_orientation", no_guess)
    body = run_body({"path": str(out)})
    L = body.landmarks["tail"][0] - body.landmarks["nose"][0]
    assert L == pytest.approx(0.5, rel=1e-6)
    assert any("not guessed" in n for n in body.notes)
    assert "as prepared, --length 0.5" in body.length_from
    assert run_body({"path": str(out), "axial": "+x", "dorsal": "+z", "unit": "m"}).frame.scale == 1


def test_a_run_refuses_axes_or_a_unit_that_contradict_the_record(tmp_path, capsys):
    from undulate.errors import ConfigError

    src = fish_in(tmp_path)
    out = tmp_path / "p.stl"
    assert prepare(src, "--out", out, "--unit", "0.2", capsys=capsys)[0] == 0
    with pytest.raises(ConfigError, match=r"mesh.axial = '-z' conflicts with p.undulate.json"):
        run_body({"path": str(out), "axial": "-z", "dorsal": "+y"})
    with pytest.raises(ConfigError, match=r"mesh.unit = 'mm' conflicts with p.undulate.json"):
        run_body({"path": str(out), "unit": "mm"})


def test_a_changed_stl_loses_its_record_with_a_warning(tmp_path, capsys):
    src = fish_in(tmp_path)
    out = tmp_path / "p.stl"
    assert prepare(src, "--out", out, "--unit", "0.2", capsys=capsys)[0] == 0
    V, F = deduplicate(read_stl(out).triangles)
    write_stl(out, V * 1.5, F)  # edited after prepare
    body = run_body({"path": str(out), "axial": "+x", "dorsal": "+z"})
    assert any(n.startswith("warning:") and "SHA-256 differs" in n for n in body.notes)
    assert "mesh.unit not given" in body.length_from


def test_length_and_a_unit_that_disagree_are_refused(tmp_path, capsys):
    src = fish_in(tmp_path, defects=False)
    code, _, err = prepare(src, "--out", tmp_path / "o.stl", "--unit", "0.2", "--length", "1.0",
                           capsys=capsys)
    assert code == 5 and "--length 1 and --unit 0.2 scale the body two ways" in err
    assert not (tmp_path / "o.stl").exists()
    code, text, _ = prepare(src, "--out", tmp_path / "o.stl", "--unit", "0.2", "--length", "0.4",
                            capsys=capsys)
    assert code == 0 and "--length 0.4, as --unit 0.2 gives" in text


def test_prepare_on_a_prepared_file_reads_its_record(tmp_path, capsys, monkeypatch):
    import undulate.commands.prepare as cp

    src = fish_in(tmp_path)
    once = tmp_path / "once.stl"
    assert prepare(src, "--out", once, "--length", "0.5", capsys=capsys)[0] == 0
    monkeypatch.setattr(cp, "guess_orientation", lambda *a, **kw: 1 / 0)
    code, text, err = prepare(once, "--out", tmp_path / "twice.stl", capsys=capsys)
    assert code == 0, err
    assert "orientation: read from once.undulate.json" in text
    assert "body length: 0.5 m" in text


def _bent_fish(tmp_path):
    """The fish of :func:`fish_in` bent sideways along an arc of radius 2 (57°), with the
    arc it follows as a skeleton file in the file's coordinates, nose to tail."""
    src = fish_in(tmp_path, defects=False)
    V0, F0 = deduplicate(read_stl(src).triangles)
    x, y = -V0[:, 2], -V0[:, 0]
    R = 2.0
    th = x / R
    xb, yb = (R - y) * np.sin(th), R - (R - y) * np.cos(th)
    bent = write_stl(tmp_path / "bent.stl", np.stack([-yb, V0[:, 1], -xb], 1), F0)
    t = np.linspace(0.0, 2.0 / R, 30)
    sk = tmp_path / "spine.txt"
    sk.write_text("# x y z, nose to tail\n" + "\n".join(
        f"{-(R - R * np.cos(a)):.9f} 0 {-R * np.sin(a):.9f}" for a in t) + "\n")
    return bent, sk


def test_skeleton_file_straightens_along_it(tmp_path, capsys):
    bent, sk = _bent_fish(tmp_path)
    out = tmp_path / "straight.stl"
    code, text, err = prepare(bent, "--out", out, "--axial", "-z", "--dorsal", "+y",
                              "--skeleton", sk, capsys=capsys)  # implies --straighten
    assert code == 0, err
    assert "midline from the skeleton given" in text
    V, _ = deduplicate(read_stl(out).triangles)
    assert np.ptp(V[:, 0]) == pytest.approx(2.0, rel=0.01)
    assert np.ptp(V[:, 1]) < 0.3


def test_an_arched_fish_is_straightened_without_being_asked(tmp_path, capsys):
    # The fish bent along an arc of radius 2 (0.17 L from its chord): prepare measures the
    # arch, straightens it as --straighten would (length 2.0 back within 1 %), and says
    # so; --no-straighten keeps it as modelled (its chord, 1.92, for its length).
    bent, _ = _bent_fish(tmp_path)
    out = tmp_path / "straight.stl"
    code, text, err = prepare(bent, "--out", out, "--axial", "-z", "--dorsal", "+y",
                              capsys=capsys)
    assert code == 0, err
    line = next(s for s in text.splitlines() if s.startswith("straighten:"))
    assert "arched: the backbone departs 0.1" in line and "no folds" in line
    V, _ = deduplicate(read_stl(out).triangles)
    assert np.ptp(V[:, 0]) == pytest.approx(2.0, rel=0.01) and np.ptp(V[:, 1]) < 0.3
    kept = tmp_path / "kept.stl"
    code, text, err = prepare(bent, "--out", kept, "--axial", "-z", "--dorsal", "+y",
                              "--no-straighten", capsys=capsys)
    assert code == 0, err
    assert "straighten:" not in text
    V, _ = deduplicate(read_stl(kept).triangles)
    assert np.ptp(V[:, 0]) < 1.95 and np.ptp(V[:, 1]) > 0.3
    straight = fish_in(tmp_path, name="straight_in.stl", defects=False)
    code, text, err = prepare(straight, "--out", tmp_path / "s.stl", capsys=capsys)
    assert code == 0, err
    assert "straighten: not needed" in text


def test_an_arched_fish_that_cannot_be_straightened_is_kept_with_a_warning(tmp_path, capsys,
                                                                           monkeypatch):
    # Refused, or straightened into a surface that crosses itself: the body as modelled,
    # exit 0, a warning that names the ways forward.
    import undulate.commands.prepare as P

    bent, _ = _bent_fish(tmp_path)

    def refuse(V, F, **kw):
        raise MeshDefectError("straightening from cross-sections failed: test")

    def prepared_with(straighten, name):
        monkeypatch.setattr(P, "STRAIGHTEN", straighten)
        code, text, err = prepare(bent, "--out", tmp_path / name, "--axial", "-z",
                                  "--dorsal", "+y", capsys=capsys)
        assert code == 0, err
        return text, deduplicate(read_stl(tmp_path / name).triangles)

    text, (V, _) = prepared_with(refuse, "a.stl")
    assert "warning: kept as modelled, for straightening from cross-sections failed" in text
    assert "--no-straighten" in text
    assert np.ptp(V[:, 0]) < 1.95  # not straightened
    real = S.straighten_mesh

    def crossing(V, F, **kw):  # a clean report, and the tail folded through the body
        U, F, report = real(V, F, **kw)
        U = U.copy()
        tail = U[:, 0] > 0.6 * U[:, 0].max()
        U[tail, 1] = -U[tail, 1] + 0.05
        return U, F, report

    text, (V, F) = prepared_with(crossing, "b.stl")
    assert "prepared again as modelled" in text
    assert np.ptp(V[:, 0]) < 1.95 and not surface_defects(V, F)


def test_bad_skeleton_file_is_refused_naming_it(tmp_path, capsys):
    bent, sk = _bent_fish(tmp_path)
    out = tmp_path / "straight.stl"
    sk.write_text("0 0 0\n1 1 1\n")
    code, _, err = prepare(bent, "--out", out, "--skeleton", sk, capsys=capsys)
    assert code == 5 and str(sk) in err and "at least 4" in err
    assert err.count("\n") == 1 and not out.exists()
    far = tmp_path / "far.txt"  # in millimetres, while the mesh is in metres
    far.write_text("\n".join(f"0 0 {-1000 * k}" for k in range(5)))
    code, _, err = prepare(bent, "--out", out, "--axial", "-z", "--dorsal", "+y",
                           "--skeleton", far, capsys=capsys)
    assert code == 5 and str(far) in err and "does not lie along the body" in err
    assert err.count("\n") == 1 and not out.exists()


def test_a_tilted_body_is_rotated_onto_its_own_axes(tmp_path, capsys):
    # The fish turned 12° about a skew axis: prepare rotates it by the unsnapped frame
    # (not the nearest input axes) and says by how much; the written body lies on x, z.
    from scipy.spatial.transform import Rotation

    V0, F0 = deduplicate(read_stl(fish_in(tmp_path, defects=False)).triangles)
    R = Rotation.from_rotvec(np.radians(12.0) * np.array([0.6, 0.0, 0.8])).as_matrix()
    src = write_stl(tmp_path / "tilted.stl", V0 @ R.T, F0)
    code, text, err = prepare(src, "--out", tmp_path / "o.stl", capsys=capsys)
    assert code == 0, err
    m = re.search(r"body frame: rotated ([\d.]+)° beyond the input axes", text)
    assert m and abs(float(m.group(1)) - 12.0) < 3.0, text
    V, F = deduplicate(read_stl(tmp_path / "o.stl").triangles)
    g = guess_orientation(V, F)
    assert (g.axial, g.dorsal) == ("+x", "+z") and max(g.axial_off, g.dorsal_off) < 1.0


def test_a_tilted_body_with_its_axes_given_is_rotated_onto_its_own(tmp_path, capsys):
    # The same 12° tilt with --axial and --dorsal given: the axes name the directions and
    # their senses, the body's own lines near them are taken (a bent model 18.8° off its
    # file axis, SGI's fish, ran its tail across the tilt); an axis given along another
    # line of the body (here the back for the body axis) is not turned onto anything.
    from scipy.spatial.transform import Rotation

    V0, F0 = deduplicate(read_stl(fish_in(tmp_path, defects=False)).triangles)
    g0 = guess_orientation(V0, F0)
    R = Rotation.from_rotvec(np.radians(12.0) * np.array([0.6, 0.0, 0.8])).as_matrix()
    src = write_stl(tmp_path / "tilted.stl", V0 @ R.T, F0)
    code, text, err = prepare(src, "--out", tmp_path / "o.stl", "--axial", g0.axial,
                              "--dorsal", g0.dorsal, capsys=capsys)
    assert code == 0, err
    m = re.search(r"body frame: rotated ([\d.]+)° beyond the axes given onto the body's own",
                  text)
    assert m and abs(float(m.group(1)) - 12.0) < 3.0, text
    V, F = deduplicate(read_stl(tmp_path / "o.stl").triangles)
    g = guess_orientation(V, F)
    assert (g.axial, g.dorsal) == ("+x", "+z") and max(g.axial_off, g.dorsal_off) < 1.0
    code, text, err = prepare(src, "--out", tmp_path / "p.stl", "--axial", g0.dorsal,
                              "--dorsal", g0.axial, capsys=capsys)
    assert "rotated" not in text and "warning" in text, text


def test_a_slightly_bent_tilted_body_is_rotated_onto_its_own_axes(tmp_path, capsys):
    # Bent 1 % of its length sideways (below the straightening's bound, so not
    # straightened) and turned 30° about its back: the guess calls it bent, and a bent
    # body was left unrotated, its length then measured across the tilt (a public tuna
    # 39° off ran with its tail 0.99 m to the side: 84 folds).
    from scipy.spatial.transform import Rotation

    V0, F0 = deduplicate(read_stl(fish_in(tmp_path, defects=False)).triangles)
    t = (V0[:, 2] - V0[:, 2].min()) / np.ptp(V0[:, 2])
    V0[:, 0] += 0.01 * np.ptp(V0[:, 2]) * 4 * t * (1 - t)
    R = Rotation.from_rotvec(np.radians(30.0) * np.array([0.0, 1.0, 0.0])).as_matrix()
    src = write_stl(tmp_path / "tilted.stl", V0 @ R.T, F0)
    assert guess_orientation(V0 @ R.T, F0).bent
    code, text, err = prepare(src, "--out", tmp_path / "o.stl", "--length", "2",
                              capsys=capsys)
    assert code == 0, err
    m = re.search(r"body frame: rotated ([\d.]+)° beyond the input axes", text)
    assert m and abs(float(m.group(1)) - 30.0) < 2.0, text
    assert "straighten: not needed" in text
    V, F = deduplicate(read_stl(tmp_path / "o.stl").triangles)
    g = guess_orientation(V, F)
    assert (g.axial, g.dorsal) == ("+x", "+z") and max(g.axial_off, g.dorsal_off) < 1.0
    assert np.ptp(V[:, 0]) == pytest.approx(2.0, rel=1e-9)


def test_an_undecided_axis_is_refused_with_its_candidates(tmp_path, capsys):
    # The built-in trout is top-bottom symmetric: its back is undecided, prepare refuses
    # (nothing written) and names the axis, the candidates and the options.
    from undulate.body.trout import trout_mesh

    src = write_stl(tmp_path / "trout.stl", *trout_mesh(triangles=2000))
    code, _, err = prepare(src, "--out", tmp_path / "o.stl", capsys=capsys)
    lines = err.strip().splitlines()
    assert code == 5 and len(lines) == 1, err
    assert "trout.stl: the shape does not decide the dorsal axis" in lines[0]
    assert "give --dorsal +z or -z" in lines[0] and not (tmp_path / "o.stl").exists()


# ------------------------------------------------------------------ files beside --out
def test_files_beside_out_replace_only_what_prepare_wrote(tmp_path, capsys):
    from undulate.body.prepared import is_record
    from undulate.outputs.figures.preview import is_preview

    src = fish_in(tmp_path, defects=False)
    out = tmp_path / "fish_b.stl"
    photo = tmp_path / "fish_b.png"
    photo.write_bytes(b"\x89PNG\r\n\x1a\n" + b"\0" * 64)  # a user's own picture
    code, _, err = prepare(src, "--out", out, "--axial", "-z", "--dorsal", "+y", capsys=capsys)
    assert code == 9 and err.count("\n") == 1 and "fish_b.png" in err and "not one it wrote" in err
    assert photo.read_bytes()[8:] == b"\0" * 64 and not out.exists()
    photo.unlink()
    notes = tmp_path / "fish_b.undulate.json"
    notes.write_text('{"mine": true}\n')  # not a record of prepare's
    code, _, err = prepare(src, "--out", out, "--axial", "-z", "--dorsal", "+y", capsys=capsys)
    assert code == 9 and "fish_b.undulate.json" in err and notes.read_text() == '{"mine": true}\n'
    notes.unlink()
    for _ in range(2):  # the second run replaces the record and preview the first wrote
        code, _, err = prepare(src, "--out", out, "--axial", "-z", "--dorsal", "+y",
                               capsys=capsys)
        assert code == 0, err
    assert is_record(notes) and is_preview(photo) and not is_preview(src)


def test_out_and_its_preview_are_never_an_input_or_a_link(tmp_path, capsys):
    src = fish_in(tmp_path, defects=False)
    code, _, err = prepare(src, "--out", src, capsys=capsys)  # --out is the mesh itself
    assert code == 9 and "would overwrite the input" in err
    (tmp_path / "o.png").symlink_to(tmp_path / "elsewhere.png")
    code, _, err = prepare(src, "--out", tmp_path / "o.stl", capsys=capsys)
    assert code == 9 and "symbolic link" in err and not (tmp_path / "elsewhere.png").exists()
    assert not (tmp_path / "o.stl").exists()


def test_the_stl_its_record_and_preview_are_written_together_or_not_at_all(tmp_path, capsys,
                                                                             monkeypatch):
    import undulate.commands.prepare as cp
    from undulate.errors import OutputError

    src = fish_in(tmp_path, defects=False)
    out = tmp_path / "fish_b.stl"
    axes = ("--axial", "-z", "--dorsal", "+y")
    assert prepare(src, "--out", out, *axes, capsys=capsys)[0] == 0
    before = {p.name: p.read_bytes() for p in tmp_path.glob("fish_b*")}
    assert sorted(before) == ["fish_b.png", "fish_b.stl", "fish_b.undulate.json"]

    def full_disk(*a, **kw):  # the last of the three fails
        raise OutputError("fish_b.png: cannot be written (No space left on device)")

    monkeypatch.setattr(cp, "plot_preview", full_disk)
    code, _, err = prepare(src, "--out", out, "--length", "3", *axes, capsys=capsys)
    assert code == OutputError.exit_code and "No space left" in err
    assert {p.name: p.read_bytes() for p in tmp_path.glob("fish_b*")} == before  # all old
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary


def test_a_volume_changed_beyond_the_tolerance_is_warned():
    from undulate.commands.prepare import VOLUME_TOLERANCE, volume_warning

    assert volume_warning(None) == "" and volume_warning(VOLUME_TOLERANCE) == ""
    assert volume_warning(-0.56) == ""  # the straightened dolphin
    text = volume_warning(-21.3)  # the low-poly toy, its fins refilled
    assert text.startswith("warning: the volume changed by -21.30 % (more than 1 %)"), text


def test_the_rounded_surface_is_the_one_an_stl_reads_back(tmp_path):
    from undulate.commands.prepare import stl_rounded

    rng = np.random.default_rng(7)
    m = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    V = m.vertices @ trimesh.transformations.random_rotation_matrix(rng.random(3))[:3, :3].T
    V = V * 0.184475 + 1e3 * rng.standard_normal(3)  # far from the origin: coarse float32
    write_stl(tmp_path / "s.stl", V, m.faces)
    Vr, Fr = deduplicate(read_stl(tmp_path / "s.stl").triangles)
    Vs, Fs = stl_rounded(V, np.asarray(m.faces))
    assert np.array_equal(Vs, Vr) and np.array_equal(Fs, Fr)
    moved = np.abs(Vs[Fs] - V[m.faces]).max()  # corner by corner: rounded, by float32's step
    assert 0 < moved < 1e3 * 2.0**-23
