"""With a real OpenFOAM (v1912): ``Allrun`` stops at a failed step and a re-run redoes it.

A coarse trout case (2000 triangles, 2 cm cells, 8 samples per cycle, 2 solver steps of 1/32 s)
whose body surface is moved out of the background box: snappyHexMesh meshes the box
without the body and exits 0, which is the silent failure of a coarse ``--cell``.  The
body-patch check must stop ``Allrun`` there, naming its log, before the boundary data
and the solver.  With the surface put back, the re-run must mesh again (the earlier
mesh steps succeeded but the mesh as a whole did not) and run to the end.  The case is
in still water (``--speed 0``): pimpleFoam runs from the fluid at rest with no free
stream, the coefficients on the fastest wall speed, and
the end time is written.  Skipped without OpenFOAM (``.ci/openfoam.sh``).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from foam_case import foam_env, requires_openfoam

import undulate

pytestmark = [
    requires_openfoam,
    pytest.mark.skipif(shutil.which("pimpleFoam") is None,
                       reason="pimpleFoam missing; install OpenFOAM with .ci/openfoam.sh"),
]


def _allrun(case: Path) -> subprocess.CompletedProcess:
    env = foam_env(case)
    script = Path(sys.executable).with_name("undulate")
    env["UNDULATE"] = str(script) if script.is_file() else f"{sys.executable} -m undulate.cli"
    src = str(Path(undulate.__file__).resolve().parents[1])  # the undulate imported here
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    return subprocess.run(["./Allrun"], cwd=case, env=env, capture_output=True, text=True,
                          timeout=600)


def _done(case: Path) -> list[str]:
    return sorted(p.name[len("log."):-len(".done")] for p in case.glob("log.*.done"))


def test_a_lost_body_stops_allrun_and_the_rerun_meshes_again(tmp_path):
    from undulate import cli
    from undulate.mesh.io.stl import read_stl, write_stl
    from undulate.outputs.cfd.forces import read_forces

    cfg = tmp_path / "trout.toml"
    cfg.write_text('[body]\nkind = "fish"\ntriangles = 2000\n')
    case = tmp_path / "case"
    assert cli.main(["case", "fish", "--config", str(cfg), "--out", str(case), "--cell", "0.02",
                     "--levels", "2", "--frames", "8", "--cycles", "1", "--ramp-cycles", "1",
                     "--end-time", "0.0625", "--speed", "0",
                     "--wall-function", "standard"]) == 0  # the log law: Spalding's elsewhere
    assert "nutkWallFunction" in (case / "0.orig" / "nut").read_text()
    surface = case / "constant" / "triSurface" / "trout.stl"
    kept = surface.read_bytes()
    T = read_stl(surface).triangles.reshape(-1, 3)
    write_stl(surface, T + [100.0, 0.0, 0.0], np.arange(len(T)).reshape(-1, 3), binary=False,
              header="trout")

    lost = _allrun(case)
    assert lost.returncode != 0
    assert "checkBody failed (exit status 1): see log.checkBody" in lost.stderr
    assert "no patch trout: snappyHexMesh lost the body" in (case / "log.checkBody").read_text()
    assert _done(case) == ["blockMesh", "checkMesh.initial", "snappyHexMesh"]
    assert not (case / "log.undulate").exists() and not (case / "log.pimpleFoam").exists()

    surface.write_bytes(kept)
    again = _allrun(case)
    assert again.returncode == 0, again.stdout[-3000:] + again.stderr[-3000:]
    for step in ("blockMesh", "snappyHexMesh", "checkBody", "undulate", "pimpleFoam"):
        assert f"Running {step}" in again.stdout
    assert "at least" in (case / "log.checkBody").read_text()
    assert _done(case) == ["blockMesh", "checkBody", "checkMesh.initial", "initialFields",
                           "pimpleFoam", "snappyHexMesh", "undulate"]
    forces = read_forces(case)
    assert len(forces.t) == 2 and np.isfinite(forces.total).all()
    log = (case / "log.pimpleFoam").read_text()
    assert "Increased the timePrecision" not in log and "FOAM Warning" not in log
    assert list((case / "0.0625").glob("U*"))  # the end time, 2 steps of 1/32 s, written
    coeffs = next((case / "postProcessing" / "forceCoeffs").glob("*/coefficient.dat"))
    rows = [r.split() for r in coeffs.read_text().splitlines() if r and r[0] != "#"]
    assert len(rows) == 2 and np.isfinite(np.array(rows, dtype=float)).all()
