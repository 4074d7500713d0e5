"""Loading the closed surface of one body for a run: read, repaired if asked, judged.

:func:`check_surface` raises on the defects of the one verdict
(:mod:`undulate.mesh.repair.verdict`); :func:`load_body_mesh` reads a file
(:func:`undulate.mesh.io.read.load_mesh`) and checks it so for a run, after the safe
repairs of ``--repair`` (:func:`undulate.mesh.repair.repair.repair_surface`) if asked.
"""

from __future__ import annotations

import os

import numpy as np

from undulate.errors import MeshDefectError
from undulate.mesh.io.read import load_mesh
from undulate.mesh.repair import verdict
from undulate.mesh.repair.repair import repair_surface


def surface_defects(V: np.ndarray, F: np.ndarray) -> list[str]:
    """The surface part of the one verdict (:func:`undulate.mesh.repair.verdict.surface_defects`).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    list of str
        One sentence per defect class with its count, the first offender and its fix;
        empty for a clean surface.  Components and self-intersections are not judged
        here (the verdict judges them when asked).
    """
    found = verdict.surface_defects(V, F, components=False, intersections=False)
    return [d.sentence() for d in found]


def check_surface(V: np.ndarray, F: np.ndarray, *, path: str | os.PathLike | None = None,
                  intersections: bool = True) -> None:
    """Raise unless ``(V, F)`` is CFD-clean by the one verdict (components and crossings too).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    path : str or path-like, optional
        File the mesh came from, named in the message.
    intersections : bool
        Judge self-intersections too (a run does not: it counts the input's own
        apart from those its motion adds, METHODS §1).

    Raises
    ------
    MeshDefectError
        Listing every defect of :func:`undulate.mesh.repair.verdict.surface_defects`, with the
        fix that removes them (``--repair`` or ``undulate prepare``) only when it does.
    """
    found = verdict.surface_defects(V, F, intersections=intersections)
    if found:
        raise MeshDefectError(verdict.defect_message(found, path=path))


def load_body_mesh(
    path: str | os.PathLike, *, repair: bool = False, notes: list | None = None,
    intersections: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Read the closed surface of one body: :func:`load_mesh`, :func:`check_surface`, one piece.

    Parameters
    ----------
    path : str or os.PathLike
        Mesh file, any format of :func:`load_mesh`.
    repair : bool
        Fix what can be fixed safely first (:func:`repair_surface`: duplicate and
        repeated-vertex faces, orientation) and append what was changed to ``notes``.
    notes : list, optional
        Receives the repair notes, prefixed with the file name.
    intersections : bool
        Refuse a surface that intersects itself (default); a run passes False and
        reports the input's own self-intersections apart from its motion's.

    Returns
    -------
    V : ndarray, shape (n, 3)
        Vertices in the file's coordinates.
    F : ndarray of int64, shape (m, 3)
        Faces in the file's triangle order.

    Raises
    ------
    MeshReadError
        The file cannot be read.
    MeshDefectError
        The surface is not CFD-clean by the one verdict
        (:func:`undulate.mesh.repair.verdict.surface_defects`: finite, no degenerate or
        duplicate faces, closed, manifold, outward, one piece, no self-intersections);
        the message suggests ``--repair`` or ``undulate prepare`` only for what they fix.
    """
    V, F = load_mesh(path)
    if repair:
        V, F, changed = repair_surface(V, F)
        if notes is not None:
            notes.extend(f"{path}: repaired: {note}" for note in changed)
    check_surface(V, F, path=path, intersections=intersections)
    return V, F
