"""Dolphin kick as a chain of rigid bones (METHODS §3, §3.1, §6.3).

Kinematics (M5)–(M7) place the pivots; every vertex is then rotated about one
pivot by an angle that is a linear combination of the joint angles:

    p_t = R(c · θ(t)) (p_0 − P_j,0) + P_j,t,   θ = (θ_1, θ_2, θ_3, θ_4, θ_a)

with a per-vertex pivot ``j`` and coefficient row ``c``.  The rigid motion (M8)
has steps for ``c`` (1 for the joints proximal to the vertex's part, 0 for the
distal ones); skin stretching (M9, :mod:`undulate.deform.human.skin`) replaces the
steps by smooth blends near the joints.  Both use :class:`ChainWeights` and
:func:`chain_positions`.

Sign convention (M6): a positive joint angle moves the distal end towards the
back (``+z``).  Legs point along ``+x``, so their angles enter the
``x → z`` rotation of :func:`undulate.planar.rotate_in_plane` with a plus
sign; the arms point along ``−x`` (fingertips in front of the head), so the
arms' own angle ``θ_a`` enters with a minus sign: the arm rotation is
``α_1 − θ_a``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from scipy.spatial import cKDTree

from undulate.body.body import Body
from undulate.deform.human import chain_nb
from undulate.deform.pose import Deformation, Pose
from undulate.errors import ConfigError
from undulate.mesh.arrays import unsigned_indices
from undulate.motion.kick import DolphinKick
from undulate.planar import rotate_in_plane
from undulate.vocabulary import ANKLE, ARMS, DORSAL, HIP, KNEE, PIVOT_NAMES, SHOULDER, TOE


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
    return rotate_in_plane(rel, angle, DORSAL) + Pt[weights.pivot], angle


def rigid_groups(weights: ChainWeights, min_group: int) -> tuple[np.ndarray, int]:
    """Group vertices by (pivot, angle-coefficient row): the rigid parts of a chain.

    Parameters
    ----------
    weights : ChainWeights
        Pivot and angle coefficients per vertex.
    min_group : int
        A (pivot, coefficient row) shared by at least this many vertices is a rigid part.

    Returns
    -------
    gid : ndarray of int, shape (n,)
        Group of each vertex; every blend-zone vertex has the last id, ``n_groups``.
    n_groups : int
        Number of distinct rows.
    """
    key = np.column_stack([weights.pivot.astype(np.float64), weights.coeff])
    _, inv, cnt = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inv = inv.ravel()
    rigid = cnt[inv] >= min_group
    gid = np.where(rigid, inv, len(cnt))  # blended vertices share the last id
    return gid, len(cnt)


@dataclass(frozen=True)
class ChainPlan:
    """A chain motion (M8)/(M9) prepared for one-pass frames in the body's own vertex order.

    Vertices that share a pivot and an angle-coefficient row (a rigid part) share
    one slot: its angle, cosine and sine are computed once per frame.  Every other
    (blend-zone) vertex has a slot of its own, numbered in vertex order so that
    the per-frame tables are read forwards.  The output keeps the input order (no
    reordering of the body, no scatter).

    Attributes
    ----------
    slot : ndarray of int32 (int64 from 2**31 vertices), shape (n,)
        Slot of each vertex.
    coeff : ndarray, shape (s, 5)
        Angle coefficients per slot.
    pivot : ndarray of int64, shape (s,)
        Pivot index per slot.
    """

    slot: np.ndarray
    coeff: np.ndarray
    pivot: np.ndarray

    @classmethod
    def build(cls, weights, *, min_group: int = 64) -> ChainPlan:
        """Slots of a :class:`ChainWeights` (rigid parts of at least ``min_group`` vertices)."""
        gid, n_groups = rigid_groups(weights, min_group)
        rigid = gid < n_groups
        ids, first = np.unique(gid[rigid], return_index=True)
        rigid_idx = np.flatnonzero(rigid)[first]  # one vertex per rigid part
        blend_idx = np.flatnonzero(~rigid)
        # int32 below 2**31 slots: the per-vertex array every frame reads
        slot = np.empty(len(gid), dtype=np.int32 if len(gid) < 2**31 - 1 else np.int64)
        slot[rigid] = np.searchsorted(ids, gid[rigid])
        slot[blend_idx] = len(ids) + np.arange(len(blend_idx))
        src = np.concatenate([rigid_idx, blend_idx])
        return cls(slot=slot, coeff=np.ascontiguousarray(weights.coeff[src]),
                   pivot=np.ascontiguousarray(weights.pivot[src].astype(np.int64)))

    def positions(self, rel: np.ndarray, Pt: np.ndarray,
                  theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """:func:`undulate.deform.human.chain.chain_positions` of the planned points (M8), (M9).

        Parameters
        ----------
        rel : ndarray, shape (n, 3)
            ``p_0 − P_j,0`` per point.
        Pt : ndarray, shape (6, 3)
            Pivots at time t.
        theta : ndarray, shape (5,)
            Joint angles at time t, radians.

        Returns
        -------
        V : ndarray, shape (n, 3)
            ``R(c · θ) (p_0 − P_j,0) + P_j,t``.
        angle : ndarray, shape (n,)
            Rotation angle per point.
        """
        ang = self.coeff @ np.asarray(theta, dtype=np.float64)
        rel = np.ascontiguousarray(rel, dtype=np.float64)
        out = np.empty_like(rel)
        angle = np.empty(len(rel))
        chain_nb.chain_slots(rel, unsigned_indices(self.slot), np.cos(ang), np.sin(ang), ang,
                             unsigned_indices(self.pivot),
                     np.ascontiguousarray(Pt, dtype=np.float64), out, angle)
        return out, angle


def nearest_labels(body: Body, P: np.ndarray) -> np.ndarray:
    """Part label (:data:`undulate.vocabulary.PART_NAMES`) of the body vertex nearest each point."""
    return body.vertex_parts[cKDTree(body.V).query(P)[1]]


@dataclass(frozen=True)
class ChainDeformation(Deformation):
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
        """The compiled one-pass layout of the vertices (:class:`ChainPlan`)."""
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
        w = self.weights_of(P0, nearest_labels(self.body, P0) == ARMS)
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
    require_human(body)
    prone = prone_pivots(body)
    return ChainDeformation(name="rigid", body=body, kick=kick or DolphinKick(),
                            weights_of=lambda P, arms: rigid_weights(P, arms, prone))


def require_human(body: Body) -> None:
    """Raise :class:`ConfigError` unless ``body`` is a human body with part labels."""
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
    z = np.array([kick.pivots(t, prone)[:, DORSAL] for t in np.arange(frames) / frames])
    return {PIVOT_NAMES[i]: float(np.ptp(z[:, i])) for i in range(SHOULDER, TOE + 1)}
