"""Properties on random inputs: the STL reader, fish lengths, chain lengths, zero motion.

Hypothesis runs derandomized with a small number of examples (the file stays fast) and
no example database.
"""

from __future__ import annotations

import os
import tempfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from undulate.body.swimmer import swimmer_body
from undulate.body.trout import trout_body, trout_mesh
from undulate.config import validate
from undulate.deform.build import human_deformation
from undulate.deform.fish.fish import fish_deformation
from undulate.deform.human.chain import prone_pivots
from undulate.errors import MeshReadError
from undulate.mesh.io.stl import StlData, read_stl, write_stl
from undulate.mesh.measures import polyline_length
from undulate.motion.kick import DolphinKick
from undulate.motion.wave import Wave
from undulate.vocabulary import FISH_METHODS as FISH_METHODS

FAST = settings(derandomize=True, database=None, deadline=None, max_examples=200,
                suppress_health_check=[HealthCheck.too_slow])
FEW = settings(derandomize=True, database=None, deadline=None, max_examples=20,
               suppress_health_check=[HealthCheck.too_slow])


# ------------------------------------------------------------------------ STL reader
def _valid_files() -> dict[str, bytes]:
    V, F = trout_mesh(n_axial=5, n_around=8)
    out = {}
    with tempfile.TemporaryDirectory() as d:
        for binary in (True, False):
            p = write_stl(os.path.join(d, "m.stl"), V, F, binary=binary)
            out["binary" if binary else "ascii"] = p.read_bytes()
    return out


VALID = _valid_files()


def _read_bytes(data: bytes):
    """read_stl on ``data``: the StlData, or the MeshReadError; anything else propagates."""
    fd, name = tempfile.mkstemp(suffix=".stl")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        try:
            return read_stl(name)
        except MeshReadError as exc:
            assert name in str(exc)  # the message names the file
            return exc
    finally:
        os.unlink(name)


def _check_result(res) -> None:
    if isinstance(res, MeshReadError):
        return
    assert isinstance(res, StlData)
    m = res.n_triangles
    assert m >= 1
    assert res.triangles.shape == (m, 3, 3) and res.triangles.dtype == np.float64
    assert res.normals.shape == (m, 3) and res.normals.dtype == np.float32


@FAST
@given(st.binary(max_size=400))
def test_random_bytes_give_stl_data_or_a_read_error(data):
    _check_result(_read_bytes(data))


@FAST
@given(st.binary(max_size=300))
def test_random_text_after_solid_gives_stl_data_or_a_read_error(tail):
    _check_result(_read_bytes(b"solid " + tail))


@FAST
@given(kind=st.sampled_from(sorted(VALID)), data=st.data())
def test_corrupted_files_give_stl_data_or_a_read_error(kind, data):
    raw = bytearray(VALID[kind])
    how = data.draw(st.sampled_from(["flip", "truncate", "append", "splice"]))
    if how == "flip":
        for pos in data.draw(st.lists(st.integers(0, len(raw) - 1), min_size=1, max_size=8)):
            raw[pos] ^= 1 << data.draw(st.integers(0, 7))
    elif how == "truncate":
        raw = raw[: data.draw(st.integers(0, len(raw) - 1))]
    elif how == "append":
        raw += data.draw(st.binary(min_size=1, max_size=200))
    else:
        a = data.draw(st.integers(0, len(raw)))
        raw = raw[:a] + data.draw(st.binary(max_size=60)) + raw[a + data.draw(st.integers(0, 60)):]
    res = _read_bytes(bytes(raw))
    _check_result(res)
    if how == "truncate" and kind == "binary":
        assert isinstance(res, MeshReadError)


def test_the_valid_files_read_back():
    for data in VALID.values():
        res = _read_bytes(data)
        assert isinstance(res, StlData) and res.n_triangles == 80


# --------------------------------------------------------------------- fish lengths
@pytest.fixture(scope="module")
def trout():
    return trout_body(triangles=2000)


WAVE = "(a*X**2 + b*X)*sin(c*X - 2*pi*t)"


@FEW
@given(a=st.floats(-0.1, 0.1), b=st.floats(-0.3, 0.3), c=st.floats(0.0, 25.0),
       t=st.floats(0.0, 1.0))
def test_length_corrected_keeps_the_skeleton_length(trout, a, b, c, t):
    """(M3): the posed backbone from nose to tail keeps the prone length L.

    The skeleton polyline has 200 001 points (h = 2e-6 m): its chord error
    ``L (κ h)² / 24`` is below ``0.4 · (60 · 2e-6)² / 24 ≈ 2.4e-10`` m, 6e-10 relative, for
    curvatures up to ``|b| c² X_max ≈ 0.3 · 25² · 0.32 ≈ 60`` 1/m, under the 1e-9 relative
    tolerance (the straight prone line has no chord error).
    """
    d = fish_deformation(trout, Wave.from_string(WAVE, a=a, b=b, c=c), method="length-corrected")
    L0 = polyline_length(d.prone_skeleton)
    L = polyline_length(d.pose(t).skeleton)
    assert L0 == pytest.approx(0.40, rel=1e-12)
    assert abs(L - L0) <= 1e-9 * L0


# ------------------------------------------------------------------- chain lengths
@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


_angle = st.tuples(st.floats(-60, 60), st.floats(0, 60), st.floats(0, 360))


@FAST
@given(torso=_angle, hip=_angle, knee=_angle, ankle=_angle, arms=_angle,
       heave=st.floats(0.0, 0.2), phase=st.floats(0, 360), t=st.floats(0.0, 1.0))
def test_random_kicks_keep_every_segment_length(swimmer, torso, hip, knee, ankle, arms, heave,
                                                phase, t):
    """(M5)–(M7): each pivot is its parent plus a rotated prone segment."""
    kick = DolphinKick(heave_amplitude=heave, heave_phase=phase, torso=torso, hip=hip,
                       knee=knee, ankle=ankle, arms=arms)
    P0 = prone_pivots(swimmer)
    Pt = kick.pivots(t, P0)
    seg0 = np.linalg.norm(np.diff(P0, axis=0), axis=1)
    seg = np.linalg.norm(np.diff(Pt, axis=0), axis=1)
    np.testing.assert_allclose(seg, seg0, rtol=1e-12, atol=0)
    assert np.all(Pt[:, 1] == P0[:, 1])  # the kick stays in the x-z plane


# --------------------------------------------------------------- zero motion: identity
@pytest.mark.parametrize("method", FISH_METHODS)
def test_zero_wave_is_the_identity_for_fish(trout, method):
    d = fish_deformation(trout, Wave.from_string("0*X"), method=method)
    for t in (0.0, 0.3, 0.75):
        np.testing.assert_allclose(d.pose(t).V, trout.V, rtol=0, atol=1e-15)


ZERO_KICK = {
    "shoulder_heave": {"amplitude": 0.0, "phase": 0.0},
    **{j: {"mean": 0.0, "amplitude": 0.0, "phase": 0.0}
       for j in ("torso", "hip", "knee", "ankle", "arms")},
}


@pytest.mark.parametrize("method", ["rigid", "skin-stretched", "volume-corrected"])
def test_zero_kick_is_the_identity_for_humans(swimmer, method):
    s = validate({"body": {"kind": "human"}, "method": {"name": method}, "kick": ZERO_KICK})
    d = human_deformation(swimmer, s)
    for t in (0.0, 0.4):
        np.testing.assert_allclose(d.pose(t).V, swimmer.V, rtol=0, atol=1e-12)
