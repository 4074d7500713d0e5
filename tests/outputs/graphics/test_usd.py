"""The animated USD writer: the stage read back with ``pxr``, the velocity convention, and
Blender's USD importer."""

from __future__ import annotations

import numpy as np
import pytest
from graphics_tools import CM_Y_UP, F_HZ, FRAMES, blender_frames, centimetre_y_up, trout_case

import undulate
from undulate.deform.velocity import velocity
from undulate.errors import MeshDefectError, OutputError
from undulate.outputs.graphics.usd import axis_rotation, write_usd

pxr = pytest.importorskip("pxr", reason="Pixar's usd-core (pxr) is not installed")
from pxr import Usd, UsdGeom  # noqa: E402

RATE = FRAMES * F_HZ  # frames per second = timeCodesPerSecond


@pytest.fixture(scope="module")
def trout():
    return trout_case()


@pytest.fixture(scope="module")
def trout_usd(trout, tmp_path_factory):
    body, V0, frames, U = trout
    path = tmp_path_factory.mktemp("usd") / "trout.usdc"
    write_usd(path, V0, body.F, iter(frames), frame_rate=RATE, count=FRAMES, velocities=U,
              name="trout")
    return path


def _mesh(path):
    stage = Usd.Stage.Open(str(path))
    (prim,) = [p for p in stage.Traverse() if p.IsA(UsdGeom.Mesh)]
    return stage, UsdGeom.Mesh(prim)


def test_points_are_the_stl_float32_frames(trout, trout_usd):
    body, V0, frames, U = trout
    stage, mesh = _mesh(trout_usd)
    assert trout_usd.read_bytes()[:8] == b"PXR-USDC"  # the crate format
    points = mesh.GetPointsAttr()
    assert points.GetTimeSamples() == list(range(FRAMES))
    assert np.array_equal(np.array(points.Get()), V0.astype(np.float32))  # default: prone
    for k in range(FRAMES):
        Pk = np.array(points.Get(k))
        assert Pk.dtype == np.float32 and np.array_equal(Pk, frames[k].astype(np.float32))
        ext = np.array(mesh.GetExtentAttr().Get(k))
        assert np.array_equal(ext, [Pk.min(0), Pk.max(0)])
        assert np.array_equal(np.array(mesh.GetVelocitiesAttr().Get(k)), U[k].astype(np.float32))
    assert np.array_equal(np.array(mesh.GetFaceVertexCountsAttr().Get()), np.full(len(body.F), 3))
    assert np.array_equal(np.array(mesh.GetFaceVertexIndicesAttr().Get()).reshape(-1, 3), body.F)
    assert mesh.GetSubdivisionSchemeAttr().Get() == UsdGeom.Tokens.none
    assert mesh.GetOrientationAttr().Get() == UsdGeom.Tokens.rightHanded


def test_stage_metadata(trout_usd):
    stage, mesh = _mesh(trout_usd)
    assert stage.GetTimeCodesPerSecond() == RATE and stage.GetFramesPerSecond() == RATE
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, FRAMES - 1)
    assert UsdGeom.GetStageMetersPerUnit(stage) == 1.0
    assert UsdGeom.GetStageUpAxis(stage) == UsdGeom.Tokens.z
    assert stage.GetDefaultPrim().GetName() == "trout"
    part = UsdGeom.PrimvarsAPI(mesh).GetPrimvar("part")
    assert part.GetInterpolation() == UsdGeom.Tokens.vertex and not np.any(part.Get())
    assert list(UsdGeom.PrimvarsAPI(mesh).GetPrimvar("partNames").Get()) == ["body"]


def test_velocities_are_stage_units_per_second(tmp_path, trout):
    # In centimetres (unit 0.01 m) the points are V / 0.01 and the velocities U / 0.01 (cm/s);
    # a central difference of the samples over two time codes, 2 / timeCodesPerSecond seconds,
    # must give the stored velocity to O(Δτ²): (2π/K)²/6 ≈ 0.4 % for K = 40.
    body, V0, _, _ = trout
    method = undulate.fish_deformation(body, undulate.trout_wave(), method="length-corrected")
    K = 40
    frames = [body.frame.to_input(method.pose(k / K).V) / 0.01 for k in range(K)]
    U = [body.frame.vector_to_input(velocity(method, k / K, f_hz=F_HZ)) for k in range(K)]
    path = tmp_path / "cm.usdc"
    write_usd(path, V0 / 0.01, body.F, frames, frame_rate=K * F_HZ, count=K, velocities=U,
              unit=0.01)
    stage, mesh = _mesh(path)
    assert UsdGeom.GetStageMetersPerUnit(stage) == 0.01
    rate = stage.GetTimeCodesPerSecond()
    P = mesh.GetPointsAttr()
    for k in range(1, K - 1):
        diff = (np.array(P.Get(k + 1), float) - np.array(P.Get(k - 1), float)) * rate / 2
        v = np.array(mesh.GetVelocitiesAttr().Get(k), float)
        assert np.allclose(v, U[k] / 0.01, rtol=1e-6, atol=1e-6)
        assert np.linalg.norm(diff - v) <= 0.02 * np.linalg.norm(v)


@pytest.mark.parametrize(("up", "axis", "transformed"), [
    ((0, 0, 1), UsdGeom.Tokens.z, False),
    ((0, 1, 0), UsdGeom.Tokens.y, False),
    ((0, -1, 0), UsdGeom.Tokens.z, True),
    ((1, 0, 0), UsdGeom.Tokens.z, True),
])
def test_up_axis(tmp_path, trout, up, axis, transformed):
    body, V0, frames, _ = trout
    path = tmp_path / "up.usd"
    write_usd(path, V0, body.F, frames[:1], frame_rate=RATE, count=1, up=up)
    stage, mesh = _mesh(path)
    assert UsdGeom.GetStageUpAxis(stage) == axis
    M = UsdGeom.XformCache().GetLocalToWorldTransform(mesh.GetPrim())
    turned = np.array(M.TransformDir(tuple(float(c) for c in up)))
    assert np.allclose(turned, [0, 1, 0] if axis == UsdGeom.Tokens.y else [0, 0, 1])
    assert bool(UsdGeom.Xformable(mesh.GetPrim().GetParent()).GetOrderedXformOps()) == transformed


@pytest.mark.parametrize("to", range(3))
@pytest.mark.parametrize("axis", range(3))
@pytest.mark.parametrize("sign", (1, -1))
def test_axis_rotation(to, axis, sign):
    up = np.zeros(3)
    up[axis] = sign
    R = axis_rotation(up, to)
    assert np.array_equal(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1)
    assert np.array_equal(R @ up, np.eye(3)[to])


def test_parts_primvar(tmp_path, trout):
    body, V0, frames, _ = trout
    parts = (V0[:, 0] > 0.2).astype(int)
    path = tmp_path / "parts.usdc"
    write_usd(path, V0, body.F, frames[:2], frame_rate=RATE, count=2, parts=parts,
              part_names=["head", "tail"])
    _, mesh = _mesh(path)
    pv = UsdGeom.PrimvarsAPI(mesh)
    assert np.array_equal(np.array(pv.GetPrimvar("part").Get()), parts)
    assert list(pv.GetPrimvar("partNames").Get()) == ["head", "tail"]


def test_replaces_an_earlier_file_atomically(tmp_path, trout):
    body, V0, frames, _ = trout
    path = tmp_path / "again.usdc"
    path.write_bytes(b"old")
    write_usd(path, V0, body.F, frames[:1], frame_rate=RATE, count=1)
    assert path.read_bytes()[:8] == b"PXR-USDC"
    assert [p.name for p in tmp_path.iterdir()] == ["again.usdc"]


@pytest.mark.parametrize(("change", "error", "match"), [
    ({"count": 4}, OutputError, "only 3 frames"),
    ({"count": 2}, OutputError, "more frames"),
    ({"frame_rate": 0.0}, OutputError, "frame_rate"),
    ({"path": "x.obj"}, OutputError, "must end in .usdc"),
    ({"parts": "bad"}, OutputError, "no name"),
    ({"frames": "nan"}, MeshDefectError, "not finite"),
    ({"velocities": "short"}, OutputError, "velocity"),
])
def test_bad_input(tmp_path, trout, change, error, match):
    body, V0, frames, U = trout
    kw = {"path": "x.usdc", "frames": frames[:3], "count": 3, "frame_rate": RATE}
    kw.update(change)
    if kw["frames"] == "nan":
        kw["frames"] = [frames[0], np.full_like(V0, np.nan), frames[2]]
    if kw.get("parts") == "bad":
        kw["parts"] = np.full(len(V0), 2)
    if kw.get("velocities") == "short":
        kw["velocities"] = U[:2]
    path, fr = tmp_path / kw.pop("path"), kw.pop("frames")
    with pytest.raises(error, match=match):
        write_usd(path, V0, body.F, fr, **kw)
    assert list(tmp_path.iterdir()) == []


def test_blender_imports_the_frames(tmp_path, trout, trout_usd):
    body, V0, frames, _ = trout
    mid = FRAMES // 2
    out = blender_frames(trout_usd, [0, mid, FRAMES - 1], tmp_path)  # time code = frame
    assert int(out["mesh_objects"]) == 1 and int(out["vertices"]) == len(V0)  # matched by order
    assert {"part", "velocity"} <= set(out["attributes"].tolist())
    err = [float(np.abs(frames[k].astype(np.float32) - got).max())  # vs the STL frames
           for k, got in zip([0, mid, FRAMES - 1], out["world"], strict=True)]
    print(f"Blender usd max |difference| (m) at frames 0, K/2, K-1: {err}")
    assert max(err) <= 1e-5


def test_blender_reads_unit_and_up_axis(tmp_path, trout):
    # A centimetre, +y-up output: Blender's USD import scales by metersPerUnit = 0.01 and turns
    # the Y-up stage to its Z up, so its world coordinates are the body frame's metres.
    body, _, _, _ = trout
    method = undulate.fish_deformation(body, undulate.trout_wave(), method="length-corrected")
    poses = [method.pose(k / 4).V for k in range(4)]
    path = tmp_path / "cm.usdc"
    write_usd(path, centimetre_y_up(body.V), body.F, [centimetre_y_up(P) for P in poses],
              frame_rate=4.0, count=4, unit=0.01, up=CM_Y_UP[2])
    out = blender_frames(path, [0, 2], tmp_path)
    err = [float(np.abs(poses[k] - got).max()) for k, got in zip((0, 2), out["world"], strict=True)]
    assert max(err) <= 1e-5, err


def test_usd_validation_framework_finds_nothing(tmp_path, trout, trout_usd):
    # every validator that usd-core registers (stage metadata, attribute types, composition,
    # file extension, geometry encapsulation, ...) on the trout and on a turned, part-labelled file
    UsdValidation = pytest.importorskip("pxr.UsdValidation", reason="usd-core before 25.02")
    body, V0, frames, _ = trout
    turned = tmp_path / "turned.usdc"
    write_usd(turned, V0, body.F, frames[:2], frame_rate=RATE, count=2, up=(1, 0, 0),
              parts=(V0[:, 0] > 0.2).astype(int), part_names=["head", "tail"], unit=0.001)
    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    assert len(validators) > 10
    context = UsdValidation.ValidationContext(validators)
    for path in (trout_usd, turned):
        errors = context.Validate(Usd.Stage.Open(str(path)))
        assert list(errors) == [], [e.GetMessage() for e in errors]


def test_a_missing_usd_core_is_named_with_a_hint_that_installs(monkeypatch):
    """``undulate`` is not on the package index: the hint names usd-core itself."""
    import sys

    from undulate.outputs.graphics.usd import USD_HINT, have_usd, require_usd

    require_usd()  # installed here: nothing raised
    for name in [m for m in sys.modules if m == "pxr" or m.startswith("pxr.")]:
        monkeypatch.setitem(sys.modules, name, None)  # an import of it now fails
    assert not have_usd()
    with pytest.raises(OutputError, match="usd-core, which is not installed") as info:
        require_usd()
    assert "pip install usd-core" in USD_HINT and "'.[graphics]'" in USD_HINT
    assert USD_HINT in str(info.value) and "undulate[graphics]" not in str(info.value)
