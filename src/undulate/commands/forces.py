"""``undulate forces CASE [--plot F]``: the force history of a flow case.

Reads ``postProcessing/forces`` (:func:`undulate.outputs.forces.read_forces`)
and prints the mean drag and lateral force over the last full cycle; with
``--plot`` it draws drag/thrust and the lateral force over time.  The
directions come from the case's ``undulate-case.json`` (written by
``undulate case``), else drag along +x and lateral along y.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from undulate.atomic import output_named
from undulate.outputs.forces import plot_forces, read_forces


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``undulate forces`` to ``parser``."""
    parser.add_argument("case", type=Path, help="OpenFOAM case folder")
    parser.add_argument("--plot", type=Path, help="write the force plot (PNG) here")


def run(args) -> int:
    """Print the force summary of ``args.case`` (and plot it); return 0."""
    if args.plot is not None:  # never a PNG over system/controlDict or the body's STL
        output_named(args.plot, ".png", "--plot")
    history = read_forces(args.case)
    info_path = Path(args.case) / "undulate-case.json"
    info = json.loads(info_path.read_text()) if info_path.is_file() else {}
    axis = int(info.get("flow_axis", 0))
    sign = int(info.get("flow_sign", 1))
    lateral = 3 - axis - int(info.get("lift_axis", 2 if axis != 2 else 1))
    f_hz = info.get("f_hz")
    drag = history.along(axis, sign)
    t = history.t
    window = t >= t[-1] - 1.0 / f_hz if f_hz else np.ones_like(t, dtype=bool)
    what = "over the last cycle" if f_hz and t[-1] - t[0] >= 1.0 / f_hz else "over the run"
    print(f"{args.case}: {len(t)} steps, t = {t[0]:g} … {t[-1]:g} s; {what}: mean drag "
          f"{drag[window].mean():.5g} N (thrust where negative), lateral force "
          f"{history.total[window, lateral].mean():.4g} N mean, "
          f"{np.abs(history.total[window, lateral]).max():.4g} N peak; last total force "
          f"({' '.join(f'{v:.6g}' for v in history.total[-1])}) N")
    if args.plot is not None:
        ramp = info.get("ramp_time")
        path = plot_forces(history, args.plot, flow_axis=axis, flow_sign=sign,
                           lateral_axis=lateral, f_hz=f_hz, ramp_time=ramp,
                           title=f"{info.get('patch', 'body')}: forces")
        print(f"force plot: {path}")
    return 0
