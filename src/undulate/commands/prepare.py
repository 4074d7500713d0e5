"""``undulate prepare MESH --out FIXED.stl``: a mesh as found made into one clean body.

Reads any format :func:`undulate.mesh.io.read.load_mesh` reads, reports the defects found
(the one verdict of :mod:`undulate.mesh.repair.verdict`), runs the steps of
:func:`undulate.mesh.repair.prepare.prepare` saying what each changed, puts the body into the
body frame (``x`` head → tail, ``z`` back) in metres when ``--unit`` or ``--length``
(the nose-to-tail length) is given, and writes a binary STL only when the result is
CFD-clean -- checked again on the file as written (float32 coordinates).  Otherwise it
stops with exit status 4 and the defects it could not fix.  Beside the STL it writes
its record (:mod:`undulate.body.prepared`: source, unit, frame, length, steps), which a
run on the file reads instead of guessing the orientation again, and a preview picture
(:func:`undulate.outputs.figures.preview.plot_preview`).
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib.util
import math
import sys
import time
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path
from undulate.body.frame import BodyFrame, parse_unit
from undulate.body.orientation import (
    TILT_BOUND,
    axes_from_shape,
    check_orientation,
    guess_orientation,
)
from undulate.body.orientation_frame import frame_rotation, tilt_angle, turn_onto_own
from undulate.body.pose_check import pose_warning
from undulate.body.prepared import (
    UNIT_AGREEMENT,
    PreparedRecord,
    file_sha256,
    is_record,
    read_record,
    record_path,
    record_text,
    recorded_frame,
)
from undulate.body.straighten import ARCH_BOUND, arch, read_skeleton, straighten_mesh
from undulate.errors import ConfigError, MeshDefectError, OutputError
from undulate.inputs import check_output_file
from undulate.limits import MAX_LENGTH, MAX_PREPARE_FACES, check_count, check_number
from undulate.mesh.io.read import load_mesh
from undulate.mesh.io.stl import deduplicate, read_stl, write_stl
from undulate.mesh.repair.prepare import Step, prepare
from undulate.mesh.repair.verdict import surface_defects
from undulate.outputs.figures.preview import is_preview, plot_preview
from undulate.signals import exit_at_once, hold_sigterm
from undulate.vocabulary import (
    BEND_PLANES,
    CETACEAN_SHAPE,
    HUMAN_SHAPE,
    INPUT_AXES,
    PREPARE_KEEP,
    SHAPE_KINDS,
)

#: Volume change (percent, written body against the body as found) beyond which prepare
#: warns, in its output and its record: the repairs (a refill of crossing faces) or the
#: straightening changed the body more than its meshing does (the survey's prepared
#: bodies changed by at most 0.86 %, the resurfaced toy; the straightened dolphin 0.56 %).
VOLUME_TOLERANCE = 1.0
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
    parser.add_argument("--length", type=float, default=None,
                        help="nose-to-tail length of the body in metres: scales it to that "
                        "length and writes it in metres (instead of --unit)")
    parser.add_argument("--axial", default=None,
                        help="input axis from head to tail, e.g. -z (default: from the shape)")
    parser.add_argument("--dorsal", default=None,
                        help="input axis from belly to back, e.g. +y (default: from the shape)")
    parser.add_argument("--body", choices=SHAPE_KINDS, default="fish",
                        help="fish, cetacean or human: the rules that find the orientation "
                        "(default fish; a fish with horizontal flukes is found a cetacean)")
    parser.add_argument("--straighten", action="store_true",
                        help="unbend a body modelled bent (mid-stroke) into a straight one of "
                        "the same length (in the --bend plane)")
    parser.add_argument("--bend", choices=BEND_PLANES, default=None,
                        help="plane in which the body is bent, for its straightening (default "
                        "lateral: sideways, like a fish; dorsoventral for a cetacean)")
    parser.add_argument("--no-straighten", action="store_true",
                        help="keep a body modelled arched as it is (by default one whose "
                        f"backbone departs more than {ARCH_BOUND:g} L from straight is "
                        "straightened)")
    parser.add_argument("--skeleton", type=Path, default=None,
                        help="straighten along this midline (implies --straighten): points "
                        "x y z from nose to tail in the mesh file's coordinates, one per line, "
                        "or a TOML file with skeleton = [[x, y, z], ...] (as body.skeleton)")


def have_meshlab() -> bool:
    """Whether MeshLab's ``pymeshlab`` can be imported, without importing it.

    Importing it loads the TBB library it bundles, older than the one numba's parallel
    kernels accept: numba would then warn on stderr at its first parallel pass.
    """
    try:
        return importlib.util.find_spec("pymeshlab") is not None
    except (ImportError, ValueError):
        return False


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
    _check_outputs(target, inputs=(path, getattr(args, "skeleton", None)))
    if (args.axial is None) != (args.dorsal is None):
        raise MeshDefectError("give both --axial and --dorsal, or neither (then both are "
                              "found from the shape)")
    if args.faces is not None:  # a closed surface needs 4; the memory bounds the rest
        check_count(args.faces, key="--faces", lo=4, hi=MAX_PREPARE_FACES, error=MeshDefectError)
        require_meshlab()  # an optional dependency: missing, refused before any work
    length = getattr(args, "length", None)
    if length is not None:
        length = check_number(length, key="--length", positive=True, hi=MAX_LENGTH)
    scale = 1.0 if args.unit is None else _unit(args.unit)
    skeleton_file = getattr(args, "skeleton", None)
    skeleton = None if skeleton_file is None else read_skeleton(skeleton_file)
    V, F, kind = _read(path)
    print(f"mesh: {path} ({kind}, {len(F)} triangles, {len(V)} vertices after merging equal "
          "positions)", file=out)
    warnings: list = []
    source_record = read_record(path, warnings)
    for line in warnings:
        print(line, file=out)
    found = surface_defects(V, F)
    for d in found:
        print(f"found: {d.text}", file=out)
    if not found:
        print("found: no defects (CFD-clean as read)", file=out)
    chosen: dict = {}
    transform = _body_frame_step(args, scale, length, source_record, chosen,
                                 skeleton=skeleton, skeleton_file=skeleton_file)
    result = prepare(V, F, faces=args.faces, keep=args.keep, transform=transform)
    if result.defects and "arch" in chosen and "straightening" in chosen:
        # straightened without being asked and not clean after: the body as modelled instead
        print("warning: the arched body straightened is not clean ("
              + "; ".join(d.text for d in result.defects) + "); prepared again as modelled "
              "(give its midline with --skeleton FILE to straighten it)", file=out)
        args = argparse.Namespace(**{**vars(args), "no_straighten": True})
        chosen = {}
        transform = _body_frame_step(args, scale, length, source_record, chosen,
                                     skeleton=skeleton, skeleton_file=skeleton_file)
        result = prepare(V, F, faces=args.faces, keep=args.keep, transform=transform)
    for step in result.steps:
        for line in step.lines():
            print(line, file=out)
    if result.defects:
        bent = chosen.get("straightening")
        fix = ("; repair the rest in a modelling tool" if bent is None or bent.clean else
               f"; the straightening made them ({len(bent.folds)} fold place(s), "
               f"{bent.flipped_faces} flipped faces): leave out "
               "--straighten to keep the body as modelled, or give its midline with "
               "--skeleton FILE")
        raise MeshDefectError(
            f"{path}: prepare could not fix everything; nothing written: "
            + "; ".join(d.text for d in result.defects) + fix
        )
    result = _clean_after_rounding(result, args.keep, out, target)
    metres = chosen["metres"]
    L = float(np.ptp(result.V[np.unique(result.F), 0]))
    total = chosen["scale"]
    change = (None if result.volume_in is None else
              100 * (result.volume_out * (1 / total) ** 3 / result.volume_in - 1))
    big = volume_warning(change)
    if big:
        print(big, file=out)
    record = dict(source=str(path), source_sha256=file_sha256(path),
                  unit=chosen["scale"] if metres else None, axial=chosen["axial"],
                  dorsal=chosen["dorsal"], rotation=tuple(map(tuple, chosen["R"].tolist())),
                  frame_from=chosen["from"], confident=chosen["confident"], length=L,
                  metres=metres, length_from=chosen["length_from"], body=chosen["shape"],
                  steps=tuple(line for step in result.steps for line in step.lines())
                  + ((big,) if big else ()))
    written, rec, picture = target, record_path(target), target.with_suffix(".png")
    # the three files or none: each written to a temporary sibling, all renamed at the end
    # (a failure in any, a full disk, removes every temporary and leaves the old ones)
    with hold_sigterm(), contextlib.ExitStack() as renames:
        stl_tmp, rec_tmp, png_tmp = (renames.enter_context(atomic_path(p))
                                     for p in (written, rec, picture))
        write_stl(stl_tmp, result.V, result.F, protect=[path])
        rec_tmp.write_text(record_text(PreparedRecord(stl_sha256=file_sha256(stl_tmp),
                                                      **record)))
        _write_preview(result.V, result.F, png_tmp, target, path, chosen, L)
    Vw, Fw = deduplicate(read_stl(written).triangles)
    left = surface_defects(Vw, Fw)
    units = "m" if metres else "model units (give --unit or --length for metres)"
    vol = "" if change is None else f"volume {change:+.4f} %, "
    print(f"changes: {vol}Hausdorff distance of the repairs {result.hausdorff / result.length:.2e}"
          " of the length", file=out)
    print(f"body length: {L:.6g} {units} (x extent of the written surface; "
          f"{chosen['length_from']})", file=out)
    print(f"written: {target} ({len(Fw)} triangles) in the body frame (x head -> tail, z back), "
          f"its record {rec.name} (a run on {target.name} reads the frame"
          + (" and the unit" if metres else "") + " from it: no mesh.axial, mesh.dorsal"
          + (" or mesh.unit" if metres else "") + f" needed) and the preview {picture.name}",
          file=out)
    if left:
        raise MeshDefectError(
            f"{target}: written, but rounding to the float32 coordinates of STL made it "
            "unclean: " + "; ".join(d.text for d in left) + "; prepare it again from the "
            "original with a different --faces"
        )
    print(f"CFD-clean: yes ({time.perf_counter() - t0:.1f} s)", file=out)
    if args.body == HUMAN_SHAPE:
        note = pose_warning(Vw, Fw, where=str(target))
        if note:
            print(f"warning: {note}", file=sys.stderr)
    return 0


#: Repair passes on the float32-rounded surface before prepare gives up on it.
ROUNDING_PASSES = 3


def stl_rounded(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The surface as a binary STL stores it and reads back: float32 corners, merged.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    V, F : ndarray
        The corners rounded to float32 (then float64) and exactly equal ones merged, as
        :func:`~undulate.mesh.io.stl.read_stl` followed by ``deduplicate`` gives them.
    """
    return deduplicate(V.astype(np.float32).astype(np.float64)[F])


def _clean_after_rounding(result, keep: str, out, target: Path):
    """The prepared surface made clean in STL's float32 coordinates, before it is written.

    Rounding a surface that was clean in float64 can make a sliver degenerate or two
    faces that share a vertex cross (a body rotated off its file axes, scaled to metres).
    The repairs are run again on the rounded surface, up to :data:`ROUNDING_PASSES`
    times, each result rounded again; what still fails is refused with nothing written.
    """
    V, F = stl_rounded(result.V, result.F)
    for _ in range(ROUNDING_PASSES):
        left = surface_defects(V, F)
        if not left:
            return dataclasses.replace(result, V=V, F=F)
        print("float32: rounding to STL's coordinates made " + "; ".join(
            d.text for d in left) + "; repaired again on the rounded surface", file=out)
        again = prepare(V, F, keep=keep)
        if again.defects:
            break
        V, F = stl_rounded(again.V, again.F)
    raise MeshDefectError(
        f"{target}: rounding to the float32 coordinates of STL leaves it unclean: "
        + "; ".join(d.text for d in surface_defects(V, F)) + "; nothing written; prepare it "
        "again from the original with a different --faces")


def volume_warning(change) -> str:
    """The warning of a prepare that changed the volume by more than ``VOLUME_TOLERANCE``.

    Parameters
    ----------
    change : float or None
        Volume change of the written body against the body as found, percent (None:
        the body as found had no volume).

    Returns
    -------
    str
        Empty within the tolerance.
    """
    if change is None or abs(change) <= VOLUME_TOLERANCE:
        return ""
    return (f"warning: the volume changed by {change:+.2f} % (more than {VOLUME_TOLERANCE:g} %): "
            "the repairs cut away or refilled parts of the surface (pieces that cross each "
            "other, as fins pushed through a low-poly body); compare the preview with the "
            "original, or repair the crossing parts in a modelling tool")


def _body_frame_step(args, scale: float, length, source_record, chosen: dict, *,
                     skeleton=None, skeleton_file=None):
    """The ``transform`` of :func:`prepare`: orientation, body frame, straightening, length.

    What was decided goes into ``chosen`` (axes, rotation, total scale, whether the file
    is in metres, where the length came from) for the record and the report.
    """
    path = Path(args.mesh)

    def to_body_frame(V, F):
        steps = []
        confident, how = True, "given"
        tilt, R = 0.0, None  # a body tilted off the input axes: rotated by its own frame
        shape = args.body
        if source_record is not None and args.axial is None:
            axial, dorsal, _ = recorded_frame(source_record, unit=args.unit, where=path,
                                              option="--")
            how = "record"
            steps.append(Step("orientation", False,
                              f"read from {record_path(path).name}: the file is in the body "
                              f"frame already (prepared from {source_record.source})"))
            shape = source_record.body if args.body == "fish" else args.body
        elif args.axial is None:
            g = guess_orientation(V, F, kind=args.body)
            # an undecided axis is refused here with its candidates (one policy with run)
            pick = axes_from_shape(g, dict.fromkeys(INPUT_AXES), source=path, give=_give)
            axial, dorsal = pick[INPUT_AXES[0]], pick[INPUT_AXES[1]]
            confident, how = bool(g.confident), "shape"
            shape = CETACEAN_SHAPE if g.cetacean else shape
            steps.append(Step("orientation", False,
                              f"found from the shape: axial = {axial!r}, dorsal = {dorsal!r} "
                              "(every decision decided; give --axial and --dorsal to "
                              "override)", g.reasons))
            if max(g.axial_off, g.dorsal_off) > TILT_BOUND:
                tilt, R = tilt_angle(g), frame_rotation(g)
        else:
            axial, dorsal = args.axial, args.dorsal
            if source_record is not None:
                recorded_frame(source_record, axial=axial, dorsal=dorsal, unit=args.unit,
                               where=path, option="--")
            g = guess_orientation(V, F, kind=args.body)
            warnings = check_orientation(V, F, axial, dorsal, kind=args.body, guess=g)
            steps.append(Step("orientation", False,
                              f"given: axial = {axial!r}, dorsal = {dorsal!r}",
                              tuple(f"warning: {w}" for w in warnings)))
            # given axes name the directions; a fish lying off them is turned onto its own
            # lines near them
            turn = turn_onto_own(g, axial, dorsal, kind=args.body)
            if turn is not None:
                R, tilt = turn
        frame = BodyFrame.from_axes(axial, dorsal, unit=scale)
        if R is not None:
            frame = dataclasses.replace(frame, R=R)
        chosen.update(axial=axial, dorsal=dorsal, R=frame.R, scale=scale, confident=confident,
                      shape=shape)
        chosen["from"] = how
        if np.array_equal(frame.R, np.eye(3)) and scale == 1.0:
            steps.append(Step("body frame", False, "already x head -> tail, z back"))
        else:
            V = frame.to_body(V)
            beyond = "the axes given" if how == "given" else "the input axes"
            turned = (f"rotated {tilt:.1f}° beyond {beyond} onto the body's own "
                      f"(input {axial} -> x, {dorsal} -> z within {tilt:.1f}°)" if R is not None
                      else f"input {axial} -> x (head to tail), {dorsal} -> z (back)")
            steps.append(Step("body frame", True, turned
                              + (f", scaled by {scale:g} m per unit" if scale != 1.0 else "")))
        bend = getattr(args, "bend", None) or (
            "dorsoventral" if shape == CETACEAN_SHAPE else "lateral")
        if args.straighten or skeleton is not None:
            sk = None if skeleton is None else frame.to_body(skeleton)
            try:
                V, F, report = STRAIGHTEN(V, F, bend=bend, skeleton=sk)
            except (MeshDefectError, ConfigError) as exc:  # name the file it is about
                about = skeleton_file if str(exc).startswith("skeleton:") else path
                raise type(exc)(f"{about}: {exc}") from exc
            chosen["straightening"] = report
            steps.append(Step("straighten", True, report.summary, tuple(report.details)))
        elif shape != HUMAN_SHAPE and not getattr(args, "no_straighten", False):
            V, step = _straightened_if_arched(V, F, bend, chosen)
            steps.append(step)
        V, step = _to_length(V, F, args, scale, length, source_record, chosen)
        if step is not None:
            steps.append(step)
        return V, F, steps

    return to_body_frame


def _straightened_if_arched(V, F, bend: str, chosen: dict):
    """Straighten a body in the body frame whose :func:`arch` exceeds :data:`ARCH_BOUND`.

    A body within the bound comes back as it is.  An arched one is straightened as
    ``--straighten`` would; when that is refused, or would fold or flip faces, the body
    is kept as modelled with a warning that names the ways forward (a skeleton, or
    ``--no-straighten`` to silence it).  Returns ``(V, step)``.
    """
    a = arch(V, F, bend=bend)
    chosen["arch"] = a
    plane = f"{bend} plane"
    if not a > ARCH_BOUND:
        how = "not measured" if math.isnan(a) else f"{a:.3g} L"
        return V, Step("straighten", False, f"not needed: the backbone departs {how} from "
                       f"straight in the {plane} (at most {ARCH_BOUND:g} L)")
    why = (f"arched: the backbone departs {a:.3g} L from straight in the {plane} "
           f"(more than {ARCH_BOUND:g} L)")
    keep = "--no-straighten keeps it so without this warning"
    try:
        U, _, report = STRAIGHTEN(V, F, bend=bend)
    except MeshDefectError as exc:
        return V, Step("straighten", False, f"{why}; warning: kept as modelled, for {exc}; "
                       f"{keep}")
    if not report.clean:
        return V, Step("straighten", False, f"{why}; warning: the straightening would fold it "
                       f"({len(report.folds)} fold place(s), {report.flipped_faces} flipped "
                       f"faces), kept as modelled; give its midline with --skeleton FILE, or "
                       f"{keep}",
                       tuple(report.details))
    chosen["straightening"] = report
    return U, Step("straighten", True, f"{why}: {report.summary} (--no-straighten keeps it "
                   "as modelled)", tuple(report.details))


def _to_length(V, F, args, scale: float, length, source_record, chosen: dict):
    """Scale the body in the body frame to ``--length`` metres nose to tail (its ``x`` extent).

    With ``--unit`` too the two must agree within
    :data:`undulate.body.prepared.UNIT_AGREEMENT` (relative); otherwise they are two
    ways to scale and are refused.
    """
    Lx = float(np.ptp(V[np.unique(F), 0]))
    recorded = source_record is not None and source_record.metres and args.unit is None
    chosen["metres"] = args.unit is not None or length is not None or recorded
    chosen["length_from"] = (f"--unit {args.unit}" if args.unit is not None else
                             source_record.length_from if recorded else "model units")
    if length is None:
        return V, None
    if args.unit is not None:
        if abs(Lx - length) > UNIT_AGREEMENT * length:
            raise ConfigError(f"{args.mesh}: --length {length:g} and --unit {args.unit} scale "
                              f"the body two ways (--unit makes it {Lx:.6g} m long); give one "
                              "of them: --length alone scales it to that length")
        chosen["length_from"] = f"--length {length:g}, as --unit {args.unit} gives"
        return V, None
    k = length / Lx
    chosen["scale"] = scale * k
    chosen["length_from"] = f"--length {length:g}"
    return V * k, Step("length", True, f"scaled by {k:.6g} to a nose-to-tail length of "
                       f"{length:g} m ({scale * k:.6g} m per input unit)")


def _check_outputs(target: Path, *, inputs) -> None:
    """Refuse, before any work, outputs that would replace an input or a file not undulate's.

    ``--out`` and the two files written beside it, the record and the preview, follow
    :func:`undulate.inputs.check_output_file` (no link, no folder or FIFO, not an input);
    the two beside it, whose names the user did not give, replace only a record or a
    preview that ``prepare`` wrote before (:func:`undulate.body.prepared.is_record`,
    :func:`undulate.outputs.figures.preview.is_preview`).
    """
    check_output_file(target, suffix=".stl", option="--out", inputs=inputs)
    beside = ((record_path(target), ".json", "the record", is_record),
              (target.with_suffix(".png"), ".png", "the preview", is_preview))
    for p, suffix, what, ours in beside:
        check_output_file(p, suffix=suffix, option=f"{what} of --out", inputs=inputs)
        if p.exists() and not ours(p):
            raise OutputError(f"{p}: prepare writes {what} of {target.name} under this name, "
                              f"and this file is not one it wrote; move it away or choose "
                              "another --out")


def _write_preview(V, F, picture: Path, target: Path, source: Path, chosen: dict,
                   L: float) -> None:
    """Draw the preview of ``target`` into ``picture``: the body from the side and above."""
    notes = [f"{source.name}: axial {chosen['axial']!r} -> x, dorsal {chosen['dorsal']!r} -> z "
             f"({'found from the shape' if chosen['from'] == 'shape' else chosen['from']}); "
             f"length {L:.4g} {'m' if chosen['metres'] else 'model units'} "
             f"({chosen['length_from']})"]
    unsure = ([] if chosen["confident"] else
              ["orientation found at LOW confidence: check head and back; give --axial and "
               "--dorsal if they are wrong"])
    plot_preview(V, F, picture, name=target.stem, unit="m" if chosen["metres"] else
                 "model units", notes=notes, unsure=unsure)
