"""undulate.mesh.arrays: the unsigned view of index arrays."""

import numpy as np
import pytest

from undulate.mesh.arrays import unsigned_indices


@pytest.mark.parametrize("dtype", [np.int16, np.int32, np.int64, np.uint32])
def test_unsigned_indices_keeps_width_values_and_memory(dtype):
    a = np.array([[0, 7, 300], [5, 1, 2]], dtype=dtype)
    u = unsigned_indices(a)
    assert u.dtype.kind == "u" and u.dtype.itemsize == a.dtype.itemsize
    assert u.shape == a.shape and np.array_equal(u, a) and np.shares_memory(u, a)


def test_unsigned_indices_refuses_a_float_array():
    with pytest.raises(TypeError, match="integer array"):
        unsigned_indices(np.zeros((2, 3)))
