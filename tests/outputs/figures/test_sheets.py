"""Shaded bodies: a motion sheet, the defects in red, an animation, of a toy motion."""

import numpy as np
import pytest
from figure_cases import Wag, assert_png, ellipsoid_body, red_mask
from matplotlib.image import imread
from PIL import Image

from undulate.cycle import run_cycle
from undulate.errors import ConfigError, OutputError
from undulate.outputs.figures import curves, sheets


@pytest.fixture(scope="module")
def body():
    return ellipsoid_body()


def test_motion_sheet_png(tmp_path, body):
    wag = Wag(body)
    times = curves.characteristic_times(wag, "fish", samples=64)
    poses = {k: wag.pose(t) for k, t in times.items()}
    p = sheets.plot_motion_sheet(body, poses, tmp_path / "sheet.png", figsize=(8.0, 4.0), dpi=50)
    img = assert_png(p, (200, 400))
    assert not red_mask(img).any()
    p = sheets.plot_motion_sheet(body, poses, tmp_path / "auto.png", views=("lateral",), dpi=30)
    assert imread(p).shape[1] == round((3.0 * 4 + 0.6) * 30)
    with pytest.raises(ConfigError, match="view"):
        sheets.plot_motion_sheet(body, poses, tmp_path / "x.png", views=("top",))


@pytest.mark.parametrize(("steps", "ratio", "grid"), [
    (4, 1.9, (1, 4)), (4, 0.5, (1, 4)),        # the anterior view of a swimmer: one row
    (4, 0.39, (2, 2)), (3, 0.2, (2, 2)),       # a kick seen from the side: twice the scale
    (5, 0.3, (2, 3)), (1, 0.1, (1, 1)),
])
def test_panel_grid_gives_a_wide_view_half_the_steps_per_row(steps, ratio, grid):
    rows, cols = sheets.panel_grid(steps, ratio)
    assert (rows, cols) == grid and rows * cols >= steps > (rows - 1) * cols


def test_defects_png_shows_the_defects_in_red(tmp_path, body):
    pose = Wag(body).pose(0.0)
    m = run_cycle(body, Wag(body), frames=1, intersections="none", progress=False).metrics[0]
    assert m.fold_faces.size == 0                           # a rigid motion folds nothing
    p = sheets.plot_defects(body, pose, m, tmp_path / "clean.png", view="dorsal", dpi=40)
    assert not red_mask(assert_png(p, (144, 240))).any()
    top = np.argsort(-pose.V[body.F].mean(axis=1)[:, 2])[:40]
    from dataclasses import replace
    bad = replace(m, folds=len(top), fold_faces=top)
    p = sheets.plot_defects(body, pose, bad, tmp_path / "bad.png", view="dorsal",
                            zoom_center=pose.V[body.F[top[0], 0]], zoom_radius=0.03, dpi=40)
    assert red_mask(assert_png(p, (144, 400))).sum() > 20


def test_animation_gif(tmp_path, body):
    wag = Wag(body)
    poses = (wag.pose(t) for t in np.arange(5) / 5)
    p = sheets.write_animation(body, poses, tmp_path / "wag.gif", view="dorsal", fps=5,
                               figsize=(4.0, 2.0), dpi=40)
    with Image.open(p) as im:
        assert im.format == "GIF" and im.n_frames == 5 and im.size == (160, 80)
    with pytest.raises(OutputError, match="no frames"):
        sheets.write_animation(body, [], tmp_path / "none.gif", view="dorsal")
    with pytest.raises(ConfigError, match="fps"):
        sheets.write_animation(body, [], tmp_path / "none.gif", view="dorsal", fps=0)


@pytest.mark.parametrize(("frames", "period", "shown"), [
    (40, 1.0, 40),      # the trout at 1 Hz: 2.5 cs a frame
    (40, 0.5, 25),      # the swimmer at 2 Hz: 40 frames would last 1.25 cs, under 2
    (7, 0.37, 7),       # delays that do not divide the period
    (40, 0.01, 1),      # a cycle shorter than the shortest delay
])
def test_gif_schedule_plays_the_period(frames, period, shown):
    phases, delays = sheets.gif_schedule(frames, period)
    assert len(phases) == len(delays) == shown
    np.testing.assert_allclose(phases, np.arange(shown) / shown)
    assert delays.min() >= sheets.MIN_GIF_DELAY_CS
    if shown > 1:   # every frame starts within half a centisecond of its true time
        starts = np.concatenate([[0], np.cumsum(delays)])
        assert np.abs(starts - 100 * period * np.arange(shown + 1) / shown).max() <= 0.5


def test_animation_gif_delays_read_back_as_the_period(tmp_path, body):
    wag = Wag(body)
    phases, delays = sheets.gif_schedule(3, 0.37)
    p = sheets.write_animation(body, (wag.pose(t) for t in phases), tmp_path / "real.gif",
                               view="dorsal", delays=delays, figsize=(2.0, 1.0), dpi=30)
    with Image.open(p) as im:
        read = []
        for k in range(im.n_frames):
            im.seek(k)
            read.append(im.info["duration"])
    assert read == [10 * int(d) for d in delays]
    assert abs(sum(read) / 1000 - 0.37) <= 0.005    # the period to the centisecond
