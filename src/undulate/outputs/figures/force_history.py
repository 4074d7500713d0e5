"""The forces on the body over a flow run: drag or thrust, and the lateral force.

Drawn from the :class:`~undulate.outputs.cfd.forces.ForceHistory` that
:func:`~undulate.outputs.cfd.forces.read_forces` reads from a case.
"""

from __future__ import annotations

import os
from pathlib import Path

from undulate.outputs.cfd.forces import ForceHistory
from undulate.outputs.figures.style import new_figure, save_png

__all__ = ["plot_forces"]


def plot_forces(history: ForceHistory, path: str | os.PathLike[str], *, flow_axis: int = 0,
                flow_sign: int = 1, lateral_axis: int = 1, f_hz: float | None = None,
                ramp_time: float | None = None, title: str = "") -> Path:
    """Plot drag/thrust and lateral force over time as a PNG.

    Parameters
    ----------
    history : ForceHistory
    path : str or os.PathLike
        The PNG (written atomically).
    flow_axis, flow_sign : int
        The free-stream direction: drag is the force along it, thrust its negative.
    lateral_axis : int
        The axis of the lateral (side) force.
    f_hz : float, optional
        Cycle frequency: the time axis is also labelled in cycles.
    ramp_time : float, optional
        End of the ramp-in (s), drawn as a line.
    title : str

    Returns
    -------
    Path
        The file written.
    """
    fig = new_figure((8.0, 5.0), 120, layout=None)
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    t = history.t
    drag = history.along(flow_axis, flow_sign)
    ax1.plot(t, drag, color="tab:blue", lw=1.2, label="drag (total)")
    ax1.plot(t, flow_sign * history.pressure[:, flow_axis], color="tab:orange", lw=0.8,
             label="pressure part")
    ax1.plot(t, flow_sign * history.viscous[:, flow_axis], color="tab:green", lw=0.8,
             label="viscous part")
    ax1.axhline(0.0, color="0.5", lw=0.6)
    ax1.set_ylabel("drag (+) / thrust (−), N")
    ax1.legend(loc="upper right", fontsize=8)
    ax2.plot(t, history.total[:, lateral_axis], color="tab:red", lw=1.2)
    ax2.axhline(0.0, color="0.5", lw=0.6)
    ax2.set_ylabel("lateral force, N")
    ax2.set_xlabel("time, s" + (f"  (cycle = {1 / f_hz:g} s)" if f_hz else ""))
    for ax in (ax1, ax2):
        if ramp_time:
            ax.axvline(ramp_time, color="0.3", ls="--", lw=0.8)
        ax.grid(alpha=0.3)
    if ramp_time:
        ax1.text(ramp_time, ax1.get_ylim()[1], " end of ramp", va="top", fontsize=8)
    if title:
        ax1.set_title(title, fontsize=10)
    fig.tight_layout()
    return save_png(fig, path)
