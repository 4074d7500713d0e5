"""The torso backbone of the rigid chain and of the hybrid over the cycle (paper Fig 14C).

The curves (:func:`backbone_curves`), their table (:func:`write_backbone_table`) and
their figure in the bending plane, one panel per time step (:func:`plot_backbones`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_write_bytes
from undulate.deform.human.hybrid import HybridDeformation
from undulate.errors import ConfigError, OutputError
from undulate.outputs.figures.render import AXIS_LABELS
from undulate.outputs.figures.style import method_colors, new_figure, save_png
from undulate.vocabulary import DORSAL, HIP, HYBRID, RIGID, SHOULDER


def backbone_curves(deformation_hybrid: HybridDeformation, deformation_rigid,
                    times=(0.0, 0.25, 0.5, 0.75)) -> dict:
    """Backbones S → H of a rigid chain and of the hybrid at the given times (paper Fig 14C).

    Parameters
    ----------
    deformation_hybrid : HybridDeformation
        The hybrid method.
    deformation_rigid : Deformation
        A chain method (rigid, skin-stretched or volume-corrected) on the same body; its
        torso is the straight bone from the shoulder to the hip pivot.
    times : sequence of float
        Cycle times.

    Returns
    -------
    dict
        ``{"rigid": {t: P}, "hybrid": {t: P}}`` with ``P`` (k, 3) body-frame points from
        S to H (the rigid bone sampled at the same arc lengths), the format of
        :func:`plot_backbones`.
    """
    out = {RIGID: {}, HYBRID: {}}
    for t in times:
        t = float(t)
        s, P = deformation_hybrid.backbone(t)
        out[HYBRID][t] = P
        piv = deformation_rigid.pose(t).skeleton
        S, H = piv[SHOULDER], piv[HIP]
        out[RIGID][t] = S + (s / s[-1])[:, None] * (H - S)
    return out


def write_backbone_table(path, curves: Mapping) -> Path:
    """Write backbone curves as CSV with columns ``model, t, s, x, z`` (s: arc length from S, m).

    Parameters
    ----------
    path : str or os.PathLike
        CSV file to write.
    curves : mapping
        Model → time → points (k, 3), as from :func:`backbone_curves`.

    Returns
    -------
    Path
        ``path``.
    """
    lines = ["model,t,s,x,z"]
    for model, by_t in curves.items():
        for t, P in by_t.items():
            P = np.asarray(P, dtype=np.float64)
            s = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
            rows = np.column_stack([s, P[:, 0], P[:, DORSAL]])
            lines += [f"{model},{float(t):.6g},{a:.9g},{b:.9g},{c:.9g}" for a, b, c in rows]
    return atomic_write_bytes(path, ("\n".join(lines) + "\n").encode())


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
    palette = method_colors(labels)
    colors = {lab: (colors or {}).get(lab, palette[i]) for i, lab in enumerate(labels)}
    pts = np.concatenate([c for by_step in checked.values() for c in by_step.values()])
    lo, hi = pts[:, [0, bend_axis]].min(axis=0), pts[:, [0, bend_axis]].max(axis=0)
    pad = 0.08 * float(max(hi - lo)) or 1e-3
    span = (hi - lo) + 2 * pad
    ratio = float(np.clip(span[1] / span[0], 0.25, 2.0))
    fig = new_figure(figsize or (3.2 * len(steps), 3.2 * ratio + 1.0), dpi)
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
    return save_png(fig, path)
