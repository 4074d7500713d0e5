"""Motion functions: the lateral backbone displacement ``w = f(X, t)`` (METHODS §2).

A :class:`Wave` is a symbolic expression of the axial coordinate ``X`` (metres,
measured from the fix point, ``X < 0`` towards the head) and the dimensionless
cycle time ``t`` with named numeric parameters.  Derivatives in ``X`` are exact
(symbolic differentiation, each order computed once from the previous one and
cached) and evaluated by vectorised numpy functions; the Taylor solver of
(M3) needs many of them at one point, the mappings need ``f`` and ``f_X`` on
arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy

from undulate.errors import MotionError
from undulate.motion.expression import CONSTANTS, FUNCTIONS, X, parse_expression, t

#: Names an expression may use besides ``X``, ``t`` and its parameters (the grammar of
#: :mod:`undulate.motion.expression`).
ALLOWED_NAMES = {**CONSTANTS, **FUNCTIONS}

#: Default trout parameters of (M1): ``a`` in 1/m, ``b`` dimensionless, ``c`` in 1/m.
TROUT_EXPRESSION = "(a*X**2 + b*X)*sin(c*X - 2*pi*t)"
TROUT_PARAMETERS = {"a": 0.023, "b": 0.2573, "c": 15.0}

#: Cycle times at which ``f(0, t) = 0`` is checked when sympy cannot decide it.
_CHECK_TIMES = np.linspace(0.0, 1.0, 13)[:-1] + 0.0123


def _broadcast(value, X_, t_) -> np.ndarray:
    """Return ``value`` as a float array with the broadcast shape of ``X_`` and ``t_``."""
    shape = np.broadcast(np.asarray(X_), np.asarray(t_)).shape
    return np.broadcast_to(np.asarray(value, dtype=np.float64), shape).copy()


@dataclass(frozen=True)
class Wave:
    """A backbone motion ``f(X, t)`` with ``f(0, t) = 0`` (METHODS §2).

    Attributes
    ----------
    text : str
        The expression as given.
    parameters : tuple of (str, float)
        Named numeric parameters, sorted by name.
    expr : sympy.Expr
        The expression with the parameters substituted, a function of ``X`` and ``t`` only.

    Notes
    -----
    Build it with :meth:`from_string` (which validates) or :func:`trout_wave`.
    Derivative expressions and their numpy functions are cached on the object.
    """

    text: str
    parameters: tuple
    expr: sympy.Expr
    _cache: dict = field(default_factory=dict, repr=False, compare=False, hash=False)

    # ------------------------------------------------------------------ building
    @classmethod
    def from_string(cls, text: str, **parameters: float) -> Wave:
        """Parse a motion expression in ``X`` and ``t`` with numeric parameters.

        Parameters
        ----------
        text : str
            Expression, e.g. ``"(a*X**2 + b*X)*sin(c*X - 2*pi*t)"``, read by
            :func:`undulate.motion.expression.parse_expression` over its whitelist
            grammar (the text is never evaluated).  Allowed names: ``X``, ``t``, the
            parameters and :data:`ALLOWED_NAMES`.
        **parameters : float
            Values of the parameters used in ``text``.

        Returns
        -------
        Wave
            The validated motion.

        Raises
        ------
        MotionError
            Text outside the grammar or beyond its limits (the message names the token
            and its column), unknown names, non-finite parameters, non-real or
            non-finite values, or ``f(0, t) != 0``.
        """
        expr = parse_expression(text, parameters)  # never evaluates the text
        params = {name: float(value) for name, value in parameters.items()}
        wave = cls(text=text, parameters=tuple(sorted(params.items())), expr=expr)
        wave._validate()
        return wave

    def _validate(self) -> None:
        """Check that ``f`` is real and finite on a sample and that ``f(0, t) = 0`` (METHODS §2)."""
        at0 = sympy.simplify(self.expr.subs(X, 0))
        if at0 != 0:
            vals = self.f(np.zeros_like(_CHECK_TIMES), _CHECK_TIMES)
            scale = max(1.0, float(np.max(np.abs(self.f(np.linspace(-0.1, 0.4, 11)[:, None],
                                                               _CHECK_TIMES[None, :])))))
            if not np.all(np.abs(vals) <= 1e-12 * scale):
                worst = int(np.argmax(np.abs(vals)))
                raise MotionError(
                    f"motion.expression {self.text!r}: f(0, t) must be 0 (the fix point does "
                    f"not move) but f(0, {_CHECK_TIMES[worst]:.4f}) = {vals[worst]:.3g}; "
                    f"make the expression vanish at X = 0, e.g. multiply by X"
                )
        Xs = np.linspace(-0.5, 0.5, 7)[:, None]
        try:
            with np.errstate(all="ignore"):
                sample = self.f(Xs, _CHECK_TIMES[None, :])
        except (TypeError, ValueError) as exc:
            raise MotionError(f"motion.expression {self.text!r}: not real-valued ({exc})") from None
        if not np.all(np.isfinite(sample)):
            raise MotionError(
                f"motion.expression {self.text!r}: not finite on -0.5 m <= X <= 0.5 m"
            )

    # ------------------------------------------------------------ derivatives
    def partial_expr(self, nx: int, nt: int = 0) -> sympy.Expr:
        """Symbolic ``∂^{nx+nt} f / ∂X^nx ∂t^nt``, computed incrementally and cached.

        Parameters
        ----------
        nx, nt : int
            Orders in ``X`` and ``t`` (non-negative).

        Returns
        -------
        sympy.Expr
            The derivative expression.
        """
        if nx < 0 or nt < 0:
            raise MotionError(f"derivative orders must be >= 0, got ({nx}, {nt})")
        key = ("expr", nx, nt)
        if key not in self._cache:
            if nx == 0 and nt == 0:
                e = self.expr
            elif nt > 0:
                e = sympy.diff(self.partial_expr(nx, nt - 1), t)
            else:
                e = sympy.diff(self.partial_expr(nx - 1, 0), X)
            self._cache[key] = e
        return self._cache[key]

    def partial(self, nx: int, nt: int = 0):
        """Numpy function ``(X, t) -> ∂^{nx+nt} f / ∂X^nx ∂t^nt`` (vectorised, broadcast)."""
        key = ("fn", nx, nt)
        if key not in self._cache:
            raw = sympy.lambdify((X, t), self.partial_expr(nx, nt), modules="numpy")

            def fn(X_, t_, _raw=raw):
                X_ = np.asarray(X_, dtype=np.float64)
                return _broadcast(_raw(X_, t_), X_, t_)

            self._cache[key] = fn
        return self._cache[key]

    def f(self, X_, t_) -> np.ndarray:
        """Backbone displacement ``f(X, t)`` in metres (vectorised)."""
        return self.partial(0, 0)(X_, t_)

    def derivative(self, k: int):
        """Numpy function ``(X, t) -> ∂^k f / ∂X^k`` (exact symbolic derivative)."""
        return self.partial(k, 0)

    def dt(self, X_, t_) -> np.ndarray:
        """Time derivative ``∂f/∂t`` per unit cycle time (vectorised)."""
        return self.partial(0, 1)(X_, t_)

    def derivatives_at(self, Xm: float, t_: float, n: int) -> np.ndarray:
        """Return ``[f, f_X, ..., ∂^n f/∂X^n]`` at the point ``(Xm, t)``.

        Parameters
        ----------
        Xm : float
            Axial coordinate (m).
        t_ : float
            Cycle time.
        n : int
            Highest order.

        Returns
        -------
        ndarray, shape (n + 1,)
            Exact derivatives (symbolic, evaluated in float64).

        Notes
        -----
        One numpy function returning all ``n + 1`` values is built per ``n`` and
        cached; the symbolic derivatives are shared between all ``n``.
        """
        key = ("all", n)
        if key not in self._cache:
            exprs = [self.partial_expr(k, 0) for k in range(n + 1)]
            self._cache[key] = sympy.lambdify((X, t), exprs, modules="math")
        return np.array(self._cache[key](float(Xm), float(t_)), dtype=np.float64)

    def is_zero(self) -> bool:
        """True if the expression is identically zero (no motion)."""
        return self.expr == 0


def trout_wave(**overrides: float) -> Wave:
    """The default rainbow-trout wave (M1), ``(a X² + b X) sin(c X − 2π t)``.

    Parameters
    ----------
    **overrides : float
        Replacement values for ``a`` (1/m), ``b`` and ``c`` (1/m).

    Returns
    -------
    Wave
        The motion, travelling head to tail.

    Notes
    -----
    METHODS (M1): ``a = 0.023``, ``b = 0.2573``, ``c = 15`` for a 0.40 m trout.
    """
    params = dict(TROUT_PARAMETERS)
    unknown = sorted(set(overrides) - set(params))
    if unknown:
        raise MotionError(f"trout wave: unknown parameter(s) {unknown}; allowed are a, b, c")
    params.update(overrides)
    return Wave.from_string(TROUT_EXPRESSION, **params)


#: A motion on the body is refused when ``|f|`` exceeds this many body lengths ...
MAX_AMPLITUDE_LENGTHS = 10.0
#: ... or ``|∂f/∂X|`` exceeds this slope: both mean a pole or an overflow, not a swimmer.
MAX_SLOPE = 1000.0


def check_on_body(wave, X: np.ndarray, length: float, *, times: int = 24,
                  source: str = "motion.expression") -> None:
    """Refuse a motion that is not finite and bounded on the body (a pole, an overflow).

    Parameters
    ----------
    wave : Wave
        The motion (anything with ``f(X, t)`` and ``derivative(1)``).
    X : ndarray, shape (n,)
        Axial positions of the body's vertices, metres from the fix point.
    length : float
        Body length, metres.
    times : int
        Cycle times sampled, ``t = k / times``.
    source : str
        The configuration keys the motion came from, for the message
        (:func:`undulate.motion.build.wave_source`).

    Raises
    ------
    MotionError
        When ``f`` or ``∂f/∂X`` is not finite, ``|f| > MAX_AMPLITUDE_LENGTHS · L`` or
        ``|∂f/∂X| > MAX_SLOPE`` at a vertex position or on a grid of 4001 points between
        the body's ends, at some sampled time; the message gives the place.

    Notes
    -----
    The validation of :meth:`Wave.from_string` samples ``-0.5 <= X <= 0.5`` m coarsely; a
    pole between its samples, or a parameter of 1e200, passes it and would give frames with
    non-finite coordinates.  The limits are far above any swimming motion (the trout's
    ``|f|`` is below 0.1 L and its slope below 1).
    """
    X = np.asarray(X, dtype=np.float64).ravel()
    grid = np.unique(np.concatenate([X, np.linspace(X.min(), X.max(), 4001)]))[:, None]
    ts = (np.arange(times) / times)[None, :]
    text = getattr(wave, "text", "the motion")
    with np.errstate(all="ignore"):
        for name, fn, limit, unit in (
            ("f", wave.f, MAX_AMPLITUDE_LENGTHS * length, " m"),
            ("df/dX", wave.derivative(1), MAX_SLOPE, ""),
        ):
            v = np.broadcast_to(fn(grid, ts), (len(grid), times))
            bad = ~np.isfinite(v) | (np.abs(v) > limit)
            if bad.any():
                i, k = np.unravel_index(int(np.flatnonzero(bad)[0]), bad.shape)
                raise MotionError(
                    f"{source} {text!r}: not a finite, bounded motion on the body: "
                    f"{name} = {v[i, k]:.3g}{unit} at X = {grid[i, 0]:.4g} m, t = {ts[0, k]:.3g} "
                    f"(limit {limit:.3g}{unit}); a pole or an overflow inside the body: "
                    "check the expression and its parameters"
                )

