"""The landmarks figure of a body, drawn from its vertices, faces and points."""

import numpy as np
from figure_cases import assert_png, ellipsoid

from undulate.outputs.figures.landmarks import plot_landmarks


def test_front_and_side_views(tmp_path):
    V, F = ellipsoid()
    points = {"knees": np.array([[0.1, 0.01, 0.0], [0.1, -0.01, 0.0]]),
              "head_top": np.array([-0.2, 0.0, 0.0]), "T7_skin": np.array([-0.1, 0.0, 0.04])}
    p = tmp_path / "lm.png"
    plot_landmarks(V, F, points, p, title="ellipsoid", reference={"neck": np.zeros(3)})
    img = assert_png(p, (10 * 110, 8 * 110))
    assert img[..., :3].std() > 0.05
