"""Volume correction of the skin-stretched chain near the joints (METHODS §3.3, M10).

    p'' = p' + N(t) · k2_j · γ_j(d) · (p' − c(p')),   γ_j(d) = (1 − (d/h_j)²)²  for |d| < h_j

``p'`` is the skin-stretched position (M9), ``d`` the signed axial distance of
the prone point from the pivot plane of its zone ``j``, ``h_j`` the blend
half-width, ``c(p')`` the foot of the perpendicular from ``p'`` onto the local
skeleton line.  Inside zone ``j`` the point is rotated about ``P_j`` by the
blended angle ``a`` (M9); its local skeleton line is the line through ``P_j,t``
with the blended bone direction ``R(a) u(β)``, ``u(β) ∝ (1 − β) u_j−1 + β u_j``
(prone unit bone directions before and after the joint).  At the zone edges
this is exactly the bone of the part as placed (M7), and inside it turns
continuously, so the correction field has no seam at ``d = 0``.  With this line

    p' − c(p') = R(a) q_0,   q_0 = r − (r · u) u,   r = p_0 − P_j,0 − y_j e_y

is a prone vector turned with the point: everything but ``N`` is precomputed.
``y_j`` is the lateral offset of the joint on the point's side at knee and
ankle (each leg is corrected about its own axis) and 0 at the hip (the pelvis
is one piece).

Every vertex is affine in ``N``, so the enclosed volume is a cubic ``V(N)``;
mode ``exact`` solves ``V(N) = V_0`` per frame (smallest ``|N|`` real root),
``static`` uses a constant ``N``, ``wave`` the paper's ``N(t) = A_N sin(2πt +
φ_N) + N_0`` (P20) calibrated on one cycle of the exact ``N(t)``.

``k2`` defaults: 1 at hip and knee, 0 at the ankle (the feet keep their
shape, paper §4.2) and 0 at the shoulder.  The shoulder zone holds only arm
vertices (:mod:`undulate.deform.human.skin`), so a shoulder correction would
displace arm skin against the unmoved torso skin beside it; with the default
``θ_a = 0`` nothing bends there and no volume is lost.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from undulate.body.body import Body
from undulate.deform.human import volume_nb
from undulate.deform.human.chain import nearest_labels, prone_pivots
from undulate.deform.human.part_volume import PartVolume
from undulate.deform.human.skin import (
    DEFAULT_K,
    SkinDeformation,
    blend_zones,
    joint_factors,
    skin_stretched_deformation,
)
from undulate.deform.pose import Deformation, Pose
from undulate.errors import ConfigError, SolverError
from undulate.mesh.arrays import unsigned_indices
from undulate.mesh.measures import sums_origin, volume
from undulate.motion.kick import DolphinKick
from undulate.planar import rotate_in_plane
from undulate.vocabulary import (
    ANKLE,
    ARMS,
    DORSAL,
    FINGERTIPS,
    HIP,
    JOINT_NAMES,
    JOINT_PIVOT,
    KNEE,
    SHOULDER,
    TOE,
    VOLUME_MODES,
)

#: Default second factor ``k2_j`` at shoulder, hip, knee, ankle (module docstring).
DEFAULT_K2 = dict(zip(JOINT_NAMES, (0.0, 1.0, 1.0, 0.0), strict=True))
#: Frames of the calibration cycle of the ``wave`` and ``static`` modes.
CALIBRATION_FRAMES = 40


def gamma(d: np.ndarray, h: float) -> np.ndarray:
    """Weight ``γ(d) = (1 − (d/h)²)²`` for ``|d| < h``, 0 outside (M10)."""
    d = np.asarray(d, dtype=np.float64)
    if h <= 0:
        return np.zeros_like(d)
    s = np.clip(1.0 - (d / h) ** 2, 0.0, None)
    return s * s


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def correction_vectors(P: np.ndarray, arms: np.ndarray, body: Body, h: np.ndarray,
                       k2: np.ndarray) -> np.ndarray:
    """Prone correction vectors ``k2_j γ_j(d) q_0`` (n, 3) of (M10), zero outside every zone.

    Parameters
    ----------
    P : ndarray, shape (n, 3)
        Prone points, body frame.
    arms : ndarray of bool, shape (n,)
        Arm points (by label).
    body : Body
        The swimmer (pivots and left/right landmark pairs).
    h : ndarray, shape (4,)
        Blend half-widths at shoulder, hip, knee, ankle.
    k2 : ndarray, shape (4,)
        Second local factors.

    Returns
    -------
    ndarray, shape (n, 3)
        ``D_0``; at time t the correction is ``N(t) R(a) D_0`` (module docstring).
    """
    P = np.asarray(P, dtype=np.float64)
    prone = prone_pivots(body)
    z = blend_zones(P, arms, prone, h)
    bones = {  # prone unit bone directions before and after each joint
        0: (prone[FINGERTIPS] - prone[SHOULDER], prone[FINGERTIPS] - prone[SHOULDER]),
        1: (prone[HIP] - prone[SHOULDER], prone[KNEE] - prone[HIP]),
        2: (prone[KNEE] - prone[HIP], prone[ANKLE] - prone[KNEE]),
        3: (prone[ANKLE] - prone[KNEE], prone[TOE] - prone[ANKLE]),
    }
    pair = {0: "shoulders", 2: "knees", 3: "ankles"}
    D = np.zeros_like(P)
    for i in range(4):
        m = np.flatnonzero(z.zone == i)
        if m.size == 0 or k2[i] == 0:
            continue
        b = z.beta[m, None]
        u = _unit((1.0 - b) * _unit(bones[i][0]) + b * _unit(bones[i][1]))
        r = P[m] - prone[JOINT_PIVOT[i]]
        if i in pair and pair[i] in body.landmarks:
            r[:, 1] -= np.sign(P[m, 1]) * np.abs(body.landmarks[pair[i]][:, 1]).mean()
        q = r - np.einsum("ij,ij->i", r, u)[:, None] * u
        D[m] = (k2[i] * gamma(z.d[m], h[i]))[:, None] * q
    return D


def volume_cubic(V: np.ndarray, D: np.ndarray, F: np.ndarray,
                 faces: np.ndarray | None = None) -> np.ndarray:
    """Coefficients ``(c0, c1, c2, c3)`` of ``V(N) = volume(V + N D)``.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices at ``N = 0``.
    D : ndarray, shape (n, 3)
        Displacement per unit ``N``.
    F : ndarray of int, shape (m, 3)
        Closed, outward faces.
    faces : ndarray of int, optional
        The faces with a non-zero ``D`` at a corner (the others add only to ``c0``).

    Returns
    -------
    ndarray, shape (4,)
        ``V(N) = c0 + c1 N + c2 N² + c3 N³``.

    Notes
    -----
    Per face ``(a + N da) · ((b + N db) × (c + N dc)) / 6`` expanded in ``N``;
    positions are taken relative to the centroid for round-off (each coefficient
    of a closed mesh is translation invariant).
    """
    Fs = F if faces is None else F[faces]
    o = V.mean(axis=0)
    a, b, c = (V[Fs[:, i]] - o for i in range(3))
    da, db, dc = (D[Fs[:, i]] for i in range(3))

    def triple(x, y, w):
        return np.einsum("ij,ij->", x, np.cross(y, w))

    c1 = triple(da, b, c) + triple(a, db, c) + triple(a, b, dc)
    c2 = triple(a, db, dc) + triple(da, db, c) + triple(da, b, dc)
    c3 = triple(da, db, dc)
    return np.array([volume(V, F), c1 / 6.0, c2 / 6.0, c3 / 6.0])


def cubic_faces(F: np.ndarray, slot: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Faces laid out for :func:`volume_cubic_terms`: by smallest vertex, and the touched ones.

    Parameters
    ----------
    F : ndarray of int, shape (m, 3)
        Faces.
    slot : ndarray of int, shape (n,)
        Row of each vertex's correction vector, −1 where it has none.

    Returns
    -------
    F_sorted : ndarray, shape (m, 3)
        The faces in order of their smallest vertex (contiguous, int32 when it fits):
        on a body laid out along its axis the corners are then read nearly in order.
    touched : ndarray of int, shape (k,)
        Rows of ``F_sorted`` with a corrected corner.
    """
    F = np.asarray(F)
    it = np.int32 if max(len(slot), len(F)) < 2**31 - 1 else np.int64
    Fs = np.ascontiguousarray(F[np.argsort(F.min(axis=1), kind="stable")], dtype=it)
    touched = np.flatnonzero((np.asarray(slot)[Fs] >= 0).any(axis=1)).astype(it)
    return Fs, touched


def volume_cubic_terms(V, F, faces, slot, D, *,
                       volume6=None) -> tuple[float, float, float, float]:
    """``6 (c0, c1, c2, c3)`` of ``volume(V + N D)`` as :func:`volume_cubic`.

    ``c0`` sums every face of ``F`` (:func:`undulate.deform.human.volume_nb.face_volume6`),
    or is ``volume6(origin)`` when given (:meth:`PartVolume.volume6` of the frame);
    ``c1..c3`` the faces ``faces`` only (:func:`undulate.deform.human.volume_nb.cubic_terms6`),
    with the displacement of vertex ``i``
    ``D[slot[i]]`` (zero where ``slot[i] < 0``).  Positions are taken about
    :func:`undulate.mesh.measures.sums_origin` (the mean of a few strided vertices: any
    point near the body conditions the sums).
    """
    V = np.ascontiguousarray(V, dtype=np.float64)
    F = np.ascontiguousarray(F)
    o = sums_origin(V)
    ox, oy, oz = float(o[0]), float(o[1]), float(o[2])
    F = unsigned_indices(F)  # faces and rows are never negative; slot has -1 sentinels
    c1, c2, c3 = volume_nb.cubic_terms6(V, F, unsigned_indices(np.ascontiguousarray(faces)),
                                        np.ascontiguousarray(slot),
                              np.ascontiguousarray(D, dtype=np.float64), ox, oy, oz)
    c0 = volume_nb.face_volume6(V, F, ox, oy, oz) if volume6 is None else volume6((ox, oy, oz))
    return c0, c1, c2, c3


def smallest_root(coeffs: np.ndarray, target: float) -> float:
    """Real root of ``c0 + c1 N + c2 N² + c3 N³ = target`` with the smallest ``|N|``.

    Raises
    ------
    SolverError
        When the volume does not depend on ``N`` or the cubic has no real root.
    """
    c0, c1, c2, c3 = coeffs
    scale = max(abs(c1), abs(c2), abs(c3))
    if scale == 0.0:
        raise SolverError(
            "volume correction: no vertex lies in a corrected joint zone (all k2 = 0 or "
            "no blend zone), so N cannot change the volume; raise method.k2 or method.k"
        )
    roots = np.roots(np.trim_zeros([c3, c2, c1, c0 - target], "f"))
    real = roots[np.abs(roots.imag) <= 1e-9 * np.maximum(1.0, np.abs(roots))].real
    if real.size == 0:
        raise SolverError("volume correction: V(N) = V0 has no real root this frame")
    N = real[np.argmin(np.abs(real))]
    for _ in range(2):  # Newton polish on the cubic
        f = ((c3 * N + c2) * N + c1) * N + c0 - target
        df = (3 * c3 * N + 2 * c2) * N + c1
        if df != 0:
            N -= f / df
    return float(N)


def calibrate_wave(t: np.ndarray, N_exact: np.ndarray, coeffs: np.ndarray,
                   V0: float) -> tuple[float, float, float]:
    """Fit ``N(t) = A_N sin(2πt + φ_N) + N_0`` (P20) to one cycle of the exact ``N(t)``.

    Parameters
    ----------
    t : ndarray, shape (K,)
        Evenly spaced cycle times ``k/K``.
    N_exact : ndarray, shape (K,)
        Exact ``N`` per frame.
    coeffs : ndarray, shape (K, 4)
        Volume cubic per frame (:func:`volume_cubic`).
    V0 : float
        Prone volume.

    Returns
    -------
    A_N, phi_N, N_0 : float
        Amplitude, phase (radians) and offset.

    Notes
    -----
    ``N_0`` is the constant ``N`` whose mean volume error over the cycle is zero
    (the mean cubic equals ``V_0``).  The phase maximises the circular
    cross-correlation ``Σ_k ñ_k sin(2π t_k + φ)`` of the zero-mean exact curve
    ``ñ`` with the unit wave, ``φ = atan2(Σ ñ cos 2πt, Σ ñ sin 2πt)``; the
    amplitude is then the least-squares fit ``Σ ñ s / Σ s²``, ``s = sin(2πt + φ)``.
    """
    N0 = smallest_root(coeffs.mean(axis=0), V0)
    n = N_exact - N_exact.mean()
    w = 2 * np.pi * np.asarray(t)
    phi = float(np.arctan2(n @ np.cos(w), n @ np.sin(w)))
    s = np.sin(w + phi)
    A = float(n @ s / (s @ s))
    return A, phi, N0


@dataclass(frozen=True)
class VolumeCorrectedDeformation(Deformation):
    """Skin-stretched chain with the volume correction (M10): method ``"volume-corrected"``.

    Attributes
    ----------
    skin : SkinDeformation
        The underlying (M9) motion.
    mode : {"exact", "static", "wave"}
        How ``N(t)`` is chosen.
    k2 : ndarray, shape (4,)
        Second local factors at shoulder, hip, knee, ankle.
    wave : tuple of float or None
        ``(A_N, φ_N, N_0)`` (radians) for mode ``wave``; the constant is ``N_0`` in mode
        ``static``.
    """

    skin: SkinDeformation
    mode: str = "exact"
    k2: np.ndarray = field(default_factory=lambda: np.array(list(DEFAULT_K2.values())))
    wave: tuple | None = None
    name: str = "volume-corrected"

    @property
    def body(self) -> Body:
        """The prone swimmer."""
        return self.skin.body

    @property
    def kick(self) -> DolphinKick:
        """The kinematics."""
        return self.skin.kick

    @cached_property
    def D0(self) -> np.ndarray:
        """Prone correction vectors per vertex (n, 3)."""
        b = self.body
        return correction_vectors(b.V, b.vertex_parts == ARMS, b, self.skin.half_widths,
                                  self.k2)

    @cached_property
    def faces(self) -> np.ndarray:
        """Faces with a corrected corner."""
        moved = np.any(self.D0 != 0, axis=1)
        return np.flatnonzero(moved[self.body.F].any(axis=1))

    @cached_property
    def V0(self) -> float:
        """Prone volume."""
        return volume(self.body.V, self.body.F)

    @cached_property
    def moved(self) -> np.ndarray:
        """Vertices with a non-zero correction vector (the only ones (M10) moves)."""
        return np.flatnonzero(np.any(self.D0 != 0, axis=1))

    @cached_property
    def _slot(self) -> np.ndarray:
        # the index type of cubic_faces and of the hybrid's slots: one compiled version
        # of volume_nb.cubic_terms6 serves both methods
        it = np.int32 if max(self.body.n_vertices, self.body.n_faces) < 2**31 - 1 else np.int64
        slot = np.full(self.body.n_vertices, -1, dtype=it)
        slot[self.moved] = np.arange(len(self.moved))
        return slot

    def _frame(self, t: float, *, cubic: bool = True) -> tuple[Pose, np.ndarray, np.ndarray]:
        """(M9) pose, ``R(a) D_0`` of the :attr:`moved` vertices and the volume cubic."""
        p = self.skin.pose(t)
        m, D0m = self._moved_rows
        Dt = rotate_in_plane(D0m, p.bend_angle[m], DORSAL)
        if not cubic:
            return p, Dt, None
        F, touched = self._cubic_faces
        # c0 by rigid parts: each part's faces summed once, the others each frame
        plan, parts = self.skin.plan, self._parts
        ang = plan.coeff[parts.slots] @ self.kick.joint_angles(t)
        P = self.kick.pivots(t, self.skin.prone)[plan.pivot[parts.slots]]
        c = volume_cubic_terms(p.V, F, touched, self._slot, Dt,
                               volume6=lambda o: parts.volume6(p.V, ang, P, o))
        return p, Dt, np.array(c) / 6.0

    @cached_property
    def _moved_rows(self) -> tuple[np.ndarray, np.ndarray]:
        """:attr:`moved` (int32 where it fits, as the compiled passes take it) and their ``D_0``."""
        m = self.moved
        it = np.int32 if self.body.n_vertices < 2**31 - 1 else np.int64
        return m.astype(it), np.ascontiguousarray(self.D0[m])

    @cached_property
    def _parts(self) -> PartVolume:
        """The skin-stretched chain's rigid parts' volume sums (:class:`PartVolume`)."""
        plan = self.skin.plan
        rigid = np.bincount(plan.slot)[plan.slot] > 1  # a blend vertex has a slot of its own
        return PartVolume.build(self.skin.rel, plan.slot, rigid, self.body.F)

    @cached_property
    def _cubic_faces(self) -> tuple[np.ndarray, np.ndarray]:
        return cubic_faces(self.body.F, self._slot)

    def exact_N(self, t: float) -> float:
        """``N`` that restores the prone volume at ``t`` (smallest ``|N|`` root)."""
        _, _, c = self._frame(t)
        return smallest_root(c, self.V0)

    def N(self, t: float, coeffs: np.ndarray | None = None) -> float:
        """``N(t)`` of the mode (``coeffs``: the frame's volume cubic, for mode exact)."""
        if self.mode == "exact":
            return smallest_root(coeffs if coeffs is not None else self._frame(t)[2], self.V0)
        A, phi, N0 = self.wave
        if self.mode == "static":
            return float(N0)
        return float(A * np.sin(2 * np.pi * t + phi) + N0)

    def pose(self, t: float) -> Pose:
        """Return the body at cycle time ``t``: (M9) plus ``N(t) R(a) D_0`` (M10)."""
        p, Dt, c = self._frame(t, cubic=self.mode == "exact")
        N = self.N(t, c)
        V = p.V  # a fresh array of this frame
        volume_nb.add_scaled_rows(V, self._moved_rows[0], Dt, float(N))  # V[moved] += N Dt
        return Pose(t=p.t, V=V, skeleton=p.skeleton, bend_angle=p.bend_angle)

    def pose_reference(self, t: float) -> Pose:
        """:meth:`pose` by :func:`volume_cubic` on the full correction field in numpy."""
        p = self.skin.pose_reference(t)
        Dt = rotate_in_plane(self.D0, p.bend_angle, DORSAL)
        c = volume_cubic(p.V, Dt, self.body.F, self.faces) if self.mode == "exact" else None
        N = self.N(t, c)
        return Pose(t=p.t, V=p.V + N * Dt, skeleton=p.skeleton, bend_angle=p.bend_angle)

    def map_points(self, P0: np.ndarray, t: float) -> np.ndarray:
        """Move prone points ``P0`` (p, 3) with the body's ``N(t)``."""
        P0 = np.asarray(P0, dtype=np.float64).reshape(-1, 3)
        arms = nearest_labels(self.body, P0) == ARMS
        D = correction_vectors(P0, arms, self.body, self.skin.half_widths, self.k2)
        w = self.skin.weights_of(P0, arms)
        angle = w.coeff @ self.kick.joint_angles(t)
        return self.skin.map_points(P0, t) + self.N(t) * rotate_in_plane(D, angle, DORSAL)

    def report(self) -> dict:
        """Skin report plus the volume-correction mode, factors and wave parameters."""
        out = self.skin.report()
        out["volume_mode"] = self.mode
        for name, v in zip(JOINT_NAMES, self.k2, strict=True):
            out[f"k2_{name}"] = float(v)
        if self.wave is not None:
            A, phi, N0 = self.wave
            out.update(N_amplitude=A, N_phase_deg=float(np.degrees(phi)), N_offset=N0)
        return out


def volume_corrected_deformation(
    body: Body, kick: DolphinKick | None = None, *, mode: str = "exact", N=None,
    k=DEFAULT_K, k2=None, calibration_frames: int = CALIBRATION_FRAMES,
) -> VolumeCorrectedDeformation:
    """Prepare the volume-corrected chain motion (M10) on a human body.

    Parameters
    ----------
    body : Body
        A human body (:func:`undulate.body.swimmer.swimmer_body`).
    kick : DolphinKick, optional
        Kinematics (default METHODS §6.3).
    mode : {"exact", "static", "wave"}
        ``exact``: ``N`` solved per frame; ``static``: constant ``N`` (default the
        calibrated ``N_0``, zero mean volume error); ``wave``: (P20), calibrated on
        one cycle unless given.
    N : float or tuple of 3 floats, optional
        ``static``: the constant; ``wave``: ``(A_N, φ_N in degrees, N_0)``.
    k : float, sequence of 4 or mapping joint → float
        Blend factors of (M9).
    k2 : float, sequence of 4 or mapping joint → float, optional
        Second local factors (default :data:`DEFAULT_K2`; a mapping fills the
        joints it does not name from the default).
    calibration_frames : int
        Frames of the calibration cycle.

    Returns
    -------
    VolumeCorrectedDeformation

    Notes
    -----
    (M10), METHODS §3.3; the exact mode uses the cubic ``V(N)``
    (:func:`volume_cubic`, :func:`smallest_root`).
    """
    if mode not in VOLUME_MODES:
        raise ConfigError(f"method.volume_mode = {mode!r}: choose one of {', '.join(VOLUME_MODES)}")
    k2v = k2_vector(k2)
    skin = skin_stretched_deformation(body, kick, k=k)
    dfm = VolumeCorrectedDeformation(skin=skin, mode=mode, k2=k2v)
    wave = volume_wave(mode, N, lambda t: dfm._frame(t)[2], dfm.V0, calibration_frames)
    if wave is not None:
        dfm = VolumeCorrectedDeformation(skin=skin, mode=mode, k2=k2v, wave=wave)
    return dfm


def k2_vector(k2) -> np.ndarray:
    """The four volume-correction factors (shoulder, hip, knee, ankle) from ``method.k2``.

    Parameters
    ----------
    k2 : None, float, sequence of 4 or mapping joint → float
        ``None``: :data:`DEFAULT_K2`; a mapping fills the joints it does not name
        from the default.

    Returns
    -------
    ndarray, shape (4,)
    """
    if k2 is None:
        return np.array([DEFAULT_K2[j] for j in JOINT_NAMES])
    if isinstance(k2, Mapping):
        return joint_factors({**DEFAULT_K2, **k2}, "k2")
    return joint_factors(k2, "k2")


def volume_wave(mode: str, N, frame_coeffs: Callable[[float], np.ndarray], V0: float,
                calibration_frames: int = CALIBRATION_FRAMES) -> tuple | None:
    """``(A_N, φ_N, N_0)`` of the modes ``static`` / ``wave``, given or calibrated (M10).

    Parameters
    ----------
    mode : {"exact", "static", "wave"}
        Volume-correction mode.
    N : float, tuple of 3 floats or None
        ``static``: the constant; ``wave``: ``(A_N, φ_N in degrees, N_0)``; ``None``:
        calibrate on one cycle.
    frame_coeffs : callable
        ``t -> (c0, c1, c2, c3)``, the cubic ``V(N)`` of the frame at cycle time ``t``.
    V0 : float
        Prone volume (m³).
    calibration_frames : int
        Frames of the calibration cycle.

    Returns
    -------
    tuple of 3 floats or None
        ``None`` in mode ``exact``; ``(0, 0, N_0)`` in mode ``static``.

    Notes
    -----
    Calibration: the exact ``N(t_k)`` (smallest root of the cubic) on
    ``calibration_frames`` equally spaced times, fitted by :func:`calibrate_wave`.
    """
    if mode == "static" and N is not None:
        return (0.0, 0.0, _finite(N, "N"))
    if mode == "wave" and N is not None:
        try:
            A, phi, N0 = (float(v) for v in N)
        except (TypeError, ValueError):
            raise ConfigError(
                f"method.N = {N!r}: mode 'wave' needs [amplitude, phase in degrees, offset]"
            ) from None
        return (_finite(A, "N amplitude"), np.radians(_finite(phi, "N phase")),
                _finite(N0, "N offset"))
    if mode not in ("static", "wave"):
        return None
    if calibration_frames < 4:
        raise ConfigError(f"calibration_frames = {calibration_frames}: need at least 4")
    t = np.arange(calibration_frames) / calibration_frames
    coeffs = np.array([frame_coeffs(float(tk)) for tk in t])
    Nk = np.array([smallest_root(c, V0) for c in coeffs])
    wave = calibrate_wave(t, Nk, coeffs, V0)
    return (0.0, 0.0, wave[2]) if mode == "static" else wave


def _finite(v, what: str) -> float:
    try:
        x = float(v)
    except (TypeError, ValueError):
        x = float("nan")
    if not np.isfinite(x):
        raise ConfigError(f"method.{what} = {v!r}: expected a finite number")
    return x
