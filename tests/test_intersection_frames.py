"""Frames checked for self-intersections: "auto" (on the cycle's timings), "all", "sampled", "none".

"auto" times the test on the second frame against that frame's deformation and
measures (:func:`undulate.cycle.auto_rule`); the tests set the factor and the floor so
that the outcome does not depend on the machine.
"""

import json

import numpy as np
import pytest

from undulate import cycle
from undulate.body.trout import trout_body
from undulate.cli import build_parser, main
from undulate.config import validate
from undulate.cycle import run_cycle
from undulate.deform.fish.fish import fish_deformation
from undulate.errors import ConfigError
from undulate.job import JobOptions, job_options
from undulate.pipeline import run_job
from undulate.vocabulary import SELF_INTERSECTIONS

#: The "sampled" rule's frames for a 40-frame cycle: 8 evenly spread, first and last included
#: (``linspace(0, 39, 8)`` rounded).
SAMPLED_OF_40 = [0, 6, 11, 17, 22, 28, 33, 39]
#: "auto" falling back: the two frames it checked before deciding, then the sampled ones.
AUTO_SAMPLED_OF_40 = [0, 1, 6, 11, 17, 22, 28, 33, 39]


@pytest.fixture
def every_frame(monkeypatch):
    """"auto" decides "all" whatever the timings."""
    monkeypatch.setattr(cycle, "AUTO_SECONDS", float("inf"))


@pytest.fixture
def sampled(monkeypatch):
    """"auto" decides "sampled" whatever the timings."""
    monkeypatch.setattr(cycle, "AUTO_FACTOR", 0.0)
    monkeypatch.setattr(cycle, "AUTO_SECONDS", 0.0)


@pytest.fixture(scope="module")
def trout():
    return trout_body(triangles=3000)


@pytest.fixture(scope="module")
def wave(trout):
    return fish_deformation(trout)


def checked_frames(result) -> list:
    return [m.frame for m in result.metrics if m.self_intersections >= 0]


def test_the_choices_and_the_rule():
    assert SELF_INTERSECTIONS == ("auto", "all", "sampled", "none")
    assert (cycle.AUTO_FACTOR, cycle.AUTO_SECONDS, cycle.AUTO_TIMED_FRAME) == (10.0, 1.0, 1)
    assert JobOptions(out="x").intersections == "auto"
    assert job_options(validate({})).intersections == "auto"


def test_auto_rule_is_inclusive_at_the_factor_and_the_floor():
    assert cycle.auto_rule(10.0, 1.0) == "all"                  # exactly 10 frames
    assert cycle.auto_rule(10.0 + 1e-9, 1.0) == "sampled"
    assert cycle.auto_rule(1.0, 1e-6) == "all"                  # 1 s: the floor
    assert cycle.auto_rule(1.0 + 1e-9, 1e-6) == "sampled"
    assert cycle.auto_rule(0.5, 0.06) == "all"                  # ratio 8.3, under the floor too


def test_auto_checks_every_frame_when_cheap(trout, wave, every_frame):
    result = run_cycle(trout, wave, frames=12)
    assert checked_frames(result) == list(range(12))
    s = result.summary()
    assert s["self_intersections_checked"] == "all"
    assert s["self_intersections_checked_frames"] == 12
    assert s["self_intersections_frames"] == list(range(12))
    assert s["self_intersections_max"] == 0
    cost = s["self_intersections_cost"]
    assert cost["frame"] == 1 and cost["rule"] == "all" and cost["factor"] == 10.0
    assert cost["check_seconds"] > 0 and cost["frame_seconds"] > 0
    assert cost["ratio"] == pytest.approx(cost["check_seconds"] / cost["frame_seconds"])


def test_auto_falls_back_to_the_sampled_frames_when_costly(trout, wave, sampled):
    result = run_cycle(trout, wave, frames=40)
    assert len(result.metrics) == 40
    assert checked_frames(result) == AUTO_SAMPLED_OF_40
    s = result.summary()
    assert s["self_intersections_checked"] == "sampled"
    assert s["self_intersections_checked_frames"] == 9
    assert s["self_intersections_frames"] == AUTO_SAMPLED_OF_40
    unchecked = [m.self_intersections for m in result.metrics
                 if m.frame not in AUTO_SAMPLED_OF_40]
    assert len(unchecked) == 31 and set(unchecked) == {-1}
    explicit = run_cycle(trout, wave, frames=40, intersections="sampled")
    assert checked_frames(explicit) == SAMPLED_OF_40
    assert explicit.summary()["self_intersections_cost"] is None


def test_auto_on_one_frame_checks_it(trout, wave, sampled):
    result = run_cycle(trout, wave, frames=1)
    assert checked_frames(result) == [0]
    assert result.summary()["self_intersections_checked"] == "all"
    assert result.summary()["self_intersections_cost"] is None


def test_explicit_choices_do_not_time(trout, wave, sampled):
    assert checked_frames(run_cycle(trout, wave, frames=10, intersections="sampled")) == list(
        np.unique(np.linspace(0, 9, 8).round().astype(int)))
    assert checked_frames(run_cycle(trout, wave, frames=10, intersections="none")) == []
    assert checked_frames(run_cycle(trout, wave, frames=10, intersections="all")) == list(
        range(10))


def test_invalid_choice_lists_the_four(trout, wave, tmp_path):
    with pytest.raises(ValueError, match="'auto', 'all', 'sampled' or 'none'"):
        run_cycle(trout, wave, frames=2, intersections="every")
    with pytest.raises(ConfigError, match="is not one of: auto, all, sampled, none"):
        validate({"output": {"self_intersections": "every"}}, where="test.toml")
    with pytest.raises(ConfigError, match="is not one of: auto, all, sampled, none"):
        job_options(validate({}), intersections="every")
    with pytest.raises(SystemExit):
        build_parser().parse_args(["fish", "--self-intersections", "every"])


def test_cli_and_config_accept_auto():
    args = build_parser().parse_args(["fish", "--self-intersections", "auto"])
    assert args.intersections == "auto"
    assert build_parser().parse_args(["fish"]).intersections is None
    s = validate({"output": {"self_intersections": "auto"}})
    assert job_options(s).intersections == "auto"
    s = validate({"output": {"self_intersections": "sampled"}})
    assert job_options(s).intersections == "sampled"
    assert job_options(s, intersections="auto").intersections == "auto"


def test_cli_help_states_the_rule(capsys):
    with pytest.raises(SystemExit):
        main(["fish", "--help"])
    help_text = " ".join(capsys.readouterr().out.split())
    assert "auto" in help_text
    assert f"more than {cycle.AUTO_FACTOR:g} times the frame" in help_text
    assert f"more than {cycle.AUTO_SECONDS:g} s" in help_text


def test_summary_says_which_rule_was_applied(tmp_path, monkeypatch):
    settings = validate({"body": {"triangles": 3000}})
    monkeypatch.setattr(cycle, "AUTO_SECONDS", float("inf"))
    _, summary = run_job(settings, job_options(settings, out=tmp_path / "all", frames=12))
    assert summary["self_intersections_checked"] == "all"
    assert summary["self_intersections_checked_frames"] == 12
    assert summary["self_intersections_precision"] == "float32"  # STL frames

    monkeypatch.setattr(cycle, "AUTO_SECONDS", 0.0)
    monkeypatch.setattr(cycle, "AUTO_FACTOR", 0.0)
    out = tmp_path / "sampled"
    result, summary = run_job(settings, job_options(settings, out=out, frames=40))
    written = json.loads((out / "summary.json").read_text())
    assert written["self_intersections_checked"] == "sampled"
    assert written["self_intersections_checked_frames"] == 9
    assert written["self_intersections_frames"] == AUTO_SAMPLED_OF_40
    assert checked_frames(result) == AUTO_SAMPLED_OF_40
    rows = (out / "metrics.csv").read_text().strip().splitlines()[1:]
    si = [int(float(r.split(",")[9])) for r in rows]
    assert [k for k, v in enumerate(si) if v >= 0] == AUTO_SAMPLED_OF_40 and si.count(-1) == 31

    _, summary = run_job(settings, job_options(settings, out=tmp_path / "none", frames=3,
                                               intersections="none"))
    assert summary["self_intersections_checked"] == "none"
    assert summary["self_intersections_checked_frames"] == 0


def test_cli_run_with_auto(tmp_path, every_frame):
    cfg = tmp_path / "small.toml"
    cfg.write_text('[body]\nkind = "fish"\ntriangles = 3000\n'
                   '[output]\nself_intersections = "auto"\n')
    out = tmp_path / "run"
    assert main(["run", str(cfg), "--frames", "3", "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["self_intersections_checked"] == "all"
    assert summary["self_intersections_checked_frames"] == 3
    out2 = tmp_path / "run2"
    assert main(["run", str(cfg), "--frames", "3", "--out", str(out2),
                 "--self-intersections", "none"]) == 0
    assert json.loads((out2 / "summary.json").read_text())["self_intersections_checked"] == "none"
