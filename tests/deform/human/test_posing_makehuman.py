"""Posing MakeHuman's standing base body (CC0, tests/data/makehuman), a body no rule was made on.

Its rig's joints were placed by the model's makers. They are carried to the posed body
with the skin around each (``tools/carry_landmark_refs.py``, the least-squares rigid
motion of the vertices around the joint), and the automatic landmarks of the posed body
are measured against them.
"""

import numpy as np
import pytest

from conftest import load_tool
from undulate.body.landmarks_auto import find_landmarks
from undulate.body.pose_check import measure_pose
from undulate.body.standing import standing_landmarks
from undulate.deform.human.posing import ARM_ANGLE, GAP, Crossings, pose_streamline
from undulate.mesh.measures import volume


@pytest.fixture(scope="module")
def posed(makehuman):
    V, F, joints = makehuman
    res = pose_streamline(V, F, standing_landmarks(V, F, where="makehuman"))
    carry = load_tool("carry_landmark_refs")
    rig = {k: np.array([carry.carry_point(p, V, res.V, False)[0] for p in P])
           for k, P in joints.items()}
    return V, F, res, rig


def test_the_pose_keeps_the_volume_and_adds_no_crossing(posed):
    V, F, res, _ = posed
    v0 = volume(V, F)
    assert abs(volume(res.V, F) - v0) <= 1e-12 * v0
    assert np.all(res.arm_angle >= ARM_ANGLE - 1e-9)
    assert min(res.gaps.values()) >= GAP
    assert len(Crossings(V, F).added(res.V)) == 0
    assert measure_pose(res.V, F).pose == "streamline"


def test_automatic_landmarks_against_the_rig(posed):
    """Within 3 cm of the rig's joints: wrists, elbows, hips and ankles.

    Not the knees (9.0 cm) and shoulders (7.3 cm), which miss along the axis as on the
    SMPL bodies (docs/your-swimmer.md); the hips, whose references elsewhere are the
    trochanter's outline, are 1.3 cm from this rig's hip joints.
    """
    _, F, res, rig = posed
    got = find_landmarks(res.V, F, sections=800)
    for name in ("wrists", "elbows", "hips", "ankles"):
        miss = np.linalg.norm(got[name] - rig[name], axis=1)
        assert np.all(miss < 0.03), (name, miss)
