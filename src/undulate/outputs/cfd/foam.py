"""OpenFOAM boundary data for a moving body patch, and the case template they drive.

A CFD case moves its body patch with a ``timeVaryingMappedFixedValue``
condition on ``pointDisplacement`` (METHODS §5).  That condition reads

- ``constant/boundaryData/<patch>/points``: the sample points, here the prone
  body points ``P0`` (n, 3) in metres;
- ``constant/boundaryData/<patch>/<time>/pointDisplacement``: the displacement
  ``D = P(t) - P0`` (n, 3) in metres at each sample time;

and maps them onto the patch points (``mapMethod nearest``: exact when the
sample points are the patch points) and linearly in time between the two
bracketing sample times.  Both files are written as bare lists
``N ( (x y z) ... )`` without a ``FoamFile`` header, the form the OpenFOAM v1912
reader of raw boundary data accepts.

The sample points can be taken from the CFD mesh itself
(:func:`undulate.outputs.cfd.foam_read.read_patch_points`).  :func:`write_case_template`
writes the dictionaries that switch a case to a displacement-Laplacian mesh motion
driven by that data.
"""

from __future__ import annotations

import contextlib
import math
import os
import stat
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_path, atomic_write_bytes
from undulate.errors import MeshDefectError, OutputError
from undulate.outputs.cfd.foam_checks import check_patch_name

__all__ = [
    "FIELD_NAME",
    "TIME_DIGITS",
    "check_case_path",
    "format_vector_list",
    "time_name",
    "write_boundary_points",
    "write_case_template",
    "write_point_displacement",
]

#: Name of the displacement field (and of its boundary-data files).
FIELD_NAME = "pointDisplacement"

#: Significant digits of a time folder name: enough for any practical time step,
#: few enough that ``0.1 + 0.2`` is named ``0.3``.
TIME_DIGITS = 12

_OTHER_PATCH_TYPES = ("fixedValue", "slip")
_DIFFUSIVITIES = ("inverseDistance", "uniform", "quadratic inverseDistance")

_BANNER = (
    "/*--------------------------------*- C++ -*----------------------------------*\\\n"
    "  written by undulate\n"
    "\\*---------------------------------------------------------------------------*/\n"
)


# ----------------------------------------------------------------------------- names


def time_name(t: float, *, digits: int = TIME_DIGITS) -> str:
    """Return the folder name of time ``t`` in the style OpenFOAM uses.

    Parameters
    ----------
    t : float
        Time in seconds; finite.
    digits : int, optional
        Maximum number of significant digits (default 12).

    Returns
    -------
    str
        The shortest positional decimal that rounds to ``t`` at ``digits``
        significant digits, without trailing zeros or point: ``0`` → ``"0"``,
        ``0.05`` → ``"0.05"``, ``0.1 + 0.2`` → ``"0.3"``, ``2.0`` → ``"2"``.
        OpenFOAM parses the name as a scalar and sorts the folders by value.

    Raises
    ------
    OutputError
        If ``t`` is not finite.
    """
    t = float(t)
    if not math.isfinite(t):
        raise OutputError(f"time {t!r} is not finite; boundary data need finite times")
    if t == 0.0:
        return "0"
    return np.format_float_positional(t, precision=digits, unique=True, fractional=False, trim="-")


# ---------------------------------------------------------------------------- writers


def check_case_path(case_dir: str | os.PathLike[str], rel: str | os.PathLike[str], *,
                    folder: bool = False) -> Path:
    """``case_dir / rel`` when undulate may write it: no link on the way, nothing but a file.

    Parameters
    ----------
    case_dir : str or os.PathLike
        The case folder (as the user gave it; it may itself be a link).
    rel : str or os.PathLike
        The path to be written, relative to the case.
    folder : bool
        ``rel`` is a folder undulate writes into (else a file it replaces).

    Returns
    -------
    Path
        ``case_dir / rel``.

    Raises
    ------
    OutputError
        If a part of ``rel`` is a symbolic link (undulate would write through it into
        another folder or file), a part on the way is not a folder, or the target exists
        and is not a regular file (a folder, a FIFO, a device) or not a folder.
    """
    path = Path(case_dir)
    parts = Path(rel).parts
    for i, part in enumerate(parts):
        path = path / part
        last = i == len(parts) - 1
        try:
            mode = os.lstat(path).st_mode
        except FileNotFoundError:
            break  # nothing below it exists yet
        except OSError as exc:
            raise OutputError(f"{path}: cannot be examined ({exc.strerror or exc}); check the "
                              "case folder") from None
        want_folder = folder or not last
        if stat.S_ISLNK(mode):
            raise OutputError(f"{path}: is a symbolic link to {os.readlink(path)!r}; undulate "
                              "does not write through a link: replace it by a real "
                              f"{'folder' if want_folder else 'file'} or remove it")
        if want_folder and not stat.S_ISDIR(mode):
            raise OutputError(f"{path}: is not a folder; undulate writes "
                              f"{Path(case_dir) / rel} there: move it away")
        if not want_folder and not stat.S_ISREG(mode):
            kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
            raise OutputError(f"{path}: is {kind}; undulate replaces only a regular file "
                              "there: move it away")
    return Path(case_dir) / rel


def write_boundary_points(case_dir: str | os.PathLike[str], patch: str, P: np.ndarray) -> Path:
    """Write the sample points ``constant/boundaryData/<patch>/points``.

    Parameters
    ----------
    case_dir : str or os.PathLike
        OpenFOAM case folder (it must exist; ``constant/boundaryData/<patch>``
        is created).
    patch : str
        Name of the moving patch.
    P : ndarray, shape (n, 3)
        Sample point coordinates in metres, normally the prone body points ``P0``
        or the patch points from :func:`read_patch_points`.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OutputError
        If ``P`` is not (n, 3) with n ≥ 1, the patch name is not a plain file
        name, or the file cannot be written.
    MeshDefectError
        If ``P`` holds NaN or infinite values.

    Notes
    -----
    The file is a bare OpenFOAM list, ``n``, then ``(``, one ``(x y z)`` per line,
    ``)``, with every value printed with 17 significant digits so that it reads
    back to the same float64 (METHODS §5).
    """
    P = _check_vectors(P, "boundary points")
    folder = _boundary_folder(case_dir, patch)
    check_case_path(case_dir, f"constant/boundaryData/{patch}/points")
    folder.mkdir(parents=True, exist_ok=True)
    return atomic_write_bytes(folder / "points", format_vector_list(P))


def write_point_displacement(
    case_dir: str | os.PathLike[str], patch: str, time: float, D: np.ndarray
) -> Path:
    """Write the displacement ``constant/boundaryData/<patch>/<time>/pointDisplacement``.

    Parameters
    ----------
    case_dir : str or os.PathLike
        OpenFOAM case folder (it must exist).
    patch : str
        Name of the moving patch.
    time : float
        Physical time in seconds; the folder is named by :func:`time_name`.
    D : ndarray, shape (n, 3)
        Displacement ``P(t) - P0`` in metres of each sample point, in the order
        of the ``points`` file.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    OutputError
        If ``D`` is not (n, 3), if its length differs from the ``points`` file
        already written for the patch, or if the file cannot be written.
    MeshDefectError
        If ``D`` holds NaN or infinite values.

    Notes
    -----
    Same bare-list format as :func:`write_boundary_points`.  No average value
    follows the list, so the boundary condition must use ``setAverage off``.
    """
    D = _check_vectors(D, "point displacement")
    folder = _boundary_folder(case_dir, patch)
    n_points = _count_of_points_file(folder / "points")
    if n_points is not None and n_points != len(D):
        raise OutputError(
            f"point displacement has {len(D)} rows but {str(folder / 'points')!r} holds "
            f"{n_points} points; write the displacement of exactly those points"
        )
    sub = folder / time_name(time)
    check_case_path(case_dir, f"constant/boundaryData/{patch}/{sub.name}/{FIELD_NAME}")
    sub.mkdir(parents=True, exist_ok=True)
    return atomic_write_bytes(sub / FIELD_NAME, format_vector_list(D))


def format_vector_list(X: np.ndarray) -> bytes:
    """Format an (n, 3) array as a bare OpenFOAM vector list.

    Parameters
    ----------
    X : ndarray, shape (n, 3)
        Finite float values.

    Returns
    -------
    bytes
        The count ``n`` on its own line, ``(``, one ``(x y z)`` line per row and
        ``)``, with ``%.17g`` values (exact round trip).
    """
    X = np.asarray(X, dtype=np.float64)
    n = len(X)
    # One C-level formatting pass over all 3n values; about 2 s for 10^6 points.
    body = ("(%.17g %.17g %.17g)\n" * n) % tuple(X.ravel().tolist())
    return f"{n}\n(\n{body})\n".encode("ascii")


# -------------------------------------------------------------------- case template


def write_case_template(
    case_dir: str | os.PathLike[str],
    patch: str,
    *,
    times: Sequence[float],
    other_patches: str = "fixedValue",
    diffusivity: str = "inverseDistance",
    system_files: bool = True,
    overwrite: bool = False,
) -> list[Path]:
    """Write the dictionaries that move ``patch`` by the boundary data.

    Parameters
    ----------
    case_dir : str or os.PathLike
        OpenFOAM case folder (created if missing).
    patch : str
        Name of the moving patch.
    times : sequence of float
        The sample times in seconds, increasing and evenly spaced (one cycle
        sampled at the frame times).  The first one names the initial-time folder,
        and ``system/controlDict`` steps through all of them.
    other_patches : {"fixedValue", "slip"}, optional
        Condition of every other patch: points fixed (``uniform (0 0 0)``,
        default) or sliding along their patch.  Constraint patches (empty,
        symmetry, cyclic, ...) get their own type via ``setConstraintTypes``.
    diffusivity : {"inverseDistance", "uniform", "quadratic inverseDistance"}, optional
        Mesh-motion diffusivity; ``inverseDistance`` (default) and its quadratic
        form are measured from ``patch`` so cells near the body move stiffly.
    system_files : bool, optional
        Also write ``system/controlDict``, ``fvSchemes`` and ``fvSolution`` with
        the entries ``moveMesh`` needs, each only where the file does not exist
        yet (a flow case keeps its own and must add the ``cellDisplacement``
        entries itself).  Default True.
    overwrite : bool, optional
        Replace an existing ``<t0>/pointDisplacement`` or
        ``constant/dynamicMeshDict`` (default False: refuse).

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    OutputError
        If an option is not one of its choices, the times are not increasing and
        evenly spaced, or a file exists and ``overwrite`` is False.

    Notes
    -----
    The boundary condition on ``patch`` is ``timeVaryingMappedFixedValue`` with
    ``mapMethod nearest``, ``offset (0 0 0)`` and ``setAverage off``; the motion
    solver is ``dynamicMotionSolverFvMesh`` with ``displacementLaplacian``
    (OpenFOAM v1912 dictionary syntax).
    """
    _check_patch_name(patch)
    if other_patches not in _OTHER_PATCH_TYPES:
        raise OutputError(f"other_patches={other_patches!r} is not one of {_OTHER_PATCH_TYPES}")
    if diffusivity not in _DIFFUSIVITIES:
        raise OutputError(f"diffusivity={diffusivity!r} is not one of {_DIFFUSIVITIES}")
    t = np.asarray(times, dtype=np.float64)
    if t.ndim != 1 or len(t) < 2 or not np.all(np.isfinite(t)):
        raise OutputError(f"times must be at least two finite values, got {list(t)!r}")
    dt = np.diff(t)
    step = float((t[-1] - t[0]) / (len(t) - 1))
    if step <= 0 or np.max(np.abs(dt - step)) > 1e-9 * max(abs(step), 1.0):
        raise OutputError(
            "times must be increasing and evenly spaced for the case template; "
            f"got steps from {dt.min()!r} to {dt.max()!r}"
        )

    case = Path(case_dir)
    t0 = time_name(t[0])
    files = {
        case / t0 / FIELD_NAME: _point_displacement_dict(patch, other_patches),
        case / "constant" / "dynamicMeshDict": _dynamic_mesh_dict(patch, diffusivity),
    }
    for path in files:
        check_case_path(case, path.relative_to(case))
        if path.exists() and not overwrite:
            raise OutputError(
                f"{str(path)!r} exists; remove it or pass overwrite=True to replace it"
            )
    if system_files:
        system = {
            case / "system" / "controlDict": _control_dict(t[0], t[-1], step),
            case / "system" / "fvSchemes": _FV_SCHEMES,
            case / "system" / "fvSolution": _FV_SOLUTION,
        }
        for p in system:
            check_case_path(case, p.relative_to(case))
        files.update({p: text for p, text in system.items() if not p.exists()})

    return _write_all(files)


def _write_all(files: dict[Path, str]) -> list[Path]:
    """Write every file or none: all to temporary siblings first, then each renamed.

    A failure while writing (a full disk) removes the temporary files and the folders
    made for them, so a case gets the whole template or nothing of it.
    """
    made = []
    try:
        with contextlib.ExitStack() as renames:
            for path, text in files.items():
                for parent in reversed(path.parents):
                    if not parent.exists():
                        parent.mkdir()
                        made.append(parent)
                tmp = renames.enter_context(atomic_path(path))
                try:
                    tmp.write_bytes(text.encode("ascii"))
                except OSError as exc:
                    raise OutputError(f"{path}: cannot be written ({exc.strerror or exc})") \
                        from exc
    except BaseException:
        for folder in reversed(made):
            with contextlib.suppress(OSError):
                folder.rmdir()
        raise
    return list(files)


def _header(cls: str, obj: str, location: str | None = None) -> str:
    loc = f'    location    "{location}";\n' if location else ""
    return (
        f"{_BANNER}FoamFile\n{{\n    version     2.0;\n    format      ascii;\n"
        f"    class       {cls};\n{loc}    object      {obj};\n}}\n\n"
    )


def _point_displacement_dict(patch: str, other: str) -> str:
    other_entry = (
        "        type            fixedValue;\n        value           uniform (0 0 0);\n"
        if other == "fixedValue"
        else "        type            slip;\n"
    )
    return (
        _header("pointVectorField", FIELD_NAME)
        + "dimensions      [0 1 0 0 0 0 0];\n\ninternalField   uniform (0 0 0);\n\n"
        "boundaryField\n{\n"
        '    ".*"\n    {\n' + other_entry + "    }\n\n"
        f"    {patch}\n    {{\n"
        "        type            timeVaryingMappedFixedValue;\n"
        "        mapMethod       nearest;\n"
        "        offset          (0 0 0);\n"
        "        setAverage      off;\n"
        "        value           uniform (0 0 0);\n"
        "    }\n\n"
        '    #includeEtc "caseDicts/setConstraintTypes"\n}\n'
    )


def _dynamic_mesh_dict(patch: str, diffusivity: str) -> str:
    return (
        _header("dictionary", "dynamicMeshDict", "constant")
        + "dynamicFvMesh   dynamicMotionSolverFvMesh;\n\n"
        'motionSolverLibs ("libfvMotionSolvers.so");\n\n'
        "motionSolver    displacementLaplacian;\n\n"
        "displacementLaplacianCoeffs\n{\n"
        f"    diffusivity     {diffusivity}{f' ({patch})' if 'inverse' in diffusivity else ''};\n"
        "}\n"
    )


def _control_dict(start: float, end: float, step: float) -> str:
    return (
        _header("dictionary", "controlDict", "system") + "application     moveMesh;\n\n"
        "startFrom       startTime;\n"
        f"startTime       {time_name(start)};\n"
        "stopAt          endTime;\n"
        f"endTime         {time_name(end)};\n"
        f"deltaT          {time_name(step)};\n\n"
        "writeControl    timeStep;\n"
        "writeInterval   1;\n"
        "purgeWrite      0;\n"
        "writeFormat     ascii;\n"
        "writePrecision  17;\n"
        "writeCompression off;\n"
        "timeFormat      general;\n"
        f"timePrecision   {TIME_DIGITS};\n"
        "runTimeModifiable false;\n"
    )


_FV_SCHEMES = (
    _header("dictionary", "fvSchemes", "system")
    + "ddtSchemes\n{\n    default         Euler;\n}\n\n"
    "gradSchemes\n{\n    default         Gauss linear;\n}\n\n"
    "divSchemes\n{\n    default         none;\n}\n\n"
    "laplacianSchemes\n{\n    default         Gauss linear corrected;\n}\n\n"
    "interpolationSchemes\n{\n    default         linear;\n}\n\n"
    "snGradSchemes\n{\n    default         corrected;\n}\n"
)

_FV_SOLUTION = (
    _header("dictionary", "fvSolution", "system") + "solvers\n{\n"
    '    "cellDisplacement.*"\n    {\n'
    "        solver          PCG;\n"
    "        preconditioner  DIC;\n"
    "        tolerance       1e-12;\n"
    "        relTol          0;\n"
    "        maxIter         2000;\n"
    "    }\n}\n"
)


# ---------------------------------------------------------------------------- checks


def _check_vectors(X: np.ndarray, what: str) -> np.ndarray:
    X = np.asarray(X)
    if X.ndim != 2 or X.shape[1] != 3 or X.shape[0] < 1:
        raise OutputError(f"{what} must be an (n, 3) array with n >= 1, got shape {X.shape}")
    X = X.astype(np.float64, copy=False)
    if not np.all(np.isfinite(X)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(X), axis=1))[0])
        raise MeshDefectError(f"{what} row {bad} is not finite ({X[bad].tolist()}); fix the motion")
    return X


def _check_patch_name(patch: str) -> None:
    check_patch_name(patch)  # a plain folder name: no "..", no "/", no leading dot


def _boundary_folder(case_dir: str | os.PathLike[str], patch: str) -> Path:
    _check_patch_name(patch)
    case = Path(case_dir)
    if not case.is_dir():
        raise OutputError(f"OpenFOAM case folder {str(case)!r} does not exist; create it first")
    return case / "constant" / "boundaryData" / patch


def _count_of_points_file(path: Path) -> int | None:
    """Return the list size on the first line of a bare points file, or None if absent."""
    if path.is_symlink() or (path.exists() and not path.is_file()):
        raise OutputError(f"{path}: is not a regular file; remove it and write the boundary "
                          "data again")
    try:
        with open(path, "rb") as fh:
            first = fh.readline().strip()
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise OutputError(f"cannot read {str(path)!r}: {exc}") from exc
    try:
        return int(first)
    except ValueError as exc:
        raise OutputError(
            f"{str(path)!r} does not start with a point count; rewrite it with "
            "write_boundary_points"
        ) from exc
