"""Whether a kernel will compile, and the word said before it does."""

import numba as nb
import numpy as np

from undulate.kernel_cache import announcing_compiles, cold, family, is_cached
from undulate.measure import metrics_nb


def _fresh():
    @nb.njit
    def twice(x):
        return 2.0 * x

    return twice


def test_a_kernel_is_cold_until_compiled():
    k = _fresh()
    assert cold([k]) == [k] and not is_cached(k)
    k(np.float64(1.0))
    assert is_cached(k) and cold([k]) == []


def test_the_compile_is_announced_once_and_only_when_it_happens(capsys):
    k = _fresh()
    with announcing_compiles(enabled=True):
        k(np.float64(1.0))
        k(np.float64(2.0))  # compiled: no second word
    err = capsys.readouterr().err
    assert err.count("compiling the ") == 1 and "once" in err and "later runs reuse" in err
    with announcing_compiles(enabled=True):
        k(np.float64(3.0))
    assert capsys.readouterr().err == ""
    with announcing_compiles(enabled=False):
        _fresh()(np.float64(1.0))
    assert capsys.readouterr().err == ""


def test_families_name_the_run_kernels():
    assert family(metrics_nb.__name__)[0] == "measure"
    assert family("undulate.mesh.intersect.broad_nb")[0] == "self-intersection"
    assert family("undulate.deform.human.volume_nb")[0] == "human deformation"
    assert family("elsewhere.kernels") == ("kernels", None)
