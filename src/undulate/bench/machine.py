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


#: Environment variables that shape the reference pass ``V @ R.T + t``: OpenBLAS's
#: kernel choice and cache size (some machines set them; a current numpy is slower
#: with a forced core type), and the thread counts the bench sets to one.
BLAS_VARIABLES = ("OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE", "OPENBLAS_NUM_THREADS",
                  "OMP_NUM_THREADS", "MKL_NUM_THREADS")
#: Exported names of OpenBLAS's core-name and configuration calls, by build: numpy's
#: wheels (``scipy_openblas``, 64-bit integers), then a plain OpenBLAS.
_OPENBLAS_CALLS = (("scipy_openblas_get_corename64_", "scipy_openblas_get_config64_"),
                   ("scipy_openblas_get_corename", "scipy_openblas_get_config"),
                   ("openblas_get_corename64_", "openblas_get_config64_"),
                   ("openblas_get_corename", "openblas_get_config"))


def loaded_libraries(word: str) -> list[str]:
    """Paths of the shared libraries mapped into this process whose name contains ``word``."""
    try:
        with open("/proc/self/maps") as fh:
            paths = {line.split(None, 5)[-1].strip() for line in fh if ".so" in line}
    except OSError:
        return []
    return sorted(p for p in paths if word in p.rsplit("/", 1)[-1].lower())


def openblas_runtime() -> dict | None:
    """The OpenBLAS numpy loaded: its file, the kernel it chose (core name) and its build.

    Read through ``ctypes`` from the library already mapped into the process (what
    threadpoolctl reads, without the dependency); None where none is loaded.
    """
    import ctypes

    for path in loaded_libraries("openblas"):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for core_name, config_name in _OPENBLAS_CALLS:
            core, config = getattr(lib, core_name, None), getattr(lib, config_name, None)
            if core is None:
                continue
            core.restype = ctypes.c_char_p
            out = {"library": path, "corename": core().decode(errors="replace")}
            if config is not None:
                config.restype = ctypes.c_char_p
                out["config"] = config().decode(errors="replace")
            return out
    return None


def blas_info() -> dict:
    """What shapes the reference pass: numpy's BLAS (build and kernel) and the variables.

    Returns
    -------
    dict
        ``numpy``: its version; ``build``: the BLAS numpy was built against (name,
        version, configuration, from ``numpy.show_config``); ``runtime``:
        :func:`openblas_runtime`; ``environment``: each of :data:`BLAS_VARIABLES`,
        its value or None where it is not set.
    """
    import numpy as np

    build = None
    try:
        cfg = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
        build = {k: cfg.get(k) for k in ("name", "version", "openblas configuration")
                 if cfg.get(k) is not None}
    except Exception:  # an older numpy or a build without the record
        build = None
    return {"numpy": np.__version__, "build": build, "runtime": openblas_runtime(),
            "environment": {v: os.environ.get(v) for v in BLAS_VARIABLES}}
