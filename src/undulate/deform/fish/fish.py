"""Fish deformations: lateral shift, simple (M2) and length-corrected (M3) bending (METHODS §2).

The prone backbone is the line ``w = 0`` from nose to tail in the body's bend
plane ``(x, w)``: ``w = y`` (bend axis 1) for a lateral bend, ``w = z`` (bend
axis 2) for a dorsoventral one (``body.bend``, METHODS §2.4); ``X = x − x_f`` is
measured from the fix point, ``w0`` is the offset of a point from the backbone
and the third coordinate is carried unchanged.

- ``shift``: ``P = P0 + f(X0, t) e_w`` (volume exact, length wrong).
- ``simple`` (M2): ``P = B(X0) + w0 N(X0)``.
- ``length-corrected`` (M3, P6): ``P = B(X_t) + w0 N(X_t)`` with
  ``∫_0^{X_t} g = X0``.  (M3) is solved on a backbone grid (not per vertex) by
  :class:`~undulate.deform.backbone.ArcLengthMap`, with the quadrature or the
  Taylor solver of :mod:`undulate.deform.fish.taylor` at the grid nodes.

Frames run through the backbone tables of :mod:`undulate.deform.fish.table` (one
(M3) solve per frame, one table look-up per vertex); :meth:`FishDeformation.pose_reference`
is the numpy path they are tested against.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from undulate.body.body import Body
from undulate.deform.backbone import ArcLengthMap, bend_points, excess_density
from undulate.deform.fish.fins import Fins, carry, effective_offset, fin_stations, find_fins
from undulate.deform.fish.table import FishTable, fish_table, map_line, map_points
from undulate.deform.fish.taylor import TaylorArcLength
from undulate.deform.pose import Deformation, FoldCheck, Pose
from undulate.errors import ConfigError, LandmarkError
from undulate.motion.wave import Wave, trout_wave
from undulate.vocabulary import CARRIED, FIN_MODES, FISH_METHODS, LENGTH_CORRECTED, SOLVERS

#: Points on the skeleton line.  A polyline of chords misses ``(κ h)²/24`` of the
#: arc length per chord; with the trout's ``κ`` up to ~20 1/m, 2001 points give
#: ~1e-7 relative, 200 001 points ~1e-11, which lets the length measure resolve
#: the solver's 1e-12 tolerance.
SKELETON_POINTS = 200_001
#: Backbone points on which the curvature of :meth:`FishDeformation.fold_check` is
#: evaluated before it is interpolated to the vertices.
FOLD_GRID = 16385

#: Step in cycle time of the 4th-order central difference for velocities of
#: the length-corrected map.  The map carries time harmonics up to about the
#: third, so the truncation is ``≈ (2π·3·h)⁴/30``: 5e-9 relative at this step
#: (measured against a 6th-order difference), round-off ``tol·L/h ≈ 4e-10`` m.
VELOCITY_STEP = 1e-3


@dataclass(frozen=True)
class FishDeformation(Deformation):
    """A fish method prepared on one body; implements the Deformation protocol.

    Attributes
    ----------
    name : str
        ``"shift"``, ``"simple"`` or ``"length-corrected"``.
    wave : Wave
        Backbone motion ``f(X, t)``.
    solver : str
        ``"quadrature"`` or ``"taylor"`` (length-corrected only).
    tol : float
        Relative tolerance of (M3) (times the body length).
    x_f : float
        Fix point ``x`` in the body frame (m).
    V0 : ndarray, shape (n, 3)
        Prone vertices (m).
    prone_skeleton : ndarray, shape (k, 3)
        Prone backbone from nose to tail at ``y = z = 0``.
    X_lo, X_hi : float
        Range of prone ``X`` covered (vertices and skeleton), m.
    bend_axis : int
        Column of the bending coordinate ``w`` (1: ``y``).
    fins : Fins or None
        The fins found on the body (:func:`~undulate.deform.fish.fins.find_fins`), or None.
    fins_carried : bool
        True if they are carried by their root's frame (M22) (``fins = "carried"``,
        the length-corrected method); False: bent with the body as every vertex.
    """

    name: str
    wave: Wave
    solver: str
    tol: float
    x_f: float
    V0: np.ndarray
    prone_skeleton: np.ndarray = field()
    X_lo: float
    X_hi: float
    bend_axis: int = 1
    fins: Fins | None = None
    fins_carried: bool = False
    _X0: np.ndarray = field(default=None, repr=False, compare=False)
    _tables: dict = field(default_factory=dict, repr=False, compare=False)

    def frame_table(self, t: float) -> FishTable:
        """The backbone table (:class:`~undulate.deform.fish.table.FishTable`) at ``t``.

        The last two are kept: one table serves the frame's pose and its fold check.
        """
        t = float(t)
        table = self._tables.get(t)
        if table is None:
            table = fish_table(self.name, self.wave, t, self.X_lo, self.X_hi)
            if len(self._tables) >= 2:
                self._tables.pop(next(iter(self._tables)))
            self._tables[t] = table
        return table

    # ---------------------------------------------------------------- mapping
    def backbone_map(self, t: float, X_lo: float | None = None, X_hi: float | None = None
                     ) -> ArcLengthMap:
        """(M3) solved on a backbone grid at time ``t`` over ``[X_lo, X_hi]`` (default the body)."""
        lo = self.X_lo if X_lo is None else min(X_lo, self.X_lo)
        hi = self.X_hi if X_hi is None else max(X_hi, self.X_hi)
        fx = self.wave.derivative(1)
        solver = None
        if self.solver == "taylor":
            series = TaylorArcLength.build(self.wave, t, lo, hi, tol=self.tol)
            solver = series.correction
        return ArcLengthMap.build(fx, t, lo, hi, tol=self.tol, solver=solver)

    def _map(self, P0: np.ndarray, X0: np.ndarray, t: float, bmap: ArcLengthMap | None):
        f = self.wave.f
        fx = self.wave.derivative(1)
        if self.name == "shift":
            P = P0.copy()
            P[:, self.bend_axis] = P0[:, self.bend_axis] + f(X0, t)
            return P, np.arctan(fx(X0, t))
        if self.name == "simple":
            return bend_points(P0, 0.0, f(X0, t), fx(X0, t), bend_axis=self.bend_axis)
        D = bmap.correction(X0)
        Xt = X0 + D
        return bend_points(P0, D, f(Xt, t), fx(Xt, t), bend_axis=self.bend_axis)

    def _prepare(self, X0: np.ndarray, t: float) -> ArcLengthMap | None:
        if self.name != "length-corrected":
            return None
        lo = float(X0.min()) if X0.size else None
        hi = float(X0.max()) if X0.size else None
        return self.backbone_map(t, lo, hi)

    def map_points(self, P0: np.ndarray, t: float) -> np.ndarray:
        """Move prone points ``P0`` (p, 3), body frame (m), to cycle time ``t``.

        Parameters
        ----------
        P0 : ndarray, shape (p, 3)
            Prone points.
        t : float
            Cycle time.

        Returns
        -------
        ndarray, shape (p, 3)
            Moved points ((M2), (M3)/(P6) or the lateral shift).

        Notes
        -----
        The table kernel of :meth:`pose` (all methods but the Taylor solver) over the
        body's range extended to the points', at the body's cell size.
        """
        P0 = _points(P0)
        X0 = P0[:, 0] - self.x_f
        if self.name != "length-corrected" or self.solver == "quadrature":
            lo = float(X0.min()) if X0.size else None
            hi = float(X0.max()) if X0.size else None
            table = fish_table(self.name, self.wave, float(t), self.X_lo, self.X_hi,
                               X_lo=lo, X_hi=hi)
            return map_points(P0, self.x_f, self.bend_axis, table)[0]
        return self._map(P0, X0, float(t), self._prepare(X0, float(t)))[0]

    def pose(self, t: float) -> Pose:
        """Vertices, skeleton and bend angles at cycle time ``t`` (one backbone solve).

        Notes
        -----
        Every method runs the backbone table :meth:`frame_table` and its compiled
        passes (length-corrected: (M3) solved once on the backbone; simple and shift:
        the wave evaluated once on the table nodes; then one table look-up per vertex;
        equal to :meth:`pose_reference` to 1e-12 m), except the length-corrected
        method with the Taylor solver, which runs :meth:`pose_reference`.
        """
        if self.name != "length-corrected" or self.solver == "quadrature":
            table = self.frame_table(t)
            V, angle = map_points(self.V0, self.x_f, self.bend_axis, table)
            self._carry_fins(V, angle, lambda Q: map_points(Q, self.x_f, self.bend_axis, table))
            sk = map_line(self.prone_skeleton, self.x_f, self.bend_axis, table)
            return Pose(t=float(t), V=V, skeleton=sk, bend_angle=angle)
        return self.pose_reference(t)

    def pose_reference(self, t: float) -> Pose:
        """:meth:`pose` by the vectorised numpy path on the adaptive backbone map (M2), (M3)."""
        t = float(t)
        bmap = self._prepare(np.array([self.X_lo, self.X_hi]), t)
        V, angle = self._map(self.V0, self._X0, t, bmap)
        self._carry_fins(V, angle, lambda Q: self._map(Q, Q[:, 0] - self.x_f, t, bmap))
        sk, _ = self._map(self.prone_skeleton, self.prone_skeleton[:, 0] - self.x_f, t, bmap)
        return Pose(t=t, V=V, skeleton=sk, bend_angle=angle)

    def _carry_fins(self, V: np.ndarray, angle: np.ndarray, station_map) -> None:
        """Move the fin vertices of ``V`` (and their ``angle``) in place by (M22).

        ``station_map(Q)`` maps prone points ``Q`` on the backbone (``w0 = 0``) as the
        frame's other vertices are mapped and returns the points and bend angles.
        """
        if not self.fins_carried or self.fins is None or self.fins.count == 0:
            return
        i = self.fins.vertices
        X0, w0 = self._X0[i], self.V0[i, self.bend_axis]
        Xm, s = fin_stations(X0, w0, self.fins)
        j = np.flatnonzero(s > 0.0)  # s = 0: the normal map, left as it is
        if not j.size:
            return
        Q = self.V0[i[j]].copy()
        Q[:, 0] = self.x_f + Xm[j]
        Q[:, self.bend_axis] = 0.0
        B, th = station_map(Q)
        V[i[j]] = carry(B, th, X0[j] - Xm[j], w0[j], bend_axis=self.bend_axis)
        angle[i[j]] = th

    # -------------------------------------------------------------- velocity
    def velocity(self, t: float) -> np.ndarray:
        """Vertex velocity ``∂P/∂t`` (n, 3) in metres per unit cycle time.

        Notes
        -----
        ``shift``: ``f_t e_y``.  ``simple`` (M2), with ``g = sqrt(1 + f_X²)``:
        ``∂x/∂t = −w0 f_Xt / g³``, ``∂y/∂t = f_t − w0 f_X f_Xt / g³``.
        ``length-corrected``: 4th-order central difference of the map in ``t``
        with step :data:`VELOCITY_STEP`.  Multiply by the frequency for m/s.
        """
        t = float(t)
        X0 = self._X0
        out = np.zeros_like(self.V0)
        if self.name != "length-corrected":
            ft = self.wave.dt(X0, t)
            out[:, self.bend_axis] = ft
            if self.name == "simple":
                fx = self.wave.derivative(1)(X0, t)
                fxt = self.wave.partial(1, 1)(X0, t)
                g, _ = excess_density(fx)
                w0 = self.V0[:, self.bend_axis]
                out[:, 0] = -w0 * fxt / g**3
                out[:, self.bend_axis] = ft - w0 * fx * fxt / g**3
            return out
        h = VELOCITY_STEP
        P = [self.pose(t + k * h).V for k in (-2, -1, 1, 2)]
        return (P[0] - 8.0 * P[1] + 8.0 * P[2] - P[3]) / (12.0 * h)

    # ----------------------------------------------------------------- folds
    def fold_check(self, t: float) -> FoldCheck:
        """Report vertices with ``κ w0 >= 1`` at time ``t`` (METHODS §2.2).

        Notes
        -----
        ``κ = f_XX / g³`` at ``X_t`` (length-corrected, from the same table as the
        frame's pose) or ``X0`` (simple); the area Jacobian of ``B + w0 N`` is
        ``1 − κ w0``.  ``κ`` is computed on
        :data:`FOLD_GRID` backbone points and interpolated linearly to the vertices
        (relative error about ``h² |κ''| / (8 |κ|)``: 8e-8 at most on the Blub
        example, with the same vertices and ranges found as by per-vertex
        evaluation).  The lateral shift is a shear with Jacobian 1 and never folds
        by this criterion.
        """
        kw = self.fold_kw(t)
        bad = kw >= 1.0
        n = int(bad.sum())
        rng = (float(self._X0[bad].min()), float(self._X0[bad].max())) if n else None
        return FoldCheck(t=float(t), folded=n > 0, n_vertices=n, X_range=rng,
                         max_kw=float(kw.max()) if kw.size else 0.0)

    def fold_kw(self, t: float) -> np.ndarray:
        """``κ w0`` per vertex at time ``t`` (n,): the surface folds where it reaches 1.

        Notes
        -----
        The quantity :meth:`fold_check` tests, returned whole for the fold guidance
        (:mod:`undulate.measure.fold_report`).
        """
        t = float(t)
        w0 = self.V0[:, self.bend_axis]
        if self.name == "shift":
            kw = np.zeros_like(w0)
        else:
            # κ depends on the backbone coordinate only: evaluate it on a dense backbone
            # grid (one (M3) solve) and interpolate to the vertices, instead of evaluating
            # the motion's derivatives at every vertex.
            Xs = np.linspace(self.X_lo, self.X_hi, FOLD_GRID)
            if self.name != "length-corrected":
                Xt = Xs
            elif self.solver == "quadrature":  # the frame's own table, as its pose
                Xt = Xs + self.frame_table(t).correction(Xs)
            else:
                Xt = self.backbone_map(t)(Xs)
            g, _ = excess_density(self.wave.derivative(1)(Xt, t))
            kappa = self.wave.derivative(2)(Xt, t) / g**3
            kw = np.interp(self._X0, Xs, kappa) * w0
            if self.fins_carried and self.fins is not None and self.fins.count:
                i = self.fins.vertices
                Xm, _ = fin_stations(self._X0[i], w0[i], self.fins)
                kw[i] = np.interp(Xm, Xs, kappa) * effective_offset(self._X0[i], w0[i],
                                                                      self.fins)
        return kw


def curvature_fold_check(deformation: FishDeformation, t: float) -> FoldCheck:
    """Where ``κ w0 >= 1`` at time ``t`` (see :meth:`FishDeformation.fold_check`)."""
    return deformation.fold_check(t)


def _points(P0) -> np.ndarray:
    P0 = np.asarray(P0, dtype=np.float64)
    if P0.ndim != 2 or P0.shape[1] != 3:
        raise ConfigError(f"points must have shape (p, 3), got {P0.shape}")
    return P0


def fish_deformation(
    body: Body,
    wave: Wave | None = None,
    *,
    method: str = "length-corrected",
    solver: str = "quadrature",
    tol: float = 1e-12,
    skeleton_points: int = SKELETON_POINTS,
    fins: str = CARRIED,
) -> FishDeformation:
    """Prepare a fish method on a body.

    Parameters
    ----------
    body : Body
        A body of kind ``"fish"`` with landmarks ``nose``, ``tail`` and
        ``fix_point`` (3-vectors, body frame, m).
    wave : Wave, optional
        Backbone motion; default the trout wave (M1).
    method : {"shift", "simple", "length-corrected"}
        Deformation method.
    solver : {"quadrature", "taylor"}
        Solver of (M3) for the length-corrected method.
    tol : float
        Relative tolerance of (M3).
    skeleton_points : int
        Points on the skeleton line (at least 2001).
    fins : {"carried", "bent"}
        Thin parts sticking out across the bend plane (found by
        :func:`~undulate.deform.fish.fins.find_fins`): carried by the backbone's
        frame at their root (M22, length-corrected method only) or bent with the body.

    Returns
    -------
    FishDeformation
        The prepared method.

    Notes
    -----
    METHODS §2: (M2) simple, (M3)/(P6) length-corrected, lateral shift baseline.
    """
    if method not in FISH_METHODS:
        raise ConfigError(f"method = {method!r}: fish methods are {', '.join(FISH_METHODS)}")
    if solver not in SOLVERS:
        raise ConfigError(f"solver = {solver!r}: choose one of {', '.join(SOLVERS)}")
    if not (isinstance(tol, float | int) and 0 < tol < 1e-2):
        raise ConfigError(f"tol = {tol!r}: expected a number in (0, 0.01)")
    if int(skeleton_points) < 2001:
        raise ConfigError(f"skeleton_points = {skeleton_points}: at least 2001 (METHODS §1)")
    if fins not in FIN_MODES:
        raise ConfigError(f"fins = {fins!r}: choose one of {', '.join(FIN_MODES)}")
    if body.kind != "fish":
        raise ConfigError(f"body.kind = {body.kind!r}: fish methods need a fish body")
    missing = [k for k in ("nose", "tail", "fix_point") if k not in body.landmarks]
    if missing:
        raise LandmarkError(f"fish body {body.name!r}: missing landmark(s) {', '.join(missing)}")
    nose, tail, fix = (np.asarray(body.landmarks[k], dtype=np.float64)
                       for k in ("nose", "tail", "fix_point"))
    if not (nose[0] < fix[0] < tail[0]):
        raise LandmarkError(
            f"fish body {body.name!r}: need nose x < fix point x < tail x, got "
            f"{nose[0]:.4g}, {fix[0]:.4g}, {tail[0]:.4g} m; check body.fix_point"
        )
    wave = trout_wave() if wave is None else wave
    x_f = float(fix[0])
    V0 = np.ascontiguousarray(body.V, dtype=np.float64)
    sk = np.zeros((int(skeleton_points), 3))
    sk[:, 0] = np.linspace(nose[0], tail[0], int(skeleton_points))
    X0 = V0[:, 0] - x_f
    X_lo = float(min(X0.min(), nose[0] - x_f))
    X_hi = float(max(X0.max(), tail[0] - x_f))
    found = find_fins(V0, body.F, bend_axis=body.bend_axis, x_nose=float(nose[0]),
                      x_tail=float(tail[0]), x_f=x_f)
    return FishDeformation(name=method, wave=wave, solver=solver, tol=float(tol), x_f=x_f, V0=V0,
                           prone_skeleton=sk, X_lo=X_lo, X_hi=X_hi, bend_axis=body.bend_axis,
                           fins=found, fins_carried=fins == CARRIED and method == LENGTH_CORRECTED,
                           _X0=X0)
