"""An animated glTF 2.0 binary (``.glb``) of a cycle: the prone mesh, one morph target per frame.

The file is written with numpy and :mod:`json` only.  Its layout (glTF 2.0,
Khronos, 2021):

- one mesh with one triangle primitive whose base ``POSITION`` is the prone
  surface ``P0`` and whose morph target ``k`` holds ``P_k − P0`` (and the change
  of the vertex normal, ``NORMAL``), so that with weight 1 on target ``k`` and 0
  elsewhere a consumer shows frame ``k``;
- one animation of the node's ``weights``: key ``k`` at ``τ_k`` (the frame's time
  in seconds) is the unit vector ``e_k``, and one more key at the period ``T``
  repeats ``e_0``, so that the last interval ``[τ_{K−1}, T]`` blends frame
  ``K−1`` into frame 0 (``LINEAR``) or holds frame ``K−1`` (``STEP``) and a
  player looping over ``[0, T]`` closes the cycle;
- the body-part label of each vertex as the application-specific attribute
  ``_PART`` (FLOAT scalar: integer values, the names in ``mesh.extras.partNames``),
  and optionally the velocity as ``_VELOCITY`` (zero in the base, ``U_k`` in
  target ``k``, m/s in the mesh's axes);
- the mesh is stored in the output coordinates and units of the STL frames; a
  parent node's ``matrix`` scales it to metres and turns the body's up axis onto
  glTF's ``+Y`` (glTF's units are metres and its up axis is ``+Y``); it is left out
  when it is the identity (metres, ``+Y`` up), as glTF asks.

Exactness.  The STL frames store ``fl32(P_k)``.  A consumer evaluates
``base + 1·target`` in float32: vertex shaders add float32 attributes, and
Blender's glTF importer (4.5) turns each target into an absolute shape key by a
float32 numpy sum ``target + base``.  So each target component ``d`` is chosen
among float32 values with ``fl32(b + d) = fl32(P_k)`` where one exists
(:func:`exact_offsets`).  None exists when every ``b + d`` near the frame value
``f`` falls between two float32 values and rounds away from ``f``: the lowest
set bit of ``b`` is half the spacing of ``f`` (every sum is a tie and rounds to
the even neighbour),
or ``|f| ≪ |b|`` (a vertex crossing a coordinate plane, where the sums are
multiples of a coarser spacing than ``f``'s).  Then the nearest reachable value
is taken, within one float32 spacing of ``max(|b|, |f|)``.  :func:`write_glb`
returns how many components are inexact and the largest error; on a 2,000-face
trout it is about 5 % of the components, by at most 7.5e-9 m.

A target whose displacement is zero on many vertices is stored as a *sparse*
accessor (the indices of the vertices that move and their values) when that is
smaller than the dense array; both encodings are exact, and consumers read both.
"""

from __future__ import annotations

import json
import os
import shutil
import struct
import tempfile
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from undulate import __version__
from undulate.atomic import atomic_path
from undulate.errors import MeshDefectError, OutputError
from undulate.outputs.graphics import gltf_nb

__all__ = ["GlbReport", "INTERPOLATIONS", "check_mesh", "check_parts", "check_vertices",
           "exact_offsets", "up_rotation", "vertex_normals", "write_glb"]

#: Interpolations of the weights animation: ``LINEAR`` blends neighbouring frames,
#: ``STEP`` holds each frame until the next key.
INTERPOLATIONS = ("LINEAR", "STEP")

_GLB_MAGIC = 0x46546C67  # "glTF"
_JSON_CHUNK = 0x4E4F534A  # "JSON"
_BIN_CHUNK = 0x004E4942  # "BIN\0"
_FLOAT = 5126
_UNSIGNED_SHORT = 5123
_UNSIGNED_INT = 5125
_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963
_TRIANGLES = 4


@dataclass(frozen=True)
class GlbReport:
    """What :func:`write_glb` wrote.

    Attributes
    ----------
    path : Path
        The ``.glb`` file.
    bytes : int
        Its size.
    frames : int
        Number of morph targets K.
    sparse_targets : int
        Targets (positions, normals and velocities counted separately) stored as
        sparse accessors.
    inexact : int
        Position components of all frames for which no float32 offset makes
        ``fl32(base + offset)`` equal the frame's float32 value.
    max_error : float
        Largest ``|fl32(base + offset) − fl32(P_k)|`` over all components, in
        output units (0 when ``inexact`` is 0).
    """

    path: Path
    bytes: int
    frames: int
    sparse_targets: int
    inexact: int
    max_error: float


def up_rotation(up) -> np.ndarray:
    """The rotation that turns a signed coordinate axis of the output onto glTF's ``+Y``.

    Parameters
    ----------
    up : array_like, shape (3,)
        The output coordinates' up direction: a signed unit coordinate axis, such
        as ``(0, 0, 1)`` (the input axis that became the body's dorsal ``+z``).

    Returns
    -------
    ndarray, shape (3, 3)
        Proper rotation ``R`` (entries 0 and ±1, ``det R = 1``) with ``R @ up = (0, 1, 0)``.
        It is the quarter turn about the axis ``up × y`` (the half turn about ``x``
        when ``up = −y``, the identity when ``up = +y``), so that for ``up = +z``
        it maps ``(x, y, z) → (x, z, −y)`` and Blender's glTF import, which maps
        ``(x, y, z) → (x, −z, y)``, gives the output coordinates back.

    Raises
    ------
    OutputError
        If ``up`` is not a signed unit coordinate axis.
    """
    u = np.asarray(up, dtype=float).reshape(-1)
    if u.shape != (3,) or np.count_nonzero(u) != 1 or abs(np.abs(u).sum() - 1.0) > 0:
        raise OutputError(f"up = {np.asarray(up).tolist()}: give a signed unit coordinate axis "
                          "such as (0, 0, 1)")
    y = np.array([0.0, 1.0, 0.0])
    if u @ y == 1:
        return np.eye(3)
    if u @ y == -1:
        return np.diag([1.0, -1.0, -1.0])
    a = np.cross(u, y)  # unit, since u ⟂ y
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + K + K @ K  # Rodrigues' formula for a quarter turn


def vertex_normals(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Unit vertex normals: the area-weighted mean of the normals of the faces at each vertex.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (any length unit).
    F : ndarray of int, shape (m, 3)
        Triangles, outward.

    Returns
    -------
    ndarray of float64, shape (n, 3)
        ``Σ_f (e1 × e2)_f`` over the faces at the vertex, normalised; a vertex with
        a zero sum (in no face, or on degenerate faces only) gets ``(0, 0, 1)``.
    """
    V = np.asarray(V, dtype=np.float64)
    c = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    idx = F.ravel()
    N = np.empty((len(V), 3))
    for j in range(3):
        N[:, j] = np.bincount(idx, weights=np.repeat(c[:, j], 3), minlength=len(V))
    norm = np.linalg.norm(N, axis=1)
    ok = norm > 0
    N[ok] /= norm[ok, None]
    N[~ok] = (0.0, 0.0, 1.0)
    return N


def exact_offsets(base32: np.ndarray, frame32: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Float32 offsets ``d`` with ``fl32(base32 + d) = frame32`` wherever such a ``d`` exists.

    Parameters
    ----------
    base32, frame32 : ndarray of float32, same shape
        The base value and the wanted value (any unit).

    Returns
    -------
    d : ndarray of float32
        The offsets.
    error : ndarray of float32
        ``fl32(base32 + d) − frame32`` (0 where exact).

    Notes
    -----
    Start from ``d = fl32(frame − base)`` (the difference taken in float64) and move
    each ``d`` that misses by single float32 steps towards the target.  The sum
    ``fl32(b + d)`` is non-decreasing in ``d``, so a few steps either hit the
    target or pass it; a component whose target lies strictly between two
    reachable sums (only when ``|frame| ≪ |base|``) keeps the nearer of the two.
    """
    b = np.asarray(base32, dtype=np.float32)
    f = np.asarray(frame32, dtype=np.float32)
    d = (f.astype(np.float64) - b.astype(np.float64)).astype(np.float32)
    miss = (b + d) != f
    if not miss.any():
        return d, np.zeros_like(d)
    idx = np.flatnonzero(miss.ravel())
    bb, ff, dd = b.ravel()[idx], f.ravel()[idx], d.ravel()[idx]
    best = dd.copy()
    best_err = np.abs((bb + dd).astype(np.float64) - ff)
    for direction in (np.float32(np.inf), np.float32(-np.inf)):
        step = dd.copy()
        for _ in range(8):
            step = np.nextafter(step, direction)
            err = np.abs((bb + step).astype(np.float64) - ff)
            better = err < best_err
            best[better] = step[better]
            best_err[better] = err[better]
    d = d.copy()
    d.ravel()[idx] = best
    return d, (b + d) - f


class _Bin:
    """The BIN chunk, spooled to disk beyond 64 MB, with its buffer views."""

    def __init__(self, folder: Path):
        self.file = tempfile.SpooledTemporaryFile(max_size=64 << 20, dir=folder)
        self.length = 0
        self.views: list[dict] = []

    def add(self, data: np.ndarray, *, target: int | None = None) -> int:
        """Append ``data`` (4-byte aligned) as a new buffer view; return its index."""
        raw = np.ascontiguousarray(data).tobytes()
        view = {"buffer": 0, "byteOffset": self.length, "byteLength": len(raw)}
        if target is not None:
            view["target"] = target
        self.file.write(raw)
        pad = -len(raw) % 4
        self.file.write(b"\0" * pad)
        self.length += len(raw) + pad
        self.views.append(view)
        return len(self.views) - 1


def _vec3_accessor(bin_: _Bin, values32: np.ndarray, *, sparse_ok: bool,
                   with_bounds: bool) -> tuple[dict, bool]:
    """Accessor of float32 (n, 3) values, dense or sparse (zero rows left out), the smaller."""
    n = len(values32)
    acc: dict = {"componentType": _FLOAT, "count": n, "type": "VEC3"}
    if with_bounds:
        acc["min"] = [float(v) for v in values32.min(axis=0)]
        acc["max"] = [float(v) for v in values32.max(axis=0)]
    moved = np.flatnonzero(np.any(values32 != 0, axis=1))
    index_type, index_dtype = ((_UNSIGNED_SHORT, "<u2") if n <= 0xFFFF
                               else (_UNSIGNED_INT, "<u4"))
    sparse_bytes = len(moved) * (np.dtype(index_dtype).itemsize + 12)
    if sparse_ok and sparse_bytes < 12 * n:
        if len(moved):
            acc["sparse"] = {
                "count": int(len(moved)),
                "indices": {"bufferView": bin_.add(moved.astype(index_dtype)),
                            "componentType": index_type},
                "values": {"bufferView": bin_.add(values32[moved].astype("<f4"))},
            }
        return acc, True
    acc["bufferView"] = bin_.add(values32.astype("<f4"), target=_ARRAY_BUFFER)
    return acc, False


def check_vertices(V, n: int | None, what: str) -> np.ndarray:
    """``V`` as a finite float64 (n, 3) array, or an error naming ``what`` and the defect."""
    V = np.asarray(V)
    if V.ndim != 2 or V.shape[1] != 3 or (n is not None and V.shape[0] != n):
        want = "(n, 3)" if n is None else f"({n}, 3)"
        raise OutputError(f"{what} must be a {want} array, got shape {V.shape}")
    V = V.astype(np.float64, copy=False)
    if not np.all(np.isfinite(V)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(V), axis=1))[0])
        raise MeshDefectError(f"{what}: vertex {bad} is not finite ({V[bad].tolist()}); "
                              "fix the motion")
    return V


def _check_times(times, period) -> tuple[np.ndarray, float | None]:
    t = np.asarray(times, dtype=np.float64).reshape(-1)
    if t.size == 0 or not np.all(np.isfinite(t)) or t[0] < 0 or np.any(np.diff(t) <= 0):
        raise OutputError(f"frame times {t.tolist()[:5]}...: give K ≥ 1 finite, non-negative, "
                          "strictly increasing times in seconds")
    if period is None:
        if t.size == 1:
            return t, None
        period = t[-1] + (t[-1] - t[0]) / (t.size - 1)
    period = float(period)
    if not (np.isfinite(period) and period > t[-1] and np.float32(period) > np.float32(t[-1])):
        raise OutputError(f"period = {period!r} s must come after the last frame time "
                          f"{t[-1]!r} s")
    return t, period


def write_glb(
    path: str | os.PathLike[str],
    V0: np.ndarray,
    F: np.ndarray,
    frames: Iterable[np.ndarray],
    times: Sequence[float],
    *,
    period: float | None = None,
    parts: np.ndarray | None = None,
    part_names: Sequence[str] | None = None,
    velocities: Iterable[np.ndarray] | None = None,
    unit: float = 1.0,
    up=(0.0, 0.0, 1.0),
    interpolation: str = "LINEAR",
    normals: bool = True,
    sparse: bool = True,
    name: str = "body",
    protect: Sequence[str | os.PathLike[str]] = (),
) -> GlbReport:
    """Write a cycle of frames as one animated glTF 2.0 binary file (morph targets).

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.glb`` file; its folder must exist.  Written to a temporary name
        and renamed (:mod:`undulate.atomic`).
    V0 : ndarray, shape (n, 3)
        Prone vertices in the output coordinates (the STL frames' units, axes and
        origin): the base positions.
    F : ndarray of int, shape (m, 3)
        Triangles, outward, indices into ``V0``.
    frames : iterable of ndarray, shape (n, 3)
        The K frames' vertices, same numbering as ``V0``; consumed once, one at a time.
    times : sequence of float, length K
        Frame times in seconds, strictly increasing (``τ_k = k / (K f_Hz)``).
    period : float, optional
        Cycle period in seconds (``1 / f_Hz``), the time of the closing key that
        repeats frame 0; default: one more frame spacing after the last frame
        (none for K = 1, whose animation has the one key).
    parts : ndarray of int, shape (n,), optional
        Body-part label per vertex (written as ``_PART``); default all 0.
    part_names : sequence of str, optional
        Name of each label (``mesh.extras.partNames``); default ``("body",)``.
    velocities : iterable of ndarray, shape (n, 3), optional
        Velocity of each frame (m/s, output axes), written as ``_VELOCITY``.
    unit : float
        Metres per output unit (the parent node's scale).
    up : array_like, shape (3,)
        Up direction of the output coordinates, a signed coordinate axis
        (:func:`up_rotation`).
    interpolation : {"LINEAR", "STEP"}
        Interpolation of the weights between keys.
    normals : bool
        Write vertex normals (base and per target).
    sparse : bool
        Allow sparse target accessors where they are smaller.
    name : str
        Name of the mesh and its node.
    protect : sequence of path-like
        Files that must not be overwritten (the run's inputs).

    Returns
    -------
    GlbReport
        The file, its size, and the float32 exactness check (module notes).

    Raises
    ------
    OutputError
        On a shape or count mismatch, bad times or options, ``path`` naming a
        protected file, or a failed write.
    MeshDefectError
        If a vertex or velocity is not finite.
    """
    target = Path(path)
    _check_options(target, protect, interpolation, unit)
    R = up_rotation(up)
    V0, F = check_mesh(V0, F)
    n = len(V0)
    t, T = _check_times(times, period)
    K = t.size
    names, labels = check_parts(parts, part_names, n)

    bin_ = _Bin(target.parent)
    try:
        base32 = V0.astype(np.float32)
        accessors = [_index_accessor(bin_, F, n)]
        attributes, N0 = _base_attributes(bin_, accessors, base32, F, labels, normals=normals,
                                          velocities=velocities is not None)
        velocity_iter = None if velocities is None else iter(velocities)
        targets, sparse_count, inexact, max_error = _morph_targets(
            bin_, accessors, target, base32, F, N0, iter(frames), velocity_iter, K,
            normals=normals, sparse=sparse)
        t_in, w_out = _weights_animation(bin_, accessors, t, T)
        doc = _document(name, K, names, attributes, targets, t_in, w_out, accessors, bin_,
                        interpolation=interpolation, matrix=_root_matrix(unit, R))
        total = _write_chunks(target, doc, bin_)
    finally:
        bin_.file.close()
    return GlbReport(path=target, bytes=total, frames=K, sparse_targets=sparse_count,
                     inexact=inexact, max_error=max_error)


def _check_options(target: Path, protect, interpolation: str, unit) -> None:
    """Refuse an output that is an input, an unknown interpolation or a bad unit."""
    for p in protect:
        if target.exists() and Path(p).exists() and os.path.samefile(target, p):
            raise OutputError(f"{target} is an input of this run; choose another output path")
    if interpolation not in INTERPOLATIONS:
        raise OutputError(f"interpolation = {interpolation!r}: choose one of {INTERPOLATIONS}")
    if not (isinstance(unit, int | float) and not isinstance(unit, bool)
            and np.isfinite(unit) and unit > 0):
        raise OutputError(f"unit = {unit!r}: give the metres per output unit, a positive number")


def check_mesh(V0, F) -> tuple[np.ndarray, np.ndarray]:
    """The prone vertices (n, 3) float64 and the faces (m, 3), checked against each other.

    Raises
    ------
    OutputError
        Naming a wrong shape or type, or a face index out of range.
    MeshDefectError
        If a vertex is not finite.
    """
    V0 = check_vertices(V0, None, "prone vertices V0")
    n = len(V0)
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[1] != 3 or not np.issubdtype(F.dtype, np.integer) or len(F) == 0:
        raise OutputError(f"faces F must be a non-empty integer (m, 3) array, got "
                          f"{F.dtype} {F.shape}")
    if F.min() < 0 or F.max() >= n:
        raise OutputError(f"faces F index vertices {F.min()}..{F.max()} but V0 has {n}")
    return V0, F


def check_parts(parts, part_names, n: int) -> tuple[tuple[str, ...], np.ndarray]:
    """The part names and the label (n,) of each vertex, every label named.

    Raises
    ------
    OutputError
        Naming an empty name, a wrong shape or type, or a label without a name.
    """
    names = tuple(part_names) if part_names is not None else ("body",)
    if not names or not all(isinstance(s, str) and s for s in names):
        raise OutputError(f"part_names = {names!r}: give one non-empty name per label")
    labels = np.zeros(n, np.int64) if parts is None else np.asarray(parts)
    if labels.shape != (n,) or not np.issubdtype(labels.dtype, np.integer):
        raise OutputError(f"parts must be an integer ({n},) array, got {labels.dtype} "
                          f"{labels.shape}")
    if labels.min() < 0 or labels.max() >= len(names):
        raise OutputError(f"part labels {labels.min()}..{labels.max()} have no name in "
                          f"part_names {names!r}")
    return names, labels


def _append(accessors: list[dict], acc: dict) -> int:
    """Append an accessor; return its index."""
    accessors.append(acc)
    return len(accessors) - 1


def _index_accessor(bin_: _Bin, F: np.ndarray, n: int) -> dict:
    """Accessor 0: the triangle indices, 16-bit when the vertices allow it."""
    idx_dtype, idx_type = (("<u2", _UNSIGNED_SHORT) if n <= 0xFFFF else ("<u4", _UNSIGNED_INT))
    return {"bufferView": bin_.add(F.astype(idx_dtype).ravel(), target=_ELEMENT_ARRAY_BUFFER),
            "componentType": idx_type, "count": int(F.size), "type": "SCALAR"}


def _base_attributes(bin_: _Bin, accessors: list[dict], base32: np.ndarray, F: np.ndarray,
                     labels: np.ndarray, *, normals: bool,
                     velocities: bool) -> tuple[dict, np.ndarray | None]:
    """The base mesh's attributes (positions, normals, part, zero velocity) and its normals."""
    n = len(base32)
    N0 = None
    base_pos, _ = _vec3_accessor(bin_, base32, sparse_ok=False, with_bounds=True)
    attributes = {"POSITION": _append(accessors, base_pos)}
    if normals:
        N0 = gltf_nb.vertex_normals(base32, F).astype(np.float32)
        acc, _ = _vec3_accessor(bin_, N0, sparse_ok=False, with_bounds=False)
        attributes["NORMAL"] = _append(accessors, acc)
    attributes["_PART"] = _append(accessors, {
        "bufferView": bin_.add(labels.astype("<f4"), target=_ARRAY_BUFFER),
        "componentType": _FLOAT, "count": n, "type": "SCALAR"})
    if velocities:
        attributes["_VELOCITY"] = _append(accessors, {"componentType": _FLOAT, "count": n,
                                                      "type": "VEC3"})  # zeros: no buffer view
    return attributes, N0


def _morph_targets(bin_: _Bin, accessors: list[dict], target: Path, base32: np.ndarray,
                   F: np.ndarray, N0: np.ndarray | None, frame_iter, velocity_iter, K: int, *,
                   normals: bool, sparse: bool) -> tuple[list[dict], int, int, float]:
    """One morph target per frame: the targets, sparse accessors, inexact values, worst error."""
    n = len(base32)
    targets: list[dict] = []
    sparse_count = inexact = 0
    max_error = 0.0
    for k in range(K):
        try:
            Vk = next(frame_iter)
        except StopIteration:
            raise OutputError(f"{target}: {K} frame times but only {k} frames") from None
        Vk = check_vertices(Vk, n, f"frame {k}")
        d, err = exact_offsets(base32, Vk.astype(np.float32))
        bad = err != 0
        inexact += int(np.count_nonzero(bad))
        if bad.any():
            max_error = max(max_error, float(np.abs(err).max()))
        acc, was_sparse = _vec3_accessor(bin_, d, sparse_ok=sparse, with_bounds=True)
        sparse_count += was_sparse
        tgt = {"POSITION": _append(accessors, acc)}
        if normals:
            dN = gltf_nb.vertex_normals(base32 + d, F).astype(np.float32) - N0
            acc, was_sparse = _vec3_accessor(bin_, dN, sparse_ok=sparse, with_bounds=False)
            sparse_count += was_sparse
            tgt["NORMAL"] = _append(accessors, acc)
        if velocity_iter is not None:
            try:
                Uk = next(velocity_iter)
            except StopIteration:
                raise OutputError(f"{target}: {K} frames but only {k} velocity "
                                  "arrays") from None
            Uk = check_vertices(Uk, n, f"velocity of frame {k}").astype(np.float32)
            acc, was_sparse = _vec3_accessor(bin_, Uk, sparse_ok=sparse, with_bounds=False)
            sparse_count += was_sparse
            tgt["_VELOCITY"] = _append(accessors, acc)
        targets.append(tgt)
    if next(frame_iter, None) is not None:
        raise OutputError(f"{target}: more frames than the {K} frame times")
    return targets, sparse_count, inexact, max_error


def _weights_animation(bin_: _Bin, accessors: list[dict], t: np.ndarray,
                       T: float | None) -> tuple[int, int]:
    """The key times and the weights of the animation: key k is e_k, the closing key e_0."""
    K = t.size
    key_times = t if T is None else np.append(t, T)
    W = np.zeros((key_times.size, K), np.float32)
    W[np.arange(K), np.arange(K)] = 1.0
    if T is not None:
        W[K, 0] = 1.0
    key_times32 = key_times.astype(np.float32)
    t_in = _append(accessors, {"bufferView": bin_.add(key_times32.astype("<f4")),
                               "componentType": _FLOAT, "count": int(key_times.size),
                               "type": "SCALAR", "min": [float(key_times32[0])],
                               "max": [float(key_times32[-1])]})
    w_out = _append(accessors, {"bufferView": bin_.add(W.astype("<f4").ravel()),
                                "componentType": _FLOAT, "count": int(W.size),
                                "type": "SCALAR"})
    return t_in, w_out


def _root_matrix(unit: float, R: np.ndarray) -> np.ndarray:
    """The root node's 4x4 matrix: output units to metres, the up axis onto glTF's +Y."""
    M = np.eye(4)
    M[:3, :3] = unit * R
    return M


def _document(name: str, K: int, names: tuple[str, ...], attributes: dict, targets: list[dict],
              t_in: int, w_out: int, accessors: list[dict], bin_: _Bin, *,
              interpolation: str, matrix: np.ndarray) -> dict:
    """The JSON chunk: scene, the two nodes, the mesh, its material and the animation."""
    width = max(4, len(str(K - 1)))
    doc = {
        "asset": {"version": "2.0", "generator": f"undulate {__version__}"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"name": f"{name} (metres, +Y up)", "children": [1]},
            {"name": name, "mesh": 0},
        ],
        "meshes": [{
            "name": name,
            "primitives": [{"attributes": attributes, "indices": 0, "mode": _TRIANGLES,
                            "material": 0, "targets": targets}],
            "weights": [0.0] * K,
            "extras": {"targetNames": [f"frame_{k:0{width}d}" for k in range(K)],
                       "partNames": list(names)},
        }],
        "materials": [{"name": "skin", "doubleSided": False,
                       "pbrMetallicRoughness": {"baseColorFactor": [0.62, 0.66, 0.6, 1.0],
                                                "metallicFactor": 0.0,
                                                "roughnessFactor": 0.55}}],
        "animations": [{
            "name": "cycle",
            "samplers": [{"input": t_in, "output": w_out, "interpolation": interpolation}],
            "channels": [{"sampler": 0, "target": {"node": 1, "path": "weights"}}],
        }],
        "accessors": accessors,
        "bufferViews": bin_.views,
        "buffers": [{"byteLength": bin_.length}],
    }
    if not np.array_equal(matrix, np.eye(4)):  # the identity is the default, left out
        doc["nodes"][0]["matrix"] = [float(v) for v in matrix.T.ravel()]
    return doc


def _write_chunks(target: Path, doc: dict, bin_: _Bin) -> int:
    """Write the header, the JSON chunk and the BIN chunk atomically; return the bytes."""
    js = json.dumps(doc, separators=(",", ":"), allow_nan=False).encode("utf-8")
    js += b" " * (-len(js) % 4)
    total = 12 + 8 + len(js) + 8 + bin_.length
    if total >= 1 << 32:
        raise OutputError(f"{target}: {total} bytes exceed the 4 GiB limit of a .glb; "
                          "write fewer frames or a coarser mesh")
    with atomic_path(target) as tmp, open(tmp, "wb") as fh:
        fh.write(struct.pack("<III", _GLB_MAGIC, 2, total))
        fh.write(struct.pack("<II", len(js), _JSON_CHUNK))
        fh.write(js)
        fh.write(struct.pack("<II", bin_.length, _BIN_CHUNK))
        bin_.file.seek(0)
        shutil.copyfileobj(bin_.file, fh, 1 << 20)
    return total
