"""The bandwidth passes and the floors (:mod:`undulate.bench.bandwidth`): what they compute.

No timing is asserted: the passes' results against plain numpy, the bytes they count,
the slices they split into, and the floor ratio against its closed form.
"""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest


def test_chunked_triad_is_the_numpy_expression_bit_for_bit():
    from undulate.bench.bandwidth import triad_pass, triad_reference

    rng = np.random.default_rng(1)
    b, c = rng.normal(size=10_001), rng.normal(size=10_001)
    a = np.full_like(b, np.nan)
    triad_pass(a, b, c, 2.5, chunk=1000)  # a chunk count that does not divide the length
    assert np.array_equal(a, triad_reference(b, c, 2.5))


def test_split_slices_cover_the_range_once_on_aligned_bounds():
    from undulate.bench.bandwidth import split_slices

    for n, parts in ((10_000, 2), (10_000, 3), (100, 4), (0, 2), (7, 1)):
        sl = split_slices(n, parts, align=64)
        assert len(sl) == parts
        idx = np.concatenate([np.arange(n)[s] for s in sl])
        assert np.array_equal(idx, np.arange(n)), (n, parts)
        assert all(s.start % 64 == 0 for s in sl[1:] if s.start < n)


def test_threaded_passes_do_what_the_single_thread_ones_do_and_count_stream_bytes():
    from undulate.bench.bandwidth import bandwidth_passes, copy_pass, threaded, triad_pass

    rng = np.random.default_rng(2)
    a, b, c = (rng.normal(size=5000) for _ in range(3))
    with ThreadPoolExecutor(max_workers=2) as pool:
        out = np.zeros_like(a)
        threaded(copy_pass, (a, out), pool, 2)()
        assert np.array_equal(out, a)
        one, two = np.zeros_like(a), np.zeros_like(a)
        triad_pass(one, b, c)
        threaded(triad_pass, (two, b, c), pool, 2)()
        assert np.array_equal(one, two)
        passes = bandwidth_passes(8 * 1000, pool, 2)
        for fn, _ in passes.values():
            fn()
    assert {k: v[1] for k, v in passes.items()} == {
        "copy": 16_000, "copy_threaded": 16_000, "triad": 24_000, "triad_threaded": 24_000}


def test_step_bytes_and_the_floor_ratio():
    from undulate.bench.bandwidth import floor_ratio, step_bytes

    V, F = np.zeros((10, 3)), np.zeros((16, 3), np.int32)
    assert step_bytes(read=(V, F), written=(V, 80)) == {"read": 432, "written": 320,
                                                       "total": 752}
    # a step of 3 reference passes on a body whose pass takes 2 of the swimmer's, a
    # bandwidth pass of half a reference pass moving 1000 bytes, the step 250 bytes:
    # floor = 250/1000 * 0.5 ref_sw, step = 3 * 2 ref_sw, so step/floor = 48
    assert floor_ratio(3.0, 2.0, 0.5, 1000, 1.0, 250) == pytest.approx(48.0, rel=1e-15)
    assert floor_ratio(None, 2.0, 0.5, 1000, 1.0, 250) is None
