"""Hostile but realistic inputs to the readers: meshes, files a configuration names, signals.

Each row of :data:`CASES` is run by the harness (:mod:`hostile`): a glTF whose buffer is a
FIFO or lies outside its folder, compressed VTK blocks that inflate to gigabytes, headers
that claim billions of cells, a motion table that is some other file, an optional
dependency that is missing, a SIGTERM while ``prepare`` or ``check`` starts.  The class of
each row (what it would be when the behaviour regresses) is in ``extra["class"]``.
``python tests/test_hostile_readers.py OUT.md`` writes the table of what every row does now.
"""

from __future__ import annotations

import base64
import json
import lzma
import os
import signal
import struct
import subprocess
import sys
import tempfile
import time
import zlib
from pathlib import Path

import numpy as np
import pytest

import hostile
from hostile import PACKAGE_ROOT, Case, check_row, finish, is_root, spawn, table

SECRET = "the user's secret: hunter2"


# ------------------------------------------------------------------------ glTF and GLB
def _trout_arrays(w):
    V, F = w.trout()
    return np.asarray(V, "<f4"), np.asarray(F, "<u4")


def _gltf_tree(V, F, uri, **extra) -> tuple[dict, bytes]:
    """A glTF 2.0 tree of one indexed triangle mesh, and its buffer (indices, then positions)."""
    idx, pos = F.tobytes(), V.tobytes()
    blob = idx + pos
    buffer = {"byteLength": len(blob)}
    if uri is not None:
        buffer["uri"] = uri
    tree = {
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "name": "fish"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 1}, "indices": 0}]}],
        "buffers": [buffer],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": len(idx), "target": 34963},
            {"buffer": 0, "byteOffset": len(idx), "byteLength": len(pos), "target": 34962}],
        "accessors": [
            {"bufferView": 0, "componentType": 5125, "count": int(F.size), "type": "SCALAR"},
            {"bufferView": 1, "componentType": 5126, "count": len(V), "type": "VEC3",
             "min": V.min(axis=0).tolist(), "max": V.max(axis=0).tolist()}],
    }
    tree.update(extra)
    return tree, blob


def _gltf(w, uri="fish.bin", *, name="fish.gltf", write_buffer=True, edit=None) -> Path:
    """``name`` and (unless ``write_buffer`` is False) its buffer file ``uri``."""
    tree, blob = _gltf_tree(*_trout_arrays(w), uri)
    if edit is not None:
        edit(tree, blob)
    if write_buffer:
        w.file(uri, blob)
    return w.file(name, json.dumps(tree))


def _glb_bytes(tree: dict, blob: bytes | None, *, json_length=None) -> bytes:
    text = json.dumps(tree).encode()
    text += b" " * (-len(text) % 4)
    chunks = struct.pack("<II", len(text) if json_length is None else json_length,
                         0x4E4F534A) + text
    if blob is not None:
        blob += b"\0" * (-len(blob) % 4)
        chunks += struct.pack("<II", len(blob), 0x004E4942) + blob
    return struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks


def _gltf_buffer_fifo(w):
    p = _gltf(w, write_buffer=False)
    os.mkfifo(w.root / "fish.bin")
    return ["check", p], p


def _gltf_buffer_fifo_prepare(w):
    p = _gltf(w, write_buffer=False)
    os.mkfifo(w.root / "fish.bin")
    return ["prepare", p, "--out", w.root / "fixed.stl"], p


def _glb_external_buffer_fifo(w):
    tree, _ = _gltf_tree(*_trout_arrays(w), "fish.bin")
    os.mkfifo(w.root / "fish.bin")
    p = w.file("fish.glb", _glb_bytes(tree, None))
    return ["check", p], p


def _gltf_image_fifo(w):
    def edit(tree, blob):
        tree["images"] = [{"uri": "skin.png"}]
        tree["textures"] = [{"source": 0}]
        tree["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]
        tree["meshes"][0]["primitives"][0]["material"] = 0

    p = _gltf(w, edit=edit)
    os.mkfifo(w.root / "skin.png")
    return ["check", p], None


def _gltf_run_buffer_fifo(w):
    _gltf(w, write_buffer=False)
    os.mkfifo(w.root / "fish.bin")
    cfg = w.fish("fish.gltf")
    return w.run(cfg), w.root / "fish.gltf"


def _gltf_uri_parent(w):
    _, blob = _gltf_tree(*_trout_arrays(w), None)
    w.file("elsewhere/fish.bin", blob)
    p = _gltf(w, "../elsewhere/fish.bin", name="model/fish.gltf", write_buffer=False)
    return ["check", p], p


def _gltf_uri_passwd(w):
    p = _gltf(w, "../../../../../../../../etc/passwd", write_buffer=False)
    return ["check", p], p


def _gltf_uri_absolute(w):
    _, blob = _gltf_tree(*_trout_arrays(w), None)
    other = w.file("elsewhere/fish.bin", blob)
    p = _gltf(w, str(other), name="model/fish.gltf", write_buffer=False)
    return ["check", p], p


def _gltf_uri_file_scheme(w):
    _, blob = _gltf_tree(*_trout_arrays(w), None)
    other = w.file("elsewhere/fish.bin", blob)
    p = _gltf(w, other.as_uri(), name="model/fish.gltf", write_buffer=False)
    return ["check", p], p


def _gltf_uri_web(w):
    p = _gltf(w, "https://example.com/fish.bin", write_buffer=False)
    return ["check", p], p


def _gltf_buffer_missing(w):
    p = _gltf(w, write_buffer=False)
    return ["check", p], p


def _gltf_buffer_short(w):
    p = _gltf(w)
    blob = (w.root / "fish.bin").read_bytes()
    (w.root / "fish.bin").write_bytes(blob[: len(blob) // 2])
    return ["check", p], p


def _gltf_not_json(w):
    p = w.file("fish.gltf", bytes(range(256)) * 8)
    return ["check", p], p


def _gltf_bufferless_accessor(w):
    def edit(tree, blob):
        tree["accessors"][1] = {"componentType": 5126, "count": 200_000_000_000, "type": "VEC3"}

    p = _gltf(w, edit=edit)
    return ["check", p], p


def _glb_json_length_huge(w):
    tree, blob = _gltf_tree(*_trout_arrays(w), None)
    p = w.file("fish.glb", _glb_bytes(tree, blob, json_length=4_000_000_000))
    return ["check", p], p


def _glb_truncated(w):
    tree, blob = _gltf_tree(*_trout_arrays(w), None)
    data = _glb_bytes(tree, blob)
    p = w.file("fish.glb", data[: len(data) - 3000])
    return ["check", p], p


# ------------------------------------------------------------------------ VTK
_VTP = ('<?xml version="1.0"?>\n<VTKFile type="{kind}" version="1.0" byte_order="LittleEndian" '
        'header_type="UInt32" compressor="{compressor}">\n<{kind}>\n<Piece NumberOfPoints="3" '
        '{cells}="1">\n<Points>\n<DataArray type="Float32" NumberOfComponents="3" '
        'format="binary">\n{points}\n</DataArray>\n</Points>\n</Piece>\n</{kind}>\n</VTKFile>\n')


def _compressed_array(blocks: list[bytes], block: int, last: int, declared: int) -> str:
    """Base64 text of a compressed VTK XML array: header, then the blocks."""
    head = np.array([declared, block, last] + [len(b) for b in blocks], "<u4").tobytes()
    return base64.b64encode(head).decode() + base64.b64encode(b"".join(blocks)).decode()


def _vtp_many_blocks(w):
    """4.9 GB declared in 150,000 blocks of 32 KiB of zeros: a 10 MB file."""
    block = 32768
    z = zlib.compress(bytes(block), 9)
    n = 150_000
    text = _compressed_array([z] * n, block, block, n)
    p = w.file("fish.vtp", _VTP.format(kind="PolyData", compressor="vtkZLibDataCompressor",
                                       cells="NumberOfPolys", points=text))
    return ["check", p], p


def _zlib_zeros(mebibytes: int) -> bytes:
    """A zlib stream of ``mebibytes`` MiB of zeros, built without compressing them."""
    c = zlib.compressobj(9)
    segs = [c.compress(bytes(1 << 20)) + c.flush(zlib.Z_SYNC_FLUSH) for _ in range(3)]
    tail = c.flush()[:-4]
    adler = (((mebibytes << 20) % 65521) << 16) | 1  # adler32 of that many zero bytes
    return segs[0] + segs[1] + segs[2] * (mebibytes - 2) + tail + struct.pack(">I", adler)


def _vtp_one_block_bomb(w):
    """One block stated as 32 KiB that inflates to 5 GiB (a 5 MB file)."""
    text = _compressed_array([_zlib_zeros(5 * 1024)], 32768, 32768, 1)
    p = w.file("fish.vtp", _VTP.format(kind="PolyData", compressor="vtkZLibDataCompressor",
                                       cells="NumberOfPolys", points=text))
    return ["check", p], p


def _vtu_lzma_blocks(w):
    block = 1 << 20
    z = lzma.compress(bytes(block))
    n = 5000
    text = _compressed_array([z] * n, block, block, n)
    p = w.file("fish.vtu", _VTP.format(kind="UnstructuredGrid", compressor="vtkLZMADataCompressor",
                                       cells="NumberOfCells", points=text))
    return ["check", p], p


def _vtk_polygons_huge(w):
    p = w.file("fish.vtk", "# vtk DataFile Version 3.0\nhostile\nASCII\nDATASET POLYDATA\n"
               "POINTS 3 float\n0 0 0 1 0 0 0 1 0\nPOLYGONS 4000000000 4\n3 0 1 2\n")
    return ["check", p], p


def _vtk_cells_huge_binary(w):
    head = (b"# vtk DataFile Version 3.0\nhostile\nBINARY\nDATASET UNSTRUCTURED_GRID\n"
            b"POINTS 3 float\n" + np.array([0, 0, 0, 1, 0, 0, 0, 1, 0], ">f4").tobytes()
            + b"\nCELLS 4000000000 4\n" + np.array([3, 0, 1, 2], ">i4").tobytes()
            + b"\nCELL_TYPES 4000000000\n" + np.array([5], ">i4").tobytes() + b"\n")
    p = w.file("fish.vtk", head)
    return ["check", p], p


def _vtk_empty(w):
    p = w.file("fish.vtk", b"")
    return ["check", p], p


def _vtp_binary_garbage(w):
    p = w.file("fish.vtp", np.random.default_rng(1).bytes(4000))
    return ["check", p], p


# ------------------------------------------------------------------------ PLY, OFF, OBJ
def _ply_vertices_huge(w):
    p = w.file("fish.ply", "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\n"
               "property float y\nproperty float z\nelement face 1\nproperty list uchar int "
               "vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    return ["check", p], p


def _off_faces_huge(w):
    p = w.file("fish.off", "OFF\n4 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n"
               "3 0 3 2\n3 1 2 3\n")
    return ["check", p], p


def _off_binary_garbage(w):
    p = w.file("fish.off", b"OFF\n" + np.random.default_rng(2).bytes(4000))
    return ["check", p], p


def _ply_empty(w):
    p = w.file("fish.ply", b"")
    return ["check", p], p


def _obj_mtllib_fifo(w):
    V, F = w.trout()
    text = ("mtllib fish.mtl\n" + "".join(f"v {x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
            + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F))
    p = w.file("fish.obj", text)
    os.mkfifo(w.root / "fish.mtl")
    return ["check", p], None


def _prepare_faces_huge(w):
    return ["prepare", w.mesh(), "--out", w.root / "fixed.stl", "--faces",
            "1000000000000"], None


# ------------------------------------------------------------------------ motion.table
def _table_cfg(w, table_line: str):
    w.mesh()
    return w.fish(extra=f"[motion]\n{table_line}\ndegree = 4\nharmonics = 1\n")


def _table_fifo(w):
    os.mkfifo(w.root / "wave.csv")
    cfg = _table_cfg(w, 'table = "wave.csv"')
    return w.run(cfg), w.root / "wave.csv"


def _table_other_file(w):
    w.file("notes.txt", SECRET + "\n")
    cfg = _table_cfg(w, 'table = "notes.txt"')
    return w.run(cfg), w.root / "notes.txt"


def _table_bad_cell(w):
    w.file("wave.csv", "X,t,f\n-0.1,0," + SECRET + "\n0.1,0,0\n")
    cfg = _table_cfg(w, 'table = "wave.csv"')
    return w.run(cfg), w.root / "wave.csv"


def _secret_not_echoed(w, outcome):
    assert "hunter2" not in outcome.stderr, "the message prints the content of the file"


def _table_folder(w):
    (w.root / "wave.csv").mkdir()
    cfg = _table_cfg(w, 'table = "wave.csv"')
    return w.run(cfg), w.root / "wave.csv"


def _table_dangling(w):
    (w.root / "wave.csv").symlink_to(w.root / "gone.csv")
    cfg = _table_cfg(w, 'table = "wave.csv"')
    return w.run(cfg), w.root / "wave.csv"


def _table_empty(w):
    w.file("wave.csv", "")
    cfg = _table_cfg(w, 'table = "wave.csv"')
    return w.run(cfg), w.root / "wave.csv"


def _table_binary(w):
    w.file("wave.csv", np.random.default_rng(3).bytes(2000))
    cfg = _table_cfg(w, 'table = "wave.csv"')
    return w.run(cfg), w.root / "wave.csv"


def _table_number(w):
    cfg = _table_cfg(w, "table = 3")
    return w.run(cfg), cfg


def _mesh_path_empty(w):
    cfg = w.file("run.toml", '[mesh]\npath = ""\n')
    return w.run(cfg), cfg


# ------------------------------------------------------------------------ keys of a human
def _fish_landmarks_auto(w):
    w.mesh()
    cfg = w.fish(extra='[body]\nlandmarks = "auto"\n')
    return w.run(cfg), cfg


def _fish_parts(w):
    w.mesh()
    np.save(w.root / "parts.npy", np.zeros(2000, np.int64))
    cfg = w.fish(extra='[body]\nparts = "parts.npy"\n')
    return w.run(cfg), cfg


def _fish_kick(w):
    w.mesh()
    cfg = w.fish(extra="[kick]\nfrequency = 2.0\n")
    return w.run(cfg), cfg


def _parts_huge_header(w):
    from undulate.body.swimmer import bundled_swimmer_dir

    labels = np.load(bundled_swimmer_dir() / "female_streamline.face_parts.npy")
    head = np.lib.format.header_data_from_array_1_0(labels)
    head["shape"] = (4_000_000_000,)
    with open(w.root / "parts.npy", "wb") as fh:
        np.lib.format.write_array_header_1_0(fh, head)
        fh.write(labels.tobytes())
    cfg = w.swimmer(parts="parts.npy")
    return w.run(cfg), w.root / "parts.npy"


# ------------------------------------------------------------------------ usd-core missing
def _usd_missing(w):
    fake = w.root / "site" / "pxr"
    fake.mkdir(parents=True)
    (fake / "__init__.py").write_text("raise ImportError('pxr hidden for this test')\n")
    w.mesh()
    w.env = {"PYTHONPATH": f"{w.root / 'site'}{os.pathsep}{PACKAGE_ROOT}"}
    return w.run(w.fish(), "--formats", "stl,usd"), None


def _hint_works(w, outcome):
    assert "undulate[graphics]" not in outcome.stderr, "pip cannot install undulate[graphics]"
    assert not w.out.exists(), "the output folder was created before the check"


# ------------------------------------------------------------------------ SIGTERM
def _mapped(pid: int, fragment: str) -> bool:
    try:
        return fragment in Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return False


def _drive_sigterm_at(wait):
    """A driver: start the row, wait until ``wait(w, proc)`` is true, send SIGTERM."""
    def drive(case, w, argv):
        proc = spawn(argv, w.cwd, env=w.env)
        deadline = time.monotonic() + hostile.TIMEOUT
        while time.monotonic() < deadline and proc.poll() is None and not wait(w, proc):
            time.sleep(0.005)
        proc.send_signal(signal.SIGTERM)
        return finish(proc)
    return drive


def _numpy_loaded(w, proc):
    """The process is importing the command modules (numpy's core is mapped)."""
    return _mapped(proc.pid, "_multiarray_umath")


def _numba_compiling(w, proc):
    """numba has written its first compiled kernel to an empty cache: it is compiling."""
    return any(Path(w.env["NUMBA_CACHE_DIR"]).rglob("*.nbi"))


def _meshfix_loaded(w, proc):
    """``prepare`` has read the mesh and started filling its holes (MeshFix is mapped)."""
    return _mapped(proc.pid, "pymeshfix")


DRIVERS = {"sigterm-imports": _drive_sigterm_at(_numpy_loaded),
           "sigterm-numba": _drive_sigterm_at(_numba_compiling),
           "sigterm-repairs": _drive_sigterm_at(_meshfix_loaded)}


def _prepare_holed(w):
    V, F = w.trout()
    p = w.mesh("holed.stl", V, F[40:])  # 40 faces gone: MeshFix has holes to fill
    return ["prepare", p, "--out", w.root / "fixed.stl", "--faces", "30000"], None


def _prepare_fresh_numba(w):
    cache = Path(tempfile.mkdtemp(prefix="numba-"))
    w.cleanups.append(lambda: subprocess.run(["rm", "-rf", str(cache)], check=False))
    w.env = {"NUMBA_CACHE_DIR": str(cache)}
    return _prepare_holed(w)


def _check_start(w):
    return ["check", w.mesh()], None


def _landmarks_start(w):
    from undulate.body.swimmer import bundled_swimmer_dir

    src = bundled_swimmer_dir() / "female_streamline.stl"
    return ["landmarks", src, "--out", w.root / "found.landmarks.json"], None


def _nothing_written(w, outcome):
    assert not (w.root / "fixed.stl").exists() and not (w.root / "found.landmarks.json").exists()
    assert not [p for p in w.root.rglob("*") if ".tmp" in p.name], "a temporary file is left"


# ------------------------------------------------------------------------ the rows
def _row(id, title, build, code, fragment, cls, **kw):
    return Case(id, title, build, code, fragment, extra={"class": cls}, **kw)


SUB = {"mode": "subprocess"}
CASES = [
    # hangs: every path a file names is a regular file, read without blocking
    _row("gltf-buffer-fifo", "check a .gltf whose buffer uri names a FIFO", _gltf_buffer_fifo,
         3, "fifo", "hang", **SUB),
    _row("gltf-buffer-fifo-prepare", "prepare a .gltf whose buffer is a FIFO",
         _gltf_buffer_fifo_prepare, 3, "fifo", "hang", **SUB),
    _row("gltf-buffer-fifo-run", "run a fish whose .gltf buffer is a FIFO", _gltf_run_buffer_fifo,
         3, "fifo", "hang", **SUB),
    _row("glb-buffer-fifo", "a .glb whose external buffer is a FIFO", _glb_external_buffer_fifo,
         3, "fifo", "hang", **SUB),
    _row("gltf-image-fifo", "a .gltf whose texture image is a FIFO (images are not read)",
         _gltf_image_fifo, 0, "", "hang", **SUB),
    _row("table-fifo", "motion.table names a FIFO", _table_fifo, 7, "fifo", "hang", **SUB),
    # buffers beside the file
    _row("gltf-uri-parent", "a .gltf buffer uri '../elsewhere/fish.bin'", _gltf_uri_parent, 3,
         "beside", "misleading message"),
    _row("gltf-uri-passwd", "a .gltf buffer uri '../../../etc/passwd'", _gltf_uri_passwd, 3,
         "beside", "misleading message"),
    _row("gltf-uri-absolute", "a .gltf buffer uri that is an absolute path", _gltf_uri_absolute,
         3, "beside", "misleading message"),
    _row("gltf-uri-file-scheme", "a .gltf buffer uri file:///...", _gltf_uri_file_scheme, 3,
         "beside", "misleading message"),
    _row("gltf-uri-web", "a .gltf buffer uri https://...", _gltf_uri_web, 3, "beside",
         "misleading message"),
    _row("gltf-buffer-missing", "a .gltf whose buffer file is missing", _gltf_buffer_missing, 3,
         "no such file", "misleading message"),
    _row("gltf-buffer-short", "a .gltf whose buffer file is cut in half", _gltf_buffer_short, 3,
         "bytes", "misleading message"),
    _row("gltf-not-json", "binary bytes named .gltf", _gltf_not_json, 3, "json",
         "misleading message"),
    # memory: declared sizes against limits and the file's size, before any allocation
    _row("gltf-accessor-huge", "a .gltf accessor of 2e11 values without a buffer",
         _gltf_bufferless_accessor, 3, "accessor", "memory", **SUB),
    _row("glb-json-length-huge", "a .glb whose JSON chunk claims 4 GB", _glb_json_length_huge,
         3, "chunk", "memory", **SUB),
    _row("glb-truncated", "a .glb cut short in its binary chunk", _glb_truncated, 3,
         "truncated", "misleading message"),
    _row("vtp-many-blocks", "a 10 MB .vtp whose 150,000 zlib blocks inflate to 4.9 GB",
         _vtp_many_blocks, 3, "more than", "memory", **SUB),
    _row("vtp-one-block-bomb", "a .vtp zlib block stated as 32 KiB that inflates to 5 GiB",
         _vtp_one_block_bomb, 3, "stated size", "memory", **SUB),
    _row("vtu-lzma-blocks", "a .vtu whose lzma blocks inflate to 5 GiB", _vtu_lzma_blocks, 3,
         "more than", "memory", **SUB),
    _row("vtk-polygons-huge", "a legacy .vtk header claiming 4e9 polygons", _vtk_polygons_huge,
         3, "4,000,000,000", "memory", **SUB),
    _row("vtk-cells-huge-binary", "a binary legacy .vtk claiming 4e9 cells",
         _vtk_cells_huge_binary, 3, "4,000,000,000", "memory", **SUB),
    _row("ply-vertices-huge", "a .ply header claiming 4e9 vertices", _ply_vertices_huge, 3,
         "4,000,000,000", "misleading message", **SUB),
    _row("off-faces-huge", "an .off header claiming 4e9 faces", _off_faces_huge, 3,
         "4,000,000,000", "misleading message", **SUB),
    _row("obj-mtllib-fifo", "an .obj whose material library is a FIFO (materials are not read)",
         _obj_mtllib_fifo, 0, "", "hang", **SUB),
    _row("prepare-faces-huge", "prepare --faces 1000000000000", _prepare_faces_huge, 4,
         "--faces", "memory", **SUB),
    _row("parts-huge-header", "a body.parts .npy whose header claims 4e9 labels",
         _parts_huge_header, 5, "4,000,000,000", "memory", **SUB),
    # one line each: empty, binary, folder, dangling link, a value that is not a path
    _row("vtk-empty", "an empty .vtk", _vtk_empty, 3, "empty", "misleading message"),
    _row("vtp-binary", "random bytes named .vtp", _vtp_binary_garbage, 3, "vtk xml",
         "misleading message"),
    _row("off-binary", "an .off of random bytes after its keyword", _off_binary_garbage, 3,
         "off", "misleading message"),
    _row("ply-empty", "an empty .ply", _ply_empty, 3, "empty", "misleading message"),
    _row("table-other-file", "motion.table names a file that is not a table", _table_other_file,
         7, "x,t,f", "misleading message", check=_secret_not_echoed),
    _row("table-bad-cell", "motion.table with a cell that is not a number", _table_bad_cell, 7,
         "line 2", "misleading message", check=_secret_not_echoed),
    _row("table-folder", "motion.table names a folder", _table_folder, 7, "folder",
         "misleading message"),
    _row("table-dangling-link", "motion.table a dangling symbolic link", _table_dangling, 7,
         "symbolic link", "misleading message"),
    _row("table-empty", "motion.table an empty file", _table_empty, 7, "empty",
         "misleading message"),
    _row("table-binary", "motion.table a binary file", _table_binary, 7, "not a text",
         "traceback"),
    _row("table-number", "motion.table = 3", _table_number, 5, "'motion.table' must be a string",
         "misleading message"),
    _row("mesh-path-empty", 'mesh.path = ""', _mesh_path_empty, 5, "'mesh.path'",
         "misleading message"),
    # human-only keys on a fish, and a missing optional dependency
    _row("fish-landmarks-auto", 'body.landmarks = "auto" on a fish', _fish_landmarks_auto, 5,
         "body.landmarks", "exit-0 nonsense"),
    _row("fish-parts", "body.parts on a fish", _fish_parts, 5, "body.parts", "exit-0 nonsense"),
    _row("fish-kick", "a [kick] table on a fish", _fish_kick, 5, "kick", "exit-0 nonsense"),
    _row("usd-missing", "--formats usd without usd-core", _usd_missing, 9, "pip install usd-core",
         "leftover", check=_hint_works, **SUB),
    # SIGTERM: the quiet 143 from the first instant, nothing written
    _row("sigterm-prepare-imports", "SIGTERM while prepare loads its modules", _prepare_holed,
         143, "interrupted", "traceback", mode="sigterm-imports", check=_nothing_written),
    _row("sigterm-prepare-numba", "SIGTERM while prepare compiles its kernels (first use)",
         _prepare_fresh_numba, 143, "interrupted", "traceback", mode="sigterm-numba",
         check=_nothing_written),
    _row("sigterm-prepare-repairs", "SIGTERM during prepare's repairs", _prepare_holed, 143,
         "interrupted", "traceback", mode="sigterm-repairs", check=_nothing_written),
    _row("sigterm-check-imports", "SIGTERM while check loads its modules", _check_start, 143,
         "interrupted", "traceback", mode="sigterm-imports"),
    _row("sigterm-landmarks-imports", "SIGTERM while landmarks loads its modules",
         _landmarks_start, 143, "interrupted", "traceback", mode="sigterm-imports",
         check=_nothing_written),
]

CLASSES = ("data loss", "hang", "memory", "exit-0 nonsense", "traceback", "leftover",
           "misleading message")


@pytest.mark.parametrize("case", [pytest.param(c, id=c.id) for c in CASES])
def test_hostile_reader_input_is_answered_cleanly(case, row_folder):
    if case.root_only and not is_root():
        pytest.skip("needs root")
    check_row(case, row_folder, DRIVERS)


def test_every_row_has_a_unique_id_and_a_class():
    assert len({c.id for c in CASES}) == len(CASES) >= 22
    assert {c.extra["class"] for c in CASES} <= set(CLASSES)


def misbehaving_by_class(cases, text: str) -> dict[str, int]:
    """Rows of a :func:`hostile.table` that do not give their answer, counted by class.

    A row gives its answer when its exit status is the row's, the first line holds the
    row's fragment, nothing is damaged and its own check passed (the table's last column).
    """
    out = dict.fromkeys(CLASSES, 0)
    rows = {line.split("|")[1].strip(" `"): line for line in text.splitlines()[2:]
            if line.startswith("|")}
    for case in cases:
        cells = [c.strip() for c in rows[case.id].split("|")[1:-1]]
        code, first, damage = cells[2], cells[3].strip("`").lower(), cells[4]
        codes = case.code if isinstance(case.code, tuple) else (case.code,)
        fine = (code in {str(c) for c in codes} and case.fragment.lower() in first
                and damage == "-") or code == "skipped"
        out[case.extra["class"]] += not fine
    return out


if __name__ == "__main__":
    text = table(CASES, DRIVERS)
    counts = misbehaving_by_class(CASES, text)
    text += ("\nRows that do not give their answer, by class: "
             + ", ".join(f"{k} {v}" for k, v in counts.items()) + f" (of {len(CASES)}).\n")
    if len(sys.argv) > 1:
        Path(sys.argv[1]).write_text(text)
    else:
        sys.stdout.write(text)
