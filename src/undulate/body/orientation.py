"""Which input axes are a body's axial and dorsal directions, from its shape alone.

:func:`guess_orientation` answers with the axis strings a configuration uses
(``mesh.axial``: the input axis that points from head to tail; ``mesh.dorsal``: the one
that points from belly to back; METHODS §0, §7), one reason per decision with the
margin it was decided by, and a confidence.  :func:`check_orientation` warns when given
axes contradict the geometry.

The rules (each measured on the area-uniform surface samples ``P`` and the volume
centroid ``c``):

1. **Body axis**: the coordinate axis nearest the direction in which the surface
   spreads most (largest eigenvalue of the covariance of ``P``).  For an elongated body
   it is the longest extent; for a human with arms out (a T-pose) the span can be a
   little longer than the height, but most of the surface (legs, trunk) spreads along
   the height.  Confident when that spread is at least twice the next one.
2. **Lateral axis**: the body is mirror symmetric across its plane of symmetry, whose
   normal is lateral and which contains the dorsal direction.  Candidate dorsal
   directions ``n`` turn about the body axis (15° steps over half a turn, refined to
   1°); each mirrors ``P`` across the surface through a midline spanned by the
   midline's tangent ``T`` and ``n`` (normal ``T × n``), scored by the mean distance to
   the nearest sample.  Two midlines are tried: the straight line through ``c`` (a flat
   plane: a straight body) and a curve fitted to the centroids of 40 slices across the
   axis (a polynomial of degree 5: a body drawn bent); the lower asymmetry wins.  When
   the flat plane wins, the earlier rule decides unchanged: the input axis across whose
   coordinate plane through ``c`` the body is least asymmetric is lateral.  A
   body symmetric across two planes (the elliptic built-in trout) bent sideways stays
   symmetric across its flat bend plane; then the curved mirror that follows a midline
   straying 2 % of the length from its chord is taken.  The input axis nearest ``n`` is
   dorsal, the remaining one lateral.  Confident when the perpendicular candidate is at
   least twice as asymmetric; otherwise the deeper direction is taken as dorsal (fish
   are compressed sideways) and the reason says it is ambiguous and how to give the axes.
3. **Head and tail**: the head is the thick end: ``c`` lies on the head's side of the
   middle of the body's extent (a tapering tail, legs thinner than the trunk).
   Confident when the offset is at least 3 % of the length.
4. **Back and belly** (the remaining axis):

   - fish: within the plane of symmetry the back reaches further from ``c`` than the
     belly (the dorsal fin is the tallest fin), heights measured from ``c`` (a bent
     body: from the quadratic trend of the midline along ``n``); confident when 1.3
     times further;
   - human: the toes point forward, to the belly: the mean of the last 4 % of the
     length at the foot end lies on the belly side of the shanks (8–20 % from that
     end); confident when the offset is at least 2 % of the length.

Measured on the public meshes in docs/prepare.md: all five fish and sharks get their
known axes with high confidence; humans get theirs, with low confidence for the head
end of a streamlined swimmer (arms over the head move ``c`` towards the middle).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import cKDTree

from undulate.errors import ConfigError
from undulate.mesh.measures import face_cross
from undulate.mesh.sampling import sample_surface
from undulate.vocabulary import BODY_KINDS

AXES = "xyz"
KINDS = BODY_KINDS
SAMPLES = 20_000

# Confidence margins of the rules in the module notes.
SPREAD_RATIO = 2.0  # rule 1: largest variance / next variance
SYMMETRY_RATIO = 2.0  # rule 2: asymmetry of the dorsal axis / of the lateral axis
HEAD_OFFSET = 0.03  # rule 3: |centroid - middle| / length
BACK_RATIO = 1.3  # rule 4, fish: reach of the back / reach of the belly
TOE_OFFSET = 0.02  # rule 4, human: toe offset / length
WIDE_RATIO = 0.1  # check: a body less than a tenth as long as it is wide
# The curved midline of rule 2: slice centroids in MIDLINE_BINS slabs across the body
# axis, each coordinate across the axis fitted by a polynomial of MIDLINE_DEGREE in the
# position along it (a C-start arc or a wave of about one wavelength per body, smooth).
MIDLINE_BINS = 40
MIDLINE_DEGREE = 5
BENT_SAGITTA = 0.02  # rule 2: a midline this far off its chord (fraction of L) is bent
SEARCH_SAMPLES = 4000  # rule 2: samples mirrored while searching the plane of symmetry
SEARCH_STEP = 15.0  # rule 2: coarse step (degrees) of the search around the body axis


@dataclass(frozen=True)
class Orientation:
    """Axes of a body found from its geometry.

    Attributes
    ----------
    axial : str
        Input axis from head to tail, e.g. ``"-z"``.
    dorsal : str
        Input axis from belly to back, e.g. ``"+y"``.
    confident : bool
        True when every rule was decided by its margin (module notes).
    reasons : tuple of str
        One sentence per rule: what was measured and what it decided.
    tilt : float
        Angle in degrees between the direction of largest spread and the chosen axis
        (large when the body lies diagonally in its file).
    extents : ndarray, shape (3,)
        Bounding-box size along the input x, y, z, in file units.
    axial_vector, dorsal_vector : ndarray, shape (3,)
        The unsnapped unit directions head to tail (the largest spread) and belly to
        back (in the plane of symmetry, across the body axis), in the input frame.
    bent : bool
        True when the body is more symmetric across the curved surface through its
        midline than across any flat plane (rule 2): a body drawn bent.
    """

    axial: str
    dorsal: str
    confident: bool
    reasons: tuple[str, ...]
    tilt: float
    extents: np.ndarray
    axial_vector: np.ndarray | None = None
    dorsal_vector: np.ndarray | None = None
    bent: bool = False

    def summary(self) -> str:
        """One line: the axes, the confidence and the reasons."""
        level = "high" if self.confident else "low"
        return (f"axial = {self.axial!r}, dorsal = {self.dorsal!r} ({level} confidence: "
                + "; ".join(self.reasons) + ")")


def axis_vector(axis: str, *, where: str = "axis") -> np.ndarray:
    """Unit vector of a signed axis string (``"+x"``, ``"-z"``, ``"y"``)."""
    s = str(axis).strip().lower()
    sign = -1.0 if s.startswith("-") else 1.0
    s = s.lstrip("+-")
    if s not in AXES or len(s) != 1:
        raise ConfigError(f"{where} = {axis!r}: expected one of +x, -x, +y, -y, +z, -z")
    e = np.zeros(3)
    e[AXES.index(s)] = sign
    return e


def _name(k: int, sign: float) -> str:
    return f"{'+' if sign > 0 else '-'}{AXES[k]}"


def _centroid(V: np.ndarray, F: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Volume centroid for a closed surface, else the centroid of the samples."""
    o = P.mean(axis=0)
    a, b, c = V[F[:, 0]] - o, V[F[:, 1]] - o, V[F[:, 2]] - o
    vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))
    total = vol6.sum()
    if not np.isfinite(total) or abs(total) < 1e-12 * np.ptp(P, axis=0).prod():
        return o
    return o + ((a + b + c) * vol6[:, None]).sum(axis=0) / (4.0 * total)


@dataclass(frozen=True)
class _Midline:
    """A smooth midline ``C(t) = c + t a + p(t)`` from slice centroids across the axis ``a``."""

    c: np.ndarray
    a: np.ndarray
    basis: np.ndarray  # (2, 3): two unit vectors across a
    coef: np.ndarray  # (2, degree + 1): polynomial of each across-coordinate in t / L
    L: float

    def offset(self, t: np.ndarray, coef=None) -> np.ndarray:
        """Across-axis coordinates (k, 2) of the midline at ``t`` (fractions of L).

        ``coef`` another polynomial pair (the derivative's) instead of the midline's.
        """
        return np.stack([np.polyval(k, t) for k in (self.coef if coef is None else coef)],
                        axis=1)

    def at(self, P: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Midline point and unit tangent at the slice of each point."""
        t = (P - self.c) @ self.a / self.L
        slope = self.offset(t, [np.polyder(k) for k in self.coef])
        C = self.c + (t * self.L)[:, None] * self.a + self.offset(t) @ self.basis
        T = self.a + slope @ self.basis / self.L  # the offset's slope per length, not per t
        return C, T / np.linalg.norm(T, axis=1, keepdims=True)

    def _signed(self, P: np.ndarray, n: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distance from the surface through the midline along ``T`` and ``n``.

        Returns the distance of each point and that surface's unit normal at its slice.
        """
        C, T = self.at(P)
        m = np.cross(T, n)
        m /= np.maximum(np.linalg.norm(m, axis=1, keepdims=True), 1e-300)
        return np.einsum("ij,ij->i", P - C, m), m

    def mirror(self, P: np.ndarray, n: np.ndarray) -> np.ndarray:
        """Reflect points across the surface through the midline spanned by ``T`` and ``n``."""
        d, m = self._signed(P, n)
        return P - 2.0 * d[:, None] * m

    def across(self, P: np.ndarray, n: np.ndarray) -> np.ndarray:
        """Signed distance of each point from that surface."""
        return self._signed(P, n)[0]

    def height(self, P: np.ndarray, n: np.ndarray) -> np.ndarray:
        """Coordinate along ``n`` from the midline's quadratic trend along ``n`` (its bend)."""
        t = (P - self.c) @ self.a / self.L
        pn = self.offset(t) @ (self.basis @ n)
        trend = np.polyval(np.polyfit(t, pn, 2), t)
        return (P - self.c) @ n - trend

    def sagitta(self, n: np.ndarray) -> float:
        """Largest distance (fraction of L) of the midline from its chord, across ``n``."""
        t = np.linspace(-0.5, 0.5, 101)
        off = self.offset(t) @ self.basis
        off -= np.outer(off @ n, n)  # in the plane across n only
        chord = off[0] + np.outer(t + 0.5, off[-1] - off[0])
        return float(np.linalg.norm(off - chord, axis=1).max() / self.L)


def _midline(P: np.ndarray, c: np.ndarray, a: np.ndarray, L: float) -> _Midline:
    """Fit the midline of rule 2: area-weighted slice centroids of the samples ``P``."""
    u = np.cross(a, np.eye(3)[int(np.argmin(np.abs(a)))])
    u /= np.linalg.norm(u)
    basis = np.stack([u, np.cross(a, u)])
    t = (P - c) @ a
    c = c + a * 0.5 * (t.min() + t.max())  # t / L in [-1/2, 1/2]
    t = (P - c) @ a / L
    k = np.clip(((t + 0.5) * MIDLINE_BINS).astype(np.int64), 0, MIDLINE_BINS - 1)
    cnt = np.bincount(k, minlength=MIDLINE_BINS).astype(np.float64)
    q = (P - c) @ basis.T
    keep = cnt >= 5
    tc = np.bincount(k, t, MIDLINE_BINS)[keep] / cnt[keep]
    coef = np.stack([
        np.polyfit(tc, np.bincount(k, q[:, j], MIDLINE_BINS)[keep] / cnt[keep],
                   min(MIDLINE_DEGREE, int(keep.sum()) - 1), w=np.sqrt(cnt[keep]))
        for j in range(2)
    ])
    return _Midline(c=c, a=a, basis=basis, coef=coef, L=float(L))


def _symmetry_normal(P, sub, tree, mid: _Midline, L: float) -> tuple[np.ndarray, float, float]:
    """Direction across the axis in the plane of symmetry, and the two asymmetries.

    Candidates ``n(φ)`` turn about the body axis; each is scored by the mean distance
    (fraction of L) from the mirror images of ``sub`` across the surface through the
    midline spanned by its tangent and ``n`` to the nearest sample of ``P``.  A coarse
    search in ``SEARCH_STEP`` steps over half a turn is refined by halving the step
    four times.  Returns ``n``, its asymmetry, and that of the perpendicular candidate
    (the plane of the other decision).
    """
    u, v = mid.basis

    def score(phi: float) -> float:
        n = np.cos(phi) * u + np.sin(phi) * v
        return float(tree.query(mid.mirror(sub, n))[0].mean() / L)

    step = np.radians(SEARCH_STEP)
    phis = np.arange(0.0, np.pi, step)
    scores = [score(f) for f in phis]
    best = float(phis[int(np.argmin(scores))])
    low = min(scores)
    for _ in range(4):
        step /= 2.0
        for f in (best - step, best + step):
            sc = score(f)
            if sc < low:
                best, low = f, sc
    n = np.cos(best) * u + np.sin(best) * v
    return n, low, score(best + np.pi / 2.0)


def _body_axis(P: np.ndarray, c: np.ndarray, ext: np.ndarray) -> tuple:
    """Rule 1: the input axis nearest the direction of largest spread.

    Returns that axis's index, the direction ``e1``, its tilt from the axis (degrees),
    the reason and whether the rule was decided by its margin.
    """
    w, U = np.linalg.eigh(np.cov((P - c).T))
    e1 = U[:, -1]
    ax = int(np.argmax(np.abs(e1)))
    tilt = float(np.degrees(np.arccos(min(1.0, abs(e1[ax])))))
    spread = w[-1] / max(w[-2], 1e-300)
    longest = int(np.argmax(ext))
    note = "" if longest == ax else (
        f", although {AXES[longest]} is the longest extent ({ext[longest]:.4g} against "
        f"{ext[ax]:.4g})"
    )
    reason = (f"body axis {AXES[ax]}: the surface spreads {spread:.1f}× more along it than "
              f"across{note}" + (f"; it lies {tilt:.0f}° off {AXES[ax]}" if tilt > 10 else ""))
    return ax, e1, tilt, reason, spread >= SPREAD_RATIO


def _plane_of_symmetry(P, c, e1, L, tree) -> tuple[_Midline, np.ndarray, float, float, bool, bool]:
    """Rule 2, first part: the dorsal direction ``n`` in the flat or curved plane of symmetry.

    Returns the midline the plane goes through (straight unless the body is bent), ``n``,
    the asymmetries across the plane and across the perpendicular one, whether the body
    is bent, and whether it is symmetric across two planes and was taken along its bend.
    """
    mid = _midline(P, c, e1, L)
    sub = P[:: max(1, len(P) // SEARCH_SAMPLES)]
    # Flat mirror planes through c (a straight body) and curved ones through the midline
    # (a bent body): the lower asymmetry wins, so that a straight body is judged as before
    # and fins that pull the slice centroids up do not bend its mirror.
    flat = replace(mid, coef=np.zeros_like(mid.coef))
    n, asym_d, asym_l = _symmetry_normal(P, sub, tree, flat, L)
    nb, bd, bl = _symmetry_normal(P, sub, tree, mid, L)
    turned = np.cross(mid.a, nb)
    both = bl < SYMMETRY_RATIO * bd and mid.sagitta(turned) >= max(BENT_SAGITTA,
                                                                   mid.sagitta(nb))
    if both:
        # A body symmetric across two planes (an elliptic trout) bent sideways stays
        # symmetric across its flat bend plane: of the two curved mirrors, the one that
        # follows the bend (through a midline straying BENT_SAGITTA from its chord) is the
        # plane of symmetry.
        nb, bd, bl = turned, bl, bd
    bent = both or bd < asym_d
    if bent:
        n, asym_d, asym_l = nb, bd, bl
    else:
        mid = flat
    return mid, n, asym_d, asym_l, bent, both


def _dorsal_and_lateral(P, c, tree, mid, n, asym_d, asym_l, ax, bent, L) -> tuple:
    """Rule 2, second part: the input axes nearest the dorsal and the lateral direction.

    Returns ``n`` (the deeper direction when the body is nearly as symmetric both ways;
    the coordinate axis for a straight body), the dorsal and lateral axis indices, the
    ratio of the two asymmetries and how much deeper than wide the body is.
    """
    depth_ratio = 1.0
    if asym_l < SYMMETRY_RATIO * asym_d:
        # Symmetric (nearly) both ways, as an elliptic trout: a fish is deeper than wide.
        other = np.cross(mid.a, n)
        deep, wide = np.std(mid.across(P, other)), np.std(mid.across(P, n))
        depth_ratio = deep / max(wide, 1e-300)
        if depth_ratio < 1.0:
            n, asym_d, asym_l, depth_ratio = other, asym_l, asym_d, 1.0 / depth_ratio
    others = [k for k in range(3) if k != ax]
    dor = max(others, key=lambda k: abs(n[k]))
    lat = next(k for k in others if k != dor)
    ratio = asym_l / max(asym_d, 1e-300)
    if not bent:
        # A straight body: mirrored across the coordinate planes through c, as measured on
        # the public meshes (a cartoon fish whose largest spread lies 10° off its axis is
        # told apart there, not by planes through that spread).
        asym = {}
        for k in others:
            Q = P.copy()
            Q[:, k] = 2.0 * c[k] - Q[:, k]
            asym[k] = float(tree.query(Q)[0].mean() / L)
        lat = min(others, key=lambda k: asym[k])
        dor = next(k for k in others if k != lat)
        ratio = asym[dor] / max(asym[lat], 1e-300)
        n = np.eye(3)[dor]
    return n, dor, lat, ratio, depth_ratio


def _symmetry_reason(mid, n, dor, lat, ratio, depth_ratio, bent, both) -> str:
    """The sentence of rule 2: the lateral axis, the plane it was found across, its margin."""
    off = float(np.degrees(np.arccos(min(1.0, abs(n[dor])))))
    how = ("mirror symmetric across the plane through the curved midline " if bent
           else "mirror symmetric across ")
    return (
        f"lateral axis {AXES[lat]}: the body is {how}normal to it "
        + (f"({ratio:.1f}× less asymmetric than across the plane normal to {AXES[dor]})"
           if not both else "(and across its bend plane: that one is flat)")
        + (f"; a bent body: its midline strays {mid.sagitta(n):.0%} of the length from its chord"
           if bent else "")
        + (f"; the dorsal direction lies {off:.0f}° off {AXES[dor]}" if off > 10 else "")
        + ("" if ratio >= SYMMETRY_RATIO else
           f"; ambiguous: the body is nearly as symmetric across both planes, so the deeper "
           f"direction was taken as dorsal ({depth_ratio:.2f}× deeper than wide; a fish is "
           "compressed sideways): check it, or give the axes (--axial/--dorsal or "
           "mesh.axial/mesh.dorsal)"))


def _fish_back(P, c, mid, n, dor, lat, ext, bent) -> tuple:
    """Rule 4 for a fish: the back reaches further from the body than the belly.

    Returns the sign of the back along the dorsal axis, the dorsal vector, the reason and
    whether the rule was decided by its margin.
    """
    if bent:
        m = mid.across(P, n)  # lateral coordinate from the curved plane of symmetry
        h = mid.height(P, n)  # along n from the midline's (smoothed) bend
        band = np.abs(m) < 0.05 * np.ptp(m)
    else:  # the earlier rule, unchanged
        h = P[:, dor] - c[dor]
        band = np.abs(P[:, lat] - c[lat]) < 0.05 * ext[lat]
    if band.sum() < 10:
        band = np.ones(len(P), dtype=bool)
    up, down = float(h[band].max()), float(-h[band].min())
    sign = 1.0 if up >= down else -1.0
    back = sign * np.sign(n[dor])
    dorsal_vector = sign * n
    r = max(up, down) / max(min(up, down), 1e-300)
    reason = (f"back at {_name(dor, back)}: in the plane of symmetry the surface reaches "
              f"{r:.2f}× further that way than the other (the dorsal fin)")
    return back, dorsal_vector, reason, r >= BACK_RATIO


def _human_back(P, n, dor, ax, head, lo, hi, L) -> tuple:
    """Rule 4 for a human: the toes point forward, to the belly; returns as :func:`_fish_back`."""
    s = (P[:, ax] - (lo[ax] if head > 0 else hi[ax])) * head  # distance from the foot end
    u = np.abs(s) / L
    toes, shank = P[u < 0.04, dor], P[(u > 0.08) & (u < 0.2), dor]
    toe = float((toes.mean() - shank.mean()) / L) if len(toes) and len(shank) else 0.0
    back = -1.0 if toe > 0 else 1.0
    dorsal_vector = back * np.sign(n[dor]) * n
    reason = (f"back at {_name(dor, back)}: the toes point the other way, "
              f"{abs(toe):.1%} of the length in front of the shanks")
    return back, dorsal_vector, reason, abs(toe) >= TOE_OFFSET


def guess_orientation(
    V: np.ndarray, F: np.ndarray, *, kind: str = "fish", samples: int = SAMPLES, seed: int = 0
) -> Orientation:
    """Find ``axial`` and ``dorsal`` of a body from its shape (rules in the module notes).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the file's coordinates.
    F : ndarray of int, shape (m, 3)
        Faces of the body (one closed surface is best; an open one still works).
    kind : {"fish", "human"}
        Which back-versus-belly rule to use.
    samples : int
        Surface samples used by the rules.
    seed : int
        Seed of the sampling (the guess is deterministic for a given seed).

    Returns
    -------
    Orientation
        The axes, each decision's reason and margin, and the confidence.
    """
    if kind not in KINDS:
        raise ConfigError(f"body kind {kind!r}: expected one of {', '.join(KINDS)}")
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    if len(F) == 0 or not np.isfinite(V).all() or np.linalg.norm(face_cross(V, F)).sum() == 0:
        raise ValueError("the orientation of a surface without area cannot be guessed")
    P = sample_surface(V, F, samples, seed=seed)
    c = _centroid(V, F, P)
    lo, hi = P.min(axis=0), P.max(axis=0)
    ext = hi - lo
    reasons, sure = [], []

    # Rule 1: the body axis.
    ax, e1, tilt, reason, decided = _body_axis(P, c, ext)
    reasons.append(reason)
    sure.append(decided)
    L = ext[ax]

    # Rule 2: the dorsal direction lies in the (possibly curved) plane of symmetry.
    tree = cKDTree(P)
    mid, n, asym_d, asym_l, bent, both = _plane_of_symmetry(P, c, e1, L, tree)
    n, dor, lat, ratio, depth_ratio = _dorsal_and_lateral(P, c, tree, mid, n, asym_d, asym_l,
                                                          ax, bent, L)
    reasons.append(_symmetry_reason(mid, n, dor, lat, ratio, depth_ratio, bent, both))
    sure.append(ratio >= SYMMETRY_RATIO)

    # Rule 3: head at the thick end.
    ta = (P - c) @ e1
    offset = float(-(ta.min() + ta.max()) / 2.0 / L) * np.sign(e1[ax])
    head = 1.0 if offset > 0 else -1.0
    reasons.append(f"head at {_name(ax, head)}: the volume centroid is {abs(offset):.1%} of the "
                   f"length from the middle towards that end (the thicker end)")
    sure.append(abs(offset) >= HEAD_OFFSET)
    axial = _name(ax, -head)  # axial points from head to tail
    axial_vector = -head * np.sign(e1[ax]) * e1

    # Rule 4: back versus belly.
    if kind == "fish":
        back, dorsal_vector, reason, decided = _fish_back(P, c, mid, n, dor, lat, ext, bent)
    else:
        back, dorsal_vector, reason, decided = _human_back(P, n, dor, ax, head, lo, hi, L)
    reasons.append(reason)
    sure.append(decided)
    return Orientation(axial=axial, dorsal=_name(dor, back), confident=all(sure),
                       reasons=tuple(reasons), tilt=tilt, extents=ext,
                       axial_vector=axial_vector, dorsal_vector=dorsal_vector,
                       bent=bool(bent))


def check_orientation(
    V: np.ndarray, F: np.ndarray, axial: str, dorsal: str, *, kind: str = "fish",
    guess: Orientation | None = None,
) -> tuple[str, ...]:
    """Warnings when given axes contradict the body's geometry, with the suggested axes.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices in the file's coordinates.
    F : ndarray of int, shape (m, 3)
        Faces.
    axial, dorsal : str
        The given ``mesh.axial`` and ``mesh.dorsal``.
    kind : {"fish", "human"}
        Body kind, for the guess.
    guess : Orientation, optional
        :func:`guess_orientation` of the same surface, if already computed.

    Returns
    -------
    tuple of str
        Empty when the axes agree with the geometry.  Warned: the body would be less
        than a tenth as long as it is wide; the axial axis is not the longest extent
        (unless the surface spreads most along it, as a T-pose does); the axial or
        dorsal axis differs from a confident guess.
    """
    ea = axis_vector(axial, where="mesh.axial")
    ed = axis_vector(dorsal, where="mesh.dorsal")
    if abs(ea @ ed) > 0:
        raise ConfigError(f"mesh.axial = {axial!r} and mesh.dorsal = {dorsal!r} are the same "
                          "axis; give two different input axes")
    g = guess if guess is not None else guess_orientation(V, F, kind=kind)
    ext = g.extents
    k = int(np.argmax(np.abs(ea)))
    width = max(ext[j] for j in range(3) if j != k)
    suggest = f"the geometry suggests axial = {g.axial!r}, dorsal = {g.dorsal!r}"
    out = []
    if ext[k] < WIDE_RATIO * width:
        out.append(f"mesh.axial = {axial!r}: the body would be {ext[k]:.4g} long and "
                   f"{width:.4g} wide (less than a tenth as long as it is wide); {suggest}")
    elif ext[k] < ext.max() and AXES[k] != g.axial[1]:
        longest = int(np.argmax(ext))
        out.append(f"mesh.axial = {axial!r} is not the longest extent ({AXES[k]}: {ext[k]:.4g}, "
                   f"{AXES[longest]}: {ext[longest]:.4g}); {suggest}")
    elif g.confident and (g.axial != _norm(axial) or g.dorsal != _norm(dorsal)):
        out.append(f"mesh.axial = {axial!r}, mesh.dorsal = {dorsal!r} contradict the geometry "
                   f"({'; '.join(g.reasons)}); {suggest}")
    return tuple(out)


def _norm(axis: str) -> str:
    e = axis_vector(axis)
    k = int(np.argmax(np.abs(e)))
    return _name(k, e[k])
