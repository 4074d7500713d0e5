"""``undulate landmarks``: the JSON it writes is read back by a run; bad outputs refused."""

import argparse
import json
import os
import re

import matplotlib.image
import numpy as np
import pytest

from undulate.body.frame import BodyFrame
from undulate.body.landmarks_auto import find_landmarks
from undulate.body.swimmer import bundled_swimmer_dir, read_landmarks, swimmer_body
from undulate.cli import glue_axes
from undulate.commands import landmarks as command
from undulate.errors import LandmarkError, OutputError
from undulate.mesh.io.stl import write_stl
from undulate.mesh.repair.load import load_body_mesh

DATA = bundled_swimmer_dir()
STL = DATA / "female_streamline.stl"


def args(*argv):
    p = argparse.ArgumentParser()
    command.add_args(p)
    return p.parse_args(glue_axes([str(a) for a in argv]))


def test_writes_landmarks_a_run_reads(tmp_path):
    out, png = tmp_path / "sw.landmarks.json", tmp_path / "sw.png"
    assert command.run(args(STL, "--out", out, "--plot", png), stream=open(tmp_path / "log",
                                                                           "w")) == 0
    table = json.loads(out.read_text())
    assert (out.parent / table["mesh"]).resolve() == STL.resolve()
    pts, meta = read_landmarks(out)
    V, F = load_body_mesh(STL)
    frame = BodyFrame.from_axes("-z", "+y")
    direct = find_landmarks(frame.to_body(V), F)
    for k, p in pts.items():
        assert np.allclose(frame.to_body(np.atleast_2d(p)), np.atleast_2d(direct[k]), atol=2e-6)
    body = swimmer_body(STL, landmarks=out)            # pivots in order, joints inside
    assert body.landmarks["knee"][0] < body.landmarks["ankle"][0]
    assert matplotlib.image.imread(png).shape[0] > 500


def test_unit_and_axes_are_the_files(tmp_path):
    V, F = load_body_mesh(STL)
    mesh = tmp_path / "cm.stl"
    write_stl(mesh, 100.0 * V[:, [0, 2, 1]] * [1, 1, -1], F)   # a rotation: cm, +y up, face +z
    out_m, out_cm = tmp_path / "m.json", tmp_path / "cm.json"
    log = open(tmp_path / "log", "w")
    command.run(args(STL, "--out", out_m), stream=log)
    command.run(args(mesh, "--unit", "cm", "--axial", "-y", "--dorsal", "-z", "--out", out_cm),
                stream=log)
    a, _ = read_landmarks(out_m)
    b, _ = read_landmarks(out_cm)
    for k in a:
        expect = 100.0 * np.atleast_2d(a[k])[:, [0, 2, 1]] * [1, 1, -1]
        assert np.allclose(np.atleast_2d(b[k]), expect, atol=1e-3), k


def test_refuses_to_overwrite_the_mesh(tmp_path):
    mesh = tmp_path / "m.stl"
    mesh.write_bytes(STL.read_bytes())
    with pytest.raises(OutputError, match="ending in .json"):
        command.run(args(mesh, "--out", mesh))
    link = tmp_path / "m.json"
    os.link(mesh, link)  # another name of the mesh itself
    with pytest.raises(OutputError, match="would overwrite the input"):
        command.run(args(mesh, "--out", link))
    assert mesh.read_bytes() == STL.read_bytes()
    with pytest.raises(OutputError, match=".json"):
        command.run(args(mesh, "--out", tmp_path / "m.txt"))


def test_t_pose_refused(tmp_path):
    V, F = load_body_mesh(STL)
    frame = BodyFrame.from_axes("-z", "+y")
    Vb = frame.to_body(V)
    pts, _ = read_landmarks(DATA / "female_streamline.landmarks.json")
    sh = frame.to_body(pts["shoulders"])
    from undulate.body.swimmer import vertex_labels

    labels = vertex_labels(F, np.load(DATA / "female_streamline.face_parts.npy"), len(V))
    for s, sign in ((0, -1.0), (1, 1.0)):
        sel = (labels == 1) & (np.sign(Vb[:, 1]) == sign)
        th = -sign * np.pi / 2
        R = np.array([[np.cos(th), -np.sin(th), 0], [np.sin(th), np.cos(th), 0], [0, 0, 1]])
        Vb[sel] = (Vb[sel] - sh[s]) @ R.T + sh[s]
    mesh = tmp_path / "tpose.stl"
    write_stl(mesh, frame.to_input(Vb), F)
    with pytest.raises(LandmarkError, match="T-pose"):
        command.run(args(mesh, "--out", tmp_path / "t.json"))
    assert not (tmp_path / "t.json").exists()


def test_cli_registers_the_command(tmp_path, capsys):
    from undulate.cli import main

    out = tmp_path / "l.json"
    assert main(["landmarks", str(STL), "--axial", "-z", "--dorsal", "+y", "--out",
                 str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    pts, meta = read_landmarks(out)
    assert meta["axial"] == "-z" and set(pts) >= {"fingertips", "hips", "T7", "L3"}


def test_run_with_automatic_landmarks_writes_them(tmp_path):
    """``[body] landmarks = "auto"``: the run finds them, writes them, and they read back."""
    from undulate.cli import main

    mesh = tmp_path / "swimmer.stl"
    mesh.write_bytes(STL.read_bytes())
    cfg = tmp_path / "auto.toml"
    cfg.write_text('[mesh]\npath = "swimmer.stl"\naxial = "-z"\ndorsal = "+y"\n'
                   '[body]\nkind = "human"\nlandmarks = "auto"\n'
                   '[method]\nname = "skin-stretched"\n')
    out = tmp_path / "out"
    assert main(["run", str(cfg), "--frames", "1", "--self-intersections", "none",
                 "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["landmarks"] == "auto"
    assert min(summary["pose_arm_angle_deg"]) > 150
    pts, meta = read_landmarks(out / "landmarks.json")
    assert meta["mesh"].resolve() == mesh.resolve()
    V, F = load_body_mesh(STL)
    frame = BodyFrame.from_axes("-z", "+y")
    direct = find_landmarks(frame.to_body(V), F)
    for k, p in pts.items():
        assert np.allclose(frame.to_body(np.atleast_2d(p)), np.atleast_2d(direct[k]), atol=2e-6)
    # a mesh without a landmarks file beside it gets them found too (the default)
    cfg.write_text('[mesh]\npath = "swimmer.stl"\n[body]\nkind = "human"\n')
    out2 = tmp_path / "out2"
    assert main(["run", str(cfg), "--frames", "1", "--self-intersections", "none",
                 "--out", str(out2)]) == 0
    assert json.loads((out2 / "summary.json").read_text())["landmarks"] == "auto"
    assert (out2 / "landmarks.json").is_file()


@pytest.mark.parametrize("argv,match", [
    (["--unit", "furlong"], "--unit = 'furlong'"),
    (["--axial", "+w"], "--axial = '+w'"),
    (["--axial", "+x", "--dorsal", "-x"], "--axial +x and --dorsal -x are the same axis"),
])
def test_options_are_named_as_options(tmp_path, argv, match):
    from undulate.errors import ConfigError

    with pytest.raises(ConfigError, match=re.escape(match)):
        command.run(args(STL, *argv, "--out", tmp_path / "l.json"))
    assert list(tmp_path.iterdir()) == []


def test_out_through_a_link_is_refused(tmp_path):
    (tmp_path / "mine.json").write_text("{}")
    (tmp_path / "l.json").symlink_to(tmp_path / "mine.json")
    with pytest.raises(OutputError, match="symbolic link"):
        command.run(args(STL, "--out", tmp_path / "l.json"))
    assert (tmp_path / "mine.json").read_text() == "{}"
