"""End to end with a real OpenFOAM (v1912): ``undulate case`` writes a trout case that runs.

A coarse trout case (4000 triangles, 2 cm cells at the body, 10 samples per
cycle) is written by ``undulate case fish``; ``./Allrun mesh-motion`` meshes
it, writes the ramped boundary data with ``undulate foam`` and moves the mesh
through the ramp and one full cycle: ``checkMesh`` must pass at every sample
time.  Then ``pimpleFoam`` (second-order ``backward`` time) runs a few steps
serially and on 2 processes (``./Allrun``, the v1912 boundary-data path handled
there, then ``reconstructPar``): the forces on the trout must agree, the end time
must be written and reconstructed, and the time names must keep their precision.
Skipped without OpenFOAM (``.ci/openfoam.sh``) or ``mpirun``.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from foam_case import foam_env, requires_openfoam, run_foam

import undulate

pytestmark = [
    requires_openfoam,
    pytest.mark.skipif(shutil.which("mpirun") is None or shutil.which("pimpleFoam") is None,
                       reason="pimpleFoam or mpirun missing; install them with .ci/openfoam.sh"),
]

FRAMES = 10  # samples per cycle at 1 Hz: 0.1 s apart
CYCLES, RAMP = 1, 1
END = 0.1  # the solver runs one sample interval (5 steps of 0.02 s)


def _undulate_program() -> str:
    """How Allrun calls this undulate: the console script beside this Python, on this tree."""
    script = Path(sys.executable).with_name("undulate")
    return str(script) if script.is_file() else f"{sys.executable} -m undulate.cli"


def _env(case: Path) -> dict[str, str]:
    env = foam_env(case)
    env["UNDULATE"] = _undulate_program()
    src = str(Path(undulate.__file__).resolve().parents[1])  # the undulate imported here
    env["PYTHONPATH"] = src + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _allrun(case: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(["./Allrun", *args], cwd=case, env=_env(case), capture_output=True,
                          text=True, timeout=3600)


@pytest.fixture(scope="module")
def case(tmp_path_factory):
    from undulate import cli

    root = tmp_path_factory.mktemp("trout-case")
    cfg = root / "trout.toml"
    cfg.write_text('[body]\nkind = "fish"\ntriangles = 4000\n')
    out = root / "case"
    assert cli.main(["case", "fish", "--config", str(cfg), "--out", str(out),
                     "--cycles", str(CYCLES), "--ramp-cycles", str(RAMP),
                     "--frames", str(FRAMES), "--cell", "0.02", "--levels", "2",
                     "--processors", "2", "--end-time", str(END),
                     # Spalding's wall function here (the default), the standard one in
                     # the still-water Allrun test: pimpleFoam runs each
                     ]) == 0
    assert "nutUSpaldingWallFunction" in (out / "0.orig" / "nut").read_text()
    return out


@pytest.fixture(scope="module")
def mesh_motion(case):
    start = time.perf_counter()
    proc = _allrun(case, "mesh-motion")
    seconds = time.perf_counter() - start
    print(f"Allrun mesh-motion: {seconds:.1f} s\n{proc.stdout[-2000:]}")
    return proc


def test_mesh_stays_valid_through_ramp_and_cycle(case, mesh_motion):
    assert mesh_motion.returncode == 0, mesh_motion.stdout[-3000:] + mesh_motion.stderr[-3000:]
    with open(case / "mesh_quality.csv") as fh:
        rows = list(csv.DictReader(fh))
    times = np.array([float(r["time"]) for r in rows])
    # Every sample after t = 0: (R + N) K of them.
    np.testing.assert_allclose(times, np.arange(1, (RAMP + CYCLES) * FRAMES + 1) / FRAMES)
    assert all(int(r["negative_volume_cells"]) == 0 for r in rows)
    assert all(int(r["wrong_orientation_faces"]) == 0 for r in rows)
    assert max(float(r["max_non_orthogonality"]) for r in rows) < 90
    # The mesh-motion solve iterated at every step (the log the check read).
    log = (case / "log.moveMesh").read_text()
    from undulate.outputs.cfd.preflight import motion_iterations

    it = motion_iterations(log)
    steps = json.loads((case / "undulate-case.json").read_text())["steps_per_sample"]
    assert steps == 5  # 0.1 s samples, 0.02 s steps
    assert len(it) == (RAMP + CYCLES) * FRAMES * steps  # moveMesh takes the solver's steps
    assert it[:, :2].min() > 0


def test_ramp_starts_at_the_meshed_surface(case, mesh_motion):
    """The boundary data: zero at t = 0, the periodic motion after the ramp."""
    from undulate.commands.case import _bare_list

    data = case / "constant" / "boundaryData" / "trout"
    D0 = _bare_list(data / "0" / "pointDisplacement")
    assert np.abs(D0).max() == 0.0
    D_cycle_start = _bare_list(data / "1" / "pointDisplacement")
    D_cycle_end = _bare_list(data / "2" / "pointDisplacement")
    np.testing.assert_allclose(D_cycle_end, D_cycle_start, atol=1e-12)
    assert np.abs(D_cycle_start).max() > 0.03  # the tail is off the prone line at t = 0


def _forces(case: Path) -> np.ndarray:
    from undulate.outputs.cfd.forces import read_forces

    h = read_forces(case)
    return np.column_stack([h.t, h.total])


def test_serial_and_parallel_forces_agree(case, mesh_motion, tmp_path):
    assert mesh_motion.returncode == 0
    serial = tmp_path / "serial"
    serial.mkdir()
    for name in ("system", "0"):
        shutil.copytree(case / name, serial / name)
    shutil.copytree(case / "constant", serial / "constant", symlinks=True)
    start = time.perf_counter()
    run_foam(["pimpleFoam"], serial)
    t_serial = time.perf_counter() - start
    start = time.perf_counter()
    proc = _allrun(case)
    t_parallel = time.perf_counter() - start
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert (case / "processor1").is_dir()
    log = (case / "log.pimpleFoam").read_text()
    assert "Finalising parallel run" in log and "FOAM FATAL" not in log
    assert "Increased the timePrecision" not in log
    assert "backward" in (case / "system" / "fvSchemes").read_text()
    # reconstructPar: the end time (5 steps of 0.02 s) in the case folder, with its points
    assert list((case / "0.1").glob("U*")) and list((case / "0.1" / "polyMesh").glob("points*"))
    a, b = _forces(serial), _forces(case)
    assert len(a) == len(b) == 5
    np.testing.assert_allclose(a[:, 0], b[:, 0])
    drag = np.abs(a[:, 1]).max()
    assert drag > 1e-4  # the trout feels the flow
    rel = np.abs(a[:, 1:] - b[:, 1:]).max() / drag
    print(f"pimpleFoam {len(a)} steps: serial {t_serial:.1f} s, 2 processes {t_parallel:.1f} s; "
          f"forces differ by {rel:.2e} of the drag")
    # The decomposition changes the pressure solver's agglomeration, so the two runs
    # differ within its tolerance (normalised residual 1e-7): 1e-4 of the drag in the
    # lateral pressure force of the impulsive start on this coarse mesh (measured 9.5e-5 with
    # the standard wall function, 1.75e-4 with Spalding's).
    assert rel < 5e-4


def test_check_reports_the_case(case, mesh_motion, capsys):
    from undulate import cli

    status = cli.main(["case", "--check", str(case)])
    out, err = capsys.readouterr()
    assert "largest body-point step per solver step" in out
    assert "mesh_quality.csv: 20 times, 20 valid" in out
    if not (case / "postProcessing" / "yPlus").is_dir():
        assert status == 0
        return
    # The solver has run: the body's y+ over its steps (5 steps, 0.1 s: before one
    # flow-through time L/U = 1.33 s, so noted and not judged).
    line = next(x for x in out.splitlines() if x.startswith("y+ on trout over 5 steps"))
    print(line)
    assert float(line.split("min ")[1].split(",")[0]) > 0
    assert "note: before one flow-through time (L / U = 1.33 s)" in out
    assert status == 0 and "warning" not in err


def test_forces_command_plots(case, mesh_motion, tmp_path):
    from undulate import cli

    if not (case / "postProcessing").is_dir():
        pytest.skip("the solver has not run (test_serial_and_parallel_forces_agree)")
    png = tmp_path / "forces.png"
    assert cli.main(["forces", str(case), "--plot", str(png)]) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
