"""glTF and GLB files checked before trimesh reads them: buffers beside the model, sizes."""

from __future__ import annotations

import base64
import json
import os
import struct
import threading

import numpy as np
import pytest

from undulate.errors import MeshReadError
from undulate.mesh.io import gltf_input
from undulate.mesh.io.formats import read_surface
from undulate.mesh.io.gltf_input import checked_gltf, data_uri_bytes, glb_chunks

# a tetrahedron: indices (uint32) then positions (float32)
V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], "<f4")
F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], "<u4")
BLOB = F.tobytes() + V.tobytes()


def _tree(uri="tet.bin", **extra) -> dict:
    buffer = {"byteLength": len(BLOB)} | ({"uri": uri} if uri is not None else {})
    tree = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0}]}],
        "buffers": [buffer],
        "bufferViews": [{"buffer": 0, "byteLength": F.nbytes},
                        {"buffer": 0, "byteOffset": F.nbytes, "byteLength": V.nbytes}],
        "accessors": [{"bufferView": 0, "componentType": 5125, "count": F.size,
                       "type": "SCALAR"},
                      {"bufferView": 1, "componentType": 5126, "count": len(V),
                       "type": "VEC3"}],
    }
    tree.update(extra)
    return tree


def _glb(tree: dict, blob: bytes | None) -> bytes:
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    body = struct.pack("<II", len(text), 0x4E4F534A) + text
    if blob is not None:
        body += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(body)) + body


def _model(tmp_path, tree, name="tet.gltf"):
    p = tmp_path / name
    p.write_text(json.dumps(tree))
    return p


def test_a_model_with_its_buffer_beside_it_reads(tmp_path):
    (tmp_path / "tet.bin").write_bytes(BLOB)
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "tet.bin").write_bytes(BLOB)
    for uri in ("tet.bin", "data/tet.bin", "data%2Ftet.bin", "./tet.bin"):
        s = read_surface(_model(tmp_path, _tree(uri)))
        assert np.array_equal(s.F, F) and np.array_equal(s.V, V.astype(float))
    uri = "data:application/octet-stream;base64," + base64.b64encode(BLOB).decode()
    assert len(read_surface(_model(tmp_path, _tree(uri))).F) == 4
    glb = tmp_path / "tet.glb"
    glb.write_bytes(_glb(_tree(None), BLOB))
    assert np.array_equal(read_surface(glb).F, F)


@pytest.mark.parametrize("uri", ["../tet.bin", "/etc/passwd", "file:///etc/passwd",
                                 "https://example.com/tet.bin", "data/../../tet.bin", ""])
def test_a_buffer_outside_the_models_folder_is_refused(tmp_path, uri):
    (tmp_path / "tet.bin").write_bytes(BLOB)
    (tmp_path / "model").mkdir()
    p = _model(tmp_path / "model", _tree(uri))
    with pytest.raises(MeshReadError, match="beside the model") as info:
        read_surface(p)
    assert str(p) in str(info.value) and "\n" not in str(info.value)


def test_a_link_beside_the_model_that_leads_out_is_refused(tmp_path):
    (tmp_path / "tet.bin").write_bytes(BLOB)
    (tmp_path / "model").mkdir()
    (tmp_path / "model" / "tet.bin").symlink_to(tmp_path / "tet.bin")
    with pytest.raises(MeshReadError, match="link that leads outside"):
        read_surface(_model(tmp_path / "model", _tree()))


def test_a_buffer_that_is_a_fifo_is_refused_without_blocking(tmp_path):
    os.mkfifo(tmp_path / "tet.bin")
    p = _model(tmp_path, _tree())
    out = {}
    th = threading.Thread(target=lambda: out.setdefault(
        "err", pytest.raises(MeshReadError, read_surface, p)), daemon=True)
    th.start()
    th.join(120)  # generous: only a blocked open takes this long
    assert not th.is_alive(), "reading the buffer blocked"
    assert "buffer 0" in str(out["err"].value) and "FIFO" in str(out["err"].value)


def test_images_are_not_read(tmp_path):
    (tmp_path / "tet.bin").write_bytes(BLOB)
    os.mkfifo(tmp_path / "skin.png")  # a read would block
    tree = _tree(images=[{"uri": "skin.png"}], textures=[{"source": 0}],
                 materials=[{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}])
    tree["meshes"][0]["primitives"][0]["material"] = 0
    assert len(read_surface(_model(tmp_path, tree)).F) == 4


@pytest.mark.parametrize("edit, match", [
    (lambda t: t["buffers"][0].update(byteLength=10**9), "states byteLength 1,000,000,000"),
    (lambda t: t["bufferViews"][1].update(byteLength=10**6), "reaches byte"),
    (lambda t: t["accessors"][1].update(count=10**6), "its bufferView 1 has"),
    (lambda t: t["accessors"][1].update(bufferView=7), "does not exist"),
    (lambda t: t["accessors"][1].update(count=-1), "no valid count"),
    (lambda t: t["accessors"].append({"componentType": 5126, "count": 10**10, "type": "VEC3"}),
     "declares 10,000,000,000 values without a buffer"),
    (lambda t: t["nodes"][0].update(children=[0]), "its own ancestor"),
    (lambda t: t.update(buffers={"uri": "tet.bin"}), "not a list"),
])
def test_sizes_the_file_states_are_checked_before_anything_is_allocated(tmp_path, edit, match):
    (tmp_path / "tet.bin").write_bytes(BLOB)
    tree = _tree()
    edit(tree)
    with pytest.raises(MeshReadError, match=match):
        checked_gltf(tmp_path / "tet.gltf", json.dumps(tree).encode(), binary_format=False)


def test_instances_count_towards_the_triangle_limit(tmp_path, monkeypatch):
    """Nodes that share children are counted without walking every path (2^40 here)."""
    (tmp_path / "tet.bin").write_bytes(BLOB)
    nodes = [{"mesh": 0}] + [{"children": [k, k]} for k in range(40)]
    tree = _tree(nodes=nodes, scenes=[{"nodes": [40]}])
    with pytest.raises(MeshReadError, match="more than 20,000,000 triangles"):
        checked_gltf(tmp_path / "tet.gltf", json.dumps(tree).encode(), binary_format=False)
    monkeypatch.setattr(gltf_input, "MAX_TRIANGLES", 16)
    tree = _tree(nodes=[{"mesh": 0}, {"children": [0, 0]}, {"children": [1, 1]}],
                 scenes=[{"nodes": [2]}])  # 4 instances of 4 triangles: at the limit
    assert checked_gltf(tmp_path / "tet.gltf", json.dumps(tree).encode(),
                        binary_format=False) == {"tet.bin": BLOB}


@pytest.mark.parametrize("data, match", [
    (b"glTF", "shorter than the 12-byte"),
    (b"GLTF" + bytes(8), "no 'glTF'"),
    (struct.pack("<III", 0x46546C67, 1, 12), "version 1"),
    (struct.pack("<III", 0x46546C67, 2, 4000), "states 4,000 bytes but the file has 12"),
    (struct.pack("<IIIII", 0x46546C67, 2, 20, 4_000_000_000, 0x4E4F534A),
     "states 4,000,000,000 bytes but only 0 follow"),
    (struct.pack("<IIIII", 0x46546C67, 2, 24, 4, 0x004E4942) + bytes(4), "JSON chunk"),
])
def test_glb_chunks_lie_inside_the_file(data, match):
    with pytest.raises(MeshReadError, match=match):
        glb_chunks(data)


def test_data_uri_size_is_known_before_decoding():
    payload = base64.b64encode(bytes(3000)).decode()
    assert data_uri_bytes("data:;base64," + payload) == bytes(3000)
    with pytest.raises(MeshReadError, match="3,000 bytes is more than the 2,999"):
        data_uri_bytes("data:;base64," + payload, cap=2999)
    with pytest.raises(MeshReadError, match="not valid base64"):
        data_uri_bytes("data:;base64,@@@@")
    assert data_uri_bytes("data:,%00%01a") == b"\x00\x01a"
    with pytest.raises(MeshReadError, match="no ','"):
        data_uri_bytes("data:base64")


def test_not_json_says_so_without_its_content(tmp_path):
    p = tmp_path / "tet.gltf"
    p.write_bytes(b"\xff\xfe secret \x00")
    with pytest.raises(MeshReadError, match="this file is binary") as info:
        read_surface(p)
    assert "secret" not in str(info.value)
    p.write_text("[1, 2]")
    with pytest.raises(MeshReadError, match="a list, not an object"):
        read_surface(p)
