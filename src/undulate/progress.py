"""Progress of a run on stderr: one line per stage and a bar for the frames, on a terminal only.

A run says each stage as it starts (:func:`stage`: reading, preparing, self-intersections,
frames, measures, writing, plots; the compile of kernels not yet in numba's cache is said
by :mod:`undulate.kernel_cache` when it starts) and shows the frame loop as a bar
(:func:`progress_bar`).  When stderr is not a terminal (a pipe, a file, a job
scheduler's log) nothing is printed.
"""

from __future__ import annotations

import sys


class _Silent:
    def update(self, n: int = 1) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(*, total: int, desc: str, enabled: bool | None = None):
    """Return a progress bar with ``update(n)`` and ``close()``.

    Parameters
    ----------
    total : int
        Number of steps.
    desc : str
        Label shown before the bar.
    enabled : bool, optional
        Force the bar on or off; default on only when stderr is a terminal.
    """
    if enabled is None:
        enabled = sys.stderr.isatty()
    if not enabled:
        return _Silent()
    from tqdm import tqdm

    return tqdm(total=total, desc=desc, unit="frame", leave=False, file=sys.stderr)


def write_line(text: str) -> None:
    """Print ``text`` as one line on stderr, above a progress bar if one is shown."""
    from tqdm import tqdm

    tqdm.write(text, file=sys.stderr)
    sys.stderr.flush()


def stage(name: str, detail: str = "", *, enabled: bool | None = None) -> None:
    """Say on stderr that the stage ``name`` of a run starts.

    Parameters
    ----------
    name : str
        The stage ("reading", "preparing", "self-intersections", "frames", "measures",
        "writing", "plots").
    detail : str
        What it works on, after the name.
    enabled : bool, optional
        Force the line on or off; default on only when stderr is a terminal.
    """
    if enabled is None:
        enabled = sys.stderr.isatty()
    if enabled:
        write_line(f"{name}: {detail}" if detail else name)
