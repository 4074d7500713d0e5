"""``undulate landmarks MESH --out L.json``: every landmark of a streamline body, found.

The mesh is read and checked like a run's (closed, one piece), mapped into the body
frame by ``--unit``, ``--axial`` and ``--dorsal``, its pose checked
(:mod:`undulate.body.pose_check`) and its landmarks found from the geometry
(:mod:`undulate.body.landmarks_auto`).  The JSON is written in the mesh's own
coordinates, the format ``[body] landmarks`` reads; ``--plot`` draws them on front and
side views of the body in the same coordinates (the file's axes and unit), so that a
point read off the figure is the number to write in the JSON.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path, atomic_write_bytes
from undulate.body.frame import BodyFrame, parse_axis, parse_unit
from undulate.body.landmarks_auto import find_landmarks, landmarks_table
from undulate.body.pose_check import check_pose
from undulate.errors import ConfigError
from undulate.inputs import check_output_file
from undulate.mesh.repair.load import load_body_mesh
from undulate.outputs.figures.landmarks import plot_landmarks, unit_label


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``undulate landmarks`` to ``parser``."""
    parser.add_argument("mesh", type=Path, help="mesh of a body in streamline (.stl, .obj, .ply)")
    parser.add_argument("--unit", default="m",
                        help="length unit of the file: m, cm, mm or metres per unit (default m)")
    parser.add_argument("--axial", default="-z",
                        help="input axis from the fingertips to the toes (default -z)")
    parser.add_argument("--dorsal", default="+y",
                        help="input axis from the belly to the back (default +y)")
    parser.add_argument("--out", type=Path, required=True,
                        help="landmarks JSON to write (never the mesh itself)")
    parser.add_argument("--plot", type=Path, default=None,
                        help="also draw the landmarks on front and side views (PNG)")
    parser.add_argument("--repair", action="store_true",
                        help="fix duplicate faces and the winding of the mesh first")


def _unit(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return str(text)


def _frame(args) -> BodyFrame:
    """The body frame of ``--axial``, ``--dorsal`` and ``--unit``, refused naming the option."""
    parse_unit(_unit(args.unit), where="--unit")
    ex = parse_axis(args.axial, where="--axial")
    ez = parse_axis(args.dorsal, where="--dorsal")
    if abs(ex @ ez) > 0:
        raise ConfigError(f"--axial {args.axial} and --dorsal {args.dorsal} are the same axis; "
                          "give two different input axes")
    return BodyFrame.from_axes(args.axial, args.dorsal, unit=_unit(args.unit))


def auto_landmarks(V_in: np.ndarray, F: np.ndarray, frame: BodyFrame, *, where: str
                   ) -> tuple[dict, dict]:
    """Pose check and landmarks of a mesh given in its own coordinates.

    Parameters
    ----------
    V_in : ndarray, shape (n, 3)
        Vertices in the file's coordinates.
    F : ndarray of int, shape (m, 3)
        Faces.
    frame : BodyFrame
        Map into the body frame (its origin does not matter).
    where : str
        Name of the mesh for messages.

    Returns
    -------
    points : dict of str to ndarray
        Landmarks in the file's coordinates.
    body : dict of str to ndarray
        The same in the body frame of ``frame`` (metres).
    """
    V = frame.to_body(V_in)
    check_pose(V, F, where=where)
    lm = find_landmarks(V, F, where=where)
    points = {k: frame.to_input(np.atleast_2d(v)).reshape(np.shape(v)) for k, v in lm.items()}
    return points, lm


def run(args: argparse.Namespace, *, stream=None) -> int:
    """Find the landmarks of ``args.mesh`` and write ``args.out`` (and ``args.plot``).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_args`.
    stream : file-like, optional
        Where to print the landmarks (default standard output).

    Returns
    -------
    int
        0.

    Raises
    ------
    MeshReadError, MeshDefectError
        The mesh cannot be read or is not one closed surface.
    LandmarkError
        The body is not in the streamline pose, or its parts are not found.
    OutputError
        ``--out`` or ``--plot`` is not a ``.json`` / ``.png`` name, is a symbolic link or a
        folder, would overwrite the mesh, or cannot be written.
    """
    out = sys.stdout if stream is None else stream
    mesh = Path(args.mesh)
    check_output_file(args.out, suffix=".json", option="--out", inputs=[mesh])
    if args.plot is not None:
        check_output_file(args.plot, suffix=".png", option="--plot", inputs=[mesh])
    frame = _frame(args)
    V_in, F = load_body_mesh(mesh, repair=args.repair, intersections=False)
    points, lm = auto_landmarks(np.asarray(V_in, float), np.asarray(F, np.int64), frame,
                                where=str(mesh))
    rel = os.path.relpath(mesh.resolve(), args.out.resolve().parent)
    table = landmarks_table(points, mesh=Path(rel).as_posix(), unit=_unit(args.unit),
                            axial=args.axial, dorsal=args.dorsal)
    atomic_write_bytes(args.out, (json.dumps(table, indent=1) + "\n").encode())
    if args.plot is not None:
        with atomic_path(args.plot) as tmp:
            plot_landmarks(frame.to_body(V_in), F, lm, tmp, title=f"{mesh.name}: landmarks",
                           frame=frame, unit=unit_label(args.unit))
    for name, p in points.items():
        print(f"{name:11s} {np.round(p, 5).tolist()}", file=out)
    print(f"wrote {args.out}" + (f" and {args.plot}" if args.plot else ""), file=out)
    return 0
