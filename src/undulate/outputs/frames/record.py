"""``summary.json`` as strict JSON, and the record a failed run leaves.

Python's :mod:`json` writes ``NaN`` and ``Infinity`` by default, which no other JSON
reader accepts; :func:`summary_json` writes them as ``null`` (and numpy scalars and
arrays as plain numbers and lists) and refuses anything else that is not JSON.
"""

from __future__ import annotations

import json
import math
import numbers

import numpy as np

__all__ = ["STATUSES", "failure_record", "json_safe", "summary_json"]

#: Values of ``summary["status"]``: how a run ended.
STATUSES = ("complete", "interrupted", "stopped", "failed")


def json_safe(value):
    """``value`` with non-finite floats as None, numpy values as Python ones, tuples as lists.

    Parameters
    ----------
    value : object
        Nested dicts, lists, tuples, numbers, strings, booleans, None, numpy scalars or arrays.

    Returns
    -------
    object
        The same structure made of JSON types only.
    """
    if isinstance(value, dict):
        return {str(k): json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_safe(value.tolist())
    if isinstance(value, np.generic):
        return json_safe(value.item())
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        v = float(value)
        return v if math.isfinite(v) else None
    return str(value)


def summary_json(summary: dict) -> bytes:
    """The bytes of ``summary.json``: strict JSON, sorted keys (equal runs give equal bytes).

    Parameters
    ----------
    summary : dict
        The run's summary.

    Returns
    -------
    bytes
        UTF-8 JSON with a final newline.
    """
    text = json.dumps(json_safe(summary), indent=2, sort_keys=True, allow_nan=False)
    return (text + "\n").encode("utf-8")


def failure_record(exc: BaseException, *, frames_written: int = 0, command: str = "") -> dict:
    """The summary of a run that failed after its output folder was created.

    Parameters
    ----------
    exc : BaseException
        The error that ended the run.
    frames_written : int
        Frames complete on disk.
    command : str
        The command line.

    Returns
    -------
    dict
        ``status`` ``"failed"``, ``error`` (the message), ``exit_code``,
        ``frames_written`` and ``command``.
    """
    return {"status": "failed", "error": str(exc), "exit_code": getattr(exc, "exit_code", 1),
            "frames_written": int(frames_written), "command": command}
