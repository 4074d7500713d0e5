"""The MakeHuman base body and its rig's joint centres, as ``tests/data/makehuman`` holds them.

MakeHuman's base mesh (``makehuman/data/3dobjs/base.obj`` of makehumancommunity/makehuman,
released as CC0 1.0) is a standing adult in an A-pose, in decimetres, ``+y`` up, facing
``+z``.  Besides the skin (the group ``body``, quads) it holds helper geometry: a small
cube at every joint of the default skeleton (``data/rigs/default.mhskel``, CC0), whose
``joints`` table names, for each bone's head, the eight vertices of its cube.  The joint
centre is the mean of those eight vertices: the skeleton the model's makers placed, made
without any of undulate's rules, so a reference for the landmarks that nobody here placed.

This script keeps the skin (each quad split into two triangles along its first diagonal),
drops the vertices no skin face uses, scales to metres and writes

- ``standing.npz``: ``V`` (n, 3) float32 in metres in the file's axes, ``F`` (m, 3) int32;
- ``joints.json``: the joint centres of the six landmarks (``[left, right]``, the body's
  left at ``+x`` in the file), the bone each is the head of, and the source.

With a fourth argument it also writes the skin as a binary STL there (metres, the
file's axes), the mesh ``undulate pose`` is given in docs/your-swimmer.md.

Usage::

    python tools/makehuman_body.py BASE.obj DEFAULT.mhskel OUT_DIR [STANDING.stl]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from undulate.mesh.io.stl import write_stl

#: Landmark → the bone of the default skeleton whose head is that joint.
BONES = {"shoulders": "upperarm01", "elbows": "lowerarm01", "wrists": "wrist",
         "hips": "upperleg01", "knees": "lowerleg01", "ankles": "foot"}
#: The file's unit, metres (MakeHuman models in decimetres).
UNIT = 0.1


def read_obj(path: Path) -> tuple[np.ndarray, dict[str, list[list[int]]]]:
    """Vertices and the faces of each group (0-based indices, polygons as given)."""
    V, groups, group = [], {}, None
    for line in path.read_text().splitlines():
        if line.startswith("v "):
            V.append([float(t) for t in line.split()[1:4]])
        elif line.startswith("g "):
            group = line.split()[1]
        elif line.startswith("f "):
            groups.setdefault(group, []).append([int(t.split("/")[0]) - 1
                                                 for t in line.split()[1:]])
    return np.array(V), groups


def triangles(polygons: list[list[int]]) -> np.ndarray:
    """Each polygon split into a fan from its first corner."""
    return np.array([[p[0], p[k], p[k + 1]] for p in polygons for k in range(1, len(p) - 1)])


def main(argv=None) -> int:
    """Write ``standing.npz`` and ``joints.json`` into the output folder."""
    args = [Path(a) for a in (argv or sys.argv[1:])]
    obj, skel, out = args[:3]
    V, groups = read_obj(obj)
    F = triangles(groups["body"])
    used, F = np.unique(F, return_inverse=True)
    F = F.reshape(-1, 3)
    joints_table = json.loads(skel.read_text())["joints"]
    joints = {}
    for name, bone in BONES.items():
        pair = [V[joints_table[f"{bone}.{side}____head"]].mean(axis=0) * UNIT for side in "LR"]
        joints[name] = np.round(pair, 6).tolist()
    out.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(out / "standing.npz", V=(V[used] * UNIT).astype(np.float32),
                        F=F.astype(np.int32))
    (out / "joints.json").write_text(json.dumps({
        "source": ("makehumancommunity/makehuman: makehuman/data/3dobjs/base.obj (the group "
                   "'body') and makehuman/data/rigs/default.mhskel, both CC0 1.0"),
        "frame": "the file's axes: +y up (head), +z the front, +x the body's left; metres",
        "how": ("each joint centre is the mean of the eight vertices of its helper cube, "
                "those the default skeleton's 'joints' table names for the bone's head"),
        "bones": BONES,
        "joints": joints,
    }, indent=1) + "\n")
    if len(args) > 3:
        write_stl(args[3], V[used] * UNIT, F)
    print(f"{len(V[used])} vertices, {len(F)} triangles -> {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
