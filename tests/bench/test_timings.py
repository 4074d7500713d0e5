"""The bench's timings at one size (:mod:`undulate.bench.timings`): the naive solver's sample."""

import numpy as np

from undulate.deform.fish.fish import fish_deformation


def test_naive_solver_in_chunks_is_the_fish_pose_and_covers_its_sample_once(shuffled_trout):
    from undulate.bench.timings import naive_fish_vertices, naive_in_chunks, naive_sample

    fd = fish_deformation(shuffled_trout)
    idx = naive_sample(shuffled_trout.n_vertices, 10, seed=3)
    whole = naive_fish_vertices(fd, 0.3, idx)
    # the direct port of (M3) and the solver along the backbone: two independent paths
    assert np.abs(whole - fd.pose(0.3).V[idx]).max() < 1e-9
    chunked = naive_in_chunks(fd, 0.3, idx, 4)
    assert np.array_equal(np.concatenate([chunked() for _ in range(4)]), whole)
    assert np.array_equal(np.concatenate([chunked() for _ in range(4)]), whole)
