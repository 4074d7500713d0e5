"""Figures and the orthographic renderer, headless, on a small ellipsoid and a toy motion."""

import numpy as np
import pytest
import trimesh
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.image import imread
from PIL import Image

from undulate.body.body import Body
from undulate.cycle import run_cycle
from undulate.deform.pose import Deformation, Pose
from undulate.errors import ConfigError, MotionError, OutputError
from undulate.outputs.figures import backbones, curves, sheets, style
from undulate.outputs.figures.render import project, render_view, set_view_limits
from undulate.planar import rotate_in_plane

SEMI = np.array([0.2, 0.025, 0.04])      # 0.4 x 0.05 x 0.08 m ellipsoid


def ellipsoid(centre=(0.0, 0.0, 0.0)):
    m = trimesh.creation.icosphere(3)
    return m.vertices * SEMI + np.asarray(centre), np.asarray(m.faces, dtype=np.int64)


@pytest.fixture(scope="module")
def body():
    V, F = ellipsoid()
    lm = {"nose": np.array([-0.2, 0.0, 0.0]), "tail": np.array([0.2, 0.0, 0.0]),
          "fix_point": np.zeros(3)}
    return Body(kind="fish", V=V, F=F, landmarks=lm, name="ellipsoid")


class Wag(Deformation):
    """Rigid rotation about the centre in the x-y plane by 0.3 sin(2 pi t)."""

    name = "wag"

    def __init__(self, body, amplitude=0.3):
        self.body, self.amplitude = body, amplitude

    def angle(self, t):
        return self.amplitude * np.sin(2 * np.pi * t)

    def map_points(self, P0, t):
        return rotate_in_plane(np.asarray(P0, dtype=np.float64), self.angle(t), 1)

    def pose(self, t):
        lm = self.body.landmarks
        sk = np.linspace(lm["nose"], lm["tail"], 11)
        a = self.angle(t)
        return Pose(t=t, V=self.map_points(self.body.V, t), skeleton=self.map_points(sk, t),
                    bend_angle=np.full(len(self.body.V), a))


def red_mask(img):
    rgb = img[..., :3]
    return (rgb[..., 0] > 0.45) & (rgb[..., 1] < 0.15) & (rgb[..., 2] < 0.15)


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


def cyc_dist(a, b):
    d = abs(a - b) % 1.0
    return min(d, 1.0 - d)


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


def assert_png(path, shape):
    assert path.exists() and path.stat().st_size > 0
    img = imread(path)
    assert img.shape[:2] == shape
    assert not list(path.parent.glob(".*.tmp"))            # no temporary left behind
    return img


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


def test_static_n_study_png(tmp_path):
    t = np.linspace(0, 1, 21)
    table = {f"N={n}": (t, np.sin(2 * np.pi * t) / n, np.cos(2 * np.pi * t) / n) for n in (1, 2)}
    table["dynamic"] = (t, 0 * t, 0.1 * t)
    p = curves.plot_static_n_study(table, tmp_path / "n.png", marks={"I": 0.25}, dpi=40)
    assert_png(p, (round(3.6 * 40), round(9.0 * 40)))
    with pytest.raises(ConfigError, match="one length"):
        curves.plot_static_n_study({"N=1": (t, t[:-1], t)}, tmp_path / "bad.png")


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
