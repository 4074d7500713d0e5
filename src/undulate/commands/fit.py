"""``undulate fit kick|wave``: motions fitted to measurements (METHODS §8).

- ``undulate fit kick MARKERS.csv [--unit U] [--harmonics H|auto] --out kick.toml [--plot P]``:
  sagittal joint markers → every joint angle and the shoulder heave as a Fourier series
  (:mod:`undulate.motion.fit_kick`), written as a configuration that
  ``undulate human --config kick.toml`` runs on the built-in swimmer (whose prone
  segments the angles are measured against).
- ``undulate fit wave MIDLINES.csv [--unit U] [--harmonics H] --out wave.toml [--plot P]``:
  digitized midlines → the classic travelling wave and a tabulated ``f(X, t)``
  (:mod:`undulate.motion.fit_wave`), written as a configuration with its wave table that
  ``undulate fish --config wave.toml`` runs on the built-in fish at the data's length.

Both print the fit's figures (residual per joint, explained variance) and refuse bad data
(:class:`~undulate.errors.MotionError`, exit status 7).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path, output_named
from undulate.body.frame import parse_unit
from undulate.body.swimmer import swimmer_body
from undulate.deform.human.chain import prone_pivots
from undulate.errors import ConfigError, OutputError
from undulate.motion.fit_kick import (
    JOINTS,
    fit_kick,
    kick_config_text,
    plot_kick_fit,
    read_markers,
)
from undulate.motion.fit_wave import (
    Midlines,
    fit_wave,
    plot_wave_fit,
    read_midlines,
    wave_config_text,
)
from undulate.motion.fourier import write_wave_table


def add_args(parser: argparse.ArgumentParser) -> None:
    """Add ``kick`` and ``wave`` with their arguments to the ``undulate fit`` parser."""
    sub = parser.add_subparsers(dest="what", required=True)
    k = sub.add_parser("kick", help="fit the dolphin kick to sagittal joint markers")
    k.add_argument("markers", type=Path,
                   help="CSV: t and <marker>_x, <marker>_z for fingertip, shoulder, hip, knee, "
                        "ankle, toe (z up; empty cells for missing samples)")
    k.add_argument("--harmonics", default="auto",
                   help="harmonics per channel, a number or 'auto' (smallest BIC; default)")
    w = sub.add_parser("wave", help="fit the fish wave to digitized midlines")
    w.add_argument("midlines", type=Path,
                   help="CSV: t, node, x, y in the lab frame, nodes numbered nose to tail")
    w.add_argument("--harmonics", default="auto",
                   help="time harmonics of the tabulated wave, a number or 'auto' (BIC)")
    w.add_argument("--degree", default="auto",
                   help="Chebyshev degree in X of the tabulated wave, a number or 'auto' (BIC)")
    w.add_argument("--fix-point", type=float, default=0.2,
                   help="fix point as a fraction of the arc length from the nose (default 0.2)")
    w.add_argument("--envelope-degree", type=int, default=2,
                   help="degree of the classic amplitude envelope in X/L (default 2: (M1))")
    w.add_argument("--start", type=float, default=None, help="use frames from this time (s)")
    w.add_argument("--stop", type=float, default=None, help="use frames up to this time (s)")
    w.add_argument("--table", default=None,
                   help="file name of the wave table, next to --out (default <out>.table.csv)")
    for p in (k, w):
        p.add_argument("--unit", default="m",
                       help="positions' unit: m, cm, mm or metres per unit (default m)")
        p.add_argument("--frequency", type=float, default=None,
                       help="cycle frequency in Hz if known (default: estimated)")
        p.add_argument("--out", type=Path, required=True, help="configuration to write (.toml)")
        p.add_argument("--plot", type=Path, default=None, help="figure of data against fit (.png)")


def _count(text: str, what: str) -> int | None:
    if str(text).strip().lower() == "auto":
        return None
    try:
        n = int(text)
    except ValueError:
        raise ConfigError(f"--{what} {text!r}: give a whole number or 'auto'") from None
    if n < 1:
        raise ConfigError(f"--{what} {text!r}: must be at least 1")
    return n


def _unit(text) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return parse_unit(str(text), where="--unit")
    return parse_unit(value, where="--unit")


def _check_outputs(inputs, outputs) -> None:
    ins = {Path(p).resolve() for p in inputs}
    for o in outputs:
        if o is None:
            continue
        if Path(o).resolve() in ins:
            raise OutputError(f"{o}: would overwrite the input; choose another output name")
        if not Path(o).parent.is_dir():
            raise OutputError(f"{o}: the folder {Path(o).parent} does not exist; create it first")
    output_named(outputs[0], ".toml", "--out")
    if outputs[1] is not None:
        output_named(outputs[1], ".png", "--plot")


def _write_text(path: Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


def run(args: argparse.Namespace, *, stream=None) -> int:
    """Fit, print the figures, write the configuration (and the table and the plot).

    Parameters
    ----------
    args : argparse.Namespace
        Parsed arguments of :func:`add_args`.
    stream : file-like, optional
        Where to print (default standard output).

    Returns
    -------
    int
        0.

    Raises
    ------
    MotionError
        Bad data (the message names the file and the defect).
    ConfigError, OutputError
        Bad options or outputs.
    """
    out = sys.stdout if stream is None else stream
    return (_kick if args.what == "kick" else _wave)(args, out)


def _kick(args, out) -> int:
    _check_outputs([args.markers], [args.out, args.plot])
    H = _count(args.harmonics, "harmonics")
    markers = read_markers(args.markers, unit=_unit(args.unit))
    prone = prone_pivots(swimmer_body())
    fit = fit_kick(markers, prone=prone, harmonics="auto" if H is None else H,
                   frequency=args.frequency)
    r = fit.report()
    print(f"{args.markers}: {r['frames']} frames, {r['cycles']:.2f} cycles at "
          f"{r['frequency_hz']:.4g} Hz, swimming {r['swimming_velocity_m_s']:.3g} m/s", file=out)
    print(f"{'channel':<8} {'H':>2} {'residual':>10} {'first-last':>11}", file=out)
    for n in ("heave",) + JOINTS:
        unit, k = ("mm", 1e3) if n == "heave" else ("deg", 1.0)
        print(f"{n:<8} {fit.harmonics[n]:>2} {k * fit.residual[n]:>7.3f} {unit:<3}"
              f"{k * fit.mismatch[n]:>7.3f} {unit}", file=out)
    _write_text(args.out, kick_config_text(fit, source=Path(args.markers).name))
    print(f"wrote {args.out}", file=out)
    if args.plot is not None:
        plot_kick_fit(fit, args.plot)
        print(f"wrote {args.plot}", file=out)
    return 0


def _wave(args, out) -> int:
    table = Path(args.out).with_suffix(".table.csv") if args.table is None else \
        Path(args.out).parent / args.table
    _check_outputs([args.midlines], [args.out, args.plot, table])
    mid = read_midlines(args.midlines, unit=_unit(args.unit))
    keep = np.ones(mid.t.size, dtype=bool)
    if args.start is not None:
        keep &= mid.t >= args.start
    if args.stop is not None:
        keep &= mid.t <= args.stop
    mid = Midlines(t=mid.t[keep], nodes=mid.nodes, xy=mid.xy[keep], source=mid.source)
    fit = fit_wave(mid, fix_fraction=args.fix_point, harmonics=_count(args.harmonics, "harmonics"),
                   degree=_count(args.degree, "degree"), envelope_degree=args.envelope_degree,
                   frequency=args.frequency)
    r = fit.report()
    print(f"{args.midlines}: {r['frames']} frames ({r['frames_dropped']} dropped), "
          f"{r['cycles']:.2f} cycles at {r['frequency_hz']:.4g} Hz, L = {r['length_m']:.4g} m",
          file=out)
    print(f"classic  a = {r['a_per_m']:.4g} 1/m, b = {r['b']:.4g}, c = {r['c_per_m']:.4g} 1/m "
          f"(wavelength {r['wavelength_m']:.4g} m): explains {r['classic_explained']:.1%}, "
          f"RMS {1e3 * r['classic_rms_m']:.3g} mm", file=out)
    print(f"tabulated degree {r['tabulated_degree']} x {r['tabulated_harmonics']} harmonic(s): "
          f"explains {r['tabulated_explained']:.1%}, RMS {1e3 * r['tabulated_rms_m']:.3g} mm",
          file=out)
    print(f"first and last cycle differ by {1e3 * r['cycle_mismatch_m']:.3g} mm RMS; the fix "
          f"point sways {1e3 * r['fix_point_sway_m']:.3g} mm (not modelled)", file=out)
    write_wave_table(fit.tabulated, table)
    _write_text(args.out, wave_config_text(fit, table.name, source=Path(args.midlines).name))
    print(f"wrote {args.out} and {table}", file=out)
    if args.plot is not None:
        plot_wave_fit(fit, args.plot)
        print(f"wrote {args.plot}", file=out)
    return 0
