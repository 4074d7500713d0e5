"""The rules of the package's shape: short modules and functions, one vocabulary, tested kernels.

Each test walks ``src/undulate`` with ``ast`` (nothing is imported but the vocabulary),
so it fails as soon as a module grows past its bound, copies a name of
:mod:`undulate.vocabulary` or adds a compiled kernel without its test.  A kept exception
is written here with its reason, and an exception that no longer applies fails too, so
that the lists only shrink.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from undulate import vocabulary

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "undulate"
TESTS = ROOT / "tests"

# ------------------------------------------------------------------ sizes
#: A module longer than this (lines) or a function longer than this (lines, decorators
#: left out, its nested functions included) holds two things that want two places.
MODULE_LINES = 800
FUNCTION_LINES = 120
#: Kept exceptions, by qualified name (module, or module.function / module.Class.method),
#: each with its reason.  None is kept today.
LONG: dict[str, str] = {}


def module_name(path: Path) -> str:
    """``src/undulate/a/b.py`` -> ``undulate.a.b`` (a package's ``__init__`` is the package)."""
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def sources() -> list[Path]:
    return sorted(PACKAGE.rglob("*.py"))


def long_definitions(text: str, name: str) -> dict[str, int]:
    """Qualified name -> lines, of module ``name`` (source ``text``) and of its functions,
    for those past their bound."""
    out = {}
    if len(text.splitlines()) > MODULE_LINES:
        out[name] = len(text.splitlines())

    def walk(node, prefix):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
                qual = f"{prefix}.{child.name}"
                lines = child.end_lineno - child.lineno + 1
                if not isinstance(child, ast.ClassDef) and lines > FUNCTION_LINES:
                    out[qual] = lines
                walk(child, qual)
            else:
                walk(child, prefix)

    walk(ast.parse(text), name)
    return out


def test_no_module_or_function_too_long():
    found = {}
    for path in sources():
        found.update(long_definitions(path.read_text(), module_name(path)))
    new = {k: v for k, v in found.items() if k not in LONG}
    assert not new, (f"longer than {MODULE_LINES} lines (a module) or {FUNCTION_LINES} "
                     f"(a function): {new}; split it by concern, or keep it in LONG with "
                     "the reason")
    gone = sorted(set(LONG) - set(found))
    assert not gone, f"no longer too long (remove them from LONG): {gone}"


# ------------------------------------------------------------------ vocabulary
#: Names that only :mod:`undulate.vocabulary` may gather in a literal collection: two or
#: more of one kind in a tuple, list, set or dict (keys or values) elsewhere is a copy.
KINDS = {
    "method": {*vocabulary.FISH_METHODS, *vocabulary.HUMAN_METHODS},
    "pivot": set(vocabulary.PIVOT_NAMES),
    "joint": set(vocabulary.JOINT_NAMES),
    "part": set(vocabulary.PART_NAMES),
    "angle": set(vocabulary.ANGLE_NAMES),
    "vertebra": set(vocabulary.VERTEBRAE),
    "signed axis": set(vocabulary.SIGNED_AXES),
    "axis": set(vocabulary.AXIS_NAMES),
}
#: Modules whose copies are known, with the reason they are kept.  None is kept today.
KNOWN_COPIES: dict[str, str] = {}


def vocabulary_copies(tree: ast.AST) -> list[tuple[int, str, list[str]]]:
    """``(line, kind, names)`` of every literal collection holding two names of one kind."""
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Tuple | ast.List | ast.Set):
            items = node.elts
        elif isinstance(node, ast.Dict):
            items = [k for k in node.keys if k is not None] + node.values
        else:
            continue
        words = {i.value for i in items if isinstance(i, ast.Constant) and isinstance(i.value, str)}
        for kind, names in KINDS.items():
            if len(words & names) >= 2:
                out.append((node.lineno, kind, sorted(words & names)))
    return out


def test_one_vocabulary():
    found = {}
    for path in sources():
        if path == PACKAGE / "vocabulary.py":
            continue
        copies = vocabulary_copies(ast.parse(path.read_text()))
        if copies:
            found[module_name(path)] = copies
    new = {m: c for m, c in found.items() if m not in KNOWN_COPIES}
    assert not new, ("names of undulate.vocabulary copied as literals (module: line, kind, "
                     f"names): {new}; import them from undulate.vocabulary")
    gone = sorted(set(KNOWN_COPIES) - set(found))
    assert not gone, f"no copies left (remove them from KNOWN_COPIES): {gone}"


# ------------------------------------------------------------------ kernels
#: Stages whose kernels' mirrored test file is only required to exist and import them (no
#: test named for the comparison): none today.
KERNEL_NAME_UNCHECKED: dict[str, str] = {}
#: Words of the name of a kernel-against-reference test (``pytest -k "kernel or compiled"``
#: runs them all).
KERNEL_TEST_WORDS = ("kernel", "compiled")


def kernels() -> list[Path]:
    return sorted(PACKAGE.rglob("*_nb.py"))


def mirrored_test(kernel: Path) -> Path:
    """``src/undulate/<dir>/<x>_nb.py`` -> ``tests/<dir>/test_<x>.py``."""
    rel = kernel.relative_to(PACKAGE)
    return TESTS / rel.parent / f"test_{rel.stem.removesuffix('_nb')}.py"


def imported_modules(tree: ast.AST) -> set[str]:
    """Every module an ``import`` or ``from … import`` names, at any depth (and ``from a
    import b`` as ``a.b`` too, which is a module when ``b`` is one)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out.update(f"{node.module}.{a.name}" for a in node.names)
    return out


def kernel_test_gaps(kernel: Path) -> list[str]:
    """What the kernel's mirrored test file lacks (empty: it has its reference test).

    The rule: for ``src/undulate/<dir>/<x>_nb.py`` the file ``tests/<dir>/test_<x>.py``
    exists, imports ``undulate.<dir>.<x>_nb`` or ``undulate.<dir>.<x>`` (the module
    beside the kernel that calls it and holds, or names, its numpy reference), and
    defines a test function whose name holds one of :data:`KERNEL_TEST_WORDS` (the
    test that calls the kernel's path and the reference on the same inputs and
    compares them).
    """
    test = mirrored_test(kernel)
    if not test.is_file():
        return [f"no {test.relative_to(ROOT)}"]
    name = module_name(kernel)
    tree = ast.parse(test.read_text())
    gaps = []
    if not imported_modules(tree) & {name, name.removesuffix("_nb")}:
        gaps.append(f"{test.name} imports neither {name} nor {name.removesuffix('_nb')}")
    unchecked = any(name.startswith(stage + ".") for stage in KERNEL_NAME_UNCHECKED)
    tests = [n.name for n in ast.walk(tree)
             if isinstance(n, ast.FunctionDef) and n.name.startswith("test_")]
    if not unchecked and not any(w in t for t in tests for w in KERNEL_TEST_WORDS):
        gaps.append(f"{test.name} has no test named with {' or '.join(KERNEL_TEST_WORDS)}")
    return gaps


@pytest.mark.parametrize("kernel", kernels(), ids=lambda p: module_name(p))
def test_kernel_has_its_reference_test(kernel):
    gaps = kernel_test_gaps(kernel)
    assert not gaps, f"{module_name(kernel)}: {'; '.join(gaps)}"


# ------------------------------------------------------------------ test files
def test_test_file_names_are_unique():
    # pytest imports each test file by its base name (tests/ has no packages): two files
    # of one name in two folders stop the whole collection ("import file mismatch")
    seen: dict[str, list[str]] = {}
    for path in sorted(TESTS.rglob("test_*.py")):
        seen.setdefault(path.name, []).append(str(path.relative_to(ROOT)))
    twice = {name: paths for name, paths in seen.items() if len(paths) > 1}
    assert not twice, f"test files of one name: {twice}; name them after their folder too"


# ------------------------------------------------------------------ the checks themselves
def test_the_checks_see_what_they_forbid():
    line = "        x = 1\n"
    src = (f"class C:\n    def f(self):\n{line * FUNCTION_LINES}"         # one line too many
           f"    def g(self):\n{line * (FUNCTION_LINES - 1)}"            # just within
           "M = ('rigid', 'hybrid')\nA = {'axial': 0, 'dorsal': 2}\nP = ['hip']\n")
    assert long_definitions(src, "m") == {"m.C.f": FUNCTION_LINES + 1}
    assert long_definitions("\n" * (MODULE_LINES + 1), "m") == {"m": MODULE_LINES + 1}
    copies = vocabulary_copies(ast.parse(src))
    assert [(kind, names) for _, kind, names in copies] == [
        ("method", ["hybrid", "rigid"]), ("axis", ["axial", "dorsal"])]
    assert imported_modules(ast.parse("from undulate.a import b_nb\nimport c.d\n")) == {
        "undulate.a", "undulate.a.b_nb", "c.d"}
    assert mirrored_test(PACKAGE / "deform" / "fish" / "table_nb.py") == (
        TESTS / "deform" / "fish" / "test_table.py")
