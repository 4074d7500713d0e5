"""Carry reference landmarks placed on one pose of a body to a later pose of the same mesh.

The references of ``tests/data/landmark_refs`` for the posed SMPL and VTK bodies were
placed by eye on the bodies an earlier ``undulate pose`` made. A later pose moves the
same vertices (the same faces in the same order), so a reference is carried with the
skin around it rather than placed again:

- a joint centre ``p`` (inside a limb) moves by the rigid motion that best maps the
  vertices around it, those within ``SPHERE`` times its distance to the nearest vertex,
  from the earlier pose to the later one (least squares, the Kabsch rotation); the RMS
  residual of that fit is how far the skin there moved other than rigidly;
- the fingertips and toes are placed again by their definition, the extreme vertex of
  each side along the axis (the turned hands put another vertex first); the head's top
  moves with its vertex.

Usage::

    python tools/carry_landmark_refs.py REF.json EARLIER.stl LATER.stl AXIAL DORSAL OUT.json

``AXIAL``/``DORSAL`` give the body frame of both meshes (as ``mesh.axial``/``mesh.dorsal``);
the reference is in that body frame.  Prints one line per landmark (the distance moved
and the fit's residual, cm) and writes ``OUT.json``: the file as it was, with
``landmarks`` carried and the placed ones kept under ``landmarks_as_placed``.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import trimesh

from undulate.body.frame import BodyFrame

#: The skin a joint centre moves with: vertices within this many times its distance to
#: the nearest vertex (about the limb's radius).
SPHERE = 1.15
#: ... and at least this many vertices (the nearest), so that the fit is determined.
NEAREST = 30
#: Landmarks that are the extreme vertex of each side: -1 the least x, +1 the largest.
EXTREME = {"fingertips": -1, "toes": +1}
#: Landmarks placed on a vertex, which they move with.
VERTEX = ("head_top",)


def read_surface(path: Path, axial: str, dorsal: str) -> tuple[np.ndarray, np.ndarray]:
    """Vertices in the body frame (metres) and faces of an STL, vertices merged."""
    mesh = trimesh.load(path, process=True)
    return BodyFrame.from_axes(axial, dorsal).to_body(np.asarray(mesh.vertices)), \
        np.asarray(mesh.faces)


def rigid_fit(A: np.ndarray, B: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """Rotation ``R`` and translation ``t`` minimising ``|A R^T + t - B|``, and its RMS.

    Kabsch: with the centred sets ``A0``, ``B0`` and ``H = A0^T B0 = U S W^T``,
    ``R = W diag(1, 1, det(W U^T)) U^T`` and ``t = mean(B) - R mean(A)``.
    """
    ca, cb = A.mean(axis=0), B.mean(axis=0)
    U, _, Wt = np.linalg.svd((A - ca).T @ (B - cb))
    d = np.sign(np.linalg.det(Wt.T @ U.T))
    R = Wt.T @ np.diag([1.0, 1.0, d]) @ U.T
    t = cb - R @ ca
    rms = float(np.sqrt(np.mean(np.sum((A @ R.T + t - B) ** 2, axis=1))))
    return R, t, rms


def extreme_vertex(V: np.ndarray, side: float, sign: int) -> np.ndarray:
    """The vertex of one side furthest along ``sign * x``.

    ``side`` is the sign of ``y`` from the vertices' median ``y`` (-1 the left).
    """
    own = np.flatnonzero(np.sign(V[:, 1] - np.median(V[:, 1])) == side)
    return V[own[np.argmax(sign * V[own, 0])]]


def carry_point(p: np.ndarray, V0: np.ndarray, V1: np.ndarray, vertex: bool
                ) -> tuple[np.ndarray, float]:
    """The point ``p`` of the earlier pose ``V0`` on the later pose ``V1``, and the residual."""
    dist = np.linalg.norm(V0 - p, axis=1)
    if vertex:
        return V1[int(np.argmin(dist))], 0.0
    near = (dist <= SPHERE * dist.min()) | (dist <= np.partition(dist, NEAREST)[NEAREST])
    R, t, rms = rigid_fit(V0[near], V1[near])
    return R @ p + t, rms


def carry(ref: dict, V0: np.ndarray, V1: np.ndarray) -> tuple[dict, dict]:
    """Every landmark of ``ref["landmarks"]`` carried; the residuals (m) per landmark."""
    out, residual = {}, {}
    for name, value in ref["landmarks"].items():
        P = np.atleast_2d(np.asarray(value, float))
        if name in EXTREME:
            sides = np.sign(P[:, 1] - np.median(V0[:, 1]))
            moved = [(extreme_vertex(V1, side, EXTREME[name]), 0.0) for side in sides]
        else:
            moved = [carry_point(p, V0, V1, name in VERTEX) for p in P]
        Q = np.array([m[0] for m in moved])
        residual[name] = [m[1] for m in moved]
        out[name] = np.round(Q, 5).tolist() if P.shape[0] > 1 else np.round(Q[0], 5).tolist()
    return out, residual


def main(argv=None) -> int:
    """Carry the reference file and print what moved."""
    ref_path, old, new, axial, dorsal, out_path = (argv or sys.argv[1:])
    V0, F0 = read_surface(Path(old), axial, dorsal)
    V1, F1 = read_surface(Path(new), axial, dorsal)
    if V0.shape != V1.shape or not np.array_equal(F0, F1):
        raise SystemExit(f"{new}: not the same mesh as {old} (faces or vertices differ)")
    ref = json.loads(Path(ref_path).read_text())
    carried, residual = carry(ref, V0, V1)
    for name, value in carried.items():
        moved = np.linalg.norm(np.atleast_2d(value) - np.atleast_2d(ref["landmarks"][name]),
                               axis=1)
        print(f"{name:11s} moved {' '.join(f'{100 * m:5.2f}' for m in moved)} cm, "
              f"fit residual {' '.join(f'{100 * r:5.2f}' for r in residual[name])} cm")
    ref["landmarks_as_placed"] = ref["landmarks"]
    ref["landmarks"] = carried
    ref["carried"] = {
        "how": ("Placed by eye on the earlier pose (landmarks_as_placed), carried to the later "
                f"one by tools/carry_landmark_refs.py: a joint centre by the least-squares rigid "
                f"motion of the earlier pose's vertices within {SPHERE} times its distance to "
                f"the nearest vertex (at least the {NEAREST} nearest), the fingertips and toes "
                "placed again as the extreme vertex of each side along the axis, the head's "
                "top with its vertex."),
        "residual_m": {k: np.round(v, 5).tolist() for k, v in residual.items()},
    }
    Path(out_path).write_text(json.dumps(ref, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
