"""Shared by the figure tests: a small ellipsoid body, a toy motion, and checks of the images."""

import numpy as np
import trimesh
from matplotlib.image import imread

from undulate.body.body import Body
from undulate.deform.pose import Deformation, Pose
from undulate.planar import rotate_in_plane

SEMI = np.array([0.2, 0.025, 0.04])      # 0.4 x 0.05 x 0.08 m ellipsoid


def ellipsoid(centre=(0.0, 0.0, 0.0)):
    m = trimesh.creation.icosphere(3)
    return m.vertices * SEMI + np.asarray(centre), np.asarray(m.faces, dtype=np.int64)


def ellipsoid_body():
    """The ellipsoid as a fish body with its nose, tail and fix point."""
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


def assert_png(path, shape):
    assert path.exists() and path.stat().st_size > 0
    img = imread(path)
    assert img.shape[:2] == shape
    assert not list(path.parent.glob(".*.tmp"))            # no temporary left behind
    return img
