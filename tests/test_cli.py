"""The command line end to end: outputs of METHODS §7, exit codes, folders, input frames."""

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from undulate.body.trout import trout_mesh
from undulate.cli import EXIT_FOLDED, main
from undulate.mesh.io.stl import deduplicate, read_stl, write_stl
from undulate.mesh.measures import volume

ROOT = Path(__file__).resolve().parents[1]
SUMMARY_KEYS = {
    "method", "frames", "vertices", "faces", "L0", "V0", "A0", "length_error_mean_pct",
    "length_error_max_pct", "volume_error_mean_pct", "volume_error_max_pct",
    "area_deviation_mean_pct", "area_deviation_max_pct", "folds_max", "self_intersections_max",
    "stretch_min", "stretch_max", "seconds",
}


def test_fish_run_writes_the_contract(tmp_path, capsys):
    out = tmp_path / "fish"
    assert main(["fish", "--frames", "4", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert SUMMARY_KEYS <= set(summary)
    assert summary["method"] == "length-corrected" and summary["frames"] == 4
    assert summary["length_error_max_pct"] < 1e-6
    frames = sorted(p.name for p in (out / "frames").iterdir())
    assert frames == [f"frame_{k:04d}.stl" for k in range(4)]
    rows = (out / "metrics.csv").read_text().strip().splitlines()
    assert len(rows) == 5 and rows[0].startswith("frame,t,length")
    assert "length-corrected [%]" in capsys.readouterr().out


def test_existing_output_folder_is_refused_then_overwritten(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["fish", "--frames", "1", "--out", str(out), "--method", "shift"]) == 0
    assert main(["fish", "--frames", "1", "--out", str(out)]) == 9
    assert "--overwrite" in capsys.readouterr().err
    assert main(["fish", "--frames", "2", "--out", str(out), "--overwrite"]) == 0
    assert json.loads((out / "summary.json").read_text())["frames"] == 2
    other = tmp_path / "not-ours"
    other.mkdir()
    (other / "notes.txt").write_text("keep me")
    assert main(["fish", "--frames", "1", "--out", str(other), "--overwrite"]) == 9
    assert (other / "notes.txt").read_text() == "keep me"


def test_frames_come_back_in_the_input_units_axes_and_order(tmp_path):
    """A trout in mm with the nose along -y: frames of a zero-amplitude wave are the input."""
    V, F = trout_mesh(triangles=2000)
    # body x -> input -y, body z -> input +x, in millimetres, shifted
    V_in = np.column_stack([V[:, 2], -V[:, 0], -V[:, 1]]) * 1000.0 + [10.0, 20.0, 30.0]
    F_in = F[np.random.default_rng(1).permutation(len(F))]
    mesh = tmp_path / "trout_mm.stl"
    write_stl(mesh, V_in, F_in)
    cfg = tmp_path / "fish.toml"
    cfg.write_text(
        '[mesh]\npath = "trout_mm.stl"\nunit = "mm"\naxial = "-y"\ndorsal = "+x"\n'
        '[body]\nkind = "fish"\n[motion]\nparameters = { a = 0.0, b = 0.0 }\n'
        '[output]\nframes = 2\nfolder = "out"\n'
    )
    assert main(["run", str(cfg)]) == 0
    original = read_stl(mesh).triangles
    for k in range(2):
        moved = read_stl(tmp_path / "out" / "frames" / f"frame_{k:04d}.stl").triangles
        np.testing.assert_allclose(moved, original, atol=1e-3 * 1e-3 * 1000)  # float32 of mm
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert abs(summary["L0"] - 0.40) < 1e-3  # metres, whatever the input unit
    assert summary["volume_error_max_pct"] < 1e-9


def full_wave(example: Path, to: Path) -> None:
    """``examples/blub.toml`` with the full trout wave, which folds Blub (the example's is 0.4)."""
    text = example.read_text()
    assert "\nparameters = " in text
    to.write_text(re.sub(r"(?m)^parameters = .*\n", "", text))


def test_blub_example_reports_where_it_folds(tmp_path):
    src = ROOT / "examples"
    shutil.copytree(src / "blub", tmp_path / "blub")
    full_wave(src / "blub.toml", tmp_path / "blub.toml")
    out = tmp_path / "run"
    code = main(["run", str(tmp_path / "blub.toml"), "--frames", "4", "--out", str(out),
                 "--self-intersections", "none"])
    summary = json.loads((out / "summary.json").read_text())
    assert code == EXIT_FOLDED and summary["folds_max"] > 0
    located = [d for d in summary["defects"] if "curvature_fold" in d]
    assert located and "x/L" in located[0]["curvature_fold"]


def test_on_fold_stop_ends_the_run(tmp_path, capsys):
    src = ROOT / "examples"
    shutil.copytree(src / "blub", tmp_path / "blub")
    full_wave(src / "blub.toml", tmp_path / "blub.toml")
    code = main(["run", str(tmp_path / "blub.toml"), "--frames", "4", "--out",
                 str(tmp_path / "run"), "--on-fold", "stop", "--self-intersections", "none"])
    assert code == 7
    assert "folds" in capsys.readouterr().err


@pytest.mark.parametrize("method", ["rigid", "skin-stretched", "volume-corrected"])
def test_human_methods_run(tmp_path, method):
    out = tmp_path / method
    code = main(["human", "--method", method, "--frames", "2", "--out", str(out),
                 "--self-intersections", "none"])
    summary = json.loads((out / "summary.json").read_text())
    assert summary["method"] == method
    assert summary["length_error_max_pct"] < 1e-10
    assert code in (0, EXIT_FOLDED)
    assert "excursion_toe_m" in summary


def test_bad_input_is_one_line_with_an_exit_code(tmp_path, capsys):
    bad = tmp_path / "broken.stl"
    bad.write_bytes(b"\0" * 80 + (5).to_bytes(4, "little") + b"\0" * 20)
    cfg = tmp_path / "c.toml"
    cfg.write_text('[mesh]\npath = "broken.stl"\n[body]\nkind = "fish"\n')
    code = main(["run", str(cfg), "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 3 and len(err) == 1 and "broken.stl" in err[0]


def test_repair_fixes_flipped_faces_and_says_so(tmp_path, capsys):
    V, F = trout_mesh(triangles=2000)
    F = F.copy()
    F[::7] = F[::7, ::-1]  # every 7th triangle inside out
    mesh = tmp_path / "flipped.stl"
    write_stl(mesh, V, F)
    before = mesh.read_bytes()
    cfg = tmp_path / "fish.toml"
    # the trout's back cannot be told from its belly (top-bottom symmetric): axes given
    cfg.write_text('[mesh]\npath = "flipped.stl"\naxial = "+x"\ndorsal = "+z"\n'
                   '[body]\nkind = "fish"\n')
    assert main(["run", str(cfg), "--frames", "1", "--out", str(tmp_path / "a")]) == 4
    assert "inconsistent orientation" in capsys.readouterr().err
    assert main(["run", str(cfg), "--frames", "1", "--out", str(tmp_path / "b"), "--repair"]) == 0
    summary = json.loads((tmp_path / "b" / "summary.json").read_text())
    assert any("repaired" in n and "flip" in n.lower() for n in summary["notes"])
    assert "repaired" in capsys.readouterr().out
    assert mesh.read_bytes() == before  # the input is never rewritten
    frame = read_stl(tmp_path / "b" / "frames" / "frame_0000.stl").triangles
    assert len(frame) == len(F)
    Vr, Fr = deduplicate(frame)
    good = trout_mesh(triangles=2000)
    # outward again: with every 7th face inside out the volume would be off by about 2/7
    assert abs(volume(Vr, Fr) - volume(*good)) < 0.01 * volume(*good)


def test_momentum_free_run_writes_its_series(tmp_path):
    """--momentum-free runs through the whole pipeline (the frame itself: test_reference_frame)."""
    out = tmp_path / "mf"
    assert main(["fish", "--frames", "2", "--out", str(out), "--momentum-free",
                 "--formats", "vtp", "--self-intersections", "none"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["reference_frame"] == "momentum-free"
    assert (out / "cycle.pvd").exists() and (out / "frames" / "frame_0001.vtp").exists()


def test_swimmer_example_is_the_default_motion(tmp_path):
    """examples/swimmer.toml spells out the defaults: same excursions as the built-in run."""
    shutil.copy(ROOT / "examples" / "swimmer.toml", tmp_path / "swimmer.toml")
    out = tmp_path / "ex"
    assert main(["run", str(tmp_path / "swimmer.toml"), "--frames", "2", "--out", str(out),
                 "--self-intersections", "none"]) == 0
    ex = json.loads((out / "summary.json").read_text())
    assert ex["method"] == "hybrid" and (out / "frames" / "frame_0001.vtp").exists()
    assert main(["human", "--method", "hybrid", "--frames", "2", "--out", str(tmp_path / "d"),
                 "--self-intersections", "none"]) == 0
    default = json.loads((tmp_path / "d" / "summary.json").read_text())
    for key in ("excursion_toe_m", "excursion_knee_m", "volume_error_max_pct"):
        assert ex[key] == pytest.approx(default[key], rel=1e-12, abs=1e-15)


def test_rigid_defects_are_located_at_the_joints(tmp_path):
    out = tmp_path / "rigid"
    assert main(["human", "--method", "rigid", "--frames", "4", "--out", str(out)]) == 10
    defects = json.loads((out / "summary.json").read_text())["defects"]
    assert len(defects) == 4  # the rigid chain tears in every frame
    where = " ".join(d["folds_where"] + d.get("self_intersections_where", "") for d in defects)
    assert "near knee" in where
    assert "shoulder" not in where  # the arms move with the torso at the default motion


_LOADED = ("import sys\nfrom undulate.cli import main\ntry:\n    main(sys.argv[1:])\n"
           "except SystemExit:\n    pass\nprint()\nprint(' '.join(sorted(sys.modules)))")


@pytest.mark.parametrize("argv,absent", [
    # a command loads its own modules: not the deformations, the motions, the bench or
    # matplotlib (seconds of every start when every command's modules were loaded)
    (["check", "--help"], ("undulate.deform", "undulate.motion", "undulate.bench",
                           "undulate.commands.case", "matplotlib")),
    (["--help"], ("undulate.commands.", "undulate.mesh", "numba")),  # the list only
    # a run loads its stages but draws nothing without --plots: no matplotlib (here it stops
    # at its settings, after the stages are loaded)
    (["fish", "--frames", "0"], ("matplotlib", "undulate.bench", "undulate.commands.")),
])
def test_a_command_loads_only_its_own_modules(argv, absent):
    run = subprocess.run([sys.executable, "-c", _LOADED, *argv], capture_output=True,
                         text=True, check=True)
    loaded = run.stdout.strip().splitlines()[-1].split()
    assert "undulate.cli" in loaded
    assert ("undulate.pipeline" in loaded) == (argv[0] == "fish")
    assert not [m for m in loaded if m.startswith(absent)], argv
