"""Motion expressions parsed over a whitelist grammar, never evaluated (METHODS §2).

A motion ``f(X, t)`` is written as text in a configuration file.  The text is read
by a tokenizer and a recursive-descent parser that accept only the grammar below
and build the sympy expression from sympy's constructors (``Add``, ``Mul``,
``Pow`` and the listed functions); the text itself is never handed to ``eval``,
``sympify`` or ``parse_expr``, so no Python object, attribute or name outside the
grammar can be reached from a configuration.

Grammar (``{}`` is repetition, ``[]`` an option)::

    expression := term { ("+" | "-") term }
    term       := unary { ("*" | "/") unary }
    unary      := ("+" | "-") unary | power
    power      := atom [ ("**" | "^") unary ]         (right-associative)
    atom       := NUMBER | NAME | FUNCTION "(" expression ")" | "(" expression ")"
    NAME       := X | t | pi | E | a parameter
    FUNCTION   := sin | cos | tan | asin | acos | atan | sinh | cosh | tanh
                  | exp | log | sqrt

``-X**2`` is ``-(X**2)`` and ``2**-1`` is ``1/2``, as in Python; ``^`` is a synonym
of ``**``.  Every function takes exactly one argument (``log`` is the natural
logarithm).  ``abs`` is not offered: its derivatives are not functions, and the
Taylor solver of (M3)–(M4) differentiates the motion many times.

Limits (each refusal is a :class:`~undulate.errors.MotionError` naming the token
and its column): :data:`MAX_LENGTH` characters, :data:`MAX_NODES` operators and
operands, :data:`MAX_DEPTH` nested parentheses, calls and signs, literals of at
most :data:`MAX_LITERAL_DIGITS` characters and a finite value; a constant exponent
of magnitude at most :data:`MAX_EXPONENT` (also after sympy merges nested powers,
so ``(X**8)**16`` is refused); a non-constant exponent only on a positive constant
base (``2**X``); and a constant result (such as ``9**9``) within the float range.
These bounds keep parsing and the symbolic derivatives fast whatever the text.
"""

from __future__ import annotations

import math
import numbers
import re
from collections.abc import Mapping
from dataclasses import dataclass

import sympy

from undulate.errors import MotionError

__all__ = [
    "CONSTANTS", "FUNCTIONS", "MAX_DEPTH", "MAX_EXPONENT", "MAX_LENGTH", "MAX_LITERAL_DIGITS",
    "MAX_NODES", "RESERVED", "X", "parse_expression", "t", "tokenize",
]

#: The two independent variables: axial coordinate (m, from the fix point) and cycle time.
X = sympy.Symbol("X", real=True)
t = sympy.Symbol("t", real=True)

#: Named constants an expression may use.
CONSTANTS = {"pi": sympy.pi, "E": sympy.E}
#: Functions of one argument an expression may call.
FUNCTIONS = {
    "sin": sympy.sin, "cos": sympy.cos, "tan": sympy.tan,
    "asin": sympy.asin, "acos": sympy.acos, "atan": sympy.atan,
    "sinh": sympy.sinh, "cosh": sympy.cosh, "tanh": sympy.tanh,
    "exp": sympy.exp, "log": sympy.log, "sqrt": sympy.sqrt,
}
#: Names that cannot be parameters.
RESERVED = frozenset({"X", "t", *CONSTANTS, *FUNCTIONS})

#: Longest expression text, in characters.
MAX_LENGTH = 1000
#: Most operands and operators (numbers, names, calls, + - * / **, signs) in one expression.
MAX_NODES = 400
#: Deepest nesting of parentheses, function calls and unary signs.
MAX_DEPTH = 40
#: Longest numeric literal, in characters (about the 17 significant digits of a float64).
MAX_LITERAL_DIGITS = 24
#: Largest magnitude of a constant exponent; ``(X**a)**b`` counts as ``X**(a*b)``.
MAX_EXPONENT = 64
#: log10 of the largest constant an expression may compute (float64 range).
_MAX_LOG10 = 308.0

_NUMBER = re.compile(r"(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")  # ASCII digits only
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_OPERATORS = ("**", "+", "-", "*", "/", "^", "(", ")")
_SPACE = " \t\r\n"
#: Why some characters are refused, in front of the general message.
_REFUSED = {
    ",": "every function takes one argument; a comma is ",
    ".": "attribute access is not allowed; a '.' outside a number is ",
    "[": "subscripts are not allowed; '[' is ", "]": "subscripts are not allowed; ']' is ",
    "'": "strings are not allowed; a quote is ", '"': "strings are not allowed; a quote is ",
    ":": "lambdas and slices are not allowed; ':' is ", "=": "assignments are not allowed; '=' is ",
}


@dataclass(frozen=True)
class Token:
    """One token of an expression.

    Attributes
    ----------
    kind : str
        ``"number"``, ``"name"``, ``"op"`` or ``"end"``.
    text : str
        The characters of the token (``"**"`` for ``^`` too).
    column : int
        1-based column of its first character.
    """

    kind: str
    text: str
    column: int


def _fail(text: str, where: str, column: int, token: str, what: str) -> MotionError:
    shown = "the end" if token == "" else repr(_clip(token, 24))
    return MotionError(f"{where} {_clip(text, 80)!r}: column {column}: {shown}: {what}")


def _clip(text: str, width: int) -> str:
    """``text`` cut to ``width`` characters with '...' (long inputs stay one readable line)."""
    return text if len(text) <= width else text[: width - 3] + "..."


def tokenize(text: str, *, where: str = "motion.expression") -> list[Token]:
    """Split an expression into tokens, refusing any character outside the grammar.

    Parameters
    ----------
    text : str
        The expression.
    where : str
        The configuration key, for messages.

    Returns
    -------
    list of Token
        The tokens, the last of kind ``"end"``.

    Raises
    ------
    MotionError
        A character outside the grammar (quotes, brackets, commas, dots after a
        name, ``!``, ``@`` …), a literal longer than :data:`MAX_LITERAL_DIGITS`,
        or a text longer than :data:`MAX_LENGTH`.
    """
    if len(text) > MAX_LENGTH:
        raise MotionError(
            f"{where} {_clip(text, 40)!r}: column {MAX_LENGTH + 1}: the expression has "
            f"{len(text)} characters, more than the "
            f"{MAX_LENGTH} allowed; write a shorter expression (use motion.parameters "
            "for the constants)"
        )
    tokens: list[Token] = []
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch in _SPACE:
            i += 1
            continue
        m = _NUMBER.match(text, i)
        if m:
            word = m.group()
            if len(word) > MAX_LITERAL_DIGITS:
                raise _fail(text, where, i + 1, word,
                            f"a number of more than {MAX_LITERAL_DIGITS} characters; "
                            "write it with an exponent, e.g. 1.5e-3")
            tokens.append(Token("number", word, i + 1))
            i = m.end()
            continue
        m = _NAME.match(text, i)
        if m:
            tokens.append(Token("name", m.group(), i + 1))
            i = m.end()
            continue
        op = next((o for o in _OPERATORS if text.startswith(o, i)), None)
        if op is None:
            raise _fail(text, where, i + 1, ch, _REFUSED.get(ch, "") +
                        "not part of a motion expression, which allows numbers, X, t, pi, E, "
                        "the parameters, + - * / ** ( ) and the functions "
                        f"{', '.join(FUNCTIONS)}")
        tokens.append(Token("op", "**" if op == "^" else op, i + 1))
        i += len(op)
    tokens.append(Token("end", "", n + 1))
    return tokens


class _Parser:
    """Recursive descent over the tokens; every node is built by a sympy constructor."""

    def __init__(self, text: str, tokens: list[Token], names: Mapping[str, sympy.Expr],
                 where: str):
        self.text, self.tokens, self.names, self.where = text, tokens, names, where
        self.pos = 0
        self.nodes = 0
        self.depth = 0

    # ----------------------------------------------------------------- helpers
    @property
    def tok(self) -> Token:
        return self.tokens[self.pos]

    def fail(self, tok: Token, what: str) -> MotionError:
        return _fail(self.text, self.where, tok.column, tok.text, what)

    def count(self, tok: Token) -> None:
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise self.fail(tok, f"the expression has more than {MAX_NODES} operands and "
                                 "operators; simplify it")

    def enter(self, tok: Token) -> None:
        self.depth += 1
        if self.depth > MAX_DEPTH:
            raise self.fail(tok, f"nested more than {MAX_DEPTH} levels deep; simplify the "
                                 "expression")

    def accept(self, op: str) -> Token | None:
        tok = self.tok
        if tok.kind == "op" and tok.text == op:
            self.pos += 1
            return tok
        return None

    # ------------------------------------------------------------------ grammar
    def parse(self) -> sympy.Expr:
        if self.tok.kind == "end":
            raise self.fail(self.tok, "the expression is empty; give f(X, t), e.g. "
                                      "0.02*X*sin(15*X - 2*pi*t)")
        expr = self.expression()
        if self.tok.kind != "end":
            raise self.fail(self.tok, self._unexpected_after())
        return expr

    def _unexpected_after(self) -> str:
        tok = self.tok
        if tok.text == ")":
            return "a closing parenthesis without an opening one"
        return "expected an operator (+ - * / **) or the end here; write products with *"

    def expression(self) -> sympy.Expr:
        left = self.term()
        while True:
            tok = self.accept("+") or self.accept("-")
            if tok is None:
                return left
            self.count(tok)
            right = self.term()
            left = sympy.Add(left, right if tok.text == "+" else sympy.Mul(-1, right))
            self.check_number(left, tok)

    def term(self) -> sympy.Expr:
        left = self.unary()
        while True:
            tok = self.accept("*") or self.accept("/")
            if tok is None:
                return left
            self.count(tok)
            right = self.unary()
            if tok.text == "/":
                if right == 0:
                    raise self.fail(tok, "division by zero")
                right = sympy.Pow(right, -1)
            left = sympy.Mul(left, right)
            self.check_number(left, tok)

    def unary(self) -> sympy.Expr:
        tok = self.accept("-") or self.accept("+")
        if tok is None:
            return self.power()
        self.count(tok)
        self.enter(tok)
        operand = self.unary()
        self.depth -= 1
        return sympy.Mul(-1, operand) if tok.text == "-" else operand

    def power(self) -> sympy.Expr:
        base_tok = self.tok
        base = self.atom()
        tok = self.accept("**")
        if tok is None:
            return base
        self.count(tok)
        self.enter(tok)
        exponent = self.unary()  # right-associative, and 2**-1 is allowed
        self.depth -= 1
        return self.pow(base, exponent, tok, base_tok)

    def pow(self, base: sympy.Expr, exponent: sympy.Expr, tok: Token,
            base_tok: Token) -> sympy.Expr:
        if exponent.free_symbols:
            if not (base.is_number and base.is_extended_positive):
                raise self.fail(tok, "a power with X or t in the exponent needs a positive "
                                     "constant base (e.g. 2**X); write exp(...) instead")
            return sympy.Pow(base, exponent)
        if not exponent.is_real:
            raise self.fail(tok, "the exponent is not a real number")
        e = float(exponent)
        if not math.isfinite(e) or abs(e) > MAX_EXPONENT:
            raise self.fail(tok, f"the exponent {_short(exponent)} exceeds the limit of "
                                 f"{MAX_EXPONENT} in magnitude")
        if base.is_number:
            self.check_power_size(base, e, tok)
        if base == 0 and e < 0:
            raise self.fail(tok, "division by zero (0 to a negative power)")
        result = sympy.Pow(base, exponent)
        if isinstance(result, sympy.Pow) and result.exp.is_number and not result.exp.free_symbols:
            merged = float(result.exp)
            if abs(merged) > MAX_EXPONENT:
                raise self.fail(tok, f"nested powers make the exponent {_short(result.exp)}, "
                                     f"beyond the limit of {MAX_EXPONENT}; write the power once")
        self.check_number(result, tok)
        return result

    def check_power_size(self, base: sympy.Expr, e: float, tok: Token) -> None:
        """Refuse a constant power whose value leaves the float range, before sympy computes it."""
        try:
            b = abs(complex(sympy.N(base, 17)))
        except (TypeError, ValueError, OverflowError):
            b = math.inf
        if not math.isfinite(b):
            raise self.fail(tok, f"the base {_short(base)} is not a finite number")
        if b == 0.0 or e == 0.0:
            return
        if abs(e * math.log10(b)) > _MAX_LOG10:
            raise self.fail(tok, f"the constant {_short(base)}**{_short(e)} is beyond the "
                                 "float range (1e308); use smaller numbers")

    def check_number(self, value: sympy.Expr, tok: Token) -> None:
        """Refuse a constant sub-expression beyond the float range (it could only grow)."""
        if isinstance(value, sympy.Integer):
            if abs(int(value)).bit_length() > 1024:
                raise self.fail(tok, "a constant beyond the float range (1e308); use smaller "
                                     "numbers")
        elif isinstance(value, sympy.Float) and not math.isfinite(float(value)):
            raise self.fail(tok, "a constant beyond the float range (1e308); use smaller "
                                 "numbers")

    def atom(self) -> sympy.Expr:
        tok = self.tok
        if tok.kind == "number":
            self.pos += 1
            self.count(tok)
            return self.number(tok)
        if tok.kind == "name":
            self.pos += 1
            self.count(tok)
            return self.name(tok)
        if self.accept("("):
            self.count(tok)
            self.enter(tok)
            inner = self.expression()
            if self.accept(")") is None:
                raise self.fail(self.tok, f"expected ')' to close the '(' of column {tok.column}")
            self.depth -= 1
            return inner
        if tok.kind == "end":
            raise self.fail(tok, "the expression ends where a number, name or '(' is expected")
        raise self.fail(tok, "expected a number, a name or '(' here")

    def number(self, tok: Token) -> sympy.Expr:
        if re.fullmatch(r"[0-9]+", tok.text):
            return sympy.Integer(int(tok.text))
        value = float(tok.text)
        if not math.isfinite(value):
            raise self.fail(tok, "the number is beyond the float range (1e308)")
        return sympy.Float(value, 17)

    def name(self, tok: Token) -> sympy.Expr:
        word = tok.text
        if word in FUNCTIONS:
            open_tok = self.accept("(")
            if open_tok is None:
                raise self.fail(tok, f"the function {word} needs its argument in parentheses, "
                                     f"e.g. {word}(X)")
            self.enter(tok)
            arg = self.expression()
            if self.accept(")") is None:
                raise self.fail(self.tok, f"expected ')' to close {word}( of column "
                                          f"{open_tok.column} ({word} takes one argument)")
            self.depth -= 1
            value = FUNCTIONS[word](arg)
            self.check_number(value, tok)
            return value
        if word in self.names:
            return self.names[word]
        params = sorted(set(self.names) - {"X", "t", *CONSTANTS})
        raise self.fail(tok, f"unknown name {word}; allowed are X, t, {', '.join(CONSTANTS)}, "
                             f"the functions {', '.join(FUNCTIONS)} and the parameters "
                             f"({', '.join(params) or 'none given'}); give values in "
                             "motion.parameters")


def _short(value) -> str:
    return _clip(str(value), 24)


def parse_expression(text: str, parameters: Mapping[str, float] | None = None, *,
                     where: str = "motion.expression") -> sympy.Expr:
    """Build the sympy expression of a motion text without evaluating it (METHODS §2).

    Parameters
    ----------
    text : str
        The expression in ``X`` (m) and ``t`` (cycle time), e.g.
        ``"(a*X**2 + b*X)*sin(c*X - 2*pi*t)"``.
    parameters : mapping of str to float, optional
        Values of the named parameters the text uses; each must be finite.  They enter
        the expression as 17-digit ``sympy.Float`` constants.
    where : str
        The configuration key, for messages.

    Returns
    -------
    sympy.Expr
        The expression in the symbols :data:`X` and :data:`t` only.

    Raises
    ------
    MotionError
        Text outside the grammar, beyond a limit, an unknown name, a reserved or
        malformed parameter name, or a non-finite parameter; the message names the
        offending token and its 1-based column.
    """
    if not isinstance(text, str) or not text.strip():
        raise MotionError(
            f"{where}: expected a non-empty expression in X and t, got {_clip(repr(text), 80)}"
        )
    names: dict[str, sympy.Expr] = {"X": X, "t": t, **CONSTANTS}
    for name, value in (parameters or {}).items():
        if not isinstance(name, str) or name in RESERVED or not _NAME.fullmatch(name):
            raise MotionError(
                f"motion.parameters: {name!r} cannot be a parameter name (reserved: "
                f"{', '.join(sorted(RESERVED))}); rename it"
            )
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise MotionError(f"motion.parameters.{name} = {value!r}: expected a number")
        v = float(value)
        if not math.isfinite(v):
            raise MotionError(f"motion.parameters.{name} = {value!r}: must be finite")
        names[name] = sympy.Float(v, 17)
    tokens = tokenize(text, where=where)
    try:
        return _Parser(text, tokens, names, where).parse()
    except (TypeError, ValueError, ArithmeticError) as exc:  # sympy refusing a constant
        raise MotionError(f"{where} {_clip(text, 80)!r}: cannot be built ({exc}); simplify the "
                          "expression") from None
