"""Front and side views of a human body with its landmarks, for a check at a glance."""

from __future__ import annotations

import numpy as np

from undulate.body.landmarks_auto import SURFACE_TIPS
from undulate.outputs.figures.style import new_figure

__all__ = ["plot_landmarks", "unit_label"]


def unit_label(unit) -> str:
    """A mesh unit (``--unit``, ``mesh.unit``) as an axis label's unit.

    A name as given, a number as that many metres (``"0.001"`` → ``"×0.001 m"``).
    """
    try:
        return f"×{float(unit):g} m"
    except (TypeError, ValueError):
        return str(unit)


def _input_views(frame, unit: str):
    """Per view (front, side) how to draw body points in the input file's own axes.

    Returns
    -------
    list of (callable, callable, bool, bool, str, str)
        Horizontal and vertical coordinate of body points ``P`` (k, 3) in the input's
        units, whether to invert the horizontal and the vertical axis (so the picture keeps
        its orientation: fingertips up, the front view's body left to the right, the back
        to the right in the side view), and the two axis labels.
    """
    cols = [int(np.argmax(np.abs(frame.R[j]))) for j in range(3)]
    signs = [float(np.sign(frame.R[j, cols[j]])) for j in range(3)]
    name = [f"{'xyz'[c]} ({unit})" for c in cols]

    def coord(c):
        return lambda P: frame.to_input(np.atleast_2d(P))[:, c]

    return [(coord(cols[j]), coord(cols[0]), sign * signs[j] < 0, signs[0] > 0, name[j],
             name[0]) for j, sign in ((1, -1.0), (2, 1.0))]


def _body_views():
    """As :func:`_input_views` in the body frame (metres): ``∓y`` or ``z`` across, ``−x`` up."""
    return [(lambda P, j=j, s=s: s * np.atleast_2d(P)[:, j], lambda P: -np.atleast_2d(P)[:, 0],
             False, False, f"{'yz'[j - 1]} (m)", "−x (m)") for j, s in ((1, -1.0), (2, 1.0))]


def plot_landmarks(V: np.ndarray, F: np.ndarray, points: dict, path, *,
                   title: str = "", reference: dict | None = None, frame=None,
                   unit: str = "m") -> None:
    """Front and side views of a body with its landmarks, for a check at a glance.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (``x`` fingertips → toes, ``z`` to the back), metres.
    F : ndarray of int, shape (m, 3)
        Faces.
    points : dict of str to ndarray
        Landmarks in the same frame, pairs (2, 3) ``[left, right]`` and points (3,).
    path : str or Path
        PNG file to write.
    title : str
        Figure title.
    reference : dict, optional
        Other landmarks of the same body (same frame) drawn as crosses, to compare.
    frame : BodyFrame, optional
        The map of the mesh file into the body frame: the views are then drawn in the
        file's own axes and units (those of the landmarks JSON a user edits), each axis
        named by its input axis; without it, in the body frame (metres).
    unit : str
        Name of the file's unit for the axis labels (with ``frame``).

    Notes
    -----
    The body axis runs down the page (fingertips at the top).  Front view: the body
    seen from its belly side (``−z``), its left on the viewer's right; side view: seen
    from its left (``−y``), back to the right.  Joint centres are filled dots, surface
    points open rings; left blue, right red, mid-plane points black.  Labels of joint
    centres stand left of the side view, those of surface points right of it.
    """
    # matplotlib loads with the first figure, not with undulate (about 1 s of every start)
    from matplotlib.collections import PolyCollection

    V = np.asarray(V, float)
    F = np.asarray(F, np.int64)
    fig = new_figure((8, 10), 110)
    axes = fig.subplots(1, 2)
    views = _body_views() if frame is None else _input_views(frame, unit)
    # the label gaps: 2 cm and 12 cm on a body, in the drawing's units
    per_m = 1.0 if frame is None else 1.0 / frame.scale
    for ax, name, (h, v, flip_h, flip_v, xlabel, ylabel) in zip(
            axes, ("front (belly side)", "side (from the left)"), views, strict=True):
        front = name.startswith("front")
        tri = np.stack([h(V)[F], v(V)[F]], axis=-1)
        ax.add_collection(PolyCollection(tri, facecolor="0.85", edgecolor="none"))
        if reference:
            for p in reference.values():
                ax.plot(h(p), v(p), "x", ms=6, color="0.3", mew=1.2)
        for key, p in points.items():
            P = np.atleast_2d(np.asarray(p, float))
            tip = key in SURFACE_TIPS
            colours = ("tab:blue", "tab:red") if len(P) == 2 else ("k",)
            for q, c in zip(P, colours, strict=True):
                ax.plot(h(q)[0], v(q)[0], "o", ms=7, mfc="none" if tip else c, mec=c, mew=1.6)
            if front and key.endswith("_skin"):
                continue  # on top of T7 / L3 in the front view
            u = h(P) * (-1.0 if flip_h else 1.0)  # along the page, left to right
            right = front or tip or key == "neck"
            u0 = u.max() + 0.02 * per_m if right else u.min() - 0.02 * per_m
            ax.annotate(key, (u0 * (-1.0 if flip_h else 1.0), v(P).mean()), fontsize=8,
                        va="center", ha="left" if right else "right")
        ax.set_aspect("equal")
        ax.autoscale_view()
        lo, hi = ax.get_xlim()
        ax.set_xlim(lo - 0.12 * per_m, hi + 0.12 * per_m)
        if flip_h:
            ax.invert_xaxis()
        if flip_v:
            ax.invert_yaxis()
        ax.set_title(name)
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=fig.dpi, format="png")
