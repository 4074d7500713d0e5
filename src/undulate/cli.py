"""The ``undulate`` command line (METHODS §7).

``undulate fish`` and ``undulate human`` run the built-in bodies (or a
``--config``), ``undulate run CONFIG.toml`` runs a configuration, ``undulate
check MESH`` reports a mesh's integrity, ``undulate prepare MESH --out FIXED.stl``
makes a mesh as found into one clean body surface, ``undulate landmarks MESH`` finds a
swimmer's landmarks, ``undulate pose MESH --out STREAMLINE.stl`` moves a standing body into
the streamline pose.  Every :class:`~undulate.errors.UndulateError`
is printed as one line on stderr and ends the command with the error's exit code;
exit status 2 is a usage error, 10 a run that finished with folded frames under
``--on-fold warn``, 130 a run stopped by Ctrl-C and 143 one stopped by SIGTERM (both
with the ``interrupted`` summary), 141 a command whose standard output was closed by
its reader (``| head``), ended quietly.
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from importlib import import_module
from pathlib import Path

from undulate.errors import UndulateError
from undulate.signals import (
    EXIT_BROKEN_PIPE,
    EXIT_TERMINATED,
    Terminated,
    exit_at_once,
    quiet_stdout,
    sigterm_as_interrupt,
    terminated,
)
from undulate.vocabulary import (
    AUTO_FACTOR,
    AUTO_SECONDS,
    FISH_METHODS,
    HUMAN_METHODS,
    SELF_INTERSECTIONS,
    SIGNED_AXES,
    SOLVERS,
)

#: Exit status of a run that completed but produced folded frames or frames with
#: self-intersections the input mesh does not have.
EXIT_FOLDED = 10
#: Exit status of a run stopped with Ctrl-C (the summary says ``interrupted``).
EXIT_INTERRUPTED = 130
#: Subcommands implemented by a module of :mod:`undulate.commands`, in the order of the help:
#: name → (module, help).
_COMMANDS = {
    "check": ("check", "integrity report of any mesh"),
    "prepare": ("prepare", "repair, clean, resize and orient a mesh as found into one "
                "CFD-clean body surface"),
    "landmarks": ("landmarks", "find the landmarks of a body in streamline"),
    "pose": ("pose", "move a standing human body (T-pose, A-pose, arms down) into the "
             "streamline pose"),
    "compare": ("compare", "every method on the built-in bodies: the paper's tables"),
    "n-study": ("nstudy", "static volume-correction factors N (paper Fig 13)"),
    "foam": ("foam", "OpenFOAM boundary data that move the body patch of a case"),
    "case": ("case", "a complete OpenFOAM flow case around the moving body "
             "(or --check DIR: its pre-flight check)"),
    "forces": ("forces", "the forces on the body of a flow case; --plot F"),
    "bench": ("bench", "performance as ratios within one run"),
    "fit": ("fit", "fit the kick to joint markers or the fish wave to midlines"),
}


#: Subcommands that run a body through a cycle (:func:`_run`), not by a command module.
_RUNS = ("fish", "human", "run")
#: What :func:`_run` imports, loaded with the parser (a SIGTERM meanwhile ends at once).
_RUN_MODULES = ("undulate.job", "undulate.outputs.frames.report", "undulate.pipeline")


def _command_word(words: list[str]) -> str | None:
    """The subcommand the words name, or None (none, ``--help``, or not a subcommand)."""
    if words and (words[0] in _COMMANDS or words[0] in _RUNS):
        return words[0]
    return None


def glue_axes(argv: list[str]) -> list[str]:
    """Join ``--axial -z`` into ``--axial=-z`` (argparse takes ``-z`` for an option).

    Parameters
    ----------
    argv : list of str
        Command-line words.

    Returns
    -------
    list of str
        The words with every ``--axial``/``--dorsal`` followed by a signed axis joined.
    """
    out: list[str] = []
    i = 0
    while i < len(argv):
        w = argv[i]
        if w in ("--axial", "--dorsal") and i + 1 < len(argv) \
                and argv[i + 1].strip().lower() in SIGNED_AXES:
            out.append(f"{w}={argv[i + 1]}")
            i += 2
            continue
        out.append(w)
        i += 1
    return out


def _add_run_options(p: argparse.ArgumentParser, *, kind: str | None) -> None:
    methods = {"fish": FISH_METHODS, "human": HUMAN_METHODS}.get(kind, FISH_METHODS + HUMAN_METHODS)
    p.add_argument("--method", choices=methods, help="deformation method")
    if kind in ("fish", None):
        p.add_argument("--solver", choices=SOLVERS, help="arc-length solver of length-corrected")
    p.add_argument("--frames", type=int, help="frames per cycle (frame k at t = k/K; default 40)")
    p.add_argument("--out", type=Path, help="output folder (default out/<kind>)")
    p.add_argument("--formats", type=lambda s: tuple(x for x in s.split(",") if x),
                   help="comma-separated outputs: stl,vtp,foam,glb,usd (default stl)")
    p.add_argument("--overwrite", action="store_true", default=None,
                   help="replace an existing undulate output folder")
    p.add_argument("--on-fold", choices=("warn", "stop"), help="what to do when a frame folds")
    p.add_argument("--self-intersections", dest="intersections", choices=SELF_INTERSECTIONS,
                   help="frames checked for self-intersections (default auto: every frame, "
                   f"unless checking one costs more than {AUTO_FACTOR:g} times the frame "
                   f"itself and more than {AUTO_SECONDS:g} s, then 8 sampled frames)")
    p.add_argument("--plots", action="store_true", default=None, help="write figures of the run")
    p.add_argument("--momentum-free", action="store_true",
                   help="frames in a frame of reference where the deformation carries no net "
                   "linear or angular momentum (self-propelled CFD)")
    p.add_argument("--repair", action="store_true",
                   help="fix duplicate faces and orientation of the input mesh first, and say so")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The argument parser of ``undulate``: every subcommand, each with its options.

    Parameters
    ----------
    command : str, optional
        The subcommand about to run: only its options are added and only its module
        imported (the others are listed by name and help).  Loading every command's
        module takes seconds (the deformations, motions and the bench), which a start of
        ``undulate check`` does not need.  None: every subcommand's options; a name of
        no subcommand (``""``, as for ``undulate --help``): none's.
    """
    parser = argparse.ArgumentParser(
        prog="undulate",
        description="Length- and volume-consistent moving surface meshes of swimmers.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    for name, help_text, what in (
            ("fish", "move a fish (built-in trout unless --config)",
             "TOML configuration of a fish"),
            ("human", "move a dolphin-kicking swimmer (built-in unless --config)",
             "TOML configuration (or landmarks JSON)")):
        p = sub.add_parser(name, help=help_text)
        p.add_argument("--config", type=Path, help=what)
        _add_run_options(p, kind=name)
    p = sub.add_parser("run", help="run a TOML configuration")
    p.add_argument("config", type=Path, help="the configuration file")
    _add_run_options(p, kind=None)
    for name, (module, help_text) in _COMMANDS.items():
        p = sub.add_parser(name, help=help_text)
        if command in (None, name):
            import_module(f"undulate.commands.{module}").add_args(p)
    return parser


def _settings_for(args, kind: str | None):
    from undulate.config import Settings, load_config, validate

    if getattr(args, "config", None) is not None:
        settings = load_config(args.config)
        if kind is not None and settings.get("body", "kind", "fish") != kind:
            raise UndulateError(
                f"{args.config}: body.kind is {settings.get('body', 'kind', 'fish')!r}; "
                f"use 'undulate {settings.get('body', 'kind', 'fish')} --config' or "
                "'undulate run'"
            )
    else:
        settings = validate({"body": {"kind": kind}}) if kind else Settings()
    overrides = {}
    if args.method:
        overrides["name"] = args.method
    if getattr(args, "solver", None):
        overrides["solver"] = args.solver
    if overrides:
        data = {s: dict(getattr(settings, s)) for s in
                ("mesh", "body", "motion", "kick", "method", "output")}
        data["method"].update(overrides)
        data = {k: v for k, v in data.items() if v}
        settings = validate(data, where=str(args.config) if getattr(args, "config", None)
                            else "command line")
        if getattr(args, "config", None) is not None:
            settings = dataclasses.replace(settings, source=Path(args.config))
    return settings


def _run(args, kind: str | None) -> int:
    from undulate.job import job_options
    from undulate.outputs.frames.report import summary_table
    from undulate.pipeline import run_job

    settings = _settings_for(args, kind)
    kind = settings.get("body", "kind", "fish")
    options = job_options(settings, out=args.out, frames=args.frames, formats=args.formats,
                          overwrite=args.overwrite, on_fold=args.on_fold,
                          plots=args.plots, intersections=args.intersections,
                          repair=args.repair, momentum_free=args.momentum_free)
    def header(body) -> None:  # before the cycle, so before its progress lines
        print(f"{body.name}: {options.frames} frames, {body.n_faces} triangles -> "
              f"{options.out}", flush=True)

    try:
        result, summary = run_job(settings, options, header=header)
    except UndulateError as exc:
        raise _naming_config(exc, settings.source) from exc
    print(summary_table([summary]))
    if "L0" in summary:
        unit = settings.get("mesh", "unit")
        how = f" ({summary['length_from']})" if summary.get("length_from") else (
            "" if settings.get("mesh", "path") is None else
            f" (mesh.unit = {unit!r})" if unit is not None
            else " (mesh.unit not given: the file is taken to be in metres)")
        print(f"body length: {summary['L0']:.4g} m{how}")
    exc = [(k[len("excursion_"):-2], v) for k, v in summary.items() if k.startswith("excursion_")]
    if exc:
        print("peak-to-peak vertical excursion (m): "
              + ", ".join(f"{name} {v:.3f}" for name, v in exc))
    if summary.get("wave"):
        print(summary["wave"]["line"])
    for line in summary.get("notes", []):
        print(line)
    if result.interrupted:
        how = " by SIGTERM" if terminated() else ""
        print(f"interrupted{how}: the summary covers the frames written so far", file=sys.stderr)
        return EXIT_TERMINATED if terminated() else EXIT_INTERRUPTED
    prone = summary.get("self_intersections_prone")
    if prone:
        print(f"the input mesh intersects itself: {prone} face pairs of its own (not counted "
              "as the method's; self_intersections_added in metrics.csv are the motion's)")
    if summary["folds_max"] > 0 or summary["self_intersections_added_max"] > 0:
        print(f"warning: folded frames {summary['folded_frames']}, frames with added "
              f"self-intersections {summary['intersecting_frames']} (see metrics.csv)",
              file=sys.stderr)
        for line in summary.get("fold_guidance", []):
            print(f"warning: {line}", file=sys.stderr)
        return EXIT_FOLDED
    return 0


def _naming_config(exc: UndulateError, source) -> UndulateError:
    """The same error with the configuration file named in front, unless a file is named."""
    text = str(exc)
    first = text.split(": ")[0]
    names_a_file = "/" in first and not any(c in first for c in " '\"")  # not an expression
    if source is None or str(source) in text or names_a_file:
        return exc
    return type(exc)(f"{source}: {text}")


def _dispatch(args) -> int | None:
    """Run the subcommand of ``args``; None for an unknown one."""
    if args.command in ("fish", "human"):
        return _run(args, args.command)
    if args.command == "run":
        return _run(args, None)
    if args.command in _COMMANDS:
        return import_module(f"undulate.commands.{_COMMANDS[args.command][0]}").run(args)
    return None


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    try:
        with sigterm_as_interrupt():
            # loading the command's modules takes seconds: a SIGTERM meanwhile ends the
            # process at once, quietly (an exception raised into an import would not)
            with exit_at_once():
                words = glue_axes(list(sys.argv[1:] if argv is None else argv))
                parser = build_parser(_command_word(words) or "")  # "": no options
                args = parser.parse_args(words)
                if args.command in _RUNS:
                    for module in _RUN_MODULES:
                        import_module(module)
            code = _dispatch(args)
            sys.stdout.flush()  # a reader that has gone shows here, not at exit
        if code is not None:
            return code
    except UndulateError as exc:
        print(f"undulate: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except BrokenPipeError:  # `undulate check mesh | head`: the reader has gone
        quiet_stdout()
        return EXIT_BROKEN_PIPE
    except KeyboardInterrupt as exc:
        print("undulate: interrupted", file=sys.stderr)
        return EXIT_TERMINATED if isinstance(exc, Terminated) else EXIT_INTERRUPTED
    parser.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
