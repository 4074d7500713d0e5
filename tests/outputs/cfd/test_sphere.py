"""The sphere of the validation case: its surface and its case (a body at rest)."""

import math

import numpy as np
import pytest

from undulate.outputs.cfd import case_spec
from undulate.outputs.cfd.case import case_files
from undulate.outputs.cfd.sphere import JOHNSON_PATEL_CD, sphere_spec, sphere_surface


def test_icosphere_is_a_closed_outward_sphere():
    V, F = sphere_surface(0.5, subdivisions=3)
    assert V.shape == (642, 3) and F.shape == (1280, 3)
    np.testing.assert_allclose(np.linalg.norm(V, axis=1), 0.5, rtol=1e-12)
    # Each edge is shared by two triangles in opposite directions: closed and oriented.
    edges = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    assert len({tuple(e) for e in edges}) == len(edges)
    assert {tuple(e) for e in edges} == {tuple(e) for e in edges[:, ::-1]}
    # The inscribed polyhedron's area falls short of pi D^2 by 0.5 % at 3 splits
    area = case_spec.wetted_area(V, F)
    assert 0.99 * math.pi < area < math.pi
    inside = case_spec.solid_angle_winding(V, F, np.array([[0.0, 0, 0], [2.0, 0, 0]]))
    np.testing.assert_allclose(inside, [1.0, 0.0], atol=1e-9)


def test_the_sphere_case_is_at_rest_with_the_frontal_area():
    spec = sphere_spec(300, levels=4)
    assert spec.viscosity == pytest.approx(1 / 300) and JOHNSON_PATEL_CD[300] == 0.656
    files = {k: v.decode() for k, v in case_files(spec).items()}
    assert "dynamicFvMesh   staticFvMesh;" in files["constant/dynamicMeshDict"]
    assert "0.orig/pointDisplacement" not in files
    control = files["system/controlDict"]
    assert float(control.split("Aref")[1].split(";")[0]) == pytest.approx(math.pi / 4)
    assert "lRef            1;" in control and "magUInf         1;" in control
    allrun = files["Allrun"]
    assert "runStep undulate" not in allrun and "runStep moveMesh" not in allrun
    assert "mesh-motion" not in allrun
    lay = case_spec.case_layout(spec)
    span = lay.hi - lay.lo  # 5 D upstream, 15 D downstream, 5 D to the sides
    assert span[0] >= 21 and min(span[1:]) >= 11
    assert lay.end_time == pytest.approx(20.0)  # 20 convective times D / U
