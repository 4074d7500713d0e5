"""Reading an OpenFOAM case: boundary-data lists, and the points of one patch of a polyMesh.

:func:`read_patch_points` reads the point labels and coordinates of one patch from an
ASCII ``constant/polyMesh`` (``points``, ``faces``, ``boundary``; ``.gz`` files are
inflated within a bound) so that the sample points of the boundary data can be taken
from the CFD mesh itself; :func:`read_vector_list` reads back a bare ``N ( (x y z) ... )``
list of ``constant/boundaryData``.  Every file is read as an input (a regular file of
bounded size), and a defect is named with its file.
"""

from __future__ import annotations

import os
import re
import warnings
import zlib
from pathlib import Path

import numpy as np

from undulate.errors import MeshDefectError, MeshReadError
from undulate.inputs import MAX_BYTES, check_input_file, read_input_bytes
from undulate.outputs.cfd.foam import time_name

__all__ = ["MAX_INFLATION", "read_patch_points", "read_vector_list"]


def read_vector_list(path: str | os.PathLike[str]) -> np.ndarray:
    """Read a bare ``N ( (x y z) ... )`` list of boundary data (:func:`format_vector_list`'s).

    Parameters
    ----------
    path : str or os.PathLike
        A ``points`` or ``pointDisplacement`` file of ``constant/boundaryData``.

    Returns
    -------
    ndarray, shape (n, 3)
        The vectors.

    Raises
    ------
    MeshReadError
        If the path is not a regular file, the file is not ASCII, holds no list, or its
        entries are not numbers or not as many as it announces.
    MeshDefectError
        If a vector is not finite (NaN or infinite), naming the first.
    """
    path = Path(path)
    check_input_file(path, what="OpenFOAM", error=MeshReadError)
    try:
        text = _COMMENT.sub(" ", path.read_bytes().decode("ascii"))
    except UnicodeDecodeError as exc:
        raise MeshReadError(f"{path}: is not an ASCII OpenFOAM list ({exc.reason} at byte "
                            f"{exc.start}); write the boundary data again") from None
    except OSError as exc:
        raise MeshReadError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    n, body, _ = _list_body(text, path)
    values = _parse_numbers(body.replace("(", " ").replace(")", " "), np.float64, path)
    if values.size != 3 * n:
        raise MeshReadError(f"{path}: announces {n} vectors but holds {values.size} numbers "
                            f"(expected {3 * n}); write the boundary data again")
    X = values.reshape(n, 3)
    bad = np.flatnonzero(~np.isfinite(X).all(axis=1))
    if len(bad):
        raise MeshDefectError(f"{path}: vector {int(bad[0])} is not finite "
                              f"({X[bad[0]].tolist()}; {len(bad)} such); write the boundary "
                              "data again")
    return X


# ----------------------------------------------------------------------- mesh reader


def read_patch_points(
    case_dir: str | os.PathLike[str], patch: str, *, time: float | str | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """Read the points of one patch of an OpenFOAM case.

    Parameters
    ----------
    case_dir : str or os.PathLike
        OpenFOAM case folder holding ``constant/polyMesh/{points,faces,boundary}``
        in ASCII format (gzip-compressed ``.gz`` files are read too).
    patch : str
        Name of the patch.
    time : float or str, optional
        Read the point coordinates of a moved mesh from ``<time>/polyMesh/points``
        (a float is named by :func:`time_name`, a string is the folder name);
        the topology always comes from ``constant/polyMesh``.  Default: the
        ``constant/polyMesh`` points.

    Returns
    -------
    labels : ndarray of int64, shape (k,)
        Mesh point labels of the patch, each once, in the order they first occur
        in the patch faces (the order OpenFOAM gives a patch's local points).
    points : ndarray of float64, shape (k, 3)
        Their coordinates in the mesh's units (metres).

    Raises
    ------
    MeshReadError
        If the case, a polyMesh file or the patch is missing (the message lists
        the patches there are), a file is binary, or a list is malformed.
    """
    mesh = Path(case_dir) / "constant" / "polyMesh"
    if not Path(case_dir).is_dir():
        raise MeshReadError(f"OpenFOAM case {str(case_dir)!r} does not exist")
    patches = _read_boundary(mesh)
    if patch not in patches:
        raise MeshReadError(
            f"patch {patch!r} is not in {str(mesh / 'boundary')!r}; the patches are "
            f"{', '.join(patches) or '(none)'}"
        )
    start, n_faces = patches[patch]
    if n_faces == 0:
        raise MeshReadError(
            f"{mesh / 'boundary'}: patch {patch!r} has no faces (nFaces 0); give the patch of "
            "the body's surface, or mesh the case again"
        )
    offsets, flat = _read_faces(mesh)
    if start < 0 or start + n_faces > len(offsets) - 1:
        raise MeshReadError(
            f"patch {patch!r} faces {start}..{start + n_faces} lie outside the "
            f"{len(offsets) - 1} faces of {str(mesh / 'faces')!r}"
        )
    patch_labels = flat[offsets[start] : offsets[start + n_faces]]
    _, first = np.unique(patch_labels, return_index=True)
    labels = patch_labels[np.sort(first)]
    if time is not None:
        folder = time if isinstance(time, str) else time_name(time)
        points = _read_points(Path(case_dir) / folder / "polyMesh")
    else:
        points = _read_points(mesh)
    if len(labels) and (labels.min() < 0 or labels.max() >= len(points)):
        raise MeshReadError(
            f"faces of patch {patch!r} refer to point {int(labels.max())} but "
            f"{str(mesh / 'points')!r} holds {len(points)} points"
        )
    return labels.astype(np.int64), points[labels]


_COMMENT = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_FOAMFILE = re.compile(r"FoamFile\s*\{([^}]*)\}", re.S)
_ENTRY = re.compile(r"(\w+)\s+([^;]*);")


#: Most a gzip-compressed OpenFOAM file may inflate, as a multiple of its size.
MAX_INFLATION = 100


def _gunzip(data: bytes, path: Path) -> bytes:
    """Inflate a gzip file's bytes to at most :data:`MAX_INFLATION` times their size.

    A few kilobytes of zlib can state gigabytes.  The ASCII numbers and face lists of an
    OpenFOAM mesh inflate a few to a few tens of times, so the inflation stops, with an
    error naming the file, past ``MAX_INFLATION`` times the compressed size (at least
    256 MiB, at most the OpenFOAM input cap), before the memory is taken.
    """
    cap = min(MAX_BYTES["OpenFOAM"], max(256 * 1024**2, MAX_INFLATION * len(data)))
    inflater = zlib.decompressobj(wbits=16 + zlib.MAX_WBITS)
    out = inflater.decompress(data, cap + 1)
    if len(out) > cap or inflater.unconsumed_tail:
        raise MeshReadError(f"{path}: inflates to more than {cap:,} bytes, over {MAX_INFLATION} "
                            "times its size, which no OpenFOAM mesh file does; write the mesh "
                            "again (writeCompression off) or check the file")
    if not inflater.eof:
        raise EOFError("the compressed stream ends early")
    return out


def _read_foam_text(path: Path) -> tuple[dict[str, str], str]:
    """Return the FoamFile header entries and the body text (comments removed)."""
    for candidate in (path, path.with_name(path.name + ".gz")):
        if candidate.is_file():
            break
    else:
        raise MeshReadError(
            f"{str(path)!r} does not exist; is {str(path.parent.parent.parent)!r} an "
            "OpenFOAM case with a mesh (run blockMesh or snappyHexMesh first)?"
        )
    try:
        raw = read_input_bytes(candidate, what="OpenFOAM", error=MeshReadError)
        if candidate.suffix == ".gz":
            raw = _gunzip(raw, candidate)
    except (OSError, EOFError, zlib.error) as exc:
        what = ("the compressed file is truncated or damaged"
                if candidate.suffix == ".gz" and not isinstance(exc, FileNotFoundError)
                else "cannot be read")
        raise MeshReadError(f"{candidate}: {what} ({exc}); write the mesh again") from exc
    header_end = raw.find(b"}")
    head = raw[: header_end + 1].decode("ascii", errors="replace")
    match = _FOAMFILE.search(_COMMENT.sub(" ", head))
    header = dict(_ENTRY.findall(match.group(1))) if match else {}
    if header.get("format", "ascii").strip() != "ascii":
        raise MeshReadError(
            f"{str(candidate)!r} is in {header['format']} format; only ASCII meshes are "
            "read: run `foamFormatConvert` with `writeFormat ascii` in system/controlDict"
        )
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError as exc:
        raise MeshReadError(f"{str(candidate)!r} is not an ASCII OpenFOAM file: {exc}") from exc
    text = _COMMENT.sub(" ", text)
    if match:
        text = _FOAMFILE.sub(" ", text, count=1)
    return header, text


def _list_body(text: str, path: Path) -> tuple[int, str, str]:
    """Split ``N ( ... )`` into N, the text inside the outer parentheses and the rest."""
    open_at = text.find("(")
    if open_at < 0:
        raise MeshReadError(f"{str(path)!r} holds no list `N ( ... )`")
    head = text[:open_at].split()
    try:
        n = int(head[-1])
    except (IndexError, ValueError) as exc:
        raise MeshReadError(f"{str(path)!r}: no list size before its first '('") from exc
    # Find the matching close parenthesis without a Python loop over characters:
    # cumulative depth over the positions of all parentheses.
    chars = np.frombuffer(text.encode("ascii"), dtype=np.uint8)
    pos = np.flatnonzero((chars == ord("(")) | (chars == ord(")")))
    pos = pos[pos >= open_at]
    depth = np.cumsum(np.where(chars[pos] == ord("("), 1, -1))
    closing = np.flatnonzero(depth == 0)
    if len(closing) == 0:
        raise MeshReadError(f"{str(path)!r}: the list is not closed by ')'; truncated file?")
    close_at = int(pos[closing[0]])
    return n, text[open_at + 1 : close_at], text[close_at + 1 :]


def _read_points(mesh: Path) -> np.ndarray:
    path = mesh / "points"
    _, text = _read_foam_text(path)
    n, body, _ = _list_body(text, path)
    values = _parse_numbers(body.replace("(", " ").replace(")", " "), np.float64, path)
    if values.size != 3 * n:
        raise MeshReadError(
            f"{str(path)!r} announces {n} points but holds {values.size} numbers (expected {3 * n})"
        )
    return values.reshape(n, 3)


def _read_faces(mesh: Path) -> tuple[np.ndarray, np.ndarray]:
    """Return CSR offsets (n_faces + 1,) and the flat point labels of all faces."""
    path = mesh / "faces"
    header, text = _read_foam_text(path)
    if header.get("class", "").strip() == "faceCompactList":
        n_off, body, rest = _list_body(text, path)
        offsets = _parse_numbers(body, np.int64, path)
        n_lab, body2, _ = _list_body(rest, path)
        flat = _parse_numbers(body2, np.int64, path)
        if (
            offsets.size != n_off
            or flat.size != n_lab
            or (n_off and (offsets[0] != 0 or offsets[-1] != n_lab))
        ):
            raise MeshReadError(f"{str(path)!r}: compact face list sizes do not agree")
        return offsets, flat
    n, body, _ = _list_body(text, path)
    # Each face is `k(l1 ... lk)`.  Parentheses become the sentinels -1 and -2 so
    # that one numeric parse reads everything; a value followed by -1 is a face
    # size, values between -1 and -2 are labels.
    ints = _parse_numbers(body.replace("(", " -1 ").replace(")", " -2 "), np.int64, path)
    is_open = ints == -1
    is_close = ints == -2
    open_at = np.flatnonzero(is_open)
    if len(open_at) != n or int(is_close.sum()) != n or (n and open_at[0] == 0):
        raise MeshReadError(
            f"{str(path)!r} announces {n} faces but holds {len(open_at)} `k(...)` entries"
        )
    sizes = ints[open_at - 1]
    is_label = ~(is_open | is_close)
    is_label[open_at - 1] = False
    flat = ints[is_label]
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    if offsets[-1] != flat.size or np.any(flat < 0):
        raise MeshReadError(f"{str(path)!r}: face sizes do not match their label counts")
    return offsets, flat


def _read_boundary(mesh: Path) -> dict[str, tuple[int, int]]:
    """Return ``{patch: (startFace, nFaces)}`` in file order."""
    path = mesh / "boundary"
    _, text = _read_foam_text(path)
    _, body, _ = _list_body(text, path)
    patches: dict[str, tuple[int, int]] = {}
    for name, entries in re.findall(r"([^\s{}()]+)\s*\{([^{}]*)\}", body):
        values = dict(_ENTRY.findall(entries))
        try:
            patches[name] = (int(values["startFace"]), int(values["nFaces"]))
        except (KeyError, ValueError) as exc:
            raise MeshReadError(
                f"{str(path)!r}: patch {name!r} lacks an integer startFace or nFaces"
            ) from exc
    return patches


def _parse_numbers(text: str, dtype: type, path: Path) -> np.ndarray:
    """Parse whitespace-separated numbers; every token must be one."""
    n_tokens = len(text.split())
    with warnings.catch_warnings():
        # At the first token that is not a number numpy either stops with a
        # DeprecationWarning (older releases) or raises ValueError (newer ones).
        warnings.simplefilter("ignore", DeprecationWarning)
        try:
            values = np.fromstring(text, dtype=dtype, sep=" ")
        except ValueError:
            values = np.empty(0)
    if values.size != n_tokens:
        raise MeshReadError(
            f"{path}: a list entry is not a valid number (read {values.size} of "
            f"{n_tokens} entries); write the file again"
        )
    return values
