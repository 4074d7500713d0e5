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


def _fish_file(tmp_path, V, F):
    from undulate.mesh.io.stl import write_stl

    return str(write_stl(tmp_path / "fish.stl", V, F))


def test_fish_axes_refuse_the_undecided_one_and_keep_the_rest(tmp_path):
    # The built-in trout written to a file: its back cannot be told from its belly (top
    # to bottom symmetric), so without mesh.dorsal the run refuses, naming that axis and
    # the key; with mesh.dorsal given, the decided axial axis is found (not +x by default
    # because something else was unsure).
    from undulate.body.build import fish_axes
    from undulate.body.trout import trout_mesh
    from undulate.errors import ConfigError

    V, F = trout_mesh(triangles=3000)
    W = V @ np.array([[0, 1, 0], [0, 0, 1], [1, 0, 0]]).T  # body x -> input z, z -> y
    path = _fish_file(tmp_path, W, F)
    with pytest.raises(ConfigError, match=r"fish.stl: the shape does not decide the dorsal "
                                           r"axis .*back: undecided.*mesh.dorsal = "):
        fish_axes(W, F, validate({"mesh": {"path": path}}), [])
    notes: list = []
    assert fish_axes(W, F, validate({"mesh": {"path": path, "dorsal": "-y"}}), notes) == (
        "+z", "-y")
    assert notes and "mesh.axial not given: found from the shape" in notes[0]


def test_fish_axes_refuse_a_tilted_body_and_name_prepare(tmp_path):
    from scipy.spatial.transform import Rotation

    from undulate.body.build import fish_axes
    from undulate.body.trout import trout_mesh
    from undulate.errors import ConfigError

    V, F = trout_mesh(triangles=3000)
    W = V @ Rotation.from_rotvec([0.0, np.radians(15.0), 0.0]).as_matrix().T
    path = _fish_file(tmp_path, W, F)
    with pytest.raises(ConfigError, match=r"the body lies 15\.\d° off the input axes.*"
                                           r"undulate prepare"):
        fish_axes(W, F, validate({"mesh": {"path": path, "dorsal": "+z"}}), [])
