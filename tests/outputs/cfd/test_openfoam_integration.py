"""End-to-end check of the OpenFOAM boundary data with a real OpenFOAM (v1912).

A coarse snappyHexMesh case around an ellipsoidal body is built in a temporary
folder; a known travelling lateral wave is written as boundary data with
:mod:`undulate.outputs.cfd.foam`, ``moveMesh`` moves the mesh, and the body points
it writes must equal ``P0 + d(P0, t)``.  Skipped when OpenFOAM is not installed
(see ``.ci/openfoam.sh``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import trimesh
from foam_case import requires_openfoam, run_foam, self_intersecting, snappy_case

from undulate.outputs.cfd import foam, foam_read

LENGTH = 0.4  # body length, m
AMPLITUDE = 0.002  # lateral wave amplitude, m
DT = 0.1  # sample and mesh-motion time step, s
N_STEPS = 3

pytestmark = requires_openfoam


def _wave(P: np.ndarray, t: float) -> np.ndarray:
    """Lateral travelling wave d = (0, A sin(2π x / L − 2π t), 0)."""
    D = np.zeros_like(P)
    D[:, 1] = AMPLITUDE * np.sin(2 * np.pi * P[:, 0] / LENGTH - 2 * np.pi * t)
    return D


def _ellipsoid() -> trimesh.Trimesh:
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=1.0)
    mesh.apply_scale([LENGTH / 2, 0.05 / 2, 0.08 / 2])
    return mesh


def _build_case(case: Path) -> None:
    snappy_case(case, "body", lambda p: _ellipsoid().export(p, file_type="stl_ascii"),
                times=[k * DT for k in range(N_STEPS + 1)],
                box=((-0.4, -0.12, -0.12), (0.4, 0.12, 0.12)), cells=(32, 10, 10),
                inside=(0.31, 0.101, 0.093))


@pytest.fixture(scope="module")
def moved_case(tmp_path_factory: pytest.TempPathFactory) -> Path:
    case = tmp_path_factory.mktemp("foam") / "case"
    _build_case(case)
    labels, P0 = foam_read.read_patch_points(case, "body")
    foam.write_boundary_points(case, "body", P0)
    for k in range(N_STEPS + 1):
        foam.write_point_displacement(case, "body", k * DT, _wave(P0, k * DT))
    run_foam(["moveMesh"], case)
    return case


def test_patch_points_lie_on_the_body_surface(moved_case: Path) -> None:
    _, P0 = foam_read.read_patch_points(moved_case, "body")
    # Snapped points are on the ellipsoid to within the snapping tolerance.
    r = np.sqrt((P0[:, 0] / 0.2) ** 2 + (P0[:, 1] / 0.025) ** 2 + (P0[:, 2] / 0.04) ** 2)
    assert len(P0) > 200
    assert np.all(np.abs(r - 1) < 0.1)


def test_move_mesh_moves_the_body_by_the_boundary_data(moved_case: Path) -> None:
    labels, P0 = foam_read.read_patch_points(moved_case, "body")
    for k in range(1, N_STEPS + 1):
        t = k * DT
        folder = moved_case / foam.time_name(t)
        assert (folder / "polyMesh" / "points").is_file(), f"moveMesh wrote no time {t}"
        labels_t, P = foam_read.read_patch_points(moved_case, "body", time=t)
        np.testing.assert_array_equal(labels_t, labels)
        error = np.abs(P - (P0 + _wave(P0, t))).max()
        assert error < 1e-6 * LENGTH, f"t = {t}: body points off by {error} m"
        assert np.abs(P - P0).max() > 0.9 * AMPLITUDE  # the body did move
        # The far boundary does not move.
        _, outer_moved = foam_read.read_patch_points(moved_case, "outer", time=t)
        _, outer0 = foam_read.read_patch_points(moved_case, "outer")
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
        out = run_foam(["surfaceCheck", "-checkSelfIntersection", path.name], tmp_path)
        verdicts[name] = self_intersecting(out)
    assert verdicts == {"clean": False, "crossing": True}
