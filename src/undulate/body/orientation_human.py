"""Head, left–right and back of a human body from human cues (the human rules of orientation).

:func:`human_cues` measures a body along its body axis ``e1`` (rule 1 of
:mod:`undulate.body.orientation`) by exact cuts across it, every length a fraction of
the body's length ``L`` (so that no cue depends on the unit, the position or the
rotation of the file), and returns three decisions' measures:

H1. **Head and feet.** Each cut is a set of closed loops, one per piece of the body it
    crosses (nested loops, as an eye inside the head, dropped); the *pieces*.

    - *Hands beyond the head* (streamline): at one end a run of cuts has three pieces
      side by side, the middle one (the head) starting small (under a quarter of its
      largest cut) between the two others (the arms), which reach further to the tip.
      No other end of a human has a piece between two that reach beyond it (legs,
      and arms hanging down, are beside a trunk that reaches further).  Decided when
      the run is at least ``HEAD_RUN`` of the length long and the other end has none.
    - *A head on a neck, two feet* (standing, T-pose, A-pose): the cuts near one end
      (``TIP`` of the length) are one round piece (the head, less than ``ROUND`` times
      wider than deep), and near the other end two pieces of like size (the feet and
      shanks apart) for ``LEGS`` of the length.  Decided when at least ``SHARE`` of
      those cuts say so at both ends.

H2. **Left and right** (the plane of symmetry): the legs are side by side.  In the
    cuts across the legs (``LEG_BAND`` of the length from the feet end) the pieces
    spread most across the line of the legs; the lateral direction is the mean of
    that direction over the cuts, the dorsal one ``n`` the direction across it and
    the axis.  Decided when the legs spread at least ``LEG_ASPECT`` times more
    sideways than front to back (median over the cuts, as a ratio of standard
    deviations) and the directions of the cuts agree within ``LEG_SPREAD`` degrees.

H3. **Back and front**, along ``n``: the feet point forward.  Standing, the toes lie in
    front of the shanks; in streamline the feet are pointed and the heel (calcaneus)
    is a bump on the back of the foot that the front (the instep) does not have.
    The toe offset (fraction of the length, ``TOE_OFFSET`` counting 1) and the heel
    bump (the largest height of the foot's outline above the chord of its ends, on
    each side of ``n``; the logarithm of the ratio of the two, ``HEEL_RATIO`` counting
    1) add up to the evidence; decided when it reaches ``BACK_EVIDENCE`` and neither
    points the other way by a half or more.  When the toes alone reach
    ``BACK_EVIDENCE`` (at least 3 % of the length in front of the shanks) the foot is a
    flat, standing one, and the heel's bump is not read: on such a foot the instep
    rises on the front above the chord from the toes to the shank, and that chord turns
    with a tilt of the axis of a degree or two (MakeHuman's base body: the front's bump
    1.04× the back's with the axis along the file's, 3.88× with the axis of its
    surface, 1.4° off), so there the toes alone decide.  A pointed foot's toes lie along
    the shank (the built-in swimmer's 1.2 % of the length), and both cues count.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from undulate.body.landmarks_auto import cross_sections
from undulate.body.orientation_decision import AXES, Decision, axis_name

#: Cuts across the body axis (about 1 cm apart on a 2 m body).
CUTS = 200
#: Loops below this share of the largest cut's total area are slivers, not pieces.
PIECE_SHARE = 0.005
#: H1: the shortest run (fraction of L) of the head between the arms that decides.
HEAD_RUN = 0.04
#: H1: the middle piece's first cut, as a share of its largest: the head's tip.
HEAD_TIP = 0.5
#: H1: how far from each end the run of the head between the arms is sought (fraction of L).
HEAD_REACH = 0.45
#: H1, standing: the head end's cuts (fraction of L from the tip, after the first 1 %).
TIP = (0.01, 0.08)
#: H1, standing: the feet end's cuts in which the legs are two pieces.
LEGS = (0.02, 0.25)
#: H1, standing: a round piece is less than this times wider than deep.
ROUND = 1.6
#: H1, standing: two pieces are of like size when the smaller has this share of the larger.
LIKE = 0.4
#: H1, standing: the share of the cuts that must agree at each end.
SHARE = 0.9
#: H2: the cuts across the legs (fraction of L from the feet end).
LEG_BAND = (0.08, 0.30)
#: H2: the least median aspect (sideways / front to back) of the legs' cuts that decides.
LEG_ASPECT = 1.4
#: H2: the largest angle (degrees) between a cut's lateral direction and the mean.
LEG_SPREAD = 20.0
#: H3: the foot (fraction of L from the feet end), the shanks above it.
FOOT, SHANK = 0.04, (0.08, 0.20)
#: H3: the toe offset (fraction of L) that decides.
TOE_OFFSET = 0.02
#: H3: the heel bump region (fraction of L from the feet end) and the ratio that decides.
HEEL = (0.0, 0.14)
HEEL_RATIO = 2.0
#: H3: the bump (fraction of L) added to both sides of the heel ratio (a flat foot: 1).
HEEL_FLOOR = 0.005
#: H3: the evidence of the toes and the heel together that decides (module notes).
BACK_EVIDENCE = 1.5


@dataclass(frozen=True)
class Pieces:
    """The pieces of each cut across the body axis, in the body-axis frame.

    Attributes
    ----------
    t : ndarray, shape (p,)
        Position of each cut along ``e1`` from the low end, fraction of L.
    area : list of ndarray
        Per cut, the area of each piece (fraction of L²).
    centroid : list of ndarray, shape (k, 2)
        Per cut, the centroid of each piece across the axis (fraction of L).
    points : list of ndarray, shape (s, 2)
        Per cut, the outline points of the pieces (segment starts), fraction of L.
    label : list of ndarray of int
        Per cut, the piece of each outline point.
    """

    t: np.ndarray
    area: list
    centroid: list
    points: list
    label: list


def body_pieces(V, F, c, basis, L, cuts: int = CUTS) -> Pieces:
    """Cut the body across ``basis[0]`` and keep each cut's outermost loops (its pieces).

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices, file units.
    F : ndarray of int, shape (m, 3)
        Faces.
    c : ndarray, shape (3,)
        Centre (the volume centroid), file units.
    basis : ndarray, shape (3, 3)
        Rows: the body axis and two directions across it (orthonormal).
    L : float
        Length of the body along the axis, file units.
    cuts : int
        Number of cuts.

    Returns
    -------
    Pieces
    """
    Q = (np.asarray(V, np.float64) - c) @ basis.T / L
    lo, hi = Q[:, 0].min(), Q[:, 0].max()
    xs = lo + (np.arange(cuts) + 0.5) * (hi - lo) / cuts
    secs = cross_sections(Q, F, xs)
    big = max(float(np.abs(s.area).sum()) for s in secs)
    area, cen, pts, lab = [], [], [], []
    for s in secs:
        a = np.abs(s.area)
        keep = a > PIECE_SHARE * big
        idx = np.flatnonzero(keep)
        # a loop inside another's box (an eye in the head, the skin inside clothes) is no piece
        inside = [i for i in idx for j in idx if j != i and a[j] > a[i]
                  and np.all(s.lo[i] >= s.lo[j]) and np.all(s.hi[i] <= s.hi[j])]
        idx = np.array([i for i in idx if i not in set(inside)], np.int64)
        area.append(a[idx])
        cen.append(s.centroid[idx] if len(idx) else np.zeros((0, 2)))
        m = np.isin(s.loop, idx)
        pts.append(s.segments[m, 0])
        lab.append(np.searchsorted(idx, s.loop[m]) if len(idx) else np.zeros(0, np.int64))
    return Pieces(t=xs - lo, area=area, centroid=cen, points=pts, label=lab)


def _between(cen: np.ndarray) -> int:
    """Index of a piece lying between two others across the axis, or -1."""
    k = len(cen)
    for m in range(k):
        for a in range(k):
            for b in range(a + 1, k):
                if m in (a, b):
                    continue
                d = cen[b] - cen[a]
                s = float((cen[m] - cen[a]) @ d / max(d @ d, 1e-300))
                e = cen[m] - cen[a]
                off = abs(float(d[0] * e[1] - d[1] * e[0])) / max(np.linalg.norm(d), 1e-300)
                if 0.2 < s < 0.8 and off < 0.5 * np.linalg.norm(d):
                    return m
    return -1


def head_between_arms(pc: Pieces, end: int) -> float:
    """Length (fraction of L) of the run of cuts with the head between the arms at one end.

    ``end`` 0: the low end of the axis, 1: the high end.  0 when there is none: no run
    of cuts with a piece between two others within ``HEAD_REACH`` of that end whose
    middle piece starts small (the head's tip) after cuts without it (the hands).
    """
    order = np.arange(len(pc.t)) if end == 0 else np.arange(len(pc.t))[::-1]
    dist = pc.t if end == 0 else pc.t[-1] - pc.t
    mids = []
    for i in order:
        if dist[i] > HEAD_REACH:
            break
        m = _between(pc.centroid[i])
        mids.append((i, -1.0 if m < 0 else float(pc.area[i][m])))
    a = np.array([x[1] for x in mids])
    on = a >= 0
    if not on.any():
        return 0.0
    d = np.diff(np.concatenate([[0], on.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(d == 1), np.flatnonzero(d == -1)
    k = int(np.argmax(stops - starts))  # the longest run (a thumb beside a hand is short)
    first, run = int(starts[k]), int(stops[k])
    if first == 0:
        return 0.0  # the middle piece reaches the tip: not a head between the hands
    if a[first] > HEAD_TIP * a[first:run].max():
        return 0.0  # it starts large: a trunk beside hanging arms, not a head's tip
    step = pc.t[1] - pc.t[0]
    return float((run - first) * step)


def _aspect(points: np.ndarray) -> tuple[float, np.ndarray]:
    """Ratio of the standard deviations of a cut's outline, and its widest direction."""
    if len(points) < 3:
        return 1.0, np.array([1.0, 0.0])
    w, U = np.linalg.eigh(np.cov(points.T))
    return float(np.sqrt(w[1] / max(w[0], 1e-300))), U[:, 1]


def standing_ends(pc: Pieces, end: int) -> tuple[float, float]:
    """Shares of the cuts that show a round head at the tip, and two legs, at one end."""
    dist = pc.t if end == 0 else pc.t[-1] - pc.t
    tip = np.flatnonzero((dist >= TIP[0]) & (dist <= TIP[1]))
    legs = np.flatnonzero((dist >= LEGS[0]) & (dist <= LEGS[1]))
    head = [len(pc.area[i]) == 1 and _aspect(pc.points[i])[0] < ROUND for i in tip]
    two = [len(pc.area[i]) == 2 and pc.area[i].min() >= LIKE * pc.area[i].max() for i in legs]
    return (float(np.mean(head)) if head else 0.0), (float(np.mean(two)) if two else 0.0)


def leg_direction(pc: Pieces, feet: int) -> tuple[np.ndarray, float, float]:
    """Lateral direction across the axis from the legs, their median aspect, the spread.

    Returns the unit lateral direction (2,) in the cross plane, the median ratio of the
    standard deviations sideways and front to back, and the largest angle (degrees)
    of a cut's direction from the mean.
    """
    dist = pc.t if feet == 0 else pc.t[-1] - pc.t
    sel = np.flatnonzero((dist >= LEG_BAND[0]) & (dist <= LEG_BAND[1]))
    asp, dirs = [], []
    for i in sel:
        r, d = _aspect(pc.points[i])
        asp.append(r)
        dirs.append(d)
    if not dirs:
        return np.array([1.0, 0.0]), 0.0, 90.0
    D = np.array(dirs)
    # mean of axes (sign-free): the leading eigenvector of the sum of outer products
    w, U = np.linalg.eigh(D.T @ D)
    lat = U[:, 1]
    spread = float(np.degrees(np.arccos(np.clip(np.abs(D @ lat), 0.0, 1.0))).max())
    return lat, float(np.median(asp)), spread


def toe_offset(pc: Pieces, feet: int, n2: np.ndarray) -> float:
    """Offset (fraction of L) along ``n2`` of the foot's outline from the shanks' centroid."""
    dist = pc.t if feet == 0 else pc.t[-1] - pc.t
    foot = [pc.points[i] for i in np.flatnonzero(dist <= FOOT) if len(pc.points[i])]
    shank = [pc.centroid[i] for i in np.flatnonzero((dist >= SHANK[0]) & (dist <= SHANK[1]))
             if len(pc.centroid[i])]
    if not foot or not shank:
        return 0.0
    return float(np.concatenate(foot).mean(axis=0) @ n2 - np.concatenate(shank).mean(axis=0) @ n2)


def heel_bumps(pc: Pieces, feet: int, n2: np.ndarray) -> tuple[float, float]:
    """Largest height (fraction of L) of the feet's outline above the chord of its ends.

    On the ``+n2`` side and on the ``-n2`` side, over the cuts within ``HEEL`` of the
    feet end: the extreme of the outline along ``±n2`` per cut, less the straight line
    between its values at the two ends of that stretch.
    """
    dist = pc.t if feet == 0 else pc.t[-1] - pc.t
    sel = np.flatnonzero((dist >= HEEL[0]) & (dist <= HEEL[1]))
    sel = [i for i in sel if len(pc.points[i])]
    if len(sel) < 5:
        return 0.0, 0.0
    d = dist[sel]
    out = []
    for s in (1.0, -1.0):
        h = np.array([(s * pc.points[i] @ n2).max() for i in sel])
        chord = np.interp(d, [d.min(), d.max()], [h[np.argmin(d)], h[np.argmax(d)]])
        out.append(float((h - chord).max()))
    return out[0], out[1]


def _head(pc: Pieces) -> tuple[int, Decision]:
    """Rule H1: the end (0 low, 1 high along the axis) of the head, and its decision."""
    run = [head_between_arms(pc, e) for e in (0, 1)]
    if max(run) > 0:
        e = int(np.argmax(run))
        decided = run[e] >= HEAD_RUN and run[1 - e] == 0
        return e, Decision("head", "", "", run[e], HEAD_RUN, (
            f"the head between the arms for {run[e]:.1%} of the length at that end, the hands "
            f"beyond it (streamline)" + ("" if run[1 - e] == 0 else
                                         f"; but {run[1 - e]:.1%} at the other: undecided")),
            forced=bool(decided))
    st = [standing_ends(pc, e) for e in (0, 1)]
    score = [min(st[e][0], st[1 - e][1]) for e in (0, 1)]
    e = int(np.argmax(score))
    return e, Decision("head", "", "", score[e], SHARE, (
        f"one round piece (a head) in {st[e][0]:.0%} of the cuts near that end, two like "
        f"pieces (the legs) in {st[1 - e][1]:.0%} near the other"),
        forced=bool(score[e] >= SHARE and score[1 - e] < SHARE))


def _back(pc: Pieces, feet: int, n2: np.ndarray) -> tuple[float, float, bool, str]:
    """Rule H3: the sign of the back along ``n2``, the evidence, decided, the reason.

    Each cue's strength is 1 at its own threshold: the toe offset over ``TOE_OFFSET``,
    the logarithm of the heel ratio over that of ``HEEL_RATIO``.  The evidence is the
    sum of the strengths for the back chosen less those against it; decided when it
    reaches ``BACK_EVIDENCE`` and no cue points the other way with a strength of a half
    or more.  When the toes' strength alone reaches ``BACK_EVIDENCE`` (a flat, standing
    foot) the heel's bump is not read (module notes).
    """
    toe = toe_offset(pc, feet, n2)
    pointed = abs(toe) / TOE_OFFSET < BACK_EVIDENCE
    bp, bm = heel_bumps(pc, feet, n2)
    ratio = (bp + HEEL_FLOOR) / (bm + HEEL_FLOOR)
    votes = np.array([-np.sign(toe) * abs(toe) / TOE_OFFSET,  # + : the back at +n2
                      np.log(ratio) / np.log(HEEL_RATIO) if pointed else 0.0])
    back = 1.0 if votes.sum() >= 0 else -1.0
    evidence = float((back * votes).sum())
    decided = evidence >= BACK_EVIDENCE and bool((back * votes > -0.5).all())
    heel = max(ratio, 1.0 / ratio)
    toes = (f"the toes {abs(toe):.1%} of the length to the "
            f"{'front' if -np.sign(toe) == back else 'back'} of the shanks")
    reason = (toes + (f", the heel's bump {heel:.2f}× larger on the "
                      f"{'back' if (ratio > 1) == (back > 0) else 'front'}" if pointed else
                      " (a standing foot: the heel's bump is not read)")
              + ("" if decided else ": the feet disagree or are too flat to tell"))
    return back, evidence, decided, reason


def human_decisions(V, F, c, e1, L) -> tuple:
    """Rules H1-H3 (module notes): the head, the plane of symmetry and the back.

    Parameters
    ----------
    V : ndarray, shape (n, 3)
        Vertices, file units.
    F : ndarray of int, shape (m, 3)
        Faces.
    c : ndarray, shape (3,)
        Volume centroid, file units.
    e1 : ndarray, shape (3,)
        Unit body axis (rule 1 of :mod:`undulate.body.orientation`).
    L : float
        Length of the body along ``e1``, file units.

    Returns
    -------
    tuple
        The unit head-to-feet vector, the unit belly-to-back vector, the indices of the
        input axes nearest them, and the decisions plane, head, back.
    """
    u = np.cross(e1, np.eye(3)[int(np.argmin(np.abs(e1)))])
    u /= np.linalg.norm(u)
    basis = np.stack([e1, u, np.cross(e1, u)])
    pc = body_pieces(V, F, c, basis, L)
    end, d_head = _head(pc)
    axial_vector = e1 if end == 0 else -e1
    ax = int(np.argmax(np.abs(e1)))
    lat2, aspect, spread = leg_direction(pc, 1 - end)
    lateral = lat2 @ basis[1:]
    n = np.cross(e1, lateral)
    n /= np.linalg.norm(n)
    others = [k for k in range(3) if k != ax]
    dor = max(others, key=lambda k: abs(n[k]))
    lat = next(k for k in others if k != dor)
    d_plane = Decision("plane", AXES[dor], AXES[lat], aspect, LEG_ASPECT, (
        f"lateral axis {AXES[lat]}: the legs spread {aspect:.2f}× more along it than across "
        f"(their cuts within {spread:.0f}° of one direction)"),
        forced=bool(aspect >= LEG_ASPECT and spread <= LEG_SPREAD))
    back, margin, decided, why = _back(pc, 1 - end, n @ basis[1:].T)
    dorsal_vector = back * n
    sb = float(np.sign(dorsal_vector[dor]))
    d_back = Decision("back", axis_name(dor, sb), axis_name(dor, -sb), margin, BACK_EVIDENCE,
                      f"back at {axis_name(dor, sb)}: " + why, forced=decided)
    sh = float(np.sign(-axial_vector[ax]))
    d_head = Decision("head", axis_name(ax, sh), axis_name(ax, -sh), d_head.margin,
                      d_head.threshold, f"head at {axis_name(ax, sh)}: " + d_head.reason,
                      forced=d_head.forced)
    return axial_vector, dorsal_vector, ax, dor, (d_plane, d_head, d_back)
