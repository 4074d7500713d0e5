"""Plane cuts of a closed mesh: the area centroid of each section and its thick part's centre.

The centroid of a planar cut of a closed, outward-oriented mesh follows from its
boundary segments alone (the shoelace sums of Green's theorem), once each segment is
oriented by its face normal, so no chaining of segments into polygons is needed
(:func:`section_centroids`).  For a dorsoventral bend a dorsal fin stands in the bend
plane: a section is then centred on its thick part instead (:func:`core_centre`,
(M21)), from the chords across the median line (METHODS §2.5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from undulate.errors import ConfigError, MeshDefectError

#: Fin-robust section centre (M21) for dorsoventral bends: chords across the median line
#: shorter than this fraction of their median weigh nothing (a fin thinner than that adds
#: nothing), and longer ones weigh at most the median less this fraction.
CORE_TRIM = 0.5
#: Levels along the bend direction at which the chord across the median line is taken.
CORE_LEVELS = 200


def checked_mesh(V, F) -> tuple[np.ndarray, np.ndarray]:
    """``V`` as float64 (n, 3) and ``F`` as integers (m, 3) indexing it, or the error that says why.

    Raises
    ------
    ConfigError
        A shape, an integer type or a face index is wrong.
    MeshDefectError
        A vertex is not finite.
    """
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F)
    if V.ndim != 2 or V.shape[1] != 3:
        raise ConfigError(f"vertices must have shape (n, 3), got {V.shape}")
    if F.ndim != 2 or F.shape[1] != 3 or not np.issubdtype(F.dtype, np.integer):
        raise ConfigError(f"faces must be integers of shape (m, 3), got {F.dtype} {F.shape}")
    if F.size and (F.min() < 0 or F.max() >= len(V)):
        raise ConfigError("faces refer to vertices that do not exist")
    if not np.all(np.isfinite(V)):
        raise MeshDefectError("vertices are not all finite; repair the mesh first")
    return V, F


@dataclass(frozen=True)
class Sections:
    """Area centroids of plane cuts of a closed mesh.

    Attributes
    ----------
    offset : ndarray, shape (K,)
        Centroid coordinate along the in-plane bend direction (m), relative to
        each plane's origin; NaN where a plane cut nothing.
    area : ndarray, shape (K,)
        Section area (m²), 0 where empty.
    lo, hi : ndarray, shape (K,)
        Smallest and largest extent of the section along the bend direction (m).
    core : ndarray, shape (K,) or None
        Fin-robust centre along the bend direction (m, relative to the plane's
        origin, :func:`core_centre`) when asked for, else None.
    """

    offset: np.ndarray
    area: np.ndarray
    lo: np.ndarray
    hi: np.ndarray
    core: np.ndarray | None = None


def core_centre(pa, pb, qa, qb, b_mid: float, *,
                trim: float = None, levels: int = None) -> float:
    """Fin-robust centre of a section along ``a`` (M21): the centroid of its thick part.

    Parameters
    ----------
    pa, pb, qa, qb : ndarray, shape (c,)
        Ends of the section's boundary segments in the plane's coordinates ``(a, b)`` (m),
        in any orientation.
    b_mid : float
        ``b`` of the median line (m): the chord at each level is the one through it.
    trim : float, optional
        Fraction ``τ`` of the median chord below which a level weighs nothing
        (default :data:`CORE_TRIM`).
    levels : int, optional
        Levels along ``a`` (default :data:`CORE_LEVELS`).

    Returns
    -------
    float
        ``∫ a g(a) da / ∫ g(a) da`` (m) with ``g = clip(t, τ m, m) − τ m`` (M21):
        ``t(a)`` the length of the chord across the median line at height ``a`` (0
        where the median line is outside the section), ``m`` the median of ``t`` over
        the levels inside; NaN when nothing is left.

    Notes
    -----
    A fin in the bend plane is a plate thinner than ``τ m``: it adds nothing.
    Flippers joined to the body lengthen the chords at their height; the cap at
    ``m`` keeps those levels from weighing more than the body's (a cap at the largest
    chord let the low-poly dolphin's flippers pull the midline down, METHODS §2.5).
    A section symmetric about ``a = ā`` gives ``ā`` (up to the midpoint rule over
    ``levels`` levels).
    """
    trim = CORE_TRIM if trim is None else float(trim)
    m = CORE_LEVELS if levels is None else int(levels)
    lo = float(min(pa.min(), qa.min()))
    hi = float(max(pa.max(), qa.max()))
    if not hi > lo:
        return math.nan
    h = (hi - lo) / m
    a = lo + (np.arange(m) + 0.5) * h  # (m,)
    da = (qa - pa)[:, None]
    crosses = (pa[:, None] - a[None, :]) * (qa[:, None] - a[None, :]) < 0  # (c, m)
    lam = np.where(crosses, (a[None, :] - pa[:, None]) / np.where(crosses, da, 1.0), 0.0)
    b = pb[:, None] + lam * (qb - pb)[:, None]
    above = crosses & (b > b_mid)
    up = np.where(above, b, np.inf).min(axis=0)
    down = np.where(crosses & (b <= b_mid), b, -np.inf).max(axis=0)
    inside = (above.sum(axis=0) % 2 == 1) & np.isfinite(up) & np.isfinite(down)
    t = np.where(inside, up - down, 0.0)
    inner = t[t > 0]
    if not inner.size:
        return math.nan
    med = float(np.median(inner))
    g = np.clip(t, trim * med, med) - trim * med
    tot = g.sum()
    return float((a * g).sum() / tot) if tot > 0 else math.nan


def section_centroids(V, F, origins, normals, bend_dirs, *, radius: float | None = None,
                      core: bool = False) -> Sections:
    """Centroids of the cuts of a closed, outward mesh by planes, from boundary segments.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices (m).
    F : ndarray of int, shape (m, 3)
        Faces, closed and outward.
    origins : ndarray, shape (K, 3)
        A point on each plane (m).
    normals : ndarray, shape (K, 3)
        Unit plane normals.
    bend_dirs : ndarray, shape (K, 3)
        Unit in-plane directions along which the centroid offset is returned
        (perpendicular to the normals).
    radius : float, optional
        Keep only segments whose midpoint lies within this distance of the
        plane's origin (m); default all.
    core : bool
        Also give the fin-robust centre of each section (:func:`core_centre`, (M21)),
        the median line at the section's area centroid across the bend direction.

    Returns
    -------
    Sections

    Notes
    -----
    With in-plane coordinates ``(a, b)`` (``a`` along ``bend_dirs``, ``b`` =
    normal × a), a segment of a cut face is oriented so that the in-plane part
    ``m`` of the face's outward normal lies on its right: direction
    ``(−m_b, m_a)``.  Then Green's theorem gives the section's area
    ``A = ½ Σ (a_p b_q − a_q b_p)`` and first moment
    ``A ā = ⅙ Σ (a_p + a_q)(a_p b_q − a_q b_p)`` exactly for the polygonal cut.
    One pass over the faces per plane (the planes are few, the faces vectorised).
    """
    V, F = checked_mesh(V, F)
    origins = np.atleast_2d(np.asarray(origins, dtype=np.float64))
    normals = np.atleast_2d(np.asarray(normals, dtype=np.float64))
    bend_dirs = np.atleast_2d(np.asarray(bend_dirs, dtype=np.float64))
    K = len(origins)
    out = np.full(K, np.nan), np.zeros(K), np.full(K, np.nan), np.full(K, np.nan)
    cores = np.full(K, np.nan)
    for k in range(K):
        nrm, a_dir = normals[k], bend_dirs[k]
        b_dir = np.cross(nrm, a_dir)
        pos = (V @ nrm - origins[k] @ nrm) > 0  # side of each vertex
        pf = pos[F]
        cut = np.flatnonzero(pf.any(axis=1) & ~pf.all(axis=1))
        if not cut.size:
            continue
        Pc = V[F[cut]]  # (c, 3, 3)
        dc = (Pc - origins[k]) @ nrm
        nc = np.cross(Pc[:, 1] - Pc[:, 0], Pc[:, 2] - Pc[:, 0])
        pts = []
        # the two edges whose ends lie on different sides give the segment's ends
        for i, j in ((0, 1), (1, 2), (2, 0)):
            di, dj = dc[:, i], dc[:, j]
            crosses = (di > 0) != (dj > 0)
            lam = np.where(crosses, di / np.where(crosses, di - dj, 1.0), np.nan)
            pts.append(Pc[:, i] + lam[:, None] * (Pc[:, j] - Pc[:, i]))
        pts = np.stack(pts, axis=1)  # (c, 3, 3), NaN on the edge that does not cross
        ok = ~np.isnan(pts[:, :, 0])
        order = np.argsort(~ok, axis=1, kind="stable")[:, :2]
        p = np.take_along_axis(pts, order[:, :1, None], axis=1)[:, 0]
        q = np.take_along_axis(pts, order[:, 1:2, None], axis=1)[:, 0]
        if radius is not None:
            near = np.linalg.norm(0.5 * (p + q) - origins[k], axis=1) <= radius
            p, q, nc = p[near], q[near], nc[near]
            if not len(p):
                continue
        pa, pb = (p - origins[k]) @ a_dir, (p - origins[k]) @ b_dir
        qa, qb = (q - origins[k]) @ a_dir, (q - origins[k]) @ b_dir
        ma, mb = nc @ a_dir, nc @ b_dir
        flip = (qa - pa) * (-mb) + (qb - pb) * ma < 0
        pa, qa = np.where(flip, qa, pa), np.where(flip, pa, qa)
        pb, qb = np.where(flip, qb, pb), np.where(flip, pb, qb)
        cross = pa * qb - qa * pb
        area = 0.5 * cross.sum()
        if not abs(area) > 0:
            continue
        out[0][k] = ((pa + qa) * cross).sum() / (6.0 * area)
        out[1][k] = abs(area)
        ext = np.concatenate([pa, qa])
        out[2][k], out[3][k] = ext.min(), ext.max()
        if core:
            b_bar = ((pb + qb) * cross).sum() / (6.0 * area)
            cores[k] = core_centre(pa, pb, qa, qb, b_bar)
    return Sections(offset=out[0], area=out[1], lo=out[2], hi=out[3],
                    core=cores if core else None)


def axial_cuts(V, F, xs, w: int) -> tuple[Sections, np.ndarray]:
    """The cuts ``x = const`` at ``xs`` and the centre of each along the bend axis ``w``.

    Parameters
    ----------
    V, F : ndarray
        The closed, outward mesh in the body frame.
    xs : ndarray, shape (K,)
        Where the planes cut the ``x`` axis.
    w : int
        Bend coordinate index, 1 (lateral) or 2 (dorsoventral).

    Returns
    -------
    sections : Sections
        The cuts (:func:`section_centroids`).
    centre : ndarray, shape (K,)
        Each cut's centre along ``w`` (m): its area centroid for a lateral bend, its
        thick part's centre (:func:`core_centre`, (M21)) for a dorsoventral one, where a
        dorsal fin stands in the bend plane; NaN where a plane cut nothing.
    """
    xs = np.asarray(xs, dtype=np.float64)
    ex = np.zeros((len(xs), 3))
    ex[:, 0] = 1.0
    ew = np.zeros((len(xs), 3))
    ew[:, w] = 1.0
    origins = np.zeros((len(xs), 3))
    origins[:, 0] = xs
    sec = section_centroids(V, F, origins, ex, ew, core=w == 2)
    return sec, (sec.core if w == 2 else sec.offset)
