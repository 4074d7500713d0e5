"""Hybrid dolphin kick: rigid limbs on a flexible spine (METHODS §4, (M11), (M12)).

The torso backbone runs in the ``x–z`` plane from the shoulder ``S`` through the
seventh thoracic vertebra ``T7`` and the third lumbar vertebra ``L3`` to the hip
``H``.  It is written in the **torso frame**: origin at ``S(t)`` (the heave of
(M5)), axis ``e_u`` along the rigid torso line (the prone line ``S → H`` turned by
``α_1(t)``), normal ``e_δ`` (``e_u`` turned by +90° in the ``x → z`` sense, i.e.
towards the back).  The backbone is the graph ``δ(u)`` over that line:

    δ(u) = δ_i + (δ_i+1 − δ_i) σ(τ),  σ(τ) = 3τ² − 2τ³,  τ = (u − u_i)/(u_i+1 − u_i)   (M12)

on ``[u_S, u_7]``, ``[u_7, u_3]``, ``[u_3, u_H]`` with ``δ_S = δ_H = 0`` — the
cubic with zero slope at both ends of every piece (the "maximum condition" at
T7 and L3, tangent to the rigid torso line at S and H).  Beyond the ends the
curve continues straight (``δ = 0``): head and pelvis move with the rigid torso.
The vertebrae move by (M11), ``δ_7(t) = δ_7,0 + A_7 sin(2πt + φ_7)`` and likewise
``δ_3``; ``u_7`` and ``u_3`` are fixed, ``u_H(t)`` is solved so that the arc
length ``l_1 + l_2 + l_3`` equals the prone backbone length.

Torso vertices are mapped like the fish (§2.2): the foot point of each prone
vertex on the prone backbone gives its arc-length coordinate ``s`` and signed
normal offset ``n_0``; at time ``t`` it is placed at ``B_t(s) + n_0 N_t(s)``
with the lateral coordinate unchanged.  ``B_t(s)`` comes from the inversion
(M3) of the moving curve's arc length, done twice, independently:

- the reference (:meth:`HybridDeformation.pose_reference`): with
  :mod:`undulate.deform.backbone` on a backbone grid
  (:class:`~undulate.deform.backbone.ArcLengthMap`) and the placement by
  :func:`~undulate.deform.backbone.bend_points`, with ``δ_t(u)`` as the slope
  function in the torso frame.  Because ``δ''`` jumps at the knots, the arc length
  is tabulated per cubic piece (a smooth integrand on each) and the pieces are
  joined by a small solver handed to ``ArcLengthMap.build``;
- the compiled pass (:meth:`HybridDeformation.pose`): per piece, uniform tables in
  ``s`` of ``u_t``, ``δ_t``, ``cos ψ``, ``sin ψ`` and ``ψ``
  (:class:`~undulate.deform.human.spine.SpineTable`),
  so that a vertex costs five cubic look-ups: ``(u − n_0 sin ψ, δ + n_0 cos ψ)``.

Limbs are the rigid chain of §3: the hip sits on the rigid torso line at
``u_H(t)``, ``H(t) = S(t) + u_H(t) e_u(t)``, and the legs hang from it by (M7);
the arms turn about ``S(t)``.  Skin stretching (M9) uses the blend zones of
:mod:`undulate.deform.human.skin` with the flexible torso as the proximal map at the
shoulder and the hip:

    p = T_t(p_0) + [R(α_1 + β θ_j) − R(α_1)] (p_0 − P_j,0)

``T_t`` is the torso map; for points beyond the hip it is the rigid torso
motion about ``H(t)``, so the formula is the rigid rotation blend of (M9) when
the spine is straight.  The volume correction (M10) is that of
:mod:`undulate.deform.human.volume`, its prone vectors turned with each point's
local rotation; modes ``exact`` (cubic ``V(N)`` per frame), ``wave``, ``static``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from undulate.body.body import Body
from undulate.deform.backbone import bend_points
from undulate.deform.human import hybrid_nb, volume_nb
from undulate.deform.human.chain import (
    ChainPlan,
    ChainWeights,
    chain_positions,
    nearest_labels,
    prone_pivots,
    require_human,
)
from undulate.deform.human.part_volume import PartVolume
from undulate.deform.human.skin import (
    DEFAULT_K,
    blend_half_widths,
    blend_zones,
    joint_radii,
    label_plane_conflicts,
    skin_weights,
)
from undulate.deform.human.spine import (
    ProneSpine,
    SpineState,
    SpineTable,
    foot_points,
    prone_arc_length,
    spine_state,
    torso_frame,
)
from undulate.deform.human.spine_bend import (
    BendRatio,
    bend_ratio,
    bend_refusal,
    scaled_motion,
    spine_scale,
)
from undulate.deform.human.volume import (
    CALIBRATION_FRAMES,
    correction_vectors,
    cubic_faces,
    k2_vector,
    smallest_root,
    volume_cubic,
    volume_wave,
)
from undulate.deform.pose import Deformation, Pose
from undulate.errors import ConfigError, LandmarkError
from undulate.mesh.arrays import unsigned_indices
from undulate.mesh.measures import volume
from undulate.motion.kick import DolphinKick
from undulate.motion.spine import SpineMotion, spine_motion
from undulate.planar import rotate_in_plane
from undulate.vocabulary import (
    ANKLE,
    ARMS,
    DORSAL,
    FINGERTIPS,
    HIP,
    JOINT_NAMES,
    KNEE,
    PIVOT_NAMES,
    SHOULDER,
    TOE,
    VERTEBRAE,
    VOLUME_MODES,
)


@dataclass(frozen=True)
class PreparedPoints:
    """Per-point data of the hybrid map, computed once from prone points.

    Attributes
    ----------
    weights : ChainWeights
        Skin-blended chain weights (M9).
    rel : ndarray, shape (n, 3)
        ``p_0 − P_j,0`` with ``j`` the point's pivot.
    flex : ndarray of int, shape (f,)
        Points carried by the torso map (torso, arms, hip zone).
    s, y, n0 : ndarray, shape (f,)
        Prone arc-length coordinate, lateral coordinate and signed normal offset of
        those points (m).
    psi0 : ndarray, shape (f,)
        Prone backbone angle ``atan δ_0'`` at their foot points (rad).
    D0 : ndarray, shape (n, 3)
        Prone volume-correction vectors (M10).
    """

    weights: ChainWeights
    rel: np.ndarray
    flex: np.ndarray
    s: np.ndarray
    y: np.ndarray
    n0: np.ndarray
    psi0: np.ndarray
    D0: np.ndarray


@dataclass(frozen=True)
class HybridPlan:
    """The hybrid method's per-vertex data for one compiled pass per frame (METHODS §4).

    The pass runs over the vertices in the body's own order (on a body laid out at
    load, :mod:`undulate.body.layout`, that is along the axis) and writes the pose
    directly: no reordering and no scatter.  Faces are kept sorted by their
    smallest vertex for the volume cubic, so that it reads nearly sequential memory.

    Attributes
    ----------
    slot, rel : ndarray
        Chain slot (:class:`~undulate.deform.human.chain.ChainPlan`) and ``p_0 − P_j,0`` per vertex.
    fslot : ndarray, shape (n,)
        Row in ``torso`` of each vertex carried by the torso map, −1 for the others.
    torso : ndarray, shape (f, 4)
        ``s, y, n_0, ψ_0`` of the torso-map vertices, in vertex order.
    moved : ndarray, shape (c,)
        The volume-corrected vertices (non-zero ``D_0``), ascending.
    D0 : ndarray, shape (c, 3)
        Their correction vectors.
    dslot : ndarray, shape (n,)
        Row in ``D0`` of each vertex, −1 if not corrected.
    F : ndarray, shape (m, 3)
        The body's faces sorted by smallest vertex.
    touched : ndarray of int, shape (k,)
        Rows of ``F`` with a corrected corner.
    parts : PartVolume
        The limbs' rigid parts (vertices off the torso map in a chain slot of their
        own part), whose faces' volume is summed once (:mod:`~.part_volume`).
    """

    slot: np.ndarray
    rel: np.ndarray
    fslot: np.ndarray
    torso: np.ndarray
    moved: np.ndarray
    D0: np.ndarray
    dslot: np.ndarray
    F: np.ndarray
    touched: np.ndarray
    parts: PartVolume

    @classmethod
    def build(cls, points: PreparedPoints, F: np.ndarray, chain: ChainPlan) -> HybridPlan:
        """Lay out prepared vertices ``points`` (faces ``F``, chain slots ``chain``)."""
        pts = points
        F0 = np.asarray(F)
        n = len(pts.rel)
        it = np.int32 if max(n, len(F0)) < 2**31 - 1 else np.int64
        fslot = np.full(n, -1, dtype=it)
        fslot[pts.flex] = np.arange(len(pts.flex), dtype=it)  # flex is ascending
        moved = np.flatnonzero(np.any(pts.D0 != 0, axis=1))
        dslot = np.full(n, -1, dtype=it)
        dslot[moved] = np.arange(len(moved), dtype=it)
        F, touched = cubic_faces(F0, dslot)
        rigid = (fslot < 0) & (np.bincount(chain.slot)[chain.slot] > 1)  # off the spine
        parts = PartVolume.build(pts.rel, chain.slot, rigid, F0)
        return cls(parts=parts, slot=np.ascontiguousarray(chain.slot),
                   rel=np.ascontiguousarray(pts.rel, dtype=np.float64), fslot=fslot,
                   torso=np.ascontiguousarray(np.column_stack([pts.s, pts.y, pts.n0, pts.psi0])),
                   moved=moved.astype(it), D0=np.ascontiguousarray(pts.D0[moved]), dslot=dslot,
                   F=F, touched=touched)

    def frame(self, table: SpineTable, Pt: np.ndarray, theta: np.ndarray, a1: float,
              line_angle: float, chain: ChainPlan):
        """Placed vertices, angles, rotated ``D_0`` and the cubic ``(c0..c3)`` of (M10) at one time.

        Parameters
        ----------
        table : SpineTable
            The backbone at that time.
        Pt : ndarray, shape (6, 3)
            Pivots (hip on the rigid torso line at ``u_H``).
        theta : ndarray, shape (5,)
            Joint angles (rad).
        a1 : float
            Torso angle ``α_1`` (rad).
        line_angle : float
            Angle of the prone torso line (rad).
        chain : ChainPlan
            The vertices' chain slots.

        Returns
        -------
        V : ndarray, shape (n, 3)
            Placed vertices before the volume correction.
        angle : ndarray, shape (n,)
            Local rotation angles.
        Dt : ndarray, shape (c, 3)
            ``R(a) D_0`` of the corrected vertices.
        c : ndarray, shape (4,)
            ``(c0, c1, c2, c3)`` of ``V(N)``.

        Notes
        -----
        The torso map of :meth:`HybridDeformation._place` per vertex from the
        backbone's :class:`~undulate.deform.human.spine.SpineTable`: ``(u, δ, cos ψ, sin ψ, ψ)``
        at the vertex's
        ``s``, (P6) in the torso frame, the torso rotation, the (M9) blend term;
        then ``R(a) D_0`` (M10), ``c0`` by parts (:class:`PartVolume`: the limbs'
        rigid parts' sums and the other faces) and ``c1..c3`` over the touched faces
        (:mod:`undulate.deform.human.volume_nb`).
        """
        tb = table
        Pt = np.ascontiguousarray(Pt, dtype=np.float64)
        ang = chain.coeff @ np.asarray(theta, dtype=np.float64)
        beta = a1 + line_angle
        consts = np.array([np.cos(beta), np.sin(beta), np.cos(a1), np.sin(a1), *Pt[SHOULDER]])
        n = len(self.rel)
        V = np.empty((n, 3))
        angle = np.empty(n)
        Dt = np.empty_like(self.D0)
        o = hybrid_nb.hybrid_place(self.rel, unsigned_indices(self.slot), np.cos(ang),
                                   np.sin(ang), ang, unsigned_indices(chain.pivot), Pt,
                          self.fslot, self.dslot, self.torso, self.D0, tb.starts, tb.inv_h,
                          tb.cells, tb.coef, tb.u_hip, consts, V, angle, Dt)
        ps = self.parts.slots  # c0 by rigid parts: the limbs' faces summed once
        c0 = self.parts.volume6(V, ang[ps], Pt[chain.pivot[ps]], o)
        c = np.array([c0, *volume_nb.cubic_terms6(V, unsigned_indices(self.F),
                                                  unsigned_indices(self.touched), self.dslot, Dt,
                                                  *o)]) / 6.0
        return V, angle, Dt, c

    def correct(self, V: np.ndarray, Dt: np.ndarray, N: float) -> np.ndarray:
        """Add ``N R(a) D_0`` (M10) to the corrected vertices of ``V`` in place; returns ``V``."""
        volume_nb.add_scaled_rows(V, self.moved, Dt, float(N))
        return V


@dataclass(frozen=True)
class HybridDeformation(Deformation):
    """Rigid limbs on a flexible spine (METHODS §4): method ``"hybrid"``.

    Attributes
    ----------
    body : Body
        The prone swimmer.
    kick : DolphinKick
        Limb kinematics (M5)–(M7).
    spine : SpineMotion
        T7/L3 motion (M11).
    prone_spine : ProneSpine
        The prone backbone: pivots, torso line, knots and the curve ``δ_0``.
    half_widths : ndarray, shape (4,)
        Blend half-widths at shoulder, hip, knee, ankle (m).
    radii : ndarray, shape (4,)
        Local radii ``r_j`` (m).
    k2 : ndarray, shape (4,)
        Volume-correction factors.
    mode : {"exact", "static", "wave"}
        How ``N(t)`` is chosen.
    wave : tuple of float or None
        ``(A_N, φ_N, N_0)`` for the modes wave/static.
    spine_scale : float
        The factor ``c`` of (M26) the default spine motion was scaled by to fit the
        trunk (1: as the landmarks and METHODS §6.3 give it).
    """

    body: Body
    kick: DolphinKick
    spine: SpineMotion
    prone_spine: ProneSpine
    half_widths: np.ndarray
    radii: np.ndarray
    k2: np.ndarray
    mode: str = "exact"
    wave: tuple | None = None
    spine_scale: float = 1.0
    name: str = "hybrid"
    _cache: dict = field(default_factory=dict, repr=False, compare=False)
    _pivot_cache: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def prone_skeleton(self) -> np.ndarray:
        """Prone skeleton (k, 3): fingertips, the backbone S → H, knee, ankle, toe (METHODS §1)."""
        return self.prone_spine.skeleton

    # ---- per-point preparation
    def prepare(self, P0: np.ndarray, arms: np.ndarray) -> PreparedPoints:
        """Weights, torso coordinates ``(s, n_0)`` and correction vectors of prone points."""
        P0 = np.asarray(P0, dtype=np.float64)
        h = self.half_widths
        ps = self.prone_spine
        w = skin_weights(P0, arms, ps.pivots, h)
        flex = torso_map_points(P0, arms, ps.pivots, h, weights=w)
        u, v = ps.torso_frame(P0[flex])
        us = foot_points(u, v, ps.curve)
        c = ps.curve
        fx = c.slope(us)
        n0 = (v - c.value(us)) * np.sqrt(1.0 + fx * fx)
        s = prone_arc_length(us, c, ps.tables, ps.lengths)
        D0 = correction_vectors(P0, arms, self.body, h, self.k2)
        return PreparedPoints(weights=w, rel=P0 - ps.pivots[w.pivot], flex=flex, s=s,
                              y=P0[flex, 1], n0=n0, psi0=np.arctan(fx), D0=D0)

    @cached_property
    def points(self) -> PreparedPoints:
        """:class:`PreparedPoints` of the body's vertices."""
        return self.prepare(self.body.V, self.body.vertex_parts == ARMS)

    @cached_property
    def faces(self) -> np.ndarray:
        """Faces with a volume-corrected corner."""
        moved = np.any(self.points.D0 != 0, axis=1)
        return np.flatnonzero(moved[self.body.F].any(axis=1))

    @cached_property
    def V0(self) -> float:
        """Prone volume (m³)."""
        return volume(self.body.V, self.body.F)

    # ---- time steps
    def state(self, t: float) -> SpineState:
        """The backbone at ``t`` (kept for the last few times asked)."""
        t = float(t)
        st = self._cache.get(t)
        if st is None:
            u7, u3, _ = self.prone_spine.knots
            st = spine_state(u7, u3, self.spine.deviations(t), self.prone_spine.length, t)
            if len(self._cache) >= 8:
                self._cache.pop(next(iter(self._cache)))
            self._cache[t] = st
        return st

    def hip_end(self, t: float) -> float:
        """``u_H(t)`` (m)."""
        return self.state(t).u_hip

    def pivots(self, t: float) -> np.ndarray:
        """Pivots (6, 3) at ``t``: (M5)–(M7) with the hip at ``u_H(t)`` on the rigid torso line.

        A frame asks three times (its pass, the skeleton, the backbone): the last few
        times' pivots are kept, and each call gets its own copy.
        """
        t = float(t)
        Pt = self._pivot_cache.get(t)
        if Pt is None:
            Pt = self._pivots(t)
            if len(self._pivot_cache) >= 8:
                self._pivot_cache.pop(next(iter(self._pivot_cache)))
            self._pivot_cache[t] = Pt
        return Pt.copy()

    def _pivots(self, t: float) -> np.ndarray:
        ps = self.prone_spine
        Pt = self.kick.pivots(t, ps.pivots)
        a1 = float(self.kick.absolute_angles(t)[0])
        shift = rotate_in_plane(np.array([[self.hip_end(t) - ps.knots[2], 0.0, 0.0]]),
                                a1 + ps.line_angle, DORSAL)[0]
        Pt[HIP:TOE + 1] += shift  # (M7) is translation covariant: the legs follow the hip
        return Pt

    def backbone(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Backbone points ``B_t(s)`` (k, 3) at :attr:`samples` ``s`` (k,), S to H.

        From the spine's :attr:`SpineState.table`, the map of the torso vertices.
        """
        s = self.prone_spine.samples
        Pt = self.pivots(t)
        a1 = float(self.kick.absolute_angles(t)[0])
        u, d = self.state(t).table.evaluate(s)[:2]
        P = rotate_in_plane(np.column_stack([u, np.zeros_like(u), d]),
                            a1 + self.prone_spine.line_angle, DORSAL) + Pt[SHOULDER]
        P[0], P[-1] = Pt[SHOULDER], Pt[HIP]
        return s, P

    @cached_property
    def plan(self) -> ChainPlan:
        """Compiled one-pass chain layout of the vertices (:class:`ChainPlan`)."""
        return ChainPlan.build(self.points.weights)

    def _place(self, pp: PreparedPoints, t: float
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Positions (M9 with the flexible torso), local rotation angles and pivots at ``t``.

        The compiled pass's maths in numpy: the chain, then the torso through the
        backbone's tables (:class:`~undulate.deform.human.spine.SpineTable`).
        """
        V, angle, Pt, a1 = self._chain(pp, t)
        if pp.flex.size == 0:
            return V, angle, Pt
        u, d, c, sn, psi = self.state(t).table.evaluate(pp.s)
        Q = np.column_stack([u - pp.n0 * sn, pp.y, d + pp.n0 * c])
        return _on_torso(pp, V, angle, Pt, a1 + self.prone_spine.line_angle, a1, Q, psi)

    def _place_reference(self, pp: PreparedPoints, t: float
                         ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """:meth:`_place` by the reference: (M3) by quadrature and (P6) by ``bend_points``."""
        V, angle, Pt, a1 = self._chain(pp, t)
        if pp.flex.size == 0:
            return V, angle, Pt
        st = self.state(t)
        D = st.correction(pp.s)
        u = pp.s + D
        Q, psi = bend_points(np.column_stack([pp.s, pp.y, pp.n0]), D, st.curve.value(u),
                             st.curve.slope(u), bend_axis=DORSAL)
        return _on_torso(pp, V, angle, Pt, a1 + self.prone_spine.line_angle, a1, Q, psi)

    def _chain(self, pp: PreparedPoints, t: float):
        # the rigid chain (M7) with the skin blend (M9): positions, angles, pivots, α_1
        Pt = self.pivots(t)
        theta = self.kick.joint_angles(t)
        a1 = float(self.kick.absolute_angles(t)[0])
        V, angle = chain_positions(pp.rel, pp.weights, Pt, theta)
        return V, angle, Pt, a1

    def N(self, t: float, coeffs: np.ndarray | None = None) -> float:
        """``N(t)`` of the volume correction (M10) in the deformation's mode."""
        if self.mode == "exact":
            return smallest_root(coeffs if coeffs is not None else self.coefficients(t), self.V0)
        A, phi, N0 = self.wave
        if self.mode == "static":
            return float(N0)
        return float(A * np.sin(2 * np.pi * t + phi) + N0)

    def skeleton(self, t: float) -> np.ndarray:
        """Skeleton line at ``t`` (k, 3), point for point that of :attr:`prone_skeleton`."""
        Pt = self.pivots(t)
        return np.vstack([Pt[FINGERTIPS][None], self.backbone(t)[1], Pt[[KNEE, ANKLE, TOE]]])

    @cached_property
    def compiled_plan(self) -> HybridPlan:
        """Per-vertex data of the compiled pass (:class:`HybridPlan`)."""
        return HybridPlan.build(self.points, self.body.F, self.plan)

    def _compiled_frame(self, t: float):
        # the arrays of time t that the compiled pass needs, then the pass
        a1 = float(self.kick.absolute_angles(t)[0])
        return self.compiled_plan.frame(self.state(t).table, self.pivots(t),
                                        self.kick.joint_angles(t), a1,
                                        self.prone_spine.line_angle, self.plan)

    def coefficients(self, t: float) -> np.ndarray:
        """``(c0, c1, c2, c3)`` of the frame's volume ``V(N)`` (M10), by the compiled pass."""
        return self._compiled_frame(t)[3]

    def pose(self, t: float) -> Pose:
        """Return the body at cycle time ``t`` (METHODS §4 with (M9), (M10)).

        Notes
        -----
        One compiled pass over the vertices places them through the backbone's
        tables and turns their correction vectors, two over the faces sum the cubic
        ``V(N)``, and ``N R(a) D_0`` is added to the corrected vertices in place
        (:class:`HybridPlan`); :meth:`pose_reference` is the numpy path with (M3) by
        quadrature.
        """
        V, angle, Dt, c = self._compiled_frame(t)
        self.compiled_plan.correct(V, Dt, self.N(t, c))
        return Pose(t=float(t), V=V, skeleton=self.skeleton(t), bend_angle=angle)

    def pose_reference(self, t: float) -> Pose:
        """:meth:`pose` by the numpy chain and the full correction field (no compiled pass)."""
        V, angle, _ = self._place_reference(self.points, t)
        Dt = rotate_in_plane(self.points.D0, angle, DORSAL)
        c = volume_cubic(V, Dt, self.body.F, self.faces) if self.mode == "exact" else None
        N = self.N(t, c)
        return Pose(t=float(t), V=V + N * Dt, skeleton=self.skeleton(t), bend_angle=angle)

    def map_points(self, P0: np.ndarray, t: float) -> np.ndarray:
        """Move prone points ``P0`` (p, 3) with the body's ``N(t)``; arms by the nearest label."""
        P0 = np.asarray(P0, dtype=np.float64).reshape(-1, 3)
        pp = self.prepare(P0, nearest_labels(self.body, P0) == ARMS)
        V, angle, _ = self._place(pp, t)
        return V + self.N(t) * rotate_in_plane(pp.D0, angle, DORSAL)

    def bend(self) -> BendRatio:
        """The bend ratio (M24) of the spine motion on this body's trunk."""
        ps = self.prone_spine
        flex = torso_map_points(self.body.V, self.body.vertex_parts == ARMS, ps.pivots,
                                self.half_widths)
        u, v = ps.torso_frame(self.body.V[flex])
        return bend_ratio(u, v, np.array([0.0, *ps.knots]), self.spine)

    def report(self, frames: int = 40) -> dict:  # noqa: D417 - frames documented below
        """Spine, blend and volume set-up and the backbone's behaviour over a cycle.

        Returns
        -------
        dict of str to float
            Excursions of the pivots (hybrid hip), ``u_H`` prone/min/max (m), the
            largest relative error of the backbone arc length ``l_1 + l_2 + l_3``,
            the largest ``κ n_0`` of a torso vertex on the concave side (folds at 1),
            the blend radii/half-widths and the volume-correction factors, the spine's
            bend ratio (M24) and the factor (M26) its defaults were scaled by.
        """
        t = np.arange(frames) / frames
        L0 = self.prone_spine.length
        uH, err, kn = [], [], []
        for tk in t:
            st = self.state(float(tk))
            uH.append(st.u_hip)
            err.append(abs(st.length - L0) / L0)
            u = st.table.evaluate(self.points.s)[0]
            kn.append(float(np.max(st.curve.curvature(u) * self.points.n0, initial=0.0)))
        z = np.array([self.pivots(float(tk))[:, DORSAL] for tk in t])
        out = {f"excursion_{PIVOT_NAMES[i]}_m": float(np.ptp(z[:, i]))
               for i in range(SHOULDER, TOE + 1)}
        out.update(
            backbone_length_m=L0, u_hip_prone_m=self.prone_spine.knots[2],
            u_hip_min_m=float(min(uH)), u_hip_max_m=float(max(uH)),
            backbone_length_error_max=float(max(err)), spine_kappa_n0_max=float(max(kn)),
            T7_offset_m=float(self.spine.offset[0]), L3_offset_m=float(self.spine.offset[1]),
            T7_amplitude_m=float(self.spine.amplitude[0]),
            L3_amplitude_m=float(self.spine.amplitude[1]),
            T7_phase_deg=float(np.degrees(self.spine.phase[0])),
            L3_phase_deg=float(np.degrees(self.spine.phase[1])),
            spine_scale=float(self.spine_scale), spine_bend_ratio=self.bend().ratio,
        )
        for name, r, h, k2 in zip(JOINT_NAMES, self.radii, self.half_widths, self.k2, strict=True):
            out[f"radius_{name}_m"] = float(r)
            out[f"blend_half_width_{name}_m"] = float(h)
            out[f"k2_{name}"] = float(k2)
        out["label_plane_conflicts"] = float(len(label_plane_conflicts(self.body,
                                                                       self.half_widths)))
        if self.wave is not None:
            A, phi, N0 = self.wave
            out.update(N_amplitude=float(A), N_phase_deg=float(np.degrees(phi)),
                       N_offset=float(N0))
        return out


def torso_map_points(P0: np.ndarray, arms: np.ndarray, pivots: np.ndarray, h: np.ndarray, *,
                     weights: ChainWeights | None = None) -> np.ndarray:
    """Indices of the prone points ``P0`` (n, 3) carried by the torso map (METHODS §4).

    Those of the shoulder's chain slot (torso, head, arms) and the proximal half of
    the hip's blend zone; ``arms`` marks the arm points, ``pivots`` (6, 3) are the
    prone pivots, ``h`` (4,) the blend half-widths (m); ``weights`` their
    :func:`~undulate.deform.human.skin.skin_weights` if already computed.
    """
    w = skin_weights(P0, arms, pivots, h) if weights is None else weights
    zones = blend_zones(P0, arms, pivots, h)
    return np.flatnonzero((w.pivot == SHOULDER) | ((w.pivot == HIP) & (zones.zone == 1)))


def _on_torso(pp: PreparedPoints, V: np.ndarray, angle: np.ndarray, Pt: np.ndarray,
              beta: float, a1: float, Q: np.ndarray, psi: np.ndarray):
    """Place the torso-map points of ``pp`` in ``V`` and ``angle`` (in place), from the torso frame.

    ``Q`` (f, 3) are their torso-frame positions and ``psi`` (f,) the backbone angles at
    them; the torso frame is turned by ``beta = α_1 + α_l`` and moved to ``S(t)``
    (``Pt[SHOULDER]``), and the (M9) blend term about each point's pivot is added.
    Returns ``V, angle, Pt``.
    """
    f = pp.flex
    T = rotate_in_plane(Q, beta, DORSAL) + Pt[SHOULDER]
    rel = pp.rel[f]
    V[f] = T + (rotate_in_plane(rel, angle[f], DORSAL) - rotate_in_plane(rel, a1, DORSAL))
    angle[f] += psi - pp.psi0
    return V, angle, Pt


def hybrid_deformation(body: Body, kick: DolphinKick | None = None, *, spine=None,
                       k=DEFAULT_K, k2=None, mode: str = "exact", N=None,
                       calibration_frames: int = CALIBRATION_FRAMES) -> HybridDeformation:
    """Prepare the hybrid motion (METHODS §4) on a human body: method ``"hybrid"``.

    Parameters
    ----------
    body : Body
        A human body with landmarks ``T7`` and ``L3`` (:func:`undulate.body.swimmer.swimmer_body`).
    kick : DolphinKick, optional
        Limb kinematics (default METHODS §6.3).
    spine : mapping, optional
        The ``[kick]`` table: ``T7`` and ``L3`` sub-tables with ``offset`` (m, default the
        body's own prone deviation), ``amplitude`` (m) and ``phase`` (deg).
    k : float, sequence of 4 or mapping joint → float
        Blend factors of (M9) at shoulder, hip, knee, ankle.
    k2 : float, sequence of 4 or mapping joint → float, optional
        Volume-correction factors (default those of :mod:`undulate.deform.human.volume`).
    mode : {"exact", "static", "wave"}
        Volume-correction mode (M10).
    N : float or tuple of 3 floats, optional
        ``static``: the constant; ``wave``: ``(A_N, φ_N in degrees, N_0)``; default calibrated.
    calibration_frames : int
        Frames of the calibration cycle (modes static/wave).

    Returns
    -------
    HybridDeformation

    Notes
    -----
    (M11) moves T7 and L3, (M12) shapes the backbone and fixes ``u_H(t)`` by length
    consistency, (M3) maps the torso, (M7) hangs the limbs, (M9) and (M10) blend and
    correct the joints.  With the spine straight (offsets and amplitudes 0) the
    method is the volume-corrected chain motion.
    """
    require_human(body)
    if mode not in VOLUME_MODES:
        raise ConfigError(f"method.volume_mode = {mode!r}: choose one of {', '.join(VOLUME_MODES)}")
    missing = [n for n in VERTEBRAE if n not in body.landmarks]
    if missing:
        raise LandmarkError(f"body {body.name!r}: the hybrid method needs the landmark(s) "
                            f"{', '.join(missing)} in body.landmarks")
    kick = kick or DolphinKick()
    k2v = k2_vector(k2)
    prone = prone_pivots(body)
    radii = joint_radii(body)
    h = blend_half_widths(prone, radii, k)
    lm = body.landmarks
    angle = float(np.arctan2(*(prone[HIP] - prone[SHOULDER])[[DORSAL, 0]]))
    (u7, u3, uH), (dev7, dev3, _) = torso_frame(np.array([lm["T7"], lm["L3"], prone[HIP]]),
                                                prone[SHOULDER], angle)
    if not 0.0 < u7 < u3 < uH:
        raise LandmarkError(
            f"body {body.name!r}: T7 (u = {u7:.4g} m) and L3 (u = {u3:.4g} m) must lie in this "
            f"order between shoulder (0) and hip ({uH:.4g} m) along the torso; check the landmarks"
        )
    motion = spine_motion(spine, np.array([dev7, dev3]))
    knots = (float(u7), float(u3), float(uH))
    arms = body.vertex_parts == ARMS
    u, v = torso_frame(body.V[torso_map_points(body.V, arms, prone, h)], prone[SHOULDER], angle)
    motion, c = _fitted_spine(u, v, np.array([0.0, *knots]), motion, _spine_given(spine))

    def build(motion, c, wave=None):
        prone_spine = ProneSpine(pivots=prone, line_angle=angle, knots=knots,
                                 offsets=motion.offset)
        return HybridDeformation(body=body, kick=kick, spine=motion, prone_spine=prone_spine,
                                 half_widths=h, radii=radii, k2=k2v, mode=mode, wave=wave,
                                 spine_scale=c)

    dfm = build(motion, c)
    wave = volume_wave(mode, N, dfm.coefficients, dfm.V0, calibration_frames)
    return dfm if wave is None else build(motion, c, wave)


def _spine_given(spine) -> bool:
    """Whether the ``[kick]`` table sets an offset or an amplitude of T7 or L3."""
    if not isinstance(spine, Mapping):
        return False
    return any(isinstance(spine.get(n), Mapping) and ({"offset", "amplitude"} & set(spine[n]))
               for n in VERTEBRAE)


def _fitted_spine(u, v, knots, motion: SpineMotion, given: bool) -> tuple[SpineMotion, float]:
    """The spine motion the trunk ``(u, v)`` can follow (M26), or the refusal of a given one.

    A default motion (no offset or amplitude of T7 or L3 set) is scaled by ``c`` of
    :func:`~undulate.deform.human.spine_bend.spine_scale`; a given one is kept as it
    is and refused (exit 5) when its bend ratio (M24) reaches 1.
    """
    if given:
        b = bend_ratio(u, v, knots, motion)
        if b.ratio >= 1.0:
            raise ConfigError(bend_refusal(b))
        return motion, 1.0
    c = spine_scale(u, v, knots, motion)
    return (motion, 1.0) if c >= 1.0 else (scaled_motion(motion, c), c)
