"""The midline of a bent body in its bend plane: by mirror symmetry or by cross-sections.

1. **Mirror symmetry** (lateral bends).  A fish is mirror symmetric about its median
   plane, so a body bent sideways by (P6) is mirror symmetric about its midline in
   that midline's coordinates.  :func:`mirror_midline` refines an estimate by
   Gauss–Newton on the distances of the mirror images of the vertices from the
   surface (M20), coarse to fine.  The first estimate comes from cuts across the
   middle 80 % of the axis (item 2).  Unlike plane cuts, this is best conditioned
   where a wide, thin part (a hammerhead's cephalofoil, a pectoral fin) sticks out
   sideways: its two ends fix the normal.
2. **Cross-sections** (dorsoventral bends, or a body that is not mirror symmetric).
   The area centroids of plane cuts (:mod:`undulate.body.midline.sections`).  The
   first pass cuts across the axis ``x = const``; later passes cut normal to the
   previous midline, keeping only segments within a radius of the midline point (so
   that a strongly bent body is not cut twice).  For a dorsoventral bend each
   section is centred on its thick part (M21), which a dorsal fin does not pull up.
3. **Skeleton.**  Alternatively the caller gives the midline as a polyline (a rig's
   spine), nose to tail.

The points found are fitted and reparametrised by arc length
(:func:`undulate.body.midline.curve.midline_from_points`).
"""

from __future__ import annotations

import math

import igl
import numpy as np
from scipy.interpolate import BSpline

from undulate.body.midline.curve import DENSE, Midline, midline_from_points, unbend
from undulate.body.midline.sections import axial_cuts, checked_mesh, section_centroids
from undulate.errors import ConfigError, MeshDefectError
from undulate.vocabulary import BEND_PLANE_AXIS, DORSAL, LATERAL

#: The way forward when no midline can be found from the surface (the sentence ends an error).
SKELETON_HINT = ("give the midline as a skeleton, points from nose to tail in the mesh file's "
                 "coordinates (prepare --skeleton FILE, or body.skeleton in a configuration)")
#: Cross-section stations along the body in each pass.
STATIONS = 160
#: Passes normal to the midline, and the fraction of each pass's correction applied, for
#: dorsoventral bends.  The fin-robust centre of a cut tilted against a section whose
#: depth changes fast along the body (a cetacean's melon) moves with the tilt, so that
#: full corrections stall at ~1e-3 L; half corrections contract (measured on the finned
#: cetacean test body, METHODS §2.5).
DV_PASSES = 14
DV_RELAX = 0.5
#: Stations within this fraction of the length from either tip are not cut (tiny,
#: noisy sections); the midline is extended to the tips along its end tangents.
TIP_MARGIN = 0.005
#: A cut across the axis wider than this fraction of the length meets the body twice.
MAX_CUT_SPREAD = 0.5
#: Knot spacing of the first estimate from cuts across the axis: coarse, because such
#: cuts meet a wide fin obliquely and shift its centroid (the later cuts, normal to the
#: midline, do not).
INITIAL_KNOT_SPACING = 1.0 / 8
#: Fraction of the x extent at each end left out of the first estimate (cuts across the
#: axis) when the midline is then refined by mirror symmetry: a hammerhead's cephalofoil or
#: a tail fork cut obliquely would bend the first estimate there; the ends follow the
#: end tangents until the refinement reaches them.
INITIAL_TRIM = 0.1
#: Knot intervals of the correction spline, coarse to fine, of the mirror-symmetry
#: refinement (M20): a coarse correction first turns a whole head or tail as one, so
#: that the fine stages start inside their basin.
MIRROR_STAGES = (4, 8, 16, 30)
#: Gauss–Newton iterations per stage (fewer once the correction is below MIRROR_TOLERANCE).
MIRROR_ITERATIONS = 5
#: A stage stops when the largest correction |c| is below this fraction of the length.
MIRROR_TOLERANCE = 1e-6
#: Second-difference penalty of the correction spline's coefficients, relative to the
#: total weight of the equations (keeps the correction straight where the surface says
#: little, e.g. at a blunt nose); a ridge of 1e-3 of it keeps the system regular.
MIRROR_SMOOTHING = 1e-3
#: Largest turn (rad) and shift (fraction of L) of the midline in one iteration.
MIRROR_MAX_TURN = 0.3
MIRROR_MAX_SHIFT = 0.01
#: Bins along the length for weighting: every 1/MIRROR_BINS of the length weighs the same
#: (the vertex areas are divided by their bin's area), so a thin tail counts as much as
#: the thick trunk.
MIRROR_BINS = 100
#: Mirror images farther than this fraction of L from the surface are left out (the
#: linearised equation does not hold for them).
MIRROR_REACH = 0.05
#: A body whose mirror images stay farther than this rms fraction of L from its surface
#: after the refinement is taken as not mirror symmetric: its midline comes from
#: cross-sections instead.
MIRROR_RESIDUAL = 1e-3
#: Samples of the midline during the refinement's iterations (the last one has DENSE).
MIRROR_DENSE = 4001


def bend_axis(bend: str | int) -> int:
    """Body-frame index of the bend coordinate ``w``: 1 ``"lateral"``, 2 ``"dorsoventral"``."""
    if bend in (LATERAL, DORSAL):
        return int(bend)
    if bend not in BEND_PLANE_AXIS:
        raise ConfigError(f"body.bend = {bend!r}: choose 'lateral' or 'dorsoventral'")
    return BEND_PLANE_AXIS[bend]


def _initial_midline_x(V, F, w: int, stations: int, trim: float = 0.0,
                       steep: bool = True) -> tuple[Midline, float]:
    """First midline estimate from cuts across the axis, ``x = const``, and a section radius.

    With ``trim > 0`` only the cuts between ``trim`` and ``1 − trim`` of the x extent
    are used (and judged); the midline then ends there.  ``steep = False`` skips the
    60° test (a first estimate for :func:`mirror_midline`, which corrects it).

    Raises
    ------
    MeshDefectError
        When the midline turns more than 60° from the axis, or a cut is wider
        along ``w`` than :data:`MAX_CUT_SPREAD` times the length (it meets the
        body twice): cuts across the axis cannot follow such a bend, a skeleton
        can.
    """
    x0, x1 = float(V[:, 0].min()), float(V[:, 0].max())
    L = x1 - x0
    if not L > 0:
        raise MeshDefectError("the mesh has no extent along x; check mesh.axial (--axial)")
    xs = np.linspace(x0 + TIP_MARGIN * L, x1 - TIP_MARGIN * L, stations)
    sec, centre = axial_cuts(V, F, xs, w)
    good = np.isfinite(centre)
    if good.sum() < 8:
        raise MeshDefectError(f"fewer than 8 cross-sections cut the mesh; {SKELETON_HINT}")
    if trim > 0:
        good &= np.abs((xs - x0) / L - 0.5) <= 0.5 - trim
    spread = float(np.max(sec.hi[good] - sec.lo[good]))
    # steepness of the centroid line itself (its 90th percentile, so that a wide fin cut
    # obliquely does not decide): beyond tan 60° the cuts are too oblique to follow it
    slope = np.abs(np.diff(centre[good]) / np.diff(xs[good]))
    too_steep = steep and np.quantile(slope, 0.9) > math.tan(math.radians(60))
    if spread > MAX_CUT_SPREAD * L or too_steep:
        raise MeshDefectError(
            "the body is bent more than 60° from its axis (or back on itself): cross-sections "
            f"across the axis cannot find its midline; {SKELETON_HINT}, or check the axes "
            "(--axial, mesh.axial)"
        )
    mid = midline_from_points(w, xs[good], xs[good], centre[good],
                               weights=None, spacing=INITIAL_KNOT_SPACING)
    return mid, 0.75 * spread + 1e-12


def _vertex_areas(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """A third of the area of the faces around each vertex (m²)."""
    a = 0.5 * np.linalg.norm(np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]]), axis=1)
    return np.bincount(F.ravel(), weights=np.repeat(a / 3.0, 3), minlength=len(V))


def mirror_midline(V, F, midline: Midline, *, stages=None, iterations: int | None = None
                   ) -> Midline:
    """Refine a midline so that the body is mirror symmetric about it (M20).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices of the bent body (body frame, m).
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    midline : Midline
        First estimate (in the bend plane ``(x, w)``); beyond its ends it continues
        along its end tangents.
    stages : sequence of int, optional
        Knot intervals of the correction spline, coarse to fine (default
        :data:`MIRROR_STAGES`).
    iterations : int, optional
        Most Gauss–Newton iterations per stage (default :data:`MIRROR_ITERATIONS`).

    Returns
    -------
    Midline
        With ``source = "mirror"`` and ``mirror_residual`` (m), the area-weighted
        rms distance of the mirror images (about the result) from the surface.

    Notes
    -----
    A body mirror symmetric about its median plane ``w = 0`` and bent by (P6) in
    the ``(x, w)`` plane is mirror symmetric about its midline in the coordinates
    ``(s, n)`` of that midline.  In the coordinates of an estimate, let the true
    midline be ``n = c(s)``.  To first order in ``c`` and ``c'`` the mirror image
    of a surface point ``(s, n)`` about the true midline is
    ``(s + 2 (n − c) c', 2c − n)``, so the image ``(s, −n)`` about the estimate
    lies off the surface by ``r = 2 c ν_n + 2 n c' ν_s`` along the surface
    normal ``ν`` at its closest point (M20).  ``c`` is a cubic B-spline over the
    arc-length range of the vertices, fitted to all vertices by weighted least
    squares (the vertex area divided by the area in its 1/:data:`MIRROR_BINS` of
    the length, a second-difference penalty :data:`MIRROR_SMOOTHING`); the step
    is cut so that it turns the midline by at most :data:`MIRROR_MAX_TURN` and
    moves it by at most :data:`MIRROR_MAX_SHIFT` L; the midline becomes
    ``B + c N``, refitted and parametrised by arc length.  Closest points by
    libigl's ``point_mesh_squared_distance`` on the body unbent along the
    estimate.
    """
    V, F = checked_mesh(V, F)
    F = np.ascontiguousarray(F, dtype=np.int64)
    w = midline.w
    mid = midline
    stages = tuple(int(k) for k in (MIRROR_STAGES if stages is None else stages))
    iterations = MIRROR_ITERATIONS if iterations is None else int(iterations)
    for stage, n_int in enumerate(stages):
        last_stage = stage == len(stages) - 1
        for it in range(int(iterations)):
            U, _, s = unbend(V, mid)
            lo, hi = float(s.min()), float(s.max())
            Lb = hi - lo
            Um = U.copy()
            Um[:, w] = -Um[:, w]
            d2, fi, Q = igl.point_mesh_squared_distance(Um, U, F)
            nu = np.cross(U[F[fi, 1]] - U[F[fi, 0]], U[F[fi, 2]] - U[F[fi, 0]])
            nu /= np.maximum(np.linalg.norm(nu, axis=1, keepdims=True), 1e-300)
            r = ((Q - Um) * nu).sum(axis=1)
            n = U[:, w]
            keep = np.sqrt(d2) <= MIRROR_REACH * Lb
            a = _vertex_areas(U, F) * keep
            b = np.clip(((s - lo) / Lb * MIRROR_BINS).astype(np.int64), 0, MIRROR_BINS - 1)
            per_bin = np.bincount(b, weights=a, minlength=MIRROR_BINS)
            wt = np.where(per_bin[b] > 0, a / np.where(per_bin[b] > 0, per_bin[b], 1.0), 0.0)
            # cubic B-spline basis of c and c' at the vertices
            knots = np.concatenate([np.full(4, lo), np.linspace(lo, hi, n_int + 1)[1:-1],
                                    np.full(4, hi)])
            nb = len(knots) - 4
            basis = BSpline(knots, np.eye(nb), 3)
            C0, C1 = basis(s), basis.derivative()(s)
            A = 2.0 * (nu[:, w][:, None] * C0 + (n * nu[:, 0])[:, None] * C1)
            D = np.diff(np.eye(nb), n=2, axis=0)
            M = A.T @ (wt[:, None] * A) + MIRROR_SMOOTHING * wt.sum() * (
                D.T @ D + 1e-3 * np.eye(nb))
            coef = np.linalg.solve(M, A.T @ (wt * r))
            grid = np.linspace(lo, hi, 2001)
            c_max = float(np.abs(basis(grid) @ coef).max())
            turn = float(np.abs(basis.derivative()(grid) @ coef).max())
            step = min(1.0, MIRROR_MAX_TURN / max(turn, 1e-300),
                       MIRROR_MAX_SHIFT * Lb / max(c_max, 1e-300))
            s_k = np.linspace(lo, hi, 4 * STATIONS)
            Bk, Tk, _ = mid.at(s_k)
            P = Bk + (step * (basis(s_k) @ coef))[:, None] * np.column_stack([-Tk[:, 1], Tk[:, 0]])
            done = step * c_max <= MIRROR_TOLERANCE * Lb or it == int(iterations) - 1
            mid = midline_from_points(w, s_k, P[:, 0], P[:, 1],
                                       dense=DENSE if (last_stage and done) else MIRROR_DENSE,
                                       source="mirror")
            if done:
                break
    U, _, _ = unbend(V, mid)
    Um = U.copy()
    Um[:, w] = -Um[:, w]
    d2, _, _ = igl.point_mesh_squared_distance(Um, U, F)
    a = _vertex_areas(U, F)
    residual = float(np.sqrt((a * d2).sum() / a.sum()))
    return Midline(w=w, s=mid.s, B=mid.B, T=mid.T, kappa=mid.kappa, source="mirror",
                   mirror_residual=residual)


def find_midline(V, F, *, bend: str | int = "lateral", skeleton=None, stations: int = STATIONS,
                 passes: int | None = None, symmetric: bool | None = None) -> Midline:
    """The midline of a (possibly bent) body in its bend plane.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m): ``x`` roughly nose → tail.
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    bend : {"lateral", "dorsoventral"} or int
        Bend plane (``w`` = ``y`` or ``z``).
    skeleton : array_like, shape (k, 3) or (k, 2), optional
        A midline given as a polyline nose → tail (body frame, or ``(x, w)``
        pairs); used instead of cross-sections.
    stations : int
        Cross-section planes per pass.
    passes : int, optional
        Most cross-section passes (default 6, :data:`DV_PASSES` for a dorsoventral
        bend, whose passes apply :data:`DV_RELAX` of each correction and whose
        sections are centred by :func:`core_centre`): the first across the axis, the others normal
        to the previous midline; they stop when the largest correction no longer
        shrinks.
    symmetric : bool, optional
        Whether the straight body is mirror symmetric about ``w = 0`` (a fish or
        a whale bent sideways): then the midline is refined by mirror symmetry
        (:func:`mirror_midline`, (M20)) from a first estimate by cuts across the
        middle 80 % of the axis; if the mirror images then stay more than
        :data:`MIRROR_RESIDUAL` L (rms) from the surface, the body is taken as
        not symmetric and cross-sections decide.  Default: True for a lateral
        bend, False for a dorsoventral one (a back and a belly are not mirror
        images).

    Returns
    -------
    Midline
        Spanning the vertices' projections (mirror symmetry), from ``TIP_MARGIN``
        L behind the nose to ``TIP_MARGIN`` L before the tail (cross-sections),
        or the skeleton's ends; :meth:`Midline.project` extends it.
    """
    V, F = checked_mesh(V, F)
    w = bend_axis(bend)
    if skeleton is not None:
        return _from_skeleton(skeleton, w)
    tried = math.nan
    if (w == LATERAL) if symmetric is None else symmetric:
        mid, tried = _by_mirror_symmetry(V, F, w, int(stations))
        if mid is not None:
            return mid
    mid = _by_sections(V, F, w, int(stations), passes)
    return Midline(w=w, s=mid.s, B=mid.B, T=mid.T, kappa=mid.kappa, source="sections",
                   mirror_residual=tried)


def _from_skeleton(skeleton, w: int) -> Midline:
    """The midline through a given polyline nose → tail, ``(k, 3)`` or ``(k, 2)`` points."""
    sk = np.asarray(skeleton, dtype=np.float64)
    if sk.ndim != 2 or sk.shape[1] not in (2, 3) or len(sk) < 4:
        raise ConfigError(f"skeleton: expected (k, 3) or (k, 2) points, k >= 4, got {sk.shape}")
    xw = sk if sk.shape[1] == 2 else sk[:, [0, w]]
    seg = np.linalg.norm(np.diff(xw, axis=0), axis=1)
    if not np.all(seg > 0):
        raise ConfigError("skeleton: repeated consecutive points; remove them")
    sigma = np.concatenate([[0.0], np.cumsum(seg)])
    return midline_from_points(w, sigma, xw[:, 0], xw[:, 1], source="skeleton")


def _by_mirror_symmetry(V, F, w: int, stations: int) -> tuple[Midline | None, float]:
    """The midline by (M20) when the body is mirror symmetric about it, and the residual tried.

    Returns the refined midline when its mirror images lie within
    :data:`MIRROR_RESIDUAL` L (rms) of the surface, else None and the smallest residual
    reached (NaN when no first estimate could be made).
    """
    tried = math.nan
    # first estimate by cuts across the axis; if that cannot be made or does not lead
    # to a symmetric result, by cuts across the chord from nose tip to tail tip (a C
    # turning 115° or 135° is then cut within 60° of its midline)
    i0, i1 = int(np.argmin(V[:, 0])), int(np.argmax(V[:, 0]))
    chord = V[i1, [0, w]] - V[i0, [0, w]]
    L = float(V[:, 0].max() - V[:, 0].min())
    for phi in (0.0, math.atan2(chord[1], chord[0])):
        c, sn = math.cos(phi), math.sin(phi)
        Vr = V.copy()
        Vr[:, 0], Vr[:, w] = c * V[:, 0] + sn * V[:, w], -sn * V[:, 0] + c * V[:, w]
        try:
            first, _ = _initial_midline_x(Vr, F, w, stations, trim=INITIAL_TRIM, steep=False)
        except MeshDefectError:
            continue
        rot = np.array([[c, -sn], [sn, c]])
        first = Midline(w=w, s=first.s, B=first.B @ rot.T, T=first.T @ rot.T,
                        kappa=first.kappa)
        mid = mirror_midline(V, F, first)
        if mid.mirror_residual <= MIRROR_RESIDUAL * L:
            return mid, tried
        tried = min(mid.mirror_residual, tried) if tried == tried else mid.mirror_residual
    return None, tried


def _by_sections(V, F, w: int, stations: int, passes: int | None) -> Midline:
    """The midline through the centres of cross-sections: across the axis, then normal to it.

    Each pass after the first cuts normal to the previous midline and moves it by
    :data:`DV_RELAX` (dorsoventral) or all of the sections' offsets; the passes stop
    when the largest correction no longer shrinks, keeping the midline measured best.
    """
    mid, radius = _initial_midline_x(V, F, w, stations)
    best, previous = np.inf, mid
    if passes is None:
        passes = DV_PASSES if w == 2 else 6
    relax = DV_RELAX if w == 2 else 1.0
    for _ in range(int(passes) - 1):
        # stations from tip to tip of the body as projected on the current midline
        # (which continues along its end tangents), less the tip margins
        s_v, _, _ = mid.project(V[:, [0, w]])
        lo, hi = float(s_v.min()), float(s_v.max())
        margin = TIP_MARGIN * (hi - lo)
        s_k = np.linspace(lo + margin, hi - margin, stations)
        B, T, _ = mid.at(s_k)
        N = np.column_stack([-T[:, 1], T[:, 0]])
        sec = section_centroids(V, F, *mid.normal_planes(s_k), radius=radius, core=w == 2)
        centre = sec.core if w == 2 else sec.offset
        good = np.isfinite(centre)
        if good.sum() < 8:
            break
        # The largest correction away from the tips (the middle 80 %) measures how far the
        # current midline is off; once it stops shrinking (the tip sections are tiny and
        # noisy) keep the midline that was measured best.
        interior = good & (np.abs(np.linspace(-1.0, 1.0, len(s_k))) <= 0.8)
        change = float(np.abs(centre[interior]).max()) if interior.any() else np.inf
        if change >= best:
            mid = previous
            break
        best, previous = change, mid
        P = B[good] + (relax * centre[good])[:, None] * N[good]
        mid = midline_from_points(w, s_k[good], P[:, 0], P[:, 1],
                                   weights=None)
        if change <= 1e-7 * mid.length:
            break
    return mid
