"""What `undulate case --overwrite` may replace: its case, before ./Allrun or after ./Allclean."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

from undulate.errors import OutputError
from undulate.outputs.cfd import case as foam_case
from undulate.outputs.cfd import case_spec
from undulate.outputs.cfd.case_folder import check_case_folder, run_outputs


def _case(folder):
    t = np.linspace(0, 2 * np.pi, 9)[:-1]
    ring = np.column_stack([np.zeros(8), 0.02 * np.cos(t), 0.02 * np.sin(t)])
    V = np.vstack([[-0.2, 0, 0], ring, [0.2, 0, 0]])
    F = np.array([[0, 1 + (k + 1) % 8, 1 + k] for k in range(8)]
                 + [[9, 1 + k, 1 + (k + 1) % 8] for k in range(8)])
    spec = case_spec.CaseSpec(patch="body", V=V, F=F,
                              envelope=np.array([[-0.2, -0.05, -0.05], [0.2, 0.05, 0.05]]),
                              flow_axis=0, flow_sign=1, lift_axis=2, length=0.4,
                              centre=np.zeros(3), cell=0.02, levels=2, frames=8)
    foam_case.write_case(folder, spec, b"solid body\nendsolid body\n")
    return folder


def _run(folder):
    for rel in ("log.blockMesh", "log.blockMesh.done", "constant/polyMesh/boundary",
                "constant/boundaryData/body/points", "constant/boundaryData/body/0.5/x",
                "0/U", "0.25/U", "1e-05/U", "processor0/0.25/U", "postProcessing/forces/0/f",
                "meshMotion/system/controlDict", "mesh_quality.csv"):
        p = folder / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text("written by the run\n")


def test_a_fresh_case_is_replaced_and_a_run_one_names_allclean(tmp_path):
    case = _case(tmp_path / "case")
    assert run_outputs(case) == []
    assert check_case_folder(case, overwrite=True) == "replace"
    _run(case)
    assert run_outputs(case) == ["0", "0.25", "1e-05", "constant/boundaryData/body",
                                 "constant/polyMesh", "log.blockMesh", "log.blockMesh.done",
                                 "meshMotion", "mesh_quality.csv", "postProcessing",
                                 "processor0"]
    with pytest.raises(OutputError, match="Allclean first"):
        check_case_folder(case, overwrite=True)
    with pytest.raises(OutputError, match="not empty"):
        check_case_folder(case, overwrite=False)
    subprocess.run(["sh", str(case / "Allclean")], check=True)
    assert check_case_folder(case, overwrite=True) == "replace"


def test_a_file_of_the_users_is_named_not_allclean(tmp_path):
    case = _case(tmp_path / "case")
    _run(case)
    (case / "system" / "myDict").write_text("mine\n")
    assert run_outputs(case) == []
    with pytest.raises(OutputError, match="did not write"):
        check_case_folder(case, overwrite=True)


def test_the_other_rules_come_first(tmp_path, monkeypatch):
    case = _case(tmp_path / "case")
    _run(case)
    monkeypatch.chdir(case)
    with pytest.raises(OutputError, match="current folder"):
        check_case_folder(case, overwrite=True)
