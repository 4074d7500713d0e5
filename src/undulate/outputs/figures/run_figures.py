"""The figures of one run, written next to its outputs (``--plots``).

One call per run: error curves over the cycle with the time steps I–IV, the
motion sheet at I–IV with the prone body as a shade, an animation of the
cycle, and close-ups of the worst folded or self-intersecting frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.cycle import CycleResult
from undulate.measure.metrics import measure_pose
from undulate.outputs.figures import curves, sheets
from undulate.outputs.figures.render import view_limits
from undulate.vocabulary import DORSAL_VIEW, LATERAL_VIEW

#: View of the animation per body kind: the plane the body bends in.
ANIMATION_VIEW = {"fish": DORSAL_VIEW, "human": LATERAL_VIEW}


def time_steps(deformation, body: Body) -> dict:
    """Times I–IV of the cycle (paper Figs 4 and 7), from the tail or toe tip."""
    tip = body.landmarks["tail"] if body.kind == "fish" else body.landmarks["toe"]
    return curves.characteristic_times(deformation, body, tip=np.asarray(tip, float), samples=120)


def write_run_figures(folder: Path, body: Body, deformation, result: CycleResult,
                      *, animation: bool = True, f_hz: float = 1.0) -> list[Path]:
    """Write the figures of one run into ``folder`` and return their paths.

    Parameters
    ----------
    folder : Path
        Destination (created if missing).
    body : Body
        The prone body.
    deformation : Deformation
        The method that produced ``result``.
    result : CycleResult
        The measured cycle.
    animation : bool
        Also write ``cycle.gif``: the cycle in real time, one rendered frame per
        cycle frame, or fewer when a frame would last under 2 cs
        (:func:`undulate.outputs.figures.sheets.gif_schedule`).
    f_hz : float
        Cycle frequency (Hz), which sets the GIF's pace.

    Returns
    -------
    list of Path
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    marks = time_steps(deformation, body)
    quantities = ("length", "volume", "area")
    out = [curves.plot_error_curves([result], folder / "errors.png", quantities=quantities,
                                    marks=marks, title=f"{body.name}: {result.method}")]
    poses = {k: deformation.pose(t) for k, t in marks.items()}
    out.append(sheets.plot_motion_sheet(body, poses, folder / "motion_sheet.png"))
    if animation and result.metrics:
        phases, delays = sheets.gif_schedule(len(result.metrics), 1.0 / f_hz)
        cycle = (deformation.pose(float(t)) for t in phases)
        lim = _limits(body, [p.V for p in poses.values()], ANIMATION_VIEW[body.kind])
        out.append(sheets.write_animation(body, cycle, folder / "cycle.gif",
                                          view=ANIMATION_VIEW[body.kind], limits=lim,
                                          delays=delays))
    worst = max(result.metrics, key=lambda m: m.folds + max(m.self_intersections_added, 0),
                default=None)
    if worst is not None and worst.folds + max(worst.self_intersections_added, 0) > 0:
        pose = deformation.pose(worst.t)
        m = measure_pose(result.reference, body, pose, frame=worst.frame)
        faces = np.union1d(m.fold_faces, m.added_faces)
        centre = pose.V[body.F[faces]].reshape(-1, 3).mean(axis=0)
        radius = 0.15 * float(np.ptp(body.V[:, 0]))
        view = ANIMATION_VIEW[body.kind]
        out.append(sheets.plot_defects(body, pose, m, folder / "defects.png", view=view,
                                       zoom_center=centre, zoom_radius=radius, on_top=True))
    return out


def _limits(body: Body, Vs, view: str):
    return view_limits([body.V, *Vs], view)
