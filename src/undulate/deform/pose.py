"""What every deformation method returns for one time step.

All methods of undulate bend in one plane (METHODS §0): fish in ``x–y``,
humans in ``x–z``.  Besides the moved vertices a method returns the skeleton
line as it placed it (for the length measure, METHODS §1) and the angle by
which it rotated the local body frame in the bending plane (for fold
detection: a face's prone normal rotated by that angle is what the face
should look like if it only moved rigidly).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


@dataclass(frozen=True)
class Pose:
    """One time step of a deformation, in the body frame (metres).

    Attributes
    ----------
    t : float
        Dimensionless cycle time in [0, 1).
    V : ndarray, shape (n, 3)
        Moved vertices.
    skeleton : ndarray, shape (k, 3)
        Skeleton line points as the method placed them (METHODS §1).
    bend_angle : ndarray, shape (n,)
        Rotation (radians) of each vertex's local frame in the bending plane
        ``(x, w)``, positive from ``+x`` towards ``+w``.
    """

    t: float
    V: np.ndarray
    skeleton: np.ndarray
    bend_angle: np.ndarray


class Deformation(Protocol):
    """A deformation method prepared on one body.

    Attributes
    ----------
    name : str
        Method name as in METHODS §7 (``"length-corrected"``, ``"rigid"``, ...).
    """

    name: str

    def pose(self, t: float) -> Pose:
        """Return the body at cycle time ``t``."""
        ...

    def map_points(self, P0: np.ndarray, t: float) -> np.ndarray:
        """Move arbitrary prone points ``P0`` (p, 3), body frame, to time ``t``."""
        ...


def rotate_in_plane(P: np.ndarray, angle, w: int) -> np.ndarray:
    """Rotate vectors ``P`` (n, 3) by ``angle`` in the ``(x, w)`` plane, ``+x`` towards ``+w``.

    Parameters
    ----------
    P : ndarray, shape (n, 3)
        Vectors.
    angle : float or ndarray, shape (n,)
        Rotation angle(s) in radians.
    w : int
        Index of the bending coordinate (1 for fish, 2 for humans).

    Returns
    -------
    ndarray, shape (n, 3)
        Rotated vectors; the third (carried) coordinate is unchanged.
    """
    c, s = np.cos(angle), np.sin(angle)
    out = np.array(P, dtype=np.float64, copy=True)
    x, y = P[..., 0], P[..., w]
    out[..., 0] = c * x - s * y
    out[..., w] = s * x + c * y
    return out
