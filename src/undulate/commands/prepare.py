"""``undulate prepare MESH --out FIXED.stl``: a mesh as found made into one clean body.

Reads any format :func:`undulate.mesh.io.read.load_mesh` reads, reports the defects found
(the one verdict of :mod:`undulate.mesh.repair.verdict`), runs the steps of
:func:`undulate.mesh.repair.prepare.prepare` saying what each changed, puts the body into the
body frame (``x`` head → tail, ``z`` back; the configuration's default axes, so the
written file needs no ``axial``/``dorsal``) in metres when ``--unit`` is given, and
writes a binary STL only when the result is CFD-clean -- checked again on the file as
written (float32 coordinates).  Otherwise it stops with exit status 4 and the defects
it could not fix.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

from undulate.body.frame import BodyFrame, parse_unit
from undulate.body.orientation import (
    TILT_BOUND,
    axes_from_shape,
    check_orientation,
    frame_rotation,
    guess_orientation,
    tilt_angle,
)
from undulate.body.straighten import straighten_mesh
from undulate.errors import MeshDefectError, OutputError
from undulate.limits import MAX_PREPARE_FACES, check_count
from undulate.mesh.io.read import load_mesh
from undulate.mesh.io.stl import deduplicate, read_stl, write_stl
from undulate.mesh.repair.prepare import Step, prepare
from undulate.mesh.repair.verdict import surface_defects
from undulate.signals import exit_at_once, hold_sigterm
from undulate.vocabulary import BEND_PLANES, BODY_KINDS, INPUT_AXES, PREPARE_KEEP

#: The straightening of a bent body: ``(V, F, *, bend) -> (V, F, report)`` in the body frame.
STRAIGHTEN = straighten_mesh
#: How to install MeshLab's ``pymeshlab``, which ``--faces`` resamples through (about 280 MB,
#: so an extra of undulate: ``prepare``, installed only from a checkout).
MESHLAB_HINT = "pip install pymeshlab (or, in a checkout of undulate, pip install '.[prepare]')"


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``undulate prepare`` to ``parser``."""
    parser.add_argument("mesh", type=Path,
                        help="mesh file (.stl, .obj, .ply, .off, .gltf, .glb, .vtp, .vtu, .vtk)")
    parser.add_argument("--out", type=Path, required=True,
                        help="the prepared surface, a binary STL file (never the input)")
    parser.add_argument("--faces", type=int, default=None,
                        help="resample to about N triangles (decimate or refine; "
                        f"4 to {MAX_PREPARE_FACES:,})")
    parser.add_argument("--keep", choices=PREPARE_KEEP, default="body",
                        help="body: keep the component of largest volume (default); "
                        "all: refuse a mesh of several components")
    parser.add_argument("--unit", default=None,
                        help="length unit of the file: m, cm, mm or metres per unit; the "
                        "output is written in metres (default: model units, unchanged)")
    parser.add_argument("--axial", default=None,
                        help="input axis from head to tail, e.g. -z (default: from the shape)")
    parser.add_argument("--dorsal", default=None,
                        help="input axis from belly to back, e.g. +y (default: from the shape)")
    parser.add_argument("--body", choices=BODY_KINDS, default="fish",
                        help="fish or human: the rule that tells back from belly (default fish)")
    parser.add_argument("--straighten", action="store_true",
                        help="unbend a body modelled bent (mid-stroke) into a straight one of "
                        "the same length (in the --bend plane)")
    parser.add_argument("--bend", choices=BEND_PLANES, default="lateral",
                        help="plane in which the body is bent, for --straighten (default "
                        "lateral: sideways, like a fish; dorsoventral for a whale)")


def have_meshlab() -> bool:
    """Whether MeshLab's ``pymeshlab`` can be imported."""
    try:
        import pymeshlab  # noqa: F401
    except ImportError:
        return False
    return True


def require_meshlab() -> None:
    """Refuse ``--faces`` before any work when ``pymeshlab`` cannot be imported.

    Raises
    ------
    MeshDefectError
        Naming the missing package and :data:`MESHLAB_HINT` (the status resampling
        itself would end with).
    """
    if not have_meshlab():
        raise MeshDefectError("--faces resamples through MeshLab's pymeshlab, which is not "
                              f"installed; {MESHLAB_HINT}, or leave out --faces")


def _unit(text) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return parse_unit(str(text), where="--unit")
    return parse_unit(value, where="--unit")


def _give(axis: str, found: tuple[str, ...]) -> str:
    """How ``prepare`` is told an axis the shape does not decide."""
    return (f"give --{axis} " + " or ".join(found) + " (with the other axis: --axial and "
            "--dorsal go together)")


def _read(path: Path) -> tuple[np.ndarray, np.ndarray, str]:
    if path.suffix.lower() == ".stl":
        stl = read_stl(path)
        V, F = deduplicate(stl.triangles)
        return V, F, f"{'binary' if stl.binary else 'ASCII'} STL"
    V, F = load_mesh(path)
    return V, F, path.suffix[1:].upper()


def run(args: argparse.Namespace, *, stream=None) -> int:
    """Prepare ``args.mesh`` and write ``args.out``; return 0 when it is CFD-clean.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_args`.
    stream : file-like, optional
        Where to print the report (default standard output).

    Returns
    -------
    int
        0 when the written surface is CFD-clean.

    Raises
    ------
    MeshReadError
        The file cannot be read.
    MeshDefectError
        A defect could not be fixed (nothing is written).
    ConfigError
        Bad ``--unit``, ``--axial`` or ``--dorsal``.
    OutputError
        ``--out`` is not an ``.stl`` file, names the input, or cannot be written.
    """
    with exit_at_once():  # nothing to unwind until the one file is written (held)
        return _run(args, sys.stdout if stream is None else stream)


def _run(args: argparse.Namespace, out) -> int:
    t0 = time.perf_counter()
    path, target = Path(args.mesh), Path(args.out)
    if target.suffix.lower() != ".stl":
        raise OutputError(f"{target}: prepare writes binary STL; give a file name ending in .stl")
    if (args.axial is None) != (args.dorsal is None):
        raise MeshDefectError("give both --axial and --dorsal, or neither (then both are "
                              "found from the shape)")
    if args.faces is not None:  # a closed surface needs 4; the memory bounds the rest
        check_count(args.faces, key="--faces", lo=4, hi=MAX_PREPARE_FACES, error=MeshDefectError)
        require_meshlab()  # an optional dependency: missing, refused before any work
    scale = 1.0 if args.unit is None else _unit(args.unit)
    V, F, kind = _read(path)
    print(f"mesh: {path} ({kind}, {len(F)} triangles, {len(V)} vertices after merging equal "
          "positions)", file=out)
    found = surface_defects(V, F)
    for d in found:
        print(f"found: {d.text}", file=out)
    if not found:
        print("found: no defects (CFD-clean as read)", file=out)
    chosen = {}

    def to_body_frame(V, F):
        steps = []
        if args.axial is None:
            g = guess_orientation(V, F, kind=args.body)
            pick = axes_from_shape(g, dict.fromkeys(INPUT_AXES), source=path, give=_give)
            axial, dorsal = pick[INPUT_AXES[0]], pick[INPUT_AXES[1]]
            steps.append(Step("orientation", False,
                              f"found from the shape: axial = {axial!r}, dorsal = {dorsal!r} "
                              "(every decision decided; give --axial and --dorsal to "
                              "override)", g.reasons))
            frame = BodyFrame.from_axes(axial, dorsal, unit=scale)
            tilt = tilt_angle(g)
            if max(g.axial_off, g.dorsal_off) > TILT_BOUND and not g.bent:
                frame = dataclasses.replace(frame, R=frame_rotation(g))
        else:
            axial, dorsal = args.axial, args.dorsal
            warnings = check_orientation(V, F, axial, dorsal, kind=args.body)
            steps.append(Step("orientation", False,
                              f"given: axial = {axial!r}, dorsal = {dorsal!r}",
                              tuple(f"warning: {w}" for w in warnings)))
            frame = BodyFrame.from_axes(axial, dorsal, unit=scale)
            tilt = 0.0
        chosen.update(axial=axial, dorsal=dorsal)
        if np.array_equal(frame.R, np.eye(3)) and scale == 1.0:
            steps.append(Step("body frame", False, "already x head -> tail, z back"))
        else:
            V = frame.to_body(V)
            turned = (f"rotated {tilt:.1f}° beyond the input axes onto the body's own "
                      f"(input {axial} -> x, {dorsal} -> z within {tilt:.1f}°)"
                      if not np.array_equal(np.abs(frame.R), np.abs(frame.R).round()) else
                      f"input {axial} -> x (head to tail), {dorsal} -> z (back)")
            steps.append(Step("body frame", True, turned
                              + (f", scaled by {scale:g} m per unit" if scale != 1.0 else "")))
        if args.straighten:
            V, F, report = STRAIGHTEN(V, F, bend=getattr(args, "bend", "lateral"))
            steps.append(Step("straighten", True, report.summary, tuple(report.details)))
        return V, F, steps

    result = prepare(V, F, faces=args.faces, keep=args.keep, transform=to_body_frame)
    for step in result.steps:
        for line in step.lines():
            print(line, file=out)
    if result.defects:
        raise MeshDefectError(
            f"{path}: prepare could not fix everything; nothing written: "
            + "; ".join(d.text for d in result.defects)
            + "; repair the rest in a modelling tool"
        )
    with hold_sigterm():  # a SIGTERM waits for the file to be complete
        written = write_stl(target, result.V, result.F, protect=[path])
    Vw, Fw = deduplicate(read_stl(written).triangles)
    left = surface_defects(Vw, Fw)
    L = float(np.ptp(result.V[:, 0]))
    units = "m" if args.unit is not None else "model units (give --unit for metres)"
    vol = ("" if result.volume_in is None else
           f"volume {100 * (result.volume_out * (1 / scale) ** 3 / result.volume_in - 1):+.4f} %, ")
    print(f"changes: {vol}Hausdorff distance of the repairs {result.hausdorff / result.length:.2e}"
          " of the length", file=out)
    print(f"body length: {L:.6g} {units} (x extent of the written surface)", file=out)
    print(f"written: {target} ({len(Fw)} triangles) in the body frame: use it with mesh.axial "
          "= '+x', mesh.dorsal = '+z'" + (", mesh.unit = 'm'" if args.unit is not None else ""),
          file=out)
    if left:
        raise MeshDefectError(
            f"{target}: written, but rounding to the float32 coordinates of STL made it "
            "unclean: " + "; ".join(d.text for d in left) + "; prepare it again from the "
            "original with a different --faces"
        )
    print(f"CFD-clean: yes ({time.perf_counter() - t0:.1f} s)", file=out)
    return 0
