"""Fixtures of the sinks' tests in frames/ and cfd/: a trout given in an input frame of its own."""

import pytest

from undulate.body.body import Body
from undulate.body.frame import BodyFrame


@pytest.fixture(scope="module")
def body():
    """The coarse trout given in millimetres with axes permuted and an origin offset."""
    from undulate.body.trout import trout_body

    tb = trout_body(triangles=1500)
    frame = BodyFrame.from_axes("-z", "+y", unit="mm", origin=[10.0, -5.0, 300.0])
    return Body(kind="fish", V=tb.V, F=tb.F, frame=frame, landmarks=tb.landmarks, name="trout")


@pytest.fixture(scope="module")
def simple(body):
    from undulate.deform.fish.fish import fish_deformation

    return fish_deformation(body, method="simple", skeleton_points=2001)
