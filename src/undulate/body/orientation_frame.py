"""The rotation from the axes found or given to a body's own frame (docs/prepare.md).

:func:`undulate.body.orientation.guess_orientation` snaps the directions it finds to the
nearest input axes; a body lying off them is turned by the unsnapped frame
(:func:`frame_rotation`, by :func:`tilt_angle`), and a fish whose axes were given is
turned onto its own lines near them (:func:`own_frame_near`).
"""

from __future__ import annotations

import math

import numpy as np

from undulate.body.orientation import TILT_BOUND, Orientation, axis_vector
from undulate.vocabulary import HUMAN_SHAPE


def _frame(axial_vector: np.ndarray, dorsal_vector: np.ndarray) -> np.ndarray:
    """Rows ``x``, ``y``, ``z``: ``x`` along one vector, ``z`` along the other made orthogonal.

    ``y = z × x``, so that the rows make a proper rotation.
    """
    ex = axial_vector / np.linalg.norm(axial_vector)
    ez = dorsal_vector - (dorsal_vector @ ex) * ex
    ez /= np.linalg.norm(ez)
    return np.vstack([ex, np.cross(ez, ex), ez])


def frame_rotation(g: Orientation) -> np.ndarray:
    """Rows: the unsnapped body ``x``, ``y``, ``z`` in input coordinates (``R`` of a BodyFrame).

    ``z`` is the dorsal vector made orthogonal to the axial one; ``y = z × x``.
    """
    return _frame(g.axial_vector, g.dorsal_vector)


#: Largest angle (degrees) between a given axis and the body's own direction near it for
#: the given axes to be turned onto the body's own (:func:`own_frame_near`): beyond it the
#: direction found is another axis than the one given, not a tilt of it.
GIVEN_TILT_MAX = 30.0


def own_frame_near(g: Orientation, axial: str, dorsal: str) -> np.ndarray | None:
    """The body's own frame near given axes: their signs, the shape's directions.

    Parameters
    ----------
    g : Orientation
        :func:`guess_orientation` of the surface.
    axial, dorsal : str
        The axes given (``"+y"``, ``"+x"``): head to tail and belly to back.

    Returns
    -------
    ndarray, shape (3, 3) or None
        Rows: body ``x``, ``y``, ``z`` in input coordinates, ``x`` along
        ``g.axial_vector`` and ``z`` along ``g.dorsal_vector`` made orthogonal to it,
        each signed as the given axis (the head-to-tail and belly-to-back senses are the
        user's; only the lines come from the shape).  None when the body axis or the
        plane is undecided (no clear line to turn onto), or a line lies more than
        :data:`GIVEN_TILT_MAX` from the given axis.
    """
    if g.axial_vector is None or g.dorsal_vector is None:
        return None
    decided = {d.name: d.decided for d in g.decisions}
    if not (decided.get("body axis") and decided.get("plane")):
        return None
    ea, ed = axis_vector(axial), axis_vector(dorsal)
    R = _frame(g.axial_vector, g.dorsal_vector)
    R[0] *= 1.0 if R[0] @ ea >= 0 else -1.0  # the senses given, the lines found
    R[2] *= 1.0 if R[2] @ ed >= 0 else -1.0
    R[1] = np.cross(R[2], R[0])
    cos_max = math.cos(math.radians(GIVEN_TILT_MAX))
    if R[0] @ ea < cos_max or R[2] @ ed < cos_max:
        return None
    return R


def turn_onto_own(g: Orientation, axial: str, dorsal: str, *, kind: str = "fish"
                  ) -> tuple[np.ndarray, float] | None:
    """The turn from axes given onto the body's own lines near them, when it is worth one.

    Parameters
    ----------
    g : Orientation
        :func:`guess_orientation` of the surface.
    axial, dorsal : str
        The axes given.
    kind : str
        The body kind: a human is never turned (its largest spread may be its arms).

    Returns
    -------
    (ndarray, float) or None
        The frame of :func:`own_frame_near` and its angle from the axes given (degrees),
        or None when there is none or it lies within :data:`TILT_BOUND` of them.
    """
    own = None if kind == HUMAN_SHAPE else own_frame_near(g, axial, dorsal)
    if own is None:
        return None
    angle = frame_angle(own, axial, dorsal)
    return (own, angle) if angle > TILT_BOUND else None


def frame_angle(R: np.ndarray, axial: str, dorsal: str) -> float:
    """Angle (degrees) of the rotation from the frame of the axes given to the frame ``R``."""
    S = np.vstack([axis_vector(axial), np.zeros(3), axis_vector(dorsal)])
    S[1] = np.cross(S[2], S[0])
    c = (np.trace(R @ S.T) - 1.0) / 2.0
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def tilt_angle(g: Orientation) -> float:
    """Angle (degrees) of the rotation from the snapped frame to the unsnapped one."""
    return frame_angle(frame_rotation(g), g.axial, g.dorsal)
