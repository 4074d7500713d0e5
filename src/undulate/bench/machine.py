"""The machine a bench runs on: its load, the CPU time stolen from it, peak memory, BLAS threads."""

from __future__ import annotations

import os
import resource
import time


def cpu_counters() -> tuple[int, int, int] | None:
    """All, idle (idle + iowait) and stolen CPU ticks of the machine (``/proc/stat``).

    Stolen ticks are those in which the hypervisor ran something else on a virtual
    CPU that had work; None where there is no ``/proc/stat``.
    """
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
    except OSError:
        return None
    return sum(v), v[3] + (v[4] if len(v) > 4 else 0), v[7] if len(v) > 7 else 0


def steal_share(a, b) -> float | None:
    """The share of CPU time stolen between two :func:`cpu_counters` readings."""
    if not a or not b or b[0] <= a[0]:
        return None
    return float((b[2] - a[2]) / (b[0] - a[0]))


def machine_load(sample: float = 1.0) -> dict:
    """The machine's load now: load averages and the busy share of the CPUs over ``sample`` s.

    Returns
    -------
    dict
        ``loadavg``: ``os.getloadavg()`` (1, 5, 15 minutes); ``cpu_busy``: the share of
        CPU time not idle (``/proc/stat``, idle and iowait counted idle) over the
        ``sample`` seconds, during which this process sleeps, so it is the other
        processes' load (None where there is no ``/proc/stat``); ``cpu_steal``: the
        share stolen by the hypervisor over those seconds; ``cpus``.
    """
    a = cpu_counters()
    time.sleep(sample)
    b = cpu_counters()
    busy = None
    if a and b and b[0] > a[0]:
        busy = 1.0 - (b[1] - a[1]) / (b[0] - a[0])
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {"loadavg": None if load is None else [float(x) for x in load],
            "cpu_busy": None if busy is None else float(busy),
            "cpu_steal": steal_share(a, b), "cpus": os.cpu_count()}


def own_peak_rss() -> int:
    """Peak resident set (bytes) of this process's own address space.

    ``VmHWM`` of ``/proc/self/status`` where there is one.  ``ru_maxrss`` is the
    fallback only: Linux carries it across ``execve``, so a child started by a
    large parent (``vfork`` + exec) reports the parent's peak.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def blas_thread_note() -> str:
    """How the BLAS thread count was limited in this process."""
    v = os.environ.get("OPENBLAS_NUM_THREADS")
    return (f"OPENBLAS_NUM_THREADS={v} set before numpy import (threadpoolctl not installed)"
            if v == "1" else "not limited")
