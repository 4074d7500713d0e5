"""Reading VTK XML and legacy surface files as plain arrays.

VTK XML (``.vtp`` PolyData, ``.vtu`` UnstructuredGrid) and VTK legacy ``.vtk``
(POLYDATA, UNSTRUCTURED_GRID; ASCII or BINARY; file versions up to 5.1) are read by the
small readers below: the XML format is finite (ascii, base64 ``binary`` or ``appended``
data, raw or base64, uncompressed or zlib/lzma-compressed blocks, 32- or 64-bit headers,
either byte order), and a reader of our own keeps a 500 MB dependency out of the
install; the tests compare it with VTK's own readers.  The sizes compressed blocks state
are checked against :data:`undulate.inputs.MAX_INFLATED_BYTES` before they are inflated,
and each block is inflated to at most its stated size; the counts of a legacy header are
checked against the bytes that follow them.

A face's group is its VTK piece or an integer cell array such as ``part``, ``RegionId``
or ``material`` (:data:`GROUP_ARRAYS`).  Polygons are split into fans and strips into
triangles (:mod:`undulate.mesh.io.surface`); vertices, lines and volume cells carry no
surface and are skipped, and a file with volume cells only is an error that says to
extract the surface first.
"""

from __future__ import annotations

import base64
import lzma
import re
import zlib
from xml.etree import ElementTree

import numpy as np

from undulate.errors import MeshReadError
from undulate.inputs import MAX_INFLATED_BYTES
from undulate.mesh.io.surface import FORMATS, SurfaceData, fan, strips

# Integer cell arrays taken as a face's group, in this order of preference (case-insensitive).
GROUP_ARRAYS = ("part", "parts", "group", "groups", "regionid", "region", "material",
                "materialid", "label", "labels")


_VTK_TYPES = {
    "Int8": "i1", "UInt8": "u1", "Int16": "i2", "UInt16": "u2", "Int32": "i4",
    "UInt32": "u4", "Int64": "i8", "UInt64": "u8", "Float32": "f4", "Float64": "f8",
}
# Legacy type names; VTK writes vtkIdType arrays of binary legacy files as 32-bit ints.
_LEGACY_TYPES = {
    "bit": "u1", "unsigned_char": "u1", "char": "i1", "unsigned_short": "u2", "short": "i2",
    "unsigned_int": "u4", "int": "i4", "unsigned_long": "u8", "long": "i8", "float": "f4",
    "double": "f8", "vtktypeint64": "i8", "vtktypeuint64": "u8", "vtkidtype": "i4",
    "vtktypeint32": "i4", "vtktypeuint32": "u4",
}
# VTK cell types that are surfaces, and the volume cells that would need surface extraction.
_TRIANGLE, _STRIP, _POLYGON, _PIXEL, _QUAD = 5, 6, 7, 8, 9
_VOLUME_CELLS = {10, 11, 12, 13, 14, 15, 16, 24, 25, 26, 27, 29, 42}


def _pick_groups(arrays: dict[str, np.ndarray], n_cells: int) -> np.ndarray | None:
    """The group array among named cell arrays: an integer one-component array."""
    by_name = {k.lower(): v for k, v in arrays.items()}
    for name in GROUP_ARRAYS:
        a = by_name.get(name)
        if a is not None and a.size == n_cells and np.issubdtype(a.dtype, np.integer):
            return a.reshape(-1).astype(np.int64)
    return None


def _number_groups(values: np.ndarray) -> tuple[np.ndarray, tuple[str, ...]]:
    uniq, inv = np.unique(values, return_inverse=True)
    return inv.astype(np.int64).ravel(), tuple(str(int(u)) for u in uniq)


# --------------------------------------------------------------------------- VTK XML


def read_vtk_xml(data: bytes, kind: str) -> SurfaceData:
    """Parse a VTK XML PolyData or UnstructuredGrid file (see module notes)."""
    cut = data.find(b"<AppendedData")
    appended = b""
    if cut >= 0:
        tag_end = data.index(b">", cut)
        m = re.search(rb'encoding\s*=\s*"(\w+)"', data[cut:tag_end])
        encoding = m.group(1).decode() if m else "raw"
        start = data.index(b"_", tag_end) + 1
        stop = data.rfind(b"</AppendedData>")
        appended = data[start:stop if stop > start else len(data)]
        if encoding == "base64":
            appended = appended.strip()
        head = data[:cut] + b"</VTKFile>"  # the appended block is the file's last element
    else:
        encoding = "raw"
        head = data
    root = ElementTree.fromstring(head)
    if root.tag != "VTKFile":
        raise MeshReadError("not a VTK XML file (no <VTKFile> element)")
    dataset = root.get("type", "")
    if dataset not in ("PolyData", "UnstructuredGrid"):
        raise MeshReadError(
            f"VTK XML dataset type {dataset!r} has no surface cells; "
            "save the surface as PolyData (.vtp) or UnstructuredGrid (.vtu)"
        )
    little = root.get("byte_order", "LittleEndian") == "LittleEndian"
    reader = _XmlArrays(
        little=little,
        header="u8" if root.get("header_type", "UInt32") == "UInt64" else "u4",
        compressor=root.get("compressor", ""),
        appended=appended,
        appended_base64=encoding == "base64",
    )
    Vs, Fs, gs, pieces = [], [], [], []
    n_points = 0
    any_groups = False
    volume_only = False
    for k, piece in enumerate(root.iter("Piece")):
        pts = piece.find("Points/DataArray")
        if pts is None:
            raise MeshReadError(f"piece {k} has no <Points>")
        V = reader.read(pts).reshape(-1, 3).astype(np.float64)
        cell_arrays = {a.get("Name", ""): reader.read(a)
                       for a in piece.findall("CellData/DataArray")
                       if int(a.get("NumberOfComponents", "1")) == 1}
        if dataset == "PolyData":
            F, cell, n_cells = _polydata_cells(piece, reader)
        else:
            F, cell, n_cells, volume_only = _ugrid_cells(piece, reader)
        g = _pick_groups(cell_arrays, n_cells)
        any_groups = any_groups or g is not None
        gs.append(g[cell] if g is not None else None)
        Vs.append(V)
        Fs.append(F + n_points)
        pieces.append(np.full(len(F), k, dtype=np.int64))
        n_points += len(V)
    if not Vs:
        raise MeshReadError("no <Piece> element")
    V = np.vstack(Vs)
    F = np.vstack(Fs) if Fs else np.empty((0, 3), np.int64)
    if len(F) == 0 and volume_only:
        raise MeshReadError(
            "has volume cells only; extract its boundary surface (e.g. ParaView "
            "'Extract Surface') and save that"
        )
    groups, names = None, ()
    if any_groups:
        groups, names = _number_groups(np.concatenate(
            [g if g is not None else np.full(len(f), -1) for g, f in zip(gs, Fs, strict=True)]
        ))
    elif len(Fs) > 1:
        groups = np.concatenate(pieces)
        names = tuple(f"piece {k}" for k in range(len(Fs)))
    return SurfaceData(V, F.astype(np.int64), groups, names, kind)


def _polydata_cells(piece, reader) -> tuple[np.ndarray, np.ndarray, int]:
    """Triangles of a PolyData piece and each one's cell index (verts, lines, polys, strips)."""
    counts = {k: int(piece.get(f"NumberOf{k}", "0")) for k in ("Verts", "Lines", "Polys",
                                                               "Strips")}
    Fs, cells = [], []
    base = counts["Verts"] + counts["Lines"]
    for section, split in (("Polys", fan), ("Strips", strips)):
        node = piece.find(section)
        if node is not None and counts[section] > 0:
            arrays = {a.get("Name"): a for a in node.findall("DataArray")}
            if "connectivity" not in arrays or "offsets" not in arrays:
                raise MeshReadError(f"<{section}> needs 'connectivity' and 'offsets' arrays")
            F, which = split(reader.read(arrays["offsets"]), reader.read(arrays["connectivity"]))
            Fs.append(F)
            cells.append(which + base)
        base += counts[section]
    if not Fs:
        return np.empty((0, 3), np.int64), np.empty(0, np.int64), base
    return np.vstack(Fs), np.concatenate(cells), base


def _ugrid_cells(piece, reader) -> tuple[np.ndarray, np.ndarray, int, bool]:
    """Triangles of an UnstructuredGrid piece's surface cells and each one's cell index."""
    node = piece.find("Cells")
    if node is None:
        return np.empty((0, 3), np.int64), np.empty(0, np.int64), 0, False
    arrays = {a.get("Name"): a for a in node.findall("DataArray")}
    for need in ("connectivity", "offsets", "types"):
        if need not in arrays:
            raise MeshReadError(f"<Cells> needs a '{need}' array")
    conn = reader.read(arrays["connectivity"]).astype(np.int64)
    ends = reader.read(arrays["offsets"]).astype(np.int64)
    types = reader.read(arrays["types"]).astype(np.int64)
    F, cell = _cells_by_type(conn, ends, types)
    return F, cell, len(types), bool(np.isin(types, list(_VOLUME_CELLS)).any())


def _cells_by_type(conn: np.ndarray, ends: np.ndarray, types: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Triangles of the surface cells (triangle, strip, polygon, pixel, quad) of a cell list."""
    ends = ends[1:] if len(ends) == len(types) + 1 else ends
    if len(ends) != len(types):
        raise MeshReadError(f"{len(types)} cell types but {len(ends)} cell offsets")
    starts = np.concatenate([[0], ends[:-1]])
    Fs, cells = [], []
    for t in (_TRIANGLE, _POLYGON, _QUAD, _PIXEL, _STRIP):
        idx = np.flatnonzero(types == t)
        if len(idx) == 0:
            continue
        lengths = ends[idx] - starts[idx]
        sub_ends = np.cumsum(lengths)
        sel = np.arange(int(sub_ends[-1])) + np.repeat(starts[idx] - (sub_ends - lengths), lengths)
        c = conn[sel]
        if t == _PIXEL:  # pixel corners are in raster order: (0, 1, 3, 2) goes round
            c = c.reshape(-1, 4)[:, [0, 1, 3, 2]].ravel()
        F, which = (strips if t == _STRIP else fan)(sub_ends, c)
        Fs.append(F)
        cells.append(idx[which])
    if not Fs:
        return np.empty((0, 3), np.int64), np.empty(0, np.int64)
    cell = np.concatenate(cells)
    order = np.argsort(cell, kind="stable")  # back to the file's cell order
    return np.vstack(Fs)[order], cell[order]


class _XmlArrays:
    """Decoder of ``<DataArray>`` elements of one VTK XML file."""

    def __init__(self, *, little, header, compressor, appended, appended_base64):
        self.order = "<" if little else ">"
        self.header = np.dtype(self.order + header)
        self.compressor = compressor
        self.appended = appended
        self.appended_base64 = appended_base64
        self.inflated = 0  # bytes the compressed arrays read so far state

    def read(self, node) -> np.ndarray:
        type_name = node.get("type", "")
        if type_name not in _VTK_TYPES:
            raise MeshReadError(
                f"DataArray {node.get('Name')!r} has unsupported type {type_name!r}"
            )
        dtype = np.dtype(self.order + _VTK_TYPES[type_name])
        fmt = node.get("format", "ascii")
        if fmt == "ascii":
            text = (node.text or "").split()
            return np.array(text, dtype=np.float64).astype(dtype.newbyteorder("="))
        if fmt == "binary":
            return self._decode(_b64_stream((node.text or "").strip()), dtype)
        if fmt == "appended":
            offset = int(node.get("offset", "0"))
            if self.appended_base64:
                return self._decode(_b64_stream(self.appended[offset:].decode("ascii")), dtype)
            return self._decode(_RawStream(self.appended, offset), dtype)
        raise MeshReadError(f"DataArray format {fmt!r} is not one of ascii, binary, appended")

    def _decode(self, stream, dtype) -> np.ndarray:
        """One array: a header of byte counts, then the payload (zlib/lzma blocks or plain).

        Uncompressed: ``[nbytes] payload``.  Compressed: ``[nblocks, block, last,
        size_1 .. size_nblocks]`` then the compressed blocks.  Base64 text encodes the
        uncompressed header and payload as one run, a compressed array's header and
        blocks as two runs (as VTK writes them).
        """
        h = self.header.itemsize
        if not self.compressor:
            nbytes = int(np.frombuffer(stream.peek(h), self.header)[0])
            raw = stream.run(h + nbytes)[h:]
        else:
            nblocks = int(np.frombuffer(stream.peek(h), self.header)[0])
            head = np.frombuffer(stream.run((3 + nblocks) * h), self.header).astype(np.int64)
            block, last, sizes = int(head[1]), int(head[2]), head[3:]
            stated = (nblocks - 1) * block + (last or block) if nblocks else 0
            self.inflated += stated
            if self.inflated > MAX_INFLATED_BYTES:
                raise MeshReadError(
                    f"its compressed arrays state {self.inflated:,} bytes when inflated, more "
                    f"than the {MAX_INFLATED_BYTES:,} a mesh may take; the file is damaged or "
                    "not a surface: export the surface again")
            blob = stream.run(int(sizes.sum()))
            parts, pos = [], 0
            for k, size in enumerate(sizes):  # per compressed block (tens of kB each)
                expected = last if (k == nblocks - 1 and last) else block
                parts.append(_inflate(self.compressor, blob[pos:pos + size], expected, k))
                pos += size
            raw = b"".join(parts)
        if len(raw) % dtype.itemsize:
            raise MeshReadError("a binary array's size is not a whole number of values")
        return np.frombuffer(raw, dtype).astype(dtype.newbyteorder("="))


def _inflate(compressor: str, data: bytes, expected: int, k: int) -> bytes:
    """One compressed block, inflated to at most ``expected`` bytes (its stated size)."""
    if compressor == "vtkZLibDataCompressor":
        d = zlib.decompressobj()
        out = d.decompress(data, expected + 1)
        complete = d.eof
    elif compressor == "vtkLZMADataCompressor":
        d = lzma.LZMADecompressor()
        out = d.decompress(data, max_length=expected + 1)
        complete = d.eof
    else:
        raise MeshReadError(f"compressor {compressor[:40]!r} is not supported; save with zlib "
                            "or no compression")
    if len(out) > expected:
        raise MeshReadError(f"compressed block {k} inflates to more than its stated size of "
                            f"{expected:,} bytes; the file is damaged: export it again")
    if len(out) < expected or not complete:
        raise MeshReadError(f"compressed block {k} inflates to {len(out):,} bytes, not its "
                            f"stated size of {expected:,}; the file is truncated or damaged")
    return out


class _RawStream:
    """Sequential reads from raw appended bytes."""

    def __init__(self, data: bytes, offset: int):
        self.data, self.pos = data, offset

    def peek(self, n: int) -> bytes:
        out = self.data[self.pos:self.pos + n]
        if len(out) != n:
            raise MeshReadError("appended data ends early (truncated file)")
        return out

    def run(self, n: int) -> bytes:
        out = self.peek(n)
        self.pos += n
        return out


class _b64_stream:  # noqa: N801 - used like a function
    """Sequential reads of base64 runs, each padded to a multiple of 4 characters.

    A run of ``n`` bytes takes ``4 ceil(n / 3)`` characters; :meth:`peek` decodes the
    start of the current run without consuming it.
    """

    def __init__(self, text: str):
        self.text, self.pos = re.sub(r"\s+", "", text), 0

    def peek(self, n: int) -> bytes:
        chunk = self.text[self.pos:self.pos + 4 * ((n + 2) // 3)]
        out = base64.b64decode(chunk)[:n] if n else b""
        if len(out) != n:
            raise MeshReadError("base64 data ends early (truncated file)")
        return out

    def run(self, n: int) -> bytes:
        out = self.peek(n)
        self.pos += 4 * ((n + 2) // 3)
        return out


# --------------------------------------------------------------------------- VTK legacy


def read_legacy(data: bytes) -> SurfaceData:
    """Parse a legacy ``.vtk`` file: POLYDATA or UNSTRUCTURED_GRID, ASCII or BINARY."""
    cur = _Legacy(data)
    first = cur.line()
    if not first.lower().startswith("# vtk datafile version"):
        raise MeshReadError("not a legacy VTK file (first line is not '# vtk DataFile Version')")
    version = float(re.findall(r"[\d.]+", first)[0])
    cur.line()  # title
    mode = cur.line().strip().upper()
    if mode not in ("ASCII", "BINARY"):
        raise MeshReadError(f"third line must be ASCII or BINARY, not {mode!r}")
    cur.binary = mode == "BINARY"
    words = cur.words()
    if len(words) != 2 or words[0].upper() != "DATASET":
        raise MeshReadError("expected a DATASET line")
    dataset = words[1].upper()
    if dataset not in ("POLYDATA", "UNSTRUCTURED_GRID"):
        raise MeshReadError(
            f"legacy dataset {dataset} has no surface cells; save the surface as POLYDATA"
        )
    V = np.empty((0, 3))
    blocks: dict[str, tuple[np.ndarray, np.ndarray]] = {}
    types = None
    cell_arrays: dict[str, np.ndarray] = {}
    n_cells_data = None
    while True:
        words = cur.words()
        if words is None:
            break
        key = words[0].upper()
        if key == "POINTS":
            n, t = int(words[1]), words[2].lower()
            V = cur.numbers(3 * n, _LEGACY_TYPES[t]).reshape(n, 3).astype(np.float64)
        elif key in ("VERTICES", "LINES", "POLYGONS", "TRIANGLE_STRIPS", "CELLS"):
            blocks[key] = cur.cells(int(words[1]), int(words[2]), version)
        elif key == "CELL_TYPES":
            types = cur.numbers(int(words[1]), "i4").astype(np.int64)
        elif key == "CELL_DATA":
            n_cells_data = int(words[1])
            cell_arrays.update(cur.attributes(n_cells_data))
        elif key == "POINT_DATA":
            cur.attributes(int(words[1]), keep=False)
        elif key in ("FIELD", "METADATA"):
            cur.field(words, keep=False)
        else:
            raise MeshReadError(f"unexpected legacy section {words[0]!r}")
    if dataset == "POLYDATA":
        Fs, cells = [], []
        base = sum(len(blocks[k][0]) - 1 for k in ("VERTICES", "LINES") if k in blocks)
        for key, split in (("POLYGONS", fan), ("TRIANGLE_STRIPS", strips)):
            if key in blocks:
                offsets, conn = blocks[key]
                F, which = split(offsets, conn)
                Fs.append(F)
                cells.append(which + base)
                base += len(offsets) - 1
        F = np.vstack(Fs) if Fs else np.empty((0, 3), np.int64)
        cell = np.concatenate(cells) if cells else np.empty(0, np.int64)
        n_cells = base
    else:
        if "CELLS" not in blocks or types is None:
            raise MeshReadError("UNSTRUCTURED_GRID needs CELLS and CELL_TYPES")
        offsets, conn = blocks["CELLS"]
        F, cell = _cells_by_type(conn, offsets[1:], types)
        n_cells = len(types)
        if len(F) == 0 and np.isin(types, list(_VOLUME_CELLS)).any():
            raise MeshReadError(
                "has volume cells only; extract its boundary surface and save that"
            )
    g = _pick_groups(cell_arrays, n_cells) if n_cells_data == n_cells else None
    groups, names = (None, ()) if g is None else _number_groups(g[cell])
    return SurfaceData(V, F.astype(np.int64), groups, names, FORMATS[".vtk"])


def _walk_counts(flat: np.ndarray, n: int) -> np.ndarray:
    """Corner counts of ``n`` cells stored as ``[c, i1..ic, c, ...]`` (mixed sizes)."""
    counts = np.empty(n, np.int64)
    pos = 0
    for k in range(n):  # per cell of a mixed-size list only; each start depends on the last
        if pos >= len(flat):
            raise MeshReadError("cell list ends early (truncated file)")
        counts[k] = flat[pos]
        pos += counts[k] + 1
    if pos != len(flat):
        raise MeshReadError("cell list size does not match its stated total")
    return counts


class _Legacy:
    """A cursor over a legacy VTK file: keyword lines, then ASCII numbers or big-endian binary."""

    def __init__(self, data: bytes):
        self.data, self.pos, self.binary = data, 0, False

    def line(self) -> str:
        end = self.data.find(b"\n", self.pos)
        end = len(self.data) if end < 0 else end
        out = self.data[self.pos:end].decode("latin-1").rstrip("\r")
        self.pos = end + 1
        return out

    def words(self) -> list[str] | None:
        while self.pos < len(self.data):
            text = self.line().strip()
            if text:
                return text.split()
        return None

    def numbers(self, n: int, code: str) -> np.ndarray:
        left = len(self.data) - self.pos
        least = np.dtype(code).itemsize if self.binary else 2  # "0 " per ASCII number
        if n < 0 or n * least > left + (0 if self.binary else 1):
            raise MeshReadError(
                f"a section states {n:,} numbers, which need at least {n * least:,} bytes, "
                f"but {left:,} follow; the file is truncated or its header is wrong")
        if self.binary:
            dtype = np.dtype(">" + code)
            end = self.pos + n * dtype.itemsize
            if end > len(self.data):
                raise MeshReadError("binary data ends early (truncated file)")
            out = np.frombuffer(self.data[self.pos:end], dtype).astype(dtype.newbyteorder("="))
            self.pos = end
            if self.data[self.pos:self.pos + 1] == b"\n":
                self.pos += 1
            return out
        out, need = [], n
        while need > 0:
            words = self.words()
            if words is None:
                raise MeshReadError("numbers end early (truncated file)")
            out.extend(words)
            need -= len(words)
        if need < 0:
            raise MeshReadError("more numbers on a line than the section states")
        return np.array(out, dtype=np.float64).astype(code)

    def cells(self, n: int, size: int, version: float) -> tuple[np.ndarray, np.ndarray]:
        """Offsets (with leading 0) and connectivity of a cell block, both layouts."""
        if version >= 5.0:  # OFFSETS / CONNECTIVITY arrays, n = number of offsets
            offsets = conn = None
            for _ in range(2):
                words = self.words()
                t = _LEGACY_TYPES[words[1].lower()]
                if words[0].upper() == "OFFSETS":
                    offsets = self.numbers(n, t).astype(np.int64)
                else:
                    conn = self.numbers(size, t).astype(np.int64)
            if offsets is None or conn is None:
                raise MeshReadError("a cell block needs OFFSETS and CONNECTIVITY")
            return offsets, conn
        if not 0 <= n <= size:
            raise MeshReadError(
                f"a cell block states {n:,} cells in {size:,} numbers, and each cell needs "
                "at least one; the header is wrong: export the file again")
        flat = self.numbers(size, "i4").astype(np.int64)
        c = int(flat[0]) if size else 0
        if size == n * (c + 1) and (flat[::c + 1] == c).all():
            counts = np.full(n, c, np.int64)  # every cell of one size: no walk needed
        else:
            counts = _walk_counts(flat, n)
        starts = np.concatenate([[0], np.cumsum(counts + 1)[:-1]])
        keep = np.ones(size, bool)
        keep[starts] = False
        return np.concatenate([[0], np.cumsum(counts)]), flat[keep]

    def attributes(self, n: int, *, keep: bool = True) -> dict[str, np.ndarray]:
        """SCALARS / FIELD / other attribute blocks of n tuples; returns 1-component ones."""
        out: dict[str, np.ndarray] = {}
        while True:
            save = self.pos
            words = self.words()
            if words is None:
                return out
            key = words[0].upper()
            if key == "SCALARS":
                comps = int(words[3]) if len(words) > 3 else 1
                save2 = self.pos
                lut = self.words()
                if lut is None or lut[0].upper() != "LOOKUP_TABLE":
                    self.pos = save2
                a = self.numbers(n * comps, _LEGACY_TYPES[words[2].lower()])
                if comps == 1:
                    out[words[1]] = a
            elif key in ("VECTORS", "NORMALS"):
                self.numbers(3 * n, _LEGACY_TYPES[words[2].lower()])
            elif key == "TENSORS":
                self.numbers(9 * n, _LEGACY_TYPES[words[2].lower()])
            elif key == "TEXTURE_COORDINATES":
                self.numbers(int(words[2]) * n, _LEGACY_TYPES[words[3].lower()])
            elif key in ("COLOR_SCALARS",):
                comps = int(words[2])
                if self.binary:
                    self.numbers(comps * n, "u1")
                else:
                    self.numbers(comps * n, "f4")
            elif key == "LOOKUP_TABLE":
                size = int(words[2])
                self.numbers(4 * size, "u1" if self.binary else "f4")
            elif key == "FIELD":
                out.update(self.field(words, keep=keep, n=n))
            else:
                self.pos = save
                return out

    def field(self, words, *, keep: bool, n: int | None = None) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        if words[0].upper() == "METADATA":  # skip to the blank line that ends it
            while self.pos < len(self.data):
                if not self.line().strip():
                    break
            return out
        for _ in range(int(words[2])):
            head = self.words()
            name, comps, tuples, t = head[0], int(head[1]), int(head[2]), head[3].lower()
            a = self.numbers(comps * tuples, _LEGACY_TYPES[t])
            if keep and comps == 1 and (n is None or tuples == n):
                out[name] = a
        return out
