"""What a run is asked to do: options merged over [output], the files it reads and writes."""

from pathlib import Path

import pytest

from undulate.config import validate
from undulate.errors import ConfigError
from undulate.job import JobOptions, job_options, run_claims, run_inputs
from undulate.vocabulary import FORMATS

ALWAYS = ["metrics.csv", "summary.json", "frames", "landmarks.json", "landmarks.png"]


def test_claims_follow_the_formats_and_the_figures():
    assert run_claims(JobOptions(out=Path("o"), formats=())) == ALWAYS
    assert run_claims(JobOptions(out=Path("o"))) == ALWAYS + ["frames/frame_*.stl"]
    every = run_claims(JobOptions(out=Path("o"), formats=FORMATS, plots=True))
    assert set(every) - set(ALWAYS) == {
        "frames/frame_*.stl", "frames/frame_*.vtp", "cycle.pvd", "foam", "foam/*", "cycle.glb",
        "viewer.html",
        "cycle.usdc", ".cycle.usdc.*.tmp.usdc", "plots", "plots/*"}


def test_inputs_are_the_files_given_not_the_automatic_landmarks():
    s = validate({"body": {"kind": "human", "landmarks": "auto", "parts": "p.npy"},
                  "mesh": {"path": "m.stl"}})
    assert run_inputs(s) == ["m.stl", "p.npy"]
    assert run_inputs(validate({"body": {"kind": "human", "landmarks": "lm.json"}})) == ["lm.json"]
    assert run_inputs(validate({})) == []


def test_command_line_over_the_output_table():
    s = validate({"output": {"frames": 12, "formats": ["vtp"], "plots": True}})
    o = job_options(s)
    assert (o.out, o.frames, o.formats, o.plots) == (Path("out/fish"), 12, ("vtp",), True)
    o = job_options(s, out="x", frames=3, formats=("stl", "glb"), plots=False)
    assert (o.out, o.frames, o.formats, o.plots) == (Path("x"), 3, ("stl", "glb"), False)


@pytest.mark.parametrize("kw, match", [
    ({"formats": ("stl", "obj")}, "unknown 'obj'"),
    ({"frames": 0}, "--frames"),
])
def test_bad_options_are_named(kw, match):
    with pytest.raises(ConfigError, match=match):
        job_options(validate({}), **kw)
