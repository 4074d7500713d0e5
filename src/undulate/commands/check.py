"""``undulate check MESH``: integrity report of any surface mesh (METHODS §1, §7).

The report says whether a mesh can be used as it is: size (and, for STL, how
much deduplication shrank the triangle soup), topology (closed, manifold,
oriented, components, genus), measures (volume, area, bounding box; in metres with
``--unit``, otherwise in the file's "model units"), the axes found from the shape
(:func:`undulate.body.orientation.guess_orientation`), the defects of the one verdict
(:mod:`undulate.mesh.repair.verdict`, the same list and words ``prepare`` and ``run`` use,
each with the fix that removes it), then ``CFD-clean: yes`` or ``CFD-clean: no``.
When a defect's fix is ``undulate prepare``, its repairs are tried on the surface (nothing
written) and ``prepare:`` says whether they leave it clean, or which defects they leave
(those lines then say that ``prepare`` does not fix them), and whether the orientation
needs ``--axial``/``--dorsal`` for ``prepare`` to go on.
``--preview OUT.png`` draws the mesh from the side and from above in the frame found
(or given, or recorded by ``prepare``), saying in red when the guess is uncertain.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path
from undulate.body.frame import BodyFrame, parse_unit
from undulate.body.orientation import (
    TILT_BOUND,
    candidates,
    guess_orientation,
)
from undulate.body.orientation_frame import frame_rotation, tilt_angle
from undulate.body.prepared import read_record, record_path, recorded_frame
from undulate.errors import ConfigError, MeshDefectError, OutputError
from undulate.inputs import check_output_file
from undulate.mesh.io.read import load_mesh
from undulate.mesh.io.stl import deduplicate, read_stl, write_stl
from undulate.mesh.measures import area, volume
from undulate.mesh.repair.prepare import prepare
from undulate.mesh.repair.repair import repair_surface
from undulate.mesh.repair.verdict import (
    PREPARE,
    count_self_intersections,
    degenerate_faces,
    surface_defects,
)
from undulate.mesh.topology import face_components, half_edge_counts
from undulate.outputs.figures.preview import plot_preview
from undulate.signals import exit_at_once, hold_sigterm
from undulate.vocabulary import DEFAULT_AXES, INPUT_AXES, SHAPE_KINDS


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``undulate check`` to ``parser``."""
    parser.add_argument(
        "mesh", type=Path,
        help="mesh file (.stl, .obj, .ply, .off, .gltf, .glb, .vtp, .vtu or .vtk)",
    )
    parser.add_argument(
        "--unit", default=None,
        help="length unit of the file: m, cm, mm or metres per unit (default: none, the "
        "measures are given in the file's model units)",
    )
    parser.add_argument(
        "--body", choices=SHAPE_KINDS, default="fish",
        help="fish, cetacean or human: the rules of the orientation found from the shape "
        "(default fish; a fish with horizontal flukes is found a cetacean)",
    )
    parser.add_argument(
        "--repair", action="store_true",
        help="remove duplicate faces and make the winding consistent and outward, then report",
    )
    parser.add_argument(
        "--out", type=Path, default=None,
        help="write the (repaired) mesh to this binary STL file; never the input",
    )
    parser.add_argument(
        "--preview", type=Path, default=None,
        help="draw the mesh from the side and from above in the body frame found from its "
        "shape (or given by --axial/--dorsal, or recorded by prepare) to this PNG file",
    )
    parser.add_argument("--axial", default=None,
                        help="input axis from head to tail for --preview, e.g. -z")
    parser.add_argument("--dorsal", default=None,
                        help="input axis from belly to back for --preview, e.g. +y")


def _unit(text) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return parse_unit(str(text), where="--unit")
    return parse_unit(value, where="--unit")


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def report_lines(
    V: np.ndarray, F: np.ndarray, *, scale: float | None = None, body: str = "fish",
    found: dict | None = None,
) -> tuple[list[str], bool]:
    """Integrity report of ``(V, F)`` as text lines, and whether the mesh is CFD-clean.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices, in file units.
    F : ndarray of int, shape (m, 3)
        Faces.
    scale : float, optional
        Metres per file unit; without it the measures are in the file's model units.
    body : {"fish", "cetacean", "human"}
        Rule for back versus belly of the orientation line.
    found : dict, optional
        Receives the orientation found from the shape under ``"guess"`` (None when it
        could not be found), for the preview.

    Returns
    -------
    lines : list of str
        The report, without the verdict line.
    clean : bool
        True when the one verdict (:func:`undulate.mesh.repair.verdict.surface_defects`)
        finds no defect (METHODS §1).
    """
    lines = []
    n_used = len(np.unique(F))
    lines.append(f"vertices: {len(V)} ({len(V) - n_used} unreferenced), faces: {len(F)}")
    finite = bool(np.isfinite(V).all())
    lines.append(f"non-finite vertices: {int((~np.isfinite(V).all(axis=1)).sum())}")
    edges, uses, same = half_edge_counts(F)
    n_open, n_nm, n_same = int((uses == 1).sum()), int((uses > 2).sum()), int((same > 0).sum())
    closed, manifold, consistent = n_open == 0, n_nm == 0, n_same == 0
    lines.append(f"edges: {len(edges)}")
    lines.append(f"closed: {_yes(closed)} ({n_open} boundary edges)")
    lines.append(f"manifold: {_yes(manifold)} ({n_nm} edges shared by more than two faces)")
    lines.append(
        f"consistently oriented: {_yes(consistent)} ({n_same} edges traversed twice the same way)"
    )
    n_comp, _ = face_components(F)
    lines.append(f"components: {n_comp}")
    chi = n_used - len(edges) + len(F)
    if closed and manifold and consistent:
        genus = n_comp - chi / 2
        lines.append(f"Euler characteristic: {chi}, genus: {genus:g}")
    else:
        lines.append(f"Euler characteristic: {chi} (no genus: not a closed oriented surface)")
    known = None
    if finite:
        s = 1.0 if scale is None else scale
        unit = "m" if scale is not None else "model units"
        Vm = V * s
        sq, cube = ("m^2", "m^3") if scale is not None else ("(model units)^2",
                                                             "(model units)^3")
        lines.append(f"area: {area(Vm, F):.6g} {sq}")
        if closed and manifold and consistent:
            vol = volume(Vm, F)
            litres = f" ({vol * 1e3:.6g} L)" if scale is not None else ""
            lines.append(
                f"volume: {vol:.6g} {cube}{litres}, "
                f"orientation: {'outward' if vol > 0 else 'inward'}"
            )
        else:
            lines.append("volume: undefined (the surface is not closed and consistently oriented)")
        lo, hi = Vm[np.unique(F)].min(axis=0), Vm[np.unique(F)].max(axis=0)
        fmt = ", ".join
        lines.append(
            f"bounding box: min ({fmt(f'{x:.6g}' for x in lo)}) max ({fmt(f'{x:.6g}' for x in hi)})"
            f" size ({fmt(f'{x:.6g}' for x in hi - lo)}) {unit}"
        )
        n_deg = int(degenerate_faces(V, F).sum())
        lines.append(f"degenerate faces: {n_deg}")
        known = count_self_intersections(V, F)
        n_all, n_adj = known
        extra = f" (+{n_adj} between faces sharing a vertex)" if n_adj else ""
        lines.append(f"self-intersections: {n_all - n_adj} face pairs{extra}")
        try:
            g = guess_orientation(V, F, kind=body)
        except ValueError:
            g = None
        if found is not None:
            found["guess"] = g
        if g is not None:
            level = "every decision decided" if g.confident else "not all decided"
            shape = "cetacean: horizontal flukes" if g.cetacean else body
            lines.append(f"orientation ({shape}, from the shape): axial = {g.axial!r}, dorsal = "
                         f"{g.dorsal!r} ({level}; {g.axial_off:.1f}° and {g.dorsal_off:.1f}° "
                         "off the input axes)")
            lines.extend(f"  {v}: {r}" for v, r in zip(g.verdicts(), g.reasons, strict=True))
            for axis in INPUT_AXES:
                if g.undecided(axis):
                    lines.append(f"  {axis} undecided: a run refuses it; give mesh.{axis} (or "
                                 f"--{axis} to prepare), one of "
                                 + ", ".join(candidates(g, axis)))
            if max(g.axial_off, g.dorsal_off) > TILT_BOUND and not g.bent:
                lines.append(f"  tilted {tilt_angle(g):.1f}° off the input axes (more than "
                             f"{TILT_BOUND:g}°): a run refuses it; undulate prepare rotates it "
                             "onto its axes")
    defects = surface_defects(V, F, intersections=finite, known_intersections=known)
    for d in defects:
        lines.append(f"defect: {d.sentence()}")
    return lines, not defects


def run(args: argparse.Namespace, *, stream=None) -> int:
    """Print the integrity report of ``args.mesh``; return 0 if it is CFD-clean.

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_args`.
    stream : file-like, optional
        Where to print (default standard output).

    Returns
    -------
    int
        0 for a CFD-clean mesh, otherwise :attr:`MeshDefectError.exit_code`.

    Raises
    ------
    MeshReadError
        When the file cannot be read (the command line prints it and exits with its code).
    ConfigError
        For a bad ``--unit``.
    OutputError
        When ``--out`` names the input or cannot be written.
    """
    with exit_at_once():  # nothing to unwind until the one file is written (held)
        return _run(args, sys.stdout if stream is None else stream)


def _run(args: argparse.Namespace, out) -> int:
    path = Path(args.mesh)
    unit = getattr(args, "unit", None)
    scale = None if unit is None else _unit(unit)
    target = getattr(args, "out", None)
    if target is not None and target.suffix.lower() != ".stl":
        raise OutputError(f"{target}: --out writes binary STL; give a file name ending in .stl")
    preview = getattr(args, "preview", None)
    if preview is not None:  # refused before the mesh is read, as every output
        preview = check_output_file(preview, suffix=".png", option="--preview",
                                    inputs=[path, target])
        if (getattr(args, "axial", None) is None) != (getattr(args, "dorsal", None) is None):
            raise ConfigError("--axial and --dorsal: give both or neither (then both are found "
                              "from the shape)")
    if path.suffix.lower() == ".stl":
        stl = read_stl(path)
        V, F = deduplicate(stl.triangles)
    else:
        stl = None
        V, F = load_mesh(path)
    print(f"mesh: {path}", file=out)
    if stl is not None:
        kind = "binary" if stl.binary else "ASCII"
        print(
            f"format: {kind} STL, {stl.n_triangles} triangles, {len(V)} unique vertices "
            f"(dedup factor 3m/n = {3 * stl.n_triangles / len(V):.2f})",
            file=out,
        )
    else:
        print(f"format: {path.suffix[1:].upper()}, vertices merged by position", file=out)
    if scale is None:
        print("unit: model units (no --unit given; lengths as in the file)", file=out)
    else:
        print(f"unit: {scale:g} m per file unit", file=out)
    if getattr(args, "repair", False):
        V, F, notes = repair_surface(V, F)
        for note in notes or ["nothing to repair"]:
            print(f"repair: {note}", file=out)
    found: dict = {}
    lines, clean = report_lines(V, F, scale=scale, body=getattr(args, "body", "fish"),
                                found=found)
    if any(PREPARE in line for line in lines if line.startswith("defect:")):
        lines = prepare_verdict(V, F, lines, found.get("guess"), path)
    for line in lines:
        print(line, file=out)
    print(f"CFD-clean: {_yes(clean)}", file=out)
    if preview is not None:
        with hold_sigterm():
            _preview(V, F, path, preview, args, scale, found.get("guess"))
        print(f"preview: {preview}", file=out)
    if target is not None:
        with hold_sigterm():  # a SIGTERM waits for the file to be complete
            write_stl(target, V, F, protect=[path])
        print(f"written: {target}", file=out)
    return 0 if clean else MeshDefectError.exit_code


def prepare_verdict(V, F, lines: list, guess, path: Path) -> list:
    """The report with ``prepare:`` lines: what its repairs leave, tried on ``V``, ``F``.

    When the repairs leave defects, the defect lines whose fix was ``undulate prepare``
    say it does not fix them (the defects it leaves, and a way that works: a modelling
    tool).  When the orientation would be refused, the axes to give are named.
    """
    try:
        result = prepare(V, F)
        left = [d.text for d in result.defects]
        verdict = (f"prepare: its repairs leave {'; '.join(left)}; repair the mesh in a "
                   "modelling tool (undulate prepare would refuse it)")
    except MeshDefectError as exc:  # the refusal names its own fix
        left = [str(exc).removeprefix("mesh: ")]
        verdict = f"prepare: refuses it: {left[0]}"
    out = list(lines)
    if left:
        out = [line.replace(f"fix: {PREPARE}", f"not fixed by {PREPARE} (see prepare: below)")
               if line.startswith("defect:") else line for line in out]
        out.append(verdict)
    else:
        done = [s.summary for s in result.steps if s.changed]
        out.append(f"prepare: its repairs leave the surface CFD-clean ({'; '.join(done)}); "
                   f"undulate prepare {path} --out FIXED.stl")
    if guess is not None:
        missing = [axis for axis in INPUT_AXES if guess.undecided(axis)]
        if missing:
            out.append("prepare: the shape does not decide " + " and ".join(missing)
                       + "; give " + ", ".join(f"--{a} (one of {', '.join(candidates(guess, a))})"
                                              for a in missing))
    return out


def _preview(V, F, path: Path, picture: Path, args, scale, guess) -> None:
    """Draw ``--preview``: the mesh in the frame given, recorded or found, saying how sure."""
    notes: list = []
    record = read_record(path, notes)
    unsure = [n for n in notes if n.startswith("warning")]
    if getattr(args, "axial", None) is not None:
        axial, dorsal, how = args.axial, args.dorsal, "given"
    elif record is not None:
        axial, dorsal, _ = recorded_frame(record, where=path)
        how = f"recorded by prepare in {record_path(path).name}"
    elif guess is not None:
        axial, dorsal, how = guess.axial, guess.dorsal, "found from the shape"
        if not guess.confident:
            unsure.append(f"LOW confidence: {guess.summary()}")
            unsure.extend(f"  {r}" for r in guess.reasons[:4])
    else:
        axial, dorsal = DEFAULT_AXES["axial"], DEFAULT_AXES["dorsal"]
        how = "the file's own axes (no orientation found)"
        unsure.append("the orientation could not be found from the shape: the file's axes "
                      "are drawn; give --axial and --dorsal")
    frame = BodyFrame.from_axes(axial, dorsal, unit=1.0 if scale is None else scale)
    if how == "found from the shape" and max(guess.axial_off, guess.dorsal_off) > TILT_BOUND \
            and not guess.bent:  # drawn turned onto its own axes, as prepare would write it
        frame = dataclasses.replace(frame, R=frame_rotation(guess))
        how += f", rotated {tilt_angle(guess):.1f}° onto its own axes as prepare would"
    metres = scale is not None or (record is not None and record.metres)
    with atomic_path(picture) as tmp:
        plot_preview(frame.to_body(V), F, tmp, name=path.name,
                     unit="m" if metres else "model units",
                     notes=[f"axial {axial!r} -> x, dorsal {dorsal!r} -> z ({how})"],
                     unsure=unsure)
