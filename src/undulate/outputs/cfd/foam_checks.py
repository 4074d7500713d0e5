"""Checks ``undulate foam`` makes before it writes anything into a user's OpenFOAM case.

The case folder is the user's: its mesh is an input.  undulate writes only
``constant/boundaryData/<patch>/`` (a folder it marks as its own, see
:mod:`undulate.outputs.folder`, so that ``--overwrite`` removes exactly the time
folders an earlier run wrote and no stale time is left among the new ones),
``<t0>/pointDisplacement``, ``constant/dynamicMeshDict`` and missing ``system`` files.
Everything that can refuse is checked first, so a refused run writes nothing.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from undulate.errors import OutputError

__all__ = ["BOUNDARY_CLAIMS", "PATCH_NAME", "check_patch_name", "check_template_free",
           "patch_distance"]

#: A patch name undulate writes under: an OpenFOAM word that is also a plain folder name
#: (no ``/``, no leading dot, so neither ``.`` nor ``..``).
PATCH_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.:+\-]*")
#: What a run claims in ``constant/boundaryData/<patch>/``: the points and time folders.
BOUNDARY_CLAIMS = ("points", "[0-9]*", "[0-9]*/pointDisplacement")


def check_patch_name(patch: str) -> str:
    """Refuse a patch name that is not a plain folder name (path traversal, hidden names).

    Parameters
    ----------
    patch : str
        The ``--patch`` value.

    Returns
    -------
    str
        ``patch``.

    Raises
    ------
    OutputError
        For ``..``, ``.``, a name with ``/``, a leading dot or other characters.
    """
    if not isinstance(patch, str) or not PATCH_NAME.fullmatch(patch):
        raise OutputError(
            f"patch name {patch!r} is not a plain OpenFOAM word (letters, digits, _ . : + -, "
            "not starting with a dot); undulate writes constant/boundaryData/<patch>, so the "
            "name must be a plain folder name"
        )
    return patch


def check_template_free(case: str | Path, first_time: str, *, overwrite: bool) -> None:
    """Refuse, before writing, when the case template files exist and ``overwrite`` is off.

    Parameters
    ----------
    case : str or Path
        The case folder.
    first_time : str
        The name of the first time folder (``"0"``).
    overwrite : bool
        ``--overwrite``.

    Raises
    ------
    OutputError
        Naming the first existing file and the option.
    """
    if overwrite:
        return
    for p in (Path(case) / first_time / "pointDisplacement",
              Path(case) / "constant" / "dynamicMeshDict"):
        if p.exists():
            raise OutputError(f"{p}: exists (from an earlier run?); pass --overwrite to "
                              "replace it")


def patch_distance(P: np.ndarray, V: np.ndarray) -> tuple[float, float]:
    """Distance from the body's bounding box to the farthest patch point, and the body length.

    Parameters
    ----------
    P : ndarray, shape (p, 3)
        Patch points in the body frame (m).
    V : ndarray, shape (n, 3)
        Body vertices in the body frame (m).

    Returns
    -------
    distance : float
        ``max_i dist(P_i, box(V))`` in metres (0 when every point is inside the box).
    length : float
        The body's extent along its axis (x), in metres.
    """
    lo, hi = V.min(axis=0), V.max(axis=0)
    gap = np.maximum(np.maximum(lo - P, P - hi), 0.0)
    return float(np.sqrt((gap**2).sum(axis=1)).max()), float(hi[0] - lo[0])
