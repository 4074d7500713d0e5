"""Stated limits of the numbers a user gives, and the checks that name the key and the file.

Every count and every physical number of a configuration or of the command line is
checked here before anything is allocated: it must be a number (``true``/``false``
are not, although Python counts them as integers), finite, and inside its range.
The ranges:

=====================  ==========================  ====================================
key                    range                       why
=====================  ==========================  ====================================
``output.frames``      1 … :data:`MAX_FRAMES`      per-frame records stay below ~1 GB
``body.triangles``     :data:`MIN_TRIANGLES` …     the built-in trout's memory and the
                       :data:`MAX_TRIANGLES`       binary STL size (50 B a triangle)
``body.length``        (0, :data:`MAX_LENGTH`] m   a swimmer, not a ship
``*.frequency``        (0, :data:`MAX_FREQUENCY`]  a cycle of at least a millisecond
                       Hz
``prepare --faces``    4 … :data:`MAX_PREPARE_FACES` about 1.3 kB of memory per face
                                                   (1.28 GB measured at 1 M), 4 min a
                                                   million on one core
wave parameters        finite                      the frame check catches the rest
=====================  ==========================  ====================================

The numbers of a flow case (``undulate case``), checked before any work (the constants
below give each bound and its reason):

==================================  ====================================================
option                              range
==================================  ====================================================
``--speed``                         [0, MAX_SPEED] m/s (:func:`check_speed`; 0: still water)
``--viscosity``                     [MIN_VISCOSITY, MAX_VISCOSITY] m²/s
Reynolds number ``U L / nu``        at most MAX_REYNOLDS
``--cell``                          at most L / MIN_CELLS_PER_LENGTH
cells (estimated before meshing)    at most MAX_CASE_CELLS
``--levels``                        1 … MAX_LEVELS, MIN_BACKGROUND_CELLS across the box
``--processors``                    1 … MAX_PROCESSORS, MIN_CELLS_PER_PROCESSOR cells each
``--cycles``, ``--ramp-cycles``     at most MAX_CYCLES; ``(R + N) K`` <= MAX_CASE_SAMPLES
``--end-time``                      at most MAX_SOLVER_STEPS solver steps
==================================  ====================================================
"""

from __future__ import annotations

import math
import numbers

from undulate.errors import ConfigError, UndulateError

__all__ = ["MAX_CASE_CELLS", "MAX_CASE_SAMPLES", "MAX_CYCLES", "MAX_FRAMES", "MAX_FREQUENCY",
           "MAX_LENGTH", "MAX_LEVELS", "MAX_PREPARE_FACES", "MAX_PROCESSORS", "MAX_REYNOLDS",
           "MAX_SOLVER_STEPS", "MAX_SPEED", "MAX_TRIANGLES", "MAX_VISCOSITY",
           "MIN_BACKGROUND_CELLS", "MIN_CELLS_PER_LENGTH", "MIN_CELLS_PER_PROCESSOR",
           "MIN_LENGTH", "MIN_TRIANGLES", "MIN_VISCOSITY", "check_count", "check_number",
           "check_point", "check_speed"]

#: Most frames per cycle.
MAX_FRAMES = 100_000
#: Fewest and most triangles of the built-in trout (``body.triangles``).
MIN_TRIANGLES = 100
MAX_TRIANGLES = 20_000_000
#: Longest body, in metres.
MAX_LENGTH = 100.0
#: Shortest body a mesh may measure, in metres (a millimetre: below, the unit is wrong).
MIN_LENGTH = 1e-3
#: Highest cycle frequency, in Hz.
MAX_FREQUENCY = 1000.0
#: Most triangles ``undulate prepare --faces`` resamples to (about 6.5 GB of memory).
MAX_PREPARE_FACES = 5_000_000

# The flow case (``undulate case``).
#: Fastest free stream, m/s: a margin above the fastest swimmers (tuna and sailfish bursts
#: are reported at 20 to 30 m/s).
MAX_SPEED = 50.0
#: Kinematic viscosity range, m²/s: liquid mercury 1.1e-7, water 1e-6, air 1.5e-5,
#: glycerol 1.1e-3, very heavy oils about 1.
MIN_VISCOSITY = 1e-8
MAX_VISCOSITY = 1.0
#: Highest Reynolds number ``U L / nu``: a blue whale cruising (25 m at 5 m/s in sea water)
#: is 1.3e8.
MAX_REYNOLDS = 1e9
#: Fewest body cells along the body: the trout's snappyHexMesh mesh lost the body at
#: L/6.7 (6 cm cells on 0.4 m) and kept it at L/10.
MIN_CELLS_PER_LENGTH = 10
#: Most cells of a case (estimated before meshing): the ``maxGlobalCells`` of its
#: snappyHexMeshDict, beyond which snappyHexMesh stops refining.
MAX_CASE_CELLS = 50_000_000
#: Most refinement levels from the background cell to the body cell (2**10 = 1024), and
#: fewest background cells across the box: snappyHexMesh grades down from them over
#: ``nCellsBetweenLevels`` (3) cells a level, inside a box whose refinement zone keeps half
#: a background cell from each face.
MAX_LEVELS = 10
MIN_BACKGROUND_CELLS = 4
#: Most processes of a run, and fewest cells each: below about a hundred a process spends
#: its time exchanging its boundary with the others.
MAX_PROCESSORS = 100_000
MIN_CELLS_PER_PROCESSOR = 100
#: Most cycles (ramp or full) of a case, and most boundary-data samples ``(R + N) K``: each
#: is a folder holding the displacement of every body point (117 kB for the trout at 5 mm,
#: 64 MB for its 539 samples).
MAX_CYCLES = 10_000
MAX_CASE_SAMPLES = 100_000
#: Most solver steps to the end time: a year of steps of 3 s of processor time (the
#: default trout case takes 2.1 s a step).
MAX_SOLVER_STEPS = 10_000_000


def _prefix(where: str) -> str:
    return f"{where}: " if where else ""


def check_count(value, *, key: str, where: str = "", lo: int = 1, hi: int | None = None,
                error: type[UndulateError] = ConfigError) -> int:
    """An integer ``lo <= value <= hi``, or an error naming ``where`` and ``key``.

    Parameters
    ----------
    value : object
        As given (a TOML value or a parsed option).
    key : str
        The key or option, e.g. ``"output.frames"`` or ``"--frames"``.
    where : str
        The configuration file (empty for the command line).
    lo, hi : int
        Inclusive range (``hi`` None: no upper limit).
    error : type
        The error class (default :class:`~undulate.errors.ConfigError`).

    Returns
    -------
    int
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise error(f"{_prefix(where)}'{key}' must be an integer, got {value!r}"
                    f"{' (true/false is not a number)' if isinstance(value, bool) else ''}")
    v = int(value)
    if v < lo:
        raise error(f"{_prefix(where)}'{key}' = {v} must be at least {lo:,}")
    if hi is not None and v > hi:
        raise error(f"{_prefix(where)}'{key}' = {v:,} is too large: at most {hi:,}")
    return v


def check_number(value, *, key: str, where: str = "", positive: bool = False,
                 lo: float | None = None, hi: float | None = None,
                 error: type[UndulateError] = ConfigError) -> float:
    """A finite real number within the given bounds, or an error naming ``where`` and ``key``.

    Parameters
    ----------
    value : object
        As given.
    key : str
        The key, e.g. ``"motion.frequency"``.
    where : str
        The configuration file (empty for the command line).
    positive : bool
        Require ``value > 0``.
    lo, hi : float, optional
        Inclusive bounds.
    error : type
        The error class.

    Returns
    -------
    float
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise error(f"{_prefix(where)}'{key}' must be a number, got {value!r}"
                    f"{' (true/false is not a number)' if isinstance(value, bool) else ''}")
    v = float(value)
    if not math.isfinite(v):
        raise error(f"{_prefix(where)}'{key}' = {value!r} must be a finite number")
    if positive and v <= 0:
        raise error(f"{_prefix(where)}'{key}' = {value!r} must be positive")
    if lo is not None and v < lo:
        raise error(f"{_prefix(where)}'{key}' = {value!r} must be at least {lo:g}")
    if hi is not None and v > hi:
        raise error(f"{_prefix(where)}'{key}' = {value!r} is too large: at most {hi:g}")
    return v


def check_point(value, *, key: str, where: str = "",
                error: type[UndulateError] = ConfigError) -> list[float]:
    """Three finite numbers ``[x, y, z]``, or an error naming ``where`` and ``key``.

    Parameters
    ----------
    value : object
        As given.
    key, where, error
        As for :func:`check_number`.

    Returns
    -------
    list of float
    """
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise error(f"{_prefix(where)}'{key}' must be three numbers [x, y, z], got {value!r}")
    for x in value:
        if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(x):
            why = (" (true/false is not a number)" if isinstance(x, bool)
                   else "" if isinstance(x, numbers.Real) else "")
            raise error(f"{_prefix(where)}'{key}' must be three finite numbers [x, y, z], got "
                        f"{value!r}{why}")
    return [float(x) for x in value]


def check_speed(value, *, key: str = "--speed", where: str = "",
                error: type[UndulateError] = ConfigError) -> float:
    """A free-stream speed in m/s within [0, :data:`MAX_SPEED`]; its bounds live only here.

    0 is still water: a tethered or hovering body, moved only by its own motion.

    Parameters
    ----------
    value : object
        As given.
    key, where, error
        As for :func:`check_number`.

    Returns
    -------
    float
    """
    return check_number(value, key=key, where=where, lo=0.0, hi=MAX_SPEED, error=error)
