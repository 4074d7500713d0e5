"""Fold guidance: where a bent surface folds, why, and what would avoid it (METHODS §2.2).

Bending a body about a backbone of curvature ``κ`` maps a point at offset ``w0``
from it with the area Jacobian ``1 − κ w0``; where ``κ w0`` reaches 1 the part
sticks out further from the backbone, on the inside of the bend, than the
bending radius ``1/κ``, and the surface folds over itself.  A run that folds says
so on the terminal with the place, not only in ``summary.json``:

- **where**: the range of ``x/L`` along the prone body and the side (the concave
  side of the bend: ``+y``/``−y`` for a lateral bend, back/belly for a
  dorsoventral one);
- **why**: the largest ``κ w0`` there, and the offset against the radius;
- **what would avoid it**: a smaller amplitude (``κ`` scales about linearly with
  it, so about ``1/max κ w0`` of the present one), the other bend plane (when
  the part is thinner across it), or straightening a model that came bent.

Plain arrays and values in, text out; nothing here depends on the deformation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from undulate.body.build import body_length
from undulate.errors import ConfigError
from undulate.measure.folds import CREASE_ANGLE
from undulate.vocabulary import BENT, CARRIED, FISH_PARTS

#: Side names by bend coordinate index ``w`` and sign of the offset (METHODS §0: ``y``
#: runs left → right, ``z`` belly → back).
SIDE_NAMES = {(1, 1): "right (+y)", (1, -1): "left (-y)",
              (2, 1): "back (+z)", (2, -1): "belly (-z)"}
#: Bend plane names by ``w``, and the other plane's.
PLANES = {1: "lateral", 2: "dorsoventral"}
#: Fold vertices closer than this along the body (fraction of L) form one place.
GAP = 0.02
#: Places written out on the terminal (the worst ones, in order along the body).
MAX_PLACES = 8
#: Behind this fraction of the length from the nose a place is the tail's (a whale's fluke).
TAIL_FROM = 0.85


def part_codes(x_over_L, on_fin, *, x_fix: float, bend_axis: int) -> np.ndarray:
    """Per vertex, the index in :data:`~undulate.vocabulary.FISH_PARTS` of its part.

    Parameters
    ----------
    x_over_L : array_like, shape (n,)
        Prone ``x/L`` from the nose.
    on_fin : array_like of bool, shape (n,)
        Vertices of a fin (:func:`undulate.deform.fish.fins.find_fins`).
    x_fix : float
        Fix point, ``x/L`` from the nose: ahead of it is the head.
    bend_axis : int
        Bend coordinate index; behind :data:`TAIL_FROM` the part is the tail, or the
        fluke for a dorsoventral bend (2).
    """
    x = np.asarray(x_over_L, dtype=np.float64).reshape(-1)
    out = np.zeros(x.shape, dtype=np.int64)
    out[x < x_fix] = FISH_PARTS.index("head")
    out[x > TAIL_FROM] = FISH_PARTS.index("fluke" if bend_axis == 2 else "tail")
    out[np.asarray(on_fin, dtype=bool).reshape(-1)] = FISH_PARTS.index("fin")
    return out


def body_parts(body, x: np.ndarray, on_fin) -> tuple[np.ndarray, np.ndarray]:
    """``x/L`` from the nose of points of a fish body at prone ``x``, and their parts.

    The fix point is the body's own (:func:`undulate.body.build.body_length` gives it as
    ``x_f / L``), so every caller names a place against the same head.
    """
    L, fix_share = body_length(body)
    xl = (np.asarray(x, dtype=np.float64) - float(body.landmarks["nose"][0])) / L
    return xl, part_codes(xl, on_fin, x_fix=fix_share, bend_axis=body.bend_axis)


def side_name(w: int, sign: int) -> str:
    """Name of the side of a body at sign ``sign`` of the bend coordinate ``w`` (1 or 2)."""
    key = (int(w), 1 if sign > 0 else -1)
    if key not in SIDE_NAMES:
        raise ConfigError(f"bend coordinate index w = {w!r}: expected 1 (y) or 2 (z)")
    return SIDE_NAMES[key]


@dataclass(frozen=True)
class FoldPlace:
    """One place where the surface folds.

    Attributes
    ----------
    x_lo, x_hi : float
        Range of prone ``x/L`` (0 nose, 1 tail).
    side : int
        Sign of the offset ``w0`` of the folding part (+1 or −1).
    kw : float
        Largest ``κ w0`` there.
    count : int
        Vertices (or faces) counted.
    w0 : float
        Largest ``|w0|`` there (m), NaN if not given.
    radius : float
        Bending radius ``1/κ`` where ``κ w0`` is largest (m), NaN if ``w0`` not given.
    times : tuple of float
        Cycle times at which it folds.
    part : str
        The part (:data:`~undulate.vocabulary.FISH_PARTS`), empty if not known.
    mesh_only : bool
        True if only triangles fold there (``κ w0 < 1`` at its vertices).
    crease_only : bool
        True if, there, no face turns over and only edges crease (METHODS §1, the second
        part of the fold count).
    prone_crease_deg : float
        The largest prone dihedral angle of its new crease edges (degrees; NaN if none
        given): near the crease angle, the edge is sharp in the model itself.
    """

    x_lo: float
    x_hi: float
    side: int
    kw: float
    count: int
    w0: float = math.nan
    radius: float = math.nan
    times: tuple = ()
    part: str = ""
    mesh_only: bool = False
    crease_only: bool = False
    prone_crease_deg: float = math.nan


#: A new crease whose edge rests above this dihedral angle in the prone mesh (degrees) is
#: an edge sharp in the model (a fin's or the tail's rim) that bending sharpens past 150°.
SHARP_EDGE_DEG = 120.0


def fold_places(x_over_L, side, kw, *, w0=None, t: float | None = None, gap: float = GAP,
                part=None, flipped=None, prone_crease_deg=None) -> tuple[FoldPlace, ...]:
    """Group folding vertices (or faces) into places along the body, per side.

    Parameters
    ----------
    x_over_L : array_like, shape (p,)
        Prone axial position ``x/L`` of each folding vertex.
    side : array_like of int, shape (p,)
        Sign of its offset ``w0`` from the backbone.
    kw : array_like, shape (p,)
        Its ``κ w0`` (``>= 1`` for a fold).
    w0 : array_like, shape (p,), optional
        Its offset ``w0`` (m), to state the offset against the radius.
    t : float, optional
        Cycle time of the frame.
    gap : float
        Vertices closer than ``gap`` (fraction of L) along the body join one place.
    part : array_like of int, shape (p,), optional
        Its part (:func:`part_codes`); a place is named by the highest code it touches.
    flipped : array_like of bool, shape (p,), optional
        Whether it is a corner of a face that turned over; a place without one is
        ``crease_only`` (not known, False, when not given).
    prone_crease_deg : array_like, shape (p,), optional
        The largest prone dihedral angle (degrees) of the new crease edges it is on, NaN
        where none.

    Returns
    -------
    tuple of FoldPlace
        Sorted along the body; ``mesh_only`` where every ``κ w0`` is below 1.
    """
    x = np.asarray(x_over_L, dtype=np.float64).reshape(-1)
    sd = np.asarray(side).reshape(-1)
    k = np.asarray(kw, dtype=np.float64).reshape(-1)
    w = None if w0 is None else np.abs(np.asarray(w0, dtype=np.float64).reshape(-1))
    pc = None if part is None else np.asarray(part).reshape(-1)
    fl = None if flipped is None else np.asarray(flipped, dtype=bool).reshape(-1)
    pd = None if prone_crease_deg is None else np.asarray(prone_crease_deg,
                                                          dtype=np.float64).reshape(-1)
    shapes = [a.shape for a in (x, sd, k, w, pc, fl, pd) if a is not None]
    if any(sh != x.shape for sh in shapes):
        raise ConfigError(
            "fold places: x/L, side, kappa*w0 (and w0, part, flipped, prone_crease_deg) "
            f"must have one value per vertex, got shapes {shapes}")
    out = []
    for s in (-1, 1):
        m = np.flatnonzero(np.sign(sd) == s)
        if not m.size:
            continue
        m = m[np.argsort(x[m], kind="stable")]
        breaks = np.flatnonzero(np.diff(x[m]) > gap + 1e-12) + 1
        for run in np.split(m, breaks):
            j = run[int(np.argmax(k[run]))]
            wmax = math.nan if w is None else float(w[run].max())
            radius = math.nan if w is None or not k[j] > 0 else float(w[j] / k[j])
            sharp = math.nan
            if pd is not None and not np.isnan(pd[run]).all():
                sharp = float(np.nanmax(pd[run]))
            out.append(FoldPlace(x_lo=float(x[run].min()), x_hi=float(x[run].max()), side=s,
                                 kw=float(k[j]), count=int(run.size), w0=wmax, radius=radius,
                                 times=() if t is None else (float(t),),
                                 part="" if pc is None else FISH_PARTS[int(pc[run].max())],
                                 mesh_only=bool(k[j] < 1.0),
                                 crease_only=fl is not None and not fl[run].any(),
                                 prone_crease_deg=sharp))
    return tuple(sorted(out, key=lambda p: (p.x_lo, p.side)))


def _wider_part(a: str, b: str) -> str:
    """The part a merged place is named by: the one of higher precedence (FISH_PARTS)."""
    rank = {name: i for i, name in enumerate(FISH_PARTS)}
    return max(a, b, key=lambda p: rank.get(p, -1))


def merge_places(places, *, gap: float = GAP) -> tuple[FoldPlace, ...]:
    """Merge the places of several frames: same side, overlapping or within ``gap`` of ``x/L``.

    Parameters
    ----------
    places : iterable of FoldPlace
        Places of one or more frames.
    gap : float
        Largest gap in ``x/L`` bridged.

    Returns
    -------
    tuple of FoldPlace
        ``count`` is the largest count of one frame; ``kw``, ``w0`` and ``radius``
        those of the worst frame; ``times`` all frames, sorted.
    """
    out = []
    for s in (-1, 1):
        same = sorted((p for p in places if p.side == s), key=lambda p: p.x_lo)
        cur = None
        for p in same:
            if cur is not None and p.x_lo <= cur.x_hi + gap:
                worst = p if p.kw > cur.kw else cur
                cur = FoldPlace(x_lo=cur.x_lo, x_hi=max(cur.x_hi, p.x_hi), side=s, kw=worst.kw,
                                count=max(cur.count, p.count), w0=max(cur.w0, p.w0)
                                if not (math.isnan(cur.w0) or math.isnan(p.w0)) else worst.w0,
                                radius=worst.radius,
                                times=tuple(sorted(set(cur.times) | set(p.times))),
                                part=_wider_part(cur.part, p.part),
                                mesh_only=cur.mesh_only and p.mesh_only,
                                crease_only=cur.crease_only and p.crease_only,
                                prone_crease_deg=_nan_max(cur.prone_crease_deg,
                                                          p.prone_crease_deg))
            else:
                if cur is not None:
                    out.append(cur)
                cur = p
        if cur is not None:
            out.append(cur)
    return tuple(sorted(out, key=lambda p: (p.x_lo, p.side)))


def _nan_max(a: float, b: float) -> float:
    """The larger of two values of which either may be NaN (NaN only if both are)."""
    return b if math.isnan(a) else (a if math.isnan(b) else max(a, b))


def _sharp_edge(p: FoldPlace) -> bool:
    """A place where only edges that are sharp in the model crease (no face turns over)."""
    return p.mesh_only and p.crease_only and p.prone_crease_deg > SHARP_EDGE_DEG


def _times_text(times) -> str:
    if not times:
        return ""
    if len(times) == 1:
        return f" at t = {times[0]:.3g}"
    return f" in {len(times)} frames, t = {min(times):.3g}-{max(times):.3g}"


def fold_guidance(places, *, w: int, other_reach=None, came_bent: bool | None = None,
                  fins: str | None = None, faces: int | None = None) -> list[str]:
    """The terminal lines for folds: where, why, and what would avoid them.

    Parameters
    ----------
    places : sequence of FoldPlace
        From :func:`fold_places` / :func:`merge_places`.
    w : int
        Bend coordinate index (1 lateral, 2 dorsoventral).
    other_reach : sequence of float, optional
        Per place, how far the body reaches from the backbone across the other
        bend plane at that place (m); when it is smaller than the folding offset
        at the worst place, the other plane is suggested with the ``κ n`` it
        would give there at the same curvature.
    came_bent : bool, optional
        True if the prone model is not straight (its midline is curved): the
        straightening is then suggested first; None suggests it conditionally.
    fins : {"carried", "bent"}, optional
        How the method moved the fins (``method.fins``): a fold on a fin that was bent
        is sent to ``method.fins = "carried"`` first (METHODS §2.7).
    faces : int, optional
        Triangles of the body as run: a fold of triangles alone names ``--faces`` four
        times as many, the count at which ``prepare`` splits every triangle in four at
        its edges' midpoints and keeps the shape (no decimation after the split).

    Returns
    -------
    list of str
        One line per place and one line of remedies; empty without places.

    Notes
    -----
    The amplitude factor is ``1 / max κ w0``: ``κ = f_XX / (1 + f_X²)^{3/2}``
    scales linearly with the amplitude where the slope is small and less than
    linearly where it is large, so the factor is an estimate ("about").
    """
    places = list(places)
    if not places:
        return []
    if w not in PLANES:
        raise ConfigError(f"bend coordinate index w = {w!r}: expected 1 (y) or 2 (z)")
    if other_reach is not None and len(other_reach) != len(places):
        raise ConfigError("other_reach: one value per fold place")
    lines = []
    shown = sorted(sorted(range(len(places)), key=lambda i: -places[i].kw)[:MAX_PLACES])
    for p in (places[i] for i in shown):
        where = (f"x/L = {p.x_lo:.2f}" if p.x_hi - p.x_lo < 0.005
                 else f"x/L = {p.x_lo:.2f}-{p.x_hi:.2f}")
        if _sharp_edge(p):
            why = (f"no face turns over, kappa*w0 is at most {p.kw:.3g} < 1 there: edges "
                   f"already sharp in the model (up to {p.prone_crease_deg:.0f} degrees "
                   f"between their faces prone) bend past the crease angle, "
                   f"{math.degrees(CREASE_ANGLE):.0f} degrees")
        elif p.mesh_only:
            why = (f"only triangles fold, kappa*w0 is at most {p.kw:.3g} < 1 there: the "
                   "triangles are coarse against the bend")
        else:
            why = (f"kappa*w0 reached {p.kw:.3g} >= 1: the part sticks out further from the "
                   "backbone than the bending radius")
            if not math.isnan(p.radius):
                why += f" ({p.w0:.3g} m against {p.radius:.3g} m)"
        on = f", on the {p.part}" if p.part else ""
        lines.append(f"folds at {where} on the {side_name(w, p.side)} side{on} "
                     f"({p.count} vertices{_times_text(p.times)}): {why}")
    if len(places) > len(shown):
        lines.append(f"... and {len(places) - len(shown)} more places (summary.json "
                     "fold_places)")
    i_worst = max(range(len(places)), key=lambda i: places[i].kw)
    worst = places[i_worst]
    fixes = []
    if worst.part == "fin" and fins == BENT:
        fixes.append(f"carry the fin with the backbone's frame at its root (method.fins = "
                     f"\"{CARRIED}\", the default)")
    if _sharp_edge(worst):
        fixes.append("round the sharp edge in a modelling tool (a finer mesh keeps it: each "
                     "triangle split in four keeps the angle between its faces), or reduce "
                     "the amplitude")
    elif worst.mesh_only:
        finer = (f"--faces {4 * faces}: each triangle split in four, the shape kept"
                 if faces else "--faces with more faces")
        fixes.append(f"resample the mesh finer (undulate prepare {finer}), or reduce the "
                     "amplitude")
    else:
        fixes.append(f"reduce the amplitude to about {1.0 / worst.kw:.2g} of the present one "
                     f"(motion.amplitude = {1.0 / worst.kw:.2g}, times any already set)")
    other = PLANES[3 - w]
    if other_reach is not None:
        r = float(other_reach[i_worst])
        if not math.isnan(worst.w0) and r < worst.w0:
            fixes.append(f"bend in the {other} plane (body.bend = \"{other}\"): at the worst "
                         f"place the part "
                         f"reaches only {r:.3g} m that way (kappa*n about "
                         f"{worst.kw * r / worst.w0:.2g} at the same curvature)")
    else:
        fixes.append(f"bend in the {other} plane (body.bend = \"{other}\") if the part is "
                     "thinner that way")
    if came_bent is None:
        fixes.append("if the model came bent, straighten it first (undulate prepare "
                     "--straighten, or body.straighten = true)")
    elif came_bent:
        fixes.append("straighten the model first: it is not straight (undulate prepare "
                     "--straighten, or body.straighten = true)")
    lines.append("to avoid it: " + "; or ".join(fixes))
    return lines
