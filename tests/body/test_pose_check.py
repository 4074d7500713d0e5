"""The pose check: the built-in swimmer passes; T-pose, A-pose, supine and turned bodies do not.

The posed bodies are the built-in swimmer with its arm vertices (reference part
labels) turned about the reference shoulder joint in the frontal plane, so the arm
angle they should measure is the one they were turned to.
"""

from pathlib import Path

import numpy as np
import pytest

from undulate.body.frame import BodyFrame
from undulate.body.pose_check import (
    ARM_ANGLE_MIN,
    check_pose,
    measure_pose,
    name_pose,
    separate_pieces,
)
from undulate.body.swimmer import bundled_swimmer_dir, read_landmarks, vertex_labels
from undulate.errors import LandmarkError
from undulate.mesh.repair.load import load_body_mesh

DATA = bundled_swimmer_dir()
FRAME = BodyFrame.from_axes("-z", "+y")
ROOT = Path(__file__).resolve().parents[2]
#: The public A-pose body of the shared data (beside the repository, or beside the folder
#: of work trees).
HUMAN_VTP = next((p / "shared" / "data" / "external" / "vtk_Human.vtp"
                  for p in (ROOT.parent, ROOT.parent.parent)
                  if (p / "shared" / "data" / "external" / "vtk_Human.vtp").is_file()), None)


@pytest.fixture(scope="module")
def swimmer():
    V, F = load_body_mesh(DATA / "female_streamline.stl")
    pts, _ = read_landmarks(DATA / "female_streamline.landmarks.json")
    ref = {k: FRAME.to_body(np.atleast_2d(v)) for k, v in pts.items()}
    labels = vertex_labels(F, np.load(DATA / "female_streamline.face_parts.npy"), len(V))
    return FRAME.to_body(V), F, ref, labels


def posed(swimmer, angle):
    """The swimmer with both arms turned to ``angle`` degrees from ``+x`` (0 = along the sides)."""
    V, _, ref, labels = swimmer
    W = V.copy()
    for s, sign in ((0, -1.0), (1, 1.0)):
        sel = (labels == 1) & (np.sign(V[:, 1]) == sign)
        S = ref["shoulders"][s]
        d = ref["fingertips"][s] - S
        now = np.arctan2(d[1], d[0])
        th = np.arctan2(sign * np.sin(np.radians(angle)), np.cos(np.radians(angle))) - now
        c, si = np.cos(th), np.sin(th)
        R = np.array([[c, -si, 0.0], [si, c, 0.0], [0.0, 0.0, 1.0]])
        W[sel] = (V[sel] - S) @ R.T + S
    return W


def test_builtin_swimmer_is_streamline(swimmer):
    V, F, ref, _ = swimmer
    rep = check_pose(V, F)
    assert rep.pose == "streamline"
    assert np.all(rep.arm_angle >= ARM_ANGLE_MIN)
    assert rep.leg_spread < 10 and np.all(rep.leg_bend < 15) and rep.axis_angle < 10
    assert rep.prone
    # the tips found are the reference tips (vertices; up to the neighbouring finger/toe)
    assert np.allclose(rep.tips["fingertips"][:, 0], ref["fingertips"][:, 0], atol=0.01)
    assert np.allclose(rep.tips["toes"][:, 0], ref["toes"][:, 0], atol=0.01)
    assert rep.tips["fingertips"][0, 1] < 0 < rep.tips["fingertips"][1, 1]


@pytest.mark.parametrize("angle, name", [(90.0, "T-pose"), (45.0, "A-pose"),
                                         (125.0, "arms raised part-way")])
def test_posed_arms_measured_and_refused(swimmer, angle, name):
    V, F, _, _ = swimmer
    W = posed(swimmer, angle)
    rep = measure_pose(W, F)
    assert np.allclose(rep.arm_angle, angle, atol=5.0), rep.arm_angle
    assert rep.pose == name
    with pytest.raises(LandmarkError, match=f"arm angle at the shoulder {rep.arm_angle[0]:.0f}°"):
        check_pose(W, F, where="posed.stl")


def test_t_pose_message_names_pose_and_need(swimmer):
    V, F, _, _ = swimmer
    with pytest.raises(LandmarkError) as e:
        check_pose(posed(swimmer, 90.0), F, where="tpose.stl")
    msg = str(e.value)
    assert msg.startswith("tpose.stl: not in the streamline pose")
    assert "in a T-pose" in msg and "arms stretched over the head" in msg
    assert msg.endswith("; undulate pose tpose.stl --out STREAMLINE.stl moves a standing body "
                        "into it")


def test_supine_body_refused(swimmer):
    V, F, _, _ = swimmer
    W = V * np.array([1.0, -1.0, -1.0])      # turned about x: back down (a rotation)
    with pytest.raises(LandmarkError, match="mesh.dorsal") as e:
        check_pose(W, F)
    assert "undulate pose" not in str(e.value)   # posing does not turn a body over


def test_body_across_the_axis_refused(swimmer):
    V, F, _, _ = swimmer
    W = V[:, [1, 0, 2]] * np.array([1.0, -1.0, 1.0])   # turned 90° about z
    with pytest.raises(LandmarkError, match="mesh.axial"):
        check_pose(W, F)


def test_pose_names():
    assert [name_pose(a) for a in (5, 40, 90, 130, 170)] == [
        "arms down", "A-pose", "T-pose", "arms raised part-way", "streamline"]


def test_vtk_human_a_pose_refused():
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy

    if HUMAN_VTP is None:
        pytest.skip("shared/data/external/vtk_Human.vtp not found beside the repository")
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(str(HUMAN_VTP))
    r.Update()
    P = vtk_to_numpy(r.GetOutput().GetPoints().GetData()).astype(float)
    V = BodyFrame.from_axes("-z", "-y", unit="cm").to_body(P)   # standing, +z up, face at +y
    rep = measure_pose(V)
    assert rep.pose == "A-pose" and np.all((rep.arm_angle > 40) & (rep.arm_angle < 65))
    with pytest.raises(LandmarkError, match="in an A-pose"):
        check_pose(V, where="vtk_Human.vtp")


def icosphere(subdivisions=3, radius=0.5):
    """A closed, outward sphere of 20 * 4**subdivisions triangles."""
    t = (1 + 5**0.5) / 2
    V = [np.array(v, float) for v in
         ([-1, t, 0], [1, t, 0], [-1, -t, 0], [1, -t, 0], [0, -1, t], [0, 1, t], [0, -1, -t],
          [0, 1, -t], [t, 0, -1], [t, 0, 1], [-t, 0, -1], [-t, 0, 1])]
    F = [[0, 11, 5], [0, 5, 1], [0, 1, 7], [0, 7, 10], [0, 10, 11], [1, 5, 9], [5, 11, 4],
         [11, 10, 2], [10, 7, 6], [7, 1, 8], [3, 9, 4], [3, 4, 2], [3, 2, 6], [3, 6, 8],
         [3, 8, 9], [4, 9, 5], [2, 4, 11], [6, 2, 10], [8, 6, 7], [9, 8, 1]]
    for _ in range(subdivisions):
        mid, F2 = {}, []
        for tri in F:
            m = []
            for a, b in zip(tri, tri[1:] + tri[:1], strict=True):
                key = (min(a, b), max(a, b))
                if key not in mid:
                    V.append(V[a] + V[b])
                    mid[key] = len(V) - 1
                m.append(mid[key])
            F2 += [[tri[0], m[0], m[2]], [tri[1], m[1], m[0]], [tri[2], m[2], m[1]], m]
        F = F2
    V = np.array([v / np.linalg.norm(v) for v in V])
    return radius * V, np.array(F)


def test_separate_pieces_of_bodies_with_and_without_limbs(swimmer):
    from undulate.body.trout import trout_mesh

    V, F, _, _ = swimmer
    turned = V[:, [1, 0, 2]] * np.array([1.0, -1.0, 1.0])
    for W in (V, posed(swimmer, 90.0), posed(swimmer, 45.0), turned):
        assert separate_pieces(W, F) >= 2
    assert separate_pieces(*icosphere()) == 1
    assert separate_pieces(*trout_mesh(triangles=4000)) == 1


@pytest.mark.parametrize("shape", ["sphere", "trout"])
def test_a_body_without_limbs_is_not_named_a_pose(shape):
    from undulate.body.trout import trout_mesh

    V, F = icosphere() if shape == "sphere" else trout_mesh(triangles=4000)
    with pytest.raises(LandmarkError) as e:
        check_pose(FRAME.to_body(V), F, where="body.stl")
    msg = str(e.value)
    assert msg.startswith("body.stl: does not look like a human body: no arms or legs found")
    assert "pose" not in msg.split(";")[0]


def test_too_few_vertices_and_sizes_out_of_range(swimmer):
    V, F, _, _ = swimmer
    box = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    with pytest.raises(LandmarkError, match="does not look like a human body: 8 vertices"):
        check_pose(box)
    for scale, shown in ((1e300, "2.2e+300 m long"), (1e-6, "2.2e-06 m long")):
        with pytest.raises(LandmarkError, match=shown.replace("+", r"\+")):
            check_pose(V * scale, F)


def test_a_body_sampled_in_rings_is_measured_whole(makehuman):
    """MakeHuman's shanks and feet: rings far closer within than apart (tests/data/makehuman).

    Each vertex's nearest neighbours lie in its own ring there, so the neighbour graph
    alone fell apart into the trunk and the two lower legs, and the tips found were the
    head (as fingertips) and the hands (as toes); the mesh's edges keep it whole.
    """
    V, F, joints = makehuman
    rep = measure_pose(V, F)
    assert rep.pose == "A-pose"
    assert np.all(np.abs(rep.arm_angle - 48.0) < 6.0)     # the rig: shoulder → wrist 48°
    assert np.all(rep.tips["toes"][:, 0] > joints["ankles"][:, 0])       # beyond the ankles
    hand = np.linalg.norm(rep.tips["fingertips"] - joints["wrists"], axis=1)
    assert np.all(hand < 0.25)                                            # on the hands
    assert rep.prone and rep.axis_angle < 10 and np.all(rep.leg_bend < 35)
