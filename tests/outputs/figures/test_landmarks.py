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


def test_views_in_the_mesh_s_own_axes_and_unit():
    # the swimmer of the shared data: fingertips towards +z, back +y, in millimetres
    from undulate.body.frame import BodyFrame
    from undulate.outputs.figures.landmarks import _input_views, unit_label

    frame = BodyFrame.from_axes("-z", "+y", unit="mm")
    (h1, v1, fh1, fv1, x1, y1), (h2, v2, fh2, fv2, x2, y2) = _input_views(frame, "mm")
    assert (x1, y1, x2, y2) == ("x (mm)", "z (mm)", "y (mm)", "z (mm)")
    P = np.array([[0.2, 0.03, -0.01], [1.0, -0.05, 0.02]])  # body frame, metres
    Q = frame.to_input(P)  # what the JSON holds
    np.testing.assert_allclose(np.c_[h1(P), v1(P), h2(P)], Q[:, [0, 2, 1]], rtol=1e-15)
    # the picture keeps its orientation: fingertips (input +z) up, back (+y) to the right
    assert not fv1 and not fh2
    assert unit_label("0.001") == "×0.001 m" and unit_label("cm") == "cm"
    # (drawn by `undulate landmarks --plot`: tests/commands/test_landmarks_command.py)
