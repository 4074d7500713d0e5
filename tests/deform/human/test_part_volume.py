"""The volume of a chain pose by rigid parts (:mod:`undulate.deform.human.part_volume`)."""

import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.deform.human import volume_nb
from undulate.deform.human.chain import rigid_deformation
from undulate.deform.human.part_volume import PartVolume
from undulate.deform.human.skin import skin_stretched_deformation


@pytest.fixture(scope="module")
def body():
    return swimmer_body()


@pytest.mark.parametrize("make", [skin_stretched_deformation, rigid_deformation])
def test_part_sums_equal_every_face_summed_in_the_frame(body, make):
    d = make(body)
    plan = d.plan
    rigid = np.bincount(plan.slot)[plan.slot] > 1
    pv = PartVolume.build(d.rel, plan.slot, rigid, body.F)
    # most faces lie in one rigid part; the rest are summed per frame
    assert 0 < len(pv.F_rest) < 0.3 * body.n_faces and len(pv.slots) >= 4
    for t in (0.0, 0.3, 0.71):
        V = d.pose(t).V
        o = V[::7].mean(axis=0)
        ang = plan.coeff[pv.slots] @ d.kick.joint_angles(t)
        P = d.kick.pivots(t, d.prone)[plan.pivot[pv.slots]]
        whole = volume_nb.face_volume6(V, body.F, *o)
        assert pv.volume6(V, ang, P, o) == pytest.approx(whole, rel=1e-12)
        # about another origin too: the sum of a closed surface does not depend on it
        assert pv.volume6(V, ang, P, o + 0.3) == pytest.approx(whole, rel=1e-12)


def test_no_rigid_part_sums_every_face(body):
    d = skin_stretched_deformation(body)
    n = body.n_vertices
    pv = PartVolume.build(d.rel, np.arange(n), np.zeros(n, bool), body.F)
    assert len(pv.slots) == 0 and len(pv.F_rest) == body.n_faces
    V = d.pose(0.4).V
    assert pv.volume6(V, np.zeros(0), np.zeros((0, 3)), (0.0, 0.0, 0.0)) == pytest.approx(
        volume_nb.face_volume6(V, body.F, 0.0, 0.0, 0.0), rel=1e-13)
