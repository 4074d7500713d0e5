"""The package's import graph: stages import only downwards, no cycles, kernels import arrays only.

The stages, in the order data flows (README "Shape of the code"): the shared
vocabulary and utilities at the bottom, then mesh → body → motion → deform →
measure → cycle → outputs → config → pipeline → bench → commands → cli.  Inside
``outputs/`` the same holds for its sub-folders: ``folder.py`` → ``frames/`` → ``cfd/``
and ``graphics/`` (side by side: neither imports the other) → ``figures/`` (which
draws the data of all of them, and is the only place that imports matplotlib).  Each
test walks the source with ``ast`` (every ``import`` and ``from … import`` at any
depth), so it fails as soon as someone adds an upward or circular import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "undulate"

#: Rank of each stage; a module may import only modules of its own or a lower rank.
STAGES = {
    "errors": 0, "vocabulary": 0, "planar": 0, "limits": 0,
    "atomic": 1, "progress": 1, "inputs": 1, "signals": 1,
    "mesh": 2, "body": 3, "motion": 4, "deform": 5, "measure": 6, "cycle": 7,
    "outputs": 8, "config": 9, "pipeline": 10, "bench": 11, "commands": 12, "cli": 13,
    "__init__": 14,
}
#: Rank of each part of ``outputs/``; a module there may import only its own part or a
#: lower rank (two parts of one rank, cfd and graphics, do not import each other).
OUTPUT_STAGES = {"folder": 0, "frames": 1, "cfd": 2, "graphics": 2, "figures": 3}
#: The one part of the package that may import matplotlib (it draws; the others return data).
DRAWING = "undulate.outputs.figures"
#: What a compiled kernel module (``*_nb.py``) may import.
KERNEL_IMPORTS = {"numpy", "numba", "math", "undulate.errors"}


def module_name(path: Path) -> str:
    rel = path.relative_to(PACKAGE.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def stage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def output_stage(module: str) -> str | None:
    """The part of ``outputs/`` that holds a module (None outside it and for ``outputs``)."""
    parts = module.split(".")
    return parts[2] if len(parts) > 2 and parts[1] == "outputs" else None


def imports(path: Path):
    """(imported module, line, inside a function?) for every import of ``path``."""
    tree = ast.parse(path.read_text())
    out = []

    def walk(node, in_function):
        for child in ast.iter_child_nodes(node):
            inner = in_function or isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef)
            if isinstance(child, ast.Import):
                out.extend((a.name, child.lineno, in_function) for a in child.names)
            elif isinstance(child, ast.ImportFrom) and child.level == 0 and child.module:
                out.append((child.module, child.lineno, in_function))
                # `from undulate.deform.fish import table_nb` imports a module too
                out.extend((f"{child.module}.{a.name}", child.lineno, in_function)
                           for a in child.names if _is_module(f"{child.module}.{a.name}"))
            walk(child, inner)

    walk(tree, False)
    return out


def _is_module(name: str) -> bool:
    if not name.startswith("undulate."):
        return False
    p = PACKAGE.parent.joinpath(*name.split("."))
    return p.with_suffix(".py").is_file() or (p / "__init__.py").is_file()


def graph():
    """Module → set of undulate modules it imports (every depth), and the records."""
    edges, records = {}, []
    for path in sorted(PACKAGE.rglob("*.py")):
        mod = module_name(path)
        edges[mod] = set()
        for name, line, in_function in imports(path):
            records.append((mod, name, line, in_function))
            if name.startswith("undulate.") or name == "undulate":
                edges[mod].add(name)
    return edges, records


def cycles(edges):
    """Strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            w = w if w in edges else None
            if w is None:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in edges:
        if v not in index:
            visit(v)
    return out


def _package_edges(edges):
    # a package's __init__ is imported with every module below it: an edge a.b.c -> a.b
    # is implied; count only the edges written in the source
    return edges


def test_every_stage_is_known():
    edges, _ = graph()
    unknown = sorted({stage(m) for m in edges} - set(STAGES))
    assert not unknown, f"modules outside the known stages: {unknown}; add them to STAGES"


def test_no_import_cycle():
    edges, _ = graph()
    assert cycles(_package_edges(edges)) == []


def test_no_upward_import():
    edges, _ = graph()
    upward = [(m, t) for m, ts in edges.items() for t in ts
              if t.startswith("undulate.") and STAGES[stage(t)] > STAGES[stage(m)]]
    assert upward == [], f"upward imports (importer, imported): {upward}"


def test_every_output_part_is_known():
    edges, _ = graph()
    unknown = sorted({output_stage(m) for m in edges} - set(OUTPUT_STAGES) - {None})
    assert not unknown, f"outputs/ parts outside OUTPUT_STAGES: {unknown}; add them"


def test_outputs_import_only_downwards():
    edges, _ = graph()
    wrong = [(m, t) for m, ts in edges.items() for t in ts
             if output_stage(m) and output_stage(t) and output_stage(m) != output_stage(t)
             and OUTPUT_STAGES[output_stage(t)] >= OUTPUT_STAGES[output_stage(m)]]
    assert wrong == [], f"upward or sideways imports inside outputs/ (importer, imported): {wrong}"


def test_only_the_figures_draw():
    _, records = graph()
    drawing = [(m, n, line) for m, n, line, _ in records
               if (n == "matplotlib" or n.startswith("matplotlib."))
               and m != DRAWING and not m.startswith(DRAWING + ".")]
    assert drawing == [], f"matplotlib imported outside {DRAWING} (module, name, line): {drawing}"


def test_no_in_function_undulate_import():
    _, records = graph()
    # the command line imports its subcommands at start-up only
    inner = [(m, n, line) for m, n, line, f in records
             if f and n.startswith("undulate") and m != "undulate.cli"]
    assert inner == [], f"in-function imports of undulate modules: {inner}"


@pytest.mark.parametrize("path", sorted(PACKAGE.rglob("*_nb.py")), ids=lambda p: p.name)
def test_kernels_import_arrays_only(path):
    allowed = KERNEL_IMPORTS | {module_name(p) for p in PACKAGE.rglob("*_nb.py")}
    names = {n for n, _, _ in imports(path)}
    assert names <= allowed, f"{path.name} imports {sorted(names - allowed)}"


def test_checker_sees_violations(tmp_path):
    # the walk must catch an in-function upward import and a cycle
    src = "def f():\n    from undulate.cli import main\n"
    (tmp_path / "m.py").write_text(src)
    assert imports(tmp_path / "m.py") == [("undulate.cli", 2, True)]
    assert cycles({"a": {"b"}, "b": {"a"}, "c": {"a"}}) == [["a", "b"]]
    assert output_stage("undulate.outputs.cfd.case") == "cfd"
    assert output_stage("undulate.outputs") is None and output_stage("undulate.mesh.io") is None
