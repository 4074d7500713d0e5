"""The animated glTF binary writer: layout read back by an independent reader, float32
exactness, the Khronos validator and Blender's importer."""

from __future__ import annotations

import json
import struct

import numpy as np
import pytest
from graphics_tools import (
    CM_Y_UP,
    F_HZ,
    FRAMES,
    blender_frames,
    centimetre_y_up,
    trout_case,
    validate,
)

import undulate
from undulate.errors import MeshDefectError, OutputError
from undulate.outputs.graphics import gltf_nb
from undulate.outputs.graphics.gltf import exact_offsets, up_rotation, vertex_normals, write_glb

TIMES = np.arange(FRAMES) / (FRAMES * F_HZ)
PERIOD = 1 / F_HZ
_COMPONENTS = {"SCALAR": 1, "VEC3": 3}
_DTYPES = {5126: "<f4", 5125: "<u4", 5123: "<u2"}


def read_glb(path):
    """Independent reader: (json document, accessor decoder) of a .glb."""
    data = path.read_bytes()
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert (magic, version, length) == (0x46546C67, 2, len(data))
    jlen, jtype = struct.unpack_from("<II", data, 12)
    assert jtype == 0x4E4F534A and jlen % 4 == 0
    doc = json.loads(data[20:20 + jlen])
    blen, btype = struct.unpack_from("<II", data, 20 + jlen)
    assert btype == 0x004E4942 and 28 + jlen + blen == len(data)
    binary = data[28 + jlen:]
    assert doc["buffers"][0]["byteLength"] == blen

    def view(index, dtype, count):
        v = doc["bufferViews"][index]
        assert v["byteOffset"] % 4 == 0
        return np.frombuffer(binary, dtype, count, v["byteOffset"])

    def accessor(i):
        a = doc["accessors"][i]
        c = _COMPONENTS[a["type"]]
        shape = (a["count"], c) if c > 1 else (a["count"],)
        if "bufferView" in a:
            out = view(a["bufferView"], _DTYPES[a["componentType"]], a["count"] * c)
            out = out.reshape(shape).copy()
        else:
            out = np.zeros(shape, _DTYPES[a["componentType"]])
        if "sparse" in a:
            s = a["sparse"]
            idx = view(s["indices"]["bufferView"], _DTYPES[s["indices"]["componentType"]],
                       s["count"])
            assert np.all(np.diff(idx.astype(np.int64)) > 0)
            out[idx] = view(s["values"]["bufferView"], "<f4", s["count"] * c).reshape(-1, c)
        return out

    return doc, accessor


@pytest.fixture(scope="module")
def trout():
    return trout_case()


@pytest.fixture(scope="module")
def trout_glb(trout, tmp_path_factory):
    body, V0, frames, U = trout
    path = tmp_path_factory.mktemp("glb") / "trout.glb"
    report = write_glb(path, V0, body.F, iter(frames), TIMES, period=PERIOD, name="trout")
    return path, report


def test_base_targets_and_float32_exactness(trout, trout_glb):
    body, V0, frames, _ = trout
    path, report = trout_glb
    doc, acc = read_glb(path)
    assert report.bytes == path.stat().st_size and report.frames == FRAMES
    prim = doc["meshes"][0]["primitives"][0]
    base = acc(prim["attributes"]["POSITION"])
    assert np.array_equal(base, V0.astype(np.float32))
    assert np.array_equal(acc(prim["indices"]).reshape(-1, 3), body.F)
    assert len(prim["targets"]) == FRAMES
    inexact = 0
    for k, target in enumerate(prim["targets"]):
        d = acc(target["POSITION"])
        a = doc["accessors"][target["POSITION"]]
        assert a["min"] == d.min(axis=0).tolist() and a["max"] == d.max(axis=0).tolist()
        shown = base + d  # float32 + float32, as a consumer adds
        want = frames[k].astype(np.float32)
        miss = shown != want
        inexact += int(miss.sum())
        # where the frame is missed, no float32 offset hits it: the sum is monotone in d
        # and the stored d and its float32 neighbour on the far side bracket the frame
        b, dd, f, s = base[miss], d[miss], want[miss], shown[miss]
        below = s < f
        up = b + np.nextafter(dd, np.float32(np.inf))
        down = b + np.nextafter(dd, np.float32(-np.inf))
        assert np.all(np.where(below, up > f, down < f))
        # and the miss is within one float32 spacing of the larger of |b|, |f|
        assert np.all(np.abs(s - f) <= np.spacing(np.maximum(np.abs(b), np.abs(f))))
    assert inexact == report.inexact
    n_components = FRAMES * V0.size
    assert inexact < 0.1 * n_components  # a few per cent: coordinates that cross zero
    print(f"glb: {inexact} of {n_components} components inexact, max {report.max_error:.3g} m")


def test_animation_keys_close_the_cycle(trout_glb):
    path, _ = trout_glb
    doc, acc = read_glb(path)
    (anim,) = doc["animations"]
    (sampler,) = anim["samplers"]
    assert sampler["interpolation"] == "LINEAR"
    (channel,) = anim["channels"]
    node = doc["nodes"][channel["target"]["node"]]
    assert channel["target"]["path"] == "weights" and node["mesh"] == 0 and "matrix" not in node
    keys = acc(sampler["input"])
    assert np.array_equal(keys, np.append(TIMES, PERIOD).astype(np.float32))
    W = acc(sampler["output"]).reshape(FRAMES + 1, FRAMES)
    expected = np.vstack([np.eye(FRAMES), np.eye(FRAMES)[:1]])  # e_k, then e_0 at T
    assert np.array_equal(W, expected)
    mesh = doc["meshes"][0]
    assert mesh["weights"] == [0.0] * FRAMES
    assert mesh["extras"]["targetNames"] == [f"frame_{k:04d}" for k in range(FRAMES)]


def test_normals_per_target(trout, trout_glb):
    body, V0, frames, _ = trout
    path, _ = trout_glb
    doc, acc = read_glb(path)
    prim = doc["meshes"][0]["primitives"][0]
    N0 = acc(prim["attributes"]["NORMAL"])
    assert np.allclose(np.linalg.norm(N0, axis=1), 1, atol=1e-6)
    for k in (0, FRAMES - 1):
        Nk = N0 + acc(prim["targets"][k]["NORMAL"])
        assert np.allclose(Nk, vertex_normals(frames[k].astype(np.float32), body.F), atol=1e-6)


def test_parts_and_node_frame(tmp_path, trout):
    body, V0, frames, _ = trout
    parts = (V0[:, 0] > 0.2).astype(int)
    path = tmp_path / "p.glb"
    write_glb(path, V0, body.F, frames[:2], TIMES[:2], parts=parts, part_names=["head", "tail"],
              unit=0.01, up=(0, -1, 0))
    doc, acc = read_glb(path)
    prim = doc["meshes"][0]["primitives"][0]
    assert np.array_equal(acc(prim["attributes"]["_PART"]), parts.astype(np.float32))
    assert doc["meshes"][0]["extras"]["partNames"] == ["head", "tail"]
    M = np.array(doc["nodes"][0]["matrix"]).reshape(4, 4).T  # column-major
    assert np.allclose(M[:3, :3] @ [0, -1, 0], [0, 0.01, 0]) and np.allclose(M[:3, 3], 0)
    # period defaults to one more frame spacing
    assert acc(doc["animations"][0]["samplers"][0]["input"])[-1] == np.float32(2 * TIMES[1])


@pytest.mark.parametrize("axis", range(3))
@pytest.mark.parametrize("sign", (1, -1))
def test_up_rotation_is_a_proper_rotation_onto_y(axis, sign):
    up = np.zeros(3)
    up[axis] = sign
    R = up_rotation(up)
    assert np.array_equal(R @ R.T, np.eye(3)) and np.isclose(np.linalg.det(R), 1)
    assert np.array_equal(R @ up, [0, 1, 0])


def test_up_rotation_of_z_up():
    # (x, y, z) -> (x, z, -y); Blender's import then maps (x, y, z) -> (x, -z, y): identity
    R = up_rotation((0, 0, 1))
    assert np.array_equal(R @ [1, 2, 3], [1, 3, -2])
    with pytest.raises(OutputError, match="signed unit coordinate axis"):
        up_rotation((0, 1, 1))


def test_vertex_normals_of_an_octahedron():
    # by symmetry each vertex normal of a regular octahedron points along the vertex
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    assert np.allclose(vertex_normals(V, F), V)


def test_exact_offsets_sterbenz_range_is_exact():
    rng = np.random.default_rng(1)
    b = rng.uniform(0.1, 0.4, 10_000).astype(np.float32)
    f = (b * rng.uniform(0.5, 2.0, b.size)).astype(np.float32)  # f/b in [1/2, 2]: f - b exact
    d, err = exact_offsets(b, f)
    assert np.array_equal(b + d, f) and not err.any()


def test_exact_offsets_unreachable_tie():
    # u = 2^-29 is the spacing of float32 in [2^-6, 2^-5); b = 1.5 u; f = 1.5 * 2^-6 + u, an
    # odd multiple of u in the middle of that binade.  Every offset d near f - b is a multiple
    # of u, so b + d is a tie between two multiples of u and rounds to the even one, never f
    u = 2.0**-29
    b = np.array([1.5 * u], np.float32)
    f = np.array([1.5 * 2.0**-6 + u], np.float32)
    d, err = exact_offsets(b, f)
    assert abs(float(err[0])) == u


def test_sparse_targets_when_most_vertices_stay(tmp_path, trout):
    body, V0, frames, _ = trout
    still = V0[:, 0] < 0.3
    moved = [np.where(still[:, None], V0, Vk) for Vk in frames[:3]]
    sparse, dense = tmp_path / "s.glb", tmp_path / "d.glb"
    rs = write_glb(sparse, V0, body.F, moved, TIMES[:3], normals=False)
    rd = write_glb(dense, V0, body.F, moved, TIMES[:3], normals=False, sparse=False)
    assert rs.sparse_targets == 3 and rd.sparse_targets == 0 and rs.bytes < rd.bytes
    (ds, acs), (dd, acd) = read_glb(sparse), read_glb(dense)
    for ts, td in zip(ds["meshes"][0]["primitives"][0]["targets"],
                      dd["meshes"][0]["primitives"][0]["targets"], strict=True):
        assert np.array_equal(acs(ts["POSITION"]), acd(td["POSITION"]))
        assert "sparse" in ds["accessors"][ts["POSITION"]]


def test_velocities(tmp_path, trout):
    body, V0, frames, U = trout
    path = tmp_path / "v.glb"
    write_glb(path, V0, body.F, frames[:2], TIMES[:2], velocities=U[:2])
    doc, acc = read_glb(path)
    prim = doc["meshes"][0]["primitives"][0]
    assert not acc(prim["attributes"]["_VELOCITY"]).any()
    assert np.array_equal(acc(prim["targets"][1]["_VELOCITY"]), U[1].astype(np.float32))


@pytest.mark.parametrize(("change", "error", "match"), [
    ({"frames": "short"}, OutputError, "only 2 frames"),
    ({"frames": "long"}, OutputError, "more frames"),
    ({"times": [0.0, 0.0, 0.1]}, OutputError, "strictly increasing"),
    ({"period": 0.05}, OutputError, "period"),
    ({"interpolation": "CUBICSPLINE"}, OutputError, "interpolation"),
    ({"unit": -1.0}, OutputError, "unit"),
    ({"parts": "bad"}, OutputError, "no name"),
    ({"frames": "nan"}, MeshDefectError, "not finite"),
    ({"F": "out"}, OutputError, "faces F index"),
])
def test_bad_input(tmp_path, trout, change, error, match):
    body, V0, frames, _ = trout
    kw = {"frames": frames[:3], "times": TIMES[:3], "F": body.F}
    kw.update(change)
    if kw["frames"] == "short":
        kw["frames"] = frames[:2]
    elif kw["frames"] == "long":
        kw["frames"] = frames[:4]
    elif kw["frames"] == "nan":
        kw["frames"] = [frames[0], np.full_like(V0, np.nan), frames[2]]
    if kw.get("parts") == "bad":
        kw["parts"] = np.full(len(V0), 2)
    if isinstance(kw["F"], str):
        kw["F"] = body.F + len(V0)
    F, fr, times = kw.pop("F"), kw.pop("frames"), kw.pop("times")
    with pytest.raises(error, match=match):
        write_glb(tmp_path / "x.glb", V0, F, fr, times, **kw)
    assert list(tmp_path.iterdir()) == []  # nothing left behind, not even a temporary


def test_khronos_validator(tmp_path, trout, trout_glb):
    body, V0, frames, U = trout
    variants = {"dense": trout_glb[0]}
    variants["step_velocity"] = tmp_path / "sv.glb"
    write_glb(variants["step_velocity"], V0, body.F, frames, TIMES, velocities=U,
              interpolation="STEP", parts=(V0[:, 0] > 0.2).astype(int),
              part_names=["head", "tail"], unit=0.001, up=(1, 0, 0))
    variants["sparse"] = tmp_path / "sp.glb"
    still = V0[:, 0] < 0.3
    write_glb(variants["sparse"], V0, body.F, [np.where(still[:, None], V0, Vk) for Vk in frames],
              TIMES)
    variants["metres_y_up"] = tmp_path / "my.glb"  # no matrix: the identity is the default
    write_glb(variants["metres_y_up"], V0, body.F, frames[:2], TIMES[:2], up=(0, 1, 0))
    assert "matrix" not in read_glb(variants["metres_y_up"])[0]["nodes"][0]
    for name, path in variants.items():
        issues = validate(path)["issues"]
        assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), (name, issues["messages"])
        print(f"validator {name}: {issues['numErrors']} errors, {issues['numWarnings']} warnings, "
              f"{issues['numInfos']} infos, {issues['numHints']} hints")


def test_blender_imports_the_frames(tmp_path, trout, trout_glb):
    body, V0, frames, _ = trout
    path, _ = trout_glb
    mid = FRAMES // 2
    # frames 0, K/2, K-1, and half-way through the closing interval [t_{K-1}, T]
    times = [TIMES[0], TIMES[mid], TIMES[-1], (TIMES[-1] + PERIOD) / 2]
    out = blender_frames(path, times, tmp_path)
    assert int(out["mesh_objects"]) == 1 and int(out["vertices"]) == len(V0)  # matched by order
    assert "_PART" in out["attributes"].tolist()
    stl = [Vk.astype(np.float32).astype(float) for Vk in frames]  # the STL frames
    want = [stl[0], stl[mid], stl[-1], (stl[-1] + stl[0]) / 2]
    err = [float(np.abs(w - got).max()) for w, got in zip(want, out["world"], strict=True)]
    print(f"Blender glb max |difference| (m) at frames 0, K/2, K-1, closing mid-point: {err}")
    assert max(err) <= 1e-5


def test_blender_reads_unit_and_up_axis(tmp_path, trout):
    # A centimetre, +y-up output: the node's matrix scales by 0.01 and leaves +y up, and
    # Blender turns glTF's +Y up into its +Z up, so its world coordinates are the body frame's
    # metres (dorsal +z).
    body, _, _, _ = trout
    method = undulate.fish_deformation(body, undulate.trout_wave(), method="length-corrected")
    poses = [method.pose(k / 4).V for k in range(4)]
    path = tmp_path / "cm.glb"
    write_glb(path, centimetre_y_up(body.V), body.F, [centimetre_y_up(P) for P in poses],
              np.arange(4) / 4, unit=0.01, up=CM_Y_UP[2])
    out = blender_frames(path, [0.0, 0.5], tmp_path)
    err = [float(np.abs(poses[k] - got).max()) for k, got in zip((0, 2), out["world"], strict=True)]
    assert max(err) <= 1e-5, err


def test_normal_kernel_matches_the_numpy_reference(trout):
    body, V0, frames, _ = trout
    unused = np.vstack([V0, [[1.0, 2.0, 3.0]]])  # a vertex in no face: (0, 0, 1) in both
    for V in (V0, frames[3], unused):
        assert np.allclose(gltf_nb.vertex_normals(V, body.F), vertex_normals(V, body.F),
                           rtol=0, atol=1e-12)
    assert np.array_equal(gltf_nb.vertex_normals(unused, body.F)[-1], [0, 0, 1])
