"""The motion-expression parser: the whitelist grammar, its limits, and that nothing runs.

Three independent references:

* the accepted expressions equal sympy's own reading of the same (trusted, constant)
  test strings, value by value and derivative by derivative;
* a recogniser built on Python's ``ast.parse`` (parsing only; the tree is inspected,
  never compiled) decides what the grammar allows: the parser must accept nothing that
  recogniser refuses, and refuse what it accepts only for a stated limit;
* while the fuzz runs, ``open``, ``eval``, ``exec``, ``os.system``, ``os.popen`` and
  ``subprocess.Popen`` raise, and the sentinel file of the injection strings must not
  appear.
"""

from __future__ import annotations

import ast
import builtins
import io
import os
import re
import subprocess
import sys
import time
from collections import Counter

import numpy as np
import pytest
import sympy
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sympy.core.function import AppliedUndef

from undulate.errors import MotionError
from undulate.motion import expression as ex

TROUT = "(a*X**2 + b*X)*sin(c*X - 2*pi*t)"
TROUT_PARAMETERS = {"a": 0.023, "b": 0.2573, "c": 15.0}

#: Expressions of the docs, the tests and the examples, and one per function and constant.
VALID = [
    (TROUT, TROUT_PARAMETERS),
    ("0.02*X*sin(2*X - 2*pi*t)", {}),
    ("2*X*sin(15*X - 2*pi*t)", {}),
    ("0.01 + 0.1 * X * sin(2*pi*t)", {}),
    ("q * X * sin(2*pi*t)", {"q": 0.1}),
    ("0*X", {}),
    ("X*sin(t)*cos(X)*tan(0.1*X)", {}),
    ("0.1*X*asin(0.5*X)*acos(0.1*X)*atan(X - t)", {}),
    ("X*(sinh(X) + cosh(t) - tanh(X*t))", {}),
    ("X*exp(-X**2)*log(2 + X**2)*sqrt(1 + X**2)", {}),
    ("A*X**2*sin(k*X - 2*pi*t + phi)/L", {"A": 0.1, "k": 12.0, "phi": 0.3, "L": 0.4}),
    ("-X**2 + 2**-1*X - (X/3)**3 + E**(-X) - 1", {}),
    ("X^2*sin(2*pi*t)", {}),  # '^' reads as a power, as sympy did
    ("1.5e-2*X*sin(.5*X - 2.*pi*t) + 3E-3*X", {}),
]

#: What sympy itself makes of the names (the reference reading of the trusted strings).
_SYMPY_NAMES = {"X": ex.X, "t": ex.t, "pi": sympy.pi, "E": sympy.E, **ex.FUNCTIONS}


def _reference(text: str, params: dict) -> sympy.Expr:
    namespace = dict(_SYMPY_NAMES, **{k: sympy.Float(v, 17) for k, v in params.items()})
    return sympy.sympify(text, locals=namespace, convert_xor=True)


@pytest.mark.parametrize("text, params", VALID, ids=[v[0][:30] for v in VALID])
def test_parsed_expression_equals_sympys_reading(text, params):
    got, ref = ex.parse_expression(text, params), _reference(text, params)
    assert got.free_symbols <= {ex.X, ex.t}
    Xs = np.linspace(-0.3, 0.3, 13)[:, None]
    ts = np.linspace(0.0, 1.0, 7)[None, :]
    for nx, nt in ((0, 0), (1, 0), (3, 0), (0, 1)):
        a = sympy.lambdify((ex.X, ex.t), sympy.diff(got, ex.X, nx, ex.t, nt), "numpy")
        b = sympy.lambdify((ex.X, ex.t), sympy.diff(ref, ex.X, nx, ex.t, nt), "numpy")
        va = np.broadcast_to(a(Xs, ts), (13, 7))
        vb = np.broadcast_to(b(Xs, ts), (13, 7))
        np.testing.assert_allclose(va, vb, rtol=1e-13, atol=1e-15)


def test_trout_wave_is_symbolically_the_same():
    got, ref = ex.parse_expression(TROUT, TROUT_PARAMETERS), _reference(TROUT, TROUT_PARAMETERS)
    assert sympy.simplify(got - ref) == 0


def test_precedence_and_associativity_follow_python():
    p = ex.parse_expression
    assert p("-X**2") == -(ex.X**2)
    assert p("2**3**2") == 512  # right-associative: 2**(3**2)
    assert p("X/2/4") == ex.X / 8
    assert p("X - t - 1") == ex.X - ex.t - 1
    assert p("2**-1") == sympy.Rational(1, 2)
    assert p("X^2") == p("X**2")


INJECTIONS = [
    "(x for x in [1]).gi_frame.f_globals['_'+'_import'+'_'+'_']('os').system('touch pwned')",
    "open('/etc/passwd').read()",
    "__import__('os').system('touch pwned')",
    "__import__",
    "lambda: X",
    "(lambda: X)()",
    "X.__class__",
    "X.__class__.__mro__[1].__subclasses__()",
    "sin.__globals__",
    "X[0]",
    "'X'",
    '"touch pwned"',
    "log(X, 2)",
    "sin(X, t)",
    "9**9**9",
    "X**9**9**9",
    "(X**8)**16",
    "2**2**2**2**2",
    "exp(exp(exp(100.0)))",
    "1e400*X",
    "X; import os",
    "X if t else X",
    "[X for X in t]",
    "{X}",
    "X @ t",
    "X == t",
    "X < t",
    "not X",
    "X and t",
    "x = 1",
    "X!",
    "eval('1')",
    "exec('1')",
    "getattr(X, 'free_symbols')",
    "Symbol('z')",
    "Function('f')(X)",
    "Abs(X)",
    "abs(X)",
    "Heaviside(X)",
    "sympify('X')",
    "S('X')",
    "1_000*X",
    "0x10*X",
    "1j*X",
    "X\\\nt",
    "`X`",
    "$X",
    "X #comment",
    "X" + "*X" * (ex.MAX_NODES + 1),
    "(" * (ex.MAX_DEPTH + 1) + "X" + ")" * (ex.MAX_DEPTH + 1),
    "-" * (ex.MAX_DEPTH + 1) + "X",
    "X*" + "1" * (ex.MAX_LITERAL_DIGITS + 1),
    " " * ex.MAX_LENGTH + "X",
]


class _Executed(AssertionError):
    pass


class Guard:
    """While active, ``open``, ``eval``, ``exec`` and process creation raise and are recorded."""

    TARGETS = ((builtins, "open"), (io, "open"), (builtins, "eval"), (builtins, "exec"),
               (os, "system"), (os, "popen"), (subprocess, "Popen"))

    def __init__(self):
        self.calls: list[str] = []
        self._saved: list = []

    def _refuse(self, name, real):
        def fn(*args, **kwargs):
            # sympy imports some modules on first use; the import system runs their code
            caller = sys._getframe(1).f_globals.get("__name__", "")
            if name.endswith("exec") and caller.startswith("importlib"):
                return real(*args, **kwargs)
            self.calls.append(name)
            raise _Executed(f"{name} was called with {args!r}"[:300])
        return fn

    def __enter__(self):
        for mod, name in self.TARGETS:
            real = getattr(mod, name)
            self._saved.append((mod, name, real))
            setattr(mod, name, self._refuse(f"{mod.__name__}.{name}", real))
        return self

    def __exit__(self, *exc):
        while self._saved:
            mod, name, value = self._saved.pop()
            setattr(mod, name, value)
        return False


@pytest.fixture
def nothing_runs(monkeypatch, tmp_path):
    """A :class:`Guard` for the parser calls; the cwd is a fresh folder with no ``pwned``."""
    monkeypatch.chdir(tmp_path)
    guard = Guard()
    yield guard
    assert not (tmp_path / "pwned").exists()
    assert guard.calls == []


def _refused(text, params=None) -> MotionError:
    with pytest.raises(MotionError) as info:
        ex.parse_expression(text, params or {})
    return info.value


def _parser_steps(monkeypatch) -> Counter:
    """Count the operands and operators the parser builds (its work) while the test runs."""
    steps = Counter()
    count = ex._Parser.count

    def counted(parser, tok):
        steps["nodes"] += 1
        return count(parser, tok)

    monkeypatch.setattr(ex._Parser, "count", counted)
    return steps


@pytest.mark.parametrize("text", INJECTIONS, ids=[f"{k:02d}" for k in range(len(INJECTIONS))])
def test_injections_are_refused_and_nothing_runs(text, nothing_runs, monkeypatch):
    steps = _parser_steps(monkeypatch)
    with nothing_runs:
        msg = str(_refused(text))
    if steps["nodes"]:  # past the tokenizer: bounded work (not time, which a loaded
        assert steps["nodes"] <= len(ex.tokenize(text))  # machine stretches), a step a token
    assert msg.startswith("motion.expression") and "column " in msg
    assert "\n" not in msg and len(msg) < 400


def test_message_names_token_and_column():
    msg = str(_refused("0.1*X*sin(2*pi*t)[0]"))
    assert "column 18: '['" in msg and "subscripts are not allowed" in msg
    msg = str(_refused("0.1*X*sinn(t)"))
    assert "column 7: 'sinn'" in msg and "unknown name sinn" in msg
    msg = str(_refused("X**2**7"))
    assert "column 2: '**'" in msg and f"limit of {ex.MAX_EXPONENT}" in msg


@pytest.mark.parametrize("name, value, needle", [
    ("sin", 1.0, "cannot be a parameter"),
    ("X", 1.0, "cannot be a parameter"),
    ("__class__", 1.0, None),
    ("a b", 1.0, "cannot be a parameter"),
    ("a", float("nan"), "must be finite"),
    ("a", float("inf"), "must be finite"),
    ("a", True, "expected a number"),
    ("a", "0.5", "expected a number"),
])
def test_bad_parameters_are_refused(name, value, needle):
    if needle is None:  # a legal identifier: the value is used, not the name's meaning
        assert ex.parse_expression(f"{name}*X", {name: value}) == sympy.Float(1.0, 17) * ex.X
        return
    assert needle in str(_refused("a*X", {name: value}))


def test_exponent_limit_is_exact():
    assert ex.parse_expression(f"X**{ex.MAX_EXPONENT}") == ex.X**ex.MAX_EXPONENT
    assert ex.parse_expression(f"X**-{ex.MAX_EXPONENT}") == ex.X**-ex.MAX_EXPONENT
    _refused(f"X**{ex.MAX_EXPONENT + 1}")
    assert ex.parse_expression("(X**8)**8") == ex.X**64
    _refused("(X**8)**9")


# ------------------------------------------------------------------ the recogniser
_CHARACTERS = set("0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_ \t+-*/^().")
_DECIMAL = re.compile(r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_BINOPS = (ast.Add, ast.Sub, ast.Mult, ast.Div, ast.Pow, ast.BitXor)


def grammar_allows(text: str, names: set[str]) -> bool:
    """Whether ``text`` is in the grammar, judged on Python's parse tree (never compiled)."""
    if set(text) - _CHARACTERS:  # Python would skip a comment or join lines at a backslash
        return False
    # Python refuses leading zeros ("01"); the grammar reads them as decimals.
    text = re.sub(r"(?<![\w.])0+(?=\d)", "", text)
    try:
        tree = ast.parse(text, mode="eval")
    except (SyntaxError, ValueError):
        return False

    def ok(node) -> bool:
        if isinstance(node, ast.Expression):
            return ok(node.body)
        if isinstance(node, ast.BinOp):
            return isinstance(node.op, _BINOPS) and ok(node.left) and ok(node.right)
        if isinstance(node, ast.UnaryOp):
            return isinstance(node.op, (ast.USub, ast.UAdd)) and ok(node.operand)
        if isinstance(node, ast.Call):
            return (isinstance(node.func, ast.Name) and node.func.id in ex.FUNCTIONS
                    and len(node.args) == 1 and not node.keywords and ok(node.args[0]))
        if isinstance(node, ast.Name):
            return node.id in names
        if isinstance(node, ast.Constant):  # decimal literals only: no 0x1, 1_0, 1j
            literal = ast.get_source_segment(text, node) or ""
            return type(node.value) in (int, float) and bool(_DECIMAL.fullmatch(literal))
        return False

    return ok(tree)


#: Refusals of grammatical text that are limits or mathematics, not grammar.
LIMIT_WORDS = ("exponent", "float range", "division by zero", "positive constant base",
               "more than", "nested", "not a real number", "not a finite number")

PARAMS = {"a": 0.5, "k": 3.0}
NAMES = {"X", "t", "pi", "E", *PARAMS}
GRAMMAR_TOKENS = ["X", "t", "pi", "E", "a", "k", "0", "1", "2", "9", "0.5", "15", "1e-3",
                  "2.5e2", "1e400", ".5", "+", "-", "*", "/", "**", "^", "(", ")", "(", ")",
                  *ex.FUNCTIONS]
HOSTILE_TOKENS = [".", ",", "[", "]", "'", '"', ":", "=", "!", "@", ";", "{", "}", "<", "%",
                  "&", "|", "~", "#", "\\", "lambda", "for", "in", "if", "else", "not",
                  "__import__", "__class__", "_", "os", "system", "open", "eval", "abs", "Abs",
                  "x", "b", "e", "j", "0x1", "1_0", "True", "None"]


def tree_size(expr: sympy.Expr) -> int:
    """Nodes of a sympy expression tree (operations and atoms)."""
    return sum(1 for _ in sympy.preorder_traversal(expr))


def _check(text: str, counts: Counter, times: list, guard: Guard, *, converse: bool) -> None:
    """Parse ``text``; check the refusal or the accepted expression and the work it took.

    The work is bounded, not the time (a loaded machine stretches any time): an accepted
    expression has at most ``4 n + 8`` tree nodes for ``n`` tokens (sympy rewrites a
    few compositions, e.g. ``tan(acos(X))`` into ``sqrt(1 - X**2)/X``, 13 nodes for 7
    tokens; an expansion or a constant blown up would exceed it).  ``times`` collects
    the parse times for the printed record only.
    """
    t0 = time.perf_counter()
    try:
        with guard:
            expr = ex.parse_expression(text, PARAMS)
    except MotionError as exc:
        times.append(time.perf_counter() - t0)
        counts["rejected"] += 1
        msg = str(exc)
        assert "\n" not in msg and len(msg) < 600
        if converse and grammar_allows(text, NAMES):
            counts["rejected_grammatical"] += 1
            assert any(w in msg for w in LIMIT_WORDS), (text, msg)
        return
    times.append(time.perf_counter() - t0)
    counts["accepted"] += 1
    tokens = len(ex.tokenize(text)) - 1  # the end marker not counted
    assert tree_size(expr) <= 4 * tokens + 8, (text, expr)
    assert grammar_allows(text, NAMES), text  # nothing outside the grammar gets through
    assert isinstance(expr, sympy.Expr)
    assert expr.free_symbols <= {ex.X, ex.t}
    assert not expr.atoms(AppliedUndef)
    # sympy writes a real base's even power raised to a real exponent with Abs,
    # e.g. (X*X)**pi -> Abs(X)**(2*pi): its own rewriting, not a function of the text
    allowed = {*(type(f(ex.X)) for f in ex.FUNCTIONS.values()), sympy.exp, sympy.Abs}
    assert {type(f) for f in expr.atoms(sympy.Function)} <= allowed


#: Examples per fuzz test; the counts are printed (``pytest -s``) for the record.
FUZZ_EXAMPLES = 2500


def test_fuzz_token_strings(nothing_runs, capsys):
    counts, times = Counter(), []
    token = st.sampled_from(GRAMMAR_TOKENS + HOSTILE_TOKENS)

    @settings(max_examples=FUZZ_EXAMPLES, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.lists(token, min_size=1, max_size=24))
    def run(tokens):
        hostile = any(tok in HOSTILE_TOKENS for tok in tokens)
        text = " ".join(tokens)
        before = counts["accepted"]
        _check(text, counts, times, nothing_runs, converse=True)
        if hostile:
            assert counts["accepted"] == before, text

    run()
    with capsys.disabled():
        print(f"\nfuzz token strings: {sum(counts.values()) - counts['rejected_grammatical']}"
              f" examples, {counts['accepted']} accepted, {counts['rejected']} rejected "
              f"({counts['rejected_grammatical']} grammatical but beyond a limit), "
              f"slowest parse {max(times) * 1e3:.1f} ms")
    assert counts["accepted"] > 0 and counts["rejected"] > FUZZ_EXAMPLES // 2


def _extend(inner):
    binary = st.tuples(inner, st.sampled_from(["+", "-", "*", "/", "**"]), inner).map(
        lambda p: f"( {p[0]} {p[1]} {p[2]} )")
    call = st.tuples(st.sampled_from(sorted(ex.FUNCTIONS)), inner).map(
        lambda p: f"{p[0]} ( {p[1]} )")
    neg = inner.map(lambda s: f"- {s}")
    return binary | call | neg


#: Random expressions of the grammar (tokens separated by spaces).
TREES = st.recursive(st.sampled_from(["X", "t", "pi", "E", "a", "k", "2", "0.5", "3", "1e-2"]),
                     _extend, max_leaves=12)


def test_fuzz_grammatical_expressions(nothing_runs, capsys):
    """Random trees of the grammar itself: all accepted unless a stated limit is hit."""
    counts, times = Counter(), []

    @settings(max_examples=FUZZ_EXAMPLES // 2, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(TREES)
    def run(text):
        assert grammar_allows(text, NAMES)
        _check(text, counts, times, nothing_runs, converse=True)

    run()
    with capsys.disabled():
        print(f"\nfuzz grammatical trees: {FUZZ_EXAMPLES // 2} examples, "
              f"{counts['accepted']} accepted, {counts['rejected']} rejected by a limit, "
              f"slowest parse {max(times) * 1e3:.1f} ms")
    assert counts["accepted"] > FUZZ_EXAMPLES // 4


def test_fuzz_one_hostile_token_in_an_expression(nothing_runs, capsys):
    """A grammatical expression with one hostile token put anywhere is always refused."""
    counts, times = Counter(), []

    @settings(max_examples=FUZZ_EXAMPLES // 2, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(TREES, st.sampled_from(HOSTILE_TOKENS), st.floats(0.0, 1.0))
    def run(text, hostile, where):
        tokens = text.split(" ")
        k = int(where * len(tokens))
        mutated = " ".join([*tokens[:k], hostile, *tokens[k:]])
        _check(mutated, counts, times, nothing_runs, converse=False)
        assert counts["accepted"] == 0, mutated

    run()
    with capsys.disabled():
        print(f"\nfuzz one hostile token: {FUZZ_EXAMPLES // 2} examples, {counts['accepted']} "
              f"accepted, {counts['rejected']} rejected, slowest parse {max(times) * 1e3:.1f} ms")


def test_fuzz_random_characters(nothing_runs, capsys):
    counts, times = Counter(), []
    chars = st.characters(codec="utf-8", exclude_categories=("Cs",))

    @settings(max_examples=FUZZ_EXAMPLES, deadline=None, database=None,
              suppress_health_check=list(HealthCheck))
    @given(st.one_of(st.text(alphabet="Xt()+-*/^.,e0123456789 sinco[]'_", max_size=40),
                     st.text(alphabet=chars, max_size=40)))
    def run(text):
        if not text.strip():
            with pytest.raises(MotionError), nothing_runs:
                ex.parse_expression(text)
            counts["rejected"] += 1
            return
        # Python reads a newline or a leading space differently; the grammar ignores them
        _check(text.replace("\n", " ").strip(), counts, times, nothing_runs, converse=False)

    run()
    with capsys.disabled():
        print(f"\nfuzz random characters: {FUZZ_EXAMPLES} examples, {counts['accepted']} "
              f"accepted, {counts['rejected']} rejected, slowest parse {max(times) * 1e3:.1f} ms")
    assert counts["rejected"] > 0


def test_the_guard_catches_an_evaluating_parser(nothing_runs):
    """The guard is not vacuous: sympy's own string reading evaluates, and is caught."""
    with pytest.raises(_Executed), nothing_runs:
        sympy.sympify("X + 1")
    assert nothing_runs.calls
    nothing_runs.calls.clear()


@pytest.mark.parametrize("text", ["\U00011730", "\u0663*X", "X*\uff11", "X**\u0662"])
def test_digits_of_other_scripts_are_refused(text):
    # a regular expression's \d matches every Unicode digit (an Ahom zero, an
    # Arabic-Indic three, a fullwidth one): the grammar's numbers are ASCII only
    err = _refused(text)
    assert "\n" not in str(err)
