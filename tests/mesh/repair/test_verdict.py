"""The one integrity verdict: each defect kind on a generated mesh, its words and its fixes."""

import numpy as np
import pytest
import trimesh

from undulate.mesh.repair.verdict import PREPARE, REPAIR, defect_message, surface_defects
from undulate.mesh.sampling import hausdorff


def sphere(subdivisions=2, center=(0.0, 0.0, 0.0)):
    s = trimesh.creation.icosphere(subdivisions=subdivisions)
    return np.asarray(s.vertices, float) + center, np.asarray(s.faces, np.int64)


def two_spheres():
    Va, Fa = sphere()
    Vb, Fb = sphere(center=(5.0, 0.0, 0.0))
    return np.vstack([Va, Vb]), np.vstack([Fa, Fb + len(Va)])


def spike():
    V, F = sphere(3)
    V = V.copy()
    V[int(np.argmax(V[:, 2]))] = [0.0, 0.0, -1.4]
    return V, F


def cases():
    V, F = sphere()
    yield "inward", V, F[:, ::-1], {PREPARE, REPAIR}
    yield "duplicate", V, np.vstack([F, F[:3]]), {PREPARE, REPAIR}
    yield "degenerate", V, np.vstack([F, [[0, 0, 1]]]), {PREPARE, REPAIR}
    Vs = np.vstack([V, 0.5 * (V[F[0, 0]] + V[F[0, 1]])])
    yield "degenerate", Vs, np.vstack([F, [[F[0, 0], F[0, 1], len(V)]]]), {PREPARE}
    yield "open", V, F[1:], {PREPARE}
    yield "non-manifold", V, np.vstack([F, [[F[0, 0], F[0, 1], F[5, 2]]]]), {PREPARE}
    Fi = F.copy()
    Fi[:10] = Fi[:10, ::-1]
    yield "inconsistent", V, Fi, {PREPARE, REPAIR}
    yield "components", *two_spheres(), {PREPARE}
    yield "self-intersections", *spike(), {PREPARE}
    Vn = V.copy()
    Vn[3] = np.inf
    yield "non-finite", Vn, F, set()


@pytest.mark.parametrize("kind,V,F,fixed_by", list(cases()), ids=[c[0] for c in cases()])
def test_each_defect_kind_and_its_fixes(kind, V, F, fixed_by):
    found = surface_defects(V, F)
    assert kind in [d.kind for d in found]
    d = next(d for d in found if d.kind == kind)
    assert set(d.fixed_by) == fixed_by and d.count > 0
    msg = defect_message([d], path="body.stl")
    assert msg.startswith("body.stl: " + d.text)
    if REPAIR in fixed_by:
        assert "--repair" in msg
    elif PREPARE in fixed_by:
        assert "undulate prepare body.stl --out FIXED.stl" in msg and "--repair" not in msg
    else:
        assert "fix the export" in msg and "prepare" not in msg


def test_clean_sphere_has_no_defect_and_options_skip_checks():
    V, F = sphere()
    assert surface_defects(V, F) == ()
    V2, F2 = two_spheres()
    assert surface_defects(V2, F2, components=False) == ()
    V3, F3 = spike()
    assert [d.kind for d in surface_defects(V3, F3, intersections=False)] == []


def test_hausdorff_of_two_squares_closed_form():
    """A = [0,1]², B = [-0.5,1.5]² in the same plane: A lies in B (distance 0), B's
    corner is sqrt(0.5) from A. A shifted by 0.3 in z: 0.3 both ways."""
    sq = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    F = np.array([[0, 1, 2], [0, 2, 3]])
    big = (sq - [0.5, 0.5, 0]) * [2, 2, 1] + [0.5, 0.5, 0]
    h = hausdorff(sq, F, big, F)
    assert h.a_to_b == pytest.approx(0.0, abs=1e-12)
    assert h.b_to_a == pytest.approx(np.sqrt(0.5), rel=1e-12)  # the corner is a vertex
    h = hausdorff(sq, F, sq + [0, 0, 0.3], F)
    assert h.a_to_b == pytest.approx(0.3, rel=1e-12) and h.distance == pytest.approx(0.3)
