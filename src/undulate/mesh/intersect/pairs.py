"""Self-intersecting face pairs, the same set as libigl's ``find_self_intersections``.

:func:`self_intersections` returns exactly the pairs that
``igl.predicates.find_self_intersections(V, F, False)`` returns (libigl 2.6), at a
small fraction of its cost, and :class:`SelfIntersectionPlan` keeps what depends on
the faces only, so that the frames of a cycle reuse it.  libigl's rule
(``find_intersections.cpp``), for each pair ``f1 < f2`` of faces whose closed
bounding boxes overlap:

- sharing an edge: reported when the normals are at least ``pi - 1e-8`` apart
  (folded flat onto each other);
- sharing one vertex: reported when the edge of either face opposite the shared
  vertex pierces the other face (a ray test with tolerance ``1e-14``);
- sharing no vertex: reported when the closed triangles meet (Guigue and Devillers'
  test on Shewchuk's exact predicates).

Each test is evaluated in floating point with a bound on its rounding error by the
compiled kernels beside this module: the broad phase (:mod:`~.plan_nb` once per mesh,
:mod:`~.broad_nb` at each frame), the certificates (:mod:`~.certificates_nb`), the
decisions of faces sharing a vertex or an edge (:mod:`~.adjacent_nb`) and the exact
decision (:mod:`~.predicates_nb`, :mod:`~.emulation_nb`); the few pairs the bound cannot
decide go to libigl itself.  The method, its certificates and their bounds are in
``docs/self_intersections.md``.

:func:`self_intersections_reference` is the vectorised numpy path: candidate pairs by
a sweep along ``x``, the same elementwise emulations of libigl's floating-point
tests, and, for faces sharing no vertex, a separating-axis test and an edge-piercing
test instead of Guigue and Devillers'.  Both paths give the same pair set.

Coordinates as written: a binary STL frame stores float32, so the pairs a reader of
the file finds are those of ``V.astype(np.float32)``; ``precision="float32"``
rounds ``V`` so before the test.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba as nb
import numpy as np

from undulate.errors import MeshDefectError
from undulate.mesh.intersect import adjacent_nb, broad_nb, certificates_nb, emulation_nb, plan_nb
from undulate.mesh.intersect.plan_nb import HALO_RINGS, MAX_LOOP, PATCH
from undulate.mesh.intersect.predicates_nb import (
    FALSE,
    O3D_BOUND,
    TRUE,
    UNIT,
    UNKNOWN,
    UNKNOWN_SIGN,
)
from undulate.mesh.topology import unique_rows

__all__ = [
    "LibiglPlan",
    "SelfIntersectionPlan",
    "as_written",
    "check_precision",
    "detector_kernels",
    "libigl_decide",
    "run_plan",
    "self_intersections",
    "self_intersections_reference",
]

#: Coordinates as written: ``"float64"`` (as given) or ``"float32"`` (binary STL).
PRECISIONS = ("float64", "float32")
#: Largest number of undecided pairs handed to one libigl call.
LIBIGL_BATCH = 20_000
#: Depth below the root at which the hierarchy's traversal is split into tasks.
TASK_DEPTH = 8


def check_precision(precision: str) -> None:
    """Raise ``ValueError`` unless ``precision`` is one of :data:`PRECISIONS`."""
    if precision not in PRECISIONS:
        raise ValueError(f"precision={precision!r}: expected 'float64' or 'float32'")


def as_written(V: np.ndarray, precision: str = "float64") -> np.ndarray:
    """``V`` (n, 3) as a file written at ``precision`` stores it, as float64.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (m).
    precision : {"float64", "float32"}
        ``"float32"`` for binary STL (each coordinate rounded to nearest float32).

    Returns
    -------
    ndarray, shape (n, 3), float64, C-contiguous
    """
    check_precision(precision)
    V = np.asarray(V)
    if precision == "float32":
        return np.ascontiguousarray(V.astype(np.float32), dtype=np.float64)
    return np.ascontiguousarray(V, dtype=np.float64)


def _checked_vertices(V: np.ndarray) -> np.ndarray:
    V = np.ascontiguousarray(V, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ValueError(f"V must have shape (n, 3), got {V.shape}")
    if not np.isfinite(V).all():
        k = int(np.flatnonzero(~np.isfinite(V).all(axis=1))[0])
        raise MeshDefectError(
            f"mesh: vertex {k} has a non-finite coordinate {V[k].tolist()}; self-intersections "
            "need finite positions (check the deformation that produced the frame)"
        )
    return V


def _checked(V: np.ndarray, F: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    V = _checked_vertices(V)
    F = np.ascontiguousarray(F, dtype=np.int64)
    if F.ndim != 2 or F.shape[1] != 3:
        raise ValueError(f"F must have shape (m, 3), got {F.shape}")
    if F.size and (F.min() < 0 or F.max() >= len(V)):
        raise ValueError(f"F indexes vertices 0..{len(V) - 1}: found {F.min()}..{F.max()}")
    return V, F


def _sorted_pairs(pairs: np.ndarray) -> np.ndarray:
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0:
        return np.empty((0, 2), np.int64)
    return unique_rows(np.sort(pairs, axis=1))[0]


def libigl_decide(V: np.ndarray, F: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """The pairs among ``pairs`` that libigl reports, each decided by libigl itself.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.
    pairs : ndarray of int, shape (k, 2)
        Face pairs ``f1 < f2``.

    Returns
    -------
    ndarray of int64, shape (j, 2)
        The reported pairs.

    Notes
    -----
    Each pair goes to ``igl.predicates.find_self_intersections`` as a two-face
    component of one sub-mesh (face ``2i`` is ``f1``, ``2i + 1`` is ``f2``) on the
    vertices those faces use, renumbered in their order (equal indices stay equal,
    and libigl reads every vertex it is given), so libigl applies its own rule to it
    with the same roles; pairs libigl finds between different components are ignored.
    """
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    if len(pairs) == 0:
        return np.empty((0, 2), np.int64)
    import igl.predicates  # heavy import, only for the undecided pairs

    V = np.asarray(V, dtype=np.float64)
    found = []
    for s in range(0, len(pairs), LIBIGL_BATCH):
        chunk = pairs[s:s + LIBIGL_BATCH]
        # only the vertices the chunk uses, renumbered in their order (libigl reads
        # every vertex it is given; equal indices stay equal, so its tests are the same)
        used, local = np.unique(F[chunk.ravel()], return_inverse=True)
        sub = np.ascontiguousarray(local.reshape(-1, 3), dtype=np.int64)
        got = np.asarray(igl.predicates.find_self_intersections(
            np.ascontiguousarray(V[used]), sub, False)[1], dtype=np.int64).reshape(-1, 2)
        lo, hi = got.min(axis=1), got.max(axis=1)
        mine = (lo % 2 == 0) & (hi == lo + 1)
        found.append(chunk[lo[mine] // 2])
    return _sorted_pairs(np.concatenate(found))


@dataclass(frozen=True, eq=False)
class SelfIntersectionPlan:
    """What the self-intersection test needs of the faces alone, built once per mesh.

    Attributes
    ----------
    F : ndarray of int64, shape (m, 3)
        The faces as given.
    n_vertices : int
    perm : ndarray of int64, shape (n,)
        The plan's vertex numbering: plan vertex ``i`` is vertex ``perm[i]`` of ``V``,
        numbered in the order the vertices first appear in the hierarchy's face order,
        so that each frame's kernels read neighbouring vertices from neighbouring
        memory (:meth:`vertices` gathers a frame into it, one pass).
    Fr : ndarray of int64, shape (m, 3)
        ``F`` in that numbering (the same faces, the same corner order).  Every array
        below that names vertices uses it.
    vf_ptr, vf_idx, slot_ptr : ndarray of int64
        Faces around each vertex (CSR, ascending) and the offsets of their pair slots.
    fan_ok, fan_ring : ndarray
        Each vertex's closed fan in order (ring vertices, CSR like ``vf_idx``), where
        it has one.
    edge_f, edge_g, edge_c, edge_slot : ndarray of int64
        Pairs ``f < g`` sharing an edge, libigl's corner of ``f`` opposite it, and the
        pair's fan position (or -1).
    special : ndarray of bool, shape (m,)
        Faces with a repeated vertex index (every pair with them goes to libigl).
    order : ndarray of int64, shape (m,)
        Faces in hierarchy order: patch by patch (:func:`~plan_nb.plan_patches`,
        breadth first from seeds in Morton order of the centroids the plan was built on).
    Fo : ndarray of int32, shape (m, 3)
        ``F[order]``.
    patch_ptr : ndarray of int64
        Patch ``i`` holds positions ``patch_ptr[i]:patch_ptr[i + 1]`` of ``order``.
    leaves_pow2 : int
        Leaf count of the hierarchy over the patches, a power of two.
    halo_ok, halo_ptr, halo_idx, loop_ptr, loop_idx, near_ptr, near_patch, near_mask : ndarray
        Each patch's halo (:func:`~plan_nb.plan_halos`): whether it is a
        disk, its faces, its boundary loop and the faces of other patches in it.
    """

    F: np.ndarray
    n_vertices: int
    perm: np.ndarray
    Fr: np.ndarray
    vf_ptr: np.ndarray
    vf_idx: np.ndarray
    slot_ptr: np.ndarray
    fan_ok: np.ndarray
    fan_ring: np.ndarray
    edge_f: np.ndarray
    edge_g: np.ndarray
    edge_c: np.ndarray
    edge_slot: np.ndarray
    special: np.ndarray
    order: np.ndarray
    Fo: np.ndarray
    patch_ptr: np.ndarray
    leaves_pow2: int
    halo_ok: np.ndarray
    halo_ptr: np.ndarray
    halo_idx: np.ndarray
    loop_ptr: np.ndarray
    loop_idx: np.ndarray
    near_ptr: np.ndarray
    near_patch: np.ndarray
    near_mask: np.ndarray

    @classmethod
    def build(cls, V: np.ndarray, F: np.ndarray) -> SelfIntersectionPlan:
        """Prepare the faces ``F`` (m, 3) of vertices ``V`` (n, 3) (any frame of the body).

        ``V`` only sets the hierarchy's face order; every frame of the same faces can
        use the plan (:meth:`pairs`).
        """
        V, F = _checked(V, F)
        n = len(V)
        if len(F):
            seeds = np.argsort(plan_nb.morton_codes(V[F].mean(axis=1)), kind="stable")
        else:
            seeds = np.zeros(0, np.int64)
        seeds = seeds.astype(np.int64)
        ptr, idx, _ = plan_nb.plan_vertex_faces(F, n)
        twin = plan_nb.plan_twins(F, ptr, idx)  # faces across each edge: numbering-free
        order, pptr, fpatch = plan_nb.plan_patches(seeds, twin, PATCH)
        perm = plan_nb.plan_vertex_order(F, order, n)
        inv = np.empty(n, np.int64)
        inv[perm] = np.arange(n)
        Fr = np.ascontiguousarray(inv[F])
        ptr, idx, slot = plan_nb.plan_vertex_faces(Fr, n)
        ok, ring, _ = plan_nb.plan_fans(Fr, ptr, idx)
        ef, eg, ec = plan_nb.plan_edge_pairs(Fr, ptr, idx)
        eslot = plan_nb.plan_edge_slots(Fr, ptr, ef, eg, ok, ring)
        special = ((F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 0] == F[:, 2]))
        halos = plan_nb.plan_halos(Fr, order, pptr, fpatch, twin, ptr, idx, HALO_RINGS,
                                   MAX_LOOP)
        leaves = max(1, len(pptr) - 1)
        P = 1 << int(np.ceil(np.log2(leaves)))
        return cls(F=F, n_vertices=n, perm=perm, Fr=Fr, vf_ptr=ptr, vf_idx=idx,
                   slot_ptr=slot, fan_ok=ok, fan_ring=ring, edge_f=ef, edge_g=eg,
                   edge_c=ec, edge_slot=eslot, special=np.ascontiguousarray(special),
                   order=order, Fo=np.ascontiguousarray(Fr[order], dtype=np.int32),
                   patch_ptr=pptr, leaves_pow2=int(P), halo_ok=halos[0],
                   halo_ptr=halos[1], halo_idx=halos[2], loop_ptr=halos[3],
                   loop_idx=halos[4], near_ptr=halos[5], near_patch=halos[6],
                   near_mask=halos[7])

    def vertices(self, V: np.ndarray, precision: str = "float64") -> np.ndarray:
        """A frame's vertices in the plan's numbering, as written at ``precision``.

        One compiled pass: ``as_written(V, precision)[self.perm]``, with the
        finiteness check of :func:`self_intersections`.

        Parameters
        ----------
        V : ndarray, shape (n, 3)
            Vertices (m), in the numbering of ``F``.
        precision : {"float64", "float32"}
            As in :func:`as_written`.

        Returns
        -------
        ndarray, shape (n, 3), float64
        """
        check_precision(precision)
        V = np.asarray(V)
        if V.shape != (self.n_vertices, 3):
            raise ValueError(f"V must have shape ({self.n_vertices}, 3), got {V.shape}")
        if V.dtype != np.float64 and V.dtype != np.float32:
            V = V.astype(np.float64)
        Vr, bad = broad_nb.gather_vertices(V, self.perm, precision == "float32")
        if bad:
            _checked_vertices(as_written(V, precision))  # raises, naming the vertex
        return Vr

    def decisions(self, V: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pairs decided as intersecting and pairs left undecided, from ``V`` alone.

        Parameters
        ----------
        V : ndarray, shape (n, 3)
            Vertices in the plan's numbering (:meth:`vertices`).

        Returns
        -------
        found : ndarray of int64, shape (k, 2)
            Pairs libigl reports, certainly.
        undecided : ndarray of int64, shape (j, 2)
            Pairs for :func:`libigl_decide`.
        """
        V = np.ascontiguousarray(V, dtype=np.float64)
        if V.shape != (self.n_vertices, 3):
            raise ValueError(f"V must have shape ({self.n_vertices}, 3), got {V.shape}")
        F = self.Fr
        if len(F) == 0:
            e = np.empty((0, 2), np.int64)
            return e, e
        vf, edge_done, looked = adjacent_nb.vertex_flags(
            V, F, self.vf_ptr, self.vf_idx, self.fan_ok, self.fan_ring, self.slot_ptr,
            self.special)
        ef = adjacent_nb.edge_flags(V, F, self.edge_f, self.edge_g, self.edge_c, self.edge_slot,
                                    edge_done, self.special)
        FB, FN, NB, PD = broad_nb.frame_faces(V, self.Fo, self.patch_ptr, self.leaves_pow2)
        cert = certificates_nb.patch_certificates(V, FN, PD, self.halo_ok, self.halo_ptr,
                                                  self.halo_idx, self.loop_ptr, self.loop_idx)
        depth = min(TASK_DEPTH, int(np.log2(self.leaves_pow2)))
        far = broad_nb.far_pairs(V, self.Fo, FB, NB, self.patch_ptr, self.order, self.special,
                                 cert, self.near_ptr, self.near_patch, self.near_mask,
                                 broad_nb.tasks(NB, depth))
        def edge_rows(value):
            k = np.flatnonzero(ef == value)
            return np.stack([self.edge_f[k], self.edge_g[k]], axis=1)

        found = [edge_rows(TRUE), far[far[:, 2] == TRUE, :2]]
        undecided = [edge_rows(UNKNOWN), far[far[:, 2] == UNKNOWN, :2]]
        for value, into in ((TRUE, found), (UNKNOWN, undecided)):
            slots = adjacent_nb.slots_of(vf, looked, self.slot_ptr, value)
            into.append(adjacent_nb.decode_slots(slots, self.slot_ptr, self.vf_ptr, self.vf_idx))
        return _sorted_pairs(np.concatenate(found)), _sorted_pairs(np.concatenate(undecided))

    def pairs(self, V: np.ndarray, precision: str = "float64") -> np.ndarray:
        """Libigl's self-intersecting pairs of the faces at vertices ``V`` (n, 3).

        Parameters
        ----------
        V : ndarray, shape (n, 3)
            Vertices (m), in the numbering of ``F``.
        precision : {"float64", "float32"}
            Coordinates as written (:func:`as_written`).

        Returns
        -------
        ndarray of int64, shape (k, 2)
            Rows ``(f1, f2)`` with ``f1 < f2``, in lexicographic order.
        """
        Vr = self.vertices(V, precision)
        found, undecided = self.decisions(Vr)
        if len(undecided):
            # the same faces, corners and coordinates; only the vertex numbers differ
            found = _sorted_pairs(np.concatenate([found, libigl_decide(Vr, self.Fr,
                                                                       undecided)]))
        return found


def self_intersections(
    V: np.ndarray,
    F: np.ndarray,
    *,
    plan: SelfIntersectionPlan | None = None,
    precision: str = "float64",
) -> np.ndarray:
    """Self-intersecting face pairs, exactly those libigl's ``find_self_intersections`` finds.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (m).
    F : ndarray of int, shape (m, 3)
        Faces.
    plan : SelfIntersectionPlan, optional
        Built once for ``F`` (:meth:`SelfIntersectionPlan.build`) and reused across
        frames; built here when not given.
    precision : {"float64", "float32"}
        Coordinates as written (:func:`as_written`): ``"float32"`` gives the pairs of
        the binary STL frame.

    Returns
    -------
    ndarray of int64, shape (k, 2)
        Rows ``(f1, f2)``, ``f1 < f2``, lexicographic; the same set as
        ``igl.predicates.find_self_intersections(V, F, False)[1]`` on the same
        coordinates.  Pairs sharing a vertex or an edge are in it when libigl reports
        them (faces folded onto each other, an edge piercing its neighbour).

    Raises
    ------
    MeshDefectError
        A non-finite coordinate.
    ValueError
        Arrays of the wrong shape, or ``plan`` built for other faces.
    """
    check_precision(precision)
    if plan is not None and F is plan.F:  # checked when the plan was built
        return plan.pairs(V, precision)
    V, F = _checked(as_written(V, precision), F)
    if plan is None:
        plan = SelfIntersectionPlan.build(V, F)
    elif plan.F.shape != F.shape or not np.array_equal(plan.F, F):
        raise ValueError("plan was built for other faces; build one for these (F differs)")
    return plan.pairs(V)


# ---------------------------------------------------------------------------
# The numpy reference.


def _box_candidates(lo: np.ndarray, hi: np.ndarray, chunk: int = 4096) -> np.ndarray:
    """Pairs (f < g) of faces whose closed boxes overlap, by a sweep along x."""
    m = len(lo)
    order = np.argsort(lo[:, 0], kind="stable")
    slo, shi = lo[order], hi[order]
    end = np.searchsorted(slo[:, 0], shi[:, 0], side="right")
    out = []
    for s in range(0, m, chunk):
        i = np.arange(s, min(s + chunk, m))
        count = np.maximum(end[i] - i - 1, 0)
        a = np.repeat(i, count)
        start = np.repeat(i + 1 - np.concatenate([[0], np.cumsum(count)[:-1]]), count)
        b = np.arange(len(a)) + start
        meet = np.ones(len(a), bool)
        for k in range(3):
            meet &= (slo[a, k] <= shi[b, k]) & (slo[b, k] <= shi[a, k])
        out.append(np.stack([order[a[meet]], order[b[meet]]], axis=1))
    return _sorted_pairs(np.concatenate(out)) if out else np.empty((0, 2), np.int64)


def _o3_sign(a, b, c, d):
    """Vectorised filtered ``orient3d`` sign (+1, -1, 0, or 9 when uncertain)."""
    adx, bdx, cdx = a[0] - d[0], b[0] - d[0], c[0] - d[0]
    ady, bdy, cdy = a[1] - d[1], b[1] - d[1], c[1] - d[1]
    adz, bdz, cdz = a[2] - d[2], b[2] - d[2], c[2] - d[2]
    bdxcdy, cdxbdy = bdx * cdy, cdx * bdy
    cdxady, adxcdy = cdx * ady, adx * cdy
    adxbdy, bdxady = adx * bdy, bdx * ady
    det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady)
    perm = ((np.abs(bdxcdy) + np.abs(cdxbdy)) * np.abs(adz)
            + (np.abs(cdxady) + np.abs(adxcdy)) * np.abs(bdz)
            + (np.abs(adxbdy) + np.abs(bdxady)) * np.abs(cdz))
    bound = O3D_BOUND * perm
    out = np.full(det.shape, UNKNOWN_SIGN, np.int64)
    out[perm == 0] = 0
    out[det > bound] = 1
    out[-det > bound] = -1
    return out


def _nondegenerate(P0, P1, P2):
    a = [P1[k] - P0[k] for k in range(3)]
    b = [P2[k] - P0[k] for k in range(3)]
    ok = np.zeros(a[0].shape, bool)
    for i, j in ((1, 2), (2, 0), (0, 1)):
        ok |= np.abs(a[i] * b[j] - a[j] * b[i]) > 8 * UNIT * (np.abs(a[i] * b[j])
                                                                  + np.abs(a[j] * b[i]))
    return ok


def _separated(A, B):
    """Vectorised separating-axis certificate over both normals and the in-plane edge normals."""
    out = np.zeros(A[0][0].shape, bool)
    pts = A + B
    for P in (A, B):
        a = [P[1][k] - P[0][k] for k in range(3)]
        b = [P[2][k] - P[0][k] for k in range(3)]
        n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        axes = [n]
        for s, e in ((0, 1), (1, 2), (2, 0)):
            d = [P[e][k] - P[s][k] for k in range(3)]
            axes.append([n[1] * d[2] - n[2] * d[1], n[2] * d[0] - n[0] * d[2],
                         n[0] * d[1] - n[1] * d[0]])
        for ax in axes:
            lo_hi = []
            for Q in pts:
                d = [Q[k] - A[0][k] for k in range(3)]
                s = ax[0] * d[0] + ax[1] * d[1] + ax[2] * d[2]
                e = 8 * UNIT * sum(np.abs(ax[k]) * np.abs(d[k]) for k in range(3))
                lo_hi.append((s - e, s + e))
            lo_a = np.minimum.reduce([x[0] for x in lo_hi[:3]])
            hi_a = np.maximum.reduce([x[1] for x in lo_hi[:3]])
            lo_b = np.minimum.reduce([x[0] for x in lo_hi[3:]])
            hi_b = np.maximum.reduce([x[1] for x in lo_hi[3:]])
            out |= (hi_a < lo_b) | (hi_b < lo_a)
    return out


def _pierced(A, B):
    """Vectorised certificate that an edge of one triangle crosses the other's interior."""
    out = np.zeros(A[0][0].shape, bool)
    for S, T in ((A, B), (B, A)):
        for i, j in ((0, 1), (1, 2), (2, 0)):
            a, b = S[i], S[j]
            sa = _o3_sign(T[0], T[1], T[2], a)
            sb = _o3_sign(T[0], T[1], T[2], b)
            across = ((sa == 1) & (sb == -1)) | ((sa == -1) & (sb == 1))
            t = [_o3_sign(a, b, T[k], T[(k + 1) % 3]) for k in range(3)]
            same = (((t[0] == 1) & (t[1] == 1) & (t[2] == 1))
                    | ((t[0] == -1) & (t[1] == -1) & (t[2] == -1)))
            out |= across & same
    return out


def _points(V, idx):
    return tuple(V[idx, k] for k in range(3))


def self_intersections_reference(V: np.ndarray, F: np.ndarray, *,
                                 precision: str = "float64") -> np.ndarray:
    """:func:`self_intersections` by the vectorised numpy path (same pair set).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (m).
    F : ndarray of int, shape (m, 3)
        Faces.
    precision : {"float64", "float32"}
        As in :func:`self_intersections`.

    Returns
    -------
    ndarray of int64, shape (k, 2)
        As :func:`self_intersections`.

    Notes
    -----
    Candidates are every pair with overlapping closed boxes (sweep along ``x``),
    classified by the vertices they share as libigl does; no topology is prepared and
    no certificate is used: every pair sharing a vertex gets the full emulation,
    and pairs sharing none a separating-axis test (FALSE) or an edge-piercing test
    (TRUE) on filtered exact predicates, both only on triangles of certainly nonzero
    area.  The rest go to :func:`libigl_decide`.
    """
    V = as_written(V, precision)
    V, F = _checked(V, F)
    if len(F) == 0:
        return np.empty((0, 2), np.int64)
    T = V[F]
    lo, hi = T.min(axis=1), T.max(axis=1)
    cand = _box_candidates(lo, hi)
    f, g = cand[:, 0], cand[:, 1]
    eq = F[f][:, :, None] == F[g][:, None, :]  # (k, 3 of f, 3 of g)
    shared = eq.sum(axis=(1, 2))
    special = (F[:, 0] == F[:, 1]) | (F[:, 1] == F[:, 2]) | (F[:, 0] == F[:, 2])
    odd = special[f] | special[g]
    kleene = np.zeros(len(cand), np.int64)
    kleene[odd] = UNKNOWN
    with np.errstate(all="ignore"):
        # sharing an edge: libigl's corner c of f opposite an edge of g (either direction)
        e = np.flatnonzero((shared >= 2) & ~odd)
        c = np.full(len(e), -1)
        Fe, Ge = F[f[e]], F[g[e]]
        for cc in (2, 1, 0):  # the first corner in libigl's order wins
            s, d = Fe[:, (cc + 1) % 3], Fe[:, (cc + 2) % 3]
            hit = np.zeros(len(e), bool)
            for q in range(3):
                a, b = Ge[:, q], Ge[:, (q + 1) % 3]
                hit |= ((a == d) & (b == s)) | ((a == s) & (b == d))
            c[hit] = cc
        rows = np.arange(len(e))
        kleene[e] = emulation_nb.edge_pair_np(
            _points(V, Fe[rows, c]), _points(V, Fe[rows, (c + 1) % 3]),
            _points(V, Fe[rows, (c + 2) % 3]),
            _points(V, Ge[:, 0]), _points(V, Ge[:, 1]), _points(V, Ge[:, 2]))
        # sharing one vertex: corners sf of f and sg of g
        w = np.flatnonzero((shared == 1) & ~odd)
        pos = eq[w].reshape(len(w), 9).argmax(axis=1)
        sf, sg = pos // 3, pos % 3
        Fw, Gw = F[f[w]], F[g[w]]
        rows = np.arange(len(w))
        kleene[w] = emulation_nb.vertex_pair_np(
            _points(V, Fw[:, 0]), _points(V, Fw[:, 1]), _points(V, Fw[:, 2]),
            _points(V, Gw[:, 0]), _points(V, Gw[:, 1]), _points(V, Gw[:, 2]),
            _points(V, Fw[rows, (sf + 1) % 3]), _points(V, Fw[rows, (sf + 2) % 3]),
            _points(V, Gw[rows, (sg + 1) % 3]), _points(V, Gw[rows, (sg + 2) % 3]))
        # sharing none
        z = np.flatnonzero((shared == 0) & ~odd)
        A = tuple(_points(V, F[f[z], k]) for k in range(3))
        B = tuple(_points(V, F[g[z], k]) for k in range(3))
        ok = _nondegenerate(*A) & _nondegenerate(*B)
        sep = ok & _separated(A, B)
        pier = ok & ~sep & _pierced(A, B)
        kleene[z] = np.where(sep, FALSE, np.where(pier, TRUE, UNKNOWN))
    found = cand[kleene == TRUE]
    undecided = cand[kleene == UNKNOWN]
    return _sorted_pairs(np.concatenate([found, libigl_decide(V, F, undecided)]))


def threads() -> int:
    """Threads the compiled passes use (numba's setting)."""
    return int(nb.get_num_threads())


#: Largest mesh (triangles) whose frames are tested by libigl alone while the compiled
#: detector is not in numba's cache: libigl takes about 3 µs a triangle and frame there,
#: 40 frames of 200 k triangles about 24 s, less than the detector's cold compile
#: (about 150 s on 2 cores; docs/performance.md, "The first run").
LIBIGL_COLD_FACES = 200_000


@dataclass(frozen=True, eq=False)
class LibiglPlan:
    """A plan that needs no compiled kernel: each frame's pairs by libigl alone.

    The same interface as :class:`SelfIntersectionPlan` (``F`` and :meth:`pairs`) and
    the same pair set, by definition: the pairs of
    ``igl.predicates.find_self_intersections(V, F, False)``.

    Attributes
    ----------
    F : ndarray of int, shape (m, 3)
        The faces as given.
    """

    F: np.ndarray

    def pairs(self, V: np.ndarray, precision: str = "float64") -> np.ndarray:
        """Pairs (k, 2) of frame ``V`` (n, 3), as :func:`self_intersections`."""
        import igl.predicates  # heavy import, only when this plan is used

        V, F = _checked(as_written(V, precision), self.F)
        if len(F) == 0:
            return np.empty((0, 2), np.int64)
        return _sorted_pairs(igl.predicates.find_self_intersections(V, F, False)[1])


def detector_kernels() -> tuple:
    """The compiled kernels a :class:`SelfIntersectionPlan` and its frames call."""
    return (plan_nb.morton_codes, plan_nb.plan_vertex_faces, plan_nb.plan_twins,
            plan_nb.plan_patches, plan_nb.plan_vertex_order, plan_nb.plan_fans,
            plan_nb.plan_edge_pairs, plan_nb.plan_edge_slots, plan_nb.plan_halos,
            broad_nb.gather_vertices, broad_nb.frame_faces, broad_nb.tasks,
            broad_nb.far_pairs, certificates_nb.patch_certificates, adjacent_nb.vertex_flags,
            adjacent_nb.edge_flags, adjacent_nb.slots_of, adjacent_nb.decode_slots)


def run_plan(V: np.ndarray, F: np.ndarray, *, compiled: bool):
    """The plan a run tests its frames with: compiled, or libigl's while that is cheaper.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        The prone vertices (as :meth:`SelfIntersectionPlan.build`).
    F : ndarray of int, shape (m, 3)
        Faces.
    compiled : bool
        Whether the compiled detector is in numba's cache
        (:func:`undulate.kernel_cache.cold` of :func:`detector_kernels` empty).

    Returns
    -------
    SelfIntersectionPlan or LibiglPlan
        :class:`LibiglPlan` when the detector is not compiled yet and the mesh has at
        most :data:`LIBIGL_COLD_FACES` triangles (testing its frames with libigl costs
        less than compiling), the compiled plan otherwise.  Both give the same pairs.
    """
    if not compiled and len(F) <= LIBIGL_COLD_FACES:
        return LibiglPlan(F)
    return SelfIntersectionPlan.build(V, F)
