"""Run reports: ``metrics.csv``, ``summary.json`` and the cycle table (paper Tables 2–4)."""

from __future__ import annotations

import io
from collections.abc import Iterable
from pathlib import Path

from undulate.atomic import atomic_write_bytes
from undulate.cycle import CycleResult
from undulate.measure.metrics import METRIC_COLUMNS
from undulate.outputs.frames.record import summary_json

#: Rows of the cycle table: (label, summary key prefix).
TABLE_ROWS = (
    ("length error", "length_error"),
    ("volume error", "volume_error"),
    ("surface deviation", "area_deviation"),
)


def metrics_csv(result: CycleResult) -> str:
    """Per-frame metrics as CSV text, header :data:`~undulate.measure.metrics.METRIC_COLUMNS`."""
    buf = io.StringIO()
    buf.write(",".join(METRIC_COLUMNS) + "\n")
    for m in result.metrics:
        buf.write(",".join(_fmt(v) for v in m.row()) + "\n")
    return buf.getvalue()


def _fmt(v) -> str:
    if isinstance(v, int):
        return str(v)
    return repr(float(v))


def write_metrics(path: Path, result: CycleResult) -> None:
    """Write ``metrics.csv`` atomically."""
    atomic_write_bytes(path, metrics_csv(result).encode())


def write_summary(path: Path, summary: dict) -> None:
    """Write ``summary.json`` atomically as strict JSON (non-finite numbers as ``null``).

    Keys are sorted, so equal runs give equal bytes
    (:func:`undulate.outputs.frames.record.summary_json`).
    """
    atomic_write_bytes(path, summary_json(summary))


def summary_table(summaries: Iterable[dict], *, title: str = "") -> str:
    """Format summaries as the paper's tables: mean and max of |error| in % per method.

    Parameters
    ----------
    summaries : iterable of dict
        :meth:`CycleResult.summary` dictionaries, one row each.
    title : str
        A line printed above the table.

    Returns
    -------
    str
        A plain-text table.
    """
    head = ["method"]
    for label, _ in TABLE_ROWS:
        head += [f"{label} mean", f"{label} max"]
    head += ["folds max", "self-int. added max"]
    rows = []
    for s in summaries:
        row = [f"{s['method']} [%]"]
        for _, key in TABLE_ROWS:
            row += [_pct(s[f"{key}_mean_pct"]), _pct(s[f"{key}_max_pct"])]
        si = (s.get("self_intersections_added_max", s["self_intersections_max"])
              if s.get("self_intersections_checked_frames") else "-")
        row += [str(s["folds_max"]), str(si)]
        rows.append(row)
    widths = [max(len(r[i]) for r in [head, *rows]) for i in range(len(head))]
    lines = [title] if title else []
    for r in [head, *rows]:
        cells = zip(r, widths, strict=True)
        lines.append("  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(cells)))
    return "\n".join(lines)


def _pct(x: float) -> str:
    """A percentage for the cycle table with at least two significant digits."""
    if x == 0:
        return "0"
    if abs(x) < 0.005:
        return f"{x:.1e}"
    if abs(x) < 0.1:  # 0.0067 stays 0.0067, not 0.01
        return f"{x:.2g}"
    return f"{x:.2f}"
