"""The body of a configuration: the built-in trout as configured, laid out along its axis."""

import re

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


def _ellipsoid_stl(tmp_path):
    import trimesh

    m = trimesh.creation.icosphere(2)
    m.vertices = m.vertices * [20.0, 3.0, 5.0]  # 40 model units long
    path = tmp_path / "e.stl"
    m.export(path)
    return str(path)


def test_body_length_scales_a_mesh_and_says_so(tmp_path):
    path = _ellipsoid_stl(tmp_path)
    mesh = {"path": path, "axial": "+x", "dorsal": "+z"}
    body = read_body(validate({"mesh": mesh, "body": {"length": 2.5}}))
    L, xf = body_length(body)
    assert L == pytest.approx(2.5, rel=1e-12) and xf == pytest.approx(0.2, rel=1e-9)
    L_file = body_length(read_body(validate({"mesh": mesh})))[0]  # taken as metres
    unit = 2.5 / L_file
    assert body.frame.scale == pytest.approx(unit, rel=1e-12)
    # the same body as mesh.unit = 2.5 / L_file gives, vertex for vertex
    same = read_body(validate({"mesh": {**mesh, "unit": unit}}))
    assert np.allclose(body.V, same.V, rtol=0, atol=1e-12 * 2.5)
    assert body.length_from == f"body.length = 2.5: the mesh scaled by {unit:.6g} m per file unit"
    assert f"mesh.unit = {unit!r}" in same.length_from


def test_body_length_and_a_conflicting_unit_are_refused(tmp_path):
    from undulate.errors import ConfigError

    mesh = {"path": _ellipsoid_stl(tmp_path), "axial": "+x", "dorsal": "+z"}
    with pytest.raises(ConfigError, match="body.length = 2.5 and mesh.unit = 'mm' scale the mesh"):
        read_body(validate({"mesh": {**mesh, "unit": "mm"}, "body": {"length": 2.5}}))
    L_cm = body_length(read_body(validate({"mesh": {**mesh, "unit": "cm"}})))[0]
    ok = read_body(validate({"mesh": {**mesh, "unit": "cm"}, "body": {"length": L_cm}}))
    assert body_length(ok)[0] == L_cm and "as mesh.unit = 'cm'" in ok.length_from


def test_the_built_in_trout_takes_its_name():
    body = read_body(validate({"body": {"triangles": 2000, "name": "brown"}}))
    assert body.name == "brown" and body.length_from == "the built-in trout's own length"


def _fish_file(tmp_path, V, F, name="fish.stl"):
    from undulate.mesh.io.stl import write_stl

    return str(write_stl(tmp_path / name, V, F))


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
    # both axes given: the run takes them as given and says how far off the body lies,
    # naming the prepare that turns it (prepare's own test turns it); on its axes, no word
    notes: list = []
    cfg = {"mesh": {"path": path, "axial": "+x", "dorsal": "+z"}}
    assert fish_axes(W, F, validate(cfg), notes) == ("+x", "+z")
    tilted = [n for n in notes if "off the axes given" in n]
    assert len(tilted) == 1 and re.search(r"lies 15\.\d° off the axes given", tilted[0])
    assert "undulate prepare" in tilted[0] and "--axial +x --dorsal +z" in tilted[0]
    straight = _fish_file(tmp_path, V, F, name="straight.stl")
    notes = []
    fish_axes(V, F, validate({"mesh": {"path": straight, "axial": "+x", "dorsal": "+z"}}), notes)
    assert not [n for n in notes if "off the axes given" in n]


def test_a_cetacean_given_no_wave_runs_the_cetacean_preset_bent_dorsoventrally():
    import dataclasses as dc

    from undulate.body.build import CETACEAN_NOTE, _cetacean_bend, cetacean_motion
    from undulate.body.cetacean import cetacean_body

    bare = validate({"mesh": {"path": "whale.stl"}})
    notes = []
    assert _cetacean_bend(bare, None, True, notes) == "dorsoventral" and notes == [CETACEAN_NOTE]
    body = dc.replace(cetacean_body(n_axial=20, n_around=8), bend="dorsoventral",
                      notes=(CETACEAN_NOTE,))
    assert cetacean_motion(bare, body).motion["preset"] == "cetacean"
    for given in ({"motion": {"preset": "carangiform"}}, {"body": {"bend": "lateral"}}):
        s = validate({"mesh": {"path": "whale.stl"}, **given})
        assert _cetacean_bend(s, s.get("body", "bend"), True, []) == s.get("body", "bend")
        assert cetacean_motion(s, body) is s
    assert _cetacean_bend(bare, None, False, []) is None  # a fish keeps its default
    assert cetacean_motion(bare, dc.replace(body, notes=())) is bare
