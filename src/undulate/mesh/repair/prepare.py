"""``undulate prepare``: from a mesh as found to one closed, clean body surface.

:func:`prepare` runs the steps below in order; each returns the surface and a
:class:`Step` saying what it found and what it changed, and leaves a surface that has
no defect of its kind exactly as it was (same ``V`` and ``F``), so a CFD-clean mesh
passes through unchanged.

1. :func:`weld` -- merge vertices closer than :data:`WELD_TOLERANCE` × the bounding-box
   diagonal (seams, float round-off of exporters).
2. :func:`drop_degenerate` -- faces with a repeated vertex and duplicate faces (a pair
   wound in opposite directions, an internal wall, goes in full); zero-area slivers
   are removed by edge swaps and collapses (MeshFix), which do not move the surface.
3. :func:`keep_body` -- the component with the largest enclosed volume; the others
   are listed with their sizes (``keep="all"`` refuses a mesh of several components
   instead, it never merges them).
4. :func:`close_holes` -- boundary loops, non-manifold edges and non-orientable strips
   (MeshFix cuts the last two open and closes every hole with a faired patch).
5. :func:`refine_coarse` then :func:`remove_self_intersections` -- a coarse mesh that
   intersects itself is first split at edge midpoints (the shape unchanged), so that
   MeshFix, which removes the intersecting triangles with a neighbourhood and fills the
   gaps until libigl's exact predicates find none, removes a small part of the surface
   rather than most of it (a 150-face toy fish lost 128 of its faces unrefined).  When
   that repair still changes the enclosed volume by more than :data:`RESURFACE_ABOVE`,
   the enclosed solid's boundary is meshed anew on a fine grid instead.
6. :func:`orient_outward` -- consistent winding and a positive enclosed volume.
   Then :func:`drop_slivers` -- near-degenerate needles and caps (which the repairs'
   refills can leave) collapsed or flipped, the surface moved at most
   :data:`~undulate.mesh.repair.slivers.SLIVER_TOLERANCE` of the length.
7. a caller's ``transform`` (orientation into the body frame, straightening); a body
   it straightened has its self-intersections and winding repaired again.
8. :func:`resample` -- about ``faces`` triangles (decimate, or refine at edge midpoints
   and decimate), reporting the volume change and the Hausdorff distance.

The result's :attr:`Prepared.defects` is :func:`undulate.mesh.repair.verdict.surface_defects`
of the output: empty means CFD-clean.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components
from scipy.spatial import cKDTree

from undulate.errors import MeshDefectError
from undulate.mesh.arrays import mesh_arrays
from undulate.mesh.measures import volume
from undulate.mesh.repair import repair
from undulate.mesh.repair.repair import repair_surface
from undulate.mesh.repair.slivers import SLIVER_QUALITY, SLIVER_TOLERANCE, remove_near_slivers
from undulate.mesh.repair.verdict import (
    Defect,
    count_self_intersections,
    degenerate_faces,
    intersecting_pairs,
    surface_defects,
)
from undulate.mesh.sampling import hausdorff
from undulate.mesh.topology import face_components, half_edge_counts, unique_rows
from undulate.vocabulary import PREPARE_KEEP

# Vertices closer than this fraction of the bounding-box diagonal are one vertex.  About
# 2 µm on a 2 m body: far below any feature a swimmer mesh resolves, far above the
# float32 round-off (6e-8 relative) that splits the seams of exported files.
WELD_TOLERANCE = 1e-6
KEEP = PREPARE_KEEP
LISTED_COMPONENTS = 8  # removed components named one by one; the rest summed up


@dataclass(frozen=True)
class Step:
    """What one preparation step found and did.

    Attributes
    ----------
    name : str
        The step, e.g. ``"weld"``, ``"keep body"``.
    changed : bool
        Whether the surface was changed.
    summary : str
        One sentence: what was found and what was done (or ``"nothing to do"``).
    details : tuple of str
        Further lines, e.g. the removed components with their sizes.
    """

    name: str
    changed: bool
    summary: str
    details: tuple[str, ...] = ()

    def lines(self) -> list[str]:
        """The report lines of this step: ``name: summary`` then the details, indented."""
        return [f"{self.name}: {self.summary}"] + [f"  {d}" for d in self.details]


@dataclass(frozen=True)
class Prepared:
    """A prepared surface and the record of how it was made.

    Attributes
    ----------
    V : ndarray of float64, shape (n, 3)
        Vertices.
    F : ndarray of int64, shape (m, 3)
        Faces, outward.
    steps : tuple of Step
        Every step in order, changed or not.
    defects : tuple of Defect
        :func:`~undulate.mesh.repair.verdict.surface_defects` of the result (empty: CFD-clean).
    volume_in : float or None
        Enclosed volume of the kept body as found (file units³), None when it was not a
        closed, consistently wound surface.
    volume_out : float
        Enclosed volume of the result.
    hausdorff : float
        Two-sided sampled Hausdorff distance between the kept body as found and the
        repaired surface, before ``transform`` and resampling (file units; 0 when the
        repairs moved nothing).  The resampling step reports its own distance.
    length : float
        Longest bounding-box extent of the kept body as found (file units), the scale of
        ``hausdorff``.
    changed : bool
        Whether any step changed the surface.
    """

    V: np.ndarray
    F: np.ndarray
    steps: tuple[Step, ...]
    defects: tuple[Defect, ...]
    volume_in: float | None
    volume_out: float
    hausdorff: float
    length: float
    changed: bool

    @property
    def clean(self) -> bool:
        """True when the result has no defect (CFD-clean, METHODS §1)."""
        return not self.defects


def _unchanged(name: str, V, F, what: str = "nothing to do") -> tuple[np.ndarray, np.ndarray, Step]:
    return V, F, Step(name, False, what)


def weld(V: np.ndarray, F: np.ndarray, *, tolerance: float = WELD_TOLERANCE
         ) -> tuple[np.ndarray, np.ndarray, Step]:
    """Merge vertices closer than ``tolerance`` × bounding-box diagonal; drop unused vertices.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    tolerance : float
        Merge distance as a fraction of the diagonal of the used vertices' bounding box.

    Returns
    -------
    V, F : ndarray
        Each group of vertices joined by chains of close pairs becomes its first vertex;
        vertices no face uses are removed; faces keep their order.  Unchanged arrays
        when no vertex is merged or unused.
    step : Step
    """
    V, F = mesh_arrays(V, F)
    used = np.zeros(len(V), dtype=bool)
    used[F.ravel()] = True
    Vu = V[used]
    diag = float(np.linalg.norm(Vu.max(axis=0) - Vu.min(axis=0))) if len(Vu) else 0.0
    pairs = cKDTree(V).query_pairs(tolerance * diag, output_type="ndarray") if diag > 0 \
        else np.empty((0, 2), dtype=np.int64)
    pairs = pairs[used[pairs[:, 0]] & used[pairs[:, 1]]] if len(pairs) else pairs
    n_unused = int((~used).sum())
    if len(pairs) == 0 and n_unused == 0:
        return _unchanged("weld", V, F, f"no two vertices within {tolerance:g} of the diagonal")
    n = len(V)
    G = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(n, n))
    _, label = connected_components(G, directed=False)
    first = np.full(label.max() + 1, n, dtype=np.int64)
    np.minimum.at(first, label, np.arange(n))  # the lowest-numbered vertex of each group
    rep = first[label]
    keep = used & (rep == np.arange(n))
    new = np.cumsum(keep) - 1
    merged = int((used & ~keep).sum())
    parts = []
    if merged:
        parts.append(f"merged {merged} vertices into their neighbours within "
                     f"{tolerance * diag:.3g} (file units)")
    if n_unused:
        parts.append(f"removed {n_unused} vertices no face uses")
    return V[keep], new[rep[F]], Step("weld", True, "; ".join(parts))


def drop_degenerate(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, Step]:
    """Remove faces with a repeated vertex, duplicate faces and zero-area slivers.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    V, F : ndarray
        Faces with a repeated vertex removed; of faces with the same three vertices and
        the same winding the first kept; a pair with opposite windings (an internal wall
        or a doubled sheet) removed in full; then remaining zero-area faces removed by
        MeshFix's edge swaps and collapses.
    step : Step
    """
    V, F = mesh_arrays(V, F)
    notes = []
    rep = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    if rep.any():
        notes.append(f"removed {int(rep.sum())} faces with a repeated vertex")
        F = F[~rep]
    if len(F):
        # Same vertex set: compare windings by the cyclic order starting at the smallest index.
        k = np.argmin(F, axis=1)
        cyc = np.stack([F[np.arange(len(F)), (k + j) % 3] for j in range(3)], axis=1)
        _, _, inv, counts = unique_rows(np.sort(F, axis=1))
        dup = counts[inv] > 1
        if dup.any():
            forward = cyc[:, 1] < cyc[:, 2]  # winding of the face relative to its sorted set
            n_set = len(counts)
            n_fwd = np.bincount(inv, weights=forward, minlength=n_set).astype(np.int64)
            n_bwd = counts - n_fwd
            # Opposite windings cancel pairwise; what is left of the majority keeps one face.
            keep_one = np.abs(n_fwd - n_bwd) > 0
            keep_fwd = n_fwd > n_bwd
            order = np.argsort(inv, kind="stable")
            firsts = np.zeros(len(F), dtype=bool)
            pick = forward == keep_fwd[inv]
            cand = order[pick[order]]
            _, first_idx = np.unique(inv[cand], return_index=True)
            firsts[cand[first_idx]] = True
            keep = ~dup | (firsts & keep_one[inv])
            n_cancel = int(2 * np.minimum(n_fwd, n_bwd)[counts > 1].sum())
            n_same = int((~keep).sum()) - n_cancel
            if n_same:
                notes.append(f"removed {n_same} duplicate faces")
            if n_cancel:
                notes.append(f"removed {n_cancel} faces in pairs wound against each other "
                             "(internal walls)")
            F = F[keep]
    deg = degenerate_faces(V, F) if len(F) else np.zeros(0, bool)
    if deg.any():
        before = int(deg.sum())
        V, F, ok = repair.remove_slivers(V, F)
        left = int(degenerate_faces(V, F).sum())
        notes.append(f"{before} zero-area faces removed by edge swaps and collapses (MeshFix)"
                     + (f", {left} left" if left else ""))
    if not notes:
        return _unchanged("degenerate faces", V, F, "no repeated-vertex, duplicate or "
                          "zero-area faces")
    return V, F, Step("degenerate faces", True, "; ".join(notes))


def drop_slivers(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, Step]:
    """Remove near-degenerate slivers (:mod:`undulate.mesh.repair.slivers`).

    Run after the repairs, which refill what they cut with faces of their own and may
    leave a needle or a cap there.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces of a closed surface.

    Returns
    -------
    V, F : ndarray
        Unchanged (the same objects) when no face is below the quality threshold.
    step : Step
    """
    V1, F1, removed, left = remove_near_slivers(V, F)
    if not removed:
        return _unchanged("slivers", V, F, f"no face of quality below {SLIVER_QUALITY}"
                          + (f" that could be removed ({left} left)" if left else ""))
    return V1, F1, Step("slivers", True, (
        f"{removed} faces of quality below {SLIVER_QUALITY} (needles, caps) removed by edge "
        f"collapses and flips, each moving the surface at most {SLIVER_TOLERANCE:g} of the "
        "length" + (f"; {left} left" if left else "")))


def component_volumes(V: np.ndarray, F: np.ndarray, labels: np.ndarray, n: int) -> np.ndarray:
    """|Enclosed volume| of each component, about its own centroid (n,).

    Exact for a closed, consistently wound component; for an open one it is the
    volume of the cone from the centroid over the surface, a fair measure of its size.
    """
    cen = np.zeros((n, 3))
    np.add.at(cen, labels, V[F].mean(axis=1))
    cen /= np.bincount(labels, minlength=n)[:, None]
    a = V[F[:, 0]] - cen[labels]
    b = V[F[:, 1]] - cen[labels]
    c = V[F[:, 2]] - cen[labels]
    six = np.einsum("ij,ij->i", a, np.cross(b, c))
    return np.abs(np.bincount(labels, weights=six, minlength=n)) / 6.0


def keep_body(V: np.ndarray, F: np.ndarray, *, keep: str = "body"
              ) -> tuple[np.ndarray, np.ndarray, Step]:
    """Keep the component with the largest enclosed volume; list the others.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    keep : {"body", "all"}
        ``"body"`` keeps the largest component; ``"all"`` keeps everything and raises
        when there is more than one component.

    Returns
    -------
    V, F : ndarray
        The kept component (faces in their order; unused vertices removed).
    step : Step
        The kept component's size and every removed one's (faces, volume).

    Raises
    ------
    MeshDefectError
        With ``keep="all"`` and several components (they are not merged).
    """
    if keep not in KEEP:
        raise ValueError(f"keep = {keep!r}: expected one of {', '.join(KEEP)}")
    V, F = mesh_arrays(V, F)
    n, labels = face_components(F)
    if n == 1:
        return _unchanged("keep body", V, F, "one component")
    vols = component_volumes(V, F, labels, n)
    faces = np.bincount(labels, minlength=n)
    if keep == "all":
        raise MeshDefectError(
            f"mesh: {n} separate components (faces: "
            f"{', '.join(str(int(f)) for f in np.sort(faces)[::-1][:LISTED_COMPONENTS])}"
            f"{', ...' if n > LISTED_COMPONENTS else ''}); --keep all does not merge them: "
            "use --keep body to keep the largest, or join them in a modelling tool"
        )
    body = int(np.argmax(vols))
    order = [int(k) for k in np.argsort(-vols) if k != body]
    details = [f"removed component of {int(faces[k])} faces, volume {vols[k]:.4g} "
               f"({vols[k] / vols[body]:.2%} of the body)" for k in order[:LISTED_COMPONENTS]]
    if len(order) > LISTED_COMPONENTS:
        rest = order[LISTED_COMPONENTS:]
        details.append(f"removed {len(rest)} more components of {int(faces[rest].sum())} faces, "
                       f"volume {vols[rest].sum():.4g} in all")
    Fk = F[labels == body]
    used = np.unique(Fk)
    remap = np.full(len(V), -1, dtype=np.int64)
    remap[used] = np.arange(len(used))
    return V[used], remap[Fk], Step(
        "keep body", True,
        f"kept the largest of {n} components ({int(faces[body])} faces, volume "
        f"{vols[body]:.6g}); removed {n - 1} ({int(len(F) - faces[body])} faces)",
        tuple(details),
    )


def _closed_consistent(F: np.ndarray) -> tuple[int, int, int]:
    _, uses, same = half_edge_counts(F)
    return int((uses == 1).sum()), int((uses > 2).sum()), int((same > 0).sum())


def close_holes(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, Step]:
    """Close holes; cut and re-close non-manifold edges and non-orientable strips (MeshFix).

    Returns
    -------
    V, F : ndarray
        A closed manifold surface (unchanged arrays when it already was one and its
        winding could be made consistent by flips alone).
    step : Step
    """
    n_open, n_nm, n_same = _closed_consistent(F)
    orientable = True
    if n_same and not (n_open or n_nm):
        orientable = not any("not orientable" in s for s in repair_surface(V, F)[2])
    if not (n_open or n_nm) and orientable:
        return _unchanged("close holes", V, F, "closed and manifold")
    found = []
    if n_open:
        found.append(f"{n_open} boundary edges")
    if n_nm:
        found.append(f"{n_nm} non-manifold edges")
    if not orientable:
        found.append("a non-orientable strip")
    m0 = len(F)
    V, F, holes = repair.fill_holes(V, F)
    left_open, left_nm, _ = _closed_consistent(F)
    left = ""
    if left_open or left_nm:
        left = f"; still {left_open} boundary and {left_nm} non-manifold edges"
    return V, F, Step(
        "close holes", True,
        f"{', '.join(found)}: filled {holes} hole{'' if holes == 1 else 's'} (MeshFix), "
        f"{len(F) - m0:+d} faces{left}",
    )


#: A self-intersecting mesh of fewer faces than this is refined at edge midpoints until it
#: has at least as many before its intersections are repaired: MeshFix removes each
#: intersecting triangle with its neighbours, which on a coarse mesh is much of the body.
REFINE_BELOW = 1000


def refine_coarse(V: np.ndarray, F: np.ndarray, *, below: int = REFINE_BELOW
                  ) -> tuple[np.ndarray, np.ndarray, Step]:
    """Split a coarse self-intersecting mesh at edge midpoints before its repair.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    below : int
        Meshes of fewer faces that intersect themselves are split 1 → 4 until they have
        at least this many (:data:`REFINE_BELOW`).

    Returns
    -------
    V, F : ndarray
        Unchanged arrays when the mesh has ``below`` faces or more or does not intersect
        itself; else the refined surface, the same polyhedron
        (:func:`undulate.mesh.repair.repair.subdivide`).
    step : Step
    """
    if len(F) >= below:
        return _unchanged("refine", V, F, f"{len(F)} faces: fine enough to repair")
    pairs, _ = count_self_intersections(V, F)
    if pairs == 0:
        return _unchanged("refine", V, F, "no self-intersections to repair")
    m0 = len(F)
    while len(F) < below:
        V, F = repair.subdivide(V, F)
    return V, F, Step(
        "refine", True,
        f"{m0} faces that intersect: split at edge midpoints to {len(F)} faces (the shape "
        "unchanged), so that repairing the intersections removes only their neighbourhood",
    )


#: MeshFix's local repair is kept when it changes the enclosed volume by at most this
#: fraction, or lies within it of the solid's (the surface of
#: :func:`undulate.mesh.repair.repair.resurface`); beyond it the resurfaced boundary is
#: written instead.  MeshFix cut 21 % of the 150-face toy fish's volume away (a Hausdorff
#: distance of 0.17 L) and 99-100 % of two crossing plates'; the resurfaced toy is within
#: 0.9 % of its volume.  The bound is several times the resurfacing's own error (about a
#: cell at every sharp edge: 0.9 % on the toy at L/200), so a repair that removes only a
#: neighbourhood, a few per cent at most (a sphere with its pole pushed through: 1.1 %),
#: is kept and the rest of its surface stays where it was (to MeshFix's round-off).
RESURFACE_ABOVE = 0.05
#: ... or when it cuts away more than this share of the outer surface
#: (:func:`undulate.mesh.repair.repair.lost_surface`; a thin part such as a whale's
#: flukes, which hardly changes the volume): the resurfaced body is kept when it loses
#: less than half as much.
RESURFACE_LOST = 0.02


def remove_self_intersections(V: np.ndarray, F: np.ndarray, *,
                              cells: int = repair.RESURFACE_CELLS
                              ) -> tuple[np.ndarray, np.ndarray, Step]:
    """Remove self-intersecting faces and refill (MeshFix), checked by libigl's predicates.

    MeshFix removes each intersecting triangle with a neighbourhood and refills the gap,
    which leaves the rest of the surface where it was (to MeshFix's round-off: 7e-7 of
    the radius on a sphere).  Where that changes the enclosed volume by more than
    :data:`RESURFACE_ABOVE`, cuts away more than :data:`RESURFACE_LOST` of the outer
    surface, or leaves crossings, the solid's boundary is meshed anew
    (:func:`undulate.mesh.repair.repair.resurface`) and kept when it is free of
    crossings and MeshFix's volume lies more than :data:`RESURFACE_ABOVE` from its own,
    or MeshFix cut the surface away and the resurfaced body loses less than half as
    much, or MeshFix left crossings; otherwise MeshFix's repair stays.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices of a closed surface.
    F : ndarray of int, shape (m, 3)
        Faces.
    cells : int
        The resurfacing grid's cells along the longest extent.

    Returns
    -------
    V, F : ndarray
        The surface; unchanged when libigl finds no intersecting pair.
    step : Step
    """
    pairs = intersecting_pairs(V, F)
    before = len(pairs)
    if before == 0:
        return _unchanged("self-intersections", V, F, "none")
    m0 = len(F)
    v_in = max(abs(volume(V - V.mean(axis=0), F)), 1e-300)
    V1, F1, _ = repair.remove_intersections(V, F)
    after, _ = count_self_intersections(V1, F1)
    v_fix = abs(volume(V1 - V.mean(axis=0), F1)) if len(F1) >= 4 else 0.0
    summary = (f"{before} intersecting face pairs: intersecting faces removed and refilled "
               f"(MeshFix), {len(F1) - m0:+d} faces")
    outer = repair.outer_surface(V, F, crossing=np.unique(pairs))
    lost_fix = repair.lost_share(outer, V1, F1) if len(F1) else 1.0
    if after == 0 and abs(v_fix / v_in - 1) <= RESURFACE_ABOVE and lost_fix <= RESURFACE_LOST:
        return V1, F1, Step("self-intersections", True, summary)
    V2, F2 = repair.resurface(V, F, cells=cells)
    left2, _ = count_self_intersections(V2, F2)
    v_solid = max(abs(volume(V2 - V.mean(axis=0), F2)), 1e-300)
    fix_off = abs(v_fix / v_solid - 1)
    lost_res = repair.lost_share(outer, V2, F2)
    cut = lost_fix > RESURFACE_LOST and lost_res < 0.5 * lost_fix
    if left2 == 0 and (after > 0 or fix_off > RESURFACE_ABOVE or cut):
        return V2, F2, Step(
            "self-intersections", True,
            f"{before} intersecting face pairs: MeshFix's local repair changed the volume "
            f"by {100 * (v_fix / v_in - 1):+.1f} %"
            f"{f' and left {after} pairs' if after else ''}"
            f"{f' and cut away {100 * lost_fix:.0f} % of the outer surface' if cut else ''}"
            f"; resurfaced instead (losing {100 * lost_res:.1f} %): the "
            f"boundary of the solid the surface encloses (winding number >= 1/2) on a grid "
            f"of L/{cells} (marching cubes), decimated to {len(F2)} faces "
            f"without new intersections, volume {100 * (v_solid / v_in - 1):+.2f} %",
        )
    left = f"; {after} left" if after else ""
    return V1, F1, Step("self-intersections", True, summary + left)


def orient_outward(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, Step]:
    """Make the winding consistent and the enclosed volume positive (flips only).

    Returns
    -------
    V, F : ndarray
        Unchanged arrays when the surface already was consistently outward.
    step : Step
    """
    _, F2, notes = repair_surface(V, F)
    notes = [s for s in notes if "repeated vertex" not in s and "duplicate" not in s]
    if np.array_equal(F2, F) or not notes:
        return _unchanged("orient outward", V, F, "already consistently outward")
    return V, F2, Step("orient outward", True, "; ".join(notes))


def resample(V: np.ndarray, F: np.ndarray, faces: int) -> tuple[np.ndarray, np.ndarray, Step]:
    """About ``faces`` triangles on the same shape, with the volume change and distance.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices of a closed outward surface.
    F : ndarray of int, shape (m, 3)
        Faces.
    faces : int
        Target number of triangles.

    Returns
    -------
    V, F : ndarray
        The resampled surface (:func:`undulate.mesh.repair.repair.resample`).
    step : Step
        Faces before and after, the volume change in % and the two one-sided sampled
        Hausdorff distances relative to the longest extent.
    """
    if faces == len(F):
        return _unchanged("resample", V, F, f"already {faces} faces")
    V1, F1 = repair.resample(V, F, faces)
    v0, v1 = volume(V - V.mean(axis=0), F), volume(V1 - V.mean(axis=0), F1)
    L = float(np.ptp(V, axis=0).max())
    h = hausdorff(V, F, V1, F1)
    how = "decimated" if faces < len(F) else "refined at edge midpoints, then decimated"
    return V1, F1, Step(
        "resample", True,
        f"{len(F)} -> {len(F1)} faces ({how}); volume {100 * (v1 / v0 - 1):+.4f} %, "
        f"Hausdorff distance {h.a_to_b / L:.2e} (input to output) and {h.b_to_a / L:.2e} "
        f"(output to input) of the length",
    )


# A repair that leaves less than this share of the surface's area has not repaired it.
MIN_KEPT = 0.5


def _area(V: np.ndarray, F: np.ndarray) -> float:
    return float(0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]),
                                      axis=1).sum())


def _enough_left(V: np.ndarray, F: np.ndarray, V0: np.ndarray, F0: np.ndarray, step: Step
                 ) -> None:
    """Refuse a library result that lost most of the surface (it could not repair it).

    Judged by area, not by faces: MeshFix refills the gaps it cuts with patches of its
    own density (the toy fish refined to 2,400 faces kept 73 % of its area in 47 % of
    the faces).
    """
    if len(F) < 4 or _area(V, F) < MIN_KEPT * _area(V0, F0):
        raise MeshDefectError(
            f"mesh: the step '{step.name}' could not repair the surface ({step.summary}) and "
            f"left {_area(V, F) / _area(V0, F0):.0%} of its area ({len(F)} of its {len(F0)} "
            "faces); repair it in a modelling tool (e.g. MeshLab or Blender's 3D-Print "
            "toolbox) and run prepare again"
        )


#: A straightened body's crossings are repaired when MeshFix's local repair leaves it
#: clean within this change of volume; a larger change means the straightening broke the
#: body (a tail folded through it), which is left for the caller to refuse.
STRAIGHTENED_REPAIR = 0.01


def _repaired_again(V: np.ndarray, F: np.ndarray, steps: list, when: str
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Self-intersections and winding repaired again after a step that moved vertices.

    Resampling can make faces cross that did not; they are removed as before.  So can
    straightening a body bent along its midline (an arched killer whale's straightened
    flippers: 6 pairs), but there only a local repair within :data:`STRAIGHTENED_REPAIR`
    of the volume is kept.  Each step is listed ``"<step> (<when>)"`` when it changed
    something.
    """
    V0, F0 = V, F
    for fn in (remove_self_intersections, orient_outward):
        if fn is remove_self_intersections and when == "after straightening":
            V, F, step = _local_repair(V, F)
        else:
            V, F, step = fn(V, F)
        _enough_left(V, F, V0, F0, step)
        if step.changed:
            steps.append(Step(f"{step.name} ({when})", True, step.summary))
    return V, F


def _local_repair(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, Step]:
    """MeshFix's local repair of crossings, kept only if clean within STRAIGHTENED_REPAIR."""
    pairs = intersecting_pairs(V, F)
    before = len(pairs)
    if before == 0:
        return _unchanged("self-intersections", V, F, "none")
    V1, F1, _ = repair.remove_intersections(V, F)
    if len(F1) < 4 or count_self_intersections(V1, F1)[0]:
        return _unchanged("self-intersections", V, F, f"{before} pairs left: not repaired")
    change = volume(V1 - V.mean(axis=0), F1) / volume(V - V.mean(axis=0), F) - 1.0
    if abs(change) > STRAIGHTENED_REPAIR:
        return _unchanged("self-intersections", V, F, f"{before} pairs left: repairing them "
                          f"changes the volume by {100 * change:+.2f} %")
    return V1, F1, Step("self-intersections", True,
                        f"{before} intersecting face pairs: intersecting faces removed and "
                        f"refilled (MeshFix), {len(F1) - len(F):+d} faces, volume "
                        f"{100 * change:+.3f} %")


Transform = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, list[Step]]]


def prepare(
    V: np.ndarray, F: np.ndarray, *, faces: int | None = None, keep: str = "body",
    transform: Transform | None = None, weld_tolerance: float = WELD_TOLERANCE,
) -> Prepared:
    """Turn a mesh as found into one clean closed outward body surface (module notes).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices as read.
    F : ndarray of int, shape (m, 3)
        Faces as read.
    faces : int, optional
        Resample to about this many triangles (default: keep the count).
    keep : {"body", "all"}
        Keep the largest component, or refuse several (:func:`keep_body`).
    transform : callable, optional
        ``transform(V, F) -> (V, F, steps)`` applied to the repaired surface before
        resampling: how the command line puts the body into its frame (axes, unit) and
        straightens it.  Its steps are recorded with the others.
    weld_tolerance : float
        See :func:`weld`.

    Returns
    -------
    Prepared
        The surface, the steps and the remaining defects.  Steps that found nothing
        leave ``V`` and ``F`` exactly as they were, so a CFD-clean surface (and no
        ``faces``, no ``transform``) comes back unchanged.

    Raises
    ------
    MeshDefectError
        With ``keep="all"`` and several components, or when a step leaves no faces.
    """
    if keep not in KEEP:
        raise ValueError(f"keep = {keep!r}: expected one of {', '.join(KEEP)}")
    V, F = mesh_arrays(V, F)
    if not np.isfinite(V[np.unique(F)]).all():
        raise MeshDefectError("mesh: vertices with non-finite coordinates; fix the export")
    steps = []
    for fn in (lambda v, f: weld(v, f, tolerance=weld_tolerance), drop_degenerate,
               lambda v, f: keep_body(v, f, keep=keep)):
        V, F, step = fn(V, F)
        steps.append(step)
        if len(F) == 0:
            raise MeshDefectError(f"mesh: no faces left after step '{step.name}'")
    V0, F0 = V, F  # the body as found: the reference of the distance and the volume
    n_open, n_nm, n_same = _closed_consistent(F0)
    vol_in = abs(volume(V0 - V0.mean(axis=0), F0)) if not (n_open or n_nm or n_same) else None
    for fn in (close_holes, refine_coarse, remove_self_intersections, orient_outward,
               drop_slivers):
        V_in, F_in = V, F
        V, F, step = fn(V, F)
        if step.changed or fn not in (refine_coarse, drop_slivers):  # listed when made
            steps.append(step)
        _enough_left(V, F, V_in, F_in, step)
    moved = not (V is V0 and F is F0)
    dist = hausdorff(V0, F0, V, F).distance if moved else 0.0
    if transform is not None:
        V, F, extra = transform(V, F)
        steps.extend(extra)
        if any(s.name == "straighten" and s.changed for s in extra):
            V, F = _repaired_again(V, F, steps, "after straightening")
    if faces is not None:
        V, F, step = resample(V, F, int(faces))
        steps.append(step)
        if step.changed:
            V, F = _repaired_again(V, F, steps, "after resampling")
    defects = surface_defects(V, F)
    closed = not any(_closed_consistent(F))
    vol_out = volume(V - V.mean(axis=0), F) if closed else float("nan")
    return Prepared(
        V=V, F=F, steps=tuple(steps), defects=defects, volume_in=vol_in, volume_out=vol_out,
        hausdorff=dist, length=float(np.ptp(V0[np.unique(F0)], axis=0).max()),
        changed=any(s.changed for s in steps),
    )
