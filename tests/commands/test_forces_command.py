"""``undulate forces``: the case's ``undulate-case.json`` checked, notes and outputs."""

import json
import re

import numpy as np
import pytest

from undulate import cli
from undulate.commands.forces import case_directions
from undulate.errors import ConfigError


def write(tmp_path, info):
    p = tmp_path / "undulate-case.json"
    p.write_text(info if isinstance(info, str) else json.dumps(info))
    return p


def test_defaults_without_the_file(tmp_path):
    d = case_directions(tmp_path / "undulate-case.json")
    assert (d["flow_axis"], d["flow_sign"], d["lift_axis"], d["f_hz"]) == (0, 1, 2, None)


def test_values_of_undulate_case_are_read(tmp_path):
    d = case_directions(write(tmp_path, {"flow_axis": 2, "flow_sign": -1, "lift_axis": 0,
                                         "f_hz": 2.5, "ramp_time": 0.4, "patch": "trout"}))
    assert d == {"flow_axis": 2, "flow_sign": -1, "lift_axis": 0, "f_hz": 2.5,
                 "ramp_time": 0.4, "patch": "trout"}
    assert case_directions(write(tmp_path, {"flow_axis": 2}))["lift_axis"] == 1


@pytest.mark.parametrize("info,match", [
    ("{patch: fish", "not valid JSON"),
    ("[1, 2]", "got a list"),
    ({"f_hz": -2}, "'f_hz' = -2 must be positive"),
    ({"f_hz": 1e9}, "'f_hz' = 1000000000.0 is too large"),
    ({"f_hz": "2 Hz"}, "'f_hz' must be a number"),
    ({"f_hz": True}, "true/false is not a number"),
    ({"flow_axis": 7}, "'flow_axis' = 7 is too large"),
    ({"flow_axis": 1.0}, "'flow_axis' must be an integer"),
    ({"flow_sign": 0}, "'flow_sign' = 0 must be 1 or -1"),
    ({"flow_sign": 2}, "'flow_sign' = 2 is too large"),
    ({"lift_axis": 0}, "'lift_axis' = 0 is the flow axis"),
    ({"ramp_time": -1}, "'ramp_time' = -1 must be at least 0"),
])
def test_bad_values_are_refused_naming_the_file_and_the_key(tmp_path, info, match):
    p = write(tmp_path, info)
    with pytest.raises(ConfigError, match=re.escape(match)) as exc:
        case_directions(p)
    assert str(exc.value).startswith(f"{p}: ") and "undulate case" in str(exc.value)


def test_a_running_case_is_summed_with_a_note(tmp_path, capsys):
    f = tmp_path / "postProcessing" / "forces" / "0" / "force.dat"
    f.parent.mkdir(parents=True)
    f.write_text("# Force\n0.1 (1 0 0) (1 0 0) (0 0 0)\n0.2 (3 0 0) (3 0 0) (0 0 0)\n0.3 (9")
    assert cli.main(["forces", str(tmp_path)]) == 0
    out, err = capsys.readouterr()
    assert "2 steps" in out and "mean drag 2 N" in out
    assert err == f"undulate: note: {f}: line 4 is incomplete (the solver is still writing " \
                  "it) and was left out\n"


def test_plot_never_through_a_link(tmp_path, capsys):
    f = tmp_path / "postProcessing" / "forces" / "0" / "force.dat"
    f.parent.mkdir(parents=True)
    f.write_text("0.1 (1 0 0) (1 0 0) (0 0 0)\n")
    (tmp_path / "mine.png").write_bytes(b"mine")
    (tmp_path / "plot.png").symlink_to(tmp_path / "mine.png")
    assert cli.main(["forces", str(tmp_path), "--plot", str(tmp_path / "plot.png")]) == 9
    assert "symbolic link" in capsys.readouterr().err
    assert (tmp_path / "mine.png").read_bytes() == b"mine"


def _synthetic_case(tmp_path, cycles=4, steps=100):
    """A force file of drag 0.3 + a start transient and lateral 0.6 sin(2π t) at 1 Hz."""
    t = np.arange(1, steps * cycles + 1) / steps
    drag = 0.3 + 2.0 * np.exp(-t / 0.3)
    lat = 0.6 * np.sin(2 * np.pi * t)
    f = tmp_path / "postProcessing" / "forces" / "0" / "force.dat"
    f.parent.mkdir(parents=True)
    f.write_text("# Force\n" + "".join(f"{a:.6f} ({d:.9g} {q:.9g} 0) ({d:.9g} {q:.9g} 0) "
                                       "(0 0 0)\n" for a, d, q in zip(t, drag, lat, strict=True)))
    write(tmp_path, {"flow_axis": 0, "lift_axis": 2, "f_hz": 1.0, "ramp_time": 1.0})


def test_forces_per_cycle_from_the_end_of_the_ramp(tmp_path, capsys):
    _synthetic_case(tmp_path)
    assert cli.main(["forces", str(tmp_path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert "over the last whole cycle (3 … 4 s): mean drag 0.30003 N" in out[0]
    rows = [line.split() for line in out[2:5]]
    assert [r[:4] for r in rows] == [["1", "1", "…", "2"], ["2", "2", "…", "3"],
                                     ["3", "3", "…", "4"]]
    assert [float(r[5]) for r in rows] == pytest.approx([0.3 + 0.6 * (np.exp(-1 / 0.3) - np.exp(
        -2 / 0.3)), 0.3 + 0.6 * (np.exp(-2 / 0.3) - np.exp(-3 / 0.3)), 0.3], abs=1e-4)
    assert out[5].startswith("periodic from cycle 2 on")
    assert cli.main(["forces", str(tmp_path), "--from", "0"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 1 + 1 + 3 + 1  # cycle 0-1 starts before the first row: left out
    assert out[-1].startswith("periodic from cycle 2 on")


def test_forces_from_after_the_last_row_is_an_error(tmp_path, capsys):
    _synthetic_case(tmp_path, cycles=2)
    assert cli.main(["forces", str(tmp_path), "--from", "5"]) != 0
    err = capsys.readouterr().err
    assert err.startswith(f"undulate: error: {tmp_path}: --from 5 s is after the last row")
    write(tmp_path, {"flow_axis": 0, "lift_axis": 2, "f_hz": 1.0, "ramp_time": 3.0})
    assert cli.main(["forces", str(tmp_path)]) == 0  # the ramp not over yet
    out, err = capsys.readouterr()
    assert "the run has not reached the end of the ramp (3 s) yet" in err
    assert "over the last whole cycle (0.01 … 1.01 s)" in out
    assert cli.main(["forces", str(tmp_path), "--from", "1.5"]) == 0
    assert "over t ≥ 1.5 s (less than a whole cycle)" in capsys.readouterr().out
    assert cli.main(["forces", str(tmp_path), "--from", "0.5"]) == 0
    assert capsys.readouterr().out.splitlines()[-1] == (
        "not yet periodic: the change from the cycle before is not below 1 % of the peak "
        "force (one cycle only)")
