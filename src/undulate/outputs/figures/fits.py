"""The figures of the fits to measurements: the kick against markers, the wave against midlines.

Drawn from what :func:`undulate.motion.fit_kick.kick_fit_curves` and
:func:`undulate.motion.fit_wave.wave_fit_curves` return (METHODS §8).
"""

from __future__ import annotations

from pathlib import Path

from undulate.motion.fit_kick import KickFitCurves
from undulate.motion.fit_wave import WaveFitCurves
from undulate.outputs.figures.style import new_figure, save_png

__all__ = ["plot_kick_fit", "plot_wave_fit"]

#: Resolution of the fit figures (pixels per inch).
FIT_DPI = 120


def plot_kick_fit(curves: KickFitCurves, path) -> Path:
    """Plot every measured angle and the heave against its fitted series over cycle time.

    Parameters
    ----------
    curves : KickFitCurves
        From :func:`undulate.motion.fit_kick.kick_fit_curves`.
    path : str or Path
        Image file (PNG); written under a temporary name, then renamed.

    Returns
    -------
    Path
    """
    fig = new_figure((12, 6), FIT_DPI, layout=None)
    axes = fig.subplots(2, 3, sharex=True)
    for ax, (name, y, fitted, unit, r, harmonics) in zip(axes.flat, curves.channels,
                                                        strict=True):
        ax.plot(curves.phase, y, "o", ms=2.5, color="0.4", label="data")
        ax.plot(curves.grid, fitted, "-", color="C3", lw=1.5, label="fit")
        ax.set_title(f"{name}: H = {harmonics}, RMS residual {r:.2f} {unit}", fontsize=9)
        ax.set_ylabel(unit)
    for ax in axes[1]:
        ax.set_xlabel("cycle time t (heave phase 0)")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle(f"dolphin kick fitted at {curves.frequency:.3g} Hz over "
                 f"{curves.cycles:.1f} cycles", fontsize=10)
    fig.tight_layout()
    return save_png(fig, path)


def plot_wave_fit(curves: WaveFitCurves, path) -> Path:
    """Plot data against both fits: lateral offset over time at four nodes, and midlines.

    Parameters
    ----------
    curves : WaveFitCurves
        From :func:`undulate.motion.fit_wave.wave_fit_curves`.
    path : str or Path
        Image file (PNG); written under a temporary name, then renamed.

    Returns
    -------
    Path
    """
    fig = new_figure((11, 4.2), FIT_DPI, layout=None)
    axes = fig.subplots(1, 2)
    ax = axes[0]
    for j, (i, tau, w, classic, tabulated) in enumerate(curves.nodes):
        col = f"C{j}"
        ax.plot(tau, 1e3 * w, "o", ms=3, color=col, label=f"node {i + 1} data")
        ax.plot(tau, 1e3 * classic, "-", color=col, lw=1)
        ax.plot(tau, 1e3 * tabulated, "--", color=col, lw=1)
    ax.set_xlabel("time (s)")
    ax.set_ylabel("lateral offset from the fix point's line (mm)")
    ax.set_title(f"data (dots), classic (solid, {curves.classic_explained:.1%}), "
                 f"tabulated (dashed, {curves.tabulated_explained:.1%})", fontsize=9)
    ax.legend(fontsize=7, ncol=2)
    ax = axes[1]
    for j, (phase, X, w, Xg, classic, tabulated) in enumerate(curves.midlines):
        col = f"C{j}"
        ax.plot(1e3 * X, 1e3 * w, "o", ms=3, color=col, label=f"t = {phase:.2f}")
        ax.plot(1e3 * Xg, 1e3 * classic, "-", color=col, lw=1)
        ax.plot(1e3 * Xg, 1e3 * tabulated, "--", color=col, lw=1)
    ax.set_xlabel("X from the fix point (mm)")
    ax.set_ylabel("w (mm)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.legend(fontsize=7)
    ax.set_title(f"midlines over one cycle, L = {1e3 * curves.length:.1f} mm, "
                 f"F = {curves.frequency:.3g} Hz", fontsize=9)
    fig.tight_layout()
    return save_png(fig, path)
