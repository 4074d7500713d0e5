"""STL triangle soup: reading, exact vertex deduplication and atomic writing (METHODS §0).

An STL file stores every triangle with its own three float32 corners.  undulate
works on a deduplicated mesh ``(V, F)`` and writes frames back in the input's
triangle order and orientation, so ``V[F]`` of a read file reproduces its
triangles bit for bit and a frame is a drop-in replacement of the prone file.

Binary layout (little endian): an 80-byte header, a ``uint32`` triangle count,
then per triangle a 50-byte record of normal (3 × float32), three vertices
(3 × 3 × float32) and a ``uint16`` attribute word.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path, atomic_write_bytes
from undulate.errors import MeshReadError, OutputError
from undulate.inputs import read_input_bytes, sniff_format
from undulate.mesh.arrays import mesh_arrays
from undulate.mesh.io import stl_nb

HEADER_BYTES = 80
COUNT_BYTES = 4
RECORD_DTYPE = np.dtype(
    [("normal", "<f4", (3,)), ("vertices", "<f4", (3, 3)), ("attr", "<u2")]
)  # 50 bytes, no padding

# ASCII grammar of one facet: the keyword each of its seven lines starts with.
_FACET_KEYWORDS = ("facet", "outer", "vertex", "vertex", "vertex", "endloop", "endfacet")


@dataclass(frozen=True)
class StlData:
    """The content of one STL file.

    Attributes
    ----------
    triangles : ndarray of float64, shape (m, 3, 3)
        Corner coordinates per triangle, in file order (float32 values widened exactly
        for binary files).
    normals : ndarray of float32, shape (m, 3)
        Facet normals as stored in the file (not recomputed, often zero or stale).
    header : bytes
        The 80-byte header of a binary file, or the name after ``solid`` of an ASCII file.
    binary : bool
        True for a binary file.
    """

    triangles: np.ndarray
    normals: np.ndarray
    header: bytes
    binary: bool

    @property
    def n_triangles(self) -> int:
        """Number of triangles ``m``."""
        return int(self.triangles.shape[0])


def read_stl(path: str | os.PathLike) -> StlData:
    """Read a binary or ASCII STL file.

    Parameters
    ----------
    path : str or path-like
        The file.

    Returns
    -------
    StlData
        Triangles, stored normals, header and format.

    Raises
    ------
    MeshReadError
        When the file is missing, unreadable, empty, truncated, has an ASCII syntax
        error (with the line number) or holds no triangle.

    Notes
    -----
    A binary file may start with the word ``solid`` like an ASCII one, so the format is
    decided by size: a file is binary when ``84 + 50·count`` equals its size, ``count``
    being the ``uint32`` at byte 80.  Otherwise a file that starts with ``solid`` and
    contains no NUL byte is parsed as ASCII; anything else is a damaged binary file.
    """
    p = Path(path)
    data = _read_bytes(p)
    if len(data) == 0:
        raise MeshReadError(f"{p}: the file is empty; export the mesh again")
    if len(data) >= HEADER_BYTES + COUNT_BYTES:
        count = int(np.frombuffer(data, dtype="<u4", count=1, offset=HEADER_BYTES)[0])
        if HEADER_BYTES + COUNT_BYTES + RECORD_DTYPE.itemsize * count == len(data):
            return _parse_binary(p, data, count)
    else:
        count = None
    if data.lstrip()[:5].lower() == b"solid" and b"\x00" not in data:
        return _parse_ascii(p, data)
    other = sniff_format(data[:4096])
    if other is not None:
        name, ext = other
        fix = f"rename it to {p.stem}{ext}" if ext else "convert it to STL, OBJ or PLY"
        raise MeshReadError(f"{p}: is not an STL file but looks like {name}; {fix}")
    if count is None:
        raise MeshReadError(
            f"{p}: {len(data)} bytes is shorter than the 84-byte header of a binary STL and "
            "the file is not ASCII STL (no 'solid' line); the file is truncated or not an STL"
        )
    expected = HEADER_BYTES + COUNT_BYTES + RECORD_DTYPE.itemsize * count
    raise MeshReadError(
        f"{p}: binary STL header says {count} triangles, which needs {expected} bytes, but "
        f"the file has {len(data)} bytes; the file is truncated or damaged: export it again"
    )


def _read_bytes(p: Path) -> bytes:
    # a folder, FIFO or device is named as such and never opened (undulate.inputs)
    return read_input_bytes(p, what="mesh", error=MeshReadError, hint="check the mesh path")


def _parse_binary(p: Path, data: bytes, count: int) -> StlData:
    if count == 0:
        raise MeshReadError(f"{p}: binary STL with zero triangles; the mesh is empty")
    rec = np.frombuffer(data, dtype=RECORD_DTYPE, count=count, offset=HEADER_BYTES + COUNT_BYTES)
    return StlData(
        triangles=rec["vertices"].astype(np.float64),
        normals=rec["normal"].astype(np.float32),
        header=bytes(data[:HEADER_BYTES]),
        binary=True,
    )


def _parse_ascii(p: Path, data: bytes) -> StlData:
    try:
        text = data.decode("ascii")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise MeshReadError(
            f"{p}: line {line}: non-ASCII byte in an ASCII STL; the file is damaged"
        ) from exc
    fast = _parse_ascii_fast(text)
    if fast is not None:
        return fast
    # Slow path: line by line, to accept unusual files (upper case, several solids) and to
    # name the line of a syntax error.
    rows = [(k + 1, line.split()) for k, line in enumerate(text.splitlines())]
    rows = [(k, tok) for k, tok in rows if tok]  # blank lines carry nothing
    first_no, first = rows[0]
    if first[0].lower() != "solid":
        raise MeshReadError(f"{p}: line {first_no}: expected 'solid', found {first[0]!r}")
    name = " ".join(first[1:]).encode("ascii")
    body = []
    for no, tok in rows:
        key = tok[0].lower()
        want = _FACET_KEYWORDS[len(body) % 7]
        if key in ("solid", "endsolid") and want != "facet":
            raise MeshReadError(
                f"{p}: line {no}: expected {want!r}, found {tok[0]!r} inside a facet; "
                "ASCII STL syntax error"
            )
        if key in ("solid", "endsolid"):  # several solids in one file are concatenated
            continue
        if key != want:
            raise MeshReadError(
                f"{p}: line {no}: expected {want!r}, found {tok[0]!r}; ASCII STL syntax error"
            )
        if len(body) % 7 == 1 and [t.lower() for t in tok] != ["outer", "loop"]:
            raise MeshReadError(
                f"{p}: line {no}: expected 'outer loop', found {' '.join(tok)!r}; "
                "ASCII STL syntax error"
            )
        if len(body) % 7 in (5, 6) and len(tok) != 1:
            raise MeshReadError(
                f"{p}: line {no}: expected {want!r} alone, found {' '.join(tok)!r}; "
                "ASCII STL syntax error"
            )
        body.append((no, key, tok))
    if rows[-1][1][0].lower() != "endsolid":
        raise MeshReadError(
            f"{p}: line {rows[-1][0]}: expected 'endsolid' at the end of the file, found "
            f"{rows[-1][1][0]!r}; the file is truncated: export it again"
        )
    if len(body) % 7:
        no = body[-1][0]
        raise MeshReadError(f"{p}: line {no}: file ends inside a facet; the file is truncated")
    m = len(body) // 7
    if m == 0:
        raise MeshReadError(f"{p}: ASCII STL with zero triangles; the mesh is empty")
    normals = np.empty((m, 3), dtype=np.float64)
    corners = np.empty((m, 3, 3), dtype=np.float64)
    for k, (no, _, tok) in enumerate(body):
        j = k % 7
        if j == 0:
            normals[k // 7] = _numbers(p, no, tok, head=("facet", "normal"))
        elif 2 <= j <= 4:
            corners[k // 7, j - 2] = _numbers(p, no, tok, head=("vertex",))
    return StlData(
        triangles=corners, normals=normals.astype(np.float32), header=name, binary=False
    )


# Token layout of one facet: "facet normal nx ny nz outer loop (vertex x y z)×3 endloop endfacet".
_FACET_TOKENS = 21
_KEYWORD_COLUMNS = {0: "facet", 1: "normal", 5: "outer", 6: "loop", 7: "vertex", 11: "vertex",
                    15: "vertex", 19: "endloop", 20: "endfacet"}
_NUMBER_COLUMNS = [2, 3, 4, 8, 9, 10, 12, 13, 14, 16, 17, 18]


def _parse_ascii_fast(text: str) -> StlData | None:
    """Parse a well-formed single-solid ASCII STL on whitespace tokens; None if it is not one."""
    tok = text.split()
    try:
        start = tok.index("facet")
        stop = len(tok) - tok[::-1].index("endfacet")
    except ValueError:
        return None
    head, tail = tok[:start], tok[stop:]
    if not head or head[0] != "solid" or not tail or tail[0] != "endsolid":
        return None
    if (stop - start) % _FACET_TOKENS or "solid" in tok[start:stop]:
        return None
    grid = np.array(tok[start:stop], dtype=object).reshape(-1, _FACET_TOKENS)
    for col, word in _KEYWORD_COLUMNS.items():
        if not np.all(grid[:, col] == word):
            return None
    try:
        nums = grid[:, _NUMBER_COLUMNS].astype(np.str_).astype(np.float64)
    except ValueError:
        return None
    return StlData(
        triangles=nums[:, 3:].reshape(-1, 3, 3),
        normals=nums[:, :3].astype(np.float32),
        header=" ".join(head[1:]).encode("ascii"),
        binary=False,
    )


def _numbers(p: Path, no: int, tok: list[str], *, head: tuple[str, ...]) -> list[float]:
    n = len(head)
    if [t.lower() for t in tok[:n]] != list(head) or len(tok) != n + 3:
        raise MeshReadError(
            f"{p}: line {no}: expected '{' '.join(head)} x y z', found {' '.join(tok)!r}"
        )
    try:
        return [float(t) for t in tok[n:]]
    except ValueError as exc:
        raise MeshReadError(
            f"{p}: line {no}: not a number in {' '.join(tok)!r}; ASCII STL syntax error"
        ) from exc


def deduplicate(triangles: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Merge exactly equal corners of a triangle soup into shared vertices.

    Parameters
    ----------
    triangles : ndarray, shape (m, 3, 3)
        Corner coordinates per triangle.

    Returns
    -------
    V : ndarray of float64, shape (n, 3)
        Distinct vertices, in order of first appearance in the soup.
    F : ndarray of int64, shape (m, 3)
        Faces in the input triangle order and corner order, so ``V[F]`` equals
        ``triangles`` exactly.

    Notes
    -----
    Equality is bitwise on the float64 values after mapping ``-0.0`` to ``+0.0`` (the two
    zeros are one point; this is the only value that changes).  METHODS §0: the
    dedup keeps the index list that restores the input triangle order.
    """
    T = np.asarray(triangles, dtype=np.float64)
    if T.ndim != 3 or T.shape[1:] != (3, 3):
        raise ValueError(f"triangles must have shape (m, 3, 3), got {T.shape}")
    flat = np.ascontiguousarray(T.reshape(-1, 3)) + 0.0  # -0.0 + 0.0 == +0.0
    keys = flat.view(np.dtype((np.void, flat.dtype.itemsize * 3))).ravel()
    _, first, inverse = np.unique(keys, return_index=True, return_inverse=True)
    # Renumber the sorted unique keys by first appearance so vertex ids follow the file.
    order = np.argsort(first, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    V = flat[first[order]]
    F = rank[inverse.ravel()].reshape(-1, 3).astype(np.int64)
    return V, F


def stl_normals(V32: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unit facet normals, shape (m, 3) float32, of the float32 vertices ``V32``.

    Zero-area faces get a zero normal (STL readers treat it as "recompute").
    """
    a, b, c = (V32[F[:, k]].astype(np.float64) for k in range(3))
    n = np.cross(b - a, c - a)
    norm = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.where(norm > 0, n / norm, 0.0)
    return n.astype(np.float32)


def write_stl(
    path: str | os.PathLike,
    V: np.ndarray,
    F: np.ndarray,
    *,
    binary: bool = True,
    header: bytes | str = b"undulate",
    protect: Iterable[str | os.PathLike] | None = None,
) -> Path:
    """Write the mesh ``(V, F)`` as an STL file, atomically.

    Parameters
    ----------
    path : str or path-like
        Destination file.
    V : ndarray, shape (n, 3)
        Vertices (stored as float32, as STL requires).
    F : ndarray of int, shape (m, 3)
        Faces; written in this order and orientation.
    binary : bool
        Binary (default) or ASCII STL.
    header : bytes or str
        Binary header text (at most 80 bytes, zero padded) or the ASCII solid name.
    protect : iterable of path-like, optional
        Files that must never be overwritten (the inputs of a run).

    Returns
    -------
    Path
        The written file.

    Raises
    ------
    OutputError
        When ``path`` is one of ``protect``, the header is too long, or writing fails.

    Notes
    -----
    The file is written under a temporary name in the destination folder and moved into
    place with :func:`os.replace`, so a reader never sees a half-written frame.  Normals
    are computed from the float32 vertices actually stored.  ASCII values are the
    shortest decimals of the float32 values, so reading either format back gives the
    same float32 triangles.
    """
    dest = Path(path)
    # the binary record pass checks the indices itself, in the same sweep
    V, F = mesh_arrays(V, F, check_indices=not binary, cast=False)
    for q in protect or ():
        if _same_file(dest, Path(q)):
            raise OutputError(
                f"{dest}: refusing to overwrite the input mesh {q}; choose another output path"
            )
    head = header.encode("ascii", "replace") if isinstance(header, str) else bytes(header)
    if not binary:
        V32 = np.ascontiguousarray(V, dtype=np.float32)
        atomic_write_bytes(dest, _ascii_payload(V32, F, stl_normals(V32, F), head))
        return dest
    if len(head) > HEADER_BYTES:
        raise OutputError(
            f"{dest}: STL header is {len(head)} bytes, at most {HEADER_BYTES} fit; shorten it"
        )
    m = F.shape[0]
    # records stream through one cache-sized block; a bad index raises ValueError and
    # the temporary file goes
    with atomic_path(dest) as tmp, open(tmp, "wb") as fh:
        fh.write(head.ljust(HEADER_BYTES, b"\0") + np.uint32(m).astype("<u4").tobytes())
        for records in binary_records(V, F):
            fh.write(records)
    return dest


#: Faces per block of :func:`binary_records`: 3.3 MB of records, a cache-sized buffer
#: reused for the whole file instead of the file's size in memory.
RECORD_BLOCK = 65536


def binary_records(V: np.ndarray, F: np.ndarray, *, block: int | None = None):
    """Yield the binary STL records of faces ``F`` of vertices ``V``, a block at a time.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (m); rounded to float32 as stored.
    F : ndarray of int, shape (m, 3)
        Faces, in the order written.
    block : int, optional
        Faces per yielded block (default :data:`RECORD_BLOCK`).

    Yields
    ------
    memoryview
        ``50 · b`` bytes per block of ``b`` faces: normal (as :func:`stl_normals`, from
        the float32 corners), the three corners, a zero attribute.  The same buffer is
        reused: consume each block before asking for the next.

    Raises
    ------
    ValueError
        When a face indexes a vertex outside ``0..n-1``.
    """
    F = np.ascontiguousarray(F)
    m = F.shape[0]
    block = max(int(block or RECORD_BLOCK), 1)
    if sys.byteorder != "little":  # the compiled pass stores native floats
        V32 = np.ascontiguousarray(V, dtype=np.float32)
        for a in range(0, m, block):
            Fb = F[a:a + block]
            if Fb.size and (Fb.min() < 0 or Fb.max() >= len(V32)):
                raise ValueError(f"F indexes vertices outside 0..{len(V32) - 1}")
            rec = np.zeros(len(Fb), dtype=RECORD_DTYPE)
            rec["normal"] = stl_normals(V32, Fb)
            rec["vertices"] = V32[Fb]
            yield memoryview(rec.view(np.uint8))
        return
    # the float32 corners as stored, in half the bytes: on a mesh whose triangle order
    # jumps about the body they stay in cache far more often than float64 ones
    V = np.ascontiguousarray(V, dtype=np.float32)
    buf = np.empty(min(block, m), dtype=stl_nb.STL_RECORD_FLAT)
    raw = buf.view(np.uint8)
    for a in range(0, m, block):
        Fb = F[a:a + block]
        if stl_nb.stl_records(V, Fb, buf[:len(Fb)]):
            raise ValueError(f"F indexes vertices outside 0..{len(V) - 1}")
        yield memoryview(raw[:RECORD_DTYPE.itemsize * len(Fb)])


def _ascii_payload(V32: np.ndarray, F: np.ndarray, normals: np.ndarray, name: bytes) -> bytes:
    name_s = name.decode("ascii", "replace").replace("\x00", "").strip()
    facet = (
        "facet normal {} {} {}\n outer loop\n  vertex {} {} {}\n  vertex {} {} {}\n"
        "  vertex {} {} {}\n endloop\nendfacet\n"
    )
    values = np.concatenate([normals[:, None, :], V32[F]], axis=1).reshape(len(F), 12)
    # str of a float32 is its shortest decimal that reads back to the same float32;
    # format each distinct value once.
    uniq, idx = np.unique(values, return_inverse=True)
    strs = np.array([str(x) for x in uniq], dtype=object)[idx.reshape(values.shape)]
    body = "".join(facet.format(*row) for row in strs)
    return f"solid {name_s}\n{body}endsolid {name_s}\n".encode("ascii")


def _same_file(a: Path, b: Path) -> bool:
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
    except OSError:
        pass
    return os.path.realpath(a) == os.path.realpath(b)


