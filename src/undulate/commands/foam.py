"""``undulate foam``: boundary data that move the body patch of an OpenFOAM case (METHODS §5).

The patch points are read from the case's ``constant/polyMesh``, taken into the
body frame of the configured body (the case is in the input mesh's
coordinates), moved by the method's ``map_points`` at each frame time and
written back in the case's coordinates as
``constant/boundaryData/<patch>/points`` and ``…/<τ>/pointDisplacement`` with
``τ = t / f_Hz``, together with the dictionaries of a
``timeVaryingMappedFixedValue`` mesh motion (:func:`undulate.outputs.cfd.foam.write_case_template`).
By default the whole cycle is written, ``t = 0, 1/K, …, 1`` (the last time
repeats ``t = 0``); ``--times N`` writes only the first N of those.

``--ramp-cycles R`` starts the data from the patch points as they are (the
prone, meshed surface) and blends into the periodic motion over R cycles
(METHODS §5.1, (M17)); ``--cycles N`` writes N full cycles after it.
``--data-only`` writes the boundary data without the case template (a case
from ``undulate case`` has its own dictionaries).  A warning says when the
case's ``endTime`` is after the last sample: the condition then holds the last
displacement and the body stops.
"""

from __future__ import annotations

import argparse
import re
import shlex
import sys
from pathlib import Path

from undulate.body.build import build_body
from undulate.config import load_config, validate
from undulate.deform.build import build_deformation
from undulate.deform.reference_frame import momentum_free_deformation
from undulate.errors import ConfigError
from undulate.inputs import read_input_bytes
from undulate.limits import (
    MAX_CASE_SAMPLES,
    MAX_CYCLES,
    MAX_FRAMES,
    MAX_FREQUENCY,
    check_count,
    check_number,
)
from undulate.outputs.cfd import foam
from undulate.outputs.cfd.boundary_series import FoamSeries
from undulate.outputs.cfd.foam import check_case_path, time_name
from undulate.outputs.cfd.foam_checks import (
    BOUNDARY_CLAIMS,
    check_patch_name,
    check_template_free,
    patch_distance,
)
from undulate.outputs.cfd.foam_read import read_patch_points
from undulate.outputs.cfd.ramp import ramped_samples
from undulate.outputs.folder import OutputFolder
from undulate.outputs.frames.series import cycle_frequency
from undulate.vocabulary import FISH_METHODS, HUMAN_METHODS


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``undulate foam`` to ``parser``."""
    parser.add_argument("--case", type=Path, required=True, help="OpenFOAM case folder")
    parser.add_argument("--patch", required=True, help="name of the moving body patch")
    source = parser.add_mutually_exclusive_group()
    source.add_argument("--config", type=Path, help="TOML configuration of the body and motion")
    source.add_argument("--kind", choices=("fish", "human"),
                        help="built-in body: the trout (fish, default) or the swimmer (human)")
    parser.add_argument("--method", choices=FISH_METHODS + HUMAN_METHODS,
                        help="deformation method (default length-corrected / volume-corrected)")
    parser.add_argument("--frames", type=int, default=None,
                        help="frames per cycle K (t = k/K; default the configuration's, or 40)")
    parser.add_argument("--times", type=int, default=None,
                        help="write only the first N sample times (default K + 1: the whole cycle)")
    parser.add_argument("--f-hz", dest="f_hz", type=float, default=None,
                        help="cycle frequency in Hz (default motion.frequency / kick.frequency, "
                             "else 1 for a fish and 2 for a swimmer)")
    parser.add_argument("--cycles", type=int, default=1,
                        help="full cycles N to write (default 1)")
    parser.add_argument("--ramp-cycles", dest="ramp_cycles", type=int, default=0,
                        help="cycles R of a smooth ramp from the meshed (prone) surface before "
                             "them (default 0)")
    parser.add_argument("--data-only", dest="data_only", action="store_true",
                        help="write only constant/boundaryData, not the case template")
    parser.add_argument("--momentum-free", action="store_true",
                        help="write the motion in the frame where it carries no net momentum")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing 0/pointDisplacement and constant/dynamicMeshDict")


def _settings(args):
    if args.config is not None:
        settings = load_config(args.config)
        where = str(args.config)
    else:
        settings = validate({"body": {"kind": args.kind or "fish"}})
        where = "command line"
    if args.method:
        data = {s: dict(getattr(settings, s)) for s in
                ("mesh", "body", "motion", "kick", "method", "output")}
        data["method"]["name"] = args.method
        settings = validate({k: v for k, v in data.items() if v}, where=where)
    return settings


def run(args) -> int:
    """Write the boundary data of ``args.patch`` in ``args.case``; return the exit status (0).

    Raises
    ------
    UndulateError
        Bad options or configuration, an unreadable case, or a failed write
        (the command line prints it and exits with its code).
    """
    check_patch_name(args.patch)  # before anything: it names a folder undulate writes
    if args.f_hz is not None:
        check_number(args.f_hz, key="--f-hz", positive=True, hi=MAX_FREQUENCY)
    check_count(args.cycles, key="--cycles", hi=MAX_CYCLES)
    check_count(args.ramp_cycles, key="--ramp-cycles", lo=0, hi=MAX_CYCLES)
    settings = _settings(args)
    if args.frames is not None:
        frames = check_count(args.frames, key="--frames", hi=MAX_FRAMES)
    else:
        frames = check_count(settings.get("output", "frames", 40), key="output.frames",
                             hi=MAX_FRAMES, where=str(settings.source or "configuration"))
    if (args.cycles + args.ramp_cycles) * frames > MAX_CASE_SAMPLES:
        raise ConfigError(
            f"--cycles {args.cycles} --ramp-cycles {args.ramp_cycles} at {frames} frames a "
            f"cycle: {(args.cycles + args.ramp_cycles) * frames:,} samples, more than "
            f"{MAX_CASE_SAMPLES:,} (a folder each); write fewer cycles or frames")
    times = frames + 1 if args.times is None else args.times
    if not 2 <= times <= frames + 1:
        raise ConfigError(
            f"--times {times}: write between 2 and K + 1 = {frames + 1} sample times"
        )
    ramped = args.cycles > 1 or args.ramp_cycles > 0 or args.data_only
    if ramped and args.times is not None:
        raise ConfigError("--times writes part of one cycle; it cannot be combined with "
                          "--cycles, --ramp-cycles or --data-only")
    _, P = read_patch_points(args.case, args.patch)  # fail early on a bad case
    body = build_body(settings)
    deformation = build_deformation(body, settings)
    if args.momentum_free:
        deformation = momentum_free_deformation(deformation, body)
    f_hz = args.f_hz if args.f_hz is not None else cycle_frequency(settings, body.kind)
    # every refusal before the first write: links and files in the way, template files,
    # then the boundary-data folder
    check_case_path(args.case, Path("constant") / "boundaryData" / args.patch, folder=True)
    if not args.data_only:
        for rel in (Path(time_name(0.0)) / foam.FIELD_NAME, Path("constant") / "dynamicMeshDict",
                    *(Path("system") / n for n in ("controlDict", "fvSchemes", "fvSolution"))):
            check_case_path(args.case, rel)
        check_template_free(args.case, time_name(0.0), overwrite=args.overwrite)
    distance, length = patch_distance(body.frame.to_body(P), body.V)
    if distance > length:
        print(f"undulate: warning: patch {args.patch!r} reaches {distance:.3g} m from the body "
              f"({length:.3g} m long); its points move with the nearest body section, so check "
              "--patch and the case's units and axes", file=sys.stderr)
    boundary = Path(args.case) / "constant" / "boundaryData" / args.patch
    with OutputFolder.open(boundary, overwrite=args.overwrite, claims=BOUNDARY_CLAIMS,
                           command=shlex.join(["undulate", *sys.argv[1:]])) as folder:
        try:
            series = FoamSeries(args.case, args.patch, body, deformation, f_hz=f_hz, frames=frames,
                                points=P, overwrite=args.overwrite)
            if ramped:
                cycle = [series.displacement(k / frames) for k in range(frames)]
                times = []
                for tau, D in ramped_samples(cycle, f_hz, cycles=args.cycles,
                                             ramp_cycles=args.ramp_cycles):
                    foam.write_point_displacement(args.case, args.patch, tau, D)
                    times.append(tau)
                if not args.data_only:
                    foam.write_case_template(args.case, args.patch, times=times,
                                             overwrite=args.overwrite)
            else:
                for k in range(min(times, frames)):
                    series.write_time(k / frames)
                series.close(close_cycle=times == frames + 1)
                times = series.times
        except BaseException:  # a failed write leaves no partial boundary data
            folder.remove_claimed()
            raise
    last = max(times)
    ramp = f", ramp {args.ramp_cycles} + {args.cycles} cycles" if ramped else ""
    print(f"{args.case}: patch {args.patch!r}, {len(P)} points moved by {body.name} "
          f"{deformation.name}{' (momentum-free)' if args.momentum_free else ''}; "
          f"{len(times)} times 0 … {time_name(last)} s at {f_hz:g} Hz{ramp} in "
          f"constant/boundaryData/{args.patch}")
    end = end_time(Path(args.case))
    if end is not None and end > last * (1 + 1e-9):
        print(f"warning: {args.case}/system/controlDict endTime {end:g} s is after the last "
              f"sample {time_name(last)} s: timeVaryingMappedFixedValue holds the last "
              "displacement there and the body stops; write more --cycles", file=sys.stderr)
    return 0


def end_time(case: Path) -> float | None:
    """The ``endTime`` of ``case/system/controlDict`` (None when absent or not a number)."""
    path = case / "system" / "controlDict"
    if not path.is_file():
        return None
    text = read_input_bytes(path, what="configuration").decode("utf-8", errors="replace")
    m = re.search(r"^\s*endTime\s+([^;\s]+)\s*;", text, re.M)
    try:
        return float(m.group(1)) if m else None
    except ValueError:
        return None

