"""End-to-end check of the OpenFOAM boundary data with a real OpenFOAM (v1912).

A coarse snappyHexMesh case around an ellipsoidal body is built in a temporary
folder; a known travelling lateral wave is written as boundary data with
:mod:`undulate.outputs.foam`, ``moveMesh`` moves the mesh, and the body points
it writes must equal ``P0 + d(P0, t)``.  Skipped when OpenFOAM is not installed
(see ``.ci/openfoam.sh``).
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import trimesh

from undulate.outputs import foam

LENGTH = 0.4  # body length, m
AMPLITUDE = 0.002  # lateral wave amplitude, m
DT = 0.1  # sample and mesh-motion time step, s
N_STEPS = 3

pytestmark = pytest.mark.skipif(
    shutil.which("moveMesh") is None or shutil.which("snappyHexMesh") is None,
    reason="OpenFOAM (moveMesh, snappyHexMesh) not on PATH; install it with .ci/openfoam.sh",
)


def _foam_env(case: Path) -> dict[str, str]:
    """Environment for the OpenFOAM binaries: the Debian package needs WM_PROJECT_DIR."""
    env = dict(os.environ)
    env["PWD"] = str(case)  # OpenFOAM warns when PWD is not the working directory
    if "WM_PROJECT_DIR" not in env and Path("/usr/share/openfoam/etc/controlDict").is_file():
        env["WM_PROJECT_DIR"] = "/usr/share/openfoam"
    env.setdefault("FOAM_SIGFPE", "true")
    return env


def _run(args: list[str], case: Path) -> str:
    proc = subprocess.run(
        args, cwd=case, env=_foam_env(case), capture_output=True, text=True, timeout=120
    )
    if proc.returncode != 0 or "FOAM FATAL" in proc.stdout + proc.stderr:
        raise AssertionError(
            f"{' '.join(args)} failed ({proc.returncode}):\n{proc.stdout[-3000:]}\n"
            f"{proc.stderr[-3000:]}"
        )
    return proc.stdout


def _wave(P: np.ndarray, t: float) -> np.ndarray:
    """Lateral travelling wave d = (0, A sin(2π x / L − 2π t), 0)."""
    D = np.zeros_like(P)
    D[:, 1] = AMPLITUDE * np.sin(2 * np.pi * P[:, 0] / LENGTH - 2 * np.pi * t)
    return D


def _ellipsoid() -> trimesh.Trimesh:
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    mesh.apply_scale([LENGTH / 2, 0.05 / 2, 0.08 / 2])
    return mesh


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
    (-0.4 -0.12 -0.12) (0.4 -0.12 -0.12) (0.4 0.12 -0.12) (-0.4 0.12 -0.12)
    (-0.4 -0.12 0.12) (0.4 -0.12 0.12) (0.4 0.12 0.12) (-0.4 0.12 0.12)
);
blocks ( hex (0 1 2 3 4 5 6 7) (32 10 10) simpleGrading (1 1 1) );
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
    body.stl { type triSurfaceMesh; name body; }
}
castellatedMeshControls
{
    refinementSurfaces { body { level (2 2); patchInfo { type wall; } } }
    refinementRegions { }
    locationInMesh (0.31 0.101 0.093);
}
snapControls { }
addLayersControls { layers { } }
meshQualityControls { }
"""

MESH_QUALITY = """
#includeEtc "caseDicts/mesh/generation/meshQualityDict.cfg"
"""


def _build_case(case: Path) -> None:
    (case / "system").mkdir(parents=True)
    (case / "constant" / "triSurface").mkdir(parents=True)
    _ellipsoid().export(case / "constant" / "triSurface" / "body.stl", file_type="stl_ascii")
    times = [k * DT for k in range(N_STEPS + 1)]
    foam.write_case_template(case, "body", times=times)
    for name, text in (
        ("blockMeshDict", BLOCK_MESH),
        ("snappyHexMeshDict", SNAPPY),
        ("meshQualityDict", MESH_QUALITY),
    ):
        (case / "system" / name).write_text(HEADER.format(obj=name) + text)
    _run(["blockMesh"], case)
    _run(["snappyHexMesh", "-overwrite"], case)


@pytest.fixture(scope="module")
def moved_case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = tmp_path_factory.mktemp("foam") / "case"
    _build_case(case)
    labels, P0 = foam.read_patch_points(case, "body")
    foam.write_boundary_points(case, "body", P0)
    for k in range(N_STEPS + 1):
        foam.write_point_displacement(case, "body", k * DT, _wave(P0, k * DT))
    _run(["moveMesh"], case)
    return case


def test_patch_points_lie_on_the_body_surface(moved_case: Path) -> None:
    _, P0 = foam.read_patch_points(moved_case, "body")
    # Snapped points are on the ellipsoid to within the snapping tolerance.
    r = np.sqrt((P0[:, 0] / 0.2) ** 2 + (P0[:, 1] / 0.025) ** 2 + (P0[:, 2] / 0.04) ** 2)
    assert len(P0) > 200
    assert np.all(np.abs(r - 1) < 0.1)


def test_move_mesh_moves_the_body_by_the_boundary_data(moved_case: Path) -> None:
    labels, P0 = foam.read_patch_points(moved_case, "body")
    for k in range(1, N_STEPS + 1):
        t = k * DT
        folder = moved_case / foam.time_name(t)
        assert (folder / "polyMesh" / "points").is_file(), f"moveMesh wrote no time {t}"
        labels_t, P = foam.read_patch_points(moved_case, "body", time=t)
        np.testing.assert_array_equal(labels_t, labels)
        error = np.abs(P - (P0 + _wave(P0, t))).max()
        assert error < 1e-6 * LENGTH, f"t = {t}: body points off by {error} m"
        assert np.abs(P - P0).max() > 0.9 * AMPLITUDE  # the body did move
        # The far boundary does not move.
        _, outer_moved = foam.read_patch_points(moved_case, "outer", time=t)
        _, outer0 = foam.read_patch_points(moved_case, "outer")
        np.testing.assert_array_equal(outer_moved, outer0)


def test_surface_check_reports_self_intersection(tmp_path: Path) -> None:
    clean = _ellipsoid()
    shifted = clean.copy()
    shifted.apply_translation([0.1, 0.0, 0.0])
    crossing = trimesh.util.concatenate([clean, shifted])
    verdicts = {}
    for name, mesh in (("clean", clean), ("crossing", crossing)):
        path = tmp_path / f"{name}.stl"
        mesh.export(path)
        out = _run(["surfaceCheck", "-checkSelfIntersection", path.name], tmp_path)
        verdicts[name] = _self_intersecting(out)
    assert verdicts == {"clean": False, "crossing": True}


def _self_intersecting(report: str) -> bool:
    if re.search(r"Surface is not self-intersecting", report):
        return False
    if re.search(r"Surface is self-intersecting", report):
        return True
    raise AssertionError(f"surfaceCheck printed no self-intersection verdict:\n{report[-2000:]}")
