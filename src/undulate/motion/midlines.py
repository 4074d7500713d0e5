"""Digitized midlines of a swimming fish: read, checked and prepared for a wave fit.

Steps 1–4 of :func:`undulate.motion.fit_wave.fit_wave` (METHODS §2): the measurement
table read cell by cell (:func:`read_measurements`, shared with the kick's markers),
midlines as frames × nodes (:func:`read_midlines`); frames with missing ends dropped,
tracking jumps refused, the mean yaw removed, each frame parametrised by arc length
about the fix point (:func:`prepare_midlines`, giving :class:`WaveSamples`); the cycle
frequency, the periodicity of the data and the noise of the samples.
"""

from __future__ import annotations

import array
import csv
import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline

from undulate.errors import MotionError
from undulate.inputs import read_input_bytes
from undulate.motion.fourier import (
    TWO_PI,
    csv_number,
    difference_noise,
    dominant_frequency,
)

#: A frame is used if its nose and tail nodes and this fraction of all nodes are present.
MIN_NODE_FRACTION = 0.75
#: A step larger than this many median steps of the node (and than JUMP_SPACING node
#: spacings) is a tracking jump.  A smooth periodic path has steps within about 3
#: median steps (|sin| has max/median 1.4; a second harmonic doubles that).
JUMP_FACTOR = 6.0
#: ... and larger than this fraction of the mean node spacing (so jitter of a node that
#: hardly moves is not a jump).
JUMP_SPACING = 0.5
#: Farthest position from the lab origin (m) and latest time (s) of a measurement:
#: beyond the Earth's radius or 300 years a value is a unit slip or a corrupt export,
#: and its squares overflow.
MAX_POSITION = 1e7
MAX_TIME = 1e10
#: Most nodes per midline and largest node number (the most samples a wave is fitted
#: to is :data:`undulate.motion.fit_wave.MAX_SAMPLES`).
MAX_NODES = 1000
MAX_NODE_NUMBER = 999_999_999


@dataclass(frozen=True)
class Midlines:
    """Midlines as read: ``xy[k, i]`` is node ``i`` at time ``t[k]`` (m), NaN where missing.

    Attributes
    ----------
    t : ndarray, shape (F,)
        Times (s), increasing.
    nodes : ndarray of int, shape (N,)
        Node numbers, nose to tail.
    xy : ndarray, shape (F, N, 2)
        Lab-frame positions (m).
    source : str
        File name (for messages).
    """

    t: np.ndarray
    nodes: np.ndarray
    xy: np.ndarray
    source: str = "midlines"


def read_measurements(path, columns, *, what: str, expected: str, unit: float = 1.0,
                      positions=(), key=None) -> tuple[np.ndarray, np.ndarray]:
    """Read the numbers of ``columns`` from a measurement CSV (midlines, markers).

    The file must be a regular file of at most ``MAX_BYTES["measurements"]``
    (:mod:`undulate.inputs`), UTF-8 text (a byte-order mark is dropped), its columns
    separated by commas, with a header naming each of ``columns`` once (in any order;
    other columns are ignored).  A cell empty, ``nan`` or ``na`` is a missing sample.

    Parameters
    ----------
    path : str or Path
        CSV file.
    columns : sequence of str
        Header names (after ``key``) of the columns to read.
    what : str
        What the file holds (``"midlines"``), for messages.
    expected : str
        The header expected, in words, for messages.
    unit : float
        Metres per position unit.
    positions : sequence of str
        Columns holding positions: each value times ``unit`` must lie within
        :data:`MAX_POSITION` of the origin.  Column ``t`` (seconds) must lie within
        :data:`MAX_TIME`.
    key : callable, optional
        Maps a stripped header cell to its column name (default: lower case).

    Returns
    -------
    values : ndarray, shape (n, len(columns))
        The numbers, NaN where missing (positions not yet times ``unit``).
    lines : ndarray of int, shape (n,)
        The line of each row in the file.

    Raises
    ------
    MotionError
        Naming the file (and the line and column): not a regular text file, empty, columns
        separated by ``;`` or tabs, a column missing or given twice, a cell that is not a
        number, not finite or out of range, no rows.
    """
    path = Path(path)
    raw = read_input_bytes(path, what="measurements", error=MotionError,
                           hint=f"check the path of the {what}")
    if b"\x00" in raw:
        raise MotionError(f"{path}: not a text file (a NUL byte at byte {raw.index(0)}); save "
                          f"the {what} as CSV text")
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise MotionError(f"{path}: not a text file (byte {exc.start} is not UTF-8 text); save "
                          f"the {what} as CSV text (UTF-8)") from None
    key = key or str.lower
    reader = csv.reader(io.StringIO(text, newline=""))
    values, lines = array.array("d"), array.array("q")
    try:
        head = next(reader, None)
        if head is None:
            raise MotionError(f"{path}: empty file; expected a header {expected} and rows")
        keys = [key(h.strip()) for h in head]
        _check_header(path, head, keys, columns, expected)
        where = [keys.index(c) for c in columns]
        bounds = {c: (MAX_POSITION / unit, f"{{:.3g}} m from the origin (at {unit:g} m per "
                      f"unit); a position beyond {MAX_POSITION:g} m is not a measurement: "
                      "check the column and the unit (--unit)") for c in positions}
        bounds["t"] = (MAX_TIME, f"beyond {MAX_TIME:g} s; give the times in seconds")
        for row in reader:
            if not any(cell.strip() for cell in row):
                continue
            ln = reader.line_num
            for c, i in zip(columns, where, strict=True):
                cell = row[i].strip() if i < len(row) else ""
                values.append(_cell(path, ln, c, cell, bounds.get(c), unit))
            lines.append(ln)
    except csv.Error as exc:
        raise MotionError(f"{path}, line {reader.line_num}: not a CSV row ({exc}); save the "
                          f"{what} as plain CSV") from None
    if not lines:
        raise MotionError(f"{path}: no data rows; expected rows of numbers under the header "
                          f"{expected}")
    return np.frombuffer(values, dtype=np.float64).reshape(-1, len(columns)), \
        np.frombuffer(lines, dtype=np.int64)


def _check_header(path: Path, head: list, keys: list, columns, expected: str) -> None:
    """Every column named once; a header of one cell holding ``;`` or tabs named as such."""
    missing = [c for c in columns if c not in keys]
    if missing:
        if len(head) == 1:
            for sep, name in ((";", "';'"), ("\t", "tabs"), ("|", "'|'")):
                if sep in head[0]:
                    raise MotionError(
                        f"{path}: columns separated by {name}: save as comma-separated (',' "
                        f"between the columns, '.' as the decimal point); expected {expected}"
                    )
        shown = ",".join(head)
        raise MotionError(f"{path}: missing column(s) {', '.join(missing)} in the header "
                          f"{shown[:120]}{'…' if len(shown) > 120 else ''}; expected {expected}")
    for c in columns:
        at = [j + 1 for j, k in enumerate(keys) if k == c]
        if len(at) > 1:
            raise MotionError(f"{path}: column {c} is given {len(at)} times in the header "
                              f"(columns {', '.join(map(str, at))}); keep one")


def _cell(path: Path, ln: int, column: str, cell: str, bound, unit: float) -> float:
    """The number of one cell (NaN for a missing sample), checked finite and in range."""
    try:
        v = csv_number(cell)
    except ValueError:
        raise MotionError(f"{path}, line {ln}: {column} = {cell[:40]!r} is not a number; give "
                          "numbers ('.' as the decimal point), an empty cell for a missing "
                          "sample") from None
    if math.isinf(v):
        raise MotionError(f"{path}, line {ln}: {column} = {cell[:40]!r} is not finite; give a "
                          "number, or an empty cell for a missing sample")
    if bound is not None and abs(v) > bound[0]:
        size = abs(v) * unit if column != "t" else abs(v)
        raise MotionError(f"{path}, line {ln}: {column} = {cell[:40]!r} is "
                          + bound[1].format(size))
    return v


def read_midlines(path, *, unit: float = 1.0) -> Midlines:
    """Read a midline CSV with the header ``t, node, x, y`` (any column order).

    Parameters
    ----------
    path : str or Path
        CSV file (:func:`read_measurements`).
    unit : float
        Metres per position unit (e.g. 0.001 for mm).

    Returns
    -------
    Midlines

    Raises
    ------
    MotionError
        As :func:`read_measurements`; a row without its time or node, a node number that
        is not a whole number, a node listed twice in a frame, more than
        :data:`MAX_NODES` nodes, or times and nodes that do not form frames (each sample
        at its own time).
    """
    path = Path(path)
    a, lines = read_measurements(path, ("t", "node", "x", "y"), what="midlines",
                                 expected="t,node,x,y", unit=unit, positions=("x", "y"))
    bad = ~(np.isfinite(a[:, 0]) & np.isfinite(a[:, 1]))
    if bad.any():
        raise MotionError(f"{path}, line {lines[np.argmax(bad)]}: t and node must be given")
    frac = (a[:, 1] != np.round(a[:, 1])) | (np.abs(a[:, 1]) > MAX_NODE_NUMBER)
    if frac.any():
        k = int(np.argmax(frac))
        raise MotionError(f"{path}, line {lines[k]}: node = {a[k, 1]:g} is not a whole number "
                          "(of at most 9 digits); number the nodes 1, 2, … from nose to tail")
    times, ti = np.unique(a[:, 0], return_inverse=True)
    nodes, ni = np.unique(a[:, 1].astype(np.int64), return_inverse=True)
    if times.size * nodes.size > max(4 * len(a), 10_000):
        raise MotionError(
            f"{path}: {times.size:,} times × {nodes.size:,} nodes for {len(a):,} samples: most "
            "frames lack most nodes; give all the nodes of a frame at the same time t (one row "
            "per node and frame)"
        )
    if nodes.size > MAX_NODES:
        raise MotionError(f"{path}: {nodes.size:,} nodes per midline, at most {MAX_NODES:,}; "
                          "use every k-th node")
    xy = np.full((times.size, nodes.size, 2), np.nan)
    seen = np.zeros((times.size, nodes.size), dtype=bool)
    for r, (k, i) in enumerate(zip(ti, ni, strict=True)):
        if seen[k, i]:
            raise MotionError(f"{path}, line {lines[r]}: node {nodes[i]} appears twice at t = "
                              f"{times[k]:g}; keep one row per node and time")
        seen[k, i] = True
        xy[k, i] = a[r, 2:4] * unit
    return Midlines(t=times, nodes=nodes, xy=xy, source=str(path))


# --------------------------------------------------------------------- preparation
@dataclass(frozen=True)
class WaveSamples:
    """Midline samples in the model's frame (METHODS §2).

    Attributes
    ----------
    tau : ndarray, shape (F,)
        Times of the frames used (s).
    X, W : ndarray, shape (F, N)
        Axial coordinate from the fix point and lateral offset (m); NaN where missing.
    length : float
        Body length ``L`` (m), the median arc length of the frames.
    fix_fraction : float
        Arc-length fraction of the fix point from the nose.
    heading : float
        Angle of the mean nose → tail chord in the lab frame (rad).
    fix_path : ndarray, shape (F, 2)
        The fix point's lab position per frame (m) (its surge and sway are not modelled).
    dropped : int
        Frames left out (nose or tail missing, or too few nodes).
    length_spread : float
        ``(max − min)/L`` of the frame lengths.
    """

    tau: np.ndarray
    X: np.ndarray
    W: np.ndarray
    length: float
    fix_fraction: float
    heading: float
    fix_path: np.ndarray
    dropped: int
    length_spread: float


def prepare_midlines(mid: Midlines, *, fix_fraction: float = 0.2,
                     period: float | None = None) -> WaveSamples:
    """Steps 1–3 of the fit: drop bad frames, refuse jumps, remove yaw, fix point to 0.

    Parameters
    ----------
    mid : Midlines
        As read.
    fix_fraction : float
        Arc-length fraction of the fix point from the nose, in (0, 1).
    period : float, optional
        Cycle period (s).  The heading is the mean angle of the nose → tail chord; with
        the period it is the constant of a fit of that angle by a constant and three
        harmonics (a plain mean over a part cycle is tilted by the tail's excursion).

    Returns
    -------
    WaveSamples

    Raises
    ------
    MotionError
        Too few nodes or frames, a node that jumps.
    """
    if not 0.0 < fix_fraction < 1.0:
        raise MotionError(f"fix point fraction {fix_fraction!r}: must be in (0, 1)")
    tau, P, ok, heading, curves, lengths, dropped = _frame_curves(mid, period)
    R = _rotation(heading)
    L = float(np.median(lengths))
    X = np.full(P.shape[:2], np.nan)
    W = np.full(P.shape[:2], np.nan)
    fix_path = np.empty((len(tau), 2))
    for k, (sp, sc, s_nodes, okk) in enumerate(curves):
        pf = sp(np.interp(fix_fraction * lengths[k], s_nodes, sc))  # the fix point
        q = P[k, okk]
        X[k, okk] = q[:, 0] - pf[0]
        W[k, okk] = q[:, 1] - pf[1]
        fix_path[k] = R.T @ pf
    return WaveSamples(tau=tau, X=X, W=W, length=L, fix_fraction=float(fix_fraction),
                       heading=heading, fix_path=fix_path, dropped=dropped,
                       length_spread=float(np.ptp(lengths) / L))


def _rotation(heading: float) -> np.ndarray:
    """Lab → body axes: the rotation by ``−heading``."""
    c, s = math.cos(heading), math.sin(heading)
    return np.array([[c, s], [-s, c]])


def _frame_curves(mid: Midlines, period: float | None):
    """Steps 1–2 and the arc-length splines: the frames used, in body axes.

    Returns
    -------
    tau : ndarray (F,)
    P : ndarray (F, N, 2)
        Node positions in body axes (lab turned by ``−heading``), m.
    ok : ndarray of bool (F, N)
    heading : float
    curves : list of (CubicSpline, ndarray, ndarray, ndarray)
        Per frame the spline over the chord parameter, the nodes' chord parameters, their
        arc lengths and the mask of nodes present.
    lengths : ndarray (F,)
        Arc length of each frame (m).
    dropped : int
    """
    src = mid.source
    F, N, _ = mid.xy.shape
    if N < 5:
        raise MotionError(f"{src}: {N} node(s) per midline; need at least 5 from nose to tail")
    ok = np.all(np.isfinite(mid.xy), axis=2)
    use = ok[:, 0] & ok[:, -1] & (ok.sum(axis=1) >= MIN_NODE_FRACTION * N)
    dropped = int(F - use.sum())
    if use.sum() < 8:
        raise MotionError(f"{src}: only {int(use.sum())} frame(s) have the nose, the tail and "
                          f"{MIN_NODE_FRACTION:.0%} of the nodes; need at least 8")
    tau = mid.t[use]
    xy = mid.xy[use]
    ok = ok[use]
    _check_jumps(src, tau, xy, mid.nodes)
    chord = xy[:, -1] - xy[:, 0]
    ang = np.unwrap(np.arctan2(chord[:, 1], chord[:, 0]))
    if period is None:
        heading = float(np.mean(ang))
    else:
        # Mean of a fit mean + 3 harmonics at the cycle frequency: unbiased over any
        # stretch of the record, where a plain mean over a part cycle is tilted.
        om = TWO_PI / period
        A = np.stack([np.ones_like(tau)] + [f(h * om * (tau - tau[0])) for h in (1, 2, 3)
                                            for f in (np.cos, np.sin)], axis=1)
        heading = float(np.linalg.lstsq(A, ang, rcond=None)[0][0])
    P = xy @ _rotation(heading).T
    lengths = np.empty(len(tau))
    curves = []
    g, wg = np.polynomial.legendre.leggauss(8)
    for k in range(len(tau)):
        q = P[k, ok[k]]
        d = np.linalg.norm(np.diff(q, axis=0), axis=1)
        if np.any(d <= 0):
            raise MotionError(f"{src}: two nodes coincide at t = {tau[k]:g} s; remove the "
                              f"duplicate")
        sc = np.concatenate([[0.0], np.cumsum(d)])
        sp = CubicSpline(sc, q, axis=0)
        # Arc length of the spline itself (Gauss–Legendre, 8 points per chord).
        mids = 0.5 * (sc[:-1] + sc[1:])[:, None] + 0.5 * d[:, None] * g
        speed = np.linalg.norm(sp(mids, 1), axis=2)
        s_nodes = np.concatenate([[0.0], np.cumsum(0.5 * d * (speed @ wg))])
        lengths[k] = s_nodes[-1]
        curves.append((sp, sc, s_nodes, ok[k]))
    return tau, P, ok, heading, curves, lengths, dropped


#: Fix-point fractions searched by :func:`least_sway_fraction` (then refined).
SWAY_FRACTIONS = np.linspace(0.02, 0.6, 59)


def least_sway_fraction(mid: Midlines, *, period: float | None = None) -> float:
    """The arc-length fraction from the nose whose point sways least across the heading.

    The model holds its fix point still (METHODS §2): the measured sway of that point is
    left out of the fitted motion.  The point of least sway (the pivot of the body's
    recoil; about 0.2 L in carangiform swimmers) leaves out the least; on midlines of a
    model wave it is the wave's own fix point.

    Parameters
    ----------
    mid : Midlines
    period : float, optional
        Cycle period (s), for the heading (:func:`prepare_midlines`).

    Returns
    -------
    float
        The fraction in ``[0.02, 0.6]`` of smallest RMS lateral excursion about a
        straight path (a line in time, the mean swimming), refined by a parabola through
        the best of :data:`SWAY_FRACTIONS` and its neighbours.
    """
    tau, P, ok, heading, curves, lengths, _ = _frame_curves(mid, period)
    lat = np.empty((len(tau), SWAY_FRACTIONS.size))
    for k, (sp, sc, s_nodes, _) in enumerate(curves):
        lat[k] = sp(np.interp(SWAY_FRACTIONS * lengths[k], s_nodes, sc))[:, 1]
    A = np.stack([np.ones_like(tau), tau], axis=1)
    rel = lat - A @ np.linalg.lstsq(A, lat, rcond=None)[0]
    rms = np.sqrt(np.mean(rel**2, axis=0))
    i = int(np.clip(np.argmin(rms), 1, rms.size - 2))
    a, b, c = rms[i - 1], rms[i], rms[i + 1]
    den = a - 2.0 * b + c
    shift = 0.5 * (a - c) / den if den > 0 else 0.0
    h = float(SWAY_FRACTIONS[1] - SWAY_FRACTIONS[0])
    return float(np.clip(SWAY_FRACTIONS[i] + float(np.clip(shift, -1.0, 1.0)) * h,
                         SWAY_FRACTIONS[0], SWAY_FRACTIONS[-1]))


def _check_jumps(src: str, tau: np.ndarray, xy: np.ndarray, nodes: np.ndarray) -> None:
    """Refuse a node whose step between frames is far above its usual step."""
    spacing = np.nanmedian(np.linalg.norm(np.diff(xy, axis=1), axis=2))
    # Remove the mean swimming velocity (least-squares line of the centroid) first.
    cen = np.nanmean(xy, axis=1)
    A = np.stack([np.ones_like(tau), tau], axis=1)
    coef, *_ = np.linalg.lstsq(A, cen, rcond=None)
    rel = xy - (A @ coef)[:, None, :]
    step = np.linalg.norm(np.diff(rel, axis=0), axis=2)  # (F-1, N)
    med = np.nanmedian(step, axis=0)
    bad = (step > JUMP_FACTOR * med) & (step > JUMP_SPACING * spacing)
    if np.any(bad):
        k, i = np.argwhere(bad)[0]
        raise MotionError(
            f"{src}: node {nodes[i]} jumps by {step[k, i]:.4g} m between t = {tau[k]:g} and "
            f"{tau[k + 1]:g} s ({step[k, i] / med[i]:.1f} times its median step of "
            f"{med[i]:.3g} m); fix or blank that sample"
        )


# ---------------------------------------------------------------------- frequency
def estimate_frequency(tau: np.ndarray, W: np.ndarray) -> float:
    """Dominant frequency (Hz) of the lateral offsets ``W`` (F, N) (:func:`dominant_frequency`)."""
    return dominant_frequency(tau, W)


def cycle_mismatch(tau: np.ndarray, W: np.ndarray, freq: float) -> tuple[float, float]:
    """RMS difference (m) between the first and the last cycle, and the RMS of ``W``.

    The last cycle's samples are interpolated (linearly in time, per node) at the first
    cycle's phases.
    """
    T = 1.0 / freq
    first = tau <= tau[0] + T
    last = tau >= tau[-1] - T
    shift = (tau[-1] - T) - tau[0]
    shift -= math.floor(shift / T) * T  # phase offset of the last cycle's start
    tl = tau[last]
    diffs = []
    for i in range(W.shape[1]):
        mk = last & np.isfinite(W[:, i])
        mf = first & np.isfinite(W[:, i])
        if mk.sum() < 2 or mf.sum() < 1:
            continue
        # time in the last cycle with the same phase as each first-cycle sample
        tq = tau[mf] - tau[0] + (tau[-1] - T) - shift
        tq = np.where(tq < tl[0], tq + T, tq)
        inside = (tq >= tau[mk][0]) & (tq <= tau[mk][-1])
        wl = np.interp(tq[inside], tau[mk], W[mk, i])
        diffs.append(W[mf, i][inside] - wl)
    d = np.concatenate(diffs) if diffs else np.zeros(1)
    return float(np.sqrt(np.mean(d**2))), float(np.sqrt(np.nanmean(W**2)))


def sample_noise(W: np.ndarray) -> float:
    """Noise of the lateral offsets from fourth differences in time (:func:`difference_noise`)."""
    return difference_noise(W)


# ------------------------------------------------------------------------ classic
