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
import math
import sys
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path
from undulate.body.frame import parse_unit
from undulate.body.swimmer import swimmer_body
from undulate.deform.human.chain import prone_pivots
from undulate.errors import ConfigError, MotionError, OutputError
from undulate.inputs import check_output_file
from undulate.limits import MAX_FREQUENCY
from undulate.motion.fit_kick import (
    JOINTS,
    fit_kick,
    kick_config_text,
    kick_fit_curves,
    read_markers,
)
from undulate.motion.fit_wave import (
    DEGREES,
    fit_wave,
    wave_config_text,
    wave_fit_curves,
)
from undulate.motion.fourier import write_wave_table
from undulate.motion.midlines import Midlines, read_midlines
from undulate.outputs.figures.fits import plot_kick_fit, plot_wave_fit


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
    w.add_argument("--fix-point", default="auto",
                   help="fix point as a fraction of the arc length from the nose, or 'auto' "
                        "(default: the point that sways least)")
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


#: Highest degree of the classic wave's amplitude envelope (``--envelope-degree``).
MAX_ENVELOPE_DEGREE = 8


def _count(text: str, what: str, hi: int | None = None) -> int | None:
    if str(text).strip().lower() == "auto":
        return None
    try:
        n = int(text)
    except ValueError:
        raise ConfigError(f"--{what} {text!r}: give a whole number or 'auto'") from None
    if n < 1:
        raise ConfigError(f"--{what} {text!r}: must be at least 1")
    if hi is not None and n > hi:
        raise ConfigError(f"--{what} {text!r}: at most {hi}")
    return n


def _unit(text) -> float:
    try:
        value = float(text)
    except (TypeError, ValueError):
        return parse_unit(str(text), where="--unit")
    return parse_unit(value, where="--unit")


def _check_options(args) -> None:
    """The numbers of the options, before any file is read."""
    f = args.frequency
    if f is not None and not (math.isfinite(f) and 0.0 < f <= MAX_FREQUENCY):
        raise ConfigError(f"--frequency {f:g}: give the cycle frequency in Hz, above 0 and at "
                          f"most {MAX_FREQUENCY:g}, or leave it out to have it estimated")
    if args.what != "wave":
        return
    for name in ("start", "stop"):
        v = getattr(args, name)
        if v is not None and not math.isfinite(v):
            raise ConfigError(f"--{name} {v:g}: give a time in seconds")
    _fix_point(args.fix_point)
    if not 1 <= args.envelope_degree <= MAX_ENVELOPE_DEGREE:
        raise ConfigError(f"--envelope-degree {args.envelope_degree}: give a degree from 1 to "
                          f"{MAX_ENVELOPE_DEGREE} (2 is the (M1) form)")


def _fix_point(text) -> float | None:
    """``--fix-point``: a fraction in (0, 1), or None for ``auto``."""
    if str(text).strip().lower() == "auto":
        return None
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0.0 < value < 1.0:
        raise ConfigError(f"--fix-point {text}: give the fix point's fraction of the length "
                          "from the nose, between 0 and 1, or 'auto' (the point that sways "
                          "least; the default)")
    return value


def table_path(out: Path, table: str | None) -> Path:
    """The wave table's path: ``--table`` beside ``--out`` (default ``<out>.table.csv``).

    The configuration names the table by its file name, relative to its own folder, so a
    table elsewhere would not be found: ``--table`` must be a plain file name.

    Parameters
    ----------
    out : Path
        The configuration (``--out``).
    table : str or None
        ``--table`` as given.

    Returns
    -------
    Path

    Raises
    ------
    OutputError
        ``table`` names a folder too (``../x.csv``, ``tables/x.csv``, an absolute path), or
        the name is not UTF-8 text.
    """
    if table is None:
        path = Path(out).with_suffix(".table.csv")
    else:
        name = Path(table)
        if len(name.parts) != 1 or name.name in ("", ".", ".."):
            raise OutputError(
                f"--table {table}: the wave table is written beside --out (in "
                f"{Path(out).parent}) and the configuration names it by its file name; give a "
                f"plain file name such as {name.name or 'wave.table.csv'}"
            )
        path = Path(out).parent / name
    try:
        path.name.encode("utf-8")
    except UnicodeEncodeError:
        raise OutputError(f"{path.name.encode('utf-8', 'backslashreplace').decode()}: the "
                          "wave table's name is not UTF-8 text, which the configuration "
                          "cannot name; give --table a plain name") from None
    return path


def _check_outputs(inputs, outputs) -> None:
    """Every output checked (:func:`undulate.inputs.check_output_file`) and all different."""
    seen = set()
    for path, suffix, option in outputs:
        if path is None:
            continue
        check_output_file(path, suffix=suffix, option=option, inputs=inputs)
        key = Path(path).resolve()
        if key in seen:
            raise OutputError(f"{path}: {option} names a file written already by another "
                              "option; choose another name")
        seen.add(key)


def _warn(lines) -> None:
    """Each plausibility warning of a fit as one line on standard error."""
    for line in lines:
        print(f"undulate: warning: {line}", file=sys.stderr)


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
    _check_options(args)
    _check_outputs([args.markers], [(args.out, ".toml", "--out"),
                                    (args.plot, ".png", "--plot")])
    H = _count(args.harmonics, "harmonics")
    unit = _unit(args.unit)
    markers = read_markers(args.markers, unit=unit)
    prone = prone_pivots(swimmer_body())
    fit = fit_kick(markers, prone=prone, harmonics="auto" if H is None else H,
                   frequency=args.frequency, unit=unit)
    _warn(fit.warnings)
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
        plot_kick_fit(kick_fit_curves(fit), args.plot)
        print(f"wrote {args.plot}", file=out)
    return 0


def _wave(args, out) -> int:
    _check_options(args)
    table = table_path(args.out, args.table)
    _check_outputs([args.midlines], [(args.out, ".toml", "--out"), (table, ".csv", "--table"),
                                     (args.plot, ".png", "--plot")])
    harmonics = _count(args.harmonics, "harmonics")
    degree = _count(args.degree, "degree", hi=max(DEGREES))
    unit = _unit(args.unit)
    mid = read_midlines(args.midlines, unit=unit)
    keep = np.ones(mid.t.size, dtype=bool)
    if args.start is not None:
        keep &= mid.t >= args.start
    if args.stop is not None:
        keep &= mid.t <= args.stop
    if keep.sum() < min(8, mid.t.size):
        window = " ".join(f"--{n} {getattr(args, n):g}" for n in ("start", "stop")
                          if getattr(args, n) is not None)
        raise MotionError(f"{args.midlines}: {window} keeps {int(keep.sum())} of the "
                          f"{mid.t.size} frames (the data span t = {mid.t[0]:g} … "
                          f"{mid.t[-1]:g} s); choose a window inside it")
    mid = Midlines(t=mid.t[keep], nodes=mid.nodes, xy=mid.xy[keep], source=mid.source)
    fit = fit_wave(mid, fix_fraction=_fix_point(args.fix_point), harmonics=harmonics, degree=degree,
                   envelope_degree=args.envelope_degree, frequency=args.frequency, unit=unit)
    _warn(fit.warnings)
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
          f"point ({r['fix_fraction']:.3g} L from the nose"
          f"{', the least swaying' if _fix_point(args.fix_point) is None else ''}) sways "
          f"{1e3 * r['fix_point_sway_m']:.3g} mm (not modelled)", file=out)
    sd = r["sd"]
    print(f"uncertainty (1 standard error): frequency ± {sd['frequency_hz']:.2g} Hz, c ± "
          f"{sd['c_per_m']:.2g} 1/m; tabulated f ± {1e3 * sd['tabulated_frame_max_m']:.2g} mm "
          "at most", file=out)
    write_wave_table(fit.tabulated, table)
    _write_text(args.out, wave_config_text(fit, table.name, source=Path(args.midlines).name))
    print(f"wrote {args.out} and {table}", file=out)
    if args.plot is not None:
        plot_wave_fit(wave_fit_curves(fit), args.plot)
        print(f"wrote {args.plot}", file=out)
    return 0
