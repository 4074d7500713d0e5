"""The README's commands and its Python example stay true; every page's links lead somewhere."""

import re
from pathlib import Path
from urllib.parse import unquote

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def test_readme_starts_with_the_setup_commands_and_the_flow_case():
    block = re.search(r"```sh\n(.*?)```", README, re.S).group(1).strip().splitlines()
    assert len(block) == 4
    assert "undulate case fish --out" in block[2] and block[3].startswith("trout-case/Allrun")
    assert "pip install ." in block[0]
    assert "undulate fish" in block[0] and "undulate human" in block[0]
    assert "pip install '.[test,prepare]'" in block[1] and "pytest" in block[1]
    ci = (ROOT / ".ci" / "run").read_text()
    assert ".venv/bin/python -m pytest" in ci and "'.[test,prepare]'" in ci


def test_readme_python_example_runs():
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    namespace = {}
    exec(compile(code, "README.md", "exec"), namespace)
    result = namespace["result"]
    assert result.summary()["length_error_max_pct"] < 1e-6
    assert namespace["pose"].V.shape == (namespace["body"].n_vertices, 3)


def relative_links(text: str) -> list[str]:
    """Targets of the Markdown links and images of ``text`` that are not URLs or anchors.

    Code (fenced blocks and inline spans) is left out: a path quoted there is an example,
    not a link.
    """
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    text = re.sub(r"(`+).+?\1", "", text)
    links = re.findall(r"!?\[[^\]]*\]\(<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\)", text)
    links += re.findall(r"^ {0,3}\[[^\]]+\]:\s*<?(\S+?)>?(?:\s|$)", text, flags=re.M)
    return [t for t in links if not re.match(r"[a-zA-Z][a-zA-Z0-9+.-]*:", t)
            and not t.startswith("#")]


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves_inside_the_repository(page):
    bad = []
    for link in relative_links(page.read_text()):
        target = (page.parent / unquote(link.split("#")[0])).resolve()
        if not (target == ROOT or ROOT in target.parents) or not target.exists():
            bad.append(link)
    assert not bad, f"{page.name}: links to nothing in the repository: {bad}"


def test_docs_index_lists_every_page():
    index = ROOT / "docs" / "README.md"
    listed = {(index.parent / t).resolve() for t in relative_links(index.read_text())}
    pages = {p.resolve() for p in (ROOT / "docs").glob("*.md")} - {index}
    assert sorted(p.name for p in pages - listed) == []


def test_the_link_check_sees_links_and_skips_code():
    text = ("[a](docs/x.md#s) ![b](<f.png>) [c](https://e.org) [d](#top) `[e](no.md)`\n"
            "```\n[f](no.md)\n```\n[g]: ../out.md\n")
    assert relative_links(text) == ["docs/x.md#s", "f.png", "../out.md"]
