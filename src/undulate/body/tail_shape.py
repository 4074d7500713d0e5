"""The tail's measures that tell a fish from a cetacean (rule 5 of :mod:`orientation`).

A fish's caudal fin spans its plane of symmetry (dorsal to ventral); a cetacean's flukes
lie across it.  Both have a tail stock deeper than wide, so the direction of the tail
blade's span, compared with the stock's depth (or with the dorsal direction when the
mirror decided it), tells them apart whatever the frame of the file.
"""

from __future__ import annotations

import numpy as np


def tail_shape(P, mid, tail: float, blade: float, stock: tuple) -> tuple:
    """Rule 5's measures: the span of the tail blade and the deep direction of the tail stock.

    Parameters
    ----------
    P : ndarray, shape (n, 3)
        Surface samples.
    mid : _Midline
        The fitted midline (coordinates across the axis are taken from it).
    tail : float
        +1 or -1: the side of the tail along ``mid.a`` (rule 3).
    blade : float
        Where the tail blade begins (fraction of the length from the head).
    stock : (float, float)
        Where the tail stock is sought (fractions of the length from the head).

    Returns
    -------
    (f, af, p, ap)
        Unit directions across the axis (3,) of the blade's span and of the stock's
        depth, each with its aspect (standard deviation along it over that across it).
    """
    bins = 40
    u = tail * ((P - mid.c) @ mid.a) / mid.L + 0.5  # 0 at the head, 1 at the tail
    q = (P - mid.c) @ mid.basis.T - mid.offset(tail * (u - 0.5))

    def principal(Q):
        w, U = np.linalg.eigh(np.cov((Q - Q.mean(axis=0)).T))
        return U[:, -1] @ mid.basis, float(np.sqrt(w[-1] / max(w[0], 1e-300)))

    tip = q[u > blade]
    f, af = principal(tip) if len(tip) >= 10 else (mid.basis[0], 1.0)
    k = np.clip((u * bins).astype(np.int64), 0, bins - 1)
    lo, hi = (int(round(b * bins)) for b in stock)
    slices = [q[k == j] for j in range(lo, hi)]
    slices = [x for x in slices if len(x) >= 10]
    if not slices:
        return f, af, f, 1.0
    p, ap = principal(min(slices, key=lambda x: float(np.trace(np.cov(x.T)))))
    return f, af, p, ap
