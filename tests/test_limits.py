"""The stated limits of counts and numbers, and their messages."""

import math
import re

import pytest

from undulate import limits
from undulate.errors import ConfigError, LandmarkError


@pytest.mark.parametrize("value, needle", [
    (True, "true/false is not a number"),
    (2.0, "must be an integer"),
    ("10", "must be an integer"),
    (0, "at least 1"),
    (limits.MAX_FRAMES + 1, "at most 100,000"),
    (10**20, "at most 100,000"),
])
def test_count_refusals_name_file_and_key(value, needle):
    with pytest.raises(ConfigError) as info:
        limits.check_count(value, key="output.frames", where="run.toml", hi=limits.MAX_FRAMES)
    msg = str(info.value)
    assert msg.startswith("run.toml: 'output.frames'") and needle in msg


def test_count_bounds_are_inclusive():
    assert limits.check_count(1, key="k") == 1
    assert limits.check_count(limits.MAX_FRAMES, key="k", hi=limits.MAX_FRAMES) == 100_000


@pytest.mark.parametrize("value, kw, needle", [
    (False, {}, "true/false is not a number"),
    (math.nan, {}, "finite"),
    (math.inf, {}, "finite"),
    ("1", {}, "must be a number"),
    (0.0, {"positive": True}, "positive"),
    (-1, {"positive": True}, "positive"),
    (2e3, {"hi": limits.MAX_FREQUENCY}, "at most 1000"),
    (-0.5, {"lo": 0.0}, "at least 0"),
])
def test_number_refusals(value, kw, needle):
    with pytest.raises(ConfigError) as info:
        limits.check_number(value, key="kick.frequency", where="h.toml", **kw)
    assert "h.toml: 'kick.frequency'" in str(info.value) and needle in str(info.value)


def test_number_accepts_ints_and_floats_as_float():
    assert limits.check_number(2, key="k", positive=True) == 2.0
    assert isinstance(limits.check_number(2, key="k"), float)


@pytest.mark.parametrize("value", [[True, 0, 0], [0, 0], [0, 0, math.nan], "0,0,0", [0, "a", 0]])
def test_point_refusals(value):
    with pytest.raises(LandmarkError, match="'body.fix_point' must be three"):
        limits.check_point(value, key="body.fix_point", where="r.toml", error=LandmarkError)
    assert limits.check_point([0, 1, 2.5], key="p") == [0.0, 1.0, 2.5]


@pytest.mark.parametrize("value, needle", [
    (-0.3, "'--speed' = -0.3"),
    (-1e-9, "at least 0"),
    (math.nan, "finite"),
    (1e300, "at most 50"),
    (True, "true/false is not a number"),
])
def test_speed_bounds_live_in_one_place(value, needle):
    with pytest.raises(ConfigError, match=re.escape(needle)):
        limits.check_speed(value)
    assert limits.check_speed(limits.MAX_SPEED) == limits.MAX_SPEED
    assert limits.check_speed(0.3, key="speed") == 0.3
    assert limits.check_speed(0.0) == 0.0  # still water
