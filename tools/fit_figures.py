"""Figures and figures' numbers of docs/fitting.md: the kick and the wave fitted to data.

    .venv/bin/python tools/fit_figures.py [--lamprey LAMPREY.csv] [--out docs/figures]

- Synthetic markers from the built-in kick (METHODS §6.3) with a second harmonic of
  30 % of the first on every joint and the heave, 1 mm noise, 2 % of the samples
  missing: the fit against the truth (RMS degrees per joint; the rigid chain's
  vertices over 40 frames, max distance in metres).
- Synthetic midlines of the length-corrected trout (M1), (M3) with 0.5 mm noise:
  recovered a, b, c and the tabulated wave's error on the backbone.
- With ``--lamprey``: the published sea-lamprey midlines of the fishmechr package
  (CC BY 4.0; converted to ``t,node,x,y`` in mm, see docs/fitting.md), fitted on its
  steady last 0.8 s.

Writes ``fit_*.png`` and ``data/fit_*.json`` under ``--out``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from undulate.body.swimmer import swimmer_body
from undulate.deform.backbone import ArcLengthMap
from undulate.deform.human.chain import prone_pivots, rigid_deformation
from undulate.motion.fit_kick import JOINTS, Markers, fit_kick, kick_fit_curves
from undulate.motion.fit_wave import fit_wave, wave_fit_curves
from undulate.motion.kick import DolphinKick
from undulate.motion.midlines import Midlines, read_midlines
from undulate.motion.wave import trout_wave
from undulate.outputs.figures.fits import plot_kick_fit, plot_wave_fit


def true_kick(second: float = 0.3) -> DolphinKick:
    """The built-in kick with a second harmonic ``second`` times the first, 40 deg on."""
    d = DolphinKick()
    kw = {n: (getattr(d, n)[0], [getattr(d, n)[1], second * getattr(d, n)[1]],
              [getattr(d, n)[2], getattr(d, n)[2] + 40.0]) for n in JOINTS}
    return DolphinKick(heave_amplitude=[d.heave_amplitude, second * d.heave_amplitude],
                       heave_phase=[0.0, 70.0], **kw)


def kick_markers(kick, prone, *, fps=100.0, seconds=2.0, noise=1e-3, seed=3) -> Markers:
    """Markers of the chain's pivots, swimming towards lab +x at 1.2 m/s, 1.5 m deep."""
    tau = np.arange(int(seconds * fps)) / fps
    rng = np.random.default_rng(seed)
    P = np.empty((tau.size, 6, 2))
    for k, tt in enumerate(tau):
        pv = kick.pivots(kick.frequency * tt, prone)
        P[k, :, 0] = -pv[:, 0] + 1.2 * tt
        P[k, :, 1] = pv[:, 2] - 1.5
    P += noise * rng.standard_normal(P.shape)
    P[rng.random(P.shape[:2]) < 0.02] = np.nan
    return Markers(t=tau, P=P, source="synthetic markers")


def kick_figures(out: Path) -> dict:
    """Fit the synthetic kick; plot; errors against the truth."""
    body = swimmer_body()
    prone = prone_pivots(body)
    true = true_kick()
    fit = fit_kick(kick_markers(true, prone), prone=prone)
    plot_kick_fit(kick_fit_curves(fit), out / "fit_kick_synthetic.png")
    t = np.linspace(0, 1, 1000, endpoint=False)
    res = {"report": fit.report()}
    for n in JOINTS:
        e = np.degrees(fit.kick.series(n)(t) - true.series(n)(t))
        res[f"{n}_rms_error_deg"] = float(np.sqrt(np.mean(e**2)))
    res["heave_rms_error_m"] = float(np.sqrt(np.mean((fit.kick.heave(t) - true.heave(t)) ** 2)))
    a, b = rigid_deformation(body, true), rigid_deformation(body, fit.kick)
    res["rigid_max_vertex_distance_m"] = float(max(
        np.linalg.norm(a.pose(tt).V - b.pose(tt).V, axis=1).max() for tt in np.arange(40) / 40))
    return res


def trout_midlines(*, nodes=21, frames=200, fps=50.0, noise=0.5e-3, seed=1) -> Midlines:
    """Midlines of the length-corrected trout swimming at 0.3 m/s along a 0.4 rad heading."""
    w = trout_wave()
    L, xf = 0.40, 0.083
    s = np.linspace(-xf, L - xf, nodes)
    tau = np.arange(frames) / fps
    rng = np.random.default_rng(seed)
    c, sn = math.cos(0.4), math.sin(0.4)
    xy = np.empty((frames, nodes, 2))
    for k, tt in enumerate(tau):
        t = (2.0 * tt) % 1.0
        Xt = ArcLengthMap.build(w.derivative(1), t, -xf, L - xf, tol=1e-12)(s)
        P = np.stack([Xt - 0.3 * tt, w.f(Xt, t)], axis=1)
        xy[k] = P @ np.array([[c, sn], [-sn, c]])
    xy += noise * rng.standard_normal(xy.shape)
    return Midlines(t=tau, nodes=np.arange(1, nodes + 1), xy=xy, source="synthetic midlines")


def wave_figures(out: Path) -> dict:
    """Fit the synthetic trout midlines; plot; the tabulated wave's error on the backbone."""
    fit = fit_wave(trout_midlines(), fix_fraction=None)  # as `fit wave`: the least sway
    plot_wave_fit(wave_fit_curves(fit), out / "fit_wave_trout.png")
    w = trout_wave()
    s = np.linspace(-0.083, 0.317, 201)
    err = []
    for t in np.arange(40) / 40:
        Xt = ArcLengthMap.build(w.derivative(1), t, -0.083, 0.317, tol=1e-12)(s)
        err.append(fit.tabulated.f(Xt, t) - w.f(Xt, t))
    err = np.array(err)
    return {"report": fit.report(), "warnings": list(fit.warnings),
            "tabulated_backbone_rms_error_m": float(np.sqrt(np.mean(err**2))),
            "tabulated_backbone_max_error_m": float(np.abs(err).max())}


def lamprey_figures(path: Path, out: Path) -> dict:
    """Fit the lamprey midlines on their steady stretch from 0.8 s; plot."""
    m = read_midlines(path, unit=1e-3)
    keep = m.t >= 0.8
    fit = fit_wave(Midlines(t=m.t[keep], nodes=m.nodes, xy=m.xy[keep], source=str(path)),
                   fix_fraction=None)
    plot_wave_fit(wave_fit_curves(fit), out / "fit_wave_lamprey.png")
    return {"report": fit.report(), "window_s": [float(m.t[keep][0]), float(m.t[keep][-1])]}


def main(argv=None) -> int:
    """Write the figures and their numbers."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path,
                    default=Path(__file__).resolve().parents[1] / "docs" / "figures")
    ap.add_argument("--lamprey", type=Path, default=None)
    a = ap.parse_args(argv)
    (a.out / "data").mkdir(parents=True, exist_ok=True)
    for name, res in (("kick", kick_figures(a.out)), ("wave", wave_figures(a.out))):
        (a.out / "data" / f"fit_{name}_synthetic.json").write_text(json.dumps(res, indent=1) + "\n")
        print(name, json.dumps(res, indent=1))
    if a.lamprey is not None:
        res = lamprey_figures(a.lamprey, a.out)
        (a.out / "data" / "fit_wave_lamprey.json").write_text(json.dumps(res, indent=1) + "\n")
        print("lamprey", json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
