"""A fish run's figures for ``summary.json``: its wave, and where its frames fold (METHODS §2).

Numbers from the body, the fish method and the measured frames: the wave's tail-beat
amplitude, wavelength and Strouhal number, and the places where ``κ w0 >= 1`` with
the terminal lines of :func:`undulate.measure.fold_report.fold_guidance`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.body.build import body_length
from undulate.config import Settings
from undulate.deform.fish.fish import FishDeformation
from undulate.measure.fold_report import (
    body_parts,
    fold_guidance,
    fold_places,
    merge_places,
    side_name,
)
from undulate.measure.metrics import FrameMetrics
from undulate.mesh.integrity import dihedral_angles, face_normals
from undulate.motion.presets import (
    WaveFigures,
    get_preset,
    strouhal_number,
    tail_beat_frequency,
    wave_figures,
)
from undulate.vocabulary import BENT, CARRIED


def wave_summary(body: Body, deformation: FishDeformation, settings: Settings) -> dict:
    """Tail-beat amplitude, wavelength and Strouhal number of a fish run's wave (METHODS §2.3).

    Parameters
    ----------
    body : Body
        The fish.
    deformation : FishDeformation
        Its method (the wave ``f(X, t)`` in metres).
    settings : Settings
        ``motion.speed`` (m/s) and ``motion.frequency`` (Hz) if given; a preset's
        frequency law otherwise.

    Returns
    -------
    dict
        ``preset`` (or None for an own expression or a fitted table), ``tail_amplitude_L``,
        ``wavelength_L``, ``speed``, ``frequency_hz``, ``frequency_source``,
        ``strouhal`` (None without a speed or a frequency) and ``line``, the text printed.
        A fitted wave (``motion.table``) is labelled ``fitted`` with its table's name, and
        its figures are those of the moved tail (:func:`tail_figures`).
    """
    L, xf = body_length(body)
    wave = deformation.wave
    table = settings.get("motion", "table")
    if table is not None:
        figs = tail_figures(body, deformation)
    else:
        figs = wave_figures(lambda u, t: wave.f(u * L, t) / L, 1.0 - xf)
    own = table is not None or settings.get("motion", "expression") is not None or bool(
        settings.get("motion", "parameters"))
    preset = None if own else settings.get("motion", "preset", "trout")
    speed = settings.get("motion", "speed")
    freq = settings.get("motion", "frequency")
    source = "motion.frequency" if freq is not None else None
    if freq is None and preset is not None and speed is not None:
        freq = tail_beat_frequency(get_preset(preset), speed, L)
        source = get_preset(preset).frequency.source
    st = (strouhal_number(figs.tail_amplitude * L, freq, speed)
          if speed is not None and freq is not None else None)
    # A preset's body curve is the published travelling wave (moved sideways with the fix
    # point): its wavelength is the published one.  An own expression is measured.
    wavelength = get_preset(preset).wavelength if preset is not None else figs.wavelength
    lam = "no travelling wave" if not np.isfinite(wavelength) else \
        f"wavelength {wavelength:.3g} L"
    kind = f"fitted, {Path(table).name}" if table is not None else preset or "own expression"
    line = (f"wave ({kind}): tail-beat amplitude "
            f"{figs.tail_amplitude:.3g} L (peak to peak {2 * figs.tail_amplitude:.3g} L), {lam}")
    if st is not None:
        line += f", Strouhal {st:.3g} at U = {speed:.3g} m/s and f = {freq:.3g} Hz"
    else:
        line += " (give motion.speed for the Strouhal number)"
    stated = own and table is None and settings.get("motion", "units", "stated") == "stated"
    if stated and (wavelength < 0.5 or figs.tail_amplitude > 0.3):
        line += (f"; note: the expression is in metres as stated, {1 / wavelength:.2g} "
                 "wavelengths along this body: motion.units = \"body\" or a motion.preset "
                 "scales a wave with the body")
    return {"preset": preset, "tail_amplitude_L": figs.tail_amplitude,
            "wavelength_L": wavelength if np.isfinite(wavelength) else None,
            "speed": speed, "frequency_hz": freq, "frequency_source": source,
            "strouhal": st, "line": line}


#: Cycle times at which the tail is placed to measure a fitted wave's tail beat.
TAIL_TIMES = 64


def tail_figures(body: Body, deformation: FishDeformation):
    """Tail-beat amplitude and wavelength of the moved body itself, in body lengths.

    A fitted (tabulated) wave is known only where the data were: its Chebyshev series is
    continued beyond, and the length-corrected tail reaches only ``X_t(s_tail)``, short of
    the prone tail.  So the amplitude is half the lateral sweep of the tail tip as the
    method places it (over :data:`TAIL_TIMES` cycle times), and the wavelength is measured
    (:func:`~undulate.motion.presets.wave_figures`) over the posterior half up to the
    nearest the tail comes to the fix point.

    Parameters
    ----------
    body : Body
        The fish.
    deformation : FishDeformation
        Its method.

    Returns
    -------
    WaveFigures
        ``tail_amplitude`` and ``wavelength`` over ``L``.
    """
    L, _ = body_length(body)
    tip = np.asarray(body.landmarks["tail"], dtype=np.float64).reshape(1, 3)
    w = body.bend_axis
    placed = np.array([deformation.map_points(tip, k / TAIL_TIMES)[0]
                       for k in range(TAIL_TIMES)])
    reach = (float(placed[:, 0].min()) - deformation.x_f) / L
    wave = deformation.wave
    figs = wave_figures(lambda u, t: wave.f(u * L, t) / L, reach)
    return WaveFigures(tail_amplitude=0.5 * float(np.ptp(placed[:, w])) / L,
                      wavelength=figs.wavelength)


def fold_summary(body: Body, deformation: FishDeformation, metrics: Sequence[FrameMetrics]
                 ) -> tuple[list, list]:
    """Where the frames of a fish run fold (``κ w0 >= 1``), and what would avoid it.

    Parameters
    ----------
    body : Body
        The fish.
    deformation : FishDeformation
        Its method.
    metrics : sequence of FrameMetrics
        The measured frames of the cycle (``CycleResult.metrics``): those with folds
        are examined.

    Returns
    -------
    places : list of dict
        ``x_lo``, ``x_hi`` (``x/L``), ``side`` (name), ``part`` (fin, head, body, tail,
        fluke), ``mesh_only`` (only triangles fold, ``κ w0 < 1``), ``crease_only`` (no
        face turned over there), ``prone_crease_deg`` (the sharpest prone angle of its
        new creases, or None), ``kappa_w0``,
        ``vertices``, ``times``; for ``summary.json``.
    lines : list of str
        The terminal lines of :func:`undulate.measure.fold_report.fold_guidance`.
    """
    w = body.bend_axis
    V0 = deformation.V0
    w0 = V0[:, w]
    fins = deformation.fins
    on_fin = fins.mask(len(V0)) if fins is not None else np.zeros(len(V0), dtype=bool)
    xl, part = body_parts(body, V0[:, 0], on_fin)
    found = []
    N0 = None
    for m in metrics:
        kw = deformation.fold_kw(m.t)
        bad = kw >= 1.0
        if m.folds == 0 and not bad.any():
            continue
        if bad.any():
            found.extend(fold_places(xl[bad], np.sign(w0[bad]), np.abs(kw[bad]), w0=w0[bad],
                                     t=m.t, part=part[bad]))
            continue
        # only triangles fold: the place is theirs, told apart by whether a face turned
        # over or only edges creased, and how sharp those edges were prone (METHODS §2.6)
        if N0 is None:
            N0 = face_normals(V0, body.F)
        bad = np.zeros(len(V0), dtype=bool)
        bad[body.F[np.asarray(m.fold_faces, dtype=np.int64)].ravel()] = True
        flipped = np.zeros(len(V0), dtype=bool)
        flipped[body.F[np.asarray(m.flipped_faces, dtype=np.int64)].ravel()] = True
        pairs = np.asarray(m.crease_face_pairs, dtype=np.int64).reshape(-1, 2)
        prone = np.full(len(V0), np.nan)  # at the six corners of each crease's two faces
        np.fmax.at(prone, body.F[pairs].reshape(len(pairs), 6),
                   np.degrees(dihedral_angles(N0, pairs))[:, None])
        found.extend(fold_places(xl[bad], np.sign(w0[bad]), np.abs(kw[bad]), w0=w0[bad],
                                 t=m.t, part=part[bad], flipped=flipped[bad],
                                 prone_crease_deg=prone[bad]))
    places = merge_places(found)
    other = 3 - w
    reach = [float(np.abs(V0[(xl >= p.x_lo) & (xl <= p.x_hi), other]).max()) for p in places]
    came_bent = False if any(n.startswith("midline curvature") for n in body.notes) else None
    mode = (CARRIED if deformation.fins_carried else BENT) if fins is not None and fins.count \
        else None
    lines = fold_guidance(places, w=w, other_reach=reach, came_bent=came_bent, fins=mode,
                          faces=len(body.F))
    table = [{"x_lo": p.x_lo, "x_hi": p.x_hi, "side": side_name(w, p.side), "part": p.part,
              "mesh_only": p.mesh_only, "crease_only": p.crease_only,
              "prone_crease_deg": None if math.isnan(p.prone_crease_deg) else
              p.prone_crease_deg, "kappa_w0": p.kw, "vertices": p.count,
              "times": list(p.times)} for p in places]
    return table, lines
