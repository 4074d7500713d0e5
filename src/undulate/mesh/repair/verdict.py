"""The one integrity verdict of a static surface: the defects, their words and their fixes.

``undulate check``, ``undulate prepare`` and the loading of a body for a run all judge a
surface with :func:`surface_defects` and say what they found with the same sentences.
Each :class:`Defect` names the tools that actually remove it (``--repair`` for what
:func:`undulate.mesh.repair.repair.repair_surface` fixes, ``undulate prepare`` for everything
:mod:`undulate.mesh.repair.prepare` fixes), so an error suggests only a fix that works.

A surface is **CFD-clean** when it has none of these defects (METHODS §1): finite,
no degenerate or duplicate faces, closed, manifold, consistently and outward
oriented, one component, no self-intersecting face pairs.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from undulate.mesh.arrays import mesh_arrays
from undulate.mesh.integrity import (
    libigl_self_intersections,
    pairs_share_vertex,
    self_intersections,
)
from undulate.mesh.measures import face_cross, volume
from undulate.mesh.repair.near import WELD_TOLERANCE, nearly_coincident
from undulate.mesh.repair.repair import repair_surface
from undulate.mesh.topology import face_components, half_edge_counts, unique_rows

REPAIR = "--repair"
PREPARE = "undulate prepare"

# A face is degenerate when |(b − a) × (c − a)| <= DEGENERATE_SINE · (longest edge)²:
# the sine of its largest angle's supplement is at round-off level, whatever the scale.
DEGENERATE_SINE = 1e-12

# Kinds of defect, in the order they are reported.
KINDS = (
    "non-finite", "degenerate", "duplicate", "open", "non-manifold", "not orientable",
    "inconsistent", "inward", "components", "self-intersections",
)


@dataclass(frozen=True)
class Defect:
    """One class of defect found on a surface.

    Attributes
    ----------
    kind : str
        One of :data:`KINDS`.
    count : int
        How many faces, edges, components or face pairs have it.
    text : str
        The sentence every command prints, with the count and the first offender.
    fixed_by : tuple of str
        The tools that remove it: :data:`REPAIR` and/or :data:`PREPARE`, or none
        (the file must be exported again).
    """

    kind: str
    count: int
    text: str
    fixed_by: tuple[str, ...]

    def sentence(self) -> str:
        """The defect and its fix, e.g. ``"... ; fix: undulate prepare or --repair"``."""
        if not self.fixed_by:
            return f"{self.text}; fix the export"
        return f"{self.text}; fix: {' or '.join(self.fixed_by)}"


def degenerate_faces(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Mask (m,) of zero-area faces: a repeated vertex or collinear corners.

    Notes
    -----
    A face counts as zero-area when ``|(b − a) × (c − a)| <= DEGENERATE_SINE · ℓ²`` with ℓ
    its longest edge (scale-free), or when two of its indices are equal.
    """
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    cross = np.linalg.norm(face_cross(V, F), axis=1)
    longest = np.max(
        [np.einsum("ij,ij->i", d, d) for d in (b - a, c - b, a - c)], axis=0
    )
    repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    return repeated | (cross <= DEGENERATE_SINE * longest)


def surface_defects(
    V: np.ndarray, F: np.ndarray, *, components: bool = True, intersections: bool = True,
    known_intersections: tuple[int, int] | None = None,
) -> tuple[Defect, ...]:
    """Every defect that keeps ``(V, F)`` from being a CFD-clean closed outward surface.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    components : bool
        Count more than one connected component as a defect (a body is one piece).
    intersections : bool
        Look for self-intersecting face pairs (libigl's exact predicates; the costliest
        check, about 0.3 s per 30,000 faces).
    known_intersections : (int, int), optional
        :func:`count_self_intersections` of this surface, when the caller has it already.

    Returns
    -------
    tuple of Defect
        In :data:`KINDS` order; empty for a CFD-clean surface.
    """
    V, F = mesh_arrays(V, F)
    if F.shape[0] == 0:
        return (Defect("open", 0, "the mesh has no faces", ()),)
    bad_v = ~np.isfinite(V).all(axis=1)
    if bad_v.any():  # nothing geometric can be judged on NaN coordinates
        return (Defect(
            "non-finite", int(bad_v.sum()),
            f"{int(bad_v.sum())} vertices have non-finite coordinates (first: vertex "
            f"{int(np.flatnonzero(bad_v)[0])})", (),
        ),)
    out = []
    deg = degenerate_faces(V, F)
    if deg.any():
        repeated = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
        by = (PREPARE, REPAIR) if not (deg & ~repeated).any() else (PREPARE,)
        out.append(Defect(
            "degenerate", int(deg.sum()),
            f"{int(deg.sum())} degenerate (zero-area) faces (first: triangle "
            f"{int(np.flatnonzero(deg)[0])})", by,
        ))
    _, first, _, counts = unique_rows(np.sort(F, axis=1))
    n_dup = int((counts - 1).sum())
    if n_dup:
        k = int(first[np.flatnonzero(counts > 1)[0]])
        out.append(Defect(
            "duplicate", n_dup,
            f"{n_dup} duplicate faces (same three vertices as another; first: triangle {k})",
            (PREPARE, REPAIR),
        ))
    edges, uses, same = half_edge_counts(F)
    n_open, n_nm, n_same = int((uses == 1).sum()), int((uses > 2).sum()), int((same > 0).sum())
    if n_open:
        e = edges[np.flatnonzero(uses == 1)[0]]
        near, dist = (nearly_coincident(V, edges[uses == 1].ravel())
                      if np.isfinite(V).all() else ((), ()))
        text = f"open surface: {n_open} boundary edges (first: vertices {e[0]}-{e[1]})"
        if len(near):
            text = (f"open surface: {n_open} boundary edges whose ends have nearly coincident "
                    f"copies (first: vertices {near[0][0]} and {near[0][1]}, {dist[0]:.3g} "
                    "apart): the seam was written twice; weld vertices closer than "
                    f"{WELD_TOLERANCE:g} of the size (merge by distance) rather than closing holes")
        out.append(Defect("open", n_open, text, (PREPARE,)))
    if n_nm:
        e = edges[np.flatnonzero(uses > 2)[0]]
        out.append(Defect(
            "non-manifold", n_nm,
            f"{n_nm} non-manifold edges shared by more than two faces (first: vertices "
            f"{e[0]}-{e[1]})", (PREPARE,),
        ))
    if n_same:
        e = edges[np.flatnonzero(same > 0)[0]]
        orientable = not any("not orientable" in note for note in repair_surface(V, F)[2])
        if orientable:
            out.append(Defect(
                "inconsistent", n_same,
                f"inconsistent orientation: {n_same} edges traversed twice in the same "
                f"direction (first: vertices {e[0]}-{e[1]})", (PREPARE, REPAIR),
            ))
        else:
            out.append(Defect(
                "not orientable", n_same,
                f"not orientable: no winding makes its {n_same} edges traversed twice in the "
                f"same direction (first: vertices {e[0]}-{e[1]}) consistent", (PREPARE,),
            ))
    if not (n_open or n_nm or n_same):
        vol = volume(V - V[F[0, 0]], F)
        if vol < 0:
            out.append(Defect(
                "inward", 1,
                f"inward orientation: the enclosed volume is negative ({vol:.6g})",
                (PREPARE, REPAIR),
            ))
    if components:
        n, labels = face_components(F)
        if n > 1:
            sizes = np.bincount(labels)
            out.append(Defect(
                "components", n,
                f"{n} separate components (largest {int(sizes.max())} faces, the others "
                f"{int(len(F) - sizes.max())} faces in all)", (PREPARE,),
            ))
    if intersections:
        n_x, n_adj = known_intersections or count_self_intersections(V, F)
        if n_x:
            extra = f", {n_adj} of them between faces sharing a vertex" if n_adj else ""
            out.append(Defect(
                "self-intersections", n_x, f"{n_x} self-intersecting face pairs{extra}",
                (PREPARE,),
            ))
    return tuple(out)


def count_self_intersections(V: np.ndarray, F: np.ndarray) -> tuple[int, int]:
    """Intersecting face pairs of a surface, and how many of them share a vertex.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    count : int
        Face pairs that intersect other than along a shared edge or at a shared vertex:
        the pair set of ``igl.predicates.find_self_intersections`` (exact predicates),
        found by :func:`undulate.mesh.intersect.pairs.self_intersections` (libigl
        itself when a coordinate is not finite).
    adjacent : int
        Of these, the pairs that share a vertex and also cross elsewhere.
    """
    pairs = intersecting_pairs(V, F)
    n = len(pairs)
    return n, int(pairs_share_vertex(np.asarray(F), pairs).sum()) if n else 0


def intersecting_pairs(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """The face pairs :func:`count_self_intersections` counts, shape (count, 2)."""
    count = self_intersections if np.isfinite(V).all() else libigl_self_intersections
    return count(V, F, include_adjacent=True)[1]


def is_clean(defects) -> bool:
    """True when a defect list (of :func:`surface_defects`) is empty: CFD-clean."""
    return len(defects) == 0


def defect_message(defects, *, path: str | os.PathLike | None = None) -> str:
    """One line naming the file, every defect and the fixes that remove them.

    Parameters
    ----------
    defects : sequence of Defect
        From :func:`surface_defects`.
    path : str or path-like, optional
        The file the surface came from.

    Returns
    -------
    str
        ``"FILE: defect; defect; run undulate prepare FILE --out FIXED.stl and use
        FIXED.stl"`` -- the advice names ``--repair`` when it fixes every defect,
        ``undulate prepare`` when that does, and says which defects neither fixes.
    """
    where = f"{path}" if path is not None else "mesh"
    parts = [d.text for d in defects]
    if not defects:
        return f"{where}: no defects"
    fixes = [set(d.fixed_by) for d in defects]
    if all(REPAIR in f for f in fixes):
        advice = "use --repair (or undulate prepare)"
    elif all(PREPARE in f for f in fixes):
        target = where if path is not None else "MESH"
        advice = f"run undulate prepare {target} --out FIXED.stl and use FIXED.stl"
    else:
        stuck = [d.kind for d in defects if not d.fixed_by]
        advice = f"fix the export ({', '.join(stuck)} cannot be repaired here)"
    return f"{where}: " + "; ".join(parts) + f"; {advice}"
