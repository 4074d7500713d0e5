"""Front and side views of a human body with its landmarks, for a check at a glance."""

from __future__ import annotations

import numpy as np
from matplotlib.collections import PolyCollection

from undulate.body.landmarks_auto import SURFACE_TIPS
from undulate.outputs.figures.style import new_figure

__all__ = ["plot_landmarks"]


def plot_landmarks(V: np.ndarray, F: np.ndarray, points: dict, path, *,
                   title: str = "", reference: dict | None = None) -> None:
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

    Notes
    -----
    The body axis runs down the page (fingertips at the top).  Front view: the body
    seen from its belly side (``−z``), its left on the viewer's right; side view: seen
    from its left (``−y``), back to the right.  Joint centres are filled dots, surface
    points open rings; left blue, right red, mid-plane points black.  Labels of joint
    centres stand left of the side view, those of surface points right of it.
    """
    V = np.asarray(V, float)
    F = np.asarray(F, np.int64)
    fig = new_figure((8, 10), 110)
    axes = fig.subplots(1, 2)
    views = (("front (belly side)", 1, -1.0), ("side (from the left)", 2, 1.0))
    for ax, (name, j, sign) in zip(axes, views, strict=True):
        tri = np.stack([sign * V[F, j], -V[F, 0]], axis=-1)
        ax.add_collection(PolyCollection(tri, facecolor="0.85", edgecolor="none"))
        if reference:
            for p in reference.values():
                P = np.atleast_2d(np.asarray(p, float))
                ax.plot(sign * P[:, j], -P[:, 0], "x", ms=6, color="0.3", mew=1.2)
        for key, p in points.items():
            P = np.atleast_2d(np.asarray(p, float))
            tip = key in SURFACE_TIPS
            colours = ("tab:blue", "tab:red") if len(P) == 2 else ("k",)
            for q, c in zip(P, colours, strict=True):
                ax.plot(sign * q[j], -q[0], "o", ms=7, mfc="none" if tip else c, mec=c, mew=1.6)
            if j == 1 and key.endswith("_skin"):
                continue  # on top of T7 / L3 in the front view
            u = sign * P[:, j]
            right = (j == 1) or tip or key == "neck"
            u0 = u.max() + 0.02 if right else u.min() - 0.02
            ax.annotate(key, (u0, -P[:, 0].mean()), fontsize=8, va="center",
                        ha="left" if right else "right")
        ax.set_aspect("equal")
        ax.autoscale_view()
        lo, hi = ax.get_xlim()
        ax.set_xlim(lo - 0.12, hi + 0.12)
        ax.set_title(name)
        ax.set_xlabel("y (m)" if j == 1 else "z (m)")
        ax.set_ylabel("−x (m)")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=fig.dpi, format="png")
