"""Straighten a bent body: find its midline in the bend plane and unbend it (METHODS §2.5).

A model drawn mid-stroke, or an arched dolphin, is not the straight prone body the
flexible methods start from.  Bending maps a prone point at arc length ``s`` along
the backbone and normal offset ``n`` to ``B(s) + n N(s)`` (P6); a bent body is
unbent by the inverse of that length-preserving map,

    P  ↦  (x_0 + s, n),        s, n  such that  P = B(s) + n N(s),

in the bend plane ``(x, w)`` (``w`` is ``y`` for a lateral bend, ``z`` for a
dorsoventral one), the third coordinate carried unchanged.  The midline keeps its
length, and the volume element changes by ``1/(1 − κ n)``, odd in ``n`` to first
order, so a body whose sections are symmetric about the midline keeps its volume.

The midline ``B`` is found by mirror symmetry (lateral bends, (M20)), by
cross-sections (dorsoventral bends, or a body that is not mirror symmetric, centred on
their thick part for a dorsoventral one, (M21)), or given as a skeleton
(:func:`undulate.body.midline.find.find_midline`); the map and its inverse are
:func:`undulate.body.midline.curve.bend_along` and
:func:`undulate.body.midline.curve.unbend`.

Where it cannot unbend without folding: the inverse map stretches a concave-side
fibre by ``1/(1 − κ n)``; where a section reaches ``κ n ≥ 1`` (the part sticks
out beyond the centre of curvature) no unbending is one-to-one.  The module
reports those stations, and the faces whose orientation flips in the result.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from undulate.body.midline.curve import DENSE, Midline, unbend
from undulate.body.midline.find import STATIONS, bend_axis, find_midline
from undulate.body.midline.sections import checked_mesh, section_centroids
from undulate.errors import MeshDefectError
from undulate.mesh.measures import volume

#: Largest distance (fraction of L) of the midline found again on a body straightened
#: from its cross-sections from the straight line ``w = 0`` (middle 90 %); beyond it the
#: result is refused.  Cuts across the axis of a straight body symmetric in ``w`` centre
#: exactly, so this measures what the straightening left bent.
STRAIGHT_RESIDUAL = 0.02
#: Fraction of the midline (centred) over which the reported curvature is taken.
CURVATURE_SPAN = 0.9


@dataclass(frozen=True)
class FoldStation:
    """A place where unbending would fold: ``κ n ≥ 1`` on the concave side.

    Attributes
    ----------
    x_over_L : float
        Position along the straightened body (0 nose, 1 tail).
    side : int
        +1 if the part reaching past the centre of curvature is on the ``+w``
        side, −1 on the ``−w`` side.
    kn : float
        Largest ``κ n`` there.
    """

    x_over_L: float
    side: int
    kn: float


@dataclass(frozen=True)
class Straightening:
    """A straightened body and what changed.

    Attributes
    ----------
    V : ndarray, shape (n, 3)
        Straightened vertices: nose tip at ``x = 0``, the midline on ``w = 0``.
    w : int
        Bend coordinate index.
    midline : Midline
        The midline found on the input.
    curvature_before : float
        Largest ``|κ|`` of the input's midline over its middle 90 % (1/m).
    curvature_after : float
        The same for the midline found again on the result (1/m); NaN when the
        result folds so much that no midline is found.
    length_before : float
        Polyline length of the input's midline between the projections of the
        nose and tail tips (m).
    length_after : float
        Nose-to-tail extent of the result along ``x`` (m).
    volume_before, volume_after : float
        Enclosed volumes (m³).
    folds : tuple of FoldStation
        Stations with ``κ n ≥ 1`` (merged runs), empty when it unbends cleanly.
    fold_vertices : ndarray of bool, shape (n,)
        Vertices with ``κ n ≥ 1`` at their own projection.
    flipped_faces : int
        Faces whose normal turned by more than 90° relative to the input after
        removing the midline's local rotation.
    """

    V: np.ndarray
    w: int
    midline: Midline
    curvature_before: float
    curvature_after: float
    length_before: float
    length_after: float
    volume_before: float
    volume_after: float
    folds: tuple
    fold_vertices: np.ndarray
    flipped_faces: int

    @property
    def length_change(self) -> float:
        """Relative length change ``(L_after − L_before)/L_before``."""
        return (self.length_after - self.length_before) / self.length_before

    @property
    def volume_change(self) -> float:
        """Relative volume change ``(V_after − V_before)/V_before``."""
        return (self.volume_after - self.volume_before) / self.volume_before

    @property
    def clean(self) -> bool:
        """True when no station folds and no face flipped."""
        return not self.folds and self.flipped_faces == 0

    @property
    def summary(self) -> str:
        """One line: curvature before → after, length and volume change, folds."""
        L = self.length_before
        folds = "no folds" if self.clean else (
            f"{len(self.folds)} fold place(s), {self.flipped_faces} flipped faces")
        return (f"straightened: max |κ|·L {self.curvature_before * L:.3g} → "
                f"{self.curvature_after * L:.3g}, length {100 * self.length_change:+.2g} %, "
                f"volume {100 * self.volume_change:+.2g} %, {folds}")

    @property
    def details(self) -> tuple[str, ...]:
        """The lines of :meth:`report` as a tuple."""
        return tuple(self.report())

    def report(self) -> list[str]:
        """Lines for the terminal: curvature, length and volume change, folds."""
        L = self.length_before
        lines = [
            f"midline curvature max |κ|·L: {self.curvature_before * L:.4g} before, "
            f"{self.curvature_after * L:.4g} after",
            f"length {self.length_before:.6g} m → {self.length_after:.6g} m "
            f"({100 * self.length_change:+.3g} %), volume {self.volume_before:.6g} m³ → "
            f"{self.volume_after:.6g} m³ ({100 * self.volume_change:+.3g} %)",
        ]
        m = self.midline
        if m.source == "mirror":
            lines.append(f"midline from mirror symmetry (M20): the mirror images lie within "
                         f"{m.mirror_residual / L:.2g} L (rms) of the surface")
        elif m.source == "sections":
            tried = ("" if not math.isfinite(m.mirror_residual) else
                     f" (mirror symmetry left {m.mirror_residual / L:.2g} L rms: not symmetric)")
            lines.append(f"midline from cross-sections{tried}")
        elif m.source == "skeleton":
            lines.append("midline from the skeleton given")
        if self.clean:
            lines.append("unbent without folding")
        for f in self.folds:
            lines.append(
                f"cannot unbend without folding at x/L = {f.x_over_L:.3f} "
                f"({'+' if f.side > 0 else '-'}{'yz'[self.w - 1]} side): κ·n = {f.kn:.3g} ≥ 1, "
                "the part reaches past the centre of curvature"
            )
        if self.flipped_faces:
            lines.append(f"{self.flipped_faces} faces flipped in the straightened mesh")
        return lines


def _fold_runs(xl: np.ndarray, side: np.ndarray, kn: np.ndarray, gap: float = 0.01) -> tuple:
    """Merge fold vertices into stations: per side, runs of ``x/L`` closer than ``gap``."""
    out = []
    for sd in (-1, 1):
        m = side == sd
        if not m.any():
            continue
        order = np.argsort(xl[m])
        x, k = xl[m][order], kn[m][order]
        breaks = np.flatnonzero(np.diff(x) > gap) + 1
        for run_x, run_k in zip(np.split(x, breaks), np.split(k, breaks), strict=True):
            j = int(np.argmax(run_k))
            out.append(FoldStation(x_over_L=float(run_x[j]), side=sd, kn=float(run_k[j])))
    return tuple(sorted(out, key=lambda f: f.x_over_L))


def concave_reach(V, F, midline: Midline, *, radius: float, stations: int = STATIONS
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """How far each section normal to the midline reaches on its concave side, times ``κ``.

    Parameters
    ----------
    V, F : ndarray
        The bent mesh (body frame, m) and its faces.
    midline : Midline
        Its midline.
    radius : float
        Segments further than this from the midline point are ignored (m).
    stations : int
        Sections along the midline.

    Returns
    -------
    s : ndarray, shape (K,)
        Arc length of the sections (m).
    side : ndarray of int, shape (K,)
        ``+1`` when the concave side is ``+N`` (``κ > 0``), ``−1`` otherwise.
    kn : ndarray, shape (K,)
        ``κ · n_reach`` with ``n_reach`` the section's extent on the concave side
        (0 for empty sections).  Unbending folds where ``kn >= 1`` (METHODS §2.2).
    """
    s_k = np.linspace(midline.s[0], midline.s[-1], int(stations))
    _, _, k = midline.at(s_k)
    sec = section_centroids(V, F, *midline.normal_planes(s_k), radius=radius)
    reach = np.where(k > 0, sec.hi, -sec.lo)
    kn = np.where(np.isfinite(reach), np.abs(k) * np.nan_to_num(reach), 0.0)
    return s_k, np.where(k > 0, 1, -1), kn


def _inner_curvature(midline: Midline) -> float:
    """Largest ``|κ|`` over the middle :data:`CURVATURE_SPAN` of the midline (1/m).

    The fitted curve's last few per cent at each tip rest on tiny sections and
    carry spurious curvature; the report leaves them out.
    """
    u = (midline.s - midline.s[0]) / midline.length
    inner = np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN
    return float(np.abs(midline.kappa[inner]).max())


def straighten(V, F, *, bend: str | int = "lateral", skeleton=None, stations: int = STATIONS,
               passes: int | None = None) -> Straightening:
    """Unbend a bent body into a straight prone one of the same length (METHODS §2.2).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m), ``x`` roughly nose → tail.
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    bend : {"lateral", "dorsoventral"} or int
        Plane of the bend.
    skeleton : array_like, optional
        The midline as a polyline nose → tail instead of cross-sections
        (:func:`find_midline`).
    stations, passes : int
        Cross-section stations and passes (:func:`find_midline`).

    Returns
    -------
    Straightening
        The straight body (nose at ``x = 0``, midline on ``w = 0``) with the
        curvature, length and volume before and after and where it folds.

    Notes
    -----
    Inverse of (M3)/(P6): a point at arc length ``s`` and normal offset ``n`` of
    the midline goes to ``(s − s_nose, n)``; ``s_nose`` is the smallest ``s``
    over the vertices (the nose tip).  Fold criterion ``κ n ≥ 1`` per vertex,
    and a face check: a face's normal, rotated back by the midline angle at its
    centroid, against the straightened face's normal.
    """
    V, F = checked_mesh(V, F)
    w = bend_axis(bend)
    mid = find_midline(V, F, bend=w, skeleton=skeleton, stations=stations, passes=passes)
    U, kn, s = unbend(V, mid)
    s_nose = float(s.min())
    U[:, 0] -= s_nose
    L_after = float(U[:, 0].max())
    # length before: the midline's polyline between the nose and tail projections
    sl = np.linspace(s_nose, float(s.max()), DENSE)
    Bl, _, _ = mid.at(sl)
    L_before = float(np.linalg.norm(np.diff(Bl, axis=0), axis=1).sum())
    # folds: sections reaching past the centre of curvature, vertices, and flipped faces
    bad = kn >= 1.0
    side = np.sign(U[:, w]).astype(int)
    st_s, st_side, st_kn = concave_reach(V, F, mid, radius=1.5 * float(np.abs(U[:, w]).max()),
                                         stations=stations)
    # the spline's tips carry spurious curvature: judge the middle CURVATURE_SPAN only
    u = (st_s - mid.s[0]) / mid.length
    hit = (st_kn >= 1.0) & (np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN)
    xl = np.concatenate([U[bad, 0] / L_after, (st_s[hit] - s_nose) / L_after])
    folds = _fold_runs(xl, np.concatenate([side[bad], st_side[hit]]),
                       np.concatenate([kn[bad], st_kn[hit]])) if xl.size else ()
    n0 = np.cross(V[F[:, 1]] - V[F[:, 0]], V[F[:, 2]] - V[F[:, 0]])
    n1 = np.cross(U[F[:, 1]] - U[F[:, 0]], U[F[:, 2]] - U[F[:, 0]])
    sc = s[F].mean(axis=1)
    _, T, _ = mid.at(sc)
    c, sn = T[:, 0], T[:, 1]  # rotation by −θ in the (x, w) plane
    r = n0.copy()
    r[:, 0] = c * n0[:, 0] + sn * n0[:, w]
    r[:, w] = -sn * n0[:, 0] + c * n0[:, w]
    flipped = int(((r * n1).sum(axis=1) < 0).sum())
    try:
        again = find_midline(U, F, bend=w, stations=stations, passes=1, symmetric=False)
        curvature_after = _inner_curvature(again)
        u = (again.s - again.s[0]) / again.length
        residual = float(np.abs(again.B[np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN, 1]).max())
    except MeshDefectError:  # the result folds too much to be cut across its axis
        curvature_after = residual = math.nan
    if skeleton is None and not residual <= STRAIGHT_RESIDUAL * L_after:
        raise MeshDefectError(
            f"straightening from cross-sections failed: the midline of the result still "
            f"departs {residual / L_after:.3g} L from a straight line (more than "
            f"{STRAIGHT_RESIDUAL} L); wide fins or a head cut obliquely mislead the sections: "
            "give the midline as a skeleton (body.skeleton, nose to tail)"
        )
    return Straightening(
        V=U, w=w, midline=mid,
        curvature_before=_inner_curvature(mid),
        curvature_after=curvature_after,
        length_before=L_before, length_after=L_after,
        volume_before=volume(V, F), volume_after=volume(U, F),
        folds=folds, fold_vertices=bad, flipped_faces=flipped,
    )


def straighten_mesh(V, F, *, bend: str | int = "lateral", skeleton=None
                    ) -> tuple[np.ndarray, np.ndarray, Straightening]:
    """:func:`straighten` as a mesh transform: ``(V, F) -> (V', F, report)``.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m).
    F : ndarray of int, shape (m, 3)
        Faces (unchanged).
    bend : {"lateral", "dorsoventral"} or int
        Bend plane.
    skeleton : array_like, optional
        Midline polyline nose → tail.

    Returns
    -------
    V : ndarray, shape (n, 3)
        Straightened vertices.
    F : ndarray
        The faces, as given.
    report : Straightening
        With ``summary`` (one line) and ``details`` (lines).
    """
    r = straighten(V, F, bend=bend, skeleton=skeleton)
    return r.V, np.asarray(F), r
