"""Shared by the glTF and USD tests: a small moving trout and the real consumers that read them.

The consumers are found as follows (``.ci/run`` installs both under ``.tools/``):

- the Khronos glTF-Validator: the npm package folder in ``$UNDULATE_GLTF_VALIDATOR``,
  default ``.tools/node_modules/gltf-validator``, run by ``node``;
- Blender as a Python module: the interpreter in ``$UNDULATE_BLENDER_PYTHON``, default
  ``.tools/blender/bin/python`` (a separate environment, since ``bpy`` 4.5 pins
  ``numpy < 2``), or this interpreter when it can import ``bpy``.
"""

from __future__ import annotations

import importlib.util
import json
import os
import shutil
import subprocess
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

import undulate
from undulate.deform.velocity import velocity

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[2]
TOOLS = REPO / ".tools"
FRAMES = 8  # K: frames 0, K/2 = 4 and K-1 = 7 are compared in Blender
F_HZ = 1.5  # cycle frequency, Hz: frame times k / (K f) = k / 12 s


@cache
def trout_case():
    """A 2,000-triangle length-corrected trout over FRAMES frames: (body, V0, frames, U)."""
    body = undulate.trout_body(triangles=2000)
    method = undulate.fish_deformation(body, undulate.trout_wave(), method="length-corrected")
    V0 = body.frame.to_input(body.V)
    frames = [body.frame.to_input(method.pose(k / FRAMES).V) for k in range(FRAMES)]
    U = [velocity(method, k / FRAMES, f_hz=F_HZ) for k in range(FRAMES)]
    return body, V0, frames, U


def validator_dir() -> Path | None:
    """Folder of the ``gltf-validator`` npm package, or None."""
    p = Path(os.environ.get("UNDULATE_GLTF_VALIDATOR", TOOLS / "node_modules" / "gltf-validator"))
    return p if (p / "package.json").is_file() and shutil.which("node") else None


def validate(path: Path) -> dict:
    """The Khronos validator's report of a ``.glb`` (skips when the validator is absent)."""
    where = validator_dir()
    if where is None:
        pytest.skip("the Khronos glTF-Validator (npm gltf-validator) or node is absent; "
                    "set UNDULATE_GLTF_VALIDATOR or run .ci/run")
    out = subprocess.run(["node", str(HERE / "validate_gltf.js"), str(where), str(path)],
                         capture_output=True, text=True, timeout=600, check=True)
    return json.loads(out.stdout)


def blender_python() -> str | None:
    """An interpreter that imports ``bpy``, or None."""
    env = os.environ.get("UNDULATE_BLENDER_PYTHON")
    candidates = [env] if env else [str(TOOLS / "blender" / "bin" / "python")]
    for c in candidates:
        if c and Path(c).is_file():
            return c
    return sys.executable if importlib.util.find_spec("bpy") is not None else None


def blender_frames(path: Path, times, tmp_path: Path) -> dict:
    """Import ``path`` into Blender in a subprocess; world vertices (m) at ``times``."""
    python = blender_python()
    if python is None:
        pytest.skip("Blender as a Python module (bpy 4.5) is absent; set UNDULATE_BLENDER_PYTHON "
                    "or run .ci/run")
    out = tmp_path / f"{path.stem}_blender.npz"
    run = subprocess.run([python, str(HERE / "blender_frames.py"), str(path), str(out),
                          *[repr(float(t)) for t in times]],
                         capture_output=True, text=True, timeout=1800)
    assert run.returncode == 0, run.stderr[-2000:]
    with np.load(out) as data:
        return {k: data[k] for k in data.files}


#: Rows: the input axes of body x, y, z for an input in centimetres with +y up (dorsal):
#: input = (body / 0.01) @ CM_Y_UP, i.e. (x, y, z)_input = 100 (x, z, -y)_body.
CM_Y_UP = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])


def centimetre_y_up(V_body: np.ndarray) -> np.ndarray:
    """Body-frame metres → the coordinates of a centimetre, +y-up input (see CM_Y_UP)."""
    return (V_body / 0.01) @ CM_Y_UP
