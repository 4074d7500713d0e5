"""The look every figure shares, and the canvas it is drawn on.

Each figure function takes arrays or results and a file name, draws on its own
:class:`~matplotlib.figure.Figure` with the Agg canvas (:func:`new_figure`: no pyplot,
no global state, no display needed), writes the file atomically (:func:`save_png`:
under a temporary name in the same folder, then renamed, :mod:`undulate.atomic`) and
returns the path.  The pixel size of a PNG is ``figsize × dpi`` exactly (no tight
bounding box).  The colours and names here follow METHODS §7 "Plots" and the paper's
figures.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from undulate.atomic import atomic_path
from undulate.vocabulary import (
    HYBRID,
    LENGTH_CORRECTED,
    RIGID,
    SHIFT,
    SIMPLE,
    SKIN_STRETCHED,
    VOLUME_CORRECTED,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "BODY_COLOR", "IDEAL_COLOR", "METHOD_COLORS", "QUANTITIES", "SHADE_COLOR", "STEPS",
    "mark_steps", "method_colors", "new_figure", "save_png",
]

#: Names of the four characteristic time steps, in cycle order.
STEPS = ("I", "II", "III", "IV")

#: Error quantity → (metrics column, axis label).
QUANTITIES = {
    "length": ("length_error_pct", "length error (%)"),
    "volume": ("volume_error_pct", "volume error (%)"),
    "area": ("area_deviation_pct", "surface deviation (%)"),
}

#: Line colour of each method (the paper's: simple blue, refined red, volume-corrected green).
METHOD_COLORS = {
    SHIFT: "tab:gray", SIMPLE: "tab:blue", LENGTH_CORRECTED: "tab:red",
    RIGID: "tab:blue", SKIN_STRETCHED: "tab:red", VOLUME_CORRECTED: "tab:green",
    HYBRID: "tab:purple",
}
#: Colour of the ideal value (the paper's yellow line).
IDEAL_COLOR = "gold"
#: Surface colour of a posed body and of the prone shade.
BODY_COLOR = "#7a9cc6"
SHADE_COLOR = "#d9d9d9"

_OTHER_COLORS = ("tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")

def new_figure(figsize, dpi, *, layout: str | None = "constrained") -> Figure:
    """A figure with its own Agg canvas (never pyplot's) and, by default, constrained layout.

    ``layout=None`` for a figure that lays itself out (``tight_layout`` after drawing).
    """
    # matplotlib loads with the first figure, not with undulate (about 1 s of every start)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, dpi=dpi, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def save_png(fig: Figure, path: str | os.PathLike) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically (pixel size ``figsize × dpi``)."""
    target = Path(path)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png", dpi=fig.dpi)
    return target


def method_colors(labels: Sequence[str]) -> list:
    """A colour per label: the method's own when known, else the next unused one."""
    spare = iter(_OTHER_COLORS * (len(labels) // len(_OTHER_COLORS) + 1))
    return [METHOD_COLORS.get(lab) or next(spare) for lab in labels]


def mark_steps(ax, marks: Mapping[str, float] | None) -> None:
    """Vertical dashed lines at the time steps with their labels above the axes."""
    for label, tm in (marks or {}).items():
        ax.axvline(float(tm), color="0.45", ls="--", lw=0.9, zorder=1.5)
        ax.text(float(tm), 1.01, str(label), transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize="small")
