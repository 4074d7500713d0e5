"""Figures of a run: error curves, motion sheets, backbones, defects and an animation.

Each function takes arrays or results and a file name, draws on its own
:class:`~matplotlib.figure.Figure` with the Agg canvas (no pyplot, no global
state, no display needed), writes the file atomically (under a temporary name
in the same folder, then renamed, :mod:`undulate.atomic`) and returns
the path.  The pixel size of a PNG is ``figsize × dpi`` exactly (no tight
bounding box).

The figures follow METHODS §7 "Plots" and the paper's figures: error curves
over one cycle with the time steps I–IV (Figs 5, 6, 8, 10), the static-``N``
study (Fig 13), motion sheets at I–IV with the prone body as a shade
(Figs 4, 7, 9, 14A/B), backbones of two models in the bending plane (Fig 14C)
and frames with folds and self-intersections in red (Figs 11, 12).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle

from undulate.atomic import atomic_path
from undulate.errors import ConfigError, MotionError, OutputError
from undulate.outputs.figures.render import (
    AXIS_LABELS,
    HIGHLIGHT,
    get_view,
    project,
    render_view,
    set_view_limits,
    view_limits,
)
from undulate.vocabulary import BEND_AXIS

__all__ = [
    "METHOD_COLORS", "QUANTITIES", "STEPS", "characteristic_times", "default_views",
    "plot_backbones", "plot_bench", "plot_defects", "plot_error_curves", "plot_motion_sheet",
    "plot_static_n_study", "write_animation",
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
    "shift": "tab:gray", "simple": "tab:blue", "length-corrected": "tab:red",
    "rigid": "tab:blue", "skin-stretched": "tab:red", "volume-corrected": "tab:green",
    "hybrid": "tab:purple",
}
#: Colour of the ideal value (the paper's yellow line).
IDEAL_COLOR = "gold"
#: Surface colour of a posed body and of the prone shade.
BODY_COLOR = "#7a9cc6"
SHADE_COLOR = "#d9d9d9"

_OTHER_COLORS = ("tab:orange", "tab:brown", "tab:pink", "tab:olive", "tab:cyan")


# --------------------------------------------------------------------------- time steps

def characteristic_times(
    deformation, kind, *, samples: int = 360, tip=None
) -> dict[str, float]:
    """The four characteristic time steps I–IV of a cycle (paper Figs 4 and 7).

    The tip is the last skeleton point of ``deformation.pose(t)`` (fish: tail
    tip; human: toe), or the prone point ``tip`` moved by
    ``deformation.map_points`` (much cheaper than posing the whole body).  Its
    bending-plane coordinate ``c(t)`` (fish ``y``, human ``z``) is sampled on
    ``t_j = j / samples``, and

    * I: maximum of ``c`` — fish: tail deflected to its right side (``+y``:
      with ``x`` head → tail and ``z`` dorsal, the right side is ``+y``);
      human: feet up (dorsal, ``+z``);
    * II: first crossing of the mid value ``(max c + min c) / 2`` after I,
      going down (fish: right → left; human: dorsal → ventral);
    * III: minimum of ``c`` (fish left, human ventral);
    * IV: first crossing of the mid value after III, going up.

    Parameters
    ----------
    deformation : Deformation
        A method prepared on a body (``pose(t)``; ``map_points`` when ``tip`` is given).
    kind : {"fish", "human"} or Body
        Body family (or a body, whose ``kind`` is used); sets the bending axis.
    samples : int
        Number of grid times over the cycle (≥ 8).
    tip : array_like, shape (3,), optional
        Prone point to follow instead of the last skeleton point (m, body frame).

    Returns
    -------
    dict of str to float
        ``{"I": t_I, "II": t_II, "III": t_III, "IV": t_IV}``, times in [0, 1),
        ready as ``marks`` of :func:`plot_error_curves`.  Extrema are refined
        by a parabola through the three samples around the grid extremum and
        crossings by linear interpolation, so each time is within one grid
        step ``1 / samples`` of the true one.

    Raises
    ------
    ConfigError
        For an unknown kind or too few samples.
    MotionError
        When the tip does not move (no extremum to find).
    """
    body_axis = getattr(kind, "bend_axis", None)  # a Body: its own bend plane
    kind = getattr(kind, "kind", kind)
    if kind not in BEND_AXIS:
        raise ConfigError(f"kind = {kind!r}: expected one of {sorted(BEND_AXIS)}")
    if int(samples) != samples or samples < 8:
        raise ConfigError(f"samples = {samples!r}: expected an integer ≥ 8")
    samples = int(samples)
    w = BEND_AXIS[kind] if body_axis is None else int(body_axis)
    t = np.arange(samples) / samples
    if tip is not None:
        P0 = np.asarray(tip, dtype=np.float64).reshape(1, 3)
        c = np.array([deformation.map_points(P0, float(ti))[0, w] for ti in t])
    else:
        c = np.array([np.asarray(deformation.pose(float(ti)).skeleton)[-1, w] for ti in t])
    scale = max(float(np.abs(c).max()), 1e-3)
    if not np.all(np.isfinite(c)) or np.ptp(c) <= 1e-9 * scale:
        raise MotionError(
            f"{getattr(deformation, 'name', 'deformation')}: the tip does not move in the "
            "bending plane, so the time steps I-IV are undefined; check the motion amplitudes"
        )
    i_max, i_min = int(np.argmax(c)), int(np.argmin(c))
    g = c - 0.5 * (c.max() + c.min())
    out = {
        "I": _peak_time(c, i_max),
        "II": _crossing_time(g, i_max, down=True),
        "III": _peak_time(-c, i_min),
        "IV": _crossing_time(g, i_min, down=False),
    }
    return {k: float(v % 1.0) for k, v in out.items()}


def _peak_time(c: np.ndarray, j: int) -> float:
    """Time of the maximum near sample ``j`` of periodic samples ``c``: parabola vertex."""
    n = len(c)
    a, b, d = c[(j - 1) % n], c[j], c[(j + 1) % n]
    curv = a - 2.0 * b + d
    delta = 0.0 if curv >= 0 else float(np.clip(0.5 * (a - d) / curv, -0.5, 0.5))
    return (j + delta) / n


def _crossing_time(g: np.ndarray, start: int, *, down: bool) -> float:
    """First sign change of periodic samples ``g`` after ``start``, linearly interpolated."""
    n = len(g)
    gs = np.roll(g, -start)
    a, b = gs, np.roll(gs, -1)
    hit = (a > 0) & (b <= 0) if down else (a < 0) & (b >= 0)
    k = int(np.flatnonzero(hit)[0])
    return (start + k + a[k] / (a[k] - b[k])) / n


# --------------------------------------------------------------------------- error curves

def plot_error_curves(
    results: Sequence,
    path,
    *,
    quantities: Sequence[str] = ("length", "volume", "area"),
    marks: Mapping[str, float] | None = None,
    close_cycle: bool = True,
    title: str | None = None,
    figsize: tuple | None = None,
    dpi: int = 100,
) -> Path:
    """Errors of one or more methods over one cycle (paper Figs 5, 6, 8, 10).

    Parameters
    ----------
    results : sequence of CycleResult
        Measured cycles, overlaid one line per method (colour by method name).
    path : str or os.PathLike
        PNG file to write; its folder must exist.
    quantities : sequence of {"length", "volume", "area"}
        One panel each: length error, volume error, surface deviation (% of
        the prone value, METHODS §1).
    marks : mapping of str to float, optional
        Time steps to mark as vertical lines with their labels, e.g. the
        output of :func:`characteristic_times`.
    close_cycle : bool
        Repeat the frame at ``t = 0`` at ``t = 1`` (the motion is periodic),
        so the curves span the whole cycle.
    title : str, optional
        Figure title.
    figsize : (float, float), optional
        Inches; default 4.2 wide per panel by 3.4 high.
    dpi : int
        Pixels per inch.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ConfigError
        For an unknown quantity.
    OutputError
        When there is nothing to plot or the file cannot be written.

    Notes
    -----
    The ideal value of every error is 0 (drawn as the yellow line).
    """
    quantities = tuple(quantities)
    for q in quantities:
        if q not in QUANTITIES:
            raise ConfigError(f"quantities: {q!r} is unknown; expected some of {list(QUANTITIES)}")
    if not quantities:
        raise ConfigError("quantities: empty; name at least one of 'length', 'volume', 'area'")
    results = [r for r in results if len(r.metrics)]
    if not results:
        raise OutputError(f"{path}: no measured frames to plot; run at least one method")
    fig = _figure(figsize or (4.2 * len(quantities), 3.4), dpi)
    axes = fig.subplots(1, len(quantities), squeeze=False)[0]
    colors = _method_colors([r.method for r in results])
    for ax, q in zip(axes, quantities, strict=True):
        col, label = QUANTITIES[q]
        ax.axhline(0.0, color=IDEAL_COLOR, lw=3.0, label="ideal", zorder=1)
        for r, color in zip(results, colors, strict=True):
            t, y = r.column("t"), r.column(col)
            if close_cycle and len(t) > 1 and t[0] == 0.0:
                t, y = np.append(t, 1.0), np.append(y, y[0])
            ax.plot(t, y, color=color, lw=1.6, label=r.method, zorder=2)
        _mark_steps(ax, marks)
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel("t (cycle)")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", fontsize="small")
    if title:
        fig.suptitle(title)
    return _save(fig, path)


def plot_static_n_study(
    table: Mapping[str, tuple],
    path,
    *,
    marks: Mapping[str, float] | None = None,
    figsize: tuple = (9.0, 3.6),
    dpi: int = 100,
) -> Path:
    """Volume error and surface deviation for several static ``N`` and the dynamic one (Fig 13).

    Parameters
    ----------
    table : mapping of str to (t, volume_err, area_dev)
        Per run label: cycle times (n,), volume error (n,) and surface
        deviation (n,) in %.  A label containing ``"dynamic"`` is drawn thick
        and light blue, as in the paper.
    path : str or os.PathLike
        PNG file to write.
    marks : mapping of str to float, optional
        Time steps I–IV to mark.
    figsize : (float, float)
        Inches.
    dpi : int
        Pixels per inch.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ConfigError
        When an entry is not three 1D arrays of one length.
    OutputError
        When ``table`` is empty or the file cannot be written.
    """
    if not table:
        raise OutputError(f"{path}: the N study table is empty; add at least one run")
    rows = {}
    for label, entry in table.items():
        try:
            t, vol, area = (np.asarray(a, dtype=np.float64) for a in entry)
        except (TypeError, ValueError) as exc:
            raise ConfigError(f"N study {label!r}: expected (t, volume_err, area_dev)") from exc
        if not (t.ndim == 1 and t.shape == vol.shape == area.shape):
            raise ConfigError(f"N study {label!r}: t, volume_err and area_dev must be 1D arrays "
                              f"of one length; received {t.shape}, {vol.shape}, {area.shape}")
        rows[str(label)] = (t, vol, area)
    static = [k for k in rows if "dynamic" not in k.lower()]
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    style = {k: {"color": cmap(0.85 * i / max(len(static) - 1, 1)), "lw": 1.3}
             for i, k in enumerate(static)}
    style.update({k: {"color": "deepskyblue", "lw": 2.6} for k in rows if k not in style})
    fig = _figure(figsize, dpi)
    axes = fig.subplots(1, 2)
    for ax, (i, ylabel) in zip(axes, ((1, "volume error (%)"), (2, "surface deviation (%)")),
                               strict=True):
        ax.axhline(0.0, color=IDEAL_COLOR, lw=3.0, zorder=1)
        for label, row in rows.items():
            ax.plot(row[0], row[i], label=label, zorder=2, **style[label])
        _mark_steps(ax, marks)
        ax.set_xlim(0.0, 1.0)
        ax.set_xlabel("t (cycle)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    axes[0].set_title("A", loc="left")
    axes[1].set_title("B", loc="left")
    axes[1].legend(loc="best", fontsize="small")
    return _save(fig, path)


# --------------------------------------------------------------------------- shaded bodies

def default_views(kind: str, bend_axis: int | None = None) -> tuple[str, str]:
    """Views of a motion sheet: anterior, and the view onto the bend plane.

    Fish bending laterally: dorsal view; human swimmers and fish bending
    dorsoventrally (``bend_axis`` 2): lateral view.
    """
    if kind not in BEND_AXIS:
        raise ConfigError(f"kind = {kind!r}: expected one of {sorted(BEND_AXIS)}")
    w = BEND_AXIS[kind] if bend_axis is None else int(bend_axis)
    return ("anterior", "dorsal") if w == 1 else ("anterior", "lateral")


def plot_motion_sheet(
    body,
    poses: Mapping[str, object],
    path,
    *,
    views: Sequence[str] | None = None,
    shade: np.ndarray | None = None,
    color=BODY_COLOR,
    figsize: tuple | None = None,
    dpi: int = 100,
) -> Path:
    """One motion cycle at its time steps, one column per step and one row per view (Figs 4/7/9).

    Parameters
    ----------
    body : Body
        The prone body (faces, kind, and the default shade ``body.V``).
    poses : mapping of str to Pose
        Step label (``"I"`` …) → pose, in column order.
    path : str or os.PathLike
        PNG file to write.
    views : sequence of str, optional
        Row views; default :func:`default_views` of the body's kind and bend plane.
    shade : ndarray, shape (n, 3), optional
        Vertices drawn as the light grey shade behind each pose (default the
        prone body; pass another model's pose for Fig 14A/B).
    color : matplotlib colour
        Surface colour of the poses.
    figsize : (float, float), optional
        Inches; default 3 in per column, row heights following the views'
        aspect ratios.
    dpi : int
        Pixels per inch.

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    Every panel has an equal aspect; the limits of a row are common to all its
    panels (the union over the shade and every pose), so sizes compare
    directly.  Panel titles read ``"I t=0.25"``.
    """
    if not poses:
        raise OutputError(f"{path}: no poses to draw; pass at least one time step")
    views = tuple(views) if views is not None else default_views(body.kind, body.bend_axis)
    if not views:
        raise ConfigError("views: empty; name at least one of 'dorsal', 'lateral', 'anterior'")
    for v in views:
        get_view(v)
    shade = body.V if shade is None else shade
    steps = list(poses)
    limits = [view_limits([shade] + [poses[s].V for s in steps], v) for v in views]
    ratios = [max((lv[1] - lv[0]) / (lu[1] - lu[0]), 0.2) for lu, lv in limits]
    if figsize is None:
        col_w = 3.0
        figsize = (col_w * len(steps) + 0.6, sum(col_w * r + 0.6 for r in ratios) + 0.3)
    fig = _figure(figsize, dpi)
    grid = fig.add_gridspec(len(views), len(steps), height_ratios=ratios)
    for i, (view, lim) in enumerate(zip(views, limits, strict=True)):
        vw = get_view(view)
        for j, step in enumerate(steps):
            ax = fig.add_subplot(grid[i, j])
            pose = poses[step]
            render_view(ax, shade, body.F, vw, color=SHADE_COLOR, zorder=1)
            render_view(ax, pose.V, body.F, vw, color=color, zorder=2)
            set_view_limits(ax, lim, vw)
            ax.tick_params(labelsize="x-small")
            if i == 0:
                ax.set_title(f"{step} t={float(pose.t):.2f}")
            if j == 0:
                ax.set_ylabel(f"{view}\n{AXIS_LABELS[vw.axes[1]]}", fontsize="small")
            else:
                ax.tick_params(labelleft=False)
            if i == len(views) - 1 or views[i + 1] != view:
                ax.set_xlabel(AXIS_LABELS[vw.axes[0]], fontsize="small")
    return _save(fig, path)


def plot_backbones(
    curves: Mapping[str, Mapping[str, np.ndarray]],
    path,
    *,
    bend_axis: int = 2,
    steps: Sequence[str] | None = None,
    colors: Mapping[str, str] | None = None,
    ends: tuple[str, str] | None = ("S", "H"),
    figsize: tuple | None = None,
    dpi: int = 100,
) -> Path:
    """Backbone lines of several models at the time steps, in the bending plane (Fig 14C).

    Parameters
    ----------
    curves : mapping of str to mapping of str to ndarray, shape (k, 3)
        Model label → step label → backbone points (m, body frame), e.g. from
        shoulder to hip.
    path : str or os.PathLike
        PNG file to write.
    bend_axis : {1, 2}
        Bending coordinate drawn vertically (2, ``z``, for the human).
    steps : sequence of str, optional
        Panels in order; default every step that occurs, in order of appearance.
    colors : mapping of str to colour, optional
        Line colour per model label.
    ends : (str, str) or None
        Labels written at the first and last point of the first model's line.
    figsize : (float, float), optional
        Inches; default 3.2 per panel, the height following the curves' aspect.
    dpi : int
        Pixels per inch.

    Returns
    -------
    Path
        ``path``.
    """
    if bend_axis not in (1, 2):
        raise ConfigError(f"bend_axis = {bend_axis!r}: the bending coordinate is 1 (y, fish) "
                          "or 2 (z, human)")
    if not curves:
        raise OutputError(f"{path}: no backbone curves to draw")
    checked = {}
    for label, by_step in curves.items():
        checked[label] = {}
        for s, c in by_step.items():
            c = np.asarray(c, dtype=np.float64)
            if c.ndim != 2 or c.shape[1] != 3 or len(c) < 2:
                raise ConfigError(f"backbone {label!r} at {s!r}: expected (k, 3) points with "
                                  f"k >= 2, received shape {c.shape}")
            checked[label][s] = c
    if steps is None:
        steps = list(dict.fromkeys(s for by_step in checked.values() for s in by_step))
    steps = list(steps)
    if not steps:
        raise OutputError(f"{path}: the backbone curves name no time steps")
    labels = list(checked)
    palette = _method_colors(labels)
    colors = {lab: (colors or {}).get(lab, palette[i]) for i, lab in enumerate(labels)}
    pts = np.concatenate([c for by_step in checked.values() for c in by_step.values()])
    lo, hi = pts[:, [0, bend_axis]].min(axis=0), pts[:, [0, bend_axis]].max(axis=0)
    pad = 0.08 * float(max(hi - lo)) or 1e-3
    span = (hi - lo) + 2 * pad
    ratio = float(np.clip(span[1] / span[0], 0.25, 2.0))
    fig = _figure(figsize or (3.2 * len(steps), 3.2 * ratio + 1.0), dpi)
    axes = fig.subplots(1, len(steps), squeeze=False)[0]
    for ax, s in zip(axes, steps, strict=True):
        first = True
        for lab in labels:
            c = checked[lab].get(s)
            if c is None:
                continue
            ax.plot(c[:, 0], c[:, bend_axis], color=colors[lab], lw=1.8, label=lab)
            ax.plot(c[[0, -1], 0], c[[0, -1], bend_axis], "o", color=colors[lab], ms=3.5)
            if ends and first:
                for p, text in ((c[0], ends[0]), (c[-1], ends[1])):
                    ax.annotate(text, (p[0], p[bend_axis]), textcoords="offset points",
                                xytext=(3, 4),
                                fontsize="small")
                first = False
        ax.set_xlim(lo[0] - pad, hi[0] + pad)
        ax.set_ylim(lo[1] - pad, hi[1] + pad)
        ax.set_aspect("equal", adjustable="box")
        ax.set_title(s)
        ax.set_xlabel(AXIS_LABELS[0], fontsize="small")
        ax.tick_params(labelsize="x-small")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel(AXIS_LABELS[bend_axis], fontsize="small")
    axes[0].legend(loc="best", fontsize="x-small")
    return _save(fig, path)


def plot_defects(
    body,
    pose,
    metrics,
    path,
    *,
    view: str,
    zoom_center=None,
    zoom_radius: float | None = None,
    on_top: bool = False,
    color=BODY_COLOR,
    figsize: tuple | None = None,
    dpi: int = 100,
) -> Path:
    """A frame with its folded and self-intersecting faces in red, with an optional close-up.

    Parameters
    ----------
    body : Body
        The prone body (faces).
    pose : Pose
        The frame.
    metrics : FrameMetrics
        Its measures; ``fold_faces`` and ``intersecting_faces`` are highlighted.
    path : str or os.PathLike
        PNG file to write.
    view : {"dorsal", "lateral", "anterior"}
        Viewing direction.
    zoom_center : array_like, shape (3,), optional
        Point of the close-up (m, body frame), e.g. a knee or hip landmark
        moved to the frame (paper Figs 11/12); adds a second panel.
    zoom_radius : float, optional
        Half width of the close-up (m); default a tenth of the body length.
    on_top : bool
        Draw the highlighted faces once more above the body, so that defects on
        the far side show too.
    color : matplotlib colour
        Surface colour.
    figsize : (float, float), optional
        Inches; default 6 by 3.6, 10 by 3.6 with a close-up.
    dpi : int
        Pixels per inch.

    Returns
    -------
    Path
        ``path``.
    """
    vw = get_view(view)
    V, F = np.asarray(pose.V, dtype=np.float64), body.F
    hl = np.union1d(np.asarray(metrics.fold_faces, dtype=np.int64),
                    np.asarray(metrics.intersecting_faces, dtype=np.int64))
    zoom = zoom_center is not None
    fig = _figure(figsize or ((10.0 if zoom else 6.0), 3.6), dpi)
    axes = fig.subplots(1, 2 if zoom else 1, squeeze=False,
                        width_ratios=[1.6, 1] if zoom else None)[0]
    full = view_limits([V], vw)
    panels = [(axes[0], full)]
    if zoom:
        uv, _ = project(np.asarray(zoom_center, dtype=np.float64).reshape(1, 3), vw)
        r = float(zoom_radius) if zoom_radius is not None else 0.1 * float(np.ptp(V[:, 0]))
        if not r > 0:
            raise ConfigError(f"zoom_radius = {zoom_radius!r}: expected a positive length in m")
        (u, v) = uv[0]
        panels.append((axes[1], ((u - r, u + r), (v - r, v + r))))
        axes[0].add_patch(Rectangle((u - r, v - r), 2 * r, 2 * r, fill=False, ec="k", lw=0.8,
                                    ls="--", zorder=5))
    for ax, lim in panels:
        render_view(ax, V, F, vw, color=color, highlight_faces=hl, zorder=1)
        if on_top and hl.size:
            render_view(ax, V, F[hl], vw, color=HIGHLIGHT, cull=False, zorder=2)
        set_view_limits(ax, lim, vw)
        ax.set_xlabel(AXIS_LABELS[vw.axes[0]], fontsize="small")
        ax.set_ylabel(AXIS_LABELS[vw.axes[1]], fontsize="small")
        ax.tick_params(labelsize="x-small")
    si = int(metrics.self_intersections)
    si_text = "self-intersections not checked" if si < 0 else f"{si} self-intersecting pairs"
    if si > 0 and int(metrics.self_intersections_added) != si:
        si_text += f" ({int(metrics.self_intersections_added)} added by the motion)"
    axes[0].set_title(f"frame {metrics.frame}, t={float(pose.t):.3f}: {metrics.folds} folds, "
                      f"{si_text}", fontsize="small")
    if zoom:
        axes[1].set_title("close-up", fontsize="small")
    return _save(fig, path)


def write_animation(
    body,
    poses: Iterable,
    path,
    *,
    view: str,
    fps: float = 10,
    limits: tuple | None = None,
    shade: bool = True,
    color=BODY_COLOR,
    figsize: tuple = (6.0, 3.0),
    dpi: int = 80,
) -> Path:
    """An animated GIF of a cycle in one view, limits fixed over the frames.

    Parameters
    ----------
    body : Body
        The prone body (faces; its vertices are the shade).
    poses : iterable of Pose
        Frames in order.
    path : str or os.PathLike
        GIF file to write.
    view : {"dorsal", "lateral", "anterior"}
        Viewing direction.
    fps : float
        Frames per second.
    limits : ((u_min, u_max), (v_min, v_max)), optional
        Fixed drawing limits (m).  Without them the poses are first collected
        to find their common limits; pass limits to stream a long sequence.
    shade : bool
        Draw the prone body as a light grey shade behind.
    color : matplotlib colour
        Surface colour.
    figsize : (float, float)
        Inches.
    dpi : int
        Pixels per inch; a frame is ``figsize × dpi`` pixels.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputError
        Without frames, without Pillow, or when the file cannot be written.
    """
    vw = get_view(view)
    if not (np.isfinite(fps) and fps > 0):
        raise ConfigError(f"fps = {fps!r}: expected a positive number of frames per second")
    try:
        from PIL import Image
    except ImportError as exc:   # pragma: no cover - Pillow comes with matplotlib
        raise OutputError(f"{path}: writing a GIF needs Pillow; install it (pip install "
                          "pillow)") from exc
    if limits is None:
        poses = list(poses)
        limits = view_limits([body.V] + [p.V for p in poses], vw)
    fig = _figure(figsize, dpi)
    canvas = fig.canvas
    ax = fig.add_subplot()
    images = []
    for pose in poses:
        ax.cla()
        if shade:
            render_view(ax, body.V, body.F, vw, color=SHADE_COLOR, zorder=1)
        render_view(ax, pose.V, body.F, vw, color=color, zorder=2)
        set_view_limits(ax, limits, vw)
        ax.set_title(f"t={float(pose.t):.3f}", fontsize="small")
        ax.set_xlabel(AXIS_LABELS[vw.axes[0]], fontsize="small")
        ax.set_ylabel(AXIS_LABELS[vw.axes[1]], fontsize="small")
        ax.tick_params(labelsize="x-small")
        canvas.draw()
        rgb = np.asarray(canvas.buffer_rgba())[..., :3]
        images.append(Image.fromarray(rgb).convert("P", palette=Image.Palette.ADAPTIVE))
    if not images:
        raise OutputError(f"{path}: no frames to animate")
    target = Path(path)
    with atomic_path(target) as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=max(int(round(1000.0 / fps)), 10), loop=0)
    return target


# --------------------------------------------------------------------------- helpers

# --------------------------------------------------------------------------- bench
#: Per-frame figures of the bench's scaling plot: figure name → (label, colour).
BENCH_PATHS = {
    "reference_pass": ("V @ R.T + t", "black"),
    "fish_length_corrected": ("length-corrected fish", "tab:red"),
    "skin_stretched": ("skin-stretched", "tab:orange"),
    "volume_corrected": ("volume-corrected", "tab:green"),
    "hybrid": ("hybrid", "tab:purple"),
    "measures": ("measures", "tab:blue"),
}


def plot_bench(result: Mapping, path: str | os.PathLike, *, figsize=(12.6, 4.4),
               dpi: int = 100) -> Path:
    """The ratios of ``undulate bench`` against their targets, and the time per frame by size.

    Parameters
    ----------
    result : mapping
        What :func:`undulate.bench.run_bench` returns (or its JSON read back).
    path : str or os.PathLike
        PNG to write.
    figsize, dpi
        Figure size (inches) and resolution.

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    Left: each target ratio as the share of its budget it uses (value over bound;
    bound over value for ``naive_over_fish``, a lower bound), on a log axis, green
    when met and red when not, the value and the target written beside it, a black
    line across the bar from the smallest to the largest of its interleaved pairs'
    ratios (``result["spread"]``); the budget is the line at 1.  Right, when the run
    measured the scaling: per-frame time (ms) against triangles, log-log, with a line
    of slope 1 through the reference pass at the largest size.
    """
    targets = result.get("targets", {})
    names = [k for k, v in targets.items() if v.get("value") is not None]
    if not names:
        raise ConfigError("plot_bench: the result has no target ratios; run the bench first")
    scal = {k: v for k, v in result.get("scaling", {}).items() if k.isdigit()}
    fig = _figure(figsize, dpi)
    axes = fig.subplots(1, 2 if len(scal) > 1 else 1, squeeze=False)[0]
    ax = axes[0]
    share, colors = [], []
    for k in names:
        op, bound = targets[k]["target"].split()
        v, b = float(targets[k]["value"]), float(bound)
        share.append(b / v if op == ">=" else v / b)
        colors.append("tab:green" if targets[k].get("met") else "tab:red")
    y = np.arange(len(names))[::-1]
    ax.barh(y, share, color=colors, height=0.6)
    spread = result.get("spread", {})
    for yi, k in zip(y, names, strict=True):  # the pairs' min to max, as the bar's share
        sp = spread.get(k)
        if sp and sp.get("min") and sp.get("max"):
            op, bound = targets[k]["target"].split()
            ends = [float(bound) / sp["max"], float(bound) / sp["min"]] if op == ">=" else [
                sp["min"] / float(bound), sp["max"] / float(bound)]
            ax.plot(ends, [yi, yi], color="black", lw=1.0)
    ax.axvline(1.0, color="black", lw=1.5)
    for yi, k, sh in zip(y, names, share, strict=True):
        note = f"{float(targets[k]['value']):.3g}  ({targets[k]['target']})"
        ax.text(max(sh, 1.0) * 1.1, yi, note, va="center", fontsize=7)
    ax.set_xscale("log")
    lo = min(min(share), 0.3) / 2
    ax.set_xlim(lo, max(max(share), 1.0) * 12)
    ax.set_yticks(y, names, fontsize=8)
    ax.set_xlabel("share of the target used (value / bound; 1: the target)")
    ax.set_title(f"undulate bench at {int(result.get('faces', 0)):,} triangles", fontsize=10)
    if len(scal) > 1:
        ax = axes[1]
        sizes = sorted(scal, key=int)
        faces = np.array([float(scal[n].get("faces", int(n))) for n in sizes])
        for key, (label, color) in BENCH_PATHS.items():
            t = np.array([scal[n].get(key) or np.nan for n in sizes], dtype=float) * 1e3
            if np.all(np.isnan(t)):
                continue
            ax.plot(faces, t, "o-", label=label, color=color,
                    lw=2.5 if key == "reference_pass" else 1.5)
        ref = np.array([float(scal[n]["reference_pass"]) for n in sizes]) * 1e3
        ax.plot(faces, ref[-1] * faces / faces[-1], ":", color="gray", label="slope 1")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("triangles")
        ax.set_ylabel("time per frame (ms)")
        ax.legend(fontsize=7, ncol=2)
        ax.set_title("cost against mesh size", fontsize=10)
    return _save(fig, path)


def _figure(figsize, dpi) -> Figure:
    """A figure with its own Agg canvas and constrained layout."""
    fig = Figure(figsize=figsize, dpi=dpi, layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: str | os.PathLike) -> Path:
    """Write ``fig`` as PNG to ``path`` atomically (pixel size ``figsize × dpi``)."""
    target = Path(path)
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format="png", dpi=fig.dpi)
    return target


def _method_colors(labels: Sequence[str]) -> list:
    """A colour per label: the method's own when known, else the next unused one."""
    spare = iter(_OTHER_COLORS * (len(labels) // len(_OTHER_COLORS) + 1))
    return [METHOD_COLORS.get(lab) or next(spare) for lab in labels]


def _mark_steps(ax, marks: Mapping[str, float] | None) -> None:
    """Vertical dashed lines at the time steps with their labels above the axes."""
    for label, tm in (marks or {}).items():
        ax.axvline(float(tm), color="0.45", ls="--", lw=0.9, zorder=1.5)
        ax.text(float(tm), 1.01, str(label), transform=ax.get_xaxis_transform(),
                ha="center", va="bottom", fontsize="small")
