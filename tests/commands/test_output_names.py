"""An option that writes one kind of file takes only a name of that kind.

A slip (``--json body.stl``, ``--plot kick.toml``) must not write a report over a file
of the user's; every such option goes through ``undulate.atomic.output_named`` and is
checked before any work (a bench run takes minutes).
"""

from __future__ import annotations

import pytest

from undulate.atomic import output_named
from undulate.cli import main
from undulate.errors import OutputError

CONTENT = b"solid body\nendsolid body\n"


@pytest.mark.parametrize("argv", [
    ["bench", "--faces", "1000", "--no-memory", "--json", "{victim}"],
    ["bench", "--faces", "1000", "--no-memory", "--plot", "{victim}"],
    ["fit", "kick", "{markers}", "--out", "{toml}", "--plot", "{victim}"],
    ["fit", "kick", "{markers}", "--out", "{victim}"],
])
def test_a_file_option_never_writes_over_another_kind(tmp_path, capsys, argv):
    victim = tmp_path / "body.stl"
    victim.write_bytes(CONTENT)
    names = {"victim": str(victim), "markers": str(tmp_path / "markers.csv"),
             "toml": str(tmp_path / "kick.toml")}
    assert main([a.format(**names) for a in argv]) != 0
    assert victim.read_bytes() == CONTENT
    assert "ending in" in capsys.readouterr().err
    assert not (tmp_path / "kick.toml").exists()


def test_output_named_takes_any_case_of_the_suffix(tmp_path):
    assert output_named(tmp_path / "A.PNG", ".png", "--plot") == tmp_path / "A.PNG"
    with pytest.raises(OutputError, match="--json writes a .json file"):
        output_named(tmp_path / "a.json.txt", ".json", "--json")
