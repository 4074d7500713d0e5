"""tools/makehuman_body.py: the skin and the rig's joint centres of a MakeHuman-style OBJ."""

import json

import numpy as np

from conftest import load_tool


def test_the_skin_is_kept_in_metres_and_each_joint_is_its_cubes_mean(tmp_path):
    tool = load_tool("makehuman_body")
    cube = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], float)
    quads = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    helper = cube * 0.1 + 5.0                     # a joint cube, vertices 8..15, no skin face
    lines = [f"v {x} {y} {z}" for x, y, z in np.vstack([cube, helper])]
    lines += ["g body"] + ["f " + " ".join(f"{i + 1}/1" for i in q) for q in quads]
    lines += ["g joint-x"] + ["f " + " ".join(str(i + 9) for i in q) for q in quads]
    (tmp_path / "base.obj").write_text("\n".join(lines) + "\n")
    joints = {f"{b}.{s}____head": list(range(8, 16)) for b in tool.BONES.values() for s in "LR"}
    (tmp_path / "rig.mhskel").write_text(json.dumps({"joints": joints}))
    out = tmp_path / "out"
    assert tool.main([str(tmp_path / "base.obj"), str(tmp_path / "rig.mhskel"), str(out),
                      str(tmp_path / "skin.stl")]) == 0
    with np.load(out / "standing.npz") as z:
        V, F = z["V"], z["F"]
    assert V.shape == (8, 3) and F.shape == (12, 3)          # the helper's vertices dropped
    assert np.allclose(V, cube * tool.UNIT)                  # decimetres to metres
    j = json.loads((out / "joints.json").read_text())["joints"]
    assert set(j) == set(tool.BONES)
    assert np.allclose(j["hips"], [(5.05 * tool.UNIT,) * 3] * 2)
    assert (tmp_path / "skin.stl").stat().st_size == 84 + 50 * 12
