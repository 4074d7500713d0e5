"""The figures of the fits, drawn from curves given by hand: sizes, titles, no file left."""

import numpy as np
from figure_cases import assert_png

from undulate.motion.fit_kick import JOINTS, KickFitCurves
from undulate.motion.fit_wave import WaveFitCurves
from undulate.outputs.figures.fits import plot_kick_fit, plot_wave_fit


def kick_curves():
    phase = np.linspace(0.0, 1.0, 50, endpoint=False)
    grid = np.linspace(0.0, 1.0, 400)
    channels = [("heave", 20 * np.sin(2 * np.pi * phase), 20 * np.sin(2 * np.pi * grid), "mm",
                 0.5, 1)]
    channels += [(n, 10 * np.cos(2 * np.pi * phase), 10 * np.cos(2 * np.pi * grid), "deg",
                  0.2, 2) for n in JOINTS]
    return KickFitCurves(phase=phase, grid=grid, channels=tuple(channels), frequency=2.0,
                         cycles=4.0)


def wave_curves():
    tau = np.linspace(0.0, 2.0, 100)
    X = np.linspace(-0.08, 0.32, 200)
    nodes = tuple((i, tau, 0.01 * np.sin(4 * np.pi * tau), 0.01 * np.sin(4 * np.pi * tau),
                   0.01 * np.sin(4 * np.pi * tau)) for i in (0, 8, 14, 20))
    Xn = np.linspace(-0.08, 0.32, 21)
    midlines = tuple((t, Xn, 0.02 * np.sin(8 * Xn - t), X, 0.02 * np.sin(8 * X - t),
                      0.02 * np.sin(8 * X - t)) for t in (0.0, 0.25, 0.5, 0.75))
    return WaveFitCurves(nodes=nodes, midlines=midlines, classic_explained=0.98,
                         tabulated_explained=0.99, length=0.4, frequency=2.0)


def test_kick_fit_png(tmp_path):
    p = plot_kick_fit(kick_curves(), tmp_path / "kick.png")
    assert p == tmp_path / "kick.png"
    img = assert_png(p, (6 * 120, 12 * 120))
    assert img[..., :3].std() > 0.05                  # not blank


def test_wave_fit_png(tmp_path):
    p = plot_wave_fit(wave_curves(), tmp_path / "wave.png")
    img = assert_png(p, (round(4.2 * 120), 11 * 120))
    assert img[..., :3].std() > 0.05
