"""Patch names, existing templates and far patches are caught before a case is written."""

import numpy as np
import pytest

from undulate.errors import OutputError
from undulate.outputs.cfd.foam_checks import check_patch_name, check_template_free, patch_distance


@pytest.mark.parametrize("name", ["..", ".", "../x", "a/b", ".hidden", "", "a b", "x\n"])
def test_bad_patch_names(name):
    with pytest.raises(OutputError, match="patch name"):
        check_patch_name(name)


@pytest.mark.parametrize("name", ["fish", "body_1", "wing.left", "hull:1", "a+b", "0"])
def test_good_patch_names(name):
    assert check_patch_name(name) == name


def test_template_files_refused_without_overwrite(tmp_path):
    check_template_free(tmp_path, "0", overwrite=False)
    (tmp_path / "constant").mkdir()
    (tmp_path / "constant" / "dynamicMeshDict").write_text("x")
    with pytest.raises(OutputError, match="pass --overwrite"):
        check_template_free(tmp_path, "0", overwrite=False)
    check_template_free(tmp_path, "0", overwrite=True)


def test_patch_distance_closed_form():
    V = np.array([[0, -0.1, -0.1], [0.4, 0.1, 0.1]], float)
    d, L = patch_distance(V + [0.0, 0.0, 0.0], V)
    assert (d, L) == (0.0, pytest.approx(0.4))
    d, _ = patch_distance(np.array([[10.4, 0.1, 0.1], [3.0, 4.1, 0.1]]), V)
    assert d == pytest.approx(10.0)  # 10 m beyond the box along x
