"""Loading a surface mesh of any supported format and checking it for a run.

:func:`load_mesh` returns the deduplicated ``(V, F)`` of METHODS §0 of any readable
format; :func:`check_surface` raises on the defects of the one verdict
(:mod:`undulate.mesh.repair.verdict`), :func:`load_body_mesh` does both for a run, after the
safe repairs of ``--repair`` (:func:`undulate.mesh.repair.repair.repair_surface`) if asked.
"""

from __future__ import annotations

import io
import os
import re
from pathlib import Path

import numpy as np

from undulate.errors import MeshDefectError, MeshReadError
from undulate.inputs import check_input_file, read_input_bytes
from undulate.mesh.io.formats import FORMATS, read_surface
from undulate.mesh.io.stl import deduplicate, read_stl
from undulate.mesh.repair import verdict
from undulate.mesh.repair.repair import repair_surface
from undulate.mesh.repair.verdict import DEGENERATE_SINE, degenerate_faces
from undulate.mesh.topology import face_adjacency, face_components, half_edge_counts

# Names that lived here before the verdict, the topology and the repairs had their modules.
__all__ = [
    "DEGENERATE_SINE", "SUPPORTED_SUFFIXES", "check_ply_header", "check_surface",
    "degenerate_faces",
    "face_adjacency", "face_components", "half_edge_counts", "load_body_mesh", "load_mesh",
    "repair_surface", "surface_defects",
]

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


def surface_defects(V: np.ndarray, F: np.ndarray) -> list[str]:
    """The surface part of the one verdict (:func:`undulate.mesh.repair.verdict.surface_defects`).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    list of str
        One sentence per defect class with its count, the first offender and its fix;
        empty for a clean surface.  Components and self-intersections are not judged
        here (the verdict judges them when asked).
    """
    found = verdict.surface_defects(V, F, components=False, intersections=False)
    return [d.sentence() for d in found]


def check_surface(V: np.ndarray, F: np.ndarray, *, path: str | os.PathLike | None = None,
                  intersections: bool = True) -> None:
    """Raise unless ``(V, F)`` is CFD-clean by the one verdict (components and crossings too).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    path : str or path-like, optional
        File the mesh came from, named in the message.
    intersections : bool
        Judge self-intersections too (a run does not: it counts the input's own
        apart from those its motion adds, METHODS §1).

    Raises
    ------
    MeshDefectError
        Listing every defect of :func:`undulate.mesh.repair.verdict.surface_defects`, with the
        fix that removes them (``--repair`` or ``undulate prepare``) only when it does.
    """
    found = verdict.surface_defects(V, F, intersections=intersections)
    if found:
        raise MeshDefectError(verdict.defect_message(found, path=path))


def load_body_mesh(
    path: str | os.PathLike, *, repair: bool = False, notes: list | None = None,
    intersections: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Read the closed surface of one body: :func:`load_mesh`, :func:`check_surface`, one piece.

    Parameters
    ----------
    path : str or os.PathLike
        Mesh file, any format of :func:`load_mesh`.
    repair : bool
        Fix what can be fixed safely first (:func:`repair_surface`: duplicate and
        repeated-vertex faces, orientation) and append what was changed to ``notes``.
    notes : list, optional
        Receives the repair notes, prefixed with the file name.
    intersections : bool
        Refuse a surface that intersects itself (default); a run passes False and
        reports the input's own self-intersections apart from its motion's.

    Returns
    -------
    V : ndarray, shape (n, 3)
        Vertices in the file's coordinates.
    F : ndarray of int64, shape (m, 3)
        Faces in the file's triangle order.

    Raises
    ------
    MeshReadError
        The file cannot be read.
    MeshDefectError
        The surface is not CFD-clean by the one verdict
        (:func:`undulate.mesh.repair.verdict.surface_defects`: finite, no degenerate or
        duplicate faces, closed, manifold, outward, one piece, no self-intersections);
        the message suggests ``--repair`` or ``undulate prepare`` only for what they fix.
    """
    V, F = load_mesh(path)
    if repair:
        V, F, changed = repair_surface(V, F)
        if notes is not None:
            notes.extend(f"{path}: repaired: {note}" for note in changed)
    check_surface(V, F, path=path, intersections=intersections)
    return V, F
