"""Reading OFF, glTF/GLB and VTK surface files as plain arrays.

:func:`read_surface` returns the triangles of a file as ``V`` (n, 3) float64 and ``F``
(m, 3) int64, as stored (no vertex merging, no face dropped), with a group id per
triangle when the file says which part a face belongs to (glTF nodes, VTK pieces or an
integer cell array such as ``part``, ``RegionId`` or ``material``).

- OFF is read by the small reader below (the counts of its header checked against the
  file before anything is allocated); glTF and GLB through trimesh after
  :func:`undulate.mesh.io.gltf_input.checked_gltf` has read and checked their buffers, so
  that trimesh opens no file itself (glTF node transforms applied, one group per node
  that draws a mesh; images are not read).
- VTK XML (``.vtp``, ``.vtu``) and VTK legacy ``.vtk`` by the readers of
  :mod:`undulate.mesh.io.vtk_input`.

Polygons with more than three corners are split into a fan of triangles from their
first corner (exact for the convex planar polygons exporters write).
"""

from __future__ import annotations

import io
import lzma
import os
import re
import zlib
from pathlib import Path
from xml.etree import ElementTree

import numpy as np

from undulate.errors import MeshReadError
from undulate.inputs import check_input_file, read_input_bytes
from undulate.mesh.io.gltf_input import checked_gltf
from undulate.mesh.io.surface import FORMATS, SurfaceData, fan
from undulate.mesh.io.vtk_input import read_legacy, read_vtk_xml


def read_surface(path: str | os.PathLike) -> SurfaceData:
    """Read the surface triangles of an OFF, glTF, GLB, VTP, VTU or legacy VTK file.

    Parameters
    ----------
    path : str or path-like
        The file; the format is chosen by its extension (:data:`FORMATS`).

    Returns
    -------
    SurfaceData
        Vertices, triangles and per-triangle groups as stored.

    Raises
    ------
    MeshReadError
        Missing file, unknown extension, malformed content, or no surface triangles.
    """
    p = Path(path)
    suffix = p.suffix.lower()
    if suffix not in FORMATS:
        raise MeshReadError(
            f"{p}: unknown surface format {p.suffix or '(no extension)'!r}; "
            f"readable here: {', '.join(FORMATS)}"
        )
    check_input_file(p, what="mesh")  # a regular file of at most the mesh size cap
    data = read_input_bytes(p, what="mesh")
    if not data:
        raise MeshReadError(f"{p}: the file is empty; export the mesh again")
    if suffix in (".gltf", ".glb"):
        try:
            served = checked_gltf(p, data, binary_format=suffix == ".glb")
        except MeshReadError as exc:
            raise MeshReadError(f"{p}: {exc}") from None
        out = _read_trimesh(p, FORMATS[suffix], data=data, resolver=served)
    else:
        read = {".off": _read_off, ".vtk": read_legacy}.get(
            suffix, lambda d: read_vtk_xml(d, FORMATS[suffix]))
        try:
            out = read(data)
        except MeshReadError as exc:
            raise MeshReadError(f"{p}: {exc}") from None
        except (ValueError, KeyError, IndexError, TypeError, OverflowError, zlib.error,
                lzma.LZMAError, ElementTree.ParseError) as exc:
            raise MeshReadError(
                f"{p}: cannot be read as {FORMATS[suffix]} ({type(exc).__name__}: {exc}); "
                "re-export the file"
            ) from None
    if len(out.F) == 0:
        raise MeshReadError(f"{p}: no surface triangles found; export the surface as triangles")
    bad = (out.F < 0) | (out.F >= len(out.V))
    if bad.any():
        raise MeshReadError(
            f"{p}: {int(bad.any(axis=1).sum())} faces refer to vertices that do not exist "
            f"(file has {len(out.V)} vertices); the file is corrupt, re-export it"
        )
    return out


def _read_trimesh(p: Path, kind: str, *, data: bytes, resolver: dict) -> SurfaceData:
    """A glTF or GLB through trimesh, from ``data``, its buffers served by ``resolver``."""
    import trimesh  # heavy optional import: only glTF needs it

    try:
        loaded = trimesh.load(io.BytesIO(data), file_type=p.suffix[1:].lower(),
                              resolver=resolver, process=False, skip_materials=True)
    except Exception as exc:  # trimesh raises many unrelated types on malformed input
        raise MeshReadError(f"{p}: cannot be read as {kind} ({exc}); re-export the file") from None
    if isinstance(loaded, trimesh.Scene):
        Vs, Fs, names = [], [], []
        n = 0
        for node in loaded.graph.nodes_geometry:
            transform, name = loaded.graph[node]
            geom = loaded.geometry.get(name)
            if not isinstance(geom, trimesh.Trimesh) or len(geom.faces) == 0:
                continue
            V = np.asarray(geom.vertices, dtype=np.float64)
            V = V @ np.asarray(transform[:3, :3]).T + np.asarray(transform[:3, 3])
            Vs.append(V)
            Fs.append(np.asarray(geom.faces, dtype=np.int64) + n)
            names.append(str(node))
            n += len(V)
        if not Fs:
            return SurfaceData(np.empty((0, 3)), np.empty((0, 3), np.int64), None, (), kind)
        groups = np.repeat(np.arange(len(Fs)), [len(f) for f in Fs]) if len(Fs) > 1 else None
        return SurfaceData(np.vstack(Vs), np.vstack(Fs), groups,
                           tuple(names) if groups is not None else (), kind)
    faces = np.asarray(getattr(loaded, "faces", np.empty((0, 3))), dtype=np.int64)
    verts = np.asarray(getattr(loaded, "vertices", np.empty((0, 3))), dtype=np.float64)
    if faces.ndim != 2 or faces.shape[1] != 3:
        faces = np.empty((0, 3), np.int64)
    return SurfaceData(verts.reshape(-1, 3), faces, None, (), kind)


# --------------------------------------------------------------------------- OFF

# Fewest bytes of one vertex line ("0 0 0\n") and of one face line ("1 0\n") of an OFF.
_OFF_VERTEX_BYTES, _OFF_FACE_BYTES = 6, 4


def _read_off(data: bytes) -> SurfaceData:
    """Parse an ASCII OFF (``OFF``, ``COFF``, ``NOFF``, ``STOFF`` ...): counts, vertices, faces.

    Comments (``#`` to the end of a line) and blank lines are skipped; values after the
    three coordinates of a vertex or the corners of a face (normals, colours) are
    ignored.  The counts are checked against the file's size before anything is read.
    """
    if b"\x00" in data[:4096]:
        raise MeshReadError("is binary, not an ASCII OFF file; export it as ASCII OFF")
    lines = [t for t in (raw.split("#", 1)[0].strip() for raw in
                         data.decode("latin-1").splitlines()) if t]
    words = lines[0].split() if lines else []
    if not words or not re.fullmatch(r"(ST)?C?N?OFF", words[0]):
        raise MeshReadError("does not start with the keyword OFF; export it as OFF, or "
                            "give it the extension of its format")
    if len(words) > 1 and words[1].upper() == "BINARY":
        raise MeshReadError("is a binary OFF; export it as ASCII OFF")
    counts, start = (words[1:], 1) if len(words) > 1 else \
        ((lines[1].split() if len(lines) > 1 else []), 2)
    try:
        nv, nf = int(counts[0]), int(counts[1])
    except (IndexError, ValueError):
        raise MeshReadError("the line after OFF must give the vertex and face counts; "
                            "the file is damaged: export it again") from None
    need = _OFF_VERTEX_BYTES * nv + _OFF_FACE_BYTES * nf
    if min(nv, nf) < 0 or need > len(data):
        raise MeshReadError(
            f"the header states {nv:,} vertices and {nf:,} faces, which need at least "
            f"{need:,} bytes, but the file has {len(data):,}; the file is truncated or its "
            "header is wrong: export it again")
    body = lines[start:start + nv + nf]
    if len(body) < nv + nf:
        raise MeshReadError(f"the header states {nv:,} vertices and {nf:,} faces but "
                            f"{len(body):,} lines follow; the file is truncated: export it "
                            "again")
    try:
        V = np.array([t.split()[:3] for t in body[:nv]], dtype=np.float64).reshape(nv, 3)
        faces = [t.split() for t in body[nv:]]
        corners = [int(f[0]) for f in faces]
        conn = np.array([i for f, c in zip(faces, corners, strict=True) for i in f[1:1 + c]],
                        dtype=np.int64)
    except ValueError:
        raise MeshReadError("a vertex line is not three numbers x y z or a face line not "
                            "a count and that many vertex numbers; export it again") from None
    if len(conn) != sum(corners) or min(corners, default=3) < 0:
        raise MeshReadError("a face line has fewer vertex numbers than its count; the file "
                            "is truncated or damaged: export it again")
    F, _ = fan(np.concatenate([[0], np.cumsum(corners, dtype=np.int64)]), conn)
    return SurfaceData(V, F, None, (), FORMATS[".off"])
