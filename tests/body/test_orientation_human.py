"""The human rules (H1-H3) find a human's frame in any unit and rotation, or refuse.

The built-in swimmer (streamline) is put in its body frame, turned by every other of
the 24 axis permutations (each in one of m, cm and mm, in turn) and by a seeded
random rotation, and moved off the origin; the VTK human (standing) in its own frame
in m and mm.  Every decision must be decided and right: the head found between
the arms, the legs' spread across the axis, the heel and the toes.  A body with its
feet cut off, whose back no foot can tell, must leave the back undecided.
"""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from test_orientation_invariance import ROTATIONS

from undulate.body.frame import BodyFrame
from undulate.body.orientation import guess_orientation
from undulate.body.orientation_human import body_pieces, head_between_arms
from undulate.body.swimmer import bundled_swimmer_dir
from undulate.mesh.io.read import load_mesh

UNITS = (1.0, 100.0, 1000.0)  # m, cm, mm
SAMPLES = 3000
X, Z = np.eye(3)[0], np.eye(3)[2]


@pytest.fixture(scope="module")
def swimmer():
    V, F = load_mesh(bundled_swimmer_dir() / "female_streamline.stl")
    V = BodyFrame.from_axes("-z", "+y").to_body(V)
    return V - V.mean(axis=0), F


def _cases():
    rng = np.random.default_rng(29)
    rand = [Rotation.random(random_state=int(rng.integers(1 << 31))).as_matrix()
            for _ in range(1)]
    return [(UNITS[i % 3], R) for i, R in enumerate(ROTATIONS[:24:2] + rand)]


def _wrong(g, R) -> list[str]:
    """The decisions undecided or wrong, with the guess's vectors turned back by ``R``."""
    a, d = R.T @ g.axial_vector, R.T @ g.dorsal_vector
    right = {"body axis": abs(a @ X) > 0.9, "head": a @ X > 0.9, "plane": abs(d @ Z) > 0.9,
             "back": d @ Z > 0.9}
    return [f"{x.name}: {x.verdict()}" for x in g.decisions
            if not (x.decided and right[x.name])]


def test_swimmer_in_every_unit_and_rotation(swimmer):
    V, F = swimmer
    L = np.ptp(V[:, 0])
    for s, R in _cases():
        g = guess_orientation(s * (V @ R.T + L * np.array([0.7, -1.3, 0.4])), F, kind="human",
                              samples=SAMPLES)
        assert _wrong(g, R) == [], (s, _wrong(g, R))


def test_standing_vtk_human_in_two_units(external):
    V, F = load_mesh(external / "vtk_Human.vtp")
    R = BodyFrame.from_axes("-z", "-y").R  # body -> file rows
    for s in UNITS[::2]:
        g = guess_orientation(s * V, F, kind="human", samples=SAMPLES)
        assert _wrong(g, R.T) == [], (s, _wrong(g, R.T))


def test_without_feet_the_back_is_undecided(swimmer):
    V, F = swimmer
    keep = np.flatnonzero((V[F, 0] < V[:, 0].max() - 0.3).all(axis=1))  # no feet, shanks
    g = guess_orientation(V, F[keep], kind="human", samples=SAMPLES)
    assert not g.decision("back").decided, g.verdicts()
    assert g.undecided("dorsal") and not g.undecided("axial"), g.verdicts()


def test_the_head_between_the_arms_is_at_one_end_only(swimmer):
    V, F = swimmer
    pc = body_pieces(V, F, V.mean(axis=0), np.eye(3), float(np.ptp(V[:, 0])))
    hands, feet = head_between_arms(pc, 0), head_between_arms(pc, 1)
    # the head top to the shoulders: 13 % of the 2.2 m body; none at the feet
    assert hands == pytest.approx(0.13, abs=0.01) and feet == 0.0


def test_standing_makehuman_in_every_unit_and_rotation(makehuman):
    """A standing body's back from its toes: where they decide, the heel's bump is not read.

    MakeHuman's base body (tests/data/makehuman) stands with its feet flat; with the
    heel's bump read, the instep's rise on the front outvoted the toes whenever the
    axis was found 1-2° off the file's (undecided, 3.88× on the front).
    """
    V, F, _ = makehuman
    L = np.ptp(V[:, 0])
    for s, R in _cases():
        g = guess_orientation(s * (V @ R.T + L * np.array([0.7, -1.3, 0.4])), F, kind="human",
                              samples=SAMPLES)
        assert _wrong(g, R) == [], (s, _wrong(g, R))
