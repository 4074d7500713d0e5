"""Loading meshes: PLY header counts against the file, OBJ and PLY read from their bytes."""

from __future__ import annotations

import os
import threading

import numpy as np
import pytest
import trimesh

from undulate.errors import MeshReadError
from undulate.mesh.io.read import check_ply_header, load_mesh

HEADER = ("ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty float x\nproperty float y\n"
          "property float z\nelement face {nf}\nproperty list uchar int vertex_indices\n"
          "end_header\n")


def _box():
    m = trimesh.creation.box(extents=(1.0, 2.0, 3.0))
    return np.asarray(m.vertices), np.asarray(m.faces)


@pytest.mark.parametrize("encoding", ["ascii", "binary_little_endian"])
def test_a_ply_whose_header_holds_reads(tmp_path, encoding):
    V, F = _box()
    p = tmp_path / "b.ply"
    p.write_bytes(trimesh.Trimesh(V, F, process=False).export(file_type="ply",
                                                              encoding=encoding.split("_")[0]))
    check_ply_header(p, p.read_bytes())
    V2, F2 = load_mesh(p)
    assert len(F2) == len(F)


@pytest.mark.parametrize("fmt, nv, nf, body, match", [
    ("ascii", 4_000_000_000, 1, b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
     "declares 4,000,000,000 vertex elements"),
    ("binary_little_endian", 3, 2_000_000, bytes(36 + 13), "declares 2,000,000 face elements"),
])
def test_a_ply_header_that_claims_more_than_the_file_holds_is_refused(tmp_path, fmt, nv, nf,
                                                                     body, match):
    p = tmp_path / "h.ply"
    p.write_bytes(HEADER.format(fmt=fmt, nv=nv, nf=nf).encode() + body)
    with pytest.raises(MeshReadError, match=match) as info:
        load_mesh(p)
    assert str(p) in str(info.value)


def test_a_ply_without_its_header_is_refused(tmp_path):
    p = tmp_path / "n.ply"
    p.write_bytes(b"ply\nformat ascii 1.0\n" + b"0 " * 40000)
    with pytest.raises(MeshReadError, match="no PLY header"):
        load_mesh(p)
    (tmp_path / "e.ply").write_bytes(b"")
    with pytest.raises(MeshReadError, match="the file is empty"):
        load_mesh(tmp_path / "e.ply")


def test_an_obj_whose_material_library_is_a_fifo_reads_without_blocking(tmp_path):
    V, F = _box()
    p = tmp_path / "b.obj"
    p.write_text("mtllib skin.mtl\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in V)
                 + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F))
    os.mkfifo(tmp_path / "skin.mtl")  # opened, it would block the reader for ever
    out = {}
    th = threading.Thread(target=lambda: out.setdefault("mesh", load_mesh(p)), daemon=True)
    th.start()
    th.join(120)  # generous: only a blocked open takes this long
    assert not th.is_alive(), "reading the OBJ opened its material library"
    assert len(out["mesh"][1]) == len(F)
