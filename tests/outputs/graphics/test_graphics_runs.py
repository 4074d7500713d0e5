"""``--formats glb,usd`` in runs: every method, a configured run in mm with its own axes, and
the files opened by the Khronos validator and Blender."""

from __future__ import annotations

import base64
import json
import struct

import numpy as np
import pytest
from graphics_tools import blender_frames, validate

from undulate.body.trout import trout_mesh
from undulate.cli import EXIT_FOLDED, main
from undulate.mesh.io.stl import read_stl, write_stl
from undulate.outputs.graphics.gltf import up_rotation
from undulate.outputs.graphics.usd import axis_rotation
from undulate.vocabulary import FISH_METHODS, HUMAN_METHODS, PART_NAMES

pxr = pytest.importorskip("pxr", reason="Pixar's usd-core (pxr) is not installed")
from pxr import Usd, UsdGeom  # noqa: E402

#: glTF (+Y up) to Blender (+Z up), as Blender's glTF importer converts: (x, y, z) -> (x, -z, y)
GLTF_TO_BLENDER = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


def glb_frames(path):
    """(document, base + target_k in float32 for every k, faces, _PART, base) of a cycle.glb."""
    data = path.read_bytes()
    jlen = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + jlen])
    binary = data[28 + jlen:]

    def vec3(i):
        a = doc["accessors"][i]
        v = doc["bufferViews"][a["bufferView"]]
        comps = 3 if a["type"] == "VEC3" else 1
        out = np.frombuffer(binary, "<f4", a["count"] * comps, v["byteOffset"])
        return out.reshape(a["count"], comps) if comps == 3 else out

    prim = doc["meshes"][0]["primitives"][0]
    base = vec3(prim["attributes"]["POSITION"])
    shown = [base + vec3(t["POSITION"]) for t in prim["targets"]]
    faces = np.frombuffer(binary, "<u2" if doc["accessors"][0]["componentType"] == 5123 else "<u4",
                          doc["accessors"][0]["count"],
                          doc["bufferViews"][doc["accessors"][0]["bufferView"]]["byteOffset"])
    return doc, shown, faces.reshape(-1, 3), vec3(prim["attributes"]["_PART"]), base


def usd_mesh(path):
    stage = Usd.Stage.Open(str(path))
    (prim,) = [p for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    return stage, UsdGeom.Mesh(prim)


def check_against_stl(out, frames):
    """The glb and usd frames against the STL frames of the same run (triangle by triangle)."""
    stl = [read_stl(out / "frames" / f"frame_{k:04d}.stl").triangles for k in range(frames)]
    doc, shown, F, parts, base = glb_frames(out / "cycle.glb")
    assert len(shown) == frames
    for k in range(frames):
        tri = shown[k][F].astype(np.float64)
        exact = tri == stl[k]
        # exact where a float32 offset reaches the STL value, else within one float32 spacing
        # of the larger of the prone and the frame value (docs/graphics.md)
        assert exact.mean() > 0.9
        bound = np.spacing(np.maximum(np.abs(base[F]), np.abs(stl[k]).astype(np.float32)))
        assert np.all(np.abs(tri - stl[k]) <= bound)
    stage, mesh = usd_mesh(out / "cycle.usdc")
    Fu = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
    for k in range(frames):
        P = np.array(mesh.GetPointsAttr().Get(k), dtype=np.float64)
        assert np.array_equal(P[Fu], stl[k])  # bit for bit
    return doc, stage, mesh, parts


@pytest.mark.parametrize(("kind", "method"), [("fish", m) for m in FISH_METHODS]
                         + [("human", m) for m in HUMAN_METHODS])
def test_every_method_writes_glb_and_usd(tmp_path, kind, method):
    out = tmp_path / method
    code = main([kind, "--method", method, "--frames", "2", "--formats", "stl,glb,usd",
                 "--out", str(out), "--self-intersections", "none"])
    assert code in (0, EXIT_FOLDED)
    doc, stage, mesh, parts = check_against_stl(out, 2)
    f_hz = 1.0 if kind == "fish" else 2.0  # the built-in cycles' frequencies
    keys = doc["accessors"][doc["animations"][0]["samplers"][0]["input"]]
    assert (keys["count"], keys["max"]) == (3, [float(np.float32(1 / f_hz))])
    assert stage.GetTimeCodesPerSecond() == 2 * f_hz
    names = doc["meshes"][0]["extras"]["partNames"]
    labels = np.array(UsdGeom.PrimvarsAPI(mesh).GetPrimvar("part").Get())
    if kind == "human":
        assert names == list(PART_NAMES) and set(np.unique(labels)) == set(range(5))
    else:
        assert names == ["body"] and not labels.any()
    assert np.array_equal(np.sort(parts), np.sort(labels.astype(np.float32)))
    assert json.loads((out / "summary.json").read_text())["formats"] == ["stl", "glb", "usd"]
    page = (out / "viewer.html").read_text()   # the page beside cycle.glb holds it
    assert base64.b64encode((out / "cycle.glb").read_bytes()).decode() in page


def test_configured_run_in_mm_with_its_own_axes(tmp_path):
    """A trout in mm with the nose along -y and the back along +x, from a config file."""
    V, F = trout_mesh(triangles=2000)
    V_in = np.column_stack([V[:, 2], -V[:, 0], -V[:, 1]]) * 1000.0  # body z -> input +x
    F_in = F[np.random.default_rng(1).permutation(len(F))]
    write_stl(tmp_path / "trout_mm.stl", V_in, F_in)
    cfg = tmp_path / "fish.toml"
    cfg.write_text('[mesh]\npath = "trout_mm.stl"\nunit = "mm"\naxial = "-y"\ndorsal = "+x"\n'
                   '[body]\nkind = "fish"\n[motion]\nfrequency = 2.5\n'
                   '[output]\nframes = 4\nfolder = "out"\nformats = ["stl", "glb", "usd"]\n')
    assert main(["run", str(cfg)]) == 0
    out = tmp_path / "out"
    doc, stage, mesh, _ = check_against_stl(out, 4)
    up = np.array([1.0, 0, 0])
    M = np.array(doc["nodes"][0]["matrix"]).reshape(4, 4).T
    assert np.allclose(M[:3, :3], 0.001 * up_rotation(up))
    assert UsdGeom.GetStageMetersPerUnit(stage) == 0.001
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert stage.GetTimeCodesPerSecond() == 4 * 2.5

    issues = validate(out / "cycle.glb")["issues"]
    assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), issues["messages"]

    # Blender, in metres with the back up: glb through the node (0.001 R) and glTF -> Blender,
    # usd through metersPerUnit and the Xform's turn of +x onto +z
    stl = [read_stl(out / "frames" / f"frame_{k:04d}.stl").triangles for k in (0, 2, 3)]
    glb = blender_frames(out / "cycle.glb", [0.0, 2 / 10, 3 / 10], tmp_path)
    usd = blender_frames(out / "cycle.usdc", [0, 2, 3], tmp_path)
    Fg = glb_frames(out / "cycle.glb")[2]
    Fu = np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3)
    to_glb = 0.001 * GLTF_TO_BLENDER @ up_rotation(up)
    to_usd = 0.001 * axis_rotation(up, 2)
    err_glb = [np.abs(w[Fg] - s @ to_glb.T).max() for w, s in zip(glb["world"], stl, strict=True)]
    err_usd = [np.abs(w[Fu] - s @ to_usd.T).max() for w, s in zip(usd["world"], stl, strict=True)]
    print(f"mm run, Blender max |difference| (m): glb {err_glb}, usd {err_usd}")
    assert max(err_glb + err_usd) <= 1e-5
