"""The mesh-repair libraries behind ``undulate prepare``, each behind one small function.

Chosen by trying them on public swimmer meshes (docs/prepare.md has the figures):

- **MeshFix** (``pymeshfix``) removes zero-area slivers by edge swaps and collapses
  (the hammerhead's 4 slivers go without moving a point), closes holes with a
  refined, faired patch (15× faster than MeshLab's hole filler at the same distance),
  re-orients non-orientable shells and removes self-intersections (the only one of
  the libraries tried that does; manifold3d's booleans keep them and refuse a
  non-orientable shell).
- **MeshLab** (``pymeshlab``) decimates by quadric edge collapse with normal and
  topology checks; ``fast-simplification`` is faster but left a non-manifold,
  self-intersecting SMPL body at 4,000 triangles and ruined subdivided meshes.
- **trimesh** subdivides at edge midpoints (the shape does not change at all).
- **libigl** samples the distance signed by the winding number and contours it by
  marching cubes (:func:`resurface`): the boundary of the solid a self-intersecting
  surface encloses, where MeshFix would cut crossing fins away.

Every function takes and returns plain ``V`` (n, 3) float64 and ``F`` (m, 3) int64
arrays; the libraries are imported inside them (heavy optional dependencies).

:func:`repair_surface` is the safe subset that ``--repair`` applies before a run (no
library, no vertex moves): repeated-vertex and duplicate faces removed, winding made
consistent and outward by flips.
"""

from __future__ import annotations

import numpy as np

from undulate.errors import MeshDefectError
from undulate.mesh.arrays import mesh_arrays
from undulate.mesh.topology import (
    edge_table,
    face_adjacency,
    face_components,
    face_pair_components,
    half_edge_counts,
    orientation_flips,
    unique_rows,
)

# MeshFix's iteration limits: its defaults for the combined clean-up (pymeshfix.MeshFix.clean).
MESHFIX_ITERATIONS = 10
MESHFIX_INNER_LOOPS = 3


def _arrays(V, F) -> tuple[np.ndarray, np.ndarray]:
    V = np.asarray(V, dtype=np.float64).reshape(-1, 3)
    return V, np.asarray(F, dtype=np.int64).reshape(-1, 3)


def _meshfix(V: np.ndarray, F: np.ndarray):
    try:
        import pymeshfix
    except ImportError as exc:  # pragma: no cover - a dependency of undulate
        raise MeshDefectError(
            "mesh repair needs the pymeshfix package: pip install pymeshfix"
        ) from exc
    m = pymeshfix.PyTMesh()
    m.set_quiet(1)
    m.load_array(np.ascontiguousarray(V, dtype=np.float64), np.ascontiguousarray(F, dtype=np.int32))
    return m


def remove_slivers(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Remove zero-area faces by edge swaps and collapses (MeshFix ``strong_degeneracy_removal``).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    V, F : ndarray
        The repaired surface (MeshFix renumbers vertices and faces).
    ok : bool
        MeshFix's own word that no degenerate face is left.
    """
    m = _meshfix(V, F)
    ok = bool(m.strong_degeneracy_removal(3))
    return (*_arrays(*m.return_arrays()), ok)


def fill_holes(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Close every boundary loop with a refined, faired patch (MeshFix ``fill_small_boundaries``).

    Loading into MeshFix also cuts non-manifold edges and non-orientable strips open
    (and turns them into holes it then fills).

    Returns
    -------
    V, F : ndarray
        The closed surface.
    holes : int
        Number of holes MeshFix filled.
    """
    m = _meshfix(V, F)
    holes = int(m.fill_small_boundaries(0, True))
    return (*_arrays(*m.return_arrays()), holes)


def remove_intersections(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, bool]:
    """Remove self-intersections and degenerate faces together (MeshFix ``clean``).

    MeshFix deletes the intersecting triangles with a small neighbourhood, fills the
    gaps and smooths them, and repeats until none is left or the iterations run out.

    Returns
    -------
    V, F : ndarray
        The surface.
    ok : bool
        MeshFix's own word that the surface came out free of intersections and
        degeneracies.
    """
    m = _meshfix(V, F)
    ok = bool(m.clean(MESHFIX_ITERATIONS, MESHFIX_INNER_LOOPS))
    return (*_arrays(*m.return_arrays()), ok)


#: The grid of :func:`resurface`: this many cells along the longest extent (L/200: about
#: 2 mm on a 0.4 m trout).  Marching cubes cuts every sharp edge and tip by up to a cell:
#: on the 150-face toy fish the volume came out -1.6 % at L/150, -0.8 % at L/200 and
#: -0.6 % at L/250, in 11, 22 and 44 s.
RESURFACE_CELLS = 200
#: :func:`resurface` decimates to at least this many faces (the toy fish at 5,000 and at
#: 20,000: the same volume to 0.04 %).
RESURFACE_FACES = 5000
#: :func:`resurface` samples at most this many grid points (a compact body's cells grow).
RESURFACE_SAMPLES = 4_000_000


def resurface(V: np.ndarray, F: np.ndarray, *, cells: int = RESURFACE_CELLS,
              faces: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    r"""The boundary of the solid a self-intersecting surface encloses, meshed anew.

    The solid is where the generalised winding number is at least 1/2; its boundary is
    the zero set of the distance to the surface signed by the winding number
    (negative inside),

    .. math:: s(p) = -\operatorname{sign}(w(p) - 1/2)\, \min_{q \in S} |p - q|,

    sampled on a regular grid of ``L / cells`` (libigl's ``signed_distance`` with the
    fast winding number), contoured by marching cubes (libigl) and decimated by quadric
    edge collapse (:func:`decimate`).  libigl's ``qslim``, which can refuse collapses
    that intersect, left 53 needles of quality below 0.02 on the toy fish at 5,000
    faces, MeshLab none and no intersection either; the caller checks the result for
    self-intersections.  Faces of the input that lie inside the solid (a fin pushed
    through a body) have ``s < 0`` on both sides and leave no contour.  The grid is
    offset from the bounding box by a fraction of a cell that no model coordinate
    shares, so no sample lies on a face (a zero sample gives zero-area triangles).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices of a closed surface that may intersect itself.
    F : ndarray of int, shape (m, 3)
        Faces.
    cells : int
        Grid cells along the longest extent (:data:`RESURFACE_CELLS`).
    faces : int, optional
        Faces of the result (default ``max(m, RESURFACE_FACES)``).

    Returns
    -------
    V, F : ndarray
        One closed surface: the largest component of the contour by enclosed volume
        (the others, when any, are specks of the sampling).
    """
    import igl  # heavy optional import

    V, F = _arrays(V, F)
    G, n, h = resurface_grid(V[np.unique(F)], cells)
    sign = igl.SignedDistanceType.SIGNED_DISTANCE_TYPE_FAST_WINDING_NUMBER
    s = igl.signed_distance(G, V, F, sign)[0]
    s = np.where(s == 0.0, 1e-9 * h, s)
    Vc, Fc, _ = igl.marching_cubes(s, G, int(n[0]), int(n[1]), int(n[2]), 0.0)
    Vc, Fc = _largest_solid(*_arrays(Vc, Fc))
    target = max(len(F), RESURFACE_FACES) if faces is None else int(faces)
    if len(Fc) > target:
        Vc, Fc = decimate(Vc, Fc, target)
    return Vc, Fc


def resurface_grid(P: np.ndarray, cells: int = RESURFACE_CELLS) -> tuple:
    """The sample points of :func:`resurface` around the points ``P``, x fastest.

    The cell is the longest extent over ``cells``, made larger where the grid would
    exceed :data:`RESURFACE_SAMPLES` points (a compact body: a body is long and thin,
    200 × 40 × 20 cells for a fish), by the cube root of the excess.

    Returns
    -------
    G : ndarray, shape (n0 * n1 * n2, 3)
        The points.
    n : ndarray of int, shape (3,)
        Points along ``x``, ``y``, ``z``.
    h : float
        The cell's edge.
    """
    lo0, hi = P.min(axis=0), P.max(axis=0)
    h = float((hi - lo0).max()) / int(cells)
    while True:  # each pass divides the count by about the excess: one or two passes
        lo = lo0 - (2 + 0.3183) * h  # off any model coordinate by a fraction of a cell
        n = np.ceil((hi + 2.5 * h - lo) / h).astype(int) + 1
        excess = float(np.prod(n.astype(float))) / RESURFACE_SAMPLES
        if excess <= 1.0:
            break
        h *= excess ** (1.0 / 3.0) * 1.01
    axes = [lo[k] + h * np.arange(n[k]) for k in range(3)]
    Z, Y, X = np.meshgrid(axes[2], axes[1], axes[0], indexing="ij")
    return np.column_stack([X.ravel(), Y.ravel(), Z.ravel()]), n, h


#: :func:`lost_surface`: a face of the outer surface is lost when its centroid lies farther
#: than this share of the body's length from the repaired surface.
LOST_DISTANCE = 0.02


def lost_surface(V: np.ndarray, F: np.ndarray, W: np.ndarray, G: np.ndarray, *,
                 crossing: np.ndarray | None = None) -> float:
    """Share of the outer surface of ``(V, F)`` that a repaired surface ``(W, G)`` has lost.

    The outer surface is the faces just outside of which (``10⁻³ L`` along the face
    normal) the winding number of ``(V, F)`` is below 1/2: not buried inside another part
    of the body, as the part of a fin that pierces the trunk is.  A face is lost when its
    centroid lies farther than :data:`LOST_DISTANCE` ``L`` from the surface ``(W, G)``.
    A repair that cuts a thin part away (a whale's flukes, a fin) loses its surface while
    it hardly changes the volume.  The faces ``crossing`` (those of the intersecting
    pairs, which a repair is meant to replace) are not counted as lost.

    Returns
    -------
    float
        The lost area over the outer area (0 when nothing is outer).
    """
    return lost_share(outer_surface(V, F, crossing=crossing), W, G)


def outer_surface(V: np.ndarray, F: np.ndarray, *, crossing: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray, float, float]:
    """What :func:`lost_surface` measures a repair against, found once per surface.

    Returns
    -------
    centroids, areas : ndarray, shapes (k, 3), (k,)
        Of the outer faces, ``crossing`` left out.
    outer_area : float
        Area of all the outer faces.
    length : float
        The longest extent ``L``.
    """
    import igl  # heavy optional import

    V, F = _arrays(V, F)
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    n = np.cross(b - a, c - a)
    area = 0.5 * np.linalg.norm(n, axis=1)
    ok = np.flatnonzero(area > 0)
    centroid = (a + b + c) / 3.0
    L = float(np.ptp(V[np.unique(F)], axis=0).max())
    q = centroid[ok] + 1e-3 * L * n[ok] / (2.0 * area[ok])[:, None]
    outer = ok[igl.fast_winding_number(V, F, np.ascontiguousarray(q)) < 0.5]
    counted = outer if crossing is None else np.setdiff1d(outer, crossing)
    return centroid[counted], area[counted], float(area[outer].sum()), L


def lost_share(outer: tuple, W: np.ndarray, G: np.ndarray) -> float:
    """:func:`lost_surface` of the repair ``(W, G)`` against :func:`outer_surface`."""
    import igl  # heavy optional import

    centroid, area, total, L = outer
    if total <= 0.0:
        return 0.0
    W, G = _arrays(W, G)
    d2 = igl.point_mesh_squared_distance(np.ascontiguousarray(centroid), W, G)[0]
    return float(area[d2 > (LOST_DISTANCE * L) ** 2].sum() / total)


def _largest_solid(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The face component of the largest enclosed volume, its vertices renumbered."""
    n_comp, labels = face_components(F)
    if n_comp > 1:
        a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
        o = V.mean(axis=0)
        signed = np.einsum("ij,ij->i", a - o, np.cross(b - o, c - o))
        F = F[labels == int(np.argmax(np.bincount(labels, weights=signed)))]
    used, F = np.unique(F, return_inverse=True)
    return V[used], F.reshape(-1, 3)


def decimate(V: np.ndarray, F: np.ndarray, faces: int) -> tuple[np.ndarray, np.ndarray]:
    """Reduce to ``faces`` triangles by quadric edge collapse (MeshLab).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces, ``m > faces``.
    faces : int
        Target number of triangles.

    Returns
    -------
    V, F : ndarray
        The decimated surface.

    Notes
    -----
    Collapses that would flip a face normal or change the topology are refused,
    vertices go to the quadric's optimal place, flat regions are kept flat (planar
    quadric) and slivers are avoided (quality threshold 0.5).
    """
    try:
        import pymeshlab
    except ImportError as exc:  # pragma: no cover - a dependency of undulate
        raise MeshDefectError(
            "resampling needs the pymeshlab package: pip install pymeshlab"
        ) from exc
    ms = pymeshlab.MeshSet()
    ms.add_mesh(pymeshlab.Mesh(np.ascontiguousarray(V, dtype=np.float64),
                               np.ascontiguousarray(F, dtype=np.int32)))
    ms.meshing_decimation_quadric_edge_collapse(
        targetfacenum=int(faces), preservenormal=True, preservetopology=True,
        optimalplacement=True, planarquadric=True, qualitythr=0.5,
    )
    out = ms.current_mesh()
    return _arrays(out.vertex_matrix(), out.face_matrix())


def subdivide(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Split every triangle into four at its edge midpoints (trimesh); the shape is unchanged."""
    import trimesh  # heavy optional import

    tm = trimesh.Trimesh(np.asarray(V, dtype=np.float64), np.asarray(F, dtype=np.int64),
                         process=False).subdivide()
    return _arrays(tm.vertices, tm.faces)


def resample(V: np.ndarray, F: np.ndarray, faces: int) -> tuple[np.ndarray, np.ndarray]:
    """About ``faces`` triangles on the same surface: decimate, or subdivide then decimate.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    faces : int
        Target number of triangles (at least 4).

    Returns
    -------
    V, F : ndarray
        The resampled surface, ``faces`` triangles (MeshLab may stop a few short when a
        further collapse would break the topology).

    Notes
    -----
    To refine, the surface is split at edge midpoints until it has at least ``faces``
    triangles, then decimated to ``faces``: the quadric error of a collapse inside a
    flat original triangle is zero, so the refined surface stays on the original one
    (measured: Hausdorff distance below 2e-4 of the length from 150 to 20,000 faces).
    """
    V, F = _arrays(V, F)
    if faces < 4:
        raise ValueError(f"faces = {faces}: a closed surface needs at least 4 triangles")
    if faces == len(F):
        return V, F
    if faces < len(F):
        return decimate(V, F, faces)
    while len(F) < faces:
        V, F = subdivide(V, F)
    return decimate(V, F, faces) if len(F) > faces else (V, F)


def repair_surface(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Fix the defects that have one safe fix; report what was changed.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (returned unchanged).
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    V : ndarray, shape (n, 3)
        The vertices.
    F : ndarray of int64, shape (m', 3)
        Faces with repeated-index faces and duplicate faces removed (first kept), winding
        made consistent across shared edges, and every closed component turned outward.
    notes : list of str
        One sentence per change made (empty if nothing changed).

    Notes
    -----
    Holes, non-manifold fans, collinear faces and self-intersections have no safe
    automatic fix and are left for :func:`check_surface` to report.
    """
    V, F = mesh_arrays(V, F)
    notes = []
    rep = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 2] == F[:, 0])
    if rep.any():
        notes.append(f"removed {int(rep.sum())} faces with a repeated vertex")
        F = F[~rep]
    first = unique_rows(np.sort(F, axis=1))[1]
    if len(first) < len(F):
        notes.append(f"removed {len(F) - len(first)} duplicate faces")
        F = F[np.sort(first)]
    m = len(F)
    if m == 0:
        return V, F, notes
    pairs, disagree = face_adjacency(F)
    pairs, first = unique_rows(pairs)[:2]
    disagree = disagree[first]
    flip = orientation_flips(m, pairs, disagree)
    if flip.any():
        # Flip the smaller side of each component so that most faces keep their winding.
        n_comp, labels = face_pair_components(m, pairs)
        share = np.bincount(labels, weights=flip, minlength=n_comp) / np.bincount(labels)
        flip = flip ^ (share > 0.5)[labels]
        if (disagree != (flip[pairs[:, 0]] ^ flip[pairs[:, 1]])).any():
            notes.append("the surface is not orientable: winding left as it was")
        elif flip.any():
            F = np.where(flip[:, None], F[:, [0, 2, 1]], F)
            notes.append(f"flipped {int(flip.sum())} faces to make the winding consistent")
    # Turn every closed, consistent component outward (signed volume > 0).
    _, uses, same = half_edge_counts(F)
    bad_edge = (uses != 2) | (same > 0)
    inv = edge_table(F)[1]
    bad_face = bad_edge[inv].reshape(-1, 3).any(axis=1)
    n_comp, labels = face_components(F)
    closed = np.bincount(labels, weights=bad_face, minlength=n_comp) == 0
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    o = V[np.unique(F)].mean(axis=0)
    signed = np.einsum("ij,ij->i", a - o, np.cross(b - o, c - o))
    inward = closed & (np.bincount(labels, weights=signed, minlength=n_comp) < 0)
    if inward.any():
        F = np.where(inward[labels][:, None], F[:, [0, 2, 1]], F)
        notes.append(
            f"flipped {int(inward.sum())} of {n_comp} closed components that faced inward"
        )
    return V, F, notes
