"""The volume of a chain pose from its rigid parts' sums and the faces between parts (M10).

A face whose three corners move with one rigid part, ``x = R r + P`` (``r = p_0 − P_j,0``,
``R`` a turn in the ``x–z`` plane, ``P`` the part's pivot at time t), adds to six times
the volume about an origin ``o``

    (R r_a + q) · ((R r_b + q) × (R r_c + q))
        = r_a · (r_b × r_c) + q · R (r_a × r_b + r_b × r_c + r_c × r_a),

``q = P − o`` (``det R = 1``, ``R (u × v) = R u × R v``; the terms with ``q`` twice
vanish).  So the faces of a part sum to ``S + q · R N`` with ``S`` and ``N`` summed once,
on the prone body, and a frame sums only the faces whose corners lie in different
parts or in a blend zone.  On the refined swimmer 83 % of the faces lie in one rigid
part of the skin-stretched chain.  :func:`undulate.deform.human.volume_nb.face_volume6`
over every face is the reference (equal to rounding).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from undulate.deform.human import volume_nb
from undulate.mesh.arrays import unsigned_indices


def _triple_rows(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> np.ndarray:
    """``a · (b × c)`` row by row."""
    return np.einsum("ij,ij->i", a, np.cross(b, c))


@dataclass(frozen=True)
class PartVolume:
    """Six times the volume of a chain pose by rigid parts (module docstring).

    Attributes
    ----------
    slots : ndarray of int64, shape (g,)
        The chain slot of each rigid part with faces of its own.
    S : ndarray, shape (g,)
        ``Σ r_a · (r_b × r_c)`` over each part's faces.
    N : ndarray, shape (g, 3)
        ``Σ (r_a × r_b + r_b × r_c + r_c × r_a)`` over each part's faces.
    F_rest : ndarray of int, shape (k, 3)
        The other faces (corners in different parts or in a blend zone), in order of
        their smallest vertex, contiguous.
    """

    slots: np.ndarray
    S: np.ndarray
    N: np.ndarray
    F_rest: np.ndarray

    @classmethod
    def build(cls, rel: np.ndarray, slot: np.ndarray, rigid: np.ndarray,
              F: np.ndarray) -> PartVolume:
        """Sum each rigid part's faces once.

        Parameters
        ----------
        rel : ndarray, shape (n, 3)
            ``p_0 − P_j,0`` of each vertex (m), the coordinates its part turns.
        slot : ndarray of int, shape (n,)
            Chain slot of each vertex.
        rigid : ndarray of bool, shape (n,)
            Whether the vertex moves with its slot's rigid motion ``R r + P`` alone.
        F : ndarray of int, shape (m, 3)
            Faces.

        Returns
        -------
        PartVolume
        """
        F = np.asarray(F)
        rel = np.asarray(rel, dtype=np.float64)
        s = np.asarray(slot)[F]
        whole = (s[:, 0] == s[:, 1]) & (s[:, 1] == s[:, 2]) & np.asarray(rigid)[F].all(axis=1)
        Fw = F[whole]
        key = s[whole, 0]
        slots, group = np.unique(key, return_inverse=True)
        a, b, c = (rel[Fw[:, i]] for i in range(3))
        S = np.bincount(group, weights=_triple_rows(a, b, c), minlength=len(slots))
        Nf = np.cross(a, b) + np.cross(b, c) + np.cross(c, a)
        N = np.stack([np.bincount(group, weights=Nf[:, d], minlength=len(slots))
                      for d in range(3)], axis=1) if len(slots) else np.zeros((0, 3))
        rest = F[~whole]
        it = np.int32 if max(len(rel), len(F)) < 2**31 - 1 else np.int64
        rest = np.ascontiguousarray(rest[np.argsort(rest.min(axis=1), kind="stable")], dtype=it)
        return cls(slots=slots.astype(np.int64), S=S, N=N, F_rest=rest)

    def volume6(self, V: np.ndarray, angle: np.ndarray, P: np.ndarray, origin) -> float:
        """Six times the volume of the pose ``V`` about ``origin``.

        Parameters
        ----------
        V : ndarray, shape (n, 3)
            The posed vertices (only the corners of :attr:`F_rest` are read).
        angle : ndarray, shape (g,)
            Each part's turn at this time (rad), in :attr:`slots` order.
        P : ndarray, shape (g, 3)
            Each part's pivot at this time (m).
        origin : sequence of 3 float
            Origin of the sums (m).

        Returns
        -------
        float
            ``6 V``, equal to ``face_volume6`` over every face to rounding.
        """
        ox, oy, oz = (float(x) for x in origin)
        rest = (volume_nb.face_volume6(V, unsigned_indices(self.F_rest), ox, oy, oz)
                if len(self.F_rest) else 0.0)
        if not len(self.slots):
            return float(rest)
        c, s = np.cos(angle), np.sin(angle)
        Nx, Ny, Nz = self.N[:, 0], self.N[:, 1], self.N[:, 2]
        RN = np.stack([c * Nx - s * Nz, Ny, s * Nx + c * Nz], axis=1)  # the chain's turn
        q = np.asarray(P, dtype=np.float64) - (ox, oy, oz)
        return float(rest + self.S.sum() + np.einsum("ij,ij->", q, RN))
