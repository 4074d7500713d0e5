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

import argparse
import os
import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from undulate.outputs import foam

pytestmark = pytest.mark.skipif(
    shutil.which("moveMesh") is None or shutil.which("snappyHexMesh") is None,
    reason="OpenFOAM (moveMesh, snappyHexMesh) not on PATH; install it with .ci/openfoam.sh",
)

LENGTH = 0.40
TRIANGLES = 4000
FRAMES = 20  # t = k / 20; the test writes t = 0, 0.05, 0.1 at 1 Hz
TIMES = 3

HEADER = """FoamFile
{{
    version 2.0;
    format ascii;
    class dictionary;
    object {obj};
}}
"""

BLOCK_MESH = """
scale 1;
vertices
(
    (-0.08 -0.16 -0.1) (0.52 -0.16 -0.1) (0.52 0.16 -0.1) (-0.08 0.16 -0.1)
    (-0.08 -0.16 0.1) (0.52 -0.16 0.1) (0.52 0.16 0.1) (-0.08 0.16 0.1)
);
blocks ( hex (0 1 2 3 4 5 6 7) (24 13 8) simpleGrading (1 1 1) );
boundary
(
    outer
    {
        type patch;
        faces ( (0 3 2 1) (4 5 6 7) (0 1 5 4) (2 3 7 6) (0 4 7 3) (1 2 6 5) );
    }
);
"""

SNAPPY = """
#includeEtc "caseDicts/mesh/generation/snappyHexMeshDict.cfg"
castellatedMesh true;
snap true;
addLayers false;
geometry
{
    trout.stl { type triSurfaceMesh; name trout; }
}
castellatedMeshControls
{
    refinementSurfaces { trout { level (2 2); patchInfo { type wall; } } }
    refinementRegions { }
    locationInMesh (0.4613 0.1319 0.0871);
}
snapControls { }
addLayersControls { layers { } }
meshQualityControls { }
"""

MESH_QUALITY = """
#includeEtc "caseDicts/mesh/generation/meshQualityDict.cfg"
"""


def _foam_env(case: Path) -> dict[str, str]:
    env = dict(os.environ)
    env["PWD"] = str(case)
    if "WM_PROJECT_DIR" not in env and Path("/usr/share/openfoam/etc/controlDict").is_file():
        env["WM_PROJECT_DIR"] = "/usr/share/openfoam"
    env.setdefault("FOAM_SIGFPE", "true")
    return env


def _run(args: list[str], case: Path) -> str:
    proc = subprocess.run(args, cwd=case, env=_foam_env(case), capture_output=True, text=True,
                          timeout=120)
    if proc.returncode != 0 or "FOAM FATAL" in proc.stdout + proc.stderr:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n"
                             f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc.stdout


def _undulate_foam(argv: list[str]) -> int:
    from undulate import cli
    from undulate.commands import foam as foam_command

    parser = cli.build_parser()
    commands = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    if "foam" in commands.choices:
        return cli.main(["foam", *argv])
    sub = argparse.ArgumentParser(prog="undulate foam")
    foam_command.add_args(sub)
    return foam_command.run(sub.parse_args(argv))


@pytest.fixture(scope="module")
def trout():
    from undulate.body.trout import trout_body

    return trout_body(length=LENGTH, triangles=TRIANGLES)


@pytest.fixture(scope="module")
def moved_case(tmp_path_factory, trout):
    from undulate.mesh.stl import write_stl

    start = time.perf_counter()
    root = tmp_path_factory.mktemp("trout")
    case = root / "case"
    (case / "system").mkdir(parents=True)
    (case / "constant" / "triSurface").mkdir(parents=True)
    write_stl(case / "constant" / "triSurface" / "trout.stl", trout.V, trout.F, binary=False)
    # The system files of the mesh-motion template (controlDict for the three times).
    foam.write_case_template(case, "trout", times=[k / FRAMES for k in range(TIMES)])
    for name, text in (("blockMeshDict", BLOCK_MESH), ("snappyHexMeshDict", SNAPPY),
                       ("meshQualityDict", MESH_QUALITY)):
        (case / "system" / name).write_text(HEADER.format(obj=name) + text)
    _run(["blockMesh"], case)
    _run(["snappyHexMesh", "-overwrite"], case)
    cfg = root / "trout.toml"
    cfg.write_text(f'[body]\nkind = "fish"\ntriangles = {TRIANGLES}\nlength = {LENGTH}\n'
                   '[method]\nname = "length-corrected"\n')
    assert _undulate_foam(["--case", str(case), "--patch", "trout", "--config", str(cfg),
                           "--frames", str(FRAMES), "--times", str(TIMES), "--f-hz", "1",
                           "--overwrite"]) == 0
    _run(["moveMesh"], case)
    seconds = time.perf_counter() - start
    print(f"trout case: mesh, undulate foam and moveMesh in {seconds:.1f} s")
    return case


def test_move_mesh_follows_undulates_map(moved_case, trout):
    from undulate.deform.fish import fish_deformation

    d = fish_deformation(trout, method="length-corrected")
    labels, P0 = foam.read_patch_points(moved_case, "trout")
    assert len(P0) > 500
    # Snapped points lie near the trout surface (within a level-2 cell).
    assert np.abs(P0[:, 1]).max() < 0.03 and P0[:, 0].min() > -0.01
    worst = 0.0
    for k in range(1, TIMES):
        t = k / FRAMES
        assert (moved_case / foam.time_name(t) / "polyMesh" / "points").is_file()
        labels_t, P = foam.read_patch_points(moved_case, "trout", time=t)
        np.testing.assert_array_equal(labels_t, labels)
        worst = max(worst, np.abs(P - d.map_points(P0, t)).max())
        assert np.abs(P - P0).max() > 0.01  # the tail did swing
        _, outer = foam.read_patch_points(moved_case, "outer", time=t)
        np.testing.assert_array_equal(outer, foam.read_patch_points(moved_case, "outer")[1])
    print(f"moved patch points vs map_points: max error {worst:.3g} m")
    assert worst < 1e-6 * LENGTH


def _verdict(report: str) -> bool:
    if re.search(r"Surface is not self-intersecting", report):
        return False
    if re.search(r"Surface is self-intersecting", report):
        return True
    raise AssertionError(f"surfaceCheck printed no self-intersection verdict:\n{report[-2000:]}")


def test_surface_check_agrees_with_undulate_on_frames(tmp_path, trout):
    from undulate.deform.fish import fish_deformation
    from undulate.mesh.integrity import self_intersections
    from undulate.motion import trout_wave
    from undulate.outputs.frames import write_stl_frame

    clean = fish_deformation(trout, method="length-corrected")
    folded = fish_deformation(trout, trout_wave(b=0.6, c=30.0), method="simple",
                              skeleton_points=2001)
    verdicts = {}
    for k, d in enumerate((clean, folded)):
        V = d.pose(0.25).V
        path = write_stl_frame(tmp_path, k, 2, trout, V)
        n_si, _ = self_intersections(V, trout.F)
        verdicts[d.name] = (n_si > 0,
                            _verdict(_run(["surfaceCheck", "-checkSelfIntersection", path.name],
                                          tmp_path)))
    assert verdicts == {"length-corrected": (False, False), "simple": (True, True)}
