"""Shared by the OpenFOAM tests: run a v1912 tool, build a snappyHexMesh case around a body."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from undulate.outputs.cfd import foam

#: Skip a module when the OpenFOAM tools are missing (install them with .ci/openfoam.sh).
requires_openfoam = pytest.mark.skipif(
    shutil.which("moveMesh") is None or shutil.which("snappyHexMesh") is None,
    reason="OpenFOAM (moveMesh, snappyHexMesh) not on PATH; install it with .ci/openfoam.sh",
)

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
    ({x0} {y0} {z0}) ({x1} {y0} {z0}) ({x1} {y1} {z0}) ({x0} {y1} {z0})
    ({x0} {y0} {z1}) ({x1} {y0} {z1}) ({x1} {y1} {z1}) ({x0} {y1} {z1})
);
blocks ( hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1) );
boundary
(
    outer
    {{
        type patch;
        faces ( (0 3 2 1) (4 5 6 7) (0 1 5 4) (2 3 7 6) (0 4 7 3) (1 2 6 5) );
    }}
);
"""

SNAPPY = """
#includeEtc "caseDicts/mesh/generation/snappyHexMeshDict.cfg"
castellatedMesh true;
snap true;
addLayers false;
geometry
{{
    {patch}.stl {{ type triSurfaceMesh; name {patch}; }}
}}
castellatedMeshControls
{{
    refinementSurfaces {{ {patch} {{ level (2 2); patchInfo {{ type wall; }} }} }}
    refinementRegions {{ }}
    locationInMesh ({lx} {ly} {lz});
}}
snapControls {{ }}
addLayersControls {{ layers {{ }} }}
meshQualityControls {{ }}
"""

MESH_QUALITY = """
#includeEtc "caseDicts/mesh/generation/meshQualityDict.cfg"
"""


def foam_env(case: Path) -> dict[str, str]:
    """Environment for the OpenFOAM binaries: the Debian package needs WM_PROJECT_DIR."""
    env = dict(os.environ)
    env["PWD"] = str(case)  # OpenFOAM warns when PWD is not the working directory
    if "WM_PROJECT_DIR" not in env and Path("/usr/share/openfoam/etc/controlDict").is_file():
        env["WM_PROJECT_DIR"] = "/usr/share/openfoam"
    env.setdefault("FOAM_SIGFPE", "true")
    return env


def run_foam(args: list[str], case: Path) -> str:
    """Run an OpenFOAM tool in ``case``; fail the test with its log when it fails."""
    proc = subprocess.run(args, cwd=case, env=foam_env(case), capture_output=True, text=True,
                          timeout=1800)  # a hang guard, generous for a loaded machine
    if proc.returncode != 0 or "FOAM FATAL" in proc.stdout + proc.stderr:
        raise AssertionError(f"{' '.join(args)} failed ({proc.returncode}):\n"
                             f"{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
    return proc.stdout


def self_intersecting(report: str) -> bool:
    """The verdict of ``surfaceCheck -checkSelfIntersection``."""
    if re.search(r"Surface is not self-intersecting", report):
        return False
    if re.search(r"Surface is self-intersecting", report):
        return True
    raise AssertionError(f"surfaceCheck printed no self-intersection verdict:\n{report[-2000:]}")


def snappy_case(case: Path, patch: str, write_surface, *, times, box, cells, inside) -> Path:
    """Mesh the space around a closed surface with blockMesh + snappyHexMesh.

    Parameters
    ----------
    case : Path
        New case folder.
    patch : str
        Name of the body patch (and of its STL in ``constant/triSurface``).
    write_surface : callable
        ``write_surface(path)`` writes the body's STL.
    times : sequence of float
        Times of the mesh-motion template (:func:`undulate.outputs.cfd.foam.write_case_template`).
    box : ((x0, y0, z0), (x1, y1, z1))
        Background block, m.
    cells : (nx, ny, nz)
        Background cells.
    inside : (x, y, z)
        A point of the fluid (outside the body), for ``locationInMesh``.
    """
    (case / "system").mkdir(parents=True)
    (case / "constant" / "triSurface").mkdir(parents=True)
    write_surface(case / "constant" / "triSurface" / f"{patch}.stl")
    foam.write_case_template(case, patch, times=list(times))
    (x0, y0, z0), (x1, y1, z1) = box
    nx, ny, nz = cells
    lx, ly, lz = inside
    texts = {
        "blockMeshDict": BLOCK_MESH.format(x0=x0, y0=y0, z0=z0, x1=x1, y1=y1, z1=z1,
                                           nx=nx, ny=ny, nz=nz),
        "snappyHexMeshDict": SNAPPY.format(patch=patch, lx=lx, ly=ly, lz=lz),
        "meshQualityDict": MESH_QUALITY,
    }
    for name, text in texts.items():
        (case / "system" / name).write_text(HEADER.format(obj=name) + text)
    run_foam(["blockMesh"], case)
    run_foam(["snappyHexMesh", "-overwrite"], case)
    return case
