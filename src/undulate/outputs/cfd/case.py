"""A complete OpenFOAM (v1912) moving-mesh flow case around a swimming body.

:func:`write_case` writes every file a user would otherwise write by hand to
simulate the flow around an undulate body with ``pimpleFoam`` (METHODS §5.1):

- ``constant/triSurface/<patch>.stl``: the prone body, the surface that is meshed;
- ``system/blockMeshDict`` and ``system/snappyHexMeshDict``: a background box of
  cubic cells sized from the body and the volume it sweeps during the motion
  (:func:`case_layout`), a refinement box around that swept volume, the body
  surface refined to the requested near-wall cell size, ``locationInMesh`` in
  the fluid and checked to lie outside the body;
- ``system/meshQualityDict``, ``decomposeParDict`` (hierarchical), ``fvSchemes``,
  ``fvSolution`` (a mesh-motion solve that converges: relative tolerance 0 and
  an absolute tolerance far below the initial residual), ``controlDict`` with
  ``forces`` and ``forceCoeffs`` on the body patch;
- ``constant/dynamicMeshDict`` (displacement Laplacian), ``transportProperties``,
  ``turbulenceProperties`` (laminar, or ``kOmegaSST`` with its fields);
- ``0.orig/``: ``U`` (``movingWallVelocity`` on the body), ``p``,
  ``pointDisplacement`` (``timeVaryingMappedFixedValue`` on the body), and
  ``k``, ``omega``, ``nut`` for ``kOmegaSST``;
- ``Allrun`` / ``Allclean`` in the style of OpenFOAM's tutorials.

The boundary data themselves (the body's motion at the case's own patch
points) are written by ``undulate foam`` once the mesh exists: ``Allrun`` runs
it after ``snappyHexMesh``.  Everything here is plain text built from plain
values; nothing runs OpenFOAM.
"""

from __future__ import annotations

import math
import os
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_write_bytes
from undulate.errors import ConfigError, OutputError
from undulate.limits import (
    MAX_CASE_CELLS,
    MAX_CASE_SAMPLES,
    MAX_SOLVER_STEPS,
    MIN_BACKGROUND_CELLS,
    MIN_CELLS_PER_PROCESSOR,
    check_speed,
)
from undulate.outputs.cfd.case_folder import check_case_folder
from undulate.outputs.cfd.foam import FIELD_NAME, time_name
from undulate.outputs.folder import OutputFolder

__all__ = [
    "CaseLayout",
    "CaseSpec",
    "DIFFUSIVITIES",
    "TURBULENCE",
    "case_claims",
    "case_files",
    "case_layout",
    "check_case_size",
    "estimate_cells",
    "expected_memory",
    "min_body_faces",
    "solid_angle_winding",
    "wetted_area",
    "write_case",
]

#: Mesh-motion diffusivities a case accepts (OpenFOAM ``displacementLaplacian``).
DIFFUSIVITIES = ("quadratic inverseDistance", "inverseDistance", "uniform")

#: Flow models: laminar, or the k-omega SST RANS model.
TURBULENCE = ("laminar", "kOmegaSST")

#: The names of the far-field patches of the background box.
FAR_PATCHES = ("inlet", "outlet", "sides")

_BANNER = (
    "/*--------------------------------*- C++ -*----------------------------------*\\\n"
    "  written by undulate\n"
    "\\*---------------------------------------------------------------------------*/\n"
)


@dataclass(frozen=True)
class CaseSpec:
    """Everything a case is made of, as plain values (SI units, case coordinates).

    Attributes
    ----------
    patch : str
        Name of the body patch (and of its STL).
    V, F : ndarray
        The prone body surface: vertices (n, 3) in metres in the case's
        coordinates and outward triangles (m, 3).
    envelope : ndarray, shape (2, 3)
        Lower and upper corner of the box the body sweeps over its motion (m).
    flow_axis : int
        Case axis (0, 1, 2) along the body, nose → tail; the free stream flows
        along it, from the nose to the tail (a swimmer going forward).
    flow_sign : int
        +1 or -1: the direction along ``flow_axis`` from nose to tail.
    lift_axis : int
        Case axis of the body's dorsal direction (lift of ``forceCoeffs``).
    length : float
        Body length (m), the reference length.
    centre : ndarray, shape (3,)
        Centre of rotation of the moments (the fix point), m.
    cell : float
        Cell size at the body surface (m).
    levels : int
        Refinement levels from the background cell to the body cell; the
        background cell is ``cell · 2**levels``.
    speed : float
        Free-stream speed (m/s).
    viscosity : float
        Kinematic viscosity (m²/s).
    density : float
        Density for the forces (kg/m³); the solver is kinematic.
    turbulence : {"laminar", "kOmegaSST"}
    f_hz : float
        Cycle frequency (Hz).
    frames : int or None
        Boundary-data samples per cycle K; None (default): one sample per solver
        step, so that the wall velocity changes at every step (see
        :func:`case_layout`).
    cycles : int
        Full-amplitude cycles N after the ramp.
    ramp_cycles : int
        Ramp cycles R (METHODS §5.1).
    processors : int
        Processes of the parallel run (1: serial).
    end_time : float or None
        Solver end time (s); None: the last sample ``(R + N) / f_Hz``.
    diffusivity : str
        One of :data:`DIFFUSIVITIES`.
    steps_per_sample : int or None
        Solver steps per sample interval; None: the smallest number that keeps
        the Courant number of the free stream plus the fastest wall below 0.8
        at the body cell size.
    max_wall_speed : float
        Largest speed of the body surface over the motion (m/s), for the time step.
    write_every : int
        Samples between solver writes (default: a tenth of a cycle).
    foam_args : tuple of str
        The options of ``undulate foam --case . --patch <patch>`` that ``Allrun``
        runs to write the boundary data at the meshed patch points (body,
        method, frequency, frames, cycles and ramp).
    program : str
        The ``undulate`` program ``Allrun`` calls (the one that wrote the case;
        ``$UNDULATE`` overrides it, ``undulate`` on the ``PATH`` when it is gone).
    """

    patch: str
    V: np.ndarray
    F: np.ndarray
    envelope: np.ndarray
    flow_axis: int
    flow_sign: int
    lift_axis: int
    length: float
    centre: np.ndarray
    cell: float = 0.005
    levels: int = 3
    speed: float = 0.3
    viscosity: float = 2.4e-4
    density: float = 1000.0
    turbulence: str = "laminar"
    f_hz: float = 1.0
    frames: int | None = None
    cycles: int = 2
    ramp_cycles: int = 1
    processors: int = 1
    end_time: float | None = None
    diffusivity: str = "quadratic inverseDistance"
    steps_per_sample: int | None = None
    max_wall_speed: float = 0.0
    write_every: int | None = None
    foam_args: tuple[str, ...] = field(default_factory=tuple)
    program: str = "undulate"


@dataclass(frozen=True)
class CaseLayout:
    """The background block, refinement zones and time stepping derived from a :class:`CaseSpec`.

    Attributes
    ----------
    lo, hi : ndarray, shape (3,)
        Corners of the background box (m); its cells are cubes of ``h0``.
    cells : tuple of int
        Background cells along each axis.
    h0 : float
        Background cell size (m).
    box_lo, box_hi : ndarray, shape (3,)
        The refinement box around the swept volume (level ``levels - 1``).
    location : ndarray, shape (3,)
        ``locationInMesh``: in the fluid, off every cell face and outside the body.
    inlet_face, outlet_face : int
        Which face of the box (0: low end, 1: high end along ``flow_axis``) is
        the inlet and which the outlet.
    delta_t : float
        Solver time step (s).
    steps_per_sample : int
        Solver steps per boundary-data sample interval.
    frames : int
        Boundary-data samples per cycle K.
    sample_dt : float
        Time between boundary-data samples (s).
    end_time : float
        Solver end time (s).
    last_sample : float
        Time of the last boundary-data sample (s).
    """

    lo: np.ndarray
    hi: np.ndarray
    cells: tuple[int, int, int]
    h0: float
    box_lo: np.ndarray
    box_hi: np.ndarray
    location: np.ndarray
    inlet_face: int
    outlet_face: int
    delta_t: float
    steps_per_sample: int
    frames: int
    sample_dt: float
    end_time: float
    last_sample: float


# Far field in body lengths: upstream of the swept box, downstream, and to the
# sides (lateral and dorsal).  The refinement box extends the swept box by
# REFINE_MARGIN body lengths on every side and by REFINE_WAKE downstream.
UPSTREAM = 1.0
DOWNSTREAM = 2.0
SIDE = 0.75
REFINE_MARGIN = 0.1
REFINE_WAKE = 0.5
#: Significant digits of the solver's time folder names: the time is a sum of
#: steps ``1/(m K f)`` that are not exact binary fractions, so after a few
#: hundred steps it is off by ~1e-13 s; 8 digits name it 0.6, not 0.599999999976.
SOLVER_TIME_DIGITS = 8
#: Fewest samples per cycle a case takes when it chooses them itself.
MIN_FRAMES = 20
#: Samples per cycle at which ``./Allrun mesh-motion`` writes and checks the mesh.
CHECKS_PER_CYCLE = 40
#: Largest Courant number (free stream plus fastest wall, at the body cell size)
#: the default time step allows.
MAX_COURANT = 0.8


def _positive(value, name: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.floating) or not (
        math.isfinite(value) and value > 0
    ):
        raise ConfigError(f"{name} = {value!r}: expected a positive number")
    return float(value)


def _count(value, name: str, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
        raise ConfigError(f"{name} = {value!r}: expected an integer >= {least}")
    return int(value)


def check_spec(spec: CaseSpec) -> None:
    """Validate a :class:`CaseSpec`; raise :class:`ConfigError` naming the bad value."""
    V = np.asarray(spec.V)
    F = np.asarray(spec.F)
    if V.ndim != 2 or V.shape[1] != 3 or len(V) < 4 or not np.all(np.isfinite(V)):
        raise ConfigError(f"body vertices must be a finite (n, 3) array, got shape {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or len(F) < 4 or F.min() < 0 or F.max() >= len(V):
        raise ConfigError(f"body faces must be an (m, 3) array of vertex indices, got {F.shape}")
    env = np.asarray(spec.envelope, dtype=np.float64)
    if env.shape != (2, 3) or not np.all(np.isfinite(env)) or np.any(env[1] <= env[0]):
        raise ConfigError(f"motion envelope must be [[lo], [hi]] with lo < hi, got {env.tolist()}")
    if spec.flow_axis not in (0, 1, 2) or spec.lift_axis not in (0, 1, 2) or (
        spec.flow_axis == spec.lift_axis
    ):
        raise ConfigError(f"flow axis {spec.flow_axis} and lift axis {spec.lift_axis} must be "
                          "two different axes 0, 1, 2")
    if spec.flow_sign not in (1, -1):
        raise ConfigError(f"flow sign {spec.flow_sign!r}: expected +1 or -1")
    for name in ("length", "cell", "viscosity", "density", "f_hz"):
        _positive(getattr(spec, name), name)
    check_speed(spec.speed, key="speed")
    if spec.max_wall_speed < 0 or not math.isfinite(spec.max_wall_speed):
        raise ConfigError(f"max_wall_speed = {spec.max_wall_speed!r}: expected >= 0")
    _count(spec.levels, "levels", 1)
    if spec.frames is not None:
        _count(spec.frames, "frames", 2)
    _count(spec.cycles, "cycles", 1)
    _count(spec.ramp_cycles, "ramp_cycles", 0)
    _count(spec.processors, "processors", 1)
    if spec.steps_per_sample is not None:
        _count(spec.steps_per_sample, "steps_per_sample", 1)
    if spec.write_every is not None:
        _count(spec.write_every, "write_every", 1)
    if spec.end_time is not None:
        _positive(spec.end_time, "end_time")
    if spec.turbulence not in TURBULENCE:
        raise ConfigError(f"turbulence {spec.turbulence!r} is not one of {TURBULENCE}")
    if spec.diffusivity not in DIFFUSIVITIES:
        raise ConfigError(f"diffusivity {spec.diffusivity!r} is not one of {DIFFUSIVITIES}")
    c = np.asarray(spec.centre, dtype=np.float64)
    if c.shape != (3,) or not np.all(np.isfinite(c)):
        raise ConfigError(f"centre of rotation must be 3 finite numbers, got {spec.centre!r}")


# ------------------------------------------------------------------------ geometry


def solid_angle_winding(V: np.ndarray, F: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Generalised winding number of a closed triangle surface at query points.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray, shape (m, 3)
        Outward-oriented triangles.
    points : ndarray, shape (q, 3)
        Query points.

    Returns
    -------
    ndarray, shape (q,)
        ``Σ Ω_f / 4π`` with ``Ω_f`` the signed solid angle of triangle f seen
        from the point (Van Oosterom and Strackee's formula): 1 inside a closed
        outward surface, 0 outside.
    """
    P = np.atleast_2d(np.asarray(points, dtype=np.float64))
    out = np.empty(len(P))
    for i, p in enumerate(P):  # a handful of query points; vectorised over faces
        a = V[F[:, 0]] - p
        b = V[F[:, 1]] - p
        c = V[F[:, 2]] - p
        la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
        num = np.einsum("ij,ij->i", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc
               + np.einsum("ij,ij->i", b, c) * la + np.einsum("ij,ij->i", c, a) * lb)
        out[i] = 2.0 * np.arctan2(num, den).sum() / (4.0 * np.pi)
    return out


def case_layout(spec: CaseSpec) -> CaseLayout:
    """Size the background block, the refinement box and the time step of a case.

    Parameters
    ----------
    spec : CaseSpec

    Returns
    -------
    CaseLayout

    Raises
    ------
    ConfigError
        If the spec is invalid, or the location in the mesh falls inside the body.

    Notes
    -----
    The background box is the swept envelope extended by :data:`UPSTREAM` body
    lengths before the nose, :data:`DOWNSTREAM` behind the tail and
    :data:`SIDE` to each side, rounded outward to whole background cells
    ``h0 = cell · 2**levels`` (cubes).  The refinement box (level
    ``levels − 1``) is the envelope grown by :data:`REFINE_MARGIN` lengths and
    by :data:`REFINE_WAKE` downstream.  ``locationInMesh`` sits a quarter of
    the way from the upstream face into the box, shifted off the cell faces by
    irrational fractions of ``h0``; it must have winding number 0 with respect
    to the body (:func:`solid_angle_winding`).

    The time step keeps ``(U + u_wall) Δt / cell ≤`` :data:`MAX_COURANT`.  By
    default there is one boundary-data sample per solver step (``K`` the
    smallest count per cycle that allows it, at least :data:`MIN_FRAMES`):
    ``timeVaryingMappedFixedValue`` interpolates linearly between samples, so
    the wall velocity is constant between two samples and jumps at each, and a
    jump within one solver step is a pressure spike on the body (added mass).
    With ``K`` given, the step is the sample interval divided by the smallest
    integer ``m`` that keeps the Courant bound, so that every sample time is a
    solver time.
    """
    check_spec(spec)
    L = float(spec.length)
    env = np.asarray(spec.envelope, dtype=np.float64)
    a = spec.flow_axis
    h0 = spec.cell * 2 ** spec.levels
    grow_lo = np.full(3, SIDE * L)
    grow_hi = np.full(3, SIDE * L)
    # The nose is at the low end along the flow axis when flow_sign = +1.
    up, down = (0, 1) if spec.flow_sign > 0 else (1, 0)
    (grow_lo if up == 0 else grow_hi)[a] = UPSTREAM * L
    (grow_hi if down == 1 else grow_lo)[a] = DOWNSTREAM * L
    centre = 0.5 * (env[0] + env[1])
    lo_raw = env[0] - grow_lo
    hi_raw = env[1] + grow_hi
    cells = np.ceil((hi_raw - lo_raw) / h0 - 1e-9).astype(int)
    # Keep the box where it was asked, centred on the envelope's centre laterally.
    span = cells * h0
    lo = np.where(np.arange(3) == a, lo_raw - 0.5 * (span - (hi_raw - lo_raw)),
                  centre - 0.5 * span)
    hi = lo + span
    box_lo = env[0] - REFINE_MARGIN * L
    box_hi = env[1] + REFINE_MARGIN * L
    if down == 1:
        box_hi[a] += REFINE_WAKE * L
    else:
        box_lo[a] -= REFINE_WAKE * L
    box_lo = np.maximum(box_lo, lo + 0.5 * h0)
    box_hi = np.minimum(box_hi, hi - 0.5 * h0)
    # locationInMesh: a quarter of the way in from the upstream face, off the
    # cell faces and the mid planes.
    location = lo + np.array([0.2763932, 0.3819660, 0.4142136]) * span
    location[a] = (lo[a] + (0.5 + 0.1180340) * h0) if up == 0 else (hi[a] - (0.5 + 0.1180340) * h0)
    winding = solid_angle_winding(np.asarray(spec.V, np.float64), np.asarray(spec.F), location)[0]
    if abs(winding) > 0.5:
        raise ConfigError(
            f"locationInMesh {location.tolist()} lies inside the body (winding number "
            f"{winding:.2f}); the body surface reaches the far field: check its units"
        )
    inside = np.all((location > env[0]) & (location < env[1]))
    if inside:
        raise ConfigError(f"locationInMesh {location.tolist()} lies in the swept envelope")

    u = spec.speed + spec.max_wall_speed
    if spec.frames is None:
        # One sample per step: K f Δt = 1 with Δt the largest step allowed.
        frames = max(MIN_FRAMES, math.ceil(u / (MAX_COURANT * spec.cell * spec.f_hz) - 1e-9))
    else:
        frames = int(spec.frames)
    sample_dt = 1.0 / (frames * spec.f_hz)
    if spec.steps_per_sample is not None:
        m = int(spec.steps_per_sample)
    elif spec.frames is None:
        m = 1
    else:
        m = max(1, math.ceil(u * sample_dt / (MAX_COURANT * spec.cell) - 1e-9))
    last = (spec.ramp_cycles + spec.cycles) / spec.f_hz
    end = last if spec.end_time is None else float(spec.end_time)
    return CaseLayout(lo=lo, hi=hi, cells=tuple(int(c) for c in cells), h0=float(h0),
                      box_lo=box_lo, box_hi=box_hi, location=location, inlet_face=up,
                      outlet_face=down, delta_t=sample_dt / m, steps_per_sample=m,
                      frames=frames, sample_dt=sample_dt, end_time=end, last_sample=last)


#: The body patch must have at least this fraction of ``A / cell²`` faces after meshing
#: (A the wetted area of the prone surface): snappyHexMesh gave the trout 0.97 (5 mm cells)
#: to 1.24 (4 cm) times ``A / cell²``, and no patch at all at 6 cm, where it lost the body.
MIN_BODY_FACE_FRACTION = 0.5
#: Cells of the surface band at the body cell size per ``A / cell²``: the layers refined to
#: the body's level and the ``nCellsBetweenLevels`` buffer around them (on the trout 5.1 at
#: 5 mm, 8.5 at 2 cm).
BAND_CELLS = 10.0


def wetted_area(V: np.ndarray, F: np.ndarray) -> float:
    """Area of a triangle surface (m²).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray, shape (m, 3)
        Triangles.

    Returns
    -------
    float
        ``Σ |(b − a) × (c − a)| / 2``.
    """
    V = np.asarray(V, np.float64)
    F = np.asarray(F)
    return float(0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                                      axis=1).sum())


def estimate_cells(spec: CaseSpec, lay: CaseLayout) -> int:
    """About how many cells snappyHexMesh makes of a case, from its layout alone.

    Parameters
    ----------
    spec : CaseSpec
    lay : CaseLayout
        :func:`case_layout` of ``spec``.

    Returns
    -------
    int
        ``N = N_0 + V_box (1/(2h)³ − 1/h_0³) + BAND_CELLS · A / h²``: the background
        cubes, the swept box refined to twice the body cell ``h``, and a band
        :data:`BAND_CELLS` cells thick over the wetted area ``A`` at ``h``.

    Notes
    -----
    Within a fifth of snappyHexMesh's count on the trout (5 mm: 53,075 cells, estimated
    61,757; 2 cm: 3,763, estimated 3,563); a memory figure, not a mesh.
    """
    n0 = float(np.prod(np.asarray(lay.cells, dtype=np.float64)))
    h, h0 = float(spec.cell), float(lay.h0)
    box = float(np.prod(np.maximum(np.asarray(lay.box_hi) - np.asarray(lay.box_lo), 0.0)))
    n_box = box / (2 * h) ** 3 - box / h0 ** 3 if spec.levels > 1 else 0.0
    n_band = BAND_CELLS * wetted_area(spec.V, spec.F) / h ** 2
    return int(math.ceil(n0 + max(n_box, 0.0) + n_band))


#: Memory of the larger of snappyHexMesh and pimpleFoam (with the mesh motion): a base
#: and a share per cell, from the largest resident size with OpenFOAM v1912 on the trout
#: (3,763 cells: snappyHexMesh 109 MB, pimpleFoam 125 MB; 53,075 cells: snappyHexMesh
#: 174 MB, pimpleFoam 218 MB, so 1.9 kB a cell for the solver and 1.3 kB for the mesher).
BASE_BYTES = 120e6
BYTES_PER_CELL = 2.0e3


def expected_memory(cells: int) -> float:
    """Bytes of memory a case of ``cells`` cells needs: ``BASE_BYTES + BYTES_PER_CELL · cells``.

    Parameters
    ----------
    cells : int
        The estimate of :func:`estimate_cells`.

    Returns
    -------
    float
        Bytes, for the whole run (all processes together).
    """
    return BASE_BYTES + BYTES_PER_CELL * float(cells)


def check_case_size(spec: CaseSpec, lay: CaseLayout) -> int:
    """Refuse a case beyond the limits of :mod:`undulate.limits`; return its estimated cells.

    Parameters
    ----------
    spec : CaseSpec
    lay : CaseLayout
        :func:`case_layout` of ``spec``.

    Returns
    -------
    int
        :func:`estimate_cells`.

    Raises
    ------
    ConfigError
        Naming the option, the number and the fix: too many cells (``--cell``), too few
        background cells across the box (``--levels``), too few cells per process
        (``--processors``), too many boundary-data samples (``--cycles``) or solver steps
        (``--end-time``).
    """
    cells = estimate_cells(spec, lay)
    if cells > MAX_CASE_CELLS:
        coarser = spec.cell * (cells / MAX_CASE_CELLS) ** (1 / 3) * 1.01
        raise ConfigError(
            f"'--cell' = {spec.cell:g} m: about {cells:.3g} cells and "
            f"{expected_memory(cells) / 1e9:.3g} GB of memory, more than the "
            f"{MAX_CASE_CELLS:,} cells snappyHexMesh makes (its maxGlobalCells); give a "
            f"coarser --cell, at least {coarser:.3g} m")
    across = min(lay.cells)
    if across < MIN_BACKGROUND_CELLS:
        fewer = spec.levels - math.ceil(math.log2(MIN_BACKGROUND_CELLS / max(across, 1)))
        raise ConfigError(
            f"'--levels' = {spec.levels}: background cells of {lay.h0:.3g} m leave "
            f"{across} across the {np.ptp([lay.lo, lay.hi], axis=0).min():.3g} m box, fewer "
            f"than the {MIN_BACKGROUND_CELLS} snappyHexMesh needs to grade down to the body "
            f"cell; give --levels {max(fewer, 1)} or fewer")
    if cells < MIN_CELLS_PER_PROCESSOR * spec.processors:
        most = max(1, cells // MIN_CELLS_PER_PROCESSOR)
        raise ConfigError(
            f"'--processors' = {spec.processors}: about {cells:,} cells leave "
            f"{cells // spec.processors:,} a process, fewer than {MIN_CELLS_PER_PROCESSOR}; "
            f"give --processors {most} or fewer")
    samples = (spec.ramp_cycles + spec.cycles) * lay.frames
    if samples > MAX_CASE_SAMPLES:
        raise ConfigError(
            f"'--cycles' = {spec.cycles}, '--ramp-cycles' = {spec.ramp_cycles}: {samples:,} "
            f"boundary-data samples at {lay.frames:,} a cycle, more than "
            f"{MAX_CASE_SAMPLES:,} (a folder each); give fewer cycles, or fewer --frames")
    steps = lay.end_time / lay.delta_t
    if steps > MAX_SOLVER_STEPS:
        raise ConfigError(
            f"'--end-time' = {lay.end_time:g} s: {steps:.3g} solver steps of "
            f"{lay.delta_t:.3g} s, more than {MAX_SOLVER_STEPS:,}; give an end time of at "
            f"most {MAX_SOLVER_STEPS * lay.delta_t:.3g} s (the last sample is "
            f"{lay.last_sample:g} s)")
    return cells


def min_body_faces(spec: CaseSpec) -> int:
    """Fewest faces the meshed body patch may have: :data:`MIN_BODY_FACE_FRACTION` ``A / h²``.

    Parameters
    ----------
    spec : CaseSpec

    Returns
    -------
    int
        At least 1.
    """
    return max(1, int(MIN_BODY_FACE_FRACTION * wetted_area(spec.V, spec.F) / spec.cell ** 2))


# --------------------------------------------------------------------- dictionaries


def _header(cls: str, obj: str, location: str | None = None) -> str:
    loc = f'    location    "{location}";\n' if location else ""
    return (
        f"{_BANNER}FoamFile\n{{\n    version     2.0;\n    format      ascii;\n"
        f"    class       {cls};\n{loc}    object      {obj};\n}}\n"
        "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n"
    )


_FOOTER = "\n// ************************************************************************* //\n"


def _g(x: float) -> str:
    """A number as OpenFOAM reads it back to the same double."""
    return np.format_float_positional(float(x), precision=12, unique=True, trim="-") \
        if 1e-4 <= abs(float(x)) < 1e7 or x == 0 else f"{float(x):.12g}"


def _vec(v) -> str:
    return "(" + " ".join(_g(x) for x in v) + ")"


def _unit(axis: int, sign: int = 1) -> str:
    e = [0, 0, 0]
    e[axis] = sign
    return "(" + " ".join(str(x) for x in e) + ")"


# Hex vertex numbering of blockMesh: 0..3 at the low z, 4..7 at the high z.
_CORNERS = ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1))
# Outward faces of the hex, by (axis, end).
_FACES = {(0, 0): "(0 4 7 3)", (0, 1): "(1 2 6 5)", (1, 0): "(0 1 5 4)", (1, 1): "(3 7 6 2)",
          (2, 0): "(0 3 2 1)", (2, 1): "(4 5 6 7)"}


def block_mesh_dict(spec: CaseSpec, lay: CaseLayout) -> str:
    """``system/blockMeshDict``: one block of cubic cells with inlet, outlet and sides."""
    corners = "\n".join(
        "    " + _vec([lay.lo[i] if c[i] == 0 else lay.hi[i] for i in range(3)])
        for c in _CORNERS)
    a = spec.flow_axis
    inlet = _FACES[(a, lay.inlet_face)]
    outlet = _FACES[(a, lay.outlet_face)]
    sides = " ".join(_FACES[(i, e)] for i in range(3) if i != a for e in (0, 1))
    nx, ny, nz = lay.cells
    return (
        _header("dictionary", "blockMeshDict", "system")
        + "// Background mesh: cubes of "
        f"{_g(lay.h0)} m = the body cell {_g(spec.cell)} m times 2^{spec.levels}.\n"
        "scale   1;\n\nvertices\n(\n" + corners + "\n);\n\n"
        f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)\n);\n\n"
        "boundary\n(\n"
        f"    inlet\n    {{\n        type patch;\n        faces ({inlet});\n    }}\n"
        f"    outlet\n    {{\n        type patch;\n        faces ({outlet});\n    }}\n"
        f"    sides\n    {{\n        type patch;\n        faces ({sides});\n    }}\n"
        ");\n" + _FOOTER
    )


def snappy_hex_mesh_dict(spec: CaseSpec, lay: CaseLayout) -> str:
    """``system/snappyHexMeshDict``: castellate, snap, no layers (the mesh must move)."""
    p = spec.patch
    n = spec.levels
    return (
        _header("dictionary", "snappyHexMeshDict", "system")
        + "castellatedMesh true;\nsnap            true;\naddLayers       false;\n\n"
        "geometry\n{\n"
        f"    {p}.stl\n    {{\n        type triSurfaceMesh;\n        name {p};\n    }}\n"
        "    sweptVolume\n    {\n        type searchableBox;\n"
        f"        min {_vec(lay.box_lo)};\n        max {_vec(lay.box_hi)};\n    }}\n"
        "}\n\n"
        "castellatedMeshControls\n{\n"
        f"    maxLocalCells   10000000;\n    maxGlobalCells  {MAX_CASE_CELLS};\n"
        "    minRefinementCells 0;\n    maxLoadUnbalance 0.10;\n"
        "    nCellsBetweenLevels 3;\n    resolveFeatureAngle 30;\n"
        "    allowFreeStandingZoneFaces true;\n    features ();\n\n"
        "    refinementSurfaces\n    {\n"
        f"        {p}\n        {{\n            level ({n} {n});\n"
        "            patchInfo { type wall; }\n        }\n    }\n\n"
        "    // The volume the body sweeps over its motion, one level coarser than the body.\n"
        "    refinementRegions\n    {\n"
        f"        sweptVolume\n        {{\n            mode inside;\n"
        f"            levels ((1e15 {n - 1}));\n        }}\n    }}\n\n"
        "    // In the fluid, upstream, checked to be outside the body.\n"
        f"    locationInMesh {_vec(lay.location)};\n"
        "}\n\n"
        "snapControls\n{\n    nSmoothPatch 3;\n    tolerance 2.0;\n    nSolveIter 100;\n"
        "    nRelaxIter 5;\n    nFeatureSnapIter 10;\n    implicitFeatureSnap true;\n"
        "    explicitFeatureSnap false;\n    multiRegionFeatureSnap false;\n}\n\n"
        "addLayersControls\n{\n    relativeSizes true;\n    layers {}\n"
        "    expansionRatio 1.2;\n    finalLayerThickness 0.5;\n    minThickness 0.1;\n"
        "    nGrow 0;\n    featureAngle 60;\n    nRelaxIter 3;\n    nSmoothSurfaceNormals 1;\n"
        "    nSmoothNormals 3;\n    nSmoothThickness 10;\n    maxFaceThicknessRatio 0.5;\n"
        "    maxThicknessToMedialRatio 0.3;\n    minMedialAxisAngle 90;\n"
        "    nBufferCellsNoExtrude 0;\n"
        "    nLayerIter 50;\n}\n\n"
        "meshQualityControls\n{\n    #include \"meshQualityDict\"\n}\n\n"
        "mergeTolerance 1e-6;\n" + _FOOTER
    )


def mesh_quality_dict() -> str:
    """``system/meshQualityDict``: OpenFOAM's defaults, stricter on non-orthogonality."""
    return (
        _header("dictionary", "meshQualityDict", "system")
        + '#includeEtc "caseDicts/mesh/generation/meshQualityDict.cfg"\n\n'
        "// A mesh that will move starts with margin: at most 60 degrees.\n"
        "maxNonOrtho 60;\n" + _FOOTER
    )


def _hierarchical_counts(spec: CaseSpec) -> tuple[int, int, int]:
    n = [1, 1, 1]
    n[spec.flow_axis] = spec.processors
    return tuple(n)


def _decompose(spec: CaseSpec) -> str:
    nx, ny, nz = _hierarchical_counts(spec)
    return (
        _header("dictionary", "decomposeParDict", "system")
        + f"numberOfSubdomains {spec.processors};\n\n"
        "// hierarchical needs no graph partitioner (the scotch of some packages is a stub).\n"
        "method          hierarchical;\n\n"
        f"coeffs\n{{\n    n           ({nx} {ny} {nz});\n    order       xyz;\n}}\n"
        + _FOOTER
    )


def _patch(name: str, *entries: tuple[str, str], comment: str = "") -> str:
    """One ``boundaryField`` entry: ``name { key value; ... }``."""
    note = f"        // {comment}\n" if comment else ""
    body = "".join(f"        {k:<16}{v};\n" for k, v in entries)
    return f"    {name}\n    {{\n{note}{body}    }}\n"


def _field(cls: str, name: str, dims: str, internal: str, patches: list[str]) -> str:
    return (_header(cls, name, "0") + f"dimensions      {dims};\n\n"
            f"internalField   {internal};\n\nboundaryField\n{{\n" + "".join(patches) + "}\n"
            + _FOOTER)


def _velocity(spec: CaseSpec) -> str:
    u = np.zeros(3)
    u[spec.flow_axis] = spec.flow_sign * spec.speed
    inflow = f"uniform {_vec(u)}"
    return _field("volVectorField", "U", "[0 1 -1 0 0 0 0]", inflow, [
        _patch("inlet", ("type", "fixedValue"), ("value", inflow)),
        _patch("outlet", ("type", "inletOutlet"), ("inletValue", "uniform (0 0 0)"),
               ("value", "$internalField")),
        _patch("sides", ("type", "slip")),
        _patch(spec.patch, ("type", "movingWallVelocity"), ("value", "uniform (0 0 0)"),
               comment="The wall moves with the mesh: the face's swept-volume velocity."),
    ])


def _pressure(spec: CaseSpec) -> str:
    return _field("volScalarField", "p", "[0 2 -2 0 0 0 0]", "uniform 0", [
        _patch("inlet", ("type", "zeroGradient")),
        _patch("outlet", ("type", "fixedValue"), ("value", "uniform 0")),
        _patch("sides", ("type", "slip")),
        _patch(spec.patch, ("type", "zeroGradient")),
    ])


def _point_displacement(spec: CaseSpec) -> str:
    return _field("pointVectorField", FIELD_NAME, "[0 1 0 0 0 0 0]", "uniform (0 0 0)", [
        _patch('"(inlet|outlet|sides)"', ("type", "fixedValue"), ("value", "uniform (0 0 0)")),
        _patch(spec.patch, ("type", "timeVaryingMappedFixedValue"), ("mapMethod", "nearest"),
               ("offset", "(0 0 0)"), ("setAverage", "off"), ("value", "uniform (0 0 0)"),
               comment="constant/boundaryData/<patch>: written by `undulate foam` (Allrun)"),
    ])


def _turbulence_fields(spec: CaseSpec) -> dict[str, str]:
    """k, omega, nut for kOmegaSST: 1 % intensity, eddy viscosity ratio 1 at the inlet."""
    k = 1.5 * (0.01 * spec.speed) ** 2
    omega = k / spec.viscosity  # nut / nu = 1
    out = {}
    for name, dims, value, wall in (("k", "[0 2 -2 0 0 0 0]", k, "kqRWallFunction"),
                                    ("omega", "[0 0 -1 0 0 0 0]", omega, "omegaWallFunction")):
        out[name] = _field("volScalarField", name, dims, f"uniform {_g(value)}", [
            _patch("inlet", ("type", "fixedValue"), ("value", "$internalField")),
            _patch("outlet", ("type", "inletOutlet"), ("inletValue", "$internalField"),
                   ("value", "$internalField")),
            _patch("sides", ("type", "slip")),
            _patch(spec.patch, ("type", wall), ("value", "$internalField")),
        ])
    out["nut"] = _field("volScalarField", "nut", "[0 2 -1 0 0 0 0]", "uniform 0", [
        _patch('"(inlet|outlet)"', ("type", "calculated"), ("value", "uniform 0")),
        _patch("sides", ("type", "slip")),
        _patch(spec.patch, ("type", "nutkWallFunction"), ("value", "uniform 0")),
    ])
    return out


def _transport(spec: CaseSpec) -> str:
    return (
        _header("dictionary", "transportProperties", "constant")
        + "transportModel  Newtonian;\n\n"
        f"nu              {_g(spec.viscosity)};\n" + _FOOTER
    )


def _turbulence_properties(spec: CaseSpec) -> str:
    if spec.turbulence == "laminar":
        body = "simulationType  laminar;\n"
    else:
        body = ("simulationType  RAS;\n\nRAS\n{\n    RASModel        kOmegaSST;\n"
                "    turbulence      on;\n    printCoeffs     on;\n}\n")
    return _header("dictionary", "turbulenceProperties", "constant") + body + _FOOTER


def _dynamic_mesh(spec: CaseSpec) -> str:
    d = spec.diffusivity
    arg = f" ({spec.patch})" if "inverseDistance" in d else ""
    return (
        _header("dictionary", "dynamicMeshDict", "constant")
        + "dynamicFvMesh   dynamicMotionSolverFvMesh;\n\n"
        'motionSolverLibs ("libfvMotionSolvers.so");\n\n'
        "motionSolver    displacementLaplacian;\n\n"
        "displacementLaplacianCoeffs\n{\n"
        "    // Cells near the body move almost rigidly with it; the far ones absorb\n"
        "    // the deformation.\n"
        f"    diffusivity     {d}{arg};\n}}\n" + _FOOTER
    )


def _control(spec: CaseSpec, lay: CaseLayout) -> str:
    write_every = spec.write_every or max(1, lay.frames // 10)
    lift = _unit(spec.lift_axis)
    drag = _unit(spec.flow_axis, spec.flow_sign)
    pitch = _unit(3 - spec.flow_axis - spec.lift_axis)
    area = wetted_area(spec.V, spec.F)
    return (
        _header("dictionary", "controlDict", "system")
        + "application     pimpleFoam;\n\nstartFrom       startTime;\nstartTime       0;\n"
        f"stopAt          endTime;\nendTime         {time_name(lay.end_time)};\n\n"
        f"// {lay.steps_per_sample} steps per boundary-data sample ({_g(lay.sample_dt)} s)\n"
        f"deltaT          {_g(lay.delta_t)};\n\n"
        f"writeControl    timeStep;\nwriteInterval   {lay.steps_per_sample * write_every};\n"
        "purgeWrite      0;\nwriteFormat     ascii;\nwritePrecision  12;\n"
        "writeCompression on;\ntimeFormat      general;\n"
        f"timePrecision   {SOLVER_TIME_DIGITS};\nrunTimeModifiable false;\nadjustTimeStep  no;\n\n"
        "// `./Allrun mesh-motion` writes about 40 times a cycle to the last sample:\n"
        "// its copy of this folder holds that override.\n"
        '#includeIfPresent "controlDict.meshMotion"\n\n'
        "functions\n{\n"
        "    forces\n    {\n        type            forces;\n"
        '        libs            ("libforces.so");\n'
        "        writeControl    timeStep;\n        writeInterval   1;\n"
        f"        patches         ({spec.patch});\n"
        "        rho             rhoInf;\n"
        f"        rhoInf          {_g(spec.density)};\n"
        f"        CofR            {_vec(spec.centre)};\n    }}\n\n"
        "    forceCoeffs\n    {\n        type            forceCoeffs;\n"
        '        libs            ("libforces.so");\n'
        "        writeControl    timeStep;\n        writeInterval   1;\n"
        f"        patches         ({spec.patch});\n"
        "        rho             rhoInf;\n"
        f"        rhoInf          {_g(spec.density)};\n"
        f"        CofR            {_vec(spec.centre)};\n"
        f"        liftDir         {lift};\n        dragDir         {drag};\n"
        f"        pitchAxis       {pitch};\n"
        f"        magUInf         {_g(spec.speed)};\n"
        f"        lRef            {_g(spec.length)};\n"
        f"        // wetted area of the prone body, m^2\n        Aref            {_g(area)};\n"
        "    }\n\n"
        "    courant\n    {\n        type            CourantNo;\n"
        '        libs            ("libfieldFunctionObjects.so");\n'
        "        writeControl    writeTime;\n    }\n"
        "}\n" + _FOOTER
    )


def _schemes(spec: CaseSpec) -> str:
    turb = ("    div(phi,k)      bounded Gauss limitedLinear 1;\n"
            "    div(phi,omega)  bounded Gauss limitedLinear 1;\n"
            if spec.turbulence != "laminar" else "")
    return (
        _header("dictionary", "fvSchemes", "system")
        + "ddtSchemes\n{\n    default         Euler;\n}\n\n"
        "gradSchemes\n{\n    default         Gauss linear;\n"
        "    grad(U)         cellLimited Gauss linear 1;\n}\n\n"
        "divSchemes\n{\n    default         none;\n"
        "    div(phi,U)      Gauss linearUpwind grad(U);\n" + turb +
        "    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}\n\n"
        "laplacianSchemes\n{\n    default         Gauss linear limited corrected 0.5;\n}\n\n"
        "interpolationSchemes\n{\n    default         linear;\n}\n\n"
        "snGradSchemes\n{\n    default         limited corrected 0.5;\n}\n\n"
        "wallDist\n{\n    method          meshWave;\n}\n" + _FOOTER
    )


def _solution(spec: CaseSpec) -> str:
    turb = ('    "(k|omega)(Final)?"\n    {\n        solver          smoothSolver;\n'
            "        smoother        symGaussSeidel;\n        tolerance       1e-8;\n"
            "        relTol          0;\n    }\n\n" if spec.turbulence != "laminar" else "")
    return (
        _header("dictionary", "fvSolution", "system") + "solvers\n{\n"
        "    p\n    {\n        solver          GAMG;\n        smoother        GaussSeidel;\n"
        "        tolerance       1e-7;\n        relTol          0.01;\n    }\n\n"
        "    pFinal\n    {\n        $p;\n        relTol          0;\n    }\n\n"
        '    "pcorr.*"\n    {\n        $p;\n        tolerance       1e-5;\n'
        "        relTol          0;\n    }\n\n"
        '    "U(Final)?"\n    {\n        solver          smoothSolver;\n'
        "        smoother        symGaussSeidel;\n        tolerance       1e-8;\n"
        "        relTol          0;\n    }\n\n" + turb +
        "    // Mesh motion.  The residual OpenFOAM normalises is dominated by the\n"
        "    // cells next to the body, where the inverse-distance diffusivity is\n"
        "    // largest: it falls below 1e-18 long before the far cells have moved\n"
        "    // (GAMG stops after 1 iteration 0.35 mm, PCG at 1e-20 1.9 mm from the\n"
        "    // solution on a 10 mm trout mesh; at 1e-24 3e-8 m).  So relTol 0 and a\n"
        "    // tolerance at the round-off floor: every step iterates (the log's\n"
        "    // 'No Iterations'; `undulate case --check` reports them).\n"
        '    "cellDisplacement.*"\n    {\n        solver          PCG;\n'
        "        preconditioner  DIC;\n        tolerance       1e-30;\n"
        "        relTol          0;\n        maxIter         1000;\n    }\n}\n\n"
        "PIMPLE\n{\n    momentumPredictor   yes;\n    correctPhi          yes;\n"
        "    moveMeshOuterCorrectors no;\n    nOuterCorrectors    1;\n"
        "    nCorrectors         2;\n    nNonOrthogonalCorrectors 1;\n"
        "    checkMeshCourantNo  yes;\n    pRefCell            0;\n"
        "    pRefValue           0;\n}\n\n"
        "relaxationFactors\n{\n    equations\n    {\n        \".*\"            1;\n    }\n}\n"
        + _FOOTER
    )


def _allrun(spec: CaseSpec, lay: CaseLayout) -> str:
    foam = " ".join(shlex.quote(a) for a in ("--patch", spec.patch, *spec.foam_args,
                                             "--overwrite"))
    n = spec.processors
    patch = shlex.quote(spec.patch)
    least = min_body_faces(spec)
    return f"""#!/bin/sh
# Flow around a swimming body with pimpleFoam, written by undulate.
#
#   ./Allrun              mesh, boundary data, {'decompose, ' if n > 1 else ''}solve
#   ./Allrun mesh-motion  mesh, boundary data, moveMesh only, checkMesh about
#                         40 times a cycle -> mesh_quality.csv
#
# Each step writes log.<step> and, when it succeeded, log.<step>.done.  A re-run
# skips what succeeded before and redoes every step from the first that did not
# (the mesh as a whole: snappyHexMesh refines constant/polyMesh in place); a step
# that runs forgets the success of every step after it, in both modes.  The
# first step that fails stops the script, naming its log, with its exit status.
# ./Allclean removes the logs, the records and what the steps wrote.
# OpenFOAM v1912 (ESI); the Debian package needs WM_PROJECT_DIR (set below when unset).
cd "${{0%/*}}" || exit 1
: "${{WM_PROJECT_DIR:=/usr/share/openfoam}}"
export WM_PROJECT_DIR
# The undulate that wrote this case (override: UNDULATE=/path/to/undulate ./Allrun).
if [ -z "$UNDULATE" ]; then
    UNDULATE={shlex.quote(spec.program)}
    [ -x "$UNDULATE" ] || UNDULATE=undulate
fi

# The steps in order: those both modes share, then each mode's own.
SHARED="blockMesh snappyHexMesh checkMesh.initial checkBody initialFields undulate"
MOTION="moveMesh checkMesh.motion"
SOLVE="{'decomposePar ' if n > 1 else ''}pimpleFoam"

# Forget the success of a step and of every step that depends on it, in either mode.
forgetFrom()
{{
    for chain in "$SHARED $MOTION" "$SHARED $SOLVE"; do
        forget=
        for s in $chain; do
            [ "$s" = "$1" ] && forget=yes
            [ -n "$forget" ] && rm -f "log.$s.done"
        done
    done
}}

redo=
runStep()
{{
    step=$1
    shift
    if [ -z "$redo" ] && [ -f "log.$step.done" ]; then
        echo "$step: done before (./Allclean to redo everything)"
        return 0
    fi
    redo=yes
    forgetFrom "$step"
    echo "Running $step"
    "$@" > "log.$step" 2>&1
    status=$?
    if [ "$status" -ne 0 ]; then
        echo "$step failed (exit status $status): see log.$step" >&2
        exit "$status"
    fi
    touch "log.$step.done" || exit 1
}}

# After meshing, the body patch {spec.patch} must hold at least {least} faces: half
# its wetted area over the body cell squared ({_g(spec.cell)} m).  snappyHexMesh
# drops the patch, or part of it, where it loses the body.
checkBody()
{{
    faces=$(awk -v p={patch} '
        $1 == p && NF == 1 {{ inside = 1; next }}
        inside && $1 == "nFaces" {{ sub(";", "", $2); print $2; exit }}
        inside && $1 == "}}" {{ exit }}' constant/polyMesh/boundary) || return 1
    if [ -z "$faces" ]; then
        echo "constant/polyMesh/boundary has no patch {spec.patch}: snappyHexMesh lost" \\
             "the body (see log.snappyHexMesh); write the case with a finer --cell"
        return 1
    fi
    echo "body patch {spec.patch}: $faces faces, at least {least} expected"
    if [ "$faces" -lt {least} ]; then
        echo "too few: snappyHexMesh lost part of the body (see log.snappyHexMesh);" \\
             "write the case with a finer --cell"
        return 1
    fi
}}

initialFields()
{{
    rm -rf 0 && cp -r 0.orig 0
}}

mode=${{1:-solve}}
case "$mode" in
    solve|mesh-motion) ;;
    *) echo "usage: ./Allrun [mesh-motion]" >&2; exit 2 ;;
esac

# 1. Mesh: background block, snapped onto the prone body; redone as a whole unless
#    all of it succeeded.
[ -f log.checkBody.done ] || rm -f log.blockMesh.done
runStep blockMesh blockMesh
runStep snappyHexMesh snappyHexMesh -overwrite
runStep checkMesh.initial checkMesh
runStep checkBody checkBody
runStep initialFields initialFields

# 2. The motion at the mesh's own body points: ramp from the prone surface,
#    then the periodic cycles (constant/boundaryData/{spec.patch}).
runStep undulate $UNDULATE foam --case . {foam}

if [ "$mode" = mesh-motion ]; then
    # In a sub-case meshMotion/ (sharing constant/), so that the solver's run
    # here starts clean.  moveMesh takes the solver's steps (the diffusivity is
    # evaluated on the moved mesh, so the mesh depends on the path: stepping
    # from sample to sample moved the 5 mm trout mesh up to 2 mm differently)
    # over all the boundary data and writes about 40 times a cycle.
    moveMeshSubcase()
    {{
        rm -rf meshMotion
        mkdir meshMotion && cp -r system 0 meshMotion/ && \\
            ln -s ../constant meshMotion/constant || return 1
        echo "writeInterval {_motion_write(lay)}; endTime {time_name(lay.last_sample)};" \\
            > meshMotion/system/controlDict.meshMotion || return 1
        (cd meshMotion && moveMesh -noFunctionObjects)
    }}
    checkMeshMotion()
    {{
        (cd meshMotion && checkMesh -noTopology -noZero)
    }}
    runStep moveMesh moveMeshSubcase
    runStep checkMesh.motion checkMeshMotion
    $UNDULATE case --check . > log.check 2>&1
    status=$?
    cat log.check
    exit $status
fi

{_solver_lines(n)}"""


def _motion_write(lay: CaseLayout) -> int:
    """Solver steps between the meshes ``./Allrun mesh-motion`` writes (about 40 a cycle)."""
    return lay.steps_per_sample * max(1, lay.frames // CHECKS_PER_CYCLE)


def _solver_lines(n: int) -> str:
    if n == 1:
        return "# 3. Solve.\nrunStep pimpleFoam pimpleFoam\n"
    return f"""# 3. Solve on {n} processes.  OpenFOAM v1912 reads the boundary data of the
#    processors from "../constant/boundaryData", relative to the working
#    directory, not to the case: the run starts inside processor0 so that
#    "../constant" is this case's constant/ for every process.
runStep decomposePar decomposePar -force
# Open MPI refuses to start as root (containers) unless told.
MPIRUN="mpirun --oversubscribe -np {n}"
if [ "$(id -u)" = 0 ]; then MPIRUN="$MPIRUN --allow-run-as-root"; fi
parallelSolve()
{{
    (cd processor0 && $MPIRUN pimpleFoam -parallel -case ..)
}}
runStep pimpleFoam parallelSolve
"""


def _allclean(spec: CaseSpec) -> str:
    return f"""#!/bin/sh
# Remove what ./Allrun and the solver wrote (logs and success records too); keep what
# undulate case wrote, so that `undulate case --overwrite` may replace the case.
cd "${{0%/*}}" || exit 1
rm -rf constant/polyMesh constant/boundaryData/{shlex.quote(spec.patch)} processor[0-9]* \\
    postProcessing 0 meshMotion dynamicCode constant/extendedFeatureEdgeMesh
rmdir constant/boundaryData 2>/dev/null
rm -f log.* mesh_quality.csv constant/triSurface/*.eMesh
# Time folders (numbers other than the initial 0.orig copy).
for d in [0-9]*; do
    case "$d" in
        *[!0-9.e+-]*) ;;
        *) [ -d "$d" ] && rm -rf "$d" ;;
    esac
done
exit 0
"""


def case_files(spec: CaseSpec) -> dict[str, bytes]:
    """Every file of the case as ``{relative path: content}`` (the STL excluded).

    Parameters
    ----------
    spec : CaseSpec

    Returns
    -------
    dict of str to bytes
        Paths relative to the case folder with POSIX separators.

    Raises
    ------
    ConfigError
        If the spec is invalid (:func:`case_layout`).
    """
    lay = case_layout(spec)
    files = {
        "system/blockMeshDict": block_mesh_dict(spec, lay),
        "system/snappyHexMeshDict": snappy_hex_mesh_dict(spec, lay),
        "system/meshQualityDict": mesh_quality_dict(),
        "system/decomposeParDict": _decompose(spec),
        "system/controlDict": _control(spec, lay),
        "system/fvSchemes": _schemes(spec),
        "system/fvSolution": _solution(spec),
        "constant/dynamicMeshDict": _dynamic_mesh(spec),
        "constant/transportProperties": _transport(spec),
        "constant/turbulenceProperties": _turbulence_properties(spec),
        "0.orig/U": _velocity(spec),
        "0.orig/p": _pressure(spec),
        f"0.orig/{FIELD_NAME}": _point_displacement(spec),
        "Allrun": _allrun(spec, lay),
        "Allclean": _allclean(spec),
    }
    if spec.turbulence != "laminar":
        files.update({f"0.orig/{k}": v for k, v in _turbulence_fields(spec).items()})
    return {k: v.encode("ascii") for k, v in files.items()}


#: Folders of a case that ``undulate case`` makes (claimed in its marker with its files).
CASE_FOLDERS = ("system", "constant", "constant/triSurface", "constant/boundaryData", "0.orig")


def case_claims(spec: CaseSpec, extra: Mapping[str, bytes] | None = None) -> list[str]:
    """The names a case writes: its files, the body STL, ``extra`` and its folders.

    Parameters
    ----------
    spec : CaseSpec
    extra : mapping of str to bytes
        Further files (relative path to content), e.g. ``undulate-case.json``.

    Returns
    -------
    list of str
        Relative POSIX paths, the claims of the case folder's marker
        (:mod:`undulate.outputs.folder`).
    """
    return [*CASE_FOLDERS, *case_files(spec), f"constant/triSurface/{spec.patch}.stl",
            *(extra or {})]


def write_case(case_dir: str | os.PathLike[str], spec: CaseSpec, stl: bytes, *,
               overwrite: bool = False, inputs=(), extra: Mapping[str, bytes] | None = None,
               command: str = "") -> list[Path]:
    """Write a complete case (:func:`case_files`, the body STL and ``extra``) into ``case_dir``.

    Parameters
    ----------
    case_dir : str or os.PathLike
        The case folder; created.  It is marked as undulate's
        (:mod:`undulate.outputs.folder`) and its names claimed before they are written.
    spec : CaseSpec
    stl : bytes
        The prone body surface as STL (written to ``constant/triSurface/<patch>.stl``).
    overwrite : bool
        Replace an earlier case of ``undulate case`` in the same folder (only one that
        holds nothing else: :func:`undulate.outputs.cfd.case_folder.check_case_folder`).
    inputs : iterable of path-like
        The inputs of the case, which must not lie in ``case_dir``.
    extra : mapping of str to bytes
        Further files, relative path to content (``undulate-case.json``).
    command : str
        The command line, recorded in the marker.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    OutputError
        If the folder may not be used (``check_case_folder``) or a file cannot be
        written; then everything this call wrote is removed again, and the folder too
        when it made it.
    ConfigError
        If the spec is invalid.
    """
    case = Path(case_dir)
    files = {**case_files(spec), f"constant/triSurface/{spec.patch}.stl": stl, **(extra or {})}
    check_case_folder(case, overwrite=overwrite, inputs=inputs)  # the fix named, if refused
    written = []
    with OutputFolder.open(case, overwrite=overwrite, inputs=inputs, command=command,
                           claims=case_claims(spec, extra)) as folder:
        try:
            for rel, data in files.items():
                path = case / rel
                _make_folders(case, path.parent)
                written.append(atomic_write_bytes(path, data))
            for script in ("Allrun", "Allclean"):
                (case / script).chmod(0o755)
        except OSError as exc:  # a folder or a mode outside undulate.atomic
            folder.remove_claimed()
            raise OutputError(f"{case}: cannot be written ({exc.strerror or exc}); nothing "
                              "of the case was kept") from None
        except BaseException:
            folder.remove_claimed()
            raise
    return written


def _make_folders(case: Path, folder: Path) -> None:
    """Make ``folder`` and its parents below ``case``; refuse a link or a file on the way."""
    parts = folder.relative_to(case).parts
    d = case
    for part in parts:
        d = d / part
        if d.is_symlink() or (d.exists() and not d.is_dir()):
            raise OutputError(f"{d}: is {'a symbolic link' if d.is_symlink() else 'a file'}, "
                              "not a folder; undulate does not write through it")
        if not d.exists():
            d.mkdir()
