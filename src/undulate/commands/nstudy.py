"""``undulate n-study``: volume correction with static N, the paper's parametric study (Fig 13).

Runs the built-in swimmer with the volume correction (M10) for several
constant factors ``N`` and for the calibrated wave ``N(t)`` (P20), and writes
``n_study.csv`` (one row per run and frame), ``n_study.md`` (mean and max of
the volume error and surface deviation per run) and the figure.
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_write_bytes
from undulate.body.swimmer import swimmer_body
from undulate.cycle import run_cycle
from undulate.deform.human.volume import volume_corrected_deformation
from undulate.outputs.figures.curves import plot_static_n_study
from undulate.outputs.figures.run_figures import time_steps
from undulate.outputs.frames.report import summary_table


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``undulate n-study``."""
    parser.add_argument("--frames", type=int, default=40, help="frames per cycle (default 40)")
    parser.add_argument("--values", type=lambda s: [float(x) for x in s.split(",") if x],
                        help="static N values, comma-separated (default: 0, the calibrated "
                        "offset N0 and N0 +- 1/2 and 1 wave amplitude)")
    parser.add_argument("--out", type=Path, default=Path("out/n-study"), help="output folder")
    parser.add_argument("--no-plots", dest="plots", action="store_false", help="skip the figure")


def run(args: argparse.Namespace) -> int:
    """Run the study and write its table and figure."""
    body = swimmer_body()
    dynamic = volume_corrected_deformation(body, mode="wave")
    A, _, N0 = dynamic.wave
    values = args.values if args.values else [0.0, N0 - A, N0 - A / 2, N0, N0 + A / 2, N0 + A]
    runs = {f"N = {v:+.4f}": volume_corrected_deformation(body, mode="static", N=v)
            for v in values}
    runs[f"dynamic N(t) = {A:.4f} sin(2pi t + phi) {N0:+.4f}"] = dynamic
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv = io.StringIO()
    csv.write("run,N,frame,t,volume_error_pct,area_deviation_pct\n")
    table, summaries, lines = {}, [], []
    for label, d in runs.items():
        r = run_cycle(body, d, frames=args.frames, intersections="none")
        t, ve, ad = r.column("t"), r.column("volume_error_pct"), r.column("area_deviation_pct")
        table[label] = (t, ve, ad)
        for k in range(len(t)):
            csv.write(f"{label},{d.N(float(t[k])):.17g},{k},{t[k]:.17g},{ve[k]:.17g},"
                      f"{ad[k]:.17g}\n")
        s = r.summary()
        s["method"] = label
        summaries.append(s)
        lines.append(f"| {label} | {np.abs(ve).mean():.3f} | {np.abs(ve).max():.3f} | "
                     f"{ve.mean():+.3f} | {np.abs(ad).mean():.3f} | {np.abs(ad).max():.3f} |")
    md = ["| run | volume mean |e| | volume max |e| | volume mean e | surface mean |e| | "
          "surface max |e| |", "|---|---|---|---|---|---|", *lines]
    atomic_write_bytes(out / "n_study.csv", csv.getvalue().encode())
    atomic_write_bytes(out / "n_study.md", ("\n".join(md) + "\n").encode())
    print(summary_table(summaries, title="static N study, built-in swimmer (%)"))
    if args.plots:
        plot_static_n_study(table, out / "n_study.png", marks=time_steps(dynamic, body))
    print(f"table: {out / 'n_study.md'}")
    return 0
