"""The motion of a fish configuration: a preset, a tabulated wave or an expression (METHODS §2.3).

The motion stage's part of a run: the ``[motion]`` table read into the
:class:`~undulate.motion.wave.Wave` of the fish methods, scaled to the body when it
is written in body lengths.
"""

from __future__ import annotations

import re

from undulate.body.body import Body
from undulate.body.build import body_length
from undulate.config import Settings
from undulate.errors import ConfigError
from undulate.motion.fourier import read_wave_table
from undulate.motion.presets import get_preset, wave_expression
from undulate.motion.wave import Wave, trout_wave


def fish_wave(settings: Settings, body: Body | None = None):
    """The motion of a fish configuration, in body lengths unless stated otherwise.

    Parameters
    ----------
    settings : Settings
        ``[motion]``: ``preset`` (default ``trout``), or ``table`` (a tabulated wave
        ``X,t,f`` with ``degree`` and ``harmonics``, (M14)), or an ``expression`` with its
        ``parameters`` (stated units, or body lengths with ``units = "body"``), or
        ``parameters`` alone (overrides of (M1)'s ``a``, ``b``, ``c`` in 1/m).
    body : Body, optional
        The body; its length and fix point scale the built-in waves (default the
        0.40 m trout with its fix point, where the trout preset is (M1) exactly).

    Returns
    -------
    Wave
    """
    L, xf = body_length(body) if body is not None else (0.40, 0.083 / 0.40)
    table = settings.get("motion", "table")
    if table is not None:  # a tabulated wave (M14), in its own units
        return read_wave_table(table, degree=settings.motion["degree"],
                               harmonics=settings.motion["harmonics"])
    wave = _expression_wave(settings, L, xf)
    amplitude = settings.get("motion", "amplitude")
    return wave if amplitude is None else scaled(wave, float(amplitude))


def _expression_wave(settings: Settings, L: float, xf: float) -> Wave:
    expr = settings.get("motion", "expression")
    params = dict(settings.get("motion", "parameters", {}))
    units = settings.get("motion", "units", "stated")
    if expr is None:
        if params:
            base = trout_wave()
            if units == "body":
                text, base_params = body_relative(base.text, L)
                return Wave.from_string(text, **{**dict(base.parameters), **params,
                                                 **base_params})
            return Wave.from_string(base.text, **{**dict(base.parameters), **params})
        text, par = wave_expression(get_preset(settings.get("motion", "preset", "trout")), L,
                                    fix_fraction=xf)
        return Wave.from_string(text, **par)
    if units == "body":
        text, extra = body_relative(expr, L)
        if set(extra) & set(params):
            raise ConfigError(f"motion.parameters: {sorted(extra)[0]!r} is reserved with "
                              "motion.units = \"body\"; rename it")
        return Wave.from_string(text, **params, **extra)
    return Wave.from_string(expr, **params)


def scaled(wave: Wave, amplitude: float) -> Wave:
    """The wave with its lateral offset multiplied by ``amplitude`` (``motion.amplitude``).

    ``f(X, t) -> A f(X, t)``: the same wavelength, frequency and envelope shape, every
    offset ``A`` times as large (the length-keeping methods then keep the length at that
    amplitude).
    """
    if amplitude == 1.0:
        return wave
    return Wave.from_string(f"{amplitude!r}*({wave.text})", **dict(wave.parameters))


def wave_source(settings: Settings) -> str:
    """The ``[motion]`` keys :func:`fish_wave` built the wave from, for messages."""
    motion = settings.motion
    if "table" in motion:
        source = "motion.table"
    elif "expression" in motion:
        source = "motion.expression"
    elif "parameters" in motion:
        source = "motion.parameters (on the trout's wave)"
    else:
        source = f"motion.preset = {settings.get('motion', 'preset', 'trout')!r}"
    if "amplitude" in motion:
        source += f" with motion.amplitude = {motion['amplitude']!r}"
    return source


def body_relative(expression: str, length: float) -> tuple[str, dict]:
    """Rewrite a motion in body lengths (``f/L`` of ``X/L``) as one in metres.

    ``f(X, t) = L · F(X / L, t)``: every ``X`` becomes ``(X/Lbody)`` and the whole is
    multiplied by ``Lbody``, a parameter set to the body length (METHODS §2.3).
    """
    text = re.sub(r"(?<![A-Za-z_0-9.])X(?![A-Za-z_0-9])", "(X/Lbody)", expression)
    return f"Lbody*({text})", {"Lbody": float(length)}
