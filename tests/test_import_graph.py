"""The package's import graph: stages import only downwards, no cycles, kernels import arrays only.

The stages, in the order data flows (README "Code layout"): the shared
vocabulary, the utilities and the validated settings (``config``, which every stage
builds its part from) at the bottom, then mesh → body → motion → deform → measure →
cycle → outputs → job → pipeline → bench → commands → cli; inside a stage split by
concern, its parts in the same way (mesh: basics → io → intersect → integrity → repair;
outputs: ``folder.py`` → ``frames/`` → ``cfd/`` and ``graphics/``, side by side, neither
importing the other → ``figures/``, which draws the data of all of them and is the only
place that imports matplotlib).  Each test walks the source with ``ast`` (every
``import`` and ``from … import`` at any depth), so it fails as soon as someone adds an
upward or circular import.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "undulate"

#: Rank of each stage; a module may import only modules of its own or a lower rank.
STAGES = {
    "errors": 0, "vocabulary": 0, "planar": 0, "limits": 0,
    "atomic": 1, "progress": 1, "kernel_cache": 1, "inputs": 1, "signals": 1, "config": 1,
    "mesh": 2, "body": 3, "motion": 4, "deform": 5, "measure": 6, "cycle": 7,
    "outputs": 8, "job": 9, "pipeline": 10, "bench": 11, "commands": 12, "cli": 13,
    "__init__": 14,
}
#: Rank of each part (sub-folder or module) of a stage split by concern, in the order data
#: flows through it; a module of such a stage may import only parts of its own or a lower
#: rank.  mesh: the array basics, reading and writing, the self-intersection detector,
#: the integrity measures on it, then the verdict, the repairs and preparation.
PARTS = {
    "mesh": {"arrays": 0, "topology": 0, "measures": 0, "sampling": 0, "io": 1, "intersect": 2,
             "integrity": 3, "repair": 4},
    "mesh.io": {"stl_nb": 0, "surface": 0, "gltf_input": 0, "stl": 1, "vtk_input": 1,
                "formats": 2, "read": 3},
    # exact decision, certificates, broad phase (once per mesh, then each frame), the driver
    "mesh.intersect": {"predicates_nb": 0, "emulation_nb": 1, "certificates_nb": 2, "plan_nb": 2,
                       "broad_nb": 3, "adjacent_nb": 3, "pairs": 4},
    "mesh.repair": {"near": 0, "repair": 0, "verdict": 1, "slivers": 2, "prepare": 2, "load": 2},
    # outputs: cfd and graphics share a rank and do not import each other (see below)
    "outputs": {"folder": 0, "frames": 1, "cfd": 2, "graphics": 2, "figures": 3},
}
#: Parts of one rank that stay apart: neither imports the other.
APART = {"outputs": ("cfd", "graphics")}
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


def part(module: str, parent: str) -> str | None:
    """The part of stage ``parent`` (``"mesh.io"``) that ``module`` belongs to, if any."""
    prefix = f"undulate.{parent}."
    return module[len(prefix):].split(".")[0] if module.startswith(prefix) else None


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


def test_every_part_is_known():
    edges, _ = graph()
    unknown = sorted(f"{parent}.{part(m, parent)}" for parent in PARTS for m in edges
                     if part(m, parent) not in (None, *PARTS[parent]))
    assert not unknown, f"modules outside the known parts: {unknown}; add them to PARTS"


def test_no_upward_import_inside_a_stage():
    edges, _ = graph()
    upward = [(m, t) for m, ts in edges.items() for t in ts for parent, rank in PARTS.items()
              if part(m, parent) in rank and part(t, parent) in rank
              and rank[part(t, parent)] > rank[part(m, parent)]]
    assert upward == [], f"upward imports inside a stage (importer, imported): {upward}"


def test_parts_kept_apart_do_not_import_each_other():
    edges, _ = graph()
    wrong = [(m, t) for m, ts in edges.items() for t in ts for parent, names in APART.items()
             if part(m, parent) in names and part(t, parent) in names
             and part(m, parent) != part(t, parent)]
    assert wrong == [], f"sideways imports (importer, imported): {wrong}"


def test_only_the_figures_draw():
    _, records = graph()
    drawing = [(m, n, line) for m, n, line, _ in records
               if (n == "matplotlib" or n.startswith("matplotlib."))
               and m != DRAWING and not m.startswith(DRAWING + ".")]
    assert drawing == [], f"matplotlib imported outside {DRAWING} (module, name, line): {drawing}"


def test_no_in_function_undulate_import():
    _, records = graph()
    # the command line imports the one subcommand it runs (build_parser, _dispatch)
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
    # a part is named from the module path; the stage's own package is no part of it
    assert part("undulate.mesh.io.stl", "mesh") == "io"
    assert part("undulate.mesh.io.stl", "mesh.io") == "stl"
    assert part("undulate.mesh.io", "mesh.io") is None
    assert part("undulate.outputs.cfd.case", "outputs") == "cfd"
