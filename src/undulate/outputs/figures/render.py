"""Orthographic shaded views of a triangle mesh, drawn as one matplotlib collection.

A 3D axes with ``Poly3DCollection`` re-sorts and re-projects every face in
Python-level code and takes tens of seconds for a 50k-face body.  Here the
whole view is computed with numpy and handed to a single 2D
:class:`~matplotlib.collections.PolyCollection`:

1. rotate the vertices into view coordinates ``(u, v, d)`` with ``u`` to the
   right, ``v`` up and ``d`` towards the viewer (a proper rotation, so face
   normals keep their orientation);
2. drop the faces turned away from the viewer (closed, outward surface);
3. painter's algorithm: draw the faces from far to near, ordered by the mean
   ``d`` of their corners (one ``argsort``);
4. Lambert shading ``c = c_0 (k_a + (1 - k_a) max(0, n · l))`` with a fixed
   light ``l`` from the upper left, in front of the viewer (``n`` turned
   towards the viewer, so a drawn back face is lit like a front face).

The views of the body frame (METHODS §0: ``x`` head → tail, ``y`` lateral,
``z`` dorsal) are true views, never mirror images:

* ``"dorsal"``: from above, looking down ``-z``; ``x`` to the right, ``y`` up.
* ``"lateral"``: from the ``-y`` side, looking along ``+y``; ``x`` to the
  right, ``z`` up.
* ``"anterior"``: from the head, looking along ``+x``; ``z`` up and ``y``
  increasing to the *left* (the fish's right side, ``+y``, appears on the
  viewer's left).  The polygons are drawn at ``(y, z)`` and the horizontal axis
  is inverted, so the tick labels read body-frame ``y``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from undulate.errors import ConfigError
from undulate.vocabulary import ANTERIOR_VIEW, DORSAL_VIEW, LATERAL_VIEW

if TYPE_CHECKING:
    from matplotlib.collections import PolyCollection

__all__ = ["VIEWS", "View", "get_view", "project", "render_view", "set_view_limits",
           "view_limits"]

#: Ambient share of the Lambert shading.
AMBIENT = 0.4
#: Light direction in view coordinates (u, v, d): upper left, towards the viewer.
LIGHT = np.array([-0.25, 0.35, 1.0]) / np.linalg.norm([-0.25, 0.35, 1.0])
#: Colour of highlighted (folded or self-intersecting) faces.
HIGHLIGHT = (0.9, 0.0, 0.0)


@dataclass(frozen=True)
class View:
    """An orthographic view of the body frame.

    Attributes
    ----------
    name : str
        View name.
    axes : tuple of int
        Body-frame coordinates drawn horizontally and vertically.
    rotation : ndarray, shape (3, 3)
        Rows ``e_u, e_v, e_d``: screen right, screen up, towards the viewer
        (``det = +1``).
    flip_u : bool
        True when the horizontal coordinate grows to the left (``e_u`` is minus
        the drawn coordinate's axis); the horizontal axis is then inverted.
    """

    name: str
    axes: tuple
    rotation: np.ndarray
    flip_u: bool


VIEWS = {
    DORSAL_VIEW: View(DORSAL_VIEW, (0, 1), np.array([[1.0, 0, 0], [0, 1, 0], [0, 0, 1]]),
                      False),
    LATERAL_VIEW: View(LATERAL_VIEW, (0, 2), np.array([[1.0, 0, 0], [0, 0, 1], [0, -1, 0]]),
                       False),
    ANTERIOR_VIEW: View(ANTERIOR_VIEW, (1, 2), np.array([[0, -1.0, 0], [0, 0, 1], [-1, 0, 0]]),
                        True),
}

#: Axis labels of the body-frame coordinates.
AXIS_LABELS = ("x (m)", "y (m)", "z (m)")


def get_view(view: str | View) -> View:
    """Return the :class:`View` named ``view`` (``"dorsal"``, ``"lateral"``, ``"anterior"``).

    Raises
    ------
    ConfigError
        For an unknown view name.
    """
    if isinstance(view, View):
        return view
    if view not in VIEWS:
        raise ConfigError(f"view = {view!r}: unknown view; expected one of {sorted(VIEWS)}")
    return VIEWS[view]


def project(V: np.ndarray, view: str | View) -> tuple[np.ndarray, np.ndarray]:
    """Drawn 2D coordinates and depth of points in a view.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Points in the body frame (m).
    view : str or View
        View name.

    Returns
    -------
    uv : ndarray, shape (n, 2)
        Drawn coordinates (m): the body-frame coordinates ``view.axes``.
    depth : ndarray, shape (n,)
        Distance towards the viewer, ``V · e_d`` (m); larger is nearer.
    """
    vw = get_view(view)
    V = _check_points(V)
    return V[:, list(vw.axes)], V @ vw.rotation[2]


def view_limits(point_sets, view: str | View, *, margin: float = 0.05) -> tuple:
    """Common drawing limits of several point sets in one view.

    Parameters
    ----------
    point_sets : iterable of ndarray, shape (n_i, 3)
        Points in the body frame (m), e.g. the prone body and every pose.
    view : str or View
        View name.
    margin : float
        Padding as a fraction of the larger extent.

    Returns
    -------
    ((u_min, u_max), (v_min, v_max)) : tuple of tuple of float
        Limits of the drawn coordinates (m), padded; square padding keeps an
        equal aspect readable.
    """
    lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
    for P in point_sets:
        uv, _ = project(P, view)
        lo, hi = np.minimum(lo, uv.min(axis=0)), np.maximum(hi, uv.max(axis=0))
    if not np.all(np.isfinite(lo)):
        raise ConfigError("view_limits: no points given; pass at least one (n, 3) array")
    pad = margin * float(max(hi - lo)) or 1e-3
    return (lo[0] - pad, hi[0] + pad), (lo[1] - pad, hi[1] + pad)


def set_view_limits(ax, limits: tuple, view: str | View) -> None:
    """Set fixed limits and an equal aspect on ``ax`` for ``view``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Target axes.
    limits : ((u_min, u_max), (v_min, v_max))
        From :func:`view_limits`.
    view : str or View
        View name; the anterior view's horizontal axis runs right to left.
    """
    vw = get_view(view)
    (u0, u1), (v0, v1) = limits
    ax.set_xlim((u1, u0) if vw.flip_u else (u0, u1))
    ax.set_ylim(v0, v1)
    ax.set_aspect("equal", adjustable="box")


def render_view(
    ax,
    V: np.ndarray,
    F: np.ndarray,
    view: str | View,
    *,
    color="#7a9cc6",
    alpha: float = 1.0,
    highlight_faces=None,
    cull: bool = True,
    zorder: float = 1.0,
) -> PolyCollection:
    """Draw a shaded orthographic view of a triangle mesh on a 2D axes.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        Target axes (2D).
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m).
    F : ndarray of int, shape (m, 3)
        Faces, outward.
    view : {"dorsal", "lateral", "anterior"} or View
        Viewing direction (module docstring).
    color : matplotlib colour
        Base colour of the surface.
    alpha : float
        Opacity in [0, 1].
    highlight_faces : array_like of int or bool mask, optional
        Faces drawn in red (folds, self-intersections); they are drawn even
        when turned away from the viewer, and in their depth order.
    cull : bool
        Drop the other faces turned away from the viewer (correct for a closed
        outward surface; halves the drawing work).
    zorder : float
        Drawing order of the collection on ``ax`` (a shade goes below).

    Returns
    -------
    PolyCollection
        The one collection added to ``ax``.

    Notes
    -----
    Painter's algorithm on the mean face depth and Lambert shading
    ``c = c_0 (k_a + (1 - k_a) max(0, n · l))``, ``k_a`` = :data:`AMBIENT`,
    with ``n`` turned towards the viewer.  A depth
    sort of whole faces is exact for a convex body and good for a smooth
    closed one; interpenetrating faces (self-intersections) may show in either
    order.  The axes get ``datalim`` updated and, when autoscaling is on, the
    view's orientation (inverted horizontal axis for ``"anterior"``) and an
    equal aspect.
    """
    # matplotlib loads with the first figure, not with undulate (about 1 s of every start)
    from matplotlib.collections import PolyCollection
    from matplotlib.colors import to_rgb

    vw = get_view(view)
    V = _check_points(V)
    F = _check_faces(F, len(V))
    if not 0.0 <= alpha <= 1.0:
        raise ConfigError(f"alpha = {alpha!r}: expected an opacity in [0, 1]")
    P = V @ vw.rotation.T                       # (u, v, d) per vertex
    T = P[F]                                    # (m, 3, 3)
    n = np.cross(T[:, 1] - T[:, 0], T[:, 2] - T[:, 0])
    norm = np.linalg.norm(n, axis=1)
    n = n / np.where(norm > 0, norm, 1.0)[:, None]
    hl = np.zeros(len(F), bool)
    if highlight_faces is not None:
        hl[_face_selection(highlight_faces, len(F))] = True
    keep = (n[:, 2] > 0) | hl if cull else np.ones(len(F), bool)
    idx = np.flatnonzero(keep)
    idx = idx[np.argsort(T[idx, :, 2].mean(axis=1), kind="stable")]   # far → near
    n_vis = n[idx] * np.where(n[idx, 2:3] < 0, -1.0, 1.0)   # back faces lit from the front
    lam = AMBIENT + (1.0 - AMBIENT) * np.clip(n_vis @ LIGHT, 0.0, None)
    rgb = np.where(hl[idx, None], np.asarray(HIGHLIGHT)[None] * (0.6 + 0.4 * lam[:, None]),
                   np.asarray(to_rgb(color))[None] * lam[:, None])
    rgba = np.concatenate([np.clip(rgb, 0, 1), np.full((len(idx), 1), alpha)], axis=1)
    verts = V[F[idx]][:, :, list(vw.axes)]
    coll = PolyCollection(verts, facecolors=rgba, edgecolors="none", linewidths=0.0,
                          antialiaseds=False, zorder=zorder)
    ax.add_collection(coll, autolim=True)
    if ax.get_autoscale_on():
        ax.autoscale_view()
        if vw.flip_u and not ax.xaxis_inverted():
            ax.invert_xaxis()
        ax.set_aspect("equal", adjustable="datalim")
    return coll


def _check_points(V) -> np.ndarray:
    V = np.asarray(V, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ConfigError(f"vertices: expected an (n, 3) array, received shape {V.shape}")
    return V


def _check_faces(F, n: int) -> np.ndarray:
    F = np.asarray(F)
    if F.ndim != 2 or F.shape[1] != 3 or not np.issubdtype(F.dtype, np.integer):
        raise ConfigError(f"faces: expected an (m, 3) integer array, received {F.dtype} "
                          f"{F.shape}")
    if F.size and (F.min() < 0 or F.max() >= n):
        raise ConfigError(f"faces: vertex indices must lie in [0, {n}); found "
                          f"[{F.min()}, {F.max()}]")
    return F


def _face_selection(sel, m: int) -> np.ndarray:
    sel = np.asarray(sel)
    if sel.dtype == bool:
        if sel.shape != (m,):
            raise ConfigError(
                f"highlight_faces: boolean mask of shape {sel.shape}, expected ({m},)"
            )
        return np.flatnonzero(sel)
    sel = sel.astype(np.int64).ravel()
    if sel.size and (sel.min() < 0 or sel.max() >= m):
        raise ConfigError(f"highlight_faces: face indices must lie in [0, {m})")
    return sel
