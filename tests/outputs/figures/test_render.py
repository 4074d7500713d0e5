"""The orthographic renderer, headless: pixels where the vertices project, highlights, order."""

import numpy as np
import pytest
from figure_cases import ellipsoid, red_mask
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from undulate.outputs.figures.render import project, render_view, set_view_limits


def draw(V, F, view, limits, *, size=(4.0, 2.0), dpi=100, **kw):
    """Render on an axes filling the whole figure; return the RGBA pixels."""
    fig = Figure(figsize=size, dpi=dpi)
    canvas = FigureCanvasAgg(fig)
    ax = fig.add_axes([0, 0, 1, 1])
    ax.set_axis_off()
    render_view(ax, V, F, view, **kw)
    set_view_limits(ax, limits, view)
    ax.set_aspect("auto")
    canvas.draw()
    return np.asarray(canvas.buffer_rgba()).astype(float) / 255.0


@pytest.mark.parametrize("view", ["dorsal", "lateral", "anterior"])
def test_body_pixels_lie_where_the_vertices_project(view):
    V, F = ellipsoid(centre=(0.05, 0.02, -0.01))
    V = V @ np.array([[np.cos(0.4), np.sin(0.4), 0], [-np.sin(0.4), np.cos(0.4), 0], [0, 0, 1]])
    (u0, u1), (v0, v1) = limits = ((-0.3, 0.3), (-0.15, 0.15))
    img = draw(V, F, view, limits, size=(6.0, 3.0))
    h, w = img.shape[:2]
    ys, xs = np.nonzero(img[..., :3].min(axis=2) < 0.98)
    uv, _ = project(V, view)
    if view == "anterior":        # a true view from the head: y grows to the left
        px = (u1 - uv[:, 0]) / (u1 - u0) * w
    else:
        px = (uv[:, 0] - u0) / (u1 - u0) * w
    py = (v1 - uv[:, 1]) / (v1 - v0) * h
    assert abs(xs.min() - px.min()) <= 2 and abs(xs.max() + 1 - px.max()) <= 2
    assert abs(ys.min() - py.min()) <= 2 and abs(ys.max() + 1 - py.max()) <= 2


def test_highlighted_faces_are_red_and_others_are_not():
    V, F = ellipsoid()
    limits = ((-0.25, 0.25), (-0.1, 0.1))
    top = np.argsort(-V[F].mean(axis=1)[:, 2])[:30]        # faces facing the dorsal viewer
    assert not red_mask(draw(V, F, "dorsal", limits)).any()
    assert red_mask(draw(V, F, "dorsal", limits, highlight_faces=top)).sum() > 20
    bottom = np.argsort(V[F].mean(axis=1)[:, 2])[:30]      # hidden under the body
    assert not red_mask(draw(V, F, "dorsal", limits, highlight_faces=bottom)).any()


def test_painter_draws_the_nearer_body_over_the_farther():
    Va, F = ellipsoid(centre=(0, 0, 0.0))
    Vb, _ = ellipsoid(centre=(0.05, 0, 0.1))              # above: nearer in the dorsal view
    V, FF = np.vstack([Va, Vb]), np.vstack([F, F + len(Va)])
    limits = ((-0.3, 0.3), (-0.15, 0.15))
    near, far = np.arange(len(F), 2 * len(F)), np.arange(len(F))
    centre = (slice(145, 155), slice(320, 330))            # pixel of (0.02, 0) in both bodies
    img = draw(V, FF, "dorsal", limits, size=(6.0, 3.0), highlight_faces=near)
    assert red_mask(img[centre]).all()
    # reversed face order: the depth sort, not the input order, decides
    img = draw(V, FF[::-1].copy(), "dorsal", limits, size=(6.0, 3.0),
               highlight_faces=len(FF) - 1 - far)
    assert not red_mask(img[centre]).any()
