"""Shaded bodies: motion sheets at the time steps, close-ups of defects, an animation.

Motion sheets at I–IV with the prone body as a shade (paper Figs 4, 7, 9, 14A/B) and
frames with folds and self-intersections in red (Figs 11, 12), drawn with the
orthographic views of :mod:`undulate.outputs.figures.render`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path
from undulate.errors import ConfigError, OutputError
from undulate.outputs.figures.render import (
    AXIS_LABELS,
    HIGHLIGHT,
    get_view,
    project,
    render_view,
    set_view_limits,
    view_limits,
)
from undulate.outputs.figures.style import BODY_COLOR, SHADE_COLOR, new_figure, save_png
from undulate.vocabulary import ANTERIOR_VIEW, BEND_AXIS, DORSAL_VIEW, LATERAL_VIEW

__all__ = ["MIN_GIF_DELAY_CS", "WIDE_VIEW_RATIO", "default_views", "gif_schedule",
           "panel_grid", "plot_defects", "plot_motion_sheet", "write_animation"]

#: Shortest GIF frame delay (centiseconds) that browsers honour: Chromium, Firefox and
#: Safari show a delay of 0 or 1 cs as 10 cs, so a faster GIF would play slower.
MIN_GIF_DELAY_CS = 2


# --------------------------------------------------------------------------- shaded bodies

def default_views(kind: str, bend_axis: int | None = None) -> tuple[str, str]:
    """Views of a motion sheet: anterior, and the view onto the bend plane.

    Fish bending laterally: dorsal view; human swimmers and fish bending
    dorsoventrally (``bend_axis`` 2): lateral view.
    """
    if kind not in BEND_AXIS:
        raise ConfigError(f"kind = {kind!r}: expected one of {sorted(BEND_AXIS)}")
    w = BEND_AXIS[kind] if bend_axis is None else int(bend_axis)
    return (ANTERIOR_VIEW, DORSAL_VIEW) if w == 1 else (ANTERIOR_VIEW, LATERAL_VIEW)


#: A view whose panels would be lower than this fraction of their width (the lateral view
#: of a kick, the dorsal view of a fish) is laid out with half the steps per row.
WIDE_VIEW_RATIO = 0.5


def panel_grid(steps: int, ratio: float) -> tuple[int, int]:
    """Rows and columns of one view's panels in a motion sheet.

    Parameters
    ----------
    steps : int
        Panels (time steps) of the view.
    ratio : float
        Height over width of the view's limits.

    Returns
    -------
    (int, int)
        One row of ``steps`` panels, or, for a view wider than tall by more than
        ``1 / WIDE_VIEW_RATIO`` (and two steps or more), rows of ``⌈steps / 2⌉``
        panels each twice as wide, so that the plane the body bends in is drawn at
        twice the scale.
    """
    if ratio >= WIDE_VIEW_RATIO or steps < 2:
        return 1, steps
    cols = -(-steps // 2)
    return -(-steps // cols), cols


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
        Inches; default 3 in per step across, row heights following the views'
        aspect ratios (a wide view's rows hold half the steps, twice as wide:
        :func:`panel_grid`).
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
    grids = [panel_grid(len(steps), r) for r in ratios]
    col_w = 3.0
    width = col_w * len(steps)   # inches of panels per row
    heights = [rows * (width / cols * r + 0.6)
               for (rows, cols), r in zip(grids, ratios, strict=True)]
    if figsize is None:
        figsize = (width + 0.6, sum(heights) + 0.3)
    fig = new_figure(figsize, dpi)
    outer = fig.add_gridspec(len(views), 1, height_ratios=heights)
    for i, (view, lim, (rows, cols)) in enumerate(zip(views, limits, grids, strict=True)):
        vw = get_view(view)
        inner = outer[i].subgridspec(rows, cols)
        for j, step in enumerate(steps):
            ax = fig.add_subplot(inner[j // cols, j % cols])
            pose = poses[step]
            render_view(ax, shade, body.F, vw, color=SHADE_COLOR, zorder=1)
            render_view(ax, pose.V, body.F, vw, color=color, zorder=2)
            set_view_limits(ax, lim, vw)
            ax.tick_params(labelsize="x-small")
            if i == 0 or rows > 1:
                ax.set_title(f"{step} t={float(pose.t):.2f}", fontsize="medium" if i == 0
                             else "small")
            if j % cols == 0:
                ax.set_ylabel(f"{view}\n{AXIS_LABELS[vw.axes[1]]}", fontsize="small")
            else:
                ax.tick_params(labelleft=False)
            if j // cols == rows - 1 or j + cols >= len(steps):
                ax.set_xlabel(AXIS_LABELS[vw.axes[0]], fontsize="small")
    return save_png(fig, path)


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
    # matplotlib loads with the first figure, not with undulate (about 1 s of every start)
    from matplotlib.patches import Rectangle

    vw = get_view(view)
    V, F = np.asarray(pose.V, dtype=np.float64), body.F
    hl = np.union1d(np.asarray(metrics.fold_faces, dtype=np.int64),
                    np.asarray(metrics.intersecting_faces, dtype=np.int64))
    zoom = zoom_center is not None
    fig = new_figure(figsize or ((10.0 if zoom else 6.0), 3.6), dpi)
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
    return save_png(fig, path)


def gif_schedule(frames: int, period: float) -> tuple[np.ndarray, np.ndarray]:
    """Phases and delays of a GIF that plays one cycle of ``period`` seconds in real time.

    GIF delays are whole centiseconds.  The cycle is shown as ``n`` frames at the
    phases ``j / n`` (``n = frames``, or fewer when a frame would last under
    :data:`MIN_GIF_DELAY_CS`), and frame j lasts ``r(100 T (j+1)/n) − r(100 T j/n)``
    cs with ``r(x) = ⌊x + ½⌋``: every frame starts within 5 ms of its true time,
    and the loop lasts the period rounded to the centisecond.

    Parameters
    ----------
    frames : int
        Frames of the cycle (at most this many are shown).
    period : float
        Period of the motion (s), ``1 / f_Hz``.

    Returns
    -------
    phases : ndarray of float, shape (n,)
        Phases in ``[0, 1)`` of the frames to draw.
    delays : ndarray of int, shape (n,)
        Their delays (centiseconds), each at least :data:`MIN_GIF_DELAY_CS`.
    """
    if not (np.isfinite(period) and period > 0):
        raise ConfigError(f"period = {period!r}: expected a positive number of seconds")
    cs = 100.0 * float(period)
    n = max(1, min(int(frames), int(cs // MIN_GIF_DELAY_CS)))
    starts = np.floor(cs * np.arange(n + 1) / n + 0.5).astype(np.int64)
    delays = np.diff(starts)
    delays[-1] = max(delays[-1], MIN_GIF_DELAY_CS)  # a cycle under 2 cs: one frame of 2 cs
    return np.arange(n) / n, delays


def write_animation(
    body,
    poses: Iterable,
    path,
    *,
    view: str,
    fps: float = 10,
    delays: Sequence[int] | None = None,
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
        Frames per second, when ``delays`` is not given (rounded to whole
        centiseconds per frame, as GIF stores them).
    delays : sequence of int, optional
        Delay of each frame in centiseconds (see :func:`gif_schedule`).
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
    fig = new_figure(figsize, dpi)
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
    if delays is None:
        delays = [max(int(round(100.0 / fps)), MIN_GIF_DELAY_CS)] * len(images)
    if len(delays) != len(images):
        raise ConfigError(f"delays: {len(delays)} given for {len(images)} frames; give one "
                          "per frame")
    target = Path(path)
    with atomic_path(target) as tmp:   # Pillow takes milliseconds and stores centiseconds
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:],
                       duration=[10 * int(d) for d in delays], loop=0)
    return target
