"""The forces on the body from an OpenFOAM run, read from ``postProcessing/forces``.

OpenFOAM v1912's ``forces`` function object writes
``postProcessing/forces/<start time>/force.dat``: comment lines starting with
``#``, then one line per time step ``t (Fx Fy Fz) (Fpx Fpy Fpz) (Fvx Fvy Fvz)``
(total, pressure and viscous force in N when ``rho rhoInf`` is given).  A run
that was restarted writes a new ``<start time>`` folder; the later folder wins
where the times overlap.

A running case can be read: the file is read as far as it was written when it was
opened, and a last line the solver has not finished (no line end, and not a whole
row) is left out with a note.  Every value must be a finite number, every force at
most :data:`MAX_FORCE` in magnitude and the times of a file must increase; a row that
breaks a rule is refused with its file, line and value (a diverged solution writes
``nan`` or huge numbers).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from undulate.errors import OutputError
from undulate.inputs import path_kind, read_input_bytes

__all__ = ["COLUMNS", "MAX_FORCE", "PERIODIC_CHANGE", "CycleForces", "ForceHistory", "cycle_forces",
           "read_forces", "window_mean"]

#: Names of the ten numbers of a row, in the file's order.
COLUMNS = ("time", "total_x", "total_y", "total_z", "pressure_x", "pressure_y", "pressure_z",
           "viscous_x", "viscous_y", "viscous_z")
#: Largest force (N) taken as a solver's result: a body of 100 m (the longest undulate
#: makes) at 100 m/s in water has a drag of the order of 1e10 N.  Beyond it the
#: solution has diverged, and means of such values could overflow.
MAX_FORCE = 1e12
#: What may end a file that is still being written: a row cut short.
_PREFIX = re.compile(r"[-+0-9.eE]*")
_FIX = "the solution diverged there: look at the solver's log and run the case again"


@dataclass(frozen=True)
class ForceHistory:
    """Forces on the body over time.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Times (s), increasing.
    total, pressure, viscous : ndarray, shape (n, 3)
        Force (N) in the case's axes.
    notes : tuple of str
        What was left out (a last line the solver is still writing).
    """

    t: np.ndarray
    total: np.ndarray
    pressure: np.ndarray
    viscous: np.ndarray
    notes: tuple = ()

    def along(self, axis: int, sign: int = 1) -> np.ndarray:
        """The total force along a case axis (N)."""
        return sign * self.total[:, axis]


def _row(path: Path, no: int, line: str) -> list[float]:
    """The ten numbers of a data line, or an error naming the file, the line and the value."""
    values = line.replace("(", " ").replace(")", " ").split()
    try:
        numbers = [float(v) for v in values]
    except ValueError:
        raise OutputError(
            f"{path}: line {no}: not a row of numbers: {line[:60]!r}; expected 'time (Fx Fy "
            "Fz) (Fpx Fpy Fpz) (Fvx Fvy Fvz)' as OpenFOAM's forces function object writes it"
        ) from None
    if len(numbers) < len(COLUMNS):
        raise OutputError(f"{path}: line {no}: {len(numbers)} numbers, expected the time and "
                          "total, pressure and viscous forces (10)")
    for j, (name, x) in enumerate(zip(COLUMNS, numbers, strict=False)):
        if not math.isfinite(x):
            raise OutputError(f"{path}: line {no}: {name} = {values[j]} is not a finite "
                              f"number; {_FIX}")
        if j > 0 and abs(x) > MAX_FORCE:
            raise OutputError(f"{path}: line {no}: {name} = {values[j]} N is not a plausible "
                              f"force (more than {MAX_FORCE:g} N); {_FIX}")
    return numbers[:len(COLUMNS)]


def _unfinished(line: str) -> bool:
    """Whether ``line`` (a file's last, without its line end) is a row cut short."""
    values = line.replace("(", " ").replace(")", " ").split()
    if len(values) > len(COLUMNS) or not all(_PREFIX.fullmatch(v) for v in values):
        return False
    whole = len(values) == len(COLUMNS) and line.count("(") == line.count(")")
    return not whole


def _parse(path: Path) -> tuple[np.ndarray, list[str]]:
    """The rows (n, 10) of one ``force.dat``, and the notes of what was left out."""
    kind = path_kind(path)
    if kind != "a regular file":
        raise OutputError(f"{path}: is {kind}, not a regular file; the solver writes its "
                          "forces to a file: remove this one and run the solver again")
    raw = read_input_bytes(path, what="forces", error=OutputError, growing=True)
    lines = raw.decode("utf-8", errors="replace").split("\n")
    last = lines.pop()  # after the last line end: "" in a complete file
    notes = []
    if last.strip() and not last.lstrip().startswith("#"):
        if _unfinished(last.strip()):
            notes.append(f"{path}: line {len(lines) + 1} is incomplete (the solver is still "
                         "writing it) and was left out")
        else:
            lines.append(last)
    table = np.empty((len(lines), len(COLUMNS)))
    n, prev = 0, None
    for no, line in enumerate(lines, 1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        row = _row(path, no, line)
        if prev is not None and not row[0] > prev[0]:
            raise OutputError(
                f"{path}: line {no}: time {row[0]:g} s is not after {prev[0]:g} s (line "
                f"{prev[1]}); the rows of one run go forward in time: remove the rows of an "
                "earlier run (a restarted run writes its own <time> folder)"
            )
        table[n] = row
        n, prev = n + 1, (row[0], no)
    return table[:n], notes


def _force_files(root: Path) -> list[tuple[float, Path]]:
    """``(start time, root/<time>/force.dat)`` of every time folder, in time order."""
    starts = []
    for p in root.iterdir() if root.is_dir() else ():
        try:
            start = float(p.name)
        except ValueError:
            continue
        f = p / "force.dat"
        if math.isfinite(start) and os.path.lexists(f):
            starts.append((start, f))
    return sorted(starts)


def read_forces(case_dir: str | os.PathLike[str], name: str = "forces") -> ForceHistory:
    """Read the force history of a case.

    Parameters
    ----------
    case_dir : str or os.PathLike
        The OpenFOAM case folder.
    name : str
        Name of the ``forces`` function object (default ``forces``).

    Returns
    -------
    ForceHistory

    Raises
    ------
    OutputError
        If the case folder does not exist, there is no
        ``postProcessing/<name>/<time>/force.dat`` (the solver has not run yet) or no
        time step in it yet, or a file is not a regular file, too large or malformed:
        not numbers, a non-finite or implausible value, times not increasing.
    """
    case = Path(case_dir)
    kind = path_kind(case)
    if kind == "missing":
        raise OutputError(f"{case}: no such folder; give the folder of the OpenFOAM case "
                          "(the --out of undulate case)")
    if kind != "a folder":
        raise OutputError(f"{case}: is {kind}, not a case folder; give the folder of the "
                          "OpenFOAM case (the --out of undulate case)")
    root = case / "postProcessing" / name
    files = _force_files(root)
    if not files:
        raise OutputError(f"no {str(root)}/<time>/force.dat: run the solver first (./Allrun)")
    table = np.zeros((0, len(COLUMNS)))
    notes: list[str] = []
    for start, f in files:
        rows, more = _parse(f)
        notes += more
        cut = min(start, rows[0, 0]) if len(rows) else start
        table = np.vstack([table[table[:, 0] < cut], rows])
    if not len(table):
        raise OutputError(f"{files[-1][1]}: no time steps yet (comments only); wait for the "
                          "solver's first time step, or run the solver (./Allrun)")
    return ForceHistory(t=table[:, 0], total=table[:, 1:4], pressure=table[:, 4:7],
                        viscous=table[:, 7:10], notes=tuple(notes))


#: Cycle-to-cycle change below which the forces are called periodic: the change of the
#: mean drag and of the lateral amplitude from one cycle to the next, as a fraction of the
#: cycle's peak force (the larger of the peak drag and the peak lateral force).
PERIODIC_CHANGE = 0.01


@dataclass(frozen=True)
class CycleForces:
    """The forces of one cycle.

    Attributes
    ----------
    start, end : float
        The cycle's times (s).
    steps : int
        Rows of the force file in ``(start, end]``.
    drag_mean, drag_amplitude : float
        Time mean of the drag (N; thrust where negative) and half its range.
    lateral_mean, lateral_amplitude : float
        The same of the lateral force (N).
    change : float or None
        The larger of ``|Δ drag_mean|`` and ``|Δ lateral_amplitude|`` from the cycle
        before, as a fraction of this cycle's peak force; None for the first.
    """

    start: float
    end: float
    steps: int
    drag_mean: float
    drag_amplitude: float
    lateral_mean: float
    lateral_amplitude: float
    change: float | None


def window_mean(t: np.ndarray, y: np.ndarray, a: float, b: float) -> float:
    """Time mean of a sampled signal over ``[a, b]`` by the trapezoidal rule.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Increasing times (s), covering ``[a, b]``.
    y : ndarray, shape (n,)
        The signal at ``t``.
    a, b : float
        The window, ``a < b``; its ends are interpolated linearly.

    Returns
    -------
    float
        ``∫_a^b y dt / (b − a)``.
    """
    inside = (t > a) & (t < b)
    tt = np.concatenate([[a], t[inside], [b]])
    yy = np.concatenate([[np.interp(a, t, y)], y[inside], [np.interp(b, t, y)]])
    return float(np.sum(0.5 * (yy[1:] + yy[:-1]) * np.diff(tt)) / (b - a))


def cycle_forces(t: np.ndarray, drag: np.ndarray, lateral: np.ndarray, *, f_hz: float,
                 start: float) -> tuple[CycleForces, ...]:
    """Mean and amplitude of drag and lateral force in each whole cycle after ``start``.

    Parameters
    ----------
    t : ndarray, shape (n,)
        Increasing times (s).
    drag, lateral : ndarray, shape (n,)
        Drag (N, along the flow) and lateral force (N) at ``t``.
    f_hz : float
        Cycle frequency (Hz): the cycles are ``[start + k/f, start + (k+1)/f]``.
    start : float
        Time the first cycle starts (s), e.g. the end of the ramp.

    Returns
    -------
    tuple of CycleForces
        The whole cycles inside ``[max(start, t[0]), t[-1]]``, first to last (a cycle
        whose end is within 1e-9 of a period of the last row counts as whole).
    """
    period = 1.0 / f_hz
    first = start + period * max(0, math.ceil((t[0] - start) / period - 1e-9))
    n = int(math.floor((t[-1] - first) / period + 1e-9)) if t[-1] > first else 0
    out: list[CycleForces] = []
    for k in range(n):
        a, b = first + k * period, min(first + (k + 1) * period, t[-1])
        sel = (t >= a - 1e-12 * period) & (t <= b + 1e-12 * period)
        d, q = drag[sel], lateral[sel]
        peak = max(np.abs(d).max(), np.abs(q).max()) if sel.any() else 0.0
        cyc = CycleForces(start=a, end=b, steps=int(((t > a) & (t <= b + 1e-12)).sum()),
                          drag_mean=window_mean(t, drag, a, b),
                          drag_amplitude=0.5 * float(np.ptp(d)) if sel.any() else 0.0,
                          lateral_mean=window_mean(t, lateral, a, b),
                          lateral_amplitude=0.5 * float(np.ptp(q)) if sel.any() else 0.0,
                          change=None)
        if out and peak > 0:
            prev = out[-1]
            delta = max(abs(cyc.drag_mean - prev.drag_mean),
                        abs(cyc.lateral_amplitude - prev.lateral_amplitude))
            cyc = replace(cyc, change=float(delta / peak))
        out.append(cyc)
    return tuple(out)
