"""The folder of a flow case: what ``undulate case --overwrite`` may replace in it.

A case folder follows the rule of every folder undulate writes
(:mod:`undulate.outputs.folder`): a marker lists what ``undulate case`` wrote, and
``--overwrite`` replaces a folder only when the marker covers everything in it.  Once
``./Allrun`` has run, the case also holds the mesh, the logs, the boundary data and the
solver's results, which ``undulate case`` did not write and will not delete: the
refusal then names them and the fix, the case's own ``./Allclean``, which removes
exactly those (:data:`RUN_OUTPUTS` and the time folders).
"""

from __future__ import annotations

import json
import math
import os
import re
from pathlib import Path

from undulate.errors import OutputError
from undulate.outputs.folder import MARKER, check_output_folder, covered, entries

__all__ = ["RUN_OUTPUTS", "check_case_folder", "run_outputs"]

#: What ``./Allrun`` and OpenFOAM write into a case (patterns; ``*`` matches across ``/``),
#: besides the time folders: ``--overwrite`` refuses a case holding any of them.
RUN_OUTPUTS = ("log.*", "0", "0/*", "constant/polyMesh", "constant/polyMesh/*",
               "constant/boundaryData/*", "constant/extendedFeatureEdgeMesh",
               "constant/extendedFeatureEdgeMesh/*", "constant/triSurface/*.eMesh*",
               "processor[0-9]*", "postProcessing", "postProcessing/*", "meshMotion",
               "meshMotion/*", "mesh_quality.csv", "dynamicCode", "dynamicCode/*")
_TIME_FOLDER = re.compile(r"[0-9][0-9.eE+-]*")


def run_outputs(case: str | os.PathLike[str]) -> list[str]:
    """What ``./Allrun`` and the solver left in a case written by ``undulate case``.

    Parameters
    ----------
    case : str or os.PathLike
        A folder with the marker of an earlier ``undulate case``.

    Returns
    -------
    list of str
        The outputs of the run found (paths relative to the case, the topmost of each,
        sorted), when they are all that the marker does not cover; empty when the folder
        holds no such output or also a file of another origin.
    """
    case = Path(case)
    try:
        claims = json.loads((case / MARKER).read_text(encoding="utf-8"))["claims"]
    except (OSError, ValueError, KeyError, TypeError):
        return []
    if not isinstance(claims, list) or not all(isinstance(c, str) for c in claims):
        return []
    found = set()
    try:
        listed = entries(case)
    except OSError:
        return []
    for rel, is_dir in listed:
        if covered(rel, claims) or (is_dir and any(c.startswith(rel + "/") for c in claims)):
            continue
        head = rel.split("/", 1)[0]
        if covered(rel, list(RUN_OUTPUTS)) or (_TIME_FOLDER.fullmatch(head)
                                                and _is_number(head)):
            found.add(rel)
        else:
            return []
    return sorted(r for r in found if not any(r.startswith(q + "/") for q in found))


def _is_number(name: str) -> bool:
    try:
        return math.isfinite(float(name))
    except ValueError:
        return False


def check_case_folder(case_dir: str | os.PathLike[str], *, overwrite: bool, inputs=()) -> str:
    """Decide, without touching anything, whether a case may be written into ``case_dir``.

    Parameters
    ----------
    case_dir : str or os.PathLike
        The case folder (``--out``).
    overwrite : bool
        ``--overwrite``: replace an earlier case of ``undulate case``.
    inputs : iterable of path-like
        The inputs (configuration, mesh, landmarks, parts, tables): never inside it.

    Returns
    -------
    str
        ``"create"``, ``"use"`` or ``"replace"``
        (:func:`undulate.outputs.folder.check_output_folder`).

    Raises
    ------
    OutputError
        By the rules of :mod:`undulate.outputs.folder`; and for an earlier case that
        ``./Allrun`` and the solver filled, with the fix: its ``./Allclean`` first (the
        solver's results are not undulate's to delete).
    """
    try:
        return check_output_folder(case_dir, overwrite=overwrite, inputs=inputs)
    except OutputError as exc:
        found = run_outputs(case_dir) if overwrite and " did not write " in str(exc) else []
        if not found:
            raise
        shown = ", ".join(found[:4]) + (f" (+{len(found) - 4})" if len(found) > 4 else "")
        raise OutputError(
            f"{case_dir}: holds what ./Allrun and the solver wrote ({shown}); --overwrite "
            f"replaces only the files undulate case wrote: run {Path(case_dir) / 'Allclean'} "
            "first (it removes the mesh, the logs and the results), or choose another --out"
        ) from None
