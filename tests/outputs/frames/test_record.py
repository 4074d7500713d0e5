"""summary.json is strict JSON whatever the numbers."""

import json

import numpy as np
import pytest

from undulate.errors import OutputError
from undulate.outputs.frames.record import failure_record, json_safe, summary_json


def _strict(text):
    def refuse(name):
        raise AssertionError(f"{name} is not JSON")
    return json.loads(text, parse_constant=refuse)


def test_non_finite_numbers_become_null():
    s = {"a": float("nan"), "b": [1.0, float("inf"), -float("inf")], "c": np.float64("nan"),
         "d": np.array([1.5, np.nan]), "e": (np.int64(3), True, None, "x")}
    data = _strict(summary_json(s).decode())
    assert data == {"a": None, "b": [1.0, None, None], "c": None, "d": [1.5, None],
                    "e": [3, True, None, "x"]}


def test_equal_summaries_give_equal_bytes():
    assert summary_json({"b": 1, "a": 2}) == summary_json({"a": 2, "b": 1})


@pytest.mark.parametrize("value", [0.1, 10**30, -0.0, "é"])
def test_finite_values_round_trip(value):
    assert _strict(summary_json({"v": value}).decode())["v"] == json_safe(value)


def test_failure_record():
    r = failure_record(OutputError("out/frames/frame_0001.stl: cannot be written (No space "
                                   "left on device)"), frames_written=1, command="run a.toml")
    assert r["status"] == "failed" and r["exit_code"] == 9 and "No space" in r["error"]
    _strict(summary_json(r).decode())
