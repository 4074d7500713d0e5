"""tools/carry_landmark_refs.py: references carried from one pose of a mesh to another."""

import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from conftest import load_tool

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def carry():
    return load_tool("carry_landmark_refs")


def _rotation(rng):
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    return q * np.sign(np.linalg.det(q))


def test_rigid_fit_recovers_a_rotation_and_translation(carry):
    rng = np.random.default_rng(3)
    A = rng.normal(size=(40, 3))
    R, t = _rotation(rng), rng.normal(size=3)
    Rf, tf, rms = carry.rigid_fit(A, A @ R.T + t)
    assert np.abs(Rf - R).max() < 1e-12
    assert np.abs(tf - t).max() < 1e-12
    assert rms < 1e-12


def test_a_point_inside_a_rigidly_moved_limb_moves_with_it(carry):
    # two capsules (a limb and a trunk); only the limb moves, rigidly
    limb = trimesh.creation.capsule(height=0.4, radius=0.05, count=[16, 16])
    trunk = trimesh.creation.capsule(height=0.4, radius=0.12, count=[16, 16])
    trunk.apply_translation([0.0, 0.5, 0.0])
    V0 = np.vstack([limb.vertices, trunk.vertices])
    rng = np.random.default_rng(5)
    R, t = _rotation(rng), np.array([0.1, -0.2, 0.3])
    V1 = V0.copy()
    V1[:len(limb.vertices)] = limb.vertices @ R.T + t
    p = np.array([0.0, 0.0, 0.05])             # on the limb's axis
    q, rms = carry.carry_point(p, V0, V1, False)
    assert np.abs(q - (R @ p + t)).max() < 1e-12
    assert rms < 1e-12
    # a point of the trunk stays where it was
    q, _ = carry.carry_point(np.array([0.0, 0.5, 0.0]), V0, V1, False)
    assert np.abs(q - [0.0, 0.5, 0.0]).max() < 1e-12


def test_tips_are_placed_again_as_each_sides_extreme_vertex(carry):
    V1 = np.array([[-2.0, -0.1, 0.0], [-1.9, -0.2, 0.0], [-1.5, 0.1, 0.0], [-1.8, 0.2, 0.0],
                   [0.3, -0.1, 0.0], [0.1, 0.1, 0.0]])
    ref = {"landmarks": {"fingertips": [[-1.0, -0.1, 0.0], [-1.0, 0.1, 0.0]],
                         "toes": [[0.0, -0.1, 0.0], [0.0, 0.1, 0.0]]}}
    out, _ = carry.carry(ref, V1, V1)
    assert out["fingertips"] == [[-2.0, -0.1, 0.0], [-1.8, 0.2, 0.0]]
    assert out["toes"] == [[0.3, -0.1, 0.0], [0.1, 0.1, 0.0]]


@pytest.mark.parametrize("body", ["smpl_man_posed", "smpl_woman_posed", "smpl_neutral_posed",
                                  "vtk_human_posed"])
def test_carried_references_keep_what_was_placed(body):
    ref = json.loads((ROOT / "tests" / "data" / "landmark_refs"
                      / f"{body}.ref.json").read_text())
    assert set(ref["landmarks"]) == set(ref["landmarks_as_placed"])
    for name, placed in ref["landmarks_as_placed"].items():
        assert np.shape(ref["landmarks"][name]) == np.shape(placed)
        # the carry's residual is the skin's non-rigid motion, under the limb's radius
        assert max(ref["carried"]["residual_m"][name]) < 0.05
