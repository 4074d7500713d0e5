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

import dataclasses
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from undulate.body.midline.curve import DENSE, Midline, unbend
from undulate.body.midline.find import SKELETON_HINT, STATIONS, bend_axis, find_midline
from undulate.body.midline.sections import axial_cuts, checked_mesh, section_centroids
from undulate.errors import ConfigError, MeshDefectError
from undulate.inputs import read_input_text
from undulate.mesh.measures import volume

#: Largest distance (fraction of L) of the midline found again on a body straightened
#: from its cross-sections from the straight line ``w = 0`` (middle 90 %); beyond it the
#: result is refused.  Cuts across the axis of a straight body symmetric in ``w`` centre
#: exactly, so this measures what the straightening left bent.
STRAIGHT_RESIDUAL = 0.02
#: Fraction of the midline (centred) over which the reported curvature is taken.
CURVATURE_SPAN = 0.9
#: A body whose principal axis lies more than this angle (rad) off ``x`` in the bend plane
#: is rotated onto it before its midline is sought (cuts across ``x`` would meet a body
#: tilted 30° obliquely: the arched dolphin read κL = 484); below it the passes normal to
#: the midline correct the tilt and the body is cut as given.
TILT_MIN = math.radians(15.0)
#: ... and at most this angle: a principal axis further off ``x`` says nothing of which end
#: is the nose (a body bent into a U lies across its own axis, −85° on the built-in trout,
#: and came back head to tail), so such a body is cut as given (and refused).
TILT_MAX = math.radians(75.0)
#: A skeleton whose points lie farther than this fraction of the body's longest extent
#: outside its bounding box, or whose length is not within these factors of that extent,
#: is not a midline of this body (another unit or frame).
SKELETON_REACH = 0.1
SKELETON_LENGTH = (0.5, 3.0)
#: A body whose cut centres depart from their chord by more than this fraction of its
#: length (:func:`arch`) is straightened by ``prepare`` without being asked.  Chosen on the
#: survey's meshes: the straight sharks measure at most 0.0003 L, the bent fish 0.075 L
#: and more, the arched whales 0.116 L and 0.201 L.
ARCH_BOUND = 0.02
#: Cuts across ``x`` over the middle :data:`CURVATURE_SPAN` of the body for :func:`arch`.
ARCH_STATIONS = 80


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
        result folds so much that no midline is found, or, along a skeleton given, when
        the midline the sections find on the result departs more than
        ``STRAIGHT_RESIDUAL`` from a line (they misread the body, so their curvature is
        not the result's).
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
    tilt : float
        Angle (rad) of the body's principal axis from ``x`` in the bend plane; the
        midline was sought on the body rotated by ``−tilt`` onto that axis (0 when it
        was within :data:`TILT_MIN`, or a skeleton was given).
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
    tilt: float = 0.0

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
        turned = f" (turned {math.degrees(self.tilt):+.1f}° onto its axis)" if self.tilt else ""
        return (f"straightened{turned}: max |κ|·L {self.curvature_before * L:.3g} → "
                f"{_after(self.curvature_after * L, '.3g')}, length "
                f"{100 * self.length_change:+.2g} %, volume {100 * self.volume_change:+.2g} %, "
                f"{folds}")

    @property
    def details(self) -> tuple[str, ...]:
        """The lines of :meth:`report` as a tuple."""
        return tuple(self.report())

    def report(self) -> list[str]:
        """Lines for the terminal: curvature, length and volume change, folds."""
        L = self.length_before
        lines = [
            f"midline curvature max |κ|·L: {self.curvature_before * L:.4g} before, "
            f"{_after(self.curvature_after * L, '.4g')} after",
            f"length {self.length_before:.6g} m → {self.length_after:.6g} m "
            f"({100 * self.length_change:+.3g} %), volume {self.volume_before:.6g} m³ → "
            f"{self.volume_after:.6g} m³ ({100 * self.volume_change:+.3g} %)",
        ]
        if self.tilt:
            lines.append(f"rotated onto its own axis: the principal axis of the surface lay "
                         f"{math.degrees(self.tilt):+.1f}° off x in the x-{'yz'[self.w - 1]} "
                         "plane (the sections were cut across that axis)")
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


def _after(kl: float, spec: str) -> str:
    """The curvature after, or why it is not given (NaN: the sections find no midline)."""
    if math.isnan(kl):
        return "not measured (the cross-sections find no midline on the result)"
    return format(kl, spec)


def _inner_curvature(midline: Midline) -> float:
    """Largest ``|κ|`` over the middle :data:`CURVATURE_SPAN` of the midline (1/m).

    The fitted curve's last few per cent at each tip rest on tiny sections and
    carry spurious curvature; the report leaves them out.
    """
    u = (midline.s - midline.s[0]) / midline.length
    inner = np.abs(u - 0.5) <= 0.5 * CURVATURE_SPAN
    return float(np.abs(midline.kappa[inner]).max())


def principal_tilt(V, F, w: int) -> float:
    """Angle (rad) from ``+x`` of the surface's principal axis in the bend plane ``(x, w)``.

    Parameters
    ----------
    V, F : ndarray
        A closed mesh.
    w : int
        Bend coordinate index.

    Returns
    -------
    float
        In ``(−π/2, π/2]``: the direction of largest area-weighted second moment of the
        face centroids in the ``(x, w)`` plane, turned to point along ``+x``.  A body
        mirror symmetric about ``w = 0`` gives 0 (to round-off).
    """
    P = V[F]
    a = 0.5 * np.linalg.norm(np.cross(P[:, 1] - P[:, 0], P[:, 2] - P[:, 0]), axis=1)
    c = P.mean(axis=1)[:, [0, w]]
    if not a.sum() > 0:
        return 0.0
    d = c - (a[:, None] * c).sum(axis=0) / a.sum()
    C = (a[:, None, None] * d[:, :, None] * d[:, None, :]).sum(axis=0)
    e = np.linalg.eigh(C)[1][:, -1]
    if e[0] < 0 or (e[0] == 0 and e[1] < 0):
        e = -e
    return float(math.atan2(e[1], e[0]))


def _turned(V: np.ndarray, w: int, phi: float) -> np.ndarray:
    """``V`` rotated by ``phi`` (rad) in the ``(x, w)`` plane."""
    c, sn = math.cos(phi), math.sin(phi)
    R = V.copy()
    R[:, 0], R[:, w] = c * V[:, 0] - sn * V[:, w], sn * V[:, 0] + c * V[:, w]
    return R


def _turned_midline(mid: Midline, phi: float) -> Midline:
    """The midline rotated by ``phi`` (rad) in its plane (curvature unchanged)."""
    rot = np.array([[math.cos(phi), -math.sin(phi)], [math.sin(phi), math.cos(phi)]])
    return dataclasses.replace(mid, B=mid.B @ rot.T, T=mid.T @ rot.T)


def _tilted_midline(V, F, w: int, *, stations: int, passes) -> tuple[Midline, float]:
    """The midline sought on the body rotated onto its principal axis, in the input frame.

    Rotates by ``−tilt`` (:func:`principal_tilt`) when the tilt lies between
    :data:`TILT_MIN` and :data:`TILT_MAX` and, should that fail, tries the body as given;
    returns the midline (rotated back) and the tilt used.

    Raises
    ------
    MeshDefectError
        From the first attempt when no attempt finds a midline.
    """
    tilt = principal_tilt(V, F, w)
    tries = (tilt, 0.0) if TILT_MIN < abs(tilt) <= TILT_MAX else (0.0,)
    first = None
    for phi in tries:
        try:
            mid = find_midline(_turned(V, w, -phi), F, bend=w, stations=stations, passes=passes)
        except MeshDefectError as exc:
            first = first or exc
            continue
        return (_turned_midline(mid, phi) if phi else mid), phi
    raise first


def _checked_skeleton(skeleton, V: np.ndarray) -> np.ndarray:
    """The skeleton as float points, refused when it cannot be a midline of ``V``.

    Raises
    ------
    ConfigError
        Not finite, or lying outside the body or of a length unlike it (another unit
        or frame): :data:`SKELETON_REACH`, :data:`SKELETON_LENGTH`.
    """
    sk = np.asarray(skeleton, dtype=np.float64)
    if sk.ndim != 2 or sk.shape[1] not in (2, 3) or len(sk) < 4:
        raise ConfigError(f"skeleton: expected (k, 3) or (k, 2) points, k >= 4, got {sk.shape}")
    if not np.all(np.isfinite(sk)):
        raise ConfigError("skeleton: points are not all finite")
    if not np.all(np.linalg.norm(np.diff(sk, axis=0), axis=1) > 0):
        raise ConfigError("skeleton: repeated consecutive points; remove them")
    if sk.shape[1] == 3:
        lo, hi = V.min(axis=0), V.max(axis=0)
        ext = float((hi - lo).max())
        out = float(np.max(np.maximum(lo - sk, sk - hi)))
        length = float(np.linalg.norm(np.diff(sk, axis=0), axis=1).sum())
        if out > SKELETON_REACH * ext or not (
                SKELETON_LENGTH[0] * ext <= length <= SKELETON_LENGTH[1] * ext):
            raise ConfigError(
                f"skeleton: it does not lie along the body (length {length:.4g}, up to "
                f"{max(out, 0.0):.4g} outside the mesh, whose longest extent is {ext:.4g}); "
                "give its points in the mesh file's own coordinates and unit, nose to tail")
    return sk


def straighten(V, F, *, bend: str | int = "lateral", skeleton=None, stations: int = STATIONS,
               passes: int | None = None) -> Straightening:
    """Unbend a bent body into a straight prone one of the same length (METHODS §2.2).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame (m), ``x`` roughly nose → tail; a body tilted off
        ``x`` in the bend plane is rotated onto its principal axis to find its midline
        (:data:`TILT_MIN`).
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
        curvature, length and volume before and after, where it folds and the tilt.

    Raises
    ------
    MeshDefectError
        No midline can be found, or the result is not straight: one line with the
        way forward (a skeleton); never another exception for a mesh that passes
        :func:`checked_mesh`.
    ConfigError
        A bad bend plane or skeleton.

    Notes
    -----
    Inverse of (M3)/(P6): a point at arc length ``s`` and normal offset ``n`` of
    the midline goes to ``(s − s_nose, n)``; ``s_nose`` is the smallest ``s``
    over the vertices (the nose tip).  Fold criterion ``κ n ≥ 1`` per vertex,
    and a face check: a face's normal, rotated back by the midline angle at its
    centroid, against the straightened face's normal.  The result is in the
    midline's own coordinates, so the rotation used to find the midline leaves no
    trace in it.
    """
    V, F = checked_mesh(V, F)
    w = bend_axis(bend)
    if skeleton is not None:
        skeleton = _checked_skeleton(skeleton, V)
    try:
        if skeleton is None:
            mid, tilt = _tilted_midline(V, F, w, stations=stations, passes=passes)
        else:
            mid, tilt = find_midline(V, F, bend=w, skeleton=skeleton), 0.0
        r = _unbent(V, F, mid, w, stations=stations, checked=skeleton is None)
    except (ValueError, ArithmeticError, np.linalg.LinAlgError) as exc:
        # a numerical failure the checks above did not foresee: still one line
        raise MeshDefectError(
            f"straightening failed ({type(exc).__name__}: {exc}); {SKELETON_HINT}, or "
            "leave out the straightening") from exc
    return dataclasses.replace(r, tilt=tilt)


def _unbent(V, F, mid: Midline, w: int, *, stations: int, checked: bool) -> Straightening:
    """Unbend ``V`` along ``mid`` and measure the result (:func:`straighten`)."""
    U, kn, s = unbend(V, mid)
    if not np.all(np.isfinite(U)):
        raise MeshDefectError(f"the body could not be projected onto its midline; {SKELETON_HINT}")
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
    if not residual <= STRAIGHT_RESIDUAL * L_after and not checked:
        # a skeleton was given because the sections misread this body; they misread the
        # result too, so their curvature of it is not the result's: not reported
        curvature_after = math.nan
    elif not residual <= STRAIGHT_RESIDUAL * L_after:
        left = ("no midline can be found on it" if math.isnan(residual) else
                f"its midline still departs {residual / L_after:.3g} L from a straight line "
                f"(more than {STRAIGHT_RESIDUAL} L)")
        raise MeshDefectError(
            f"straightening from cross-sections failed: {left}; wide fins or a head cut "
            f"obliquely mislead the sections: {SKELETON_HINT}"
        )
    return Straightening(
        V=U, w=w, midline=mid,
        curvature_before=_inner_curvature(mid),
        curvature_after=curvature_after,
        length_before=L_before, length_after=L_after,
        volume_before=volume(V, F), volume_after=volume(U, F),
        folds=folds, fold_vertices=bad, flipped_faces=flipped,
    )


def arch(V, F, *, bend: str | int = "lateral", stations: int = ARCH_STATIONS) -> float:
    """How far a body departs from straight in its bend plane, as a fraction of its length.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the body frame, ``x`` nose → tail (any unit).
    F : ndarray of int, shape (m, 3)
        Faces of the closed, outward mesh.
    bend : {"lateral", "dorsoventral"} or int
        Plane of the bend.
    stations : int
        Cuts across ``x``, evenly over the middle :data:`CURVATURE_SPAN` of the extent.

    Returns
    -------
    float
        ``max_k d_k / L``: ``d_k`` the distance in the ``(x, w)`` plane of the centre
        ``c_k`` of cut ``k`` from the chord through the first and last centres, ``L``
        the ``x`` extent; 0 for a body whose centres lie on one line (straight, or
        straight and tilted), NaN when fewer than 8 cuts meet the body.

    Notes
    -----
    The centre of a cut is its area centroid along ``w`` for a lateral bend, and its
    thick part's centre (M21) for a dorsoventral one, so that a dorsal fin does not
    read as an arch.  Without a midline fit, the measure costs ``stations`` passes over
    the faces; it decides whether :func:`straighten` is tried at all.
    """
    V, F = checked_mesh(V, F)
    w = bend_axis(bend)
    x0, x1 = float(V[:, 0].min()), float(V[:, 0].max())
    L = x1 - x0
    if not L > 0:
        return math.nan
    margin = 0.5 * (1.0 - CURVATURE_SPAN) * L
    xs = np.linspace(x0 + margin, x1 - margin, int(stations))
    _, c = axial_cuts(V, F, xs, w)
    good = np.isfinite(c)
    if good.sum() < 8:
        return math.nan
    x, c = xs[good], c[good]
    chord = np.array([x[-1] - x[0], c[-1] - c[0]])
    d = np.abs(chord[0] * (c - c[0]) - chord[1] * (x - x[0])) / np.linalg.norm(chord)
    return float(d.max() / L)


def read_skeleton(path) -> np.ndarray:
    """The midline points of a skeleton file, for ``prepare --skeleton FILE``.

    Parameters
    ----------
    path : str or os.PathLike
        A TOML file with ``skeleton = [[x, y, z], ...]`` at its top or in ``[body]``
        (so a configuration with ``body.skeleton`` serves), or a text file of one point
        ``x y z`` per line (spaces or commas; ``#`` starts a comment).  Points nose →
        tail in the mesh file's coordinates and unit, as ``body.skeleton``.

    Returns
    -------
    ndarray, shape (k, 3)

    Raises
    ------
    ConfigError
        Naming the file: missing, unreadable, or not at least 4 points of 3 numbers.
    """
    path = Path(path)
    fix = "give at least 4 points x y z from nose to tail, one per line (or a TOML skeleton)"
    text = read_input_text(path, what="skeleton", error=ConfigError,
                           hint="give an existing text or TOML file")
    if path.suffix.lower() == ".toml":
        try:
            doc = tomllib.loads(text)
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"{path}: not valid TOML ({exc}); {fix}") from exc
        pts = doc.get("skeleton", doc.get("body", {}).get("skeleton"))
        if pts is None:
            raise ConfigError(f"{path}: no 'skeleton' (or 'body.skeleton') key; {fix}")
    else:
        pts = []
        for line in text.splitlines():
            line = line.split("#", 1)[0].replace(",", " ").split()
            if line:
                pts.append(line)
    try:
        sk = np.array(pts, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: the skeleton is not rows of 3 numbers; {fix}") from exc
    if sk.ndim != 2 or sk.shape[1] != 3 or len(sk) < 4 or not np.all(np.isfinite(sk)):
        raise ConfigError(f"{path}: the skeleton is not at least 4 finite points of 3 numbers "
                          f"(read {sk.shape}); {fix}")
    return sk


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
