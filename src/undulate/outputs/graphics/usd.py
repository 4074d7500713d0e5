"""One animated USD crate file (``.usdc``) of a cycle, through Pixar's ``usd-core`` (``pxr``).

The stage holds one ``UsdGeom.Mesh`` ``/<name>/surface`` under an ``Xform``
``/<name>``:

- ``faceVertexCounts`` (all 3) and ``faceVertexIndices``, ``subdivisionScheme =
  none`` (the triangles are the surface; USD's default would subdivide them),
  ``orientation = rightHanded`` (outward counter-clockwise faces);
- ``points`` as float32 in the output coordinates (the STL frames' units, axes
  and origin, so that sample ``k`` equals the STL frame's float32 values exactly),
  with the prone surface as the default value and frame ``k`` as the time sample
  at time code ``k``;
- ``velocities`` at the same time codes, in stage units per second
  (``U / metersPerUnit`` for ``U`` in m/s, output axes): USD defines velocities
  per second of stage time, and the stage's ``timeCodesPerSecond`` is the frame
  rate ``K f_Hz``, so one time code is one frame and ``P(τ + δ) ≈ P(τ) + U δ``
  with ``δ = Δcode / timeCodesPerSecond`` seconds, which is what motion blur uses;
- ``extent`` per time sample; ``primvars:part`` (int, vertex interpolation), the
  body-part label, with the names in ``primvars:partNames`` (string[], constant);
- stage metadata: ``metersPerUnit`` (the output unit), ``upAxis`` (``Z`` or
  ``Y``), ``timeCodesPerSecond = framesPerSecond = K f_Hz``, ``startTimeCode = 0``,
  ``endTimeCode = K − 1``.  The cycle is periodic: frame K is frame 0, so a player
  looping over the codes ``0 … K−1`` plays the cycle without a repeated frame.

When the output's up direction is neither ``+Z`` nor ``+Y`` the ``Xform`` carries
the quarter or half turn that puts it on ``+Z`` (``upAxis`` only takes ``Y`` or
``Z``); the points stay as written.

``pxr`` is imported when a file is written, so that undulate runs without it.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path
from undulate.errors import OutputError
from undulate.outputs.graphics.gltf import check_mesh, check_parts, check_vertices

__all__ = ["USD_HINT", "axis_rotation", "have_usd", "require_usd", "write_usd"]

#: How to install ``usd-core``: ``undulate`` itself is not on the package index, so its
#: ``graphics`` extra installs only from a checkout.
USD_HINT = "pip install usd-core (or, in a checkout of undulate, pip install '.[graphics]')"


def have_usd() -> bool:
    """Whether Pixar's ``usd-core`` (module ``pxr``) can be imported."""
    try:
        import pxr.Usd  # noqa: F401
    except ImportError:
        return False
    return True


def require_usd() -> None:
    """Refuse ``--formats usd`` before any work when ``usd-core`` cannot be imported.

    Raises
    ------
    OutputError
        Naming the missing package and :data:`USD_HINT`.
    """
    if not have_usd():
        raise OutputError("--formats usd writes cycle.usdc through Pixar's usd-core, which "
                          f"is not installed; {USD_HINT}, or leave usd out of --formats")


def axis_rotation(up, to: int) -> np.ndarray:
    """The rotation that turns a signed coordinate axis onto the coordinate axis ``+e_to``.

    Parameters
    ----------
    up : array_like, shape (3,)
        A signed unit coordinate axis, such as ``(0, 0, 1)``.
    to : {0, 1, 2}
        Index of the target axis.

    Returns
    -------
    ndarray, shape (3, 3)
        Proper rotation with entries 0 and ±1 and ``R @ up = e_to``: the identity,
        the quarter turn about ``up × e_to``, or, when ``up = −e_to``, the half turn
        about the next axis ``e_{to+1}``.

    Raises
    ------
    OutputError
        If ``up`` is not a signed unit coordinate axis.
    """
    u = np.asarray(up, dtype=float).reshape(-1)
    if u.shape != (3,) or np.count_nonzero(u) != 1 or abs(np.abs(u).sum() - 1.0) > 0:
        raise OutputError(f"up = {np.asarray(up).tolist()}: give a signed unit coordinate axis "
                          "such as (0, 0, 1)")
    e = np.zeros(3)
    e[to] = 1.0
    if u @ e == 1:
        return np.eye(3)
    if u @ e == -1:
        R = -np.eye(3)
        R[(to + 1) % 3, (to + 1) % 3] = 1.0
        return R
    a = np.cross(u, e)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + K + K @ K  # Rodrigues' formula for a quarter turn


def write_usd(
    path: str | os.PathLike[str],
    V0: np.ndarray,
    F: np.ndarray,
    frames: Iterable[np.ndarray],
    *,
    frame_rate: float,
    count: int,
    velocities: Iterable[np.ndarray] | None = None,
    parts: np.ndarray | None = None,
    part_names: Sequence[str] | None = None,
    unit: float = 1.0,
    up=(0.0, 0.0, 1.0),
    name: str = "body",
    protect: Sequence[str | os.PathLike[str]] = (),
) -> Path:
    """Write a cycle of frames as one USD crate file with time-sampled points and velocities.

    Parameters
    ----------
    path : str or os.PathLike
        Output file, ending in ``.usdc`` or ``.usd`` (written in the crate format
        either way); its folder must exist.  Written under a temporary name and
        renamed (:mod:`undulate.atomic`).
    V0 : ndarray, shape (n, 3)
        Prone vertices in the output coordinates (the default value of ``points``).
    F : ndarray of int, shape (m, 3)
        Triangles, outward, indices into ``V0``.
    frames : iterable of ndarray, shape (n, 3)
        The frames' vertices, same numbering, consumed once; frame ``k`` is the
        sample at time code ``k``.
    frame_rate : float
        Frames per second ``K f_Hz`` (> 0): the stage's ``timeCodesPerSecond``.
    count : int
        Number of frames K that ``frames`` yields (``endTimeCode = K − 1``).
    velocities : iterable of ndarray, shape (n, 3), optional
        Velocity of each frame in m/s in the output axes; stored divided by
        ``unit`` (stage units per second, module notes).
    parts : ndarray of int, shape (n,), optional
        Body-part label per vertex; default all 0.
    part_names : sequence of str, optional
        Name of each label; default ``("body",)``.
    unit : float
        Metres per output unit (``metersPerUnit``).
    up : array_like, shape (3,)
        Up direction of the output coordinates, a signed coordinate axis.
    name : str
        Name of the root ``Xform`` (a valid USD identifier is made of it).
    protect : sequence of path-like
        Files that must not be overwritten (the run's inputs).

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OutputError
        If ``pxr`` is missing, on a shape or count mismatch, bad options, a
        protected or badly named ``path``, or a failed write.
    MeshDefectError
        If a vertex or velocity is not finite.
    """
    try:
        from pxr import Usd, UsdGeom
    except ImportError as exc:
        raise OutputError(f"writing .usdc needs Pixar's usd-core: {USD_HINT}") from exc
    target = Path(path)
    _check_options(target, protect, count, frame_rate, unit)
    V0, F = check_mesh(V0, F)
    names, labels = check_parts(parts, part_names, len(V0))
    u = np.asarray(up, dtype=float).reshape(-1)
    stage_up = 1 if u.shape == (3,) and u[1] == 1 else 2
    R = axis_rotation(up, stage_up)

    stage = Usd.Stage.CreateInMemory()
    root_name = _set_up_stage(stage, stage_up, R, frame_rate=frame_rate, count=count,
                              unit=unit, name=name)
    mesh = UsdGeom.Mesh.Define(stage, f"/{root_name}/surface")
    points, extent = _define_surface(mesh, V0, F, labels, names)
    vel_attr = mesh.CreateVelocitiesAttr() if velocities is not None else None
    _time_samples(target, points, extent, vel_attr, iter(frames),
                  None if velocities is None else iter(velocities), n=len(V0), count=count,
                  unit=unit)
    _export_crate(stage, target)
    return target


def _check_options(target: Path, protect, count, frame_rate, unit) -> None:
    """Refuse a name that is no crate, an output that is an input, and bad numbers."""
    if target.suffix not in (".usdc", ".usd"):
        raise OutputError(f"{target}: a USD crate file must end in .usdc or .usd")
    for p in protect:
        if target.exists() and Path(p).exists() and os.path.samefile(target, p):
            raise OutputError(f"{target} is an input of this run; choose another output path")
    if isinstance(count, bool) or not isinstance(count, int) or count < 1:
        raise OutputError(f"count = {count!r}: give the number of frames, a positive integer")
    for what, v in (("frame_rate", frame_rate), ("unit", unit)):
        if isinstance(v, bool) or not isinstance(v, int | float) or not (np.isfinite(v) and v > 0):
            raise OutputError(f"{what} = {v!r}: give a positive number")


def _set_up_stage(stage, stage_up: int, R: np.ndarray, *, frame_rate: float, count: int,
                  unit: float, name: str) -> str:
    """The stage's up axis, unit and time codes, and its root prim; return the root's name."""
    from pxr import Gf, Tf, UsdGeom

    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.y if stage_up == 1 else UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, float(unit))
    stage.SetTimeCodesPerSecond(float(frame_rate))
    stage.SetFramesPerSecond(float(frame_rate))
    stage.SetStartTimeCode(0.0)
    stage.SetEndTimeCode(float(count - 1))
    root_name = Tf.MakeValidIdentifier(name or "body")
    root = UsdGeom.Xform.Define(stage, f"/{root_name}")
    stage.SetDefaultPrim(root.GetPrim())
    if not np.array_equal(R, np.eye(3)):
        M = np.eye(4)
        M[:3, :3] = R.T  # USD applies row vectors: p' = p M
        root.AddTransformOp().Set(Gf.Matrix4d(*M.ravel().tolist()))
    return root_name


def _define_surface(mesh, V0: np.ndarray, F: np.ndarray, labels: np.ndarray,
                    names: tuple[str, ...]):
    """The mesh's topology, prone points and extent, and its part primvars.

    Returns the points and extent attributes, which the frames sample in time.
    """
    from pxr import Sdf, UsdGeom, Vt

    mesh.CreateFaceVertexCountsAttr(Vt.IntArray.FromNumpy(np.full(len(F), 3, np.int32)))
    mesh.CreateFaceVertexIndicesAttr(Vt.IntArray.FromNumpy(F.astype(np.int32).ravel()))
    mesh.CreateSubdivisionSchemeAttr(UsdGeom.Tokens.none)
    mesh.CreateOrientationAttr(UsdGeom.Tokens.rightHanded)
    mesh.CreateDoubleSidedAttr(False)
    points = mesh.CreatePointsAttr()
    extent = mesh.CreateExtentAttr()
    base32 = V0.astype(np.float32)
    points.Set(Vt.Vec3fArray.FromNumpy(base32))
    extent.Set(Vt.Vec3fArray.FromNumpy(np.stack([base32.min(0), base32.max(0)])))
    pv = UsdGeom.PrimvarsAPI(mesh)
    pv.CreatePrimvar("part", Sdf.ValueTypeNames.IntArray, UsdGeom.Tokens.vertex).Set(
        Vt.IntArray.FromNumpy(labels.astype(np.int32)))
    pv.CreatePrimvar("partNames", Sdf.ValueTypeNames.StringArray, UsdGeom.Tokens.constant).Set(
        Vt.StringArray(list(names)))
    return points, extent


def _time_samples(target: Path, points, extent, vel_attr, frame_iter, velocity_iter, *,
                  n: int, count: int, unit: float) -> None:
    """Points and extent at time code ``k`` for frame ``k``; velocities in units per second."""
    from pxr import Usd, Vt

    for k in range(count):
        try:
            Vk = next(frame_iter)
        except StopIteration:
            raise OutputError(f"{target}: count = {count} but only {k} frames") from None
        V32 = check_vertices(Vk, n, f"frame {k}").astype(np.float32)
        code = Usd.TimeCode(float(k))
        points.Set(Vt.Vec3fArray.FromNumpy(V32), code)
        extent.Set(Vt.Vec3fArray.FromNumpy(np.stack([V32.min(0), V32.max(0)])), code)
        if velocity_iter is not None:
            try:
                Uk = next(velocity_iter)
            except StopIteration:
                raise OutputError(f"{target}: {count} frames but only {k} velocity "
                                  "arrays") from None
            Uk = check_vertices(Uk, n, f"velocity of frame {k}") / unit
            vel_attr.Set(Vt.Vec3fArray.FromNumpy(Uk.astype(np.float32)), code)
    if next(frame_iter, None) is not None:
        raise OutputError(f"{target}: more frames than count = {count}")


def _export_crate(stage, target: Path) -> None:
    """Write the stage's root layer to ``target`` atomically as a crate file."""
    # Sdf picks the file format by the name's extension, so the layer is exported to
    # a ".usdc" sibling of the atomic temporary file and moved onto it.
    with atomic_path(target) as tmp:
        crate = tmp.with_name(tmp.name + ".usdc")
        try:
            ok = stage.GetRootLayer().Export(str(crate), args={"format": "usdc"})
            if not ok or not crate.is_file():
                raise OutputError(f"{target}: USD could not write the layer")
            os.replace(crate, tmp)
        finally:
            with contextlib.suppress(FileNotFoundError):
                crate.unlink()
