"""Near-degenerate slivers: needles collapsed, caps flipped, the surface barely moved.

A triangle of quality ``q = 4√3 A / (e₀² + e₁² + e₂²)`` (1 for an equilateral triangle,
0 for a degenerate one) below :data:`SLIVER_QUALITY` has a normal that turns over under
a motion far smaller than the triangle: a deformation then reports it folded.  Two kinds:

- a *needle* (one edge much shorter than the others): its shortest edge is collapsed to
  its midpoint, which moves the surface by at most half that edge;
- a *cap* (one angle near 180°): its longest edge is flipped, which moves the surface by
  at most the cap's height ``2A / ℓ``.

An operation is made only when it moves the surface by at most :data:`SLIVER_TOLERANCE`
× the longest bounding-box extent, keeps the surface manifold (the link condition of a
collapse; a flip's new edge not already there), turns no remaining face's normal by more
than 90° and leaves no face worse than the sliver was.  When the result would intersect
itself where the input did not, the input is returned unchanged.  At most
:data:`MAX_SLIVER_ATTEMPTS` operations are tried on one surface (each a pass over its
faces); slivers beyond them are reported as left.
"""

from __future__ import annotations

import numpy as np

from undulate.mesh.measures import face_cross
from undulate.mesh.repair.verdict import count_self_intersections

SLIVER_QUALITY = 0.02  # below this quality a face is a sliver
SLIVER_TOLERANCE = 1e-3  # largest move of the surface, a fraction of the longest extent
NEEDLE_RATIO = 0.25  # shortest / longest edge below which a sliver is a needle
# Operations tried on one surface, at most: each costs a pass over the faces, so a scan
# with thousands of slivers is bounded (512 passes of 1 M faces: seconds) and the rest
# are reported as left.
MAX_SLIVER_ATTEMPTS = 512


def face_quality(V: np.ndarray, F: np.ndarray) -> np.ndarray:
    """Quality ``4√3 A / Σ e²`` of each face (m,): 1 equilateral, 0 degenerate.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices.
    F : ndarray of int, shape (m, 3)
        Faces.

    Returns
    -------
    ndarray of float64, shape (m,)
    """
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    area2 = np.linalg.norm(face_cross(V, F), axis=1)
    e2 = sum(np.einsum("ij,ij->i", d, d) for d in (b - a, c - b, a - c))
    with np.errstate(divide="ignore", invalid="ignore"):
        q = 2.0 * np.sqrt(3.0) * area2 / e2
    return np.where(e2 > 0, q, 0.0)


def _acceptable(V0, F0, V1, F1, worst: float) -> bool:
    """No normal turned over, no face worse than ``worst`` (the faces of one operation)."""
    if len(F1) == 0:
        return False
    n0, n1 = face_cross(V0, F0), face_cross(V1, F1)
    return bool((np.einsum("ij,ij->i", n0, n1) > 0).all() and face_quality(V1, F1).min() > worst)


def _collapse(V, F, f: int, limit: float):
    """Collapse the shortest edge of face ``f`` to its midpoint; None when not allowed."""
    tri = F[f]
    lens = np.linalg.norm(V[np.roll(tri, -1)] - V[tri], axis=1)
    k = int(np.argmin(lens))
    u, v = int(tri[k]), int(tri[(k + 1) % 3])
    if lens[k] / 2.0 > limit:
        return None
    has_u, has_v = (F == u).any(axis=1), (F == v).any(axis=1)
    gone = has_u & has_v
    ring_u = np.setdiff1d(np.unique(F[has_u]), [u])
    ring_v = np.setdiff1d(np.unique(F[has_v]), [v])
    if gone.sum() != 2 or len(np.intersect1d(ring_u, ring_v)) != 2:
        return None  # not an interior edge of two faces, or a pinch (link condition)
    touched = (has_u | has_v) & ~gone
    V1 = V.copy()
    V1[u] = 0.5 * (V[u] + V[v])
    F1 = F.copy()
    F1[F1 == v] = u
    q = face_quality(V, F[[f]])[0]
    if not _acceptable(V, F[touched], V1, F1[touched], q):
        return None
    return V1, F1[~gone]


def _flip(V, F, f: int, limit: float):
    """Flip the longest edge of face ``f``; None when not allowed."""
    tri = F[f]
    lens = np.linalg.norm(V[np.roll(tri, -1)] - V[tri], axis=1)
    k = int(np.argmax(lens))
    a, b, c = int(tri[k]), int(tri[(k + 1) % 3]), int(tri[(k + 2) % 3])
    height = np.linalg.norm(np.cross(V[b] - V[a], V[c] - V[a])) / lens[k]
    if height > limit:
        return None
    # The neighbour across a -> b runs b -> a.
    other = np.flatnonzero(((F == b) & (np.roll(F, -1, axis=1) == a)).any(axis=1))
    if len(other) != 1:
        return None
    g = int(other[0])
    d = int(np.setdiff1d(F[g], [a, b])[0])
    if d == c or (((F == c) | (F == d)).sum(axis=1) == 2).any():
        return None  # the new edge c-d is there already
    new = np.array([[c, a, d], [d, b, c]])
    q = min(face_quality(V, F[[f, g]]))
    # Against the neighbour's normal: a cap's own normal is round-off.
    if not _acceptable(V, F[[g, g]], V, new, q) or face_quality(V, new).min() <= q:
        return None
    F1 = F.copy()
    F1[f], F1[g] = new
    return V, F1


def remove_near_slivers(V: np.ndarray, F: np.ndarray, *, quality: float = SLIVER_QUALITY,
                        tolerance: float = SLIVER_TOLERANCE
                        ) -> tuple[np.ndarray, np.ndarray, int, int]:
    """Remove faces below ``quality`` by edge collapses and flips (module notes).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices of a closed surface.
    F : ndarray of int, shape (m, 3)
        Faces.
    quality : float
        Faces below this quality (:func:`face_quality`) are slivers.
    tolerance : float
        Largest move of the surface by one operation, a fraction of the longest
        bounding-box extent.

    Returns
    -------
    V, F : ndarray
        The surface; the very objects given when no sliver was found or none could be
        removed (vertices no face uses are dropped when faces were collapsed).
    removed : int
        Slivers removed.
    left : int
        Slivers left (no allowed operation removes them).
    """
    q = face_quality(V, F) if len(F) else np.zeros(0)
    if not (q < quality).any():
        return V, F, 0, 0
    used = np.unique(F)
    limit = tolerance * float(np.ptp(V[used], axis=0).max())
    W, G = V, F
    before = int((q < quality).sum())
    failed: set = set()  # faces (as vertex triples) no operation could remove
    attempts = 0
    while attempts < MAX_SLIVER_ATTEMPTS:
        q = face_quality(W, G)
        bad = np.flatnonzero(q < quality)
        done = None
        for f in bad[np.argsort(q[bad])]:
            key = frozenset(G[f].tolist())
            if key in failed:
                continue
            if attempts >= MAX_SLIVER_ATTEMPTS:
                break
            attempts += 1
            lens = np.linalg.norm(W[np.roll(G[f], -1)] - W[G[f]], axis=1)
            needle = lens.min() < NEEDLE_RATIO * lens.max()
            done = (_collapse if needle else _flip)(W, G, int(f), limit)
            if done is None:  # a needle that may not collapse may still flip, and back
                done = (_flip if needle else _collapse)(W, G, int(f), limit)
            if done is not None:
                break
            failed.add(key)
        if done is None:
            break
        W, G = done
    left = int((face_quality(W, G) < quality).sum())
    if G is F or count_self_intersections(W, G)[0] > count_self_intersections(V, F)[0]:
        return V, F, 0, before
    keep = np.unique(G)
    new = np.full(len(W), -1, dtype=np.int64)
    new[keep] = np.arange(len(keep))
    return W[keep], new[G], before - left, left
