"""Reading a surface mesh of any supported format as deduplicated vertices and faces.

:func:`load_mesh` returns the deduplicated ``(V, F)`` of METHODS §0 of any readable
format (STL by :mod:`undulate.mesh.io.stl`, OBJ and PLY through trimesh after
:func:`check_ply_header`, the others by :func:`undulate.mesh.io.formats.read_surface`).
"""

from __future__ import annotations

import io
import os
import re
from pathlib import Path

import numpy as np

from undulate.errors import MeshReadError
from undulate.inputs import check_input_file, read_input_bytes
from undulate.mesh.io.formats import read_surface
from undulate.mesh.io.stl import deduplicate, read_stl
from undulate.mesh.io.surface import FORMATS

SUPPORTED_SUFFIXES = (".stl", ".obj", ".ply", *FORMATS)


def load_mesh(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray]:
    """Read a surface mesh as deduplicated vertices and faces.

    Parameters
    ----------
    path : str or path-like
        ``.stl`` (binary or ASCII, own reader), ``.obj`` or ``.ply`` (through trimesh),
        or any format of :func:`undulate.mesh.io.formats.read_surface` (OFF, glTF, GLB,
        VTP, VTU, legacy VTK).

    Returns
    -------
    V : ndarray of float64, shape (n, 3)
        Distinct vertex positions, in the file's units and axes.
    F : ndarray of int64, shape (m, 3)
        Faces in file order and orientation.

    Raises
    ------
    MeshReadError
        Missing or unreadable file, unknown extension, no faces.

    Notes
    -----
    Vertices with bitwise equal positions are merged (METHODS §0), so an OBJ that repeats a
    position per texture coordinate or normal (UV seams) becomes one closed surface, and an
    STL triangle soup gets its shared vertices.  No face is dropped or reordered.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in SUPPORTED_SUFFIXES:
        raise MeshReadError(
            f"{p}: unknown mesh format {p.suffix or '(no extension)'!r}; "
            f"supported: {', '.join(SUPPORTED_SUFFIXES)}"
        )
    if suffix == ".stl":
        return deduplicate(read_stl(p).triangles)
    check_input_file(p, what="mesh", error=MeshReadError, hint="check the mesh path")
    if suffix in FORMATS:
        s = read_surface(p)
        return deduplicate(s.V[s.F])
    data = read_input_bytes(p, what="mesh", error=MeshReadError, hint="check the mesh path")
    if not data:
        raise MeshReadError(f"{p}: the file is empty; export the mesh again")
    if suffix == ".ply":
        check_ply_header(p, data)
    import trimesh  # imported here: only OBJ and PLY need it

    try:
        mesh = trimesh.load(io.BytesIO(data), file_type=suffix[1:], force="mesh", process=False)
    except Exception as exc:  # trimesh raises many unrelated types on malformed input
        raise MeshReadError(f"{p}: cannot be read as {suffix[1:].upper()} ({exc})") from exc
    faces = np.asarray(getattr(mesh, "faces", np.empty((0, 3))), dtype=np.int64)
    verts = np.asarray(getattr(mesh, "vertices", np.empty((0, 3))), dtype=np.float64)
    if faces.ndim != 2 or faces.shape[0] == 0 or faces.shape[1] != 3:
        raise MeshReadError(f"{p}: no triangle faces found; export the surface as triangles")
    return deduplicate(verts[faces])


# Bytes of one PLY value by type name; an ASCII value takes at least two ("0 ").
_PLY_BYTES = {"char": 1, "int8": 1, "uchar": 1, "uint8": 1, "short": 2, "int16": 2,
              "ushort": 2, "uint16": 2, "int": 4, "int32": 4, "uint": 4, "uint32": 4,
              "float": 4, "float32": 4, "double": 8, "float64": 8}


def check_ply_header(path: str | os.PathLike, data: bytes) -> None:
    """Refuse a PLY whose header declares more elements than the bytes after it can hold.

    Parameters
    ----------
    path : str or path-like
        The file, named in the message.
    data : bytes
        Its content.

    Raises
    ------
    MeshReadError
        No ``end_header`` in the first 64 kB, or an element count whose fewest bytes
        (every list empty; two bytes per ASCII value) exceed what follows the header.

    Notes
    -----
    trimesh reads what the file holds, so a count that lies gives no allocation of its
    size, but a mesh of the first few faces ("no triangle faces found") where the file
    is in fact truncated or its header wrong.
    """
    end = re.search(rb"end_header\r?\n", data[:65536])
    if not data.startswith(b"ply") or end is None:
        raise MeshReadError(f"{path}: no PLY header ('ply' ... 'end_header'); the file is "
                            "not a PLY or is damaged: export it again")
    lines = data[:end.start()].decode("latin-1").splitlines()
    ascii_ = any(t.split()[:2] == ["format", "ascii"] for t in lines)
    elements: list[list] = []  # [name, count, fewest bytes of one]
    for t in lines:
        w = t.split()
        if len(w) >= 3 and w[0] == "element":
            try:
                elements.append([w[1], int(w[2]), 0])
            except ValueError:
                raise MeshReadError(f"{path}: the PLY element {w[1][:30]!r} has no count; "
                                    "export it again") from None
        elif len(w) >= 3 and w[0] == "property" and elements:
            kind = w[2] if w[1] == "list" else w[1]
            elements[-1][2] += 2 if ascii_ else _PLY_BYTES.get(kind, 1)
    need = sum(max(n, 0) * size for _, n, size in elements)
    left = len(data) - end.end()
    if need > left + 1:
        name, n, _ = max(elements, key=lambda e: e[1] * e[2])
        raise MeshReadError(
            f"{path}: the PLY header declares {n:,} {name} elements, which need at least "
            f"{need:,} bytes, but {left:,} follow the header; the file is truncated or its "
            "header is wrong: export it again")
