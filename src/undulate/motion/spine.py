"""The hybrid's spine motion: T7 and L3 off the rigid torso line over the cycle (M11, §6.3)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from undulate.errors import ConfigError
from undulate.vocabulary import VERTEBRAE

#: Default motion of the vertebrae (METHODS §6.3): amplitude (m) and phase (degrees) of (M11).
DEFAULT_SPINE = dict(zip(VERTEBRAE, ((0.010, 20.0), (0.015, 40.0)), strict=True))


@dataclass(frozen=True)
class SpineMotion:
    """Deviation of T7 and L3 from the rigid torso line over the cycle (M11).

    Attributes
    ----------
    offset : ndarray, shape (2,)
        Prone deviations ``δ_7,0``, ``δ_3,0`` (m), positive towards the back.
    amplitude : ndarray, shape (2,)
        ``A_7``, ``A_3`` (m).
    phase : ndarray, shape (2,)
        ``φ_7``, ``φ_3`` (rad), relative to the shoulder heave.
    """

    offset: np.ndarray
    amplitude: np.ndarray
    phase: np.ndarray

    def deviations(self, t: float) -> np.ndarray:
        """``(δ_7(t), δ_3(t)) = δ_0 + A sin(2πt + φ)`` (M11), metres, shape (2,)."""
        return self.offset + self.amplitude * np.sin(2 * np.pi * float(t) + self.phase)


def spine_motion(table: Mapping | None, prone_deviations: np.ndarray) -> SpineMotion:
    """Read the spine motion from the ``[kick]`` table (its ``T7`` and ``L3`` sub-tables).

    Parameters
    ----------
    table : mapping or None
        The ``[kick]`` table; only ``T7`` and ``L3`` are read, each with optional
        ``offset`` (m, default the body's own prone deviation), ``amplitude`` (m) and
        ``phase`` (degrees); defaults METHODS §6.3.
    prone_deviations : ndarray, shape (2,)
        The body's prone ``δ_7,0``, ``δ_3,0`` from its landmarks (m).

    Returns
    -------
    SpineMotion
    """
    table = {} if table is None else table
    if not isinstance(table, Mapping):
        raise ConfigError(f"kick = {table!r}: expected a table with T7 and L3 sub-tables")
    rows = []
    for i, name in enumerate(VERTEBRAE):
        sub = table.get(name, {})
        if not isinstance(sub, Mapping):
            raise ConfigError(f"kick.{name} = {sub!r}: expected a table "
                              "{offset (m), amplitude (m), phase (deg)}")
        unknown = sorted(set(sub) - {"offset", "amplitude", "phase"})
        if unknown:
            raise ConfigError(f"kick.{name}: unknown key(s) {', '.join(unknown)}; "
                              "known: offset, amplitude, phase")
        amp, phase = DEFAULT_SPINE[name]
        row = []
        for key, default in (("offset", prone_deviations[i]), ("amplitude", amp),
                             ("phase", phase)):
            v = sub.get(key, default)
            try:
                x = float(v)
            except (TypeError, ValueError):
                x = float("nan")
            if not np.isfinite(x) or isinstance(v, bool):
                raise ConfigError(f"kick.{name}.{key} = {v!r}: expected a finite number")
            row.append(x)
        rows.append(row)
    a = np.array(rows)
    return SpineMotion(offset=a[:, 0], amplitude=a[:, 1], phase=np.radians(a[:, 2]))
