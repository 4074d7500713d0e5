"""``undulate foam`` on a hand-written polyMesh whose body patch is the trout surface."""

from __future__ import annotations

import argparse
import re

import numpy as np
import pytest

from undulate.commands import foam as foam_command
from undulate.errors import ConfigError, MeshReadError, OutputError
from undulate.outputs.cfd.foam_read import read_patch_points

HEADER = """FoamFile
{{
    version     2.0;
    format      ascii;
    class       {cls};
    object      {obj};
}}
"""


def _write_case(case, V, F):
    """A polyMesh with the triangles F as patch 'fish' and one far quad as patch 'outer'."""
    mesh = case / "constant" / "polyMesh"
    mesh.mkdir(parents=True)
    far = np.array([[2, -1, -1], [2, 1, -1], [2, 1, 1], [2, -1, 1]], float)
    P = np.vstack([V, far])
    n = len(V)
    faces = [f"3({a} {b} {c})" for a, b, c in F] + [f"4({n} {n + 1} {n + 2} {n + 3})"]
    pts = "\n".join("({:.17g} {:.17g} {:.17g})".format(*p) for p in P)
    boundary = (f"2\n(\n fish\n {{\n type wall;\n nFaces {len(F)};\n startFace 0;\n }}\n"
                f" outer\n {{\n type patch;\n nFaces 1;\n startFace {len(F)};\n }}\n)\n")
    (mesh / "points").write_text(HEADER.format(cls="vectorField", obj="points")
                                 + f"{len(P)}\n(\n{pts}\n)\n")
    (mesh / "faces").write_text(HEADER.format(cls="faceList", obj="faces")
                                + f"{len(faces)}\n(\n" + "\n".join(faces) + "\n)\n")
    (mesh / "boundary").write_text(HEADER.format(cls="polyBoundaryMesh", obj="boundary")
                                   + boundary)


def _read_list(path):
    text = path.read_text()
    n = int(text.split("\n", 1)[0])
    body = text[text.index("(") + 1: text.rindex(")")].replace("(", " ").replace(")", " ")
    return np.array(body.split(), dtype=float).reshape(n, 3)


def _main(argv):
    from undulate import cli

    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    if "foam" in commands.choices:  # registered in the command line
        return cli.main(["foam", *argv])
    parser = argparse.ArgumentParser(prog="undulate foam")
    foam_command.add_args(parser)
    return foam_command.run(parser.parse_args(argv))


@pytest.fixture(scope="module")
def trout():
    from undulate.body.trout import trout_body

    return trout_body(triangles=1500)


CONFIG = """
[body]
kind = "fish"
triangles = 1500
[motion]
frequency = 2.0
[method]
name = "simple"
"""


def test_writes_the_methods_motion_of_the_patch_points(tmp_path, trout, capsys):
    from undulate.deform.fish.fish import fish_deformation

    case = tmp_path / "case"
    # Patch points a little off the body surface: the map moves any point.
    _write_case(case, trout.V * [1.0, 1.02, 0.98], trout.F)
    cfg = tmp_path / "fish.toml"
    cfg.write_text(CONFIG)
    assert _main(["--case", str(case), "--patch", "fish", "--config", str(cfg),
                  "--frames", "8"]) == 0
    assert "patch 'fish'" in capsys.readouterr().out
    data = case / "constant" / "boundaryData" / "fish"
    P = _read_list(data / "points")
    labels, P_case = read_patch_points(case, "fish")  # in the patch's own point order
    np.testing.assert_array_equal(P, P_case)
    np.testing.assert_array_equal(P, (trout.V * [1.0, 1.02, 0.98])[labels])
    d = fish_deformation(trout, method="simple", skeleton_points=2001)
    names = ["0", "0.0625", "0.125", "0.1875", "0.25", "0.3125", "0.375", "0.4375", "0.5"]
    assert sorted((p.name for p in data.iterdir() if p.is_dir()), key=float) == names
    for k, name in enumerate(names):
        D = _read_list(data / name / "pointDisplacement")
        np.testing.assert_allclose(P + D, d.map_points(P, (k % 8) / 8), rtol=0, atol=1e-12)
    assert (case / "0" / "pointDisplacement").is_file()
    assert "endTime         0.5;" in (case / "system" / "controlDict").read_text()


def test_part_of_a_cycle_momentum_free_and_overwrite(tmp_path, trout):
    from undulate.deform.fish.fish import fish_deformation
    from undulate.deform.reference_frame import momentum_free_deformation

    case = tmp_path / "case"
    _write_case(case, trout.V, trout.F)
    args = ["--case", str(case), "--patch", "fish", "--method", "length-corrected",
            "--frames", "20", "--times", "3", "--f-hz", "1"]
    # The built-in trout has 50k triangles by default; use a config for the coarse one.
    cfg = tmp_path / "fish.toml"
    cfg.write_text('[body]\nkind = "fish"\ntriangles = 1500\n')
    assert _main([*args, "--config", str(cfg), "--momentum-free"]) == 0
    data = case / "constant" / "boundaryData" / "fish"
    assert sorted(p.name for p in data.iterdir() if p.is_dir()) == ["0", "0.05", "0.1"]
    mf = momentum_free_deformation(fish_deformation(trout), trout)
    D = _read_list(data / "0.1" / "pointDisplacement")
    P = _read_list(data / "points")
    np.testing.assert_allclose(P + D, mf.map_points(P, 0.1), rtol=0, atol=1e-9)
    # The template exists now: a second run needs --overwrite.
    with pytest.raises(OutputError, match="overwrite"):
        foam_command.run(_parse([*args, "--config", str(cfg)]))
    assert _main([*args, "--config", str(cfg), "--overwrite"]) == 0


def _parse(argv):
    parser = argparse.ArgumentParser(prog="undulate foam")
    foam_command.add_args(parser)
    return parser.parse_args(argv)


def test_bad_options(tmp_path, trout):
    case = tmp_path / "case"
    _write_case(case, trout.V, trout.F)
    base = ["--case", str(case), "--patch", "fish"]
    with pytest.raises(ConfigError, match="--times"):
        foam_command.run(_parse([*base, "--frames", "4", "--times", "9"]))
    with pytest.raises(ConfigError, match="--frames"):
        foam_command.run(_parse([*base, "--frames", "0"]))
    with pytest.raises(MeshReadError):
        foam_command.run(_parse(["--case", str(tmp_path / "none"), "--patch", "fish",
                                 "--frames", "4", "--kind", "fish", "--method", "shift"]))
    with pytest.raises(SystemExit):
        _parse([*base, "--config", "a.toml", "--kind", "fish"])


@pytest.mark.parametrize("option, value, needle", [
    ("--f-hz", "0", "'--f-hz' = 0.0 must be positive"),
    ("--f-hz", "nan", "finite"),
    ("--f-hz", "5000", "at most 1000"),
    ("--cycles", "0", "'--cycles' = 0 must be at least 1"),
    ("--cycles", "1000000000", "at most 10,000"),
    ("--ramp-cycles", "-1", "'--ramp-cycles' = -1 must be at least 0"),
    ("--cycles", "5000", "samples, more than 100,000"),
])
def test_refused_numbers_create_nothing(tmp_path, trout, option, value, needle):
    case = tmp_path / "case"
    _write_case(case, trout.V, trout.F)
    cfg = tmp_path / "fish.toml"
    cfg.write_text('[body]\nkind = "fish"\ntriangles = 1500\n')
    before = sorted(p.relative_to(case) for p in case.rglob("*"))
    with pytest.raises(ConfigError, match=re.escape(needle)):
        foam_command.run(_parse(["--case", str(case), "--patch", "fish", "--config", str(cfg),
                                 "--frames", "40", option, value]))
    assert sorted(p.relative_to(case) for p in case.rglob("*")) == before


def test_a_failed_write_leaves_no_boundary_data(tmp_path, trout, monkeypatch):
    from undulate.outputs.cfd import foam as foam_output

    case = tmp_path / "case"
    _write_case(case, trout.V, trout.F)
    cfg = tmp_path / "fish.toml"
    cfg.write_text('[body]\nkind = "fish"\ntriangles = 1500\n')
    real = foam_output.write_point_displacement
    calls = []

    def full_disk(*args, **kwargs):
        calls.append(1)
        if len(calls) == 5:
            raise OutputError("pointDisplacement: cannot be written (No space left on device)")
        return real(*args, **kwargs)

    monkeypatch.setattr(foam_output, "write_point_displacement", full_disk)
    with pytest.raises(OutputError, match="No space"):
        foam_command.run(_parse(["--case", str(case), "--patch", "fish", "--config", str(cfg),
                                 "--frames", "4", "--cycles", "2", "--data-only"]))
    assert not (case / "constant" / "boundaryData").exists()
