"""The output-folder rules: what --overwrite may replace, and what it must leave alone."""

from __future__ import annotations

import json
import os

import pytest

from undulate.errors import OutputError
from undulate.outputs.folder import MARKER, OutputFolder, check_output_folder, covered


def _run(out, *, overwrite=False, inputs=(), files=("metrics.csv", "frames/frame_0000.stl")):
    """A complete earlier run in ``out``: marker, claims and the files."""
    with OutputFolder.open(out, overwrite=overwrite, inputs=inputs, command="test",
                           claims=("frames", "frames/frame_*.stl", "metrics.csv")) as f:
        (out / "frames").mkdir(exist_ok=True)
        for name in files:
            (out / name).write_text("data")
    return f


def test_a_new_folder_is_marked_first_and_unlocked_at_the_end(tmp_path):
    out = tmp_path / "a" / "b" / "out"
    f = _run(out)
    marker = json.loads((out / MARKER).read_text())
    assert marker["format"] == 1 and marker["command"] == "test" and len(marker["run"]) == 16
    assert marker["claims"] == ["frames", "frames/frame_*.stl", "metrics.csv"]
    assert not list(tmp_path.rglob("*undulate-lock"))
    assert f.created


def test_an_earlier_run_is_replaced_with_exactly_its_claims(tmp_path):
    out = tmp_path / "out"
    _run(out, files=("metrics.csv", "frames/frame_0000.stl", "frames/frame_0001.stl",
                     "frames/.frame_0002.stl.0123456789ab.tmp"))
    assert check_output_folder(out, overwrite=True) == "replace"
    _run(out, overwrite=True, files=("metrics.csv",))
    assert sorted(p.name for p in out.rglob("*")) == [MARKER, "frames", "metrics.csv"]


@pytest.mark.parametrize("extra, needle", [
    ("notes.txt", "did not write 'notes.txt'"),
    ("frames/frame_0000.obj", "did not write 'frames/frame_0000.obj'"),
    ("thesis/chapter1.tex", "did not write 'thesis"),
])
def test_a_file_the_marker_does_not_cover_stops_the_replacement(tmp_path, extra, needle):
    out = tmp_path / "out"
    _run(out)
    (out / extra).parent.mkdir(parents=True, exist_ok=True)
    (out / extra).write_text("mine")
    with pytest.raises(OutputError, match=needle):
        _run(out, overwrite=True)
    assert (out / extra).read_text() == "mine" and (out / "metrics.csv").exists()


def test_a_folder_without_a_marker_is_not_replaced(tmp_path):
    out = tmp_path / "mydata"
    (out / "thesis").mkdir(parents=True)
    (out / "summary.json").write_text("{}")
    (out / "thesis" / "chapter1.tex").write_text("tex")
    with pytest.raises(OutputError, match="not an undulate output folder"):
        check_output_folder(out, overwrite=True)
    (out / MARKER).write_text("{not json")
    with pytest.raises(OutputError, match="not an undulate output folder"):
        check_output_folder(out, overwrite=True)


def test_cwd_its_parents_and_home_are_never_replaced(tmp_path, monkeypatch):
    out = tmp_path / "work"
    _run(out)
    (out / "sub").mkdir()
    monkeypatch.chdir(out)
    with pytest.raises(OutputError, match="current folder"):
        check_output_folder(".", overwrite=True)
    monkeypatch.chdir(out / "sub")
    with pytest.raises(OutputError, match="holds the current folder"):
        check_output_folder(out, overwrite=True)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("HOME", str(out))
    with pytest.raises(OutputError, match="home folder"):
        check_output_folder(out, overwrite=True)


def test_inputs_inside_and_symbolic_links_are_refused(tmp_path):
    out = tmp_path / "out"
    _run(out)
    with pytest.raises(OutputError, match="contains the input"):
        check_output_folder(out, overwrite=True, inputs=[out / "parts.npy"])
    link = tmp_path / "link"
    link.symlink_to(out, target_is_directory=True)
    with pytest.raises(OutputError, match="symbolic link"):
        check_output_folder(link, overwrite=True)
    dangling = tmp_path / "dangling"
    dangling.symlink_to(tmp_path / "nowhere")
    with pytest.raises(OutputError, match="which does not exist"):
        check_output_folder(dangling, overwrite=False)


def test_a_second_run_is_refused_while_the_first_holds_the_folder(tmp_path):
    out = tmp_path / "out"
    first = OutputFolder.open(out, overwrite=False, command="one", claims=("a",))
    try:
        (out / "a").write_text("1")
        with pytest.raises(OutputError, match=f"another undulate run \\(pid {os.getpid()}\\)"):
            OutputFolder.open(out, overwrite=True, command="two")
    finally:
        first.close()
    OutputFolder.open(out, overwrite=True, command="two").close()


def test_remove_claimed_leaves_nothing_new(tmp_path):
    out = tmp_path / "x" / "y" / "out"
    f = OutputFolder.open(out, overwrite=False, claims=("frames", "frames/*"))
    (out / "frames").mkdir()
    (out / "frames" / "f.stl").write_text("1")
    f.remove_claimed()
    f.close()
    assert list(tmp_path.iterdir()) == []


def test_covered():
    claims = ["frames", "frames/frame_*.stl", "foam/*"]
    assert covered("frames/frame_0001.stl", claims)
    assert covered("frames/.frame_0001.stl.0123456789ab.tmp", claims)
    assert covered("foam/constant/boundaryData/body/0/pointDisplacement", claims)
    assert covered(MARKER, claims) and covered(f".{MARKER}.0123456789ab.tmp", claims)
    assert not covered("frames/frame_0001.obj", claims)
    assert not covered("frames/.frame_0001.stl.tmp", claims)
