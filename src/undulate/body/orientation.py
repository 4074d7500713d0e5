"""Which input axes are a body's axial and dorsal directions, from its shape alone.

:func:`guess_orientation` answers with the axis strings a configuration uses
(``mesh.axial``: the input axis that points from head to tail; ``mesh.dorsal``: the one
that points from belly to back; METHODS §0, §7), the unsnapped directions they were
snapped from, and four decisions (:class:`Decision`: body axis, plane, head, back), each
decided by its margin or not.  :func:`axes_from_shape` is the one policy of ``run`` and
``prepare``: a given axis is kept, a missing one is taken when every decision it depends
on is decided, and refused otherwise.  :func:`check_orientation` warns when given axes
contradict the geometry.

Every rule is measured on the area-uniform surface samples ``P`` and the volume
centroid ``c``, along directions found from them (never along a file axis), and every
length is divided by the body's length along its axis, so that the answer does not
depend on the unit, the position or the rotation of the file:

1. **Body axis** ``e1``: the direction in which the surface spreads most (largest
   eigenvalue of the covariance of ``P``).  For an elongated body it is the longest
   extent; for a human with arms out (a T-pose) the span can be a little longer than
   the height, but most of the surface (legs, trunk) spreads along the height.  Decided
   when that spread is at least twice the next one and, for a fish or a cetacean with a
   closed surface, the solid it encloses spreads at least twice as much along ``e1`` as
   across it too (a Moorish idol's dorsal streamer adds surface, not volume).
2. **Plane of symmetry** (which direction across ``e1`` is dorsal rather than lateral):
   the body is mirror symmetric across its plane of symmetry, whose normal is lateral
   and which contains the dorsal direction.  Candidate dorsal directions ``n`` turn
   about ``e1`` (15° steps over half a turn, refined to 1°); each mirrors ``P`` across
   the surface through a midline spanned by the midline's tangent ``T`` and ``n``
   (normal ``T × n``), scored by the mean distance to the nearest sample (fraction of
   the length).  Two midlines are tried: the straight line through ``c`` (a flat plane:
   a straight body) and a curve fitted to the centroids of 40 slices across the axis (a
   polynomial of degree 5: a body drawn bent); the lower asymmetry wins.  A body
   symmetric across two planes (the elliptic built-in trout) bent sideways stays
   symmetric across its flat bend plane; then the curved mirror that follows a midline
   straying 2 % of the length from its chord is taken.  Decided when the perpendicular
   candidate is at least 2.3 times as asymmetric (Blub, posed with its tail bent
   sideways, is 2.06× the wrong way round; the barramundi 2.44× the right way); a body
   nearly as symmetric both ways takes the deeper direction as dorsal (fish are
   compressed sideways), decided when it is 1.3 times deeper than wide and the mirrors
   tie (within 1.25×) or agree.  A fish told by its tail (rule 5 decided: the tail blade
   spans the tail stock's depth) that is less than 1.3 times deeper than wide takes the
   span of its tail blade as dorsal, decided: Blub (1.06× deeper than wide, the mirror
   2.06× the wrong way) has its blade 3.8° from its dorsal axis, the eight other fish of
   the survey within 4.8°.
3. **Head and tail**: the head is the thick end: ``c`` lies on the head's side of the
   middle of the body's extent along ``e1`` (a tapering tail, legs thinner than the
   trunk).  Decided when the offset is at least 3 % of the length and, for a fish or a
   cetacean, the other end is a tail blade (rule 5's blade there spreads at least 1.2
   times more along its span than across).  A thin end alone can be a snout: a low-poly
   toy fish with a blunt tail block and a pointed nose is 10.8 % thick towards its tail,
   and its pointed end, round in section (1.07×), is no blade; the generated fish of the
   tests has 1.41×, the survey's fish 1.73× (Blub) and more.  Nor is it decided when
   the end it calls the head carries a tail fin (a blade spanning the plane of symmetry,
   within 30° of the dorsal direction, spreading at least 1.5 times along its span and at
   least as much as the blade at the other end): a sawshark's long flat rostrum makes the
   tail the thick end and is read as flukes there.
4. **Back and belly**, along the unsnapped dorsal direction ``n``:

   - fish and cetacean (:mod:`undulate.body.back_belly`): within the plane of symmetry
     the back reaches further from the midline than the belly (the dorsal fin is the
     tallest fin), heights measured from the fitted midline's quadratic trend along
     ``n`` (an arched body's drooping tail is not taken for a fin); decided when 1.3
     times further, or from 1.15 times when the sections agree: their half on the
     belly side is the wider (by 0.02 of their width at least);
   - human (``kind="human"``): rule 1, then the human rules H1–H3 of
     :mod:`undulate.body.orientation_human` instead of rules 2–4 (the head between
     the arms or on a neck, the legs side by side, the toes and the heel).

5. **Fish or cetacean** (``kind="fish"``; ``"cetacean"`` names it): the tail blade (the
   last 12 % of the length, across the fitted midline) spreads most along its span ``f``.
   A fish's caudal fin spans the plane of symmetry (dorsal to ventral), a cetacean's
   flukes lie across it.  ``f`` is compared with the dorsal direction when the mirror
   decided the plane, else with the deep direction of the tail stock (the narrowest slice
   60–90 % of the length from the head, deep and narrow in both): within 30° of it a fish,
   within 30° of perpendicular a cetacean; decided when the blade spreads at least 1.5
   times more along its span than across and the stock is at least 1.3 times as deep as
   wide (the depth ratio of rule 2).  A cetacean nearly as symmetric across both
   planes (a body of elliptic sections) then takes as dorsal the direction across its
   flukes, decided when the mirrors tie or agree; a fish takes the deeper one (rule 2).

The axis strings are the input axes nearest the unsnapped directions; ``axial_off``
and ``dorsal_off`` say how far they lie from them.  The thresholds are calibrated on
public meshes in their own frames and under random rotations in four units: a decided
decision was never wrong there (the table in docs/prepare.md).  On 13 meshes held out
from it, the sawshark's head and the Moorish idol's body axis were decided wrong; the
tail-fin test of rule 3 and the solid's spread of rule 1 were made from them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.spatial import cKDTree

from undulate.body.back_belly import BACK_AGREE, BACK_RATIO, fish_back
from undulate.body.orientation_decision import Decision, axis_name
from undulate.body.orientation_human import human_decisions
from undulate.body.tail_shape import tail_shape
from undulate.errors import ConfigError
from undulate.mesh.measures import face_cross, solid_second_moment
from undulate.mesh.sampling import sample_surface
from undulate.vocabulary import CETACEAN_SHAPE, FISH_SHAPE, HUMAN_SHAPE, INPUT_AXES, SHAPE_KINDS

AXES = "xyz"
KINDS = SHAPE_KINDS
SAMPLES = 20_000

# Confidence margins of the rules in the module notes.
SPREAD_RATIO = 2.0  # rule 1: largest variance / next variance
SYMMETRY_RATIO = 2.3  # rule 2: asymmetry of the dorsal axis / of the lateral axis
HEAD_OFFSET = 0.03  # rule 3: |centroid - middle| / length
DEPTH_RATIO = 1.3  # rule 2, symmetric both ways: depth / width that decides the plane
MIRROR_TIE = 1.25  # rule 2: mirrors this close are a tie, which the depth may break
TAIL_ASPECT = 1.5  # rule 5: spread along / across the tail blade (and the tail stock)
TAIL_END_ASPECT = 1.2  # rule 3: the least blade aspect of the end the head rule calls the tail
TAIL_ANGLE = 30.0  # rule 5: flukes within this (degrees) of perpendicular, a fin of parallel
TAIL_BLADE = 0.88  # rule 5: the tail blade, from this fraction of the length to the tail
TAIL_STOCK = (0.6, 0.9)  # rule 5: where the tail stock is sought (fractions from the head)
WIDE_RATIO = 0.1  # check: a body less than a tenth as long as it is wide
# The curved midline of rule 2: slice centroids in MIDLINE_BINS slabs across the body
# axis, each coordinate across the axis fitted by a polynomial of MIDLINE_DEGREE in the
# position along it (a C-start arc or a wave of about one wavelength per body, smooth).
MIDLINE_BINS = 40
MIDLINE_DEGREE = 5
BENT_SAGITTA = 0.02  # rule 2: a midline this far off its chord (fraction of L) is bent
SEARCH_SAMPLES = 4000  # rule 2: samples mirrored while searching the plane of symmetry
SEARCH_STEP = 15.0  # rule 2: coarse step (degrees) of the search around the body axis
#: A body whose axial or dorsal direction lies further than this (degrees) from every
#: input axis is refused by a run (its axes would be snapped), and rotated by ``prepare``.
TILT_BOUND = 3.0


#: Which decisions each axis of a configuration depends on.
NEEDS = dict(zip(INPUT_AXES, (("body axis", "head"), ("body axis", "plane", "back")),
                 strict=True))


@dataclass(frozen=True)
class Orientation:
    """Axes of a body found from its geometry.

    Attributes
    ----------
    axial : str
        Input axis from head to tail, e.g. ``"-z"`` (the nearest to ``axial_vector``).
    dorsal : str
        Input axis from belly to back, e.g. ``"+y"``.
    confident : bool
        True when every decision was decided by its margin (module notes).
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
    decisions : tuple of Decision
        Body axis, plane, head and back, each decided or not.
    axial_off, dorsal_off : float
        Angle (degrees) of ``axial_vector`` and ``dorsal_vector`` from the nearest input axis.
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
    decisions: tuple[Decision, ...] = ()
    axial_off: float = 0.0
    dorsal_off: float = 0.0
    shape: Decision | None = None

    @property
    def cetacean(self) -> bool:
        """Whether the body is a cetacean: named so, or told by its flukes (rule 5)."""
        return bool(self.shape is not None and self.shape.choice == CETACEAN_SHAPE
                    and self.shape.decided)

    def decision(self, name: str) -> Decision:
        """The decision called ``name`` (:attr:`Decision.name`)."""
        return next(d for d in self.decisions if d.name == name)

    def undecided(self, axis: str) -> tuple[Decision, ...]:
        """The undecided decisions ``axis`` (``"axial"`` or ``"dorsal"``) depends on."""
        return tuple(d for d in self.decisions if d.name in NEEDS[axis] and not d.decided)

    def summary(self) -> str:
        """One line: the axes, the confidence and the reasons."""
        level = "high" if self.confident else "low"
        return (f"axial = {self.axial!r}, dorsal = {self.dorsal!r} ({level} confidence: "
                + "; ".join(self.reasons) + ")")

    def verdicts(self) -> tuple[str, ...]:
        """One line per decision (and rule 5's shape): decided or not, with its margin."""
        return tuple(d.verdict() for d in self._all())

    def _all(self) -> tuple[Decision, ...]:
        return self.decisions + (() if self.shape is None else (self.shape,))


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


_name = axis_name


def _centroid(V: np.ndarray, F: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Volume centroid for a closed surface, else the centroid of the samples."""
    o = P.mean(axis=0)
    a, b, c = V[F[:, 0]] - o, V[F[:, 1]] - o, V[F[:, 2]] - o
    vol6 = np.einsum("ij,ij->i", a, np.cross(b, c))
    total = vol6.sum()
    if not np.isfinite(total) or abs(total) <= 1e-12 * np.ptp(P, axis=0).prod():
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
    the reason, the spread ratio (the margin) and the input axis nearest the next spread
    (the other candidate).
    """
    w, U = np.linalg.eigh(np.cov((P - c).T))
    e1 = U[:, -1]
    ax = int(np.argmax(np.abs(e1)))
    tilt = float(np.degrees(np.arccos(min(1.0, abs(e1[ax])))))
    spread = float(w[-1] / max(w[-2], 1e-300))
    second = next(k for k in np.argsort(-np.abs(U[:, -2])) if k != ax)
    longest = int(np.argmax(ext))
    note = "" if longest == ax else (
        f", although {AXES[longest]} is the longest extent ({ext[longest]:.4g} against "
        f"{ext[ax]:.4g})"
    )
    reason = (f"body axis {AXES[ax]}: the surface spreads {spread:.1f}× more along it than "
              f"across{note}" + (f"; it lies {tilt:.0f}° off {AXES[ax]}" if tilt > 10 else ""))
    return ax, e1, tilt, reason, spread, int(second)


def _solid_spread(V: np.ndarray, F: np.ndarray, c: np.ndarray, e1: np.ndarray
                  ) -> float | None:
    """Rule 1 on the solid: its second moment along ``e1`` over the largest across it.

    A thin part (a Moorish idol's dorsal streamer) spreads the surface, not the solid
    (the figures in docs/prepare.md).  ``None`` for a surface that is not closed.
    """
    M = solid_second_moment(V, F, c)
    if M is None:
        return None
    Q = np.linalg.svd(np.eye(3) - np.outer(e1, e1))[0][:, :2]  # two unit vectors across e1
    across = float(np.linalg.eigvalsh(Q.T @ M @ Q)[-1])
    return float(e1 @ M @ e1) / max(across, 1e-300)


def _plane_of_symmetry(P, c, e1, L, tree) -> tuple[_Midline, _Midline, np.ndarray, float, float,
                                                   bool, bool]:
    """Rule 2, first part: the dorsal direction ``n`` in the flat or curved plane of symmetry.

    Returns the midline the plane goes through (straight unless the body is bent), the
    fitted midline (for the heights of rule 4), ``n``, the asymmetries across the plane
    and across the perpendicular one, whether the body is bent, and whether it is
    symmetric across two planes and was taken along its bend.
    """
    mid = _midline(P, c, e1, L)
    sub = P[:: max(1, -(-len(P) // SEARCH_SAMPLES))]  # at most SEARCH_SAMPLES: stride rounded up
    # Flat mirror planes through c (a straight body) and curved ones through the midline
    # (a bent body), both turned about the body axis: the lower asymmetry wins, so that
    # fins that pull the slice centroids up do not bend the mirror of a straight body.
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
        return mid, mid, nb, bd, bl, True, both
    return flat, mid, n, asym_d, asym_l, False, both


def _shape_decision(f, af, p, ap, n, by_mirror: bool, kind: str) -> Decision:
    """Rule 5: a fish (the tail blade spans the plane of symmetry) or a cetacean (across it)."""
    ref, aref, what = ((n, np.inf, "the dorsal direction of the plane of symmetry") if by_mirror
                       else (p, ap, f"the deep direction of the tail stock ({ap:.2f}× deep)"))
    angle = float(np.degrees(np.arccos(min(1.0, abs(float(f @ ref))))))
    whale = angle > 45.0
    choice = CETACEAN_SHAPE if whale else FISH_SHAPE
    clear = min(angle, 90.0 - angle) <= TAIL_ANGLE
    reason = (f"a {choice}: the tail blade spreads {af:.2f}× more along its span than across, "
              f"which lies {angle:.0f}° from {what}"
              + (" (flukes)" if whale else " (a tail fin)"))
    if kind == CETACEAN_SHAPE:
        return Decision("shape", CETACEAN_SHAPE, FISH_SHAPE, af, TAIL_ASPECT,
                        "a cetacean, as named; " + reason, forced=True)
    decided = clear and af >= TAIL_ASPECT and aref >= DEPTH_RATIO
    return Decision("shape", choice, FISH_SHAPE if whale else CETACEAN_SHAPE, af,
                    TAIL_ASPECT, reason, forced=bool(decided))


def _dorsal_and_lateral(P, mid, n, asym_d, asym_l, ax, flukes=None, fin=None) -> tuple:
    """Rule 2, second part: the dorsal direction and the input axes nearest it.

    ``flukes``: for a cetacean (rule 5), the span of its flukes and whether it counts
    (a decided cetacean, or one named whose flukes spread clearly); None for a fish.
    ``fin``: for a fish told by its tail (rule 5 decided), the span of its tail blade and
    the blade's aspect; else None.
    Returns ``n`` (when the body is nearly as symmetric both ways: the deeper direction,
    a cetacean's across its flukes, or a fish's along its tail fin when the depth does not
    decide), the dorsal and lateral axis indices, the ratio of the two asymmetries, how
    much deeper than wide the body is (or the flukes' or the tail fin's aspect), whether
    the plane is decided (by the mirror's margin, or for a body symmetric both ways by its
    depth, its flukes or its tail fin) and by what (``"mirror"``, ``"depth"``, ``"flukes"``,
    ``"fin"``).
    """
    ratio = asym_l / max(asym_d, 1e-300)
    depth_ratio = 1.0
    decided = ratio >= SYMMETRY_RATIO
    by = "mirror"
    if not decided and flukes is not None:
        f, af, counts = flukes
        across = np.cross(mid.a, f)
        across /= np.linalg.norm(across)
        agree = abs(float(across @ n)) >= np.cos(np.radians(TAIL_ANGLE))
        n, depth_ratio, by = across, af, "flukes"
        decided = counts and (ratio < MIRROR_TIE or agree)
    elif not decided:
        # Symmetric (nearly) both ways, as an elliptic trout: a fish is deeper than wide.
        other = np.cross(mid.a, n)
        deep, wide = np.std(mid.across(P, other)), np.std(mid.across(P, n))
        depth_ratio = deep / max(wide, 1e-300)
        swapped = depth_ratio < 1.0
        if swapped:
            n, depth_ratio = other, 1.0 / depth_ratio
        by = "depth"
        # the depth decides when the mirrors tie, or when it agrees with the better mirror
        decided = depth_ratio >= DEPTH_RATIO and (not swapped or ratio < MIRROR_TIE)
        if fin is not None and depth_ratio < DEPTH_RATIO:
            # Neither the mirror nor the depth decides: a fish's tail fin spans its plane
            # of symmetry (rule 5 found the blade along the tail stock's depth).
            f, af = fin
            span = f - (f @ mid.a) * mid.a
            n, depth_ratio, by, decided = span / np.linalg.norm(span), af, "fin", True
    others = [k for k in range(3) if k != ax]
    dor = max(others, key=lambda k: abs(n[k]))
    lat = next(k for k in others if k != dor)
    return n, dor, lat, ratio, depth_ratio, bool(decided), by


def _symmetry_reason(mid, n, dor, lat, ratio, depth_ratio, bent, both, decided,
                     by="mirror") -> str:
    """The sentence of rule 2: the lateral axis, the plane it was found across, its margin."""
    off = float(np.degrees(np.arccos(min(1.0, abs(n[dor])))))
    how = ("mirror symmetric across the plane through the curved midline " if bent
           else "mirror symmetric across the plane through the body axis ")
    nearly = "; nearly as symmetric across both planes, so "
    tail = {
        "flukes": "the direction across the flukes was taken as dorsal (they spread "
                  f"{depth_ratio:.2f}× more sideways)",
        "depth": "the deeper direction was taken as dorsal "
                 f"({depth_ratio:.2f}× deeper than wide; a fish is compressed sideways)",
    }
    if by == "fin":  # the mirror's better plane is not the one taken: say so
        return (f"lateral axis {AXES[lat]}: the tail fin spans the plane of symmetry normal to "
                f"it (its blade spreads {depth_ratio:.2f}× more along it than across, along "
                "the tail stock's depth); the mirror (better across the other plane by "
                f"{ratio:.1f}×, under {SYMMETRY_RATIO:g}×) and the depth (less than "
                f"{DEPTH_RATIO:g}× deeper than wide) do not decide"
                + (f"; the dorsal direction lies {off:.0f}° off {AXES[dor]}" if off > 10 else ""))
    return (
        f"lateral axis {AXES[lat]}: the body is {how}normal to it "
        + (f"({ratio:.1f}× less asymmetric than across the perpendicular plane)"
           if not both else "(and across its bend plane: that one is flat)")
        + (f"; a bent body: its midline strays {mid.sagitta(n):.0%} of the length from its chord"
           if bent else "")
        + (f"; the dorsal direction lies {off:.0f}° off {AXES[dor]}" if off > 10 else "")
        + ("" if by == "mirror" else nearly + tail[by] + ("" if decided else ": undecided")))


def _off_axis(v: np.ndarray) -> float:
    """Angle (degrees) between a unit vector and the nearest input axis."""
    return float(np.degrees(np.arccos(min(1.0, float(np.abs(v).max())))))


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
    kind : {"fish", "cetacean", "human"}
        Which rules to use: a fish (told from a cetacean by its tail, rule 5), a
        cetacean (named), a human.
    samples : int
        Surface samples used by the rules.
    seed : int
        Seed of the sampling (the guess is deterministic for a given seed).

    Returns
    -------
    Orientation
        The axes, each decision with its reason and margin, and the unsnapped directions.
    """
    if kind not in KINDS:
        raise ConfigError(f"body kind {kind!r}: expected one of {', '.join(KINDS)}")
    V = np.asarray(V, dtype=np.float64)
    F = np.asarray(F, dtype=np.int64)
    if len(F) == 0 or not np.isfinite(V).all() or np.linalg.norm(face_cross(V, F)).sum() == 0:
        raise ValueError("the orientation of a surface without area cannot be guessed")
    P = sample_surface(V, F, samples, seed=seed)
    c = _centroid(V, F, P)
    ext = P.max(axis=0) - P.min(axis=0)

    # Rule 1: the body axis; the length along it (not along a file axis: any rotation).
    ax, e1, tilt, reason, spread, second = _body_axis(P, c, ext)
    ta = (P - c) @ e1
    L = float(np.ptp(ta))
    if kind != HUMAN_SHAPE:
        solid = _solid_spread(V, F, c, e1)
        if solid is not None and solid < spread:
            reason += (f"; the solid it encloses spreads only {solid:.2f}× more along it than "
                       "across (fins and filaments add surface, not volume)")
            spread = solid
    d_axis = Decision("body axis", AXES[ax], AXES[second], spread, SPREAD_RATIO, reason)
    if kind == HUMAN_SHAPE:  # rules H1-H3 (undulate.body.orientation_human)
        axial_vector, dorsal_vector, _, dor, (d_plane, d_head, d_back) = human_decisions(
            V, F, c, e1, L)
        decisions = (d_axis, d_plane, d_head, d_back)
        return Orientation(axial=_name(ax, axial_vector[ax]),
                           dorsal=_name(dor, dorsal_vector[dor]),
                           confident=all(d.decided for d in decisions),
                           reasons=tuple(d.reason for d in decisions), tilt=tilt, extents=ext,
                           axial_vector=axial_vector, dorsal_vector=dorsal_vector,
                           decisions=decisions, axial_off=_off_axis(axial_vector),
                           dorsal_off=_off_axis(dorsal_vector))

    # Rule 3: head at the thick end.
    offset = float(-(ta.min() + ta.max()) / 2.0 / L) * np.sign(e1[ax])
    head = 1.0 if offset > 0 else -1.0
    axial_vector = -head * np.sign(e1[ax]) * e1
    d_head = Decision("head", _name(ax, head), _name(ax, -head), abs(offset), HEAD_OFFSET,
                      f"head at {_name(ax, head)}: the volume centroid is {abs(offset):.1%} "
                      "of the length from the middle towards that end (the thicker end)")

    # Rules 2 and 5: the dorsal direction lies in the (possibly curved) plane of symmetry;
    # a fish or a cetacean by its tail.
    mid, fit, n, dor, bent, d_plane, d_shape = _plane_and_shape(P, c, e1, L, ax, kind,
                                                                float(np.sign(axial_vector @ e1)))
    if d_shape is not None and d_head.decided and d_shape.margin < TAIL_END_ASPECT:
        d_head = replace(d_head, forced=False, reason=d_head.reason + (
            f"; but the other end is no tail blade (it spreads {d_shape.margin:.2f}× along its "
            f"span, less than {TAIL_END_ASPECT:g}×): undecided"))
    elif d_shape is not None and d_head.decided:
        d_head = _head_end_fin(P, fit, n, float(np.sign(axial_vector @ e1)), d_head, d_shape)

    # Rule 4: back versus belly, along the unsnapped dorsal direction.
    back, dorsal_vector, margin, reason, decided = fish_back(P, mid, fit, n, dor)
    bar = BACK_AGREE if decided and margin < BACK_RATIO else BACK_RATIO  # with the sections
    d_back = Decision("back", _name(dor, back), _name(dor, -back), margin, bar, reason,
                      forced=decided)
    decisions = (d_axis, d_plane, d_head, d_back)
    return Orientation(axial=_name(ax, -head), dorsal=_name(dor, back),
                       confident=all(d.decided for d in decisions),
                       reasons=tuple(d.reason for d in (*decisions, *filter(None, [d_shape]))),
                       tilt=tilt, extents=ext, axial_vector=axial_vector,
                       dorsal_vector=dorsal_vector, bent=bent,
                       decisions=decisions, axial_off=_off_axis(axial_vector),
                       dorsal_off=_off_axis(dorsal_vector), shape=d_shape)


def _head_end_fin(P, fit, n, tail: float, d_head: Decision, d_shape: Decision) -> Decision:
    """Rule 3, the end called the head: a tail fin there leaves the head undecided.

    A fish's caudal fin is a blade spanning the plane of symmetry.  When the end the
    thick-end rule calls the head carries such a blade (within :data:`TAIL_ANGLE` of the
    dorsal direction ``n``, spreading at least :data:`TAIL_ASPECT` times along its span)
    at least as elongated as the blade at the end called the tail (rule 5's margin), the
    ends contradict each other: a sawshark's flat rostrum, long enough to put the volume
    centroid behind the middle, reads as flukes (2.61×) at the tail while its caudal fin
    spreads 3.19× at the end called the head (figures of the other meshes in
    docs/prepare.md; the rule was made after the sawshark was seen).
    """
    f, af, _, _ = tail_shape(P, fit, -tail, TAIL_BLADE, TAIL_STOCK)
    angle = float(np.degrees(np.arccos(min(1.0, abs(float(f @ n))))))
    if angle > TAIL_ANGLE or af < TAIL_ASPECT or af < d_shape.margin:
        return d_head
    return replace(d_head, forced=False, reason=d_head.reason + (
        f"; but the end called the head carries a tail fin (a blade spreading {af:.2f}× along "
        f"its span, {angle:.0f}° from the dorsal direction, against {d_shape.margin:.2f}× at "
        "the end called the tail): undecided"))


def _plane_and_shape(P, c, e1, L, ax, kind, tail) -> tuple:
    """Rules 2 and 5: the plane of symmetry, and (not for a human) a fish or a cetacean.

    Returns the midline of the plane, the fitted midline, the dorsal direction ``n``, the
    dorsal axis index, whether the body is bent, the plane's decision and the shape's
    (None for a human).
    """
    tree = cKDTree(P)
    mid, fit, n, asym_d, asym_l, bent, both = _plane_of_symmetry(P, c, e1, L, tree)
    d_shape, flukes, fin = None, None, None
    if kind != HUMAN_SHAPE:
        f, af, p, ap = tail_shape(P, fit, tail, TAIL_BLADE, TAIL_STOCK)
        by_mirror = asym_l >= SYMMETRY_RATIO * asym_d
        d_shape = _shape_decision(f, af, p, ap, n, by_mirror, kind)
        if d_shape.choice == CETACEAN_SHAPE:
            flukes = (f, af, d_shape.decided and af >= TAIL_ASPECT)
        elif d_shape.decided:
            fin = (f, af)
    n, dor, lat, ratio, depth_ratio, plane_ok, by = _dorsal_and_lateral(
        P, mid, n, asym_d, asym_l, ax, flukes, fin)
    threshold = {"mirror": SYMMETRY_RATIO, "flukes": TAIL_ASPECT, "fin": TAIL_ASPECT,
                 "depth": DEPTH_RATIO}[by]
    d_plane = Decision("plane", AXES[dor], AXES[lat], ratio if by == "mirror" else depth_ratio,
                       threshold, _symmetry_reason(mid, n, dor, lat, ratio, depth_ratio, bent,
                                                   both, plane_ok, by), forced=plane_ok)
    return mid, fit, n, dor, bool(bent), d_plane, d_shape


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
        dorsal axis differs from a decided one of the guess.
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
    elif ((not g.undecided(INPUT_AXES[0]) and g.axial != _norm(axial))
          or (not g.undecided(INPUT_AXES[1]) and g.dorsal != _norm(dorsal))):
        out.append(f"mesh.axial = {axial!r}, mesh.dorsal = {dorsal!r} contradict the geometry "
                   f"({'; '.join(g.reasons)}); {suggest}")
    return tuple(out)


def _norm(axis: str) -> str:
    e = axis_vector(axis)
    k = int(np.argmax(np.abs(e)))
    return _name(k, e[k])


def _flip(axis: str) -> str:
    return ("-" if axis[0] == "+" else "+") + axis[1]


def candidates(g: Orientation, axis: str) -> tuple[str, ...]:
    """The input axes ``axis`` (``"axial"``/``"dorsal"``) may be, the guess's first."""
    first = g.axial if axis == INPUT_AXES[0] else g.dorsal
    out = [first]
    for d in g.undecided(axis):
        if d.name in ("head", "back"):
            out.append(_flip(first))
        else:  # the body axis or the plane: the other input axis, either way
            out.extend(f"{s}{d.other}" for s in "+-")
    return tuple(dict.fromkeys(out))


def axes_from_shape(g: Orientation, given: dict, *, source, give) -> dict:
    """The axes of a body: each given one kept, each missing one found, or refused.

    Parameters
    ----------
    g : Orientation
        :func:`guess_orientation` of the body.
    given : dict
        ``{"axial": str or None, "dorsal": str or None}``; a given axis is never replaced.
    source : str or Path
        The mesh file, named in the refusal.
    give : callable
        ``give(axis, candidates) -> str``: how to give that axis (a config key or an option).

    Returns
    -------
    dict
        ``{"axial": str, "dorsal": str}``.

    Raises
    ------
    ConfigError
        A missing axis depends on an undecided decision (one line: the file, the axis,
        its candidates with the margins, the fix), or clashes with a given one.
    """
    pick = dict(given)
    for axis in INPUT_AXES:
        if given[axis] is not None:
            continue
        bad = g.undecided(axis)
        if bad:
            raise ConfigError(
                f"{source}: the shape does not decide the {axis} axis ("
                + ", ".join(d.verdict() for d in bad) + "); "
                + give(axis, candidates(g, axis)))
        pick[axis] = g.axial if axis == INPUT_AXES[0] else g.dorsal
    a, d = pick[INPUT_AXES[0]], pick[INPUT_AXES[1]]
    if a.lstrip("+-")[-1] == d.lstrip("+-")[-1]:
        missing = next(k for k in INPUT_AXES if given[k] is None)
        raise ConfigError(f"{source}: the {missing} axis found from the shape ({pick[missing]}) "
                          f"is the axis given for the other; "
                          + give(missing, candidates(g, missing)))
    return pick
