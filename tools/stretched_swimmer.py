"""Make a second streamline body with known landmarks: the built-in swimmer re-proportioned.

The body-frame ``x`` of the built-in swimmer is mapped piecewise linearly between its
reference joint levels (each segment lengthened or shortened by its own factor, so
the map is monotone and the surface stays closed, one piece and free of
self-intersections), and ``y`` and ``z`` are scaled uniformly.  Such a map takes every
cut ``x = c`` to a cut and every cut's centroid to the new cut's centroid, so the
mapped reference landmarks are the exact landmarks of the new body.

Usage: ``python tools/stretched_swimmer.py OUT_DIR`` writes ``stretched_swimmer.stl``
(metres, the built-in swimmer's axes) and ``stretched_swimmer.truth.landmarks.json``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from undulate.body.frame import BodyFrame
from undulate.body.swimmer import bundled_swimmer_dir, read_landmarks
from undulate.mesh.io.stl import write_stl
from undulate.mesh.repair.load import load_body_mesh

#: Body-frame ``x`` of the knots: beyond the fingertips, wrist, elbow, shoulder, hip,
#: knee, ankle (reference landmarks), beyond the toe tips; metres.
KNOTS = np.array([-2.1, -1.8925, -1.683, -1.4251, -0.8855, -0.4959, -0.0758, 0.2])
#: Length factor of each segment: hand, forearm, upper arm, trunk, thigh, shank, foot.
SEGMENT_SCALE = np.array([1.0, 0.92, 1.05, 1.06, 1.04, 1.12, 1.0])
#: Factors of the width (``y``) and depth (``z``).
WIDTH, DEPTH = 1.06, 0.95


def stretch(P: np.ndarray) -> np.ndarray:
    """Map body-frame points (..., 3) of the built-in swimmer onto the stretched body."""
    new = np.concatenate([[KNOTS[0]], KNOTS[0] + np.cumsum(np.diff(KNOTS) * SEGMENT_SCALE)])
    P = np.array(P, float)
    P[..., 0] = np.interp(P[..., 0], KNOTS, new)
    P[..., 1] *= WIDTH
    P[..., 2] *= DEPTH
    return P


def main(argv=None) -> int:
    """Write the stretched swimmer and its true landmarks into the folder given."""
    args = sys.argv[1:] if argv is None else argv
    if len(args) != 1:
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    out = Path(args[0])
    out.mkdir(parents=True, exist_ok=True)
    data = bundled_swimmer_dir()
    frame = BodyFrame.from_axes("-z", "+y")
    V, F = load_body_mesh(data / "female_streamline.stl")
    W = frame.to_input(stretch(frame.to_body(V)))
    write_stl(out / "stretched_swimmer.stl", W, F, header="stretched built-in swimmer")
    pts, _ = read_landmarks(data / "female_streamline.landmarks.json")
    truth = {k: np.round(frame.to_input(stretch(frame.to_body(np.atleast_2d(v)))), 6)
             .reshape(np.shape(v)).tolist() for k, v in pts.items()}
    table = {"mesh": "stretched_swimmer.stl", "unit": "m", "axial": "-z", "dorsal": "+y",
             "landmarks": truth,
             "notes": "The built-in swimmer's reference landmarks mapped with the body "
                      "(tools/stretched_swimmer.py)."}
    (out / "stretched_swimmer.truth.landmarks.json").write_text(json.dumps(table, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
