"""What the bench records of the machine (:mod:`undulate.bench.machine`): its BLAS."""

from __future__ import annotations

import numpy as np


def test_blas_info_names_numpys_openblas_kernel_and_the_variables(monkeypatch):
    from undulate.bench.machine import BLAS_VARIABLES, blas_info, loaded_libraries

    np.ones((4, 3)) @ np.eye(3)  # the BLAS is loaded with numpy; this makes sure it ran
    monkeypatch.setenv("OPENBLAS_L2_SIZE", "524288")
    monkeypatch.delenv("OPENBLAS_CORETYPE", raising=False)
    info = blas_info()
    assert set(info["environment"]) == set(BLAS_VARIABLES)
    assert info["environment"]["OPENBLAS_L2_SIZE"] == "524288"  # recorded as it is
    assert info["environment"]["OPENBLAS_CORETYPE"] is None
    assert info["numpy"] == np.__version__
    build = info["build"]
    if build is not None and "openblas" in build.get("name", "").lower():
        # numpy's wheels: the library is mapped and names the kernel it chose
        assert loaded_libraries("openblas")
        rt = info["runtime"]
        assert rt is not None and rt["corename"] and rt["library"] in loaded_libraries(
            "openblas")
