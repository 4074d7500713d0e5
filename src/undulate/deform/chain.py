"""Dolphin kick as a chain of rigid bones (METHODS §3, §3.1, §6.3).

Kinematics (M5)–(M7) place the pivots; every vertex is then rotated about one
pivot by an angle that is a linear combination of the joint angles:

    p_t = R(c · θ(t)) (p_0 − P_j,0) + P_j,t,   θ = (θ_1, θ_2, θ_3, θ_4, θ_a)

with a per-vertex pivot ``j`` and coefficient row ``c``.  The rigid motion (M8)
has steps for ``c`` (1 for the joints proximal to the vertex's part, 0 for the
distal ones); skin stretching (M9, :mod:`undulate.deform.skin`) replaces the
steps by smooth blends near the joints.  Both use :class:`ChainWeights` and
:func:`chain_positions`.

Sign convention (M6): a positive joint angle moves the distal end towards the
back (``+z``).  Legs point along ``+x``, so their angles enter the
``x → z`` rotation of :func:`undulate.deform.pose.rotate_in_plane` with a plus
sign; the arms point along ``−x`` (fingertips in front of the head), so the
arms' own angle ``θ_a`` enters with a minus sign: the arm rotation is
``α_1 − θ_a``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, fields
from functools import cached_property

import numpy as np

from undulate.body.body import Body
from undulate.body.swimmer import ARMS, PIVOT_NAMES
from undulate.deform.pose import Pose, rotate_in_plane
from undulate.errors import ConfigError

#: Index of each pivot in the (6, 3) pivot arrays (order of ``PIVOT_NAMES``).
FINGERTIPS, SHOULDER, HIP, KNEE, ANKLE, TOE = range(6)
#: Columns of the joint-angle vector θ: torso, hip, knee, ankle, arms.
ANGLE_NAMES = ("torso", "hip", "knee", "ankle", "arms")
W = 2  # human bending coordinate: z


@dataclass(frozen=True)
class DolphinKick:
    """Kinematic parameters of the dolphin kick (METHODS §6.3 defaults).

    Angles are ``(mean, amplitude, phase)`` in degrees, phases relative to the
    shoulder heave; the heave amplitude is in metres, its phase in degrees.

    Attributes
    ----------
    heave_amplitude : float
        ``A_z`` of (M5), metres.
    heave_phase : float
        ``φ_z`` of (M5), degrees.
    torso, hip, knee, ankle, arms : tuple of float
        ``(θ_i0, A_i, φ_i)`` of (M6), degrees.
    frequency : float
        Kick frequency, Hz (only for velocities in physical time).
    """

    heave_amplitude: float = 0.035
    heave_phase: float = 0.0
    torso: tuple = (0.0, 5.3, 280.0)
    hip: tuple = (5.0, 17.9, 217.0)
    knee: tuple = (30.0, 31.8, 116.0)
    ankle: tuple = (0.0, 15.3, 325.0)
    arms: tuple = (0.0, 0.0, 0.0)
    frequency: float = 2.0

    def __post_init__(self):
        for name in ANGLE_NAMES:
            v = getattr(self, name)
            try:
                a = tuple(float(x) for x in v)
            except (TypeError, ValueError):
                a = ()
            if len(a) != 3 or not all(np.isfinite(a)):
                raise ConfigError(
                    f"motion.{name} = {v!r}: expected [mean, amplitude, phase] in degrees"
                )
            object.__setattr__(self, name, a)
        for name in ("heave_amplitude", "heave_phase", "frequency"):
            if not np.isfinite(float(getattr(self, name))):
                raise ConfigError(f"motion.{name} = {getattr(self, name)!r}: not a finite number")
        if not self.frequency > 0:
            raise ConfigError(f"motion.frequency = {self.frequency!r}: must be positive (Hz)")

    @classmethod
    def from_mapping(cls, table: Mapping) -> DolphinKick:
        """Build from a configuration table with the field names; unknown keys are an error."""
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(table) - names)
        if unknown:
            raise ConfigError(
                f"motion: unknown key(s) {', '.join(unknown)}; known: {', '.join(sorted(names))}"
            )
        return cls(**dict(table))

    @cached_property
    def _table(self) -> np.ndarray:
        """Rows (mean, amplitude, phase) in radians for θ_1..θ_4, θ_a."""
        return np.radians(np.array([getattr(self, n) for n in ANGLE_NAMES], dtype=np.float64))

    def heave(self, t) -> np.ndarray:
        """Shoulder heave ``z_S(t) = A_z sin(2π t + φ_z)`` (M5), metres."""
        return self.heave_amplitude * np.sin(2 * np.pi * np.asarray(t, float)
                                             + np.radians(self.heave_phase))

    def joint_angles(self, t) -> np.ndarray:
        """Relative joint angles ``θ_i(t) = θ_i0 + A_i sin(2π t + φ_i)`` (M6), radians.

        Parameters
        ----------
        t : float or ndarray, shape (k,)
            Cycle time(s).

        Returns
        -------
        ndarray, shape (5,) or (k, 5)
            ``θ_1`` (torso), ``θ_2`` (hip), ``θ_3`` (knee), ``θ_4`` (ankle), ``θ_a`` (arms).
        """
        tab = self._table
        tt = np.asarray(t, dtype=np.float64)[..., None]
        return tab[:, 0] + tab[:, 1] * np.sin(2 * np.pi * tt + tab[:, 2])

    def absolute_angles(self, t) -> np.ndarray:
        """``α_n = Σ_{i ≤ n} θ_i`` (M6) for torso, thigh, shank, foot, and the arms' ``α_1 − θ_a``.

        Returns
        -------
        ndarray, shape (5,) or (k, 5)
            Rotation angles in the ``x → z`` sense, radians.
        """
        th = self.joint_angles(t)
        a = np.cumsum(th[..., :4], axis=-1)
        return np.concatenate([a, a[..., :1] - th[..., 4:5]], axis=-1)

    def pivots(self, t: float, prone: np.ndarray) -> np.ndarray:
        """Pivot positions at time ``t`` (M5), (M7).

        Parameters
        ----------
        t : float
            Cycle time.
        prone : ndarray, shape (6, 3)
            Prone fingertips, shoulder, hip, knee, ankle, toe tip (body frame).

        Returns
        -------
        ndarray, shape (6, 3)
            The same points as placed at ``t``: ``P_n,t = R(α_n)(P_n,0 − P_n−1,0) + P_n−1,t``,
            the shoulder heaving along ``z``, the fingertips on the arm (angle ``α_1 − θ_a``).
        """
        P0 = np.asarray(prone, dtype=np.float64)
        a = self.absolute_angles(t)
        Pt = np.empty_like(P0)
        Pt[SHOULDER] = P0[SHOULDER] + np.array([0.0, 0.0, float(self.heave(t))])
        for n, alpha in zip((HIP, KNEE, ANKLE, TOE), a[:4], strict=True):
            Pt[n] = rotate_in_plane((P0[n] - P0[n - 1])[None], alpha, W)[0] + Pt[n - 1]
        Pt[FINGERTIPS] = (rotate_in_plane((P0[FINGERTIPS] - P0[SHOULDER])[None], a[4], W)[0]
                          + Pt[SHOULDER])
        return Pt


def prone_pivots(body: Body) -> np.ndarray:
    """The (6, 3) prone pivots fingertips, shoulder, hip, knee, ankle, toe of a human body."""
    return np.array([body.landmarks[n] for n in PIVOT_NAMES], dtype=np.float64)


@dataclass(frozen=True)
class ChainWeights:
    """Per-vertex data of a chain motion: the pivot and the angle coefficients.

    Attributes
    ----------
    pivot : ndarray of int, shape (n,)
        Index (into the six pivots) of the pivot each vertex rotates about.
    coeff : ndarray, shape (n, 5)
        The vertex's rotation angle is ``coeff @ θ(t)`` (θ as in
        :meth:`DolphinKick.joint_angles`).
    """

    pivot: np.ndarray
    coeff: np.ndarray


def plane_pivot(x: np.ndarray, prone: np.ndarray) -> np.ndarray:
    """Proximal pivot of the plane-split part (torso, thigh, shank, foot) at axial ``x``."""
    return SHOULDER + np.searchsorted(prone[[HIP, KNEE, ANKLE], 0], x, side="right")


def rigid_weights(P: np.ndarray, arms: np.ndarray, prone: np.ndarray) -> ChainWeights:
    """Step coefficients of the rigid motion (M8).

    Parameters
    ----------
    P : ndarray, shape (n, 3)
        Prone points, body frame.
    arms : ndarray of bool, shape (n,)
        True for arm and hand points (told by label, METHODS §3).
    prone : ndarray, shape (6, 3)
        Prone pivots.

    Returns
    -------
    ChainWeights
        Arms about the shoulder with ``α_1 − θ_a``; torso (with head) about the
        shoulder with ``α_1``; thighs about the hip (``α_2``), shanks about the knee
        (``α_3``), feet about the ankle (``α_4``), split by the planes ``x = const``.
    """
    x = np.asarray(P, float)[:, 0]
    pivot = plane_pivot(x, prone)
    coeff = np.zeros((len(x), 5))
    coeff[:, 0] = 1.0
    for j, col in ((HIP, 1), (KNEE, 2), (ANKLE, 3)):
        coeff[:, col] = (pivot >= j).astype(float)
    pivot[arms] = SHOULDER
    coeff[arms] = [1.0, 0.0, 0.0, 0.0, -1.0]
    return ChainWeights(pivot=pivot, coeff=coeff)


def chain_positions(rel: np.ndarray, weights: ChainWeights, Pt: np.ndarray,
                    theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Move prone points by a chain motion.

    Parameters
    ----------
    rel : ndarray, shape (n, 3)
        ``p_0 − P_j,0`` per point (prone offset from its pivot).
    weights : ChainWeights
        Pivot and coefficients per point.
    Pt : ndarray, shape (6, 3)
        Pivots at time t.
    theta : ndarray, shape (5,)
        Joint angles at time t, radians.

    Returns
    -------
    V : ndarray, shape (n, 3)
        ``R(c · θ) (p_0 − P_j,0) + P_j,t`` (M8; M9 with blended ``c``).
    angle : ndarray, shape (n,)
        The rotation angle per point.
    """
    angle = weights.coeff @ theta
    return rotate_in_plane(rel, angle, W) + Pt[weights.pivot], angle


def _nearest_labels(body: Body, P: np.ndarray) -> np.ndarray:
    from scipy.spatial import cKDTree

    return body.vertex_parts[cKDTree(body.V).query(P)[1]]


@dataclass(frozen=True)
class ChainDeformation:
    """A chain motion prepared on a human body (rigid or skin-stretched).

    Attributes
    ----------
    name : str
        Method name (METHODS §7).
    body : Body
        The prone swimmer.
    kick : DolphinKick
        Kinematics.
    weights_of : callable
        ``weights_of(P, arms) -> ChainWeights`` for prone points ``P`` (n, 3).
    """

    name: str
    body: Body
    kick: DolphinKick
    weights_of: Callable = field(repr=False)

    @cached_property
    def prone(self) -> np.ndarray:
        """Prone pivots (6, 3)."""
        return prone_pivots(self.body)

    @cached_property
    def weights(self) -> ChainWeights:
        """Per-vertex weights of the body's vertices."""
        return self.weights_of(self.body.V, self.body.vertex_parts == ARMS)

    @cached_property
    def rel(self) -> np.ndarray:
        """``p_0 − P_j,0`` per vertex."""
        return self.body.V - self.prone[self.weights.pivot]

    def skeleton(self, t: float) -> np.ndarray:
        """Bone chain fingertips, shoulder, hip, knee, ankle, toe at ``t`` (6, 3)."""
        return self.kick.pivots(t, self.prone)

    @cached_property
    def plan(self):
        """The compiled one-pass layout of the vertices (:class:`undulate.kernels.ChainPlan`)."""
        from undulate.kernels import ChainPlan

        return ChainPlan.build(self.weights)

    def pose(self, t: float) -> Pose:
        """Return the body at cycle time ``t`` (M5)–(M8).

        Notes
        -----
        One compiled pass in the body's vertex order (:attr:`plan`): each rigid
        part's rotation is computed once, blend-zone vertices get their own
        angle; equal to :meth:`pose_reference` to rounding.
        """
        Pt = self.kick.pivots(t, self.prone)
        V, angle = self.plan.positions(self.rel, Pt, self.kick.joint_angles(t))
        return Pose(t=float(t), V=V, skeleton=Pt, bend_angle=angle)

    def pose_reference(self, t: float) -> Pose:
        """:meth:`pose` by :func:`chain_positions` in numpy (M5)–(M8)."""
        Pt = self.kick.pivots(t, self.prone)
        V, angle = chain_positions(self.rel, self.weights, Pt, self.kick.joint_angles(t))
        return Pose(t=float(t), V=V, skeleton=Pt, bend_angle=angle)

    def map_points(self, P0: np.ndarray, t: float) -> np.ndarray:
        """Move prone points ``P0`` (p, 3); arms are told by the label of the nearest vertex."""
        P0 = np.asarray(P0, dtype=np.float64).reshape(-1, 3)
        w = self.weights_of(P0, _nearest_labels(self.body, P0) == ARMS)
        Pt = self.kick.pivots(t, self.prone)
        return chain_positions(P0 - self.prone[w.pivot], w, Pt, self.kick.joint_angles(t))[0]

    def report(self) -> dict:
        """Peak-to-peak excursions of the pivots over a cycle (METHODS §6.3), metres."""
        return {f"excursion_{k}_m": v for k, v in excursions(self.kick, self.body).items()}


def rigid_deformation(body: Body, kick: DolphinKick | None = None) -> ChainDeformation:
    """The simple rigid motion (M8) of a human body: method ``"rigid"``.

    Parameters
    ----------
    body : Body
        A human body with landmarks and ``vertex_parts``
        (:func:`undulate.body.swimmer.swimmer_body`).
    kick : DolphinKick, optional
        Kinematics (default METHODS §6.3).

    Returns
    -------
    ChainDeformation
        ``pose(t)``: vertices by (M8), skeleton the six pivots by (M7), bend angle the
        part's ``α``.

    Notes
    -----
    Every bone is rotated as a whole, so every segment length of the skeleton is
    exact; at the joints the skin overlaps on the flexed side and tears on the
    extended side (METHODS §3.1).
    """
    _require_human(body)
    prone = prone_pivots(body)
    return ChainDeformation(name="rigid", body=body, kick=kick or DolphinKick(),
                            weights_of=lambda P, arms: rigid_weights(P, arms, prone))


def _require_human(body: Body) -> None:
    if body.kind != "human" or body.vertex_parts is None:
        raise ConfigError(
            f"body {body.name!r}: the chain methods need a human body with part labels "
            "(body.kind = 'human'); prepare it with swimmer_body"
        )
    missing = [n for n in PIVOT_NAMES if n not in body.landmarks]
    if missing:
        raise ConfigError(f"body {body.name!r}: missing landmark(s) {', '.join(missing)}")


def excursions(kick: DolphinKick, body: Body, frames: int = 100) -> dict:
    """Peak-to-peak vertical excursions of the pivots over one cycle (METHODS §6.3).

    Parameters
    ----------
    kick : DolphinKick
        Kinematics.
    body : Body
        The swimmer (its segment lengths matter).
    frames : int
        Samples of the cycle.

    Returns
    -------
    dict of str to float
        ``shoulder``, ``hip``, ``knee``, ``ankle``, ``toe``: ``max z − min z`` in metres.
    """
    prone = prone_pivots(body)
    z = np.array([kick.pivots(t, prone)[:, W] for t in np.arange(frames) / frames])
    names = ("shoulder", "hip", "knee", "ankle", "toe")
    idx = (SHOULDER, HIP, KNEE, ANKLE, TOE)
    return {n: float(np.ptp(z[:, i])) for n, i in zip(names, idx, strict=True)}
