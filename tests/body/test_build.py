"""The body of a configuration: the built-in trout as configured, laid out along its axis."""

import numpy as np
import pytest

from undulate.body.build import bend_plane, body_length, build_body, read_body
from undulate.config import validate
from undulate.vocabulary import PRESET_BEND_PLANE, PRESET_NAMES


def test_the_laid_out_body_is_the_read_one_renumbered():
    s = validate({"body": {"triangles": 2000}})
    read, built = read_body(s), build_body(s)
    back = built.input_vertices
    assert np.array_equal(np.sort(back), np.arange(read.n_vertices))
    assert np.array_equal(built.V, read.V[back])  # vertex i is input vertex back[i]
    assert np.array_equal(back[built.F], read.F)  # the same triangles, in the input's order
    assert np.all(np.diff(built.V[:, 0]) >= 0)  # numbered along the axis


def test_length_and_fix_point_as_configured():
    L, xf = body_length(read_body(validate({"body": {"triangles": 2000}})))
    assert L == pytest.approx(0.40, rel=1e-12) and xf == pytest.approx(0.083 / 0.40, rel=1e-9)
    s = validate({"body": {"triangles": 2000, "length": 2.0, "fix_point": [0.5, 0.0, 0.0]}})
    L, xf = body_length(read_body(s))
    assert L == pytest.approx(2.0, rel=1e-12) and xf == pytest.approx(0.25, rel=1e-9)


@pytest.mark.parametrize("preset", PRESET_NAMES)
def test_every_preset_names_its_plane(preset):
    assert bend_plane(validate({"motion": {"preset": preset}})) == PRESET_BEND_PLANE[preset]
