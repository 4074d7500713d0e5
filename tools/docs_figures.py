"""Regenerate the figures of ``docs/`` from the built-in bodies.

Usage: ``python tools/docs_figures.py [--frames 40]``.  Writes PNGs into
``docs/figures/`` (and the tables they come from into ``docs/figures/data/``).
``--bench FILE.json`` instead draws ``docs/figures/bench.png`` from a saved
``undulate bench --scaling --json FILE.json`` run (the JSON is kept beside it).
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
from pathlib import Path

import numpy as np

from undulate.body.frame import BodyFrame
from undulate.body.landmarks_auto import find_landmarks
from undulate.body.swimmer import bundled_swimmer_dir, read_landmarks, swimmer_body
from undulate.body.trout import trout_body
from undulate.cli import main
from undulate.cycle import run_cycle
from undulate.deform.fish.fish import fish_deformation
from undulate.deform.human.chain import rigid_deformation
from undulate.deform.human.hybrid import hybrid_deformation
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.measure.metrics import measure_pose
from undulate.mesh.repair.load import load_body_mesh
from undulate.motion.wave import trout_wave
from undulate.outputs.figures import curves, sheets
from undulate.outputs.figures.landmarks import plot_landmarks
from undulate.outputs.figures.run_figures import time_steps

DOCS = Path(__file__).resolve().parents[1] / "docs" / "figures"


def joint_closeups(frames: int) -> None:
    """Paper Figs 11/12: the same frame, rigid and skin-stretched, close-ups of hip, knee, ankle."""
    body = swimmer_body()
    rigid, skin = rigid_deformation(body), skin_stretched_deformation(body)
    r = run_cycle(body, rigid, frames=frames)
    worst = max(r.metrics, key=lambda m: m.self_intersections)
    for name, d in (("rigid", rigid), ("skin_stretched", skin)):
        pose = d.pose(worst.t)
        ref = run_cycle(body, d, frames=1, intersections="none").reference
        m = measure_pose(ref, body, pose, frame=worst.frame)
        for joint in ("hip", "knee", "ankle"):
            centre = pose.skeleton[{"hip": 2, "knee": 3, "ankle": 4}[joint]]
            sheets.plot_defects(body, pose, m, DOCS / f"joints_{name}_{joint}.png",
                                view="lateral", zoom_center=centre, zoom_radius=0.12,
                                on_top=True)


def motion_sheets() -> None:
    """Paper Figs 4, 7, 9: motion sheets at the time steps I–IV."""
    trout = trout_body()
    d = fish_deformation(trout, trout_wave())
    marks = time_steps(d, trout)
    sheets.plot_motion_sheet(trout, {k: d.pose(t) for k, t in marks.items()},
                             DOCS / "fish_motion_sheet.png")
    body = swimmer_body()
    for name, dfm in (("rigid", rigid_deformation(body)), ("hybrid", hybrid_deformation(body))):
        marks = time_steps(dfm, body)
        sheets.plot_motion_sheet(body, {k: dfm.pose(t) for k, t in marks.items()},
                                 DOCS / f"human_{name}_motion_sheet.png")
    hybrid = hybrid_deformation(body)
    r = run_cycle(body, hybrid, frames=40, intersections="none")
    curves.plot_error_curves([r], DOCS / "hybrid_errors.png", marks=time_steps(hybrid, body),
                             title="hybrid swimmer: length, volume, surface")


def landmarks_figure() -> None:
    """docs/your-swimmer.md: automatic landmarks (dots) against the bundled ones (crosses)."""
    data = bundled_swimmer_dir()
    frame = BodyFrame.from_axes("-z", "+y")
    V, F = load_body_mesh(data / "female_streamline.stl")
    V = frame.to_body(V)
    pts, _ = read_landmarks(data / "female_streamline.landmarks.json")
    ref = {k: frame.to_body(np.atleast_2d(v)).reshape(np.shape(v)) for k, v in pts.items()}
    plot_landmarks(V, F, find_landmarks(V, F), DOCS / "landmarks_builtin.png",
                   title="Built-in swimmer: landmarks found automatically (dots) "
                         "and the reference (crosses)",
                   reference=ref)


def main_(frames: int) -> None:
    """Write every figure of docs/ from runs of `frames` frames."""
    DOCS.mkdir(parents=True, exist_ok=True)
    (DOCS / "data").mkdir(exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        main(["compare", "--frames", str(frames), "--out", str(tmp / "cmp")])
        main(["n-study", "--frames", str(frames), "--out", str(tmp / "ns")])
        for f in ("fish_errors.png", "human_errors.png", "backbones.png"):
            shutil.copy(tmp / "cmp" / f, DOCS / f)
        shutil.copy(tmp / "ns" / "n_study.png", DOCS / "n_study.png")
        for f in ("tables.md", "comparison.json"):
            shutil.copy(tmp / "cmp" / f, DOCS / "data" / f)
        shutil.copy(tmp / "ns" / "n_study.md", DOCS / "data" / "n_study.md")
    motion_sheets()
    joint_closeups(frames)
    landmarks_figure()


def bench_figure(path: Path) -> None:
    """docs/figures/bench.png (and data/bench.json) from a saved bench JSON."""
    import json

    result = json.loads(Path(path).read_text())
    (DOCS / "data").mkdir(parents=True, exist_ok=True)
    if Path(path).resolve() != (DOCS / "data" / "bench.json").resolve():
        shutil.copy(path, DOCS / "data" / "bench.json")
    curves.plot_bench(result, DOCS / "bench.png")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--frames", type=int, default=40)
    ap.add_argument("--bench", type=Path, default=None,
                    help="draw only the bench figure from this bench JSON")
    a = ap.parse_args()
    if a.bench is not None:
        bench_figure(a.bench)
    else:
        main_(a.frames)
