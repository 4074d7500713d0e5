"""The preview of a body in its frame: side and top views, head, back and axes labelled.

``undulate prepare`` draws it beside the STL it writes and ``undulate check --preview``
for a raw mesh in the frame its orientation was found in (or given), so that a user
sees at a glance whether the head, the back and the length are right: a body drawn
upside down, rolled on its side or head to tail shows as such here.
"""

from __future__ import annotations

import os
import struct

import numpy as np

from undulate.outputs.figures.render import render_view, set_view_limits, view_limits
from undulate.outputs.figures.style import new_figure
from undulate.vocabulary import DORSAL_VIEW, LATERAL_VIEW

__all__ = ["PREVIEW_DPI", "PREVIEW_SIZE", "PREVIEW_SOFTWARE", "is_preview", "plot_preview"]

#: Figure size (inches) and resolution: 1000 x 720 pixels.
PREVIEW_SIZE = (10.0, 7.2)
PREVIEW_DPI = 100
#: Colour of a line that says a decision is uncertain.
UNSURE = "#b00000"
#: The PNG ``Software`` text of a preview: how ``prepare`` knows a picture beside its
#: output as its own (it replaces no other file of that name).
PREVIEW_SOFTWARE = "undulate body preview"
_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Most chunks read before the image data while looking for that text.
_MAX_CHUNKS = 64


def plot_preview(V: np.ndarray, F: np.ndarray, path, *, name: str = "body",
                 unit: str = "m", notes=(), unsure=()) -> None:
    """Side and top views of a body in its body frame, with head, back and axes labelled.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (``x`` head → tail, ``z`` belly → back, METHODS §0),
        in ``unit``.
    F : ndarray of int, shape (m, 3)
        Faces, outward.
    path : str or Path
        PNG file to write (the caller makes the write atomic).
    name : str
        The body, for the title.
    unit : str
        Unit of ``V`` for the title and the axis labels (``"m"`` or ``"model units"``).
    notes : iterable of str
        Lines printed under the views (how the frame was decided).
    unsure : iterable of str
        Lines printed under them in red: the decisions that are not certain.

    Notes
    -----
    The side view is seen from the body's ``-y`` side (``x`` to the right, ``z`` up),
    the top view from above (``x`` to the right, ``y`` up), both true views
    (:mod:`undulate.outputs.figures.render`).  The head is the end at the smallest
    ``x``, the back the side of larger ``z``; the title gives the length, the ``x``
    extent.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    used = V[np.unique(F)]
    lo, hi = used.min(axis=0), used.max(axis=0)
    L = float(hi[0] - lo[0])
    fig = new_figure(PREVIEW_SIZE, PREVIEW_DPI)
    lines = [(t, "0.15") for t in notes] + [(t, UNSURE) for t in unsure]
    grid = fig.add_gridspec(3, 1, height_ratios=(1.0, 1.0, 0.1 + 0.06 * min(len(lines), 8)))
    side, top, text = (fig.add_subplot(grid[i]) for i in range(3))
    for ax, view, j, what in ((side, LATERAL_VIEW, 2, "side view (from -y)"),
                              (top, DORSAL_VIEW, 1, "top view (from +z, the back)")):
        render_view(ax, V, F, view)
        set_view_limits(ax, view_limits([used], view, margin=0.12), view)
        ax.set_title(what, fontsize=10)
        ax.set_xlabel(f"x ({unit}): head → tail")
        ax.set_ylabel(f"{'zy'[j == 1]} ({unit})" + (": belly → back" if j == 2 else ""))
        _label_ends(ax, used, j)
        _draw_axes(ax, lo, L, j)
    _label_back(side, used)
    fig.suptitle(f"{name}: body length {L:.4g} {unit} (x extent), head at the left")
    text.set_axis_off()
    for i, (line, colour) in enumerate(lines[:8]):
        short = line if len(line) <= 190 else line[:189] + "…"
        text.text(0.0, 1.0 - i / 8, short, fontsize=8, color=colour, ha="left", va="top",
                  transform=text.transAxes, in_layout=False)
    fig.savefig(path, dpi=PREVIEW_DPI, format="png", metadata={"Software": PREVIEW_SOFTWARE})


def is_preview(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a PNG that :func:`plot_preview` wrote (its ``Software`` text).

    Reads the chunk headers before the image data only (at most :data:`_MAX_CHUNKS`
    chunks), so a large or foreign file costs a few reads.  A missing, unreadable or
    non-PNG file is not a preview.
    """
    want = b"Software\x00" + PREVIEW_SOFTWARE.encode("latin-1")
    try:
        with open(path, "rb") as fh:
            if fh.read(8) != _PNG_SIGNATURE:
                return False
            for _ in range(_MAX_CHUNKS):
                head = fh.read(8)
                if len(head) < 8:
                    return False
                length, kind = struct.unpack(">I4s", head)
                if kind in (b"IDAT", b"IEND"):
                    return False
                if kind == b"tEXt" and length <= 1024:
                    if fh.read(length) == want:
                        return True
                    fh.seek(4, os.SEEK_CUR)  # the chunk's CRC
                else:
                    fh.seek(length + 4, os.SEEK_CUR)
    except OSError:
        return False
    return False


def _label_ends(ax, P: np.ndarray, j: int) -> None:
    """``head`` at the point of smallest ``x``, ``tail`` at the largest, in view ``(x, j)``."""
    for i, text, ha in ((int(np.argmin(P[:, 0])), "head", "right"),
                        (int(np.argmax(P[:, 0])), "tail", "left")):
        q = P[i]
        ax.plot(q[0], q[j], "o", ms=5, color="k")
        ax.annotate(text, (q[0], q[j]), xytext=(-6 if ha == "right" else 6, 0),
                    textcoords="offset points", ha=ha, va="center", fontsize=10,
                    fontweight="bold")


def _label_back(ax, P: np.ndarray) -> None:
    """``back`` above the highest point of the side view, ``belly`` below the lowest."""
    for i, text, va, dy in ((int(np.argmax(P[:, 2])), "back", "bottom", 4),
                            (int(np.argmin(P[:, 2])), "belly", "top", -4)):
        ax.annotate(text, (P[i, 0], P[i, 2]), xytext=(0, dy), textcoords="offset points",
                    ha="center", va=va, fontsize=10, fontweight="bold")


def _draw_axes(ax, lo: np.ndarray, L: float, j: int) -> None:
    """Arrows of the body axes ``x`` and ``j`` (``y`` or ``z``) from the lower left corner."""
    o = np.array([lo[0], lo[j]]) - 0.06 * L
    a = 0.15 * L
    for d, text in ((np.array([a, 0.0]), "x"), (np.array([0.0, a]), "zy"[j == 1])):
        ax.annotate("", o + d, o, arrowprops={"arrowstyle": "->", "color": "k", "lw": 1.2})
        ax.annotate(text, o + 1.12 * d, ha="center", va="center", fontsize=9)
