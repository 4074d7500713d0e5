"""``undulate bench``: performance as ratios within one run (see :mod:`undulate.bench`).

numpy must run with one BLAS thread: threadpoolctl is not a dependency, so the
command sets ``OPENBLAS_NUM_THREADS=1`` (and the OpenMP/MKL equivalents) and, when
numpy was already imported without it, runs itself again in a fresh interpreter
with that environment.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

from undulate.atomic import atomic_write_bytes
from undulate.bench.run import (
    DEFAULT_REPEATS,
    MAX_BENCH_FACES,
    QUICK_REPEATS,
    bench_table,
    run_bench,
)
from undulate.errors import ConfigError, UndulateError
from undulate.inputs import check_output_file
from undulate.outputs.figures.curves import plot_bench

DEFAULT_PLOT = Path("bench.png")
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``undulate bench`` to ``parser``."""
    parser.add_argument("--faces", type=int, default=1_000_000,
                        help="triangles of the trout and the refined swimmer (default 1 M, "
                        f"at most {MAX_BENCH_FACES:,})")
    parser.add_argument("--json", type=Path, default=None, help="write every figure to this file")
    parser.add_argument("--plot", type=Path, nargs="?", const=DEFAULT_PLOT, default=None,
                        help="write a PNG of the ratios against their targets (and the scaling); "
                        f"--plot alone writes {DEFAULT_PLOT}")
    parser.add_argument("--repeats", type=int, default=None,
                        help=f"repeats (default {DEFAULT_REPEATS}, {QUICK_REPEATS} with --quick): "
                        "each ratio takes 4 x repeats + 1 interleaved pairs, the detector's "
                        "half of them, libigl's a seventh (at least 3)")
    parser.add_argument("--quick", action="store_true",
                        help="every ratio of the full bench with fewer pairs (a few minutes; "
                        "the quartiles say its spread; the full bench is the record)")
    parser.add_argument("--scaling", action="store_true",
                        help="also measure at 10 k and 100 k triangles")
    parser.add_argument("--no-memory", dest="memory", action="store_false",
                        help="skip the peak-memory subprocess (100-frame cycle)")


def _single_threaded() -> bool:
    return all(os.environ.get(v) == "1" for v in _THREAD_VARS)


def _argv(args) -> list[str]:
    out = ["--faces", str(args.faces)]
    if args.repeats is not None:
        out += ["--repeats", str(args.repeats)]
    if args.quick:
        out.append("--quick")
    if args.json is not None:
        out += ["--json", str(args.json)]
    if args.plot is not None:
        out += ["--plot", str(args.plot)]
    if args.scaling:
        out.append("--scaling")
    if not args.memory:
        out.append("--no-memory")
    return out


def run(args) -> int:
    """Run the benchmark, print the table, write the JSON; return the exit status."""
    # checked before minutes of timing: never over a file of another kind, a link, a
    # folder or a FIFO (the default --plot, bench.png in the working folder, included)
    if args.json is not None:
        check_output_file(args.json, suffix=".json", option="--json")
    if args.plot is not None:
        check_output_file(args.plot, suffix=".png", option="--plot")
    if not _single_threaded():
        if "numpy" in sys.modules:
            env = dict(os.environ, **{v: "1" for v in _THREAD_VARS})
            code = "import sys; from undulate.commands.bench import main; sys.exit(main())"
            return subprocess.call([sys.executable, "-c", code, *_argv(args)], env=env)
        for v in _THREAD_VARS:
            os.environ[v] = "1"
    if args.repeats is not None and args.repeats < 1:
        raise ConfigError(f"--repeats {args.repeats}: give at least 1")
    result = run_bench(args.faces, repeats=args.repeats, scaling=args.scaling,
                       memory=args.memory, quick=args.quick,
                       log=lambda s: print(s, file=sys.stderr))
    print(bench_table(result))
    if args.json is not None:
        atomic_write_bytes(args.json, (json.dumps(result, indent=2, default=float) + "\n").encode())
    if args.plot is not None:
        plot_bench(result, args.plot)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Stand-alone entry (used for the single-thread re-run): parse ``argv`` and run."""
    parser = argparse.ArgumentParser(prog="undulate bench")
    add_args(parser)
    args = parser.parse_args(argv)
    try:
        return run(args)
    except UndulateError as exc:
        print(f"undulate: error: {exc}", file=sys.stderr)
        return exc.exit_code
