"""The exception tree of undulate.

Every error a user can cause derives from :class:`UndulateError`; the command
line catches it, prints one line to stderr and exits with the class's
``exit_code``.  Messages name the file, the defect and the fix.
"""

from __future__ import annotations


class UndulateError(Exception):
    """Base class of every error undulate raises on bad input or settings."""

    exit_code = 1


class MeshReadError(UndulateError):
    """A mesh file cannot be read: missing, unreadable, truncated or malformed."""

    exit_code = 3


class MeshDefectError(UndulateError):
    """A mesh was read but is unusable: non-finite, degenerate, open, non-manifold, mis-oriented."""

    exit_code = 4


class ConfigError(UndulateError):
    """A configuration key is unknown, of the wrong type, or out of range."""

    exit_code = 5


class LandmarkError(UndulateError):
    """Landmarks are missing, outside the body, or out of order along the body axis."""

    exit_code = 6


class MotionError(UndulateError):
    """A motion expression is invalid or the motion folds the surface (with ``--on-fold stop``)."""

    exit_code = 7


class SolverError(UndulateError):
    """A numerical solver did not reach its tolerance."""

    exit_code = 8


class OutputError(UndulateError):
    """An output cannot be written (folder exists, would overwrite an input, disk error)."""

    exit_code = 9
