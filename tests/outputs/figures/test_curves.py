"""Curves over the cycle: the time steps of a toy motion, error curves, the static-N study."""

import numpy as np
import pytest
from figure_cases import Wag, assert_png, ellipsoid_body

from undulate.cycle import run_cycle
from undulate.errors import ConfigError, MotionError, OutputError
from undulate.outputs.figures import curves


@pytest.fixture(scope="module")
def body():
    return ellipsoid_body()


def cyc_dist(a, b):
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


def test_characteristic_times_of_a_rigid_wag(body):
    wag = Wag(body)
    n = 200
    for tip in (None, body.landmarks["tail"]):
        times = curves.characteristic_times(wag, "fish", samples=n, tip=tip)
        assert list(times) == ["I", "II", "III", "IV"]
        # tail y = 0.2 sin(0.3 sin 2 pi t): max at 1/4, down-crossing 1/2, min 3/4, up 0
        for key, exact in zip(times, (0.25, 0.5, 0.75, 0.0), strict=True):
            assert cyc_dist(times[key], exact) <= 1.0 / n
    # the same on a fine grid is sharper than one step of the coarse one
    fine = curves.characteristic_times(wag, body, samples=997)
    assert cyc_dist(fine["III"], 0.75) < 1e-3


def test_characteristic_times_follow_the_tip_not_the_grid(body):
    class Shifted(Wag):
        def angle(self, t):
            return 0.3 * np.sin(2 * np.pi * (t - 0.1)) + 0.05     # offset: mid value is not 0

    times = curves.characteristic_times(Shifted(body), "fish", samples=64)
    for key, exact in zip(times, (0.35, 0.6, 0.85, 0.1), strict=True):
        assert cyc_dist(times[key], exact) <= 1.0 / 64


def test_characteristic_times_reject_a_still_tip_and_bad_settings(body):
    with pytest.raises(MotionError, match="does not move"):
        curves.characteristic_times(Wag(body, amplitude=0.0), "fish", samples=16)
    with pytest.raises(ConfigError, match="kind"):
        curves.characteristic_times(Wag(body), "bird")
    with pytest.raises(ConfigError, match="samples"):
        curves.characteristic_times(Wag(body), "fish", samples=3)


@pytest.fixture(scope="module")
def results(body):
    wag = Wag(body)
    return [run_cycle(body, wag, frames=8, intersections="none", progress=False)]


def test_error_curves_png(tmp_path, body, results):
    marks = curves.characteristic_times(Wag(body), "fish", samples=64)
    p = curves.plot_error_curves(results, tmp_path / "errors.png", marks=marks,
                                 figsize=(9.0, 3.0), dpi=50)
    assert p == tmp_path / "errors.png"
    assert_png(p, (150, 450))
    p = curves.plot_error_curves(results, tmp_path / "vol.png", quantities=("volume",), dpi=40)
    assert_png(p, (round(3.4 * 40), round(4.2 * 40)))
    with pytest.raises(ConfigError, match="quantities"):
        curves.plot_error_curves(results, tmp_path / "x.png", quantities=("mass",))
    with pytest.raises(OutputError):
        curves.plot_error_curves([], tmp_path / "x.png")
    with pytest.raises(OutputError, match="does not exist"):
        curves.plot_error_curves(results, tmp_path / "missing" / "x.png")


def test_rounding_level_covers_the_errors_of_a_rigid_motion(body, results):
    level = curves.rounding_level(len(body.F))
    assert level == pytest.approx(100 * 4 * np.finfo(float).eps * np.sqrt(len(body.F)))
    for col in ("length_error_pct", "volume_error_pct", "area_deviation_pct"):
        errors = np.abs(results[0].column(col))   # a rotation changes nothing but rounding
        assert errors.max() < level and errors.max() > 0 or col == "length_error_pct"


def method_pixels(path, method):
    """Pixels of a PNG within a small distance of the method's line colour."""
    from matplotlib.colors import to_rgb
    from matplotlib.image import imread

    from undulate.outputs.figures.style import method_colors
    rgb = imread(path)[..., :3]
    return int((np.abs(rgb - np.array(to_rgb(method_colors([method])[0]))).sum(axis=-1)
                < 0.25).sum())


def test_error_curves_draw_rounding_as_a_band(tmp_path, body, results):
    from dataclasses import replace

    from matplotlib.image import imread
    rounding = curves.plot_error_curves(results, tmp_path / "r.png", quantities=("volume",),
                                        dpi=60)
    band = (np.abs(imread(rounding)[..., :3] - 0.82).sum(axis=-1) < 0.03).sum()
    legend_only = method_pixels(rounding, results[0].method)   # the legend's sample line
    assert band > 1000 and legend_only < 40
    r = results[0]
    real = replace(r, metrics=[replace(m, volume_error_pct=0.1 * np.sin(2 * np.pi * m.t))
                               for m in r.metrics])
    curve = curves.plot_error_curves([real], tmp_path / "c.png", quantities=("volume",), dpi=60)
    assert method_pixels(curve, r.method) > 200 + legend_only


def test_static_n_study_png(tmp_path):
    t = np.linspace(0, 1, 21)
    table = {f"N={n}": (t, np.sin(2 * np.pi * t) / n, np.cos(2 * np.pi * t) / n) for n in (1, 2)}
    table["dynamic"] = (t, 0 * t, 0.1 * t)
    p = curves.plot_static_n_study(table, tmp_path / "n.png", marks={"I": 0.25}, dpi=40)
    assert_png(p, (round(3.6 * 40), round(9.0 * 40)))
    with pytest.raises(ConfigError, match="one length"):
        curves.plot_static_n_study({"N=1": (t, t[:-1], t)}, tmp_path / "bad.png")
