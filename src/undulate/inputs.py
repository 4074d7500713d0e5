"""Input files checked for what they are before they are opened.

A path named as a mesh, a configuration, a landmarks or labels file may be a folder,
a FIFO that blocks the reader for ever, a character device that never ends
(``/dev/zero``), a socket, or a dangling link.  :func:`check_input_file` looks with
``os.stat`` (links followed) and refuses everything but a regular file, with the kind
named; :func:`read_input_bytes` then opens it without blocking, checks the opened
descriptor again (the path may have changed in between) and reads at most the stated
number of bytes, so that no input can make undulate allocate more than its size cap.
:func:`read_input_text` and :func:`read_input_npy` add the checks of a text file and of
a NumPy ``.npy`` array (its header's shape against the bytes that follow).
"""

from __future__ import annotations

import io
import math
import os
import stat
from pathlib import Path

import numpy as np

from undulate.atomic import output_named
from undulate.errors import MeshReadError, OutputError, UndulateError

__all__ = ["MAX_BYTES", "MAX_INFLATED_BYTES", "check_input_file", "check_output_file",
           "path_kind", "read_input_bytes", "read_input_npy", "read_input_text", "sniff_format"]

#: Size caps per kind of input, in bytes.  A binary STL of 20 M triangles (the
#: largest body the configuration allows) is 1 GB, its ASCII form about 5 GB; a
#: configuration or landmarks file is a few kB; a solver's force history about 100 bytes a
#: time step (10 M steps in 1 GiB); measurements (midlines, markers) 30 bytes a sample.
MAX_BYTES = {
    "mesh": 8 * 1024**3,
    "configuration": 16 * 1024**2,
    "landmarks": 16 * 1024**2,
    "labels": 1024**3,
    "OpenFOAM": 8 * 1024**3,
    "wave table": 256 * 1024**2,
    "forces": 1024**3,
    "measurements": 64 * 1024**2,
    "skeleton": 16 * 1024**2,
    "prepare record": 1024**2,
}
#: Most bytes the compressed arrays of one mesh file may inflate to.  A body of 20 M
#: triangles (the largest a configuration builds) needs about 1 GB as float64 points
#: and int64 connectivity and offsets; a zlib block can inflate 1000-fold, so a 5 MB
#: file could otherwise ask for 5 GB.
MAX_INFLATED_BYTES = 2 * 1024**3

_KINDS = (
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def path_kind(path: str | os.PathLike) -> str:
    """Say what ``path`` is, in words (a regular file, a folder, a FIFO, a device...).

    Parameters
    ----------
    path : str or path-like
        Any path; symbolic links are followed.

    Returns
    -------
    str
        ``"a regular file"``, ``"a folder"``, ``"a FIFO (named pipe)"``, ``"a character
        device"``, ``"a block device"``, ``"a socket"``, ``"a dangling symbolic link"``,
        ``"missing"`` or ``"unreadable (<reason>)"``.
    """
    p = Path(path)
    try:
        mode = os.stat(p).st_mode
    except FileNotFoundError:
        return "a dangling symbolic link" if os.path.islink(p) else "missing"
    except NotADirectoryError:
        return "missing"
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    return _mode_kind(mode)


def _mode_kind(mode: int) -> str:
    if stat.S_ISREG(mode):
        return "a regular file"
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def check_input_file(path: str | os.PathLike, *, what: str = "mesh",
                     error: type[UndulateError] = MeshReadError, hint: str = "") -> Path:
    """Refuse an input path that is not a regular file of at most its size cap.

    Parameters
    ----------
    path : str or path-like
        The input.
    what : str
        Its kind, a key of :data:`MAX_BYTES` (``"mesh"``, ``"configuration"``,
        ``"landmarks"``, ``"labels"``, ``"OpenFOAM"``).
    error : type
        The :class:`~undulate.errors.UndulateError` subclass to raise.
    hint : str
        The fix for a missing file (default: "check the <what> path").

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    UndulateError
        Of class ``error``: missing, a dangling link, a folder, a FIFO, a device, a
        socket, unreadable, or larger than ``MAX_BYTES[what]``.
    """
    p = Path(path)
    kind = path_kind(p)
    fix = hint or f"check the {what} path"
    if kind == "missing":
        raise error(f"{p}: no such file; {fix}")
    if kind == "a dangling symbolic link":
        raise error(f"{p}: a symbolic link to {os.readlink(p)!r}, which does not exist; {fix}")
    if kind.startswith("unreadable"):
        raise error(f"{p}: cannot be read: {kind[len('unreadable ('):-1]}; check its permissions")
    if kind != "a regular file":
        raise error(f"{p}: is {kind}, not a regular file; give the path of {_a(what)} file")
    _check_size(p, os.stat(p).st_size, what, error)
    return p


def _a(word: str) -> str:
    """``word`` with its indefinite article: "a mesh", "an OpenFOAM"."""
    return f"{'an' if word[:1].lower() in 'aeio' else 'a'} {word}"


def _check_size(p: Path, size: int, what: str, error) -> None:
    cap = MAX_BYTES.get(what)
    if cap is not None and size > cap:
        raise error(f"{p}: {size:,} bytes is more than the {cap:,} {_a(what)} file may have; "
                    "check that this is the right file")


def read_input_bytes(path: str | os.PathLike, *, what: str = "mesh",
                     error: type[UndulateError] = MeshReadError, hint: str = "",
                     growing: bool = False) -> bytes:
    """Read a whole input file after :func:`check_input_file`, never blocking, never unbounded.

    Parameters
    ----------
    path : str or path-like
        The input.
    what, error, hint
        As for :func:`check_input_file`.
    growing : bool
        The file may still be written to (a solver's log): read what it held when it was
        opened, not refused for growing.

    Returns
    -------
    bytes
        The file's content.

    Raises
    ------
    UndulateError
        Of class ``error``, as :func:`check_input_file`, and when the path was replaced
        by something else between the check and the open.
    """
    p = check_input_file(path, what=what, error=error, hint=hint)
    try:
        fd = os.open(p, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        raise error(f"{p}: cannot be read ({exc.strerror or exc}); check its permissions") \
            from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            raise error(f"{p}: is {_mode_kind(st.st_mode)}, not a regular file; give the path "
                        f"of {_a(what)} file")
        _check_size(p, st.st_size, what, error)
        # one byte more reveals a file still growing
        chunks, left = [], st.st_size + (0 if growing else 1)
        while left > 0:
            chunk = os.read(fd, min(left, 1 << 24))
            if not chunk:
                break
            chunks.append(chunk)
            left -= len(chunk)
        data = b"".join(chunks)
    except OSError as exc:
        raise error(f"{p}: cannot be read ({exc.strerror or exc})") from None
    finally:
        os.close(fd)
    if len(data) > st.st_size:
        raise error(f"{p}: the file grew while it was read; read it when it is complete")
    return data


def read_input_text(path: str | os.PathLike, *, what: str,
                    error: type[UndulateError] = MeshReadError, hint: str = "") -> str:
    """Read a text input file as :func:`read_input_bytes` does, and decode it as UTF-8.

    Parameters
    ----------
    path : str or path-like
        The input.
    what, error, hint
        As for :func:`check_input_file`.

    Returns
    -------
    str
        The text (a leading byte-order mark removed).

    Raises
    ------
    UndulateError
        Of class ``error``, as :func:`read_input_bytes`, and for a file that is not
        UTF-8 text (a binary file); the message says where, never what it holds.
    """
    data = read_input_bytes(path, what=what, error=error, hint=hint)
    nul = data.find(b"\x00")
    try:
        if nul >= 0:
            raise UnicodeDecodeError("utf-8", data, nul, nul + 1, "NUL byte")
        return data.decode("utf-8").removeprefix("\ufeff")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: is not a text file (byte {exc.start:,} is not UTF-8 text: a "
                    f"binary file?); give the path of {_a(what)} file") from None


def read_input_npy(path: str | os.PathLike, *, what: str = "labels",
                   error: type[UndulateError] = MeshReadError, hint: str = "") -> np.ndarray:
    """Read a NumPy ``.npy`` array after checking its header against the file's size.

    Parameters
    ----------
    path : str or path-like
        The input.
    what, error, hint
        As for :func:`check_input_file`.

    Returns
    -------
    ndarray
        The array (a read-only view of the file's bytes).

    Raises
    ------
    UndulateError
        Of class ``error``, as :func:`read_input_bytes`; for a file that is not a
        ``.npy`` array, holds Python objects, or whose header states a shape that the
        bytes after it do not hold (checked before anything is allocated:
        ``numpy.load`` allocates the shape first).
    """
    data = read_input_bytes(path, what=what, error=error, hint=hint)
    fh = io.BytesIO(data)
    fmt = np.lib.format
    try:
        reader = {(1, 0): fmt.read_array_header_1_0, (2, 0): fmt.read_array_header_2_0}.get(
            fmt.read_magic(fh))
        if reader is None:
            raise ValueError("a .npy format version other than 1.0 or 2.0")
        shape, fortran, dtype = reader(fh)
    except ValueError as exc:
        raise error(f"{path}: not a .npy array ({exc}); save it with numpy.save") from None
    if dtype.hasobject:
        raise error(f"{path}: the array holds Python objects, which are not read; save "
                    "numbers with numpy.save")
    count, left = math.prod(shape), len(data) - fh.tell()
    if count * dtype.itemsize != left:
        raise error(f"{path}: the header states {count:,} values of {dtype} "
                    f"({count * dtype.itemsize:,} bytes) but {left:,} bytes follow it; the "
                    "file is truncated or damaged: save it again")
    return np.frombuffer(data, dtype=dtype, count=count, offset=fh.tell()).reshape(
        shape, order="F" if fortran else "C")


#: Signatures of mesh formats that are often given a wrong extension.
_SIGNATURES = (
    (b"ply\n", "PLY", ".ply"), (b"ply\r\n", "PLY", ".ply"),
    (b"OFF", "OFF", ".off"), (b"<?xml", "XML (VTK, COLLADA, 3MF part...)", None),
    (b"PK\x03\x04", "ZIP (3MF, or a compressed archive)", None),
    (b"\x1f\x8b", "gzip-compressed", None), (b"glTF", "binary glTF", ".glb"),
    (b"{", "JSON (glTF?)", None),
)
_OBJ_WORDS = (b"v", b"vn", b"vt", b"f", b"o", b"g", b"mtllib", b"usemtl", b"s")


def check_output_file(path: str | os.PathLike, *, suffix: str, option: str,
                      inputs=()) -> Path:
    """Refuse an output file name before anything is written.

    The name must end in ``suffix`` (:func:`undulate.atomic.output_named`), must not
    be a symbolic link (dangling or not: undulate does not write through a link), must
    not name an existing folder, FIFO or device, must lie in an existing folder and
    must not be one of ``inputs`` (also through a link or a hard link).

    Parameters
    ----------
    path : str or path-like
        The output named by the user.
    suffix : str
        Its required ending, lower case with the dot (``".toml"``).
    option : str
        The option that named it (``"--out"``), for the message.
    inputs : iterable of path-like
        The inputs of the command (None entries are skipped).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputError
        Naming the output, the defect and the fix.
    """
    p = output_named(path, suffix, option)
    if os.path.islink(p):
        raise OutputError(f"{p}: {option} is a symbolic link to {os.readlink(p)!r}; give the "
                          "real file name instead (undulate does not write through a link)")
    kind = path_kind(p)
    if kind not in ("missing", "a regular file"):
        raise OutputError(f"{p}: {option} names {kind}; give the name of a file to write")
    if not p.parent.is_dir():
        raise OutputError(f"{p}: the folder {p.parent} does not exist; create it first")
    for q in inputs:
        if q is not None and _same_file(p, Path(q)):
            raise OutputError(f"{p}: {option} would overwrite the input {q}; choose another "
                              "name")
    return p


def _same_file(a: Path, b: Path) -> bool:
    """Whether two paths name one file (the same path, a link to it or a hard link)."""
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


#: Signatures of mesh formats that are often given a wrong extension.
_SIGNATURES = (
    (b"ply\n", "PLY", ".ply"), (b"ply\r\n", "PLY", ".ply"),
    (b"OFF", "OFF", ".off"), (b"<?xml", "XML (VTK, COLLADA, 3MF part...)", None),
    (b"PK\x03\x04", "ZIP (3MF, or a compressed archive)", None),
    (b"\x1f\x8b", "gzip-compressed", None), (b"glTF", "binary glTF", ".glb"),
    (b"{", "JSON (glTF?)", None),
)
_OBJ_WORDS = (b"v", b"vn", b"vt", b"f", b"o", b"g", b"mtllib", b"usemtl", b"s")


def sniff_format(head: bytes) -> tuple[str, str | None] | None:
    """Recognise a mesh file of another format from its first bytes.

    Parameters
    ----------
    head : bytes
        The first few kilobytes of the file.

    Returns
    -------
    (str, str or None) or None
        The format's name and its usual extension, or None when nothing is recognised.

    Notes
    -----
    OBJ has no signature: the file counts as OBJ when its first non-comment lines
    start with OBJ keywords (``v``, ``vn``, ``f``, ``o``, ``g``, ``mtllib`` …) and the
    head has no NUL byte.
    """
    for sig, name, ext in _SIGNATURES:
        if head.lstrip(b" \t\r\n").startswith(sig):
            return name, ext
    if b"\x00" in head:
        return None
    lines = [s.strip() for s in head.splitlines()[:50]]
    words = [s.split(None, 1)[0] for s in lines if s and not s.startswith(b"#")]
    if words and all(w in _OBJ_WORDS for w in words[:-1] or words):
        return "OBJ", ".obj"
    return None
