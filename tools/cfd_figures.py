"""The OpenFOAM figures of docs/cfd.md: mesh, layers, mesh motion, a short solver run.

Usage: ``python tools/cfd_figures.py NAME --root DIR [--json FILE] [--parse-only]
[--end-time T] [--body fish|human] [-- CASE ARGS…]``.  Writes the case ``DIR/NAME`` with
``undulate case BODY CASE ARGS --end-time T`` (the trout unless ``--body human``),
runs ``./Allrun mesh-motion`` (blockMesh, snappyHexMesh,
checkMesh, the boundary data, ``moveMesh`` over the ramp and the cycles, ``checkMesh`` at
every written time) and then ``./Allrun`` (``pimpleFoam`` to ``T``, the mesh steps done
before), and writes what the logs say as JSON: cells (estimated and made), the prism
layers kept, the initial ``checkMesh``, the checked times of the motion
(``mesh_quality.csv``), the mesh-motion iterations, the body's y+ and the forces of the
solver run, and the processor time and largest resident size of each OpenFOAM program
(``/usr/bin/time`` around each, through wrappers put first on ``PATH``).  ``--parse-only``
reads an existing ``DIR/NAME`` again.  Needs OpenFOAM v1912 (``.ci/openfoam.sh``).

``python tools/cfd_figures.py cases --root DIR --cases [--json FILE]`` runs no OpenFOAM:
it writes the default swimmer case and reads what ``undulate case`` prints and records
(samples, step, cells estimated), and evaluates the prism-layer sizing
(``case_spec.wall_layers``) of both default bodies and the trout's body-wave speed.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

PROGRAMS = ("blockMesh", "snappyHexMesh", "checkMesh", "moveMesh", "pimpleFoam")
TIMES = "times.txt"


def _wrappers(case: Path) -> Path:
    """A folder of wrappers that run each program under ``/usr/bin/time``."""
    bin_dir = case / ".timed-bin"
    bin_dir.mkdir(exist_ok=True)
    log = case.resolve() / TIMES
    undulate = f"{shlex.quote(sys.executable)} -m undulate.cli"
    for name, target in [*((p, f"/usr/bin/{p}") for p in PROGRAMS), ("undulate", undulate)]:
        w = bin_dir / name
        w.write_text("#!/bin/sh\nexec /usr/bin/time -a -o " + shlex.quote(str(log))
                     + f" -f '{name} %e %U %S %M' {target} \"$@\"\n")
        w.chmod(0o755)
    return bin_dir


def run(case: Path, end_time: float, extra: list[str], body: str = "fish") -> str:
    """Write the case and run both modes of its Allrun; the case's printed summary."""
    env = dict(os.environ, WM_PROJECT_DIR=os.environ.get("WM_PROJECT_DIR",
                                                          "/usr/share/openfoam"))
    write = subprocess.run([sys.executable, "-m", "undulate.cli", "case", body,
                            "--out", str(case), "--end-time", str(end_time), *extra],
                           capture_output=True, text=True, env=env, check=True)
    (case / "log.case").write_text(write.stdout + write.stderr)
    env["PATH"] = f"{_wrappers(case).resolve()}{os.pathsep}{env['PATH']}"
    env["UNDULATE"] = "undulate"
    for mode in (["mesh-motion"], []):
        proc = subprocess.run(["./Allrun", *mode], cwd=case, env=env, capture_output=True,
                              text=True)
        (case / f"log.allrun{'.' + mode[0] if mode else ''}").write_text(
            proc.stdout + proc.stderr)
        if proc.returncode not in (0, 1):  # 1: --check warned (the early y+)
            raise SystemExit(f"{case}/Allrun {' '.join(mode)} failed: see its logs")
    check = subprocess.run([sys.executable, "-m", "undulate.cli", "case", "--check", "."],
                           cwd=case, capture_output=True, text=True, env=env)
    (case / "log.check.solve").write_text(check.stdout + check.stderr)
    return write.stdout


def _num(pattern: str, text: str, cast=float):
    m = re.search(pattern, text)
    return cast(m.group(1).replace(",", "")) if m else None


def _times(case: Path) -> list[dict]:
    rows = []
    for line in (case / TIMES).read_text().splitlines():
        parts = line.split()
        if len(parts) == 5 and parts[0] in (*PROGRAMS, "undulate"):
            rows.append({"program": parts[0], "wall_s": float(parts[1]),
                         "cpu_s": float(parts[2]) + float(parts[3]),
                         "max_rss_mb": float(parts[4]) / 1024})
    return rows


def _quality(case: Path) -> dict:
    with open(case / "mesh_quality.csv") as f:
        rows = list(csv.DictReader(f))
    keys = list(rows[0])
    t, neg, wrong, ortho, skew = (keys[0], keys[1], keys[2], keys[3], keys[4])
    times = [float(r[t]) for r in rows]
    skews = [float(r[skew]) for r in rows]
    orthos = [float(r[ortho]) for r in rows]
    k_o, k_s = orthos.index(max(orthos)), skews.index(max(skews))
    return {"columns": keys, "checked_times": len(rows), "first": times[0], "last": times[-1],
            "negative_volume_cells_max": max(int(float(r[neg])) for r in rows),
            "wrongly_oriented_faces_max": max(int(float(r[wrong])) for r in rows),
            "non_orthogonality_max_deg": max(orthos), "non_orthogonality_at_s": times[k_o],
            "skewness_max": max(skews), "skewness_at_s": times[k_s],
            "times_skewness_over_4": [x for x, s in zip(times, skews, strict=True) if s > 4],
            "rows": [[float(v) for v in r.values()] for r in rows]}


def _forces(case: Path) -> list[list[float]]:
    files = sorted((case / "postProcessing" / "forces").glob("*/force.dat"))
    out = []
    for line in files[0].read_text().splitlines() if files else []:
        if line.startswith("#") or not line.strip():
            continue
        nums = [float(x) for x in re.findall(r"[-+0-9.eE]+", line)]
        out.append(nums[:4])  # time, total x, y, z
    return out


def _vectors(path: Path):
    """The vectors of an OpenFOAM ascii vectorField file, as an (n, 3) array."""
    import numpy as np

    rows = re.findall(r"^\(([-+0-9.eE]+) ([-+0-9.eE]+) ([-+0-9.eE]+)\)$", path.read_text(),
                      re.M)
    return np.array(rows, dtype=float)


def _body(case: Path, record: dict) -> dict:
    """The body patch against the wetted area; the boundary data of one sample."""
    import numpy as np

    from undulate.mesh.io.stl import read_stl

    tri = read_stl(next((case / "constant" / "triSurface").glob("*.stl"))).triangles
    area = 0.5 * float(np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                      axis=1).sum())
    faces = _num(r"body patch \S+: (\d+) faces", (case / "log.checkBody").read_text(), int)
    data = case / "constant" / "boundaryData" / record["patch"]
    ramp_end = data / f"{record['ramp_time']:g}"
    disp = _vectors(ramp_end / "pointDisplacement")
    sample = sum(f.stat().st_size for f in ramp_end.iterdir())
    return {"wetted_area_m2": area, "cell_m": record["cell"], "body_faces": faces,
            "faces_over_area_cells": faces / (area / record["cell"] ** 2),
            "min_body_faces": record["min_body_faces"],
            "sample_folder_bytes": sample,
            "displacement_max_at_ramp_end_m": float(np.linalg.norm(disp, axis=1).max())}


def _inlet_k(case: Path) -> dict:
    """The inlet's k (0.orig/k) and the wall-function velocity scale C_μ^¼ √k it gives."""
    k = _num(r"internalField\s+uniform ([\d.e+-]+);", (case / "0.orig" / "k").read_text())
    return {"k_m2_s2": k, "cmu_quarter_sqrt_k_m_s": None if k is None else 0.09 ** 0.25 * k ** 0.5}


def _cycles(quality: dict, ramp: float, f_hz: float) -> list[dict]:
    """The worst quality of each whole cycle after the ramp."""
    rows, out, k = quality["rows"], [], 0
    while True:
        t0, t1 = ramp + k / f_hz, ramp + (k + 1) / f_hz
        part = [r for r in rows if t0 < r[0] <= t1 + 1e-9]
        if not part:
            return out
        out.append({"from_s": t0, "to_s": t1, "times": len(part),
                    "non_orthogonality_max_deg": max(r[3] for r in part),
                    "skewness_max": max(r[4] for r in part),
                    "times_skewness_over_4": sum(r[4] > 4 for r in part)})
        k += 1


def parse(case: Path) -> dict:
    """The figures of one case folder that :func:`run` ran."""
    written = (case / "log.case").read_text()
    snappy = (case / "log.snappyHexMesh").read_text()
    initial = (case / "log.checkMesh.initial").read_text()
    layers = re.search(r"overall thickness.*?\n(?:.*\n)*?\s*(\S+)\s+(\d+)\s+([\d.]+)\s+"
                       r"([\d.e-]+)\s+([\d.]+)\s*\n", snappy)
    solved = case / "log.pimpleFoam"   # absent when the mesh motion failed its check
    pimple = solved.read_text() if solved.is_file() else ""
    steps = [float(x) for x in re.findall(r"^ExecutionTime = ([\d.]+) s", pimple, re.M)]
    courant = [float(x) for x in re.findall(r"^Courant Number mean: \S+ max: (\S+)", pimple,
                                            re.M)]
    record = json.loads((case / "undulate-case.json").read_text())
    quality = _quality(case)
    motion = (case / "meshMotion" / "log.moveMesh")
    motion = motion if motion.is_file() else case / "log.moveMesh"
    return {
        "case": written.strip().splitlines(),
        "body": _body(case, record),
        "inlet": _inlet_k(case),
        "motion_steps": len(re.findall(r"^Time = ", motion.read_text(), re.M)),
        "cycles": _cycles(quality, record["ramp_time"], record["f_hz"]),
        "estimated_cells": _num(r"about ([\d,]+) cells", written, int),
        "estimated_memory_gb": _num(r"about ([\d.]+) GB", written),
        "cells": _num(r"cells:\s+(\d+)", initial, int),
        "initial_non_orthogonality_max_deg": _num(r"non-orthogonality Max: ([\d.]+)", initial),
        "initial_skewness_max": _num(r"Max skewness = ([\d.]+)", initial),
        "initial_mesh_ok": "Mesh OK." in initial,
        "layers": None if layers is None else {
            "patch": layers.group(1), "faces": int(layers.group(2)),
            "layers_kept_mean": float(layers.group(3)),
            "thickness_m": float(layers.group(4)),
            "thickness_percent": float(layers.group(5))},
        "motion_check": (case / "log.check").read_text().splitlines(),
        "solve_check": (case / "log.check.solve").read_text().splitlines()
        if (case / "log.check.solve").is_file() else [],
        "mesh_quality": quality,
        "pimpleFoam_steps": len(steps),
        "pimpleFoam_cpu_s": steps[-1] if steps else None,
        "pimpleFoam_cpu_s_per_step": steps[-1] / len(steps) if steps else None,
        "pimpleFoam_courant_max": max(courant) if courant else None,
        "forces_N": _forces(case),
        "programs": _times(case),
    }


def _written(text: str) -> dict:
    """The figures of the lines ``undulate case`` prints."""
    return {"estimated_cells": _num(r"about ([\d,]+) cells", text, int),
            "estimated_memory_gb": _num(r"about ([\d.]+) GB", text),
            "samples_per_cycle": _num(r"(\d+) samples per cycle", text, int),
            "dt_s": _num(r"dt = ([\d.e-]+) s", text),
            "layers": _num(r"(\d+) prism layers", text, int),
            "first_layer_mm": _num(r"layers from ([\d.]+) mm", text),
            "y_plus_expected": _num(r"y\+ about ([\d.]+)", text),
            "printed": text.strip().splitlines()}


def cases(root: Path) -> dict:
    """The written default swimmer case and the layer sizing of both defaults (no OpenFOAM)."""
    import undulate
    from undulate.outputs.cfd.case_spec import wall_layers

    case = root / "swimmer-case"
    write = subprocess.run([sys.executable, "-m", "undulate.cli", "case", "human", "--out",
                            str(case)], capture_output=True, text=True, check=True)
    record = json.loads((case / "undulate-case.json").read_text())
    out = {"swimmer_case": {**_written(write.stdout), "length_m": record["length"],
                            "cell_m": record["cell"]}}
    bodies = {"trout": (0.3, 0.4, 1e-6, 0.005),
              "swimmer": (1.0, record["length"], 1e-6, record["cell"])}
    for name, (u, length, nu, cell) in bodies.items():
        w = wall_layers(u, length, nu, cell)
        out[f"{name}_layers"] = {"speed": u, "length": length, "viscosity": nu, "cell": cell,
                                 "first_m": w.first, "count": w.count,
                                 "friction_velocity": w.friction_velocity, "y_plus": w.y_plus,
                                 "y_at_y_plus_1_m": nu / w.friction_velocity}
    c = dict(undulate.trout_wave().parameters)["c"]
    out["trout_wave_speed"] = {"c_per_m": c, "f_hz": 1.0, "speed": 2 * math.pi / c}
    return out


def main(argv: list[str] | None = None) -> int:
    """Run (or re-read) one case and print (and optionally save) its figures."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("name")
    p.add_argument("--root", type=Path, required=True)
    p.add_argument("--json", type=Path)
    p.add_argument("--end-time", type=float, default=0.05)
    p.add_argument("--body", choices=("fish", "human"), default="fish",
                   help="the built-in body of the case (default the trout)")
    p.add_argument("--parse-only", action="store_true")
    p.add_argument("--cases", action="store_true", help="only write cases (no OpenFOAM)")
    argv = sys.argv[1:] if argv is None else argv
    cut = argv.index("--") if "--" in argv else len(argv)
    a = p.parse_args(argv[:cut])
    a.case_args = argv[cut + 1:]
    case = a.root / a.name
    if a.cases:
        text = json.dumps(cases(case), indent=1).replace(str(case.resolve()), "DIR")
        (a.json.write_text(text + "\n") if a.json else print(text))
        return 0
    if not a.parse_only:
        run(case, a.end_time, a.case_args, a.body)
    figures = {"command": f"undulate case {a.body} {' '.join(a.case_args)} "
                          f"--end-time {a.end_time}".replace("  ", " "), **parse(case)}
    text = json.dumps(figures, indent=1)
    for root in sorted({str(a.root.resolve()), str(a.root)}, key=len, reverse=True):
        text = text.replace(root, "DIR")
    if a.json:
        a.json.write_text(text + "\n")
    else:
        print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
