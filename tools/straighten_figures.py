"""Figures and numbers of METHODS §2.5: straightening a known bend, and a model that came bent.

    .venv/bin/python tools/straighten_figures.py --shark vtk_shark.ply \
        [--dolphin LowPolyDolphin.stl] [--out docs/figures]

- The VTK hammerhead (shared/data/external, faces turned outward as ``prepare`` does) at
  3.5 m, bent by the default wave at t = 0, 1/8, 1/4, 3/8 and along C-start-like arcs of
  radius 1.0 L and 0.7 L, then straightened: the largest and rms vertex distance from the
  straight original (fractions of L), the length and volume change; the midline from
  cross-sections alone (``symmetric=False``) beside it.
- With ``--dolphin``: a model that came bent, arched up and down (the low-poly dolphin of
  the MIT-licensed NeumannKelvin.jl repository, see METHODS §2.5), at 2.5 m, straightened
  in the dorsoventral plane: curvature before and after, length and volume change, the
  side view before and after.

Writes ``straighten.png``, ``straighten_dolphin.png`` and ``data/straighten.json``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import undulate  # noqa: E402
from undulate.body import straighten as S  # noqa: E402
from undulate.body.midline.curve import arc_midline, bend_along, unbend  # noqa: E402
from undulate.body.midline.find import find_midline  # noqa: E402
from undulate.config import validate  # noqa: E402
from undulate.errors import MeshDefectError  # noqa: E402
from undulate.mesh.io.read import load_mesh  # noqa: E402
from undulate.mesh.measures import volume  # noqa: E402
from undulate.motion.build import fish_wave  # noqa: E402

SHARK_LENGTH = 3.5  # m
DOLPHIN_LENGTH = 2.5  # m, along the input's axis (the bent extent)


def _errors(U, V0, L):
    e = np.linalg.norm(U - V0, axis=1) / L
    return float(e.max()), float(np.sqrt((e**2).mean()))


def shark_cases(path: Path):
    """The hammerhead, straight (body frame, nose at x = 0), and its known bends."""
    V, F = load_mesh(path)
    F = F[:, ::-1]  # wound inward as found
    body = undulate.fish_body(V, F, axial="+x", dorsal="+y", unit=SHARK_LENGTH / np.ptp(V[:, 0]))
    L = SHARK_LENGTH
    V0 = body.V - [body.V[:, 0].min(), 0.0, 0.0]
    motion = undulate.fish_deformation(body, fish_wave(validate({}), body))
    cases = {f"default wave, t = {t}": motion.pose(t).V for t in (0.0, 0.125, 0.25, 0.375)}
    for R in (1.0, 0.7):
        cases[f"arc, R = {R} L"] = bend_along(V0, arc_midline(1.2 * L, R * L), x0=-0.05 * L)
    return body, V0, cases


def shark_figures(path: Path, out: Path) -> dict:
    """Straighten the hammerhead's known bends; write ``straighten.png``; return the numbers."""
    body, V0, cases = shark_cases(path)
    L, F = SHARK_LENGTH, body.F
    rows = {}
    for name, P in cases.items():
        r = S.straighten(P, F)
        worst, rms = _errors(r.V, V0, L)
        try:
            sec = find_midline(P, F, symmetric=False)
            U, _, s = unbend(P, sec)
            U[:, 0] -= s.min()
            sec_worst = _errors(U, V0, L)[0]
        except MeshDefectError:
            sec_worst = None
        rows[name] = {
            "max_error_L": worst, "rms_error_L": rms,
            "sections_only_max_error_L": sec_worst,
            "length_change": r.length_change,
            "volume_change_vs_bent": r.volume_change,
            "volume_change_vs_original": volume(r.V, F) / volume(V0, F) - 1.0,
            "curvature_before_L": r.curvature_before * L,
            "curvature_after_L": r.curvature_after * L,
            "mirror_residual_L": r.midline.mirror_residual / L, "clean": r.clean,
        }
        dv = rows[name]["volume_change_vs_original"]
        print(f"{name}: max {worst:.2e} L, rms {rms:.2e} L (sections alone: "
              f"{'refused' if sec_worst is None else f'{sec_worst:.3g} L'}), "
              f"length {r.length_change:+.2e}, volume {dv:+.2e} against the original")
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5))
    for ax, name in zip(axes, ("default wave, t = 0.25", "arc, R = 0.7 L"), strict=True):
        P = cases[name]
        r = S.straighten(P, F)
        sec = find_midline(P, F, symmetric=False) if name.startswith("default") else None
        ax.plot(P[:, 0], P[:, 1], ".", ms=1, color="0.6", label=f"bent ({name})")
        ax.plot(r.midline.B[:, 0], r.midline.B[:, 1], "-", color="C3", lw=1,
                label="midline found (mirror symmetry)")
        if sec is not None:
            ax.plot(sec.B[:, 0], sec.B[:, 1], "--", color="C2", lw=1,
                    label="midline from cross-sections alone")
        dy = float(P[:, 1].max() - V0[:, 1].min()) + 0.1
        ax.plot(r.V[:, 0], r.V[:, 1] + dy, ".", ms=1, color="C0",
                label=f"straightened (+{dy:.2f} m)")
        ax.plot(V0[:, 0], V0[:, 1] + dy, ".", ms=0.4, color="k", alpha=0.3, label="original")
        ax.set_aspect("equal")
        ax.legend(fontsize=6, loc="lower right")
        ax.set_title(f"VTK hammerhead, 3.5 m, {name}: every vertex back within "
                     f"{rows[name]['max_error_L']:.1e} L", fontsize=8)
        ax.set_xlabel("x (m)", fontsize=7)
        ax.set_ylabel("y (m)", fontsize=7)
        ax.tick_params(labelsize=6)
    fig.tight_layout()
    fig.savefig(out / "straighten.png", dpi=100)
    plt.close(fig)
    return rows


def dolphin_figure(path: Path, out: Path) -> dict:
    """Straighten the arched dolphin; write ``straighten_dolphin.png``; return the numbers."""
    V, F = load_mesh(path)
    body = undulate.fish_body(V, F, axial="+y", dorsal="+z",
                              unit=DOLPHIN_LENGTH / np.ptp(V[:, 1]), bend="dorsoventral")
    r = S.straighten(body.V, body.F, bend="dorsoventral")
    Lb = r.length_before
    row = {
        "triangles": int(len(F)), "length_before_m": r.length_before,
        "length_after_m": r.length_after,
        "length_change": r.length_change, "volume_change": r.volume_change,
        "curvature_before_L": r.curvature_before * Lb, "curvature_after_L": r.curvature_after * Lb,
        "folds": len(r.folds), "flipped_faces": r.flipped_faces,
        "midline": r.midline.source,
    }
    print("dolphin:", "; ".join(r.report()))
    again = find_midline(r.V, body.F, bend="dorsoventral")
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.2), sharey=True)
    V0 = body.V - [body.V[:, 0].min(), 0.0, 0.0]
    m = r.midline
    x0 = body.V[:, 0].min()
    axes[0].plot(V0[:, 0], V0[:, 2], ".", ms=1.5, color="0.5")
    axes[0].plot(m.B[:, 0] - x0, m.B[:, 1], "-", color="C3", lw=1)
    axes[0].set_title(f"as drawn: max |κ|·L = {row['curvature_before_L']:.2f}", fontsize=8)
    axes[1].plot(r.V[:, 0], r.V[:, 2], ".", ms=1.5, color="C0")
    axes[1].plot(again.B[:, 0], again.B[:, 1], "-", color="C3", lw=1)
    axes[1].set_title(f"straightened: max |κ|·L = {row['curvature_after_L']:.2f}, length "
                      f"{100 * r.length_change:+.1g} %, volume {100 * r.volume_change:+.2f} %",
                      fontsize=8)
    for ax in axes:
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)", fontsize=7)
        ax.tick_params(labelsize=6)
    axes[0].set_ylabel("z (m)", fontsize=7)
    fig.suptitle("low-poly dolphin (NeumannKelvin.jl, MIT) at 2.5 m, straightened dorsoventrally;"
                 " red: the midline found", fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "straighten_dolphin.png", dpi=100)
    plt.close(fig)
    return row


def main(argv=None) -> int:
    """Command line: write the figures and ``data/straighten.json`` under ``--out``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--shark", type=Path, required=True)
    ap.add_argument("--dolphin", type=Path)
    ap.add_argument("--out", type=Path, default=Path("docs/figures"))
    a = ap.parse_args(argv)
    (a.out / "data").mkdir(parents=True, exist_ok=True)
    record = {"shark": shark_figures(a.shark, a.out)}
    if a.dolphin is not None:
        record["dolphin"] = dolphin_figure(a.dolphin, a.out)
    (a.out / "data" / "straighten.json").write_text(json.dumps(record, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
