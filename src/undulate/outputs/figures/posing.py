"""Before and after a pose change: front and side views of the standing and the posed body."""

from __future__ import annotations

import numpy as np

from undulate.outputs.figures.style import new_figure

__all__ = ["plot_pose_change"]


def _draw(ax, H: np.ndarray, W: np.ndarray, F: np.ndarray, points: dict, across: int) -> None:
    # matplotlib loads with the first figure, not with undulate (about 1 s of every start)
    from matplotlib.collections import PolyCollection

    tri = np.stack([H[F], W[F]], axis=-1)
    ax.add_collection(PolyCollection(tri, facecolor="0.8", edgecolor="0.55", linewidth=0.05))
    for p in points.values():
        P = np.atleast_2d(np.asarray(p, float))
        ax.plot(P[:, across] * (-1.0 if across == 1 else 1.0), -P[:, 0], "o", ms=3,
                color="tab:red")
    ax.set_aspect("equal")
    ax.autoscale_view()


def plot_pose_change(V0: np.ndarray, V1: np.ndarray, F: np.ndarray, lm0: dict, lm1: dict,
                     path, *, title: str = "") -> None:
    """Front and side views of a body standing (left) and posed (right).

    Parameters
    ----------
    V0, V1 : ndarray, shape (n, 3)
        Standing and posed vertices, body frame (``x`` head → feet, ``z`` to the back), m.
    F : ndarray of int, shape (m, 3)
        Faces.
    lm0, lm1 : dict of str to ndarray
        Landmarks of each, same frame (pairs (2, 3), points (3,)), drawn as dots.
    path : str or Path
        PNG file to write.
    title : str
        Figure title.

    Notes
    -----
    The head is at the top (``−x`` up); the front view is seen from the belly side, the
    body's left on the viewer's right; the side view from the body's left, back to the
    right.
    """
    fig = new_figure((12, 8), 100)
    axes = fig.subplots(1, 4)
    names = ("standing, front", "standing, side", "streamline, front", "streamline, side")
    for ax, name, (V, lm, across) in zip(
            axes, names, ((V0, lm0, 1), (V0, lm0, 2), (V1, lm1, 1), (V1, lm1, 2)), strict=True):
        h = V[:, across] * (-1.0 if across == 1 else 1.0)
        _draw(ax, h, -V[:, 0], F, lm, across)
        ax.set_title(name)
        ax.set_xlabel(("−y" if across == 1 else "z") + " (m)")
        ax.set_ylabel("−x (m)")
    if title:
        fig.suptitle(title)
    fig.savefig(path, dpi=fig.dpi, format="png")
