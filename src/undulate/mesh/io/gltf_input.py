"""A glTF or GLB file checked before trimesh reads it: its buffers, chunks and declared sizes.

trimesh reads a ``.gltf`` by opening every buffer ``uri`` relative to the file, so a
buffer may name a FIFO (the read blocks for ever), ``../../etc/passwd`` or an absolute
path; it reads a GLB chunk by the length its header states and fills an accessor without
a buffer with as many zeros as it declares.  :func:`checked_gltf` reads the file and its
buffers first, with the rules below, and returns what trimesh then needs (the JSON and a
mapping of each buffer ``uri`` to its bytes), so trimesh opens no file itself:

- a buffer ``uri`` is a relative path that stays inside the model's folder (no ``..``,
  no absolute path, no scheme such as ``file:`` or ``https:``, no link leading out),
  read as an input file (:func:`undulate.inputs.read_input_bytes`: a regular file of
  at most the mesh size cap, never blocking), or a ``data:`` URI of at most that cap;
- every buffer holds the ``byteLength`` it states, every buffer view lies inside its
  buffer and every accessor inside its view; an accessor without a view (zeros) holds
  at most as many bytes as the file and its buffers;
- a GLB's chunks lie inside the file;
- the default scene draws at most :data:`undulate.limits.MAX_TRIANGLES` triangles,
  instances counted, and its node tree has no cycle.

Images are not read (the surface is all undulate takes from a glTF).
"""

from __future__ import annotations

import base64
import binascii
import json
import struct
import urllib.parse
from pathlib import Path, PurePosixPath

from undulate.errors import MeshReadError
from undulate.inputs import MAX_BYTES, read_input_bytes
from undulate.limits import MAX_TRIANGLES

__all__ = ["checked_gltf", "data_uri_bytes", "glb_chunks"]

_GLB_MAGIC, _JSON_CHUNK, _BIN_CHUNK = 0x46546C67, 0x4E4F534A, 0x004E4942
_COMPONENT_BYTES = {5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4}
_COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
_FIX = "export the model again (or as one .glb)"


def _shown(text: str, n: int = 60) -> str:
    """A name from the file, quoted and cut to ``n`` characters."""
    return repr(text if len(text) <= n else text[:n] + "...")


def glb_chunks(data: bytes) -> tuple[dict, bytes | None]:
    """The JSON and the first binary chunk of a GLB, every length checked against the file.

    Parameters
    ----------
    data : bytes
        The whole file.

    Returns
    -------
    tree : dict
        The parsed JSON chunk.
    binary : bytes or None
        The first ``BIN`` chunk, if any.

    Raises
    ------
    MeshReadError
        No GLB header, a version other than 2, or a length that reaches past the file.
    """
    if len(data) < 12:
        raise MeshReadError(f"{len(data)} bytes is shorter than the 12-byte GLB header; "
                            "the file is truncated")
    magic, version, total = struct.unpack_from("<III", data)
    if magic != _GLB_MAGIC:
        raise MeshReadError("not a binary glTF (no 'glTF' at its start); give the .glb "
                            "file, or name a JSON glTF .gltf")
    if version != 2:
        raise MeshReadError(f"GLB version {version}: only glTF 2.0 is read; {_FIX}")
    if total > len(data):
        raise MeshReadError(f"the GLB header states {total:,} bytes but the file has "
                            f"{len(data):,}; the file is truncated: {_FIX}")
    chunks, pos = [], 12
    while pos + 8 <= total:
        length, kind = struct.unpack_from("<II", data, pos)
        if pos + 8 + length > total:
            raise MeshReadError(f"GLB chunk {len(chunks)} states {length:,} bytes but only "
                                f"{total - pos - 8:,} follow; the file is truncated: {_FIX}")
        chunks.append((kind, data[pos + 8:pos + 8 + length]))
        pos += 8 + length
    if not chunks or chunks[0][0] != _JSON_CHUNK:
        raise MeshReadError(f"a GLB starts with its JSON chunk, this one does not; {_FIX}")
    tree = _json_tree(chunks[0][1])
    binary = next((c for kind, c in chunks[1:] if kind == _BIN_CHUNK), None)
    return tree, binary


def _json_tree(data: bytes) -> dict:
    try:
        tree = json.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise MeshReadError(f"not a glTF: a .gltf is JSON text and this file is binary; "
                            f"name a binary glTF .glb, or {_FIX}") from None
    except json.JSONDecodeError as exc:
        raise MeshReadError(f"not valid glTF JSON (line {exc.lineno}: {exc.msg}); "
                            f"{_FIX}") from None
    if not isinstance(tree, dict):
        raise MeshReadError(f"the glTF JSON is a {type(tree).__name__}, not an object; {_FIX}")
    return tree


def data_uri_bytes(uri: str, *, cap: int | None = None) -> bytes:
    """The bytes of a ``data:`` URI, refused unencoded above ``cap``.

    Parameters
    ----------
    uri : str
        ``data:[<type>][;base64],<payload>``.
    cap : int, optional
        Largest decoded size (default the mesh size cap, :data:`undulate.inputs.MAX_BYTES`).

    Returns
    -------
    bytes

    Raises
    ------
    MeshReadError
        No comma, invalid base64, or more than ``cap`` bytes (known from the payload's
        length before anything is decoded).
    """
    cap = MAX_BYTES["mesh"] if cap is None else cap
    head, comma, payload = uri.partition(",")
    if not comma:
        raise MeshReadError(f"the data: URI {_shown(uri, 40)} has no ',' before its data; "
                            f"{_FIX}")
    b64 = head.lower().endswith(";base64")
    size = 3 * (len(payload) // 4) if b64 else len(payload)  # an upper bound for %-escapes
    if size > cap:
        raise MeshReadError(f"a data: URI of {size:,} bytes is more than the {cap:,} a mesh "
                            f"may have; {_FIX}")
    if not b64:
        return urllib.parse.unquote_to_bytes(payload)
    try:
        return base64.b64decode(payload, validate=True)
    except (binascii.Error, ValueError):
        raise MeshReadError(f"a data: URI is not valid base64; {_FIX}") from None


def _beside(model: Path, uri: str, k: int) -> Path:
    """The file a buffer ``uri`` names, refused unless it lies inside the model's folder."""
    parts = urllib.parse.urlsplit(uri)
    rel = PurePosixPath(urllib.parse.unquote(parts.path))
    if parts.scheme or parts.netloc:
        why = "is a URL, not a file name"
    elif rel.is_absolute():
        why = "is an absolute path"
    elif ".." in rel.parts:
        why = "leads out of the model's folder"
    elif not rel.parts:
        why = "is empty"
    else:
        target = model.parent / rel
        if target.resolve().is_relative_to(model.parent.resolve()):
            return target
        why = "is a link that leads outside the model's folder"
    raise MeshReadError(f"buffer {k} uri {_shown(uri)} {why}: undulate reads buffers only "
                        f"beside the model, inside its folder; copy the buffer beside "
                        f"{model.name} and name it by its file name, or {_FIX}")


def _buffers(model: Path, tree: dict, binary: bytes | None) -> tuple[list[bytes], dict]:
    """Every buffer's bytes, and the mapping ``uri -> bytes`` trimesh's resolver serves."""
    found, served = [], {}
    for k, b in enumerate(_list(tree, "buffers")):
        declared = b.get("byteLength") if isinstance(b, dict) else None
        if not _count(declared):
            raise MeshReadError(f"buffer {k} has no byteLength; {_FIX}")
        uri = b.get("uri")
        if uri is None:
            if binary is None or k != 0:
                raise MeshReadError(f"buffer {k} has no uri and no binary chunk holds it; "
                                    f"{_FIX}")
            blob, name = binary, "the binary chunk"
        elif not isinstance(uri, str):
            raise MeshReadError(f"buffer {k} uri is {type(uri).__name__}, not text; {_FIX}")
        elif uri.lower().startswith("data:"):
            blob, name = data_uri_bytes(uri), "its data: URI"
            served[uri] = blob
        else:
            path = _beside(model, uri, k)
            try:
                blob = read_input_bytes(path, what="mesh", error=MeshReadError,
                                        hint=f"put the buffer file beside {model.name}")
            except MeshReadError as exc:
                raise MeshReadError(f"buffer {k}: {exc}") from None
            served[uri], name = blob, str(path)
        if len(blob) < declared:
            raise MeshReadError(f"buffer {k} ({name}) has {len(blob):,} bytes but states "
                                f"byteLength {declared:,}; the buffer is truncated or not "
                                f"this model's: {_FIX}")
        found.append(blob)
    return found, served


def _list(tree: dict, key: str) -> list:
    value = tree.get(key, [])
    if not isinstance(value, list):
        raise MeshReadError(f"'{key}' is not a list; {_FIX}")
    return value


def _count(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value >= 0


def _check_layout(tree: dict, buffers: list[bytes], budget: int) -> list[int]:
    """Every view inside its buffer, every accessor inside its view; the accessors' counts."""
    views = [v if isinstance(v, dict) else {} for v in _list(tree, "bufferViews")]
    for k, v in enumerate(views):
        b, offset, length = v.get("buffer"), v.get("byteOffset", 0), v.get("byteLength")
        if not (_count(b) and b < len(buffers) and _count(offset) and _count(length)):
            raise MeshReadError(f"bufferView {k} does not name a buffer, an offset and a "
                                f"byteLength; {_FIX}")
        if offset + length > len(buffers[b]):
            raise MeshReadError(f"bufferView {k} reaches byte {offset + length:,} of buffer "
                                f"{b}, which has {len(buffers[b]):,}; the file is truncated "
                                f"or damaged: {_FIX}")
    counts = []
    for k, a in enumerate(_list(tree, "accessors")):
        if not isinstance(a, dict):
            raise MeshReadError(f"accessor {k} is not an object; {_FIX}")
        count, size = a.get("count"), _COMPONENT_BYTES.get(a.get("componentType"))
        comps = _COMPONENTS.get(a.get("type"))
        if not _count(count) or size is None or comps is None:
            raise MeshReadError(f"accessor {k} has no valid count, componentType and type; "
                                f"{_FIX}")
        row = size * comps
        if "bufferView" not in a:
            if count * row > budget:
                raise MeshReadError(
                    f"accessor {k} declares {count:,} values without a buffer: {count * row:,}"
                    f" bytes of zeros, more than the {budget:,} bytes of the file and its "
                    f"buffers; the file is damaged: {_FIX}")
        else:
            j = a["bufferView"]
            if not (_count(j) and j < len(views)):
                raise MeshReadError(f"accessor {k} names bufferView {j!r}, which does not "
                                    f"exist; {_FIX}")
            start, stride = a.get("byteOffset", 0), views[j].get("byteStride") or row
            if not (_count(start) and _count(stride)):
                raise MeshReadError(f"accessor {k} has an invalid byteOffset or byteStride; "
                                    f"{_FIX}")
            need = start + ((count - 1) * stride + row if count else 0)
            if need > views[j]["byteLength"]:
                raise MeshReadError(
                    f"accessor {k} declares {count:,} values, {need:,} bytes, but its "
                    f"bufferView {j} has {views[j]['byteLength']:,}; the file is damaged: "
                    f"{_FIX}")
        counts.append(count)
    return counts


def _mesh_triangles(tree: dict, counts: list[int]) -> list[int]:
    """Triangles each mesh draws: its primitives' index (or vertex) counts by mode."""
    out = []
    for m in _list(tree, "meshes"):
        total = 0
        for prim in (m.get("primitives", []) if isinstance(m, dict) else []):
            if not isinstance(prim, dict):
                continue
            j = prim.get("indices", (prim.get("attributes") or {}).get("POSITION"))
            n = counts[j] if _count(j) and j < len(counts) else 0
            mode = prim.get("mode", 4)
            total += n // 3 if mode == 4 else max(n - 2, 0) if mode in (5, 6) else 0
        out.append(total)
    return out


def _scene_triangles(tree: dict, per_mesh: list[int]) -> int:
    """Triangles the scenes draw, every instance counted; refuses a node that is its own child.

    Each node's total (its mesh plus its children's totals) is computed once, children
    first, so a tree that shares nodes is counted without walking every path.
    """
    nodes = _list(tree, "nodes")
    total: dict[int, int] = {}
    state: dict[int, int] = {}  # 1 on the current path, 2 done

    def children(k: int) -> list[int]:
        node = nodes[k] if isinstance(nodes[k], dict) else {}
        kids = node.get("children", [])
        return [c for c in kids if _count(c) and c < len(nodes)] if isinstance(kids, list) \
            else []

    def own(k: int) -> int:
        node = nodes[k] if isinstance(nodes[k], dict) else {}
        m = node.get("mesh")
        return per_mesh[m] if _count(m) and m < len(per_mesh) else 0

    roots = [r for s in _list(tree, "scenes") if isinstance(s, dict)
             for r in s.get("nodes", []) if _count(r) and r < len(nodes)]
    if not roots:
        roots = list(range(len(nodes)))
    for root in roots:
        stack = [(root, False)]
        while stack:
            k, after = stack.pop()
            if after:
                total[k] = min(own(k) + sum(total[c] for c in children(k)), MAX_TRIANGLES + 1)
                state[k] = 2
                continue
            if state.get(k) == 2:
                continue
            if state.get(k) == 1:
                raise MeshReadError(f"node {k} is its own ancestor (the node tree has a "
                                    f"cycle); {_FIX}")
            state[k] = 1
            stack.append((k, True))
            stack.extend((c, False) for c in children(k) if state.get(c) != 2)
    return min(sum(total[r] for r in set(roots)), MAX_TRIANGLES + 1)


def checked_gltf(model: Path, data: bytes, *, binary_format: bool) -> dict:
    """Check a glTF or GLB and read its buffers (module notes); trimesh's resolver mapping.

    Parameters
    ----------
    model : Path
        The file (buffers are looked for beside it).
    data : bytes
        Its content.
    binary_format : bool
        True for a GLB.

    Returns
    -------
    dict of str to bytes
        Each buffer ``uri`` the file names, with its checked bytes.

    Raises
    ------
    MeshReadError
        A rule of the module notes broken (the message names the buffer, view, accessor
        or node and the fix; the caller puts the file's name in front).
    """
    tree, binary = glb_chunks(data) if binary_format else (_json_tree(data), None)
    buffers, served = _buffers(model, tree, binary)
    counts = _check_layout(tree, buffers, len(data) + sum(len(b) for b in buffers))
    drawn = _scene_triangles(tree, _mesh_triangles(tree, counts))
    if drawn > MAX_TRIANGLES:
        raise MeshReadError(f"the scene draws more than {MAX_TRIANGLES:,} triangles (instances "
                            "counted), more than a body may have; export the body alone")
    return served
