"""The preview of a body: side and top views, with head, back, axes and notes."""

from figure_cases import assert_png, ellipsoid

from undulate.atomic import atomic_path
from undulate.outputs.figures.preview import PREVIEW_DPI, PREVIEW_SIZE, plot_preview

SHAPE = (round(PREVIEW_SIZE[1] * PREVIEW_DPI), round(PREVIEW_SIZE[0] * PREVIEW_DPI))


def test_side_and_top_views_are_drawn(tmp_path):
    V, F = ellipsoid()
    p = tmp_path / "fish.png"
    with atomic_path(p) as tmp:
        plot_preview(V, F, tmp, name="ellipsoid", notes=["axial '+x' -> x (given)"],
                     unsure=["LOW confidence: back"])
    img = assert_png(p, SHAPE)
    assert img[..., :3].std() > 0.05


def test_without_notes_and_in_model_units(tmp_path):
    V, F = ellipsoid()
    p = tmp_path / "raw.png"
    plot_preview(V * 100, F, p, unit="model units")
    img = assert_png(p, SHAPE)
    assert img[..., :3].std() > 0.05
