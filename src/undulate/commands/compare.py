"""``undulate compare``: every method on the built-in bodies, the paper's Tables 2–4 side by side.

One run of each method over the same frames; the tables are printed and saved
(``tables.md``, ``comparison.json``) next to the paper's figures, with the
comparison plots (paper Figs 5, 6, 8, 10) and the backbones of Fig 14C.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from undulate.atomic import atomic_write_bytes
from undulate.body.swimmer import swimmer_body
from undulate.body.trout import trout_body
from undulate.config import validate
from undulate.cycle import run_cycle
from undulate.deform.build import human_deformation
from undulate.deform.fish.fish import fish_deformation
from undulate.limits import MAX_FRAMES, MAX_TRIANGLES, MIN_TRIANGLES, check_count
from undulate.motion.wave import trout_wave
from undulate.outputs.figures.backbones import (
    backbone_curves,
    plot_backbones,
    write_backbone_table,
)
from undulate.outputs.figures.curves import plot_error_curves
from undulate.outputs.figures.run_figures import time_steps
from undulate.outputs.frames.report import summary_table
from undulate.vocabulary import (
    FISH_METHODS,
    HUMAN_METHODS,
    LENGTH_CORRECTED,
    RIGID,
    SIMPLE,
    SKIN_STRETCHED,
    VOLUME_CORRECTED,
)

#: The paper's tables (mean, max of |error| in %; length, volume, surface), for comparison.
PAPER = {
    "table2": {SIMPLE: (10.21, 12.55, 5.47, 6.43, 8.10, 9.40),
               LENGTH_CORRECTED: (0.08, 0.15, 0.28, 0.58, 0.01, 0.03)},
    "table3": {RIGID: (None, None, 2.24, 2.58, 1.21, 2.71),
               SKIN_STRETCHED: (None, None, 2.15, 2.77, 1.53, 2.70),
               VOLUME_CORRECTED: (None, None, 0.02, 0.16, 0.68, 1.77)},
    "table4": {"flexible fish": (0.08, 0.15, 0.28, 0.58, 0.01, 0.03),
               "rigid swimmer": (0.00, 0.00, 0.02, 0.16, 0.68, 1.77),
               "hybrid swimmer": (0.00, 0.00, 0.00, 0.54, 0.60, 2.17)},
}


def add_args(parser: argparse.ArgumentParser) -> None:
    """Register the options of ``undulate compare``."""
    parser.add_argument("--frames", type=int, default=40, help="frames per cycle (default 40)")
    parser.add_argument("--out", type=Path, default=Path("out/compare"), help="output folder")
    parser.add_argument("--triangles", type=int, default=50_000,
                        help="triangles of the built-in trout (default 50000, at most "
                        f"{MAX_TRIANGLES:,})")
    parser.add_argument("--no-plots", dest="plots", action="store_false",
                        help="skip the comparison figures")


def _paper_rows(table: str) -> list[str]:
    rows = []
    for name, vals in PAPER[table].items():
        cells = ["-" if v is None else f"{v:.2f}" for v in vals]
        rows.append(f"| {name} (paper) | " + " | ".join(cells) + " |")
    return rows


def _rows(summaries: dict) -> list[str]:
    keys = ("length_error", "volume_error", "area_deviation")
    rows = []
    for label, s in summaries.items():
        cells = []
        for k in keys:
            cells += [f"{s[f'{k}_mean_pct']:.3g}", f"{s[f'{k}_max_pct']:.3g}"]
        rows.append(f"| {label} | " + " | ".join(cells) + f" | {s['folds_max']} | "
                    f"{s['self_intersections_max']} |")
    return rows


def markdown_tables(fish: dict, human: dict) -> str:
    """The three tables as Markdown, undulate's rows above the paper's."""
    head = ("| method | length mean | length max | volume mean | volume max | surface mean | "
            "surface max | folds max | self-int. max |\n|---|---|---|---|---|---|---|---|---|")
    head_p = ("| paper | length mean | length max | volume mean | volume max | surface mean | "
              "surface max |\n|---|---|---|---|---|---|---|")
    rigid = {k: v for k, v in human.items() if k != "hybrid"}
    t4 = {"flexible fish (length-corrected)": fish["length-corrected"],
          "rigid swimmer (volume-corrected)": human["volume-corrected"]}
    if "hybrid" in human:
        t4["hybrid swimmer"] = human["hybrid"]
    parts = []
    for title, rows, paper in (
        ("Table 2 — fish (built-in trout), % of the prone value", fish, "table2"),
        ("Table 3 — rigid-chain swimmer (built-in), %", rigid, "table3"),
        ("Table 4 — flexible, rigid and hybrid, %", t4, "table4"),
    ):
        parts += [f"## {title}", "", head, *_rows(rows), "", head_p, *_paper_rows(paper), ""]
    return "\n".join(parts)


def run(args: argparse.Namespace) -> int:
    """Run every method on the built-in bodies and write the comparison."""
    triangles = check_count(args.triangles, key="--triangles", lo=MIN_TRIANGLES,
                            hi=MAX_TRIANGLES)
    frames = check_count(args.frames, key="--frames", hi=MAX_FRAMES)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results, summaries = {"fish": {}, "human": {}}, {"fish": {}, "human": {}}
    trout = trout_body(triangles=triangles)
    wave = trout_wave()
    deforms = {}
    for m in FISH_METHODS:
        d = fish_deformation(trout, wave, method=m)
        r = run_cycle(trout, d, frames=frames)
        results["fish"][m], summaries["fish"][m], deforms[("fish", m)] = r, r.summary(), d
    swimmer = swimmer_body()
    for m in HUMAN_METHODS:
        d = human_deformation(swimmer, validate({"body": {"kind": "human"}, "method": {"name": m}}))
        r = run_cycle(swimmer, d, frames=frames)
        results["human"][m], summaries["human"][m], deforms[("human", m)] = r, r.summary(), d
    text = markdown_tables(summaries["fish"], summaries["human"])
    atomic_write_bytes(out / "tables.md", (text + "\n").encode())
    atomic_write_bytes(out / "comparison.json", (json.dumps(
        {"summaries": summaries, "paper": PAPER}, indent=2, sort_keys=True,
        default=float) + "\n").encode())
    print(summary_table(summaries["fish"].values(), title="fish (built-in trout)"))
    print()
    print(summary_table(summaries["human"].values(), title="swimmer (built-in)"))
    if args.plots:
        marks_f = time_steps(deforms[("fish", "length-corrected")], trout)
        plot_error_curves(list(results["fish"].values()), out / "fish_errors.png",
                          marks=marks_f, title="trout: length, volume, surface")
        marks_h = time_steps(deforms[("human", "rigid")], swimmer)
        plot_error_curves(list(results["human"].values()), out / "human_errors.png",
                          quantities=("volume", "area"), marks=marks_h,
                          title="swimmer: volume and surface")
        if ("human", "hybrid") in deforms:
            steps = ("I", "II", "III", "IV")
            raw = backbone_curves(deforms[("human", "hybrid")], deforms[("human", "rigid")],
                                  [marks_h[k] for k in steps])
            curves = {model: {f"{k} t={marks_h[k]:.2f}": by_t[float(marks_h[k])]
                              for k in steps} for model, by_t in raw.items()}
            write_backbone_table(out / "backbones.csv", raw)
            plot_backbones(curves, out / "backbones.png", bend_axis=2)
    print(f"tables: {out / 'tables.md'}")
    return 0
