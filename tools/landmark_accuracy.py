"""Distances (cm) of the automatic landmarks from the reference ones, for docs/your-swimmer.md.

Two bodies with known landmarks: the built-in swimmer (its bundled reference) and the
re-proportioned swimmer of ``tools/stretched_swimmer.py`` (the reference mapped with
the body); each with the elbow and knee put by the area/back profile (default) and by
segment proportions.  Usage: ``python tools/landmark_accuracy.py``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from undulate.body.frame import BodyFrame
from undulate.body.landmarks_auto import PAIRS, SINGLES, find_landmarks
from undulate.body.swimmer import bundled_swimmer_dir, read_landmarks
from undulate.mesh.repair.load import load_body_mesh

HERE = Path(__file__).resolve().parent


def _stretch():
    spec = importlib.util.spec_from_file_location("stretched_swimmer",
                                                  HERE / "stretched_swimmer.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod.stretch


def main() -> int:
    """Print the markdown table of distances."""
    data = bundled_swimmer_dir()
    frame = BodyFrame.from_axes("-z", "+y")
    V, F = load_body_mesh(data / "female_streamline.stl")
    V = frame.to_body(V)
    pts, _ = read_landmarks(data / "female_streamline.landmarks.json")
    ref = {k: frame.to_body(np.atleast_2d(v)) for k, v in pts.items()}
    stretch = _stretch()
    cases = {"built-in": (V, ref), "stretched": (stretch(V), {k: stretch(v) for k, v in
                                                               ref.items()})}
    cols, rows = [], {}
    for body, (W, truth) in cases.items():
        for how in ("profile", "proportion"):
            got = find_landmarks(W, F, elbow=how, knee=how)
            cols.append(f"{body}, {how}")
            for k in PAIRS + SINGLES:
                d = 100 * np.linalg.norm(np.atleast_2d(got[k]) - truth[k], axis=1).max()
                rows.setdefault(k, []).append(d)
    print("| landmark | " + " | ".join(cols) + " |")
    print("|---|" + "---:|" * len(cols))
    for k, ds in rows.items():
        print(f"| `{k}` | " + " | ".join(f"{d:.1f}" for d in ds) + " |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
