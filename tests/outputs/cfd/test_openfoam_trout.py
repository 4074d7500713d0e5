"""End to end with a real OpenFOAM (v1912): ``undulate foam`` moves a snappyHexMesh trout case.

A coarse built-in trout (about 4000 triangles) is meshed with blockMesh and
snappyHexMesh; ``undulate foam`` writes the length-corrected fish's boundary
data for the first frames of a cycle; ``moveMesh`` moves the mesh and the body
patch points it writes must be undulate's own ``map_points`` of the patch
points.  Two undulate STL frames, one clean and one folded, are also given to
``surfaceCheck -checkSelfIntersection``, whose verdict must agree with
undulate's count of self-intersections.  Skipped without OpenFOAM.
"""

from __future__ import annotations

import time

import numpy as np
import pytest
from foam_case import requires_openfoam, run_foam, self_intersecting, snappy_case

from undulate.outputs.cfd import foam, foam_read

pytestmark = requires_openfoam

LENGTH = 0.40
TRIANGLES = 4000
FRAMES = 20  # t = k / 20; the test writes t = 0, 0.05, 0.1 at 1 Hz
TIMES = 3

def _undulate_foam(argv: list[str]) -> int:
    from undulate import cli

    return cli.main(["foam", *argv])


@pytest.fixture(scope="module")
def trout():
    from undulate.body.trout import trout_body

    return trout_body(length=LENGTH, triangles=TRIANGLES)


@pytest.fixture(scope="module")
def moved_case(tmp_path_factory, trout):
    from undulate.mesh.io.stl import write_stl

    start = time.perf_counter()
    root = tmp_path_factory.mktemp("trout")
    case = snappy_case(root / "case", "trout",
                       lambda p: write_stl(p, trout.V, trout.F, binary=False),
                       times=[k / FRAMES for k in range(TIMES)],
                       box=((-0.08, -0.16, -0.1), (0.52, 0.16, 0.1)), cells=(24, 13, 8),
                       inside=(0.4613, 0.1319, 0.0871))
    cfg = root / "trout.toml"
    cfg.write_text(f'[body]\nkind = "fish"\ntriangles = {TRIANGLES}\nlength = {LENGTH}\n'
                   '[method]\nname = "length-corrected"\n')
    assert _undulate_foam(["--case", str(case), "--patch", "trout", "--config", str(cfg),
                           "--frames", str(FRAMES), "--times", str(TIMES), "--f-hz", "1",
                           "--overwrite"]) == 0
    run_foam(["moveMesh"], case)
    seconds = time.perf_counter() - start
    print(f"trout case: mesh, undulate foam and moveMesh in {seconds:.1f} s")
    return case


def test_move_mesh_follows_undulates_map(moved_case, trout):
    from undulate.deform.fish.fish import fish_deformation

    d = fish_deformation(trout, method="length-corrected")
    labels, P0 = foam_read.read_patch_points(moved_case, "trout")
    assert len(P0) > 500
    # Snapped points lie near the trout surface (within a level-2 cell).
    assert np.abs(P0[:, 1]).max() < 0.03 and P0[:, 0].min() > -0.01
    worst = 0.0
    for k in range(1, TIMES):
        t = k / FRAMES
        assert (moved_case / foam.time_name(t) / "polyMesh" / "points").is_file()
        labels_t, P = foam_read.read_patch_points(moved_case, "trout", time=t)
        np.testing.assert_array_equal(labels_t, labels)
        worst = max(worst, np.abs(P - d.map_points(P0, t)).max())
        assert np.abs(P - P0).max() > 0.01  # the tail did swing
        _, outer = foam_read.read_patch_points(moved_case, "outer", time=t)
        np.testing.assert_array_equal(outer, foam_read.read_patch_points(moved_case, "outer")[1])
    print(f"moved patch points vs map_points: max error {worst:.3g} m")
    assert worst < 1e-6 * LENGTH



def test_surface_check_agrees_with_undulate_on_frames(tmp_path, trout):
    from undulate.deform.fish.fish import fish_deformation
    from undulate.mesh.integrity import self_intersections
    from undulate.motion.wave import trout_wave
    from undulate.outputs.frames.stl_frame import write_stl_frame

    clean = fish_deformation(trout, method="length-corrected")
    folded = fish_deformation(trout, trout_wave(b=0.6, c=30.0), method="simple",
                              skeleton_points=2001)
    verdicts = {}
    for k, d in enumerate((clean, folded)):
        V = d.pose(0.25).V
        path = write_stl_frame(tmp_path, k, 2, trout, V)
        n_si, _ = self_intersections(V, trout.F)
        report = run_foam(["surfaceCheck", "-checkSelfIntersection", path.name], tmp_path)
        verdicts[d.name] = (n_si > 0, self_intersecting(report))
    assert verdicts == {"length-corrected": (False, False), "simple": (True, True)}
