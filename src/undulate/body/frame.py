"""Units and axes: the map from a mesh's own coordinates into the body frame.

Body frame (METHODS §0): ``x`` axial (head → tail, fingertips → toes), ``y``
lateral, ``z`` dorsal (belly → back).  A :class:`BodyFrame` is an orthogonal
axis map with a scale and an origin; it is exactly invertible, so frames are
written back in the input's own units, axes and origin (METHODS §7).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from undulate.errors import ConfigError

UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001}
_AXES = {"x": 0, "y": 1, "z": 2}


def parse_unit(unit: str | float, *, where: str = "mesh.unit") -> float:
    """Return metres per input unit for ``"m"``, ``"cm"``, ``"mm"`` or a positive number.

    Parameters
    ----------
    unit : str or float
        Unit name or metres per unit.
    where : str
        Name of the setting, used in the error message.

    Returns
    -------
    float
        Metres per input unit.
    """
    if isinstance(unit, bool):
        raise ConfigError(f"{where} = {unit!r}: expected 'm', 'cm', 'mm' or metres per unit")
    if isinstance(unit, int | float):
        if not np.isfinite(unit) or unit <= 0:
            raise ConfigError(f"{where} = {unit!r}: metres per unit must be a positive number")
        return float(unit)
    if isinstance(unit, str) and unit.strip() in UNITS:
        return UNITS[unit.strip()]
    raise ConfigError(
        f"{where} = {unit!r}: expected 'm', 'cm', 'mm' or metres per unit (e.g. 0.001)"
    )


def parse_axis(axis: str, *, where: str) -> np.ndarray:
    """Return the unit vector of a signed input axis such as ``"-z"`` or ``"+y"``.

    Parameters
    ----------
    axis : str
        ``[+|-]x``, ``[+|-]y`` or ``[+|-]z``.
    where : str
        Name of the setting, used in the error message.

    Returns
    -------
    ndarray, shape (3,)
        The signed unit vector in input coordinates.
    """
    s = str(axis).strip().lower()
    sign = -1.0 if s.startswith("-") else 1.0
    s = s.lstrip("+-")
    if s not in _AXES:
        raise ConfigError(f"{where} = {axis!r}: expected one of +x, -x, +y, -y, +z, -z")
    e = np.zeros(3)
    e[_AXES[s]] = sign
    return e


@dataclass(frozen=True)
class BodyFrame:
    """Map input coordinates to body coordinates: ``P_body = scale * (P_in - origin) @ R.T``.

    Attributes
    ----------
    R : ndarray, shape (3, 3)
        Rows are the input-frame unit vectors of body ``x``, ``y``, ``z``.
    scale : float
        Metres per input unit.
    origin : ndarray, shape (3,)
        Input coordinates of the body-frame origin.
    """

    R: np.ndarray
    scale: float = 1.0
    origin: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @classmethod
    def from_axes(
        cls, axial: str = "+x", dorsal: str = "+z", *, unit: str | float = "m", origin=None
    ) -> BodyFrame:
        """Build the frame from the input axes that become body ``+x`` and ``+z``.

        Parameters
        ----------
        axial, dorsal : str
            Signed input axes (``"-z"``, ``"+y"``, ...), see METHODS §7.
        unit : str or float
            Input unit, see :func:`parse_unit`.
        origin : array_like, shape (3,), optional
            Input coordinates of the body origin; default the input origin.

        Returns
        -------
        BodyFrame
        """
        ex = parse_axis(axial, where="mesh.axial")
        ez = parse_axis(dorsal, where="mesh.dorsal")
        if abs(ex @ ez) > 0:
            raise ConfigError(
                f"mesh.axial = {axial!r} and mesh.dorsal = {dorsal!r} are the same axis; "
                "give two different input axes"
            )
        ey = np.cross(ez, ex)  # right-handed: x × y = z
        R = np.vstack([ex, ey, ez])
        o = np.zeros(3) if origin is None else np.asarray(origin, dtype=float).reshape(3)
        return cls(R=R, scale=parse_unit(unit), origin=o)

    def to_body(self, P: np.ndarray) -> np.ndarray:
        """Input coordinates (n, 3) → body-frame metres (n, 3)."""
        P = np.asarray(P, dtype=np.float64)
        return self.scale * ((P - self.origin) @ self.R.T)

    def to_input(self, P: np.ndarray) -> np.ndarray:
        """Body-frame metres (n, 3) → input coordinates (n, 3)."""
        P = np.asarray(P, dtype=np.float64)
        return (P / self.scale) @ self.R + self.origin

    def vector_to_input(self, U: np.ndarray) -> np.ndarray:
        """Body-frame vectors in m or m/s (n, 3) → input axes and units (no origin shift)."""
        return (np.asarray(U, dtype=np.float64) / self.scale) @ self.R

    def with_origin(self, origin_input) -> BodyFrame:
        """Return the same axes and scale with a new input-coordinate origin."""
        return BodyFrame(R=self.R, scale=self.scale, origin=np.asarray(origin_input, float))
