"""The bench's chain kernel (:mod:`undulate.bench.chain_kernel`) against the skin-stretched one."""

import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.errors import ConfigError


@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


def test_chain_kernel_equals_skin_deformation(swimmer):
    from undulate.bench.chain_kernel import ChainKernel, part_order
    from undulate.body.layout import renumbered

    d = skin_stretched_deformation(swimmer)
    order = part_order(d.weights, swimmer.V[:, 0])
    d2 = skin_stretched_deformation(renumbered(swimmer, order))
    k = ChainKernel.build(d2)
    assert len(k.starts) - 1 >= 4 and k.blend_start < swimmer.n_vertices
    for t in (0.0, 0.35, 0.8):
        a, b = d.pose(t), k.pose(t)
        assert np.abs(a.V[order] - b.V).max() < 1e-12
        assert np.abs(a.bend_angle[order] - b.bend_angle).max() < 1e-12
    with pytest.raises(ConfigError, match="not ordered"):
        ChainKernel.build(skin_stretched_deformation(
            renumbered(swimmer, np.random.default_rng(0).permutation(swimmer.n_vertices))))
