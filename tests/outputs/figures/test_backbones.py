"""The backbones figure of two models in the bending plane."""

import numpy as np
import pytest
from figure_cases import assert_png

from undulate.errors import ConfigError
from undulate.outputs.figures import backbones, style


def test_backbones_png(tmp_path):
    x = np.linspace(0.3, 0.9, 12)
    line = lambda a: np.column_stack([x, 0 * x, a * (x - 0.3) ** 2])  # noqa: E731
    curves = {"rigid": {s: line(a) for s, a in zip(style.STEPS, (1, 0, -1, 0), strict=True)},
              "hybrid": {s: line(0.5 * a) for s, a in zip(style.STEPS, (1, 0, -1, 0),
                                                          strict=True)}}
    p = backbones.plot_backbones(curves, tmp_path / "bb.png", figsize=(8.0, 2.0), dpi=50)
    assert_png(p, (100, 400))
    with pytest.raises(ConfigError, match="bend_axis = 0"):
        backbones.plot_backbones(curves, tmp_path / "x.png", bend_axis=0)
