"""The torso backbone of the rigid chain and of the hybrid over the cycle (paper Fig 14C)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_write_bytes
from undulate.deform.human.hybrid import HybridDeformation
from undulate.vocabulary import DORSAL, HIP, SHOULDER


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
        :func:`undulate.outputs.figures.plots.plot_backbones`.
    """
    out = {"rigid": {}, "hybrid": {}}
    for t in times:
        t = float(t)
        s, P = deformation_hybrid.backbone(t)
        out["hybrid"][t] = P
        piv = deformation_rigid.pose(t).skeleton
        S, H = piv[SHOULDER], piv[HIP]
        out["rigid"][t] = S + (s / s[-1])[:, None] * (H - S)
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
