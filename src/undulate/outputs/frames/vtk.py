"""VTK XML PolyData (``.vtp``) frames and their ``.pvd`` time collection, written with numpy.

A frame is one triangle surface with point arrays (METHODS §5): the
displacement from the prone body and the velocity ``∂P/∂τ`` as float64 vectors
(m, m/s) and the body-part label as int32.  The file is VTK XML with all arrays
in one appended block of raw little-endian bytes, each array preceded by its
byte count as a UInt64; ParaView and the ``vtk`` library read it directly.  The
``.pvd`` collection lists the frames with their physical times so that ParaView
plays the cycle in seconds.
"""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from pathlib import Path, PurePath
from xml.sax.saxutils import quoteattr

import numpy as np

from undulate.atomic import atomic_path, atomic_write_bytes
from undulate.errors import MeshDefectError, OutputError

__all__ = ["write_pvd", "write_vtp"]

_INT32 = np.iinfo(np.int32)


def write_vtp(
    path: str | os.PathLike[str],
    V: np.ndarray,
    F: np.ndarray,
    point_data: Mapping[str, np.ndarray] | None = None,
) -> Path:
    """Write a triangle surface with point arrays as a VTK XML PolyData file.

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.vtp`` file; its folder must exist.  Replaced atomically.
    V : ndarray, shape (n, 3)
        Point coordinates in metres, written as Float64.
    F : ndarray of int, shape (m, k)
        Polygons (k = 3 for triangles) as indices into ``V``, written as Int64
        ``connectivity`` and ``offsets``.
    point_data : mapping of str to ndarray, optional
        Point arrays by name, each of shape (n,) or (n, c): floating arrays are
        written as Float64 (e.g. ``"displacement"`` and ``"velocity"``, (n, 3)),
        integer and boolean arrays as Int32 (e.g. ``"part"``, (n,)), or Int64
        when a value does not fit in 32 bits.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OutputError
        If a shape does not match, an index in ``F`` is out of range, an array
        name is empty, or the file cannot be written.
    MeshDefectError
        If ``V`` or a floating point array holds NaN or infinite values.

    Notes
    -----
    Layout (VTK XML file format, version 1.0): ``<VTKFile type="PolyData"
    byte_order="LittleEndian" header_type="UInt64">`` with every ``DataArray``
    in ``format="appended"``; after ``<AppendedData encoding="raw">`` and an
    underscore come, for each array in order, its byte count as ``<u8`` and its
    bytes; each ``offset`` attribute is the position of that count after the
    underscore.
    """
    V = _check_points(V)
    F = _check_polys(F, len(V))
    arrays = _check_point_data(point_data or {}, len(V))

    blocks: list[bytes] = []
    position = 0

    def appended(data: np.ndarray) -> int:
        nonlocal position
        raw = np.ascontiguousarray(data).tobytes()
        offset = position
        blocks.append(np.uint64(len(raw)).astype("<u8").tobytes())
        blocks.append(raw)
        position += 8 + len(raw)
        return offset

    lines = [
        '<?xml version="1.0"?>',
        '<VTKFile type="PolyData" version="1.0" byte_order="LittleEndian" header_type="UInt64">',
        "  <PolyData>",
        f'    <Piece NumberOfPoints="{len(V)}" NumberOfVerts="0" NumberOfLines="0" '
        f'NumberOfStrips="0" NumberOfPolys="{len(F)}">',
    ]
    if arrays:
        lines.append("      <PointData>")
        for name, (vtk_type, values) in arrays.items():
            comps = 1 if values.ndim == 1 else values.shape[1]
            offset = appended(values)
            lines.append(
                f'        <DataArray type="{vtk_type}" Name={quoteattr(name)} '
                f'NumberOfComponents="{comps}" format="appended" offset="{offset}"/>'
            )
        lines.append("      </PointData>")
    offset = appended(V.astype("<f8"))
    lines += [
        "      <Points>",
        f'        <DataArray type="Float64" Name="Points" NumberOfComponents="3" '
        f'format="appended" offset="{offset}"/>',
        "      </Points>",
        "      <Polys>",
    ]
    k = F.shape[1]
    conn = appended(F.astype("<i8").ravel())
    offs = appended(np.arange(1, len(F) + 1, dtype="<i8") * k)
    lines += [
        f'        <DataArray type="Int64" Name="connectivity" format="appended" offset="{conn}"/>',
        f'        <DataArray type="Int64" Name="offsets" format="appended" offset="{offs}"/>',
        "      </Polys>",
        "    </Piece>",
        "  </PolyData>",
        '  <AppendedData encoding="raw">',
        "   _",
    ]
    head = "\n".join(lines).encode("ascii")
    tail = b"\n  </AppendedData>\n</VTKFile>\n"
    target = Path(path)
    with atomic_path(target) as tmp, open(tmp, "wb") as fh:
        fh.write(head)
        for block in blocks:
            fh.write(block)
        fh.write(tail)
    return target


def write_pvd(path: str | os.PathLike[str], entries: Sequence[tuple[float, str]]) -> Path:
    """Write a ParaView collection that lists frame files with their times.

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.pvd`` file; its folder must exist.  Replaced atomically.
    entries : sequence of (float, str)
        ``(time, file)`` per frame: the physical time in seconds (finite,
        strictly increasing) and the frame's file name relative to the folder of
        ``path`` (e.g. ``"vtk/frame_007.vtp"``).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OutputError
        If there are no entries, a time is not finite or not increasing, a file
        name is empty or absolute, or the file cannot be written.

    Notes
    -----
    Each frame is a ``<DataSet timestep="t" part="0" file="..."/>`` of a
    ``<VTKFile type="Collection">``; times are written with ``repr`` so that they
    read back to the same float64.
    """
    if len(entries) == 0:
        raise OutputError(f"no frames to list in {str(path)!r}")
    rows = []
    previous = -math.inf
    for i, entry in enumerate(entries):
        try:
            t, name = entry
            t = float(t)
        except (TypeError, ValueError) as exc:
            raise OutputError(f"pvd entry {i} is {entry!r}, not a (time, file) pair") from exc
        if not math.isfinite(t) or t <= previous:
            raise OutputError(
                f"pvd entry {i} has time {t!r}; times must be finite and strictly increasing"
            )
        previous = t
        name_str = os.fspath(name)
        if not name_str or PurePath(name_str).is_absolute():
            raise OutputError(
                f"pvd entry {i} names file {name_str!r}; give a path relative to the "
                f"folder of {str(path)!r}"
            )
        file_attr = quoteattr(PurePath(name_str).as_posix())
        rows.append(f'    <DataSet timestep="{t!r}" group="" part="0" file={file_attr}/>')
    text = "\n".join(
        [
            '<?xml version="1.0"?>',
            '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
            "  <Collection>",
            *rows,
            "  </Collection>",
            "</VTKFile>",
            "",
        ]
    )
    return atomic_write_bytes(path, text.encode("utf-8"))


def _check_points(V: np.ndarray) -> np.ndarray:
    V = np.asarray(V)
    if V.ndim != 2 or V.shape[1] != 3:
        raise OutputError(f"points V must be an (n, 3) array, got shape {V.shape}")
    V = V.astype(np.float64, copy=False)
    if not np.all(np.isfinite(V)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(V), axis=1))[0])
        raise MeshDefectError(f"point {bad} is not finite ({V[bad].tolist()}); fix the motion")
    return V


def _check_polys(F: np.ndarray, n: int) -> np.ndarray:
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[1] < 3 or not np.issubdtype(F.dtype, np.integer):
        raise OutputError(
            f"faces F must be an integer (m, k) array with k >= 3, got {F.dtype} {F.shape}"
        )
    if F.size and (F.min() < 0 or F.max() >= n):
        raise OutputError(f"faces F index points {F.min()}..{F.max()} but V has {n} points")
    return F


def _check_point_data(
    point_data: Mapping[str, np.ndarray], n: int
) -> dict[str, tuple[str, np.ndarray]]:
    """Return ``{name: (VTK type, little-endian array)}`` after checking shapes and values."""
    out: dict[str, tuple[str, np.ndarray]] = {}
    for name, values in point_data.items():
        if not isinstance(name, str) or not name.strip() or name == "Points":
            raise OutputError(f"point array name {name!r} must be a non-empty string, not 'Points'")
        a = np.asarray(values)
        if a.ndim not in (1, 2) or a.shape[0] != n or (a.ndim == 2 and a.shape[1] < 1):
            raise OutputError(
                f"point array {name!r} has shape {a.shape}; it needs ({n},) or ({n}, c)"
            )
        if a.dtype == bool or np.issubdtype(a.dtype, np.integer):
            fits = a.size == 0 or (a.min() >= _INT32.min and a.max() <= _INT32.max)
            out[name] = ("Int32", a.astype("<i4")) if fits else ("Int64", a.astype("<i8"))
        elif np.issubdtype(a.dtype, np.floating):
            if not np.all(np.isfinite(a)):
                raise MeshDefectError(f"point array {name!r} holds NaN or infinite values")
            out[name] = ("Float64", a.astype("<f8"))
        else:
            raise OutputError(f"point array {name!r} has dtype {a.dtype}; give numbers")
    return out
