"""Mesh refinement (:mod:`undulate.body.refine`): closed-form subdivision, conforming splits."""

import numpy as np
import pytest

from undulate.body.refine import refine_to, refined_body, split_edges, subdivide
from undulate.body.swimmer import swimmer_body
from undulate.errors import ConfigError
from undulate.mesh.integrity import self_intersections
from undulate.mesh.measures import area, volume
from undulate.mesh.topology import edge_faces, edge_table


def _octahedron():
    V = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], float)
    F = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    return V, F


@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


def test_subdivide_octahedron_closed_form():
    # 1 -> 4 split: 8 faces -> 32, 12 edges -> 24 (+12 midpoints) -> V = 6 + 12; Euler 2.
    V, F = _octahedron()
    V2, F2, src = subdivide(V, F)
    assert (len(V2), len(F2)) == (18, 32)
    assert len(V2) - len(edge_table(F2)[0]) + len(F2) == 2
    edge_faces(F2)  # closed manifold
    assert volume(V2, F2) == pytest.approx(4 / 3, rel=1e-14)  # the same polyhedron
    assert area(V2, F2) == pytest.approx(area(V, F), rel=1e-14)
    assert np.all(src < 6)


@pytest.mark.parametrize("frac", [0.1, 0.5, 0.9])
def test_partial_split_is_conforming_and_oriented(frac):
    V, F = _octahedron()
    V, F, _ = subdivide(V, F)
    rng = np.random.default_rng(1)
    marked = rng.random(len(edge_table(F)[0])) < frac
    V2, F2, _ = split_edges(V, F, marked)
    assert len(F2) == len(F) + 2 * marked.sum()
    edge_faces(F2)  # raises on a hanging vertex (an edge with one face)
    assert volume(V2, F2) == pytest.approx(volume(V, F), rel=1e-13)  # orientation kept
    assert area(V2, F2) == pytest.approx(area(V, F), rel=1e-13)


def test_refine_to_count_and_labels(swimmer):
    body = refined_body(swimmer, 3 * swimmer.n_faces + 7, seed=2)
    assert body.n_faces in (3 * swimmer.n_faces + 7, 3 * swimmer.n_faces + 6)
    assert body.vertex_parts.shape == (body.n_vertices,)
    assert volume(body.V, body.F) == pytest.approx(volume(swimmer.V, swimmer.F), rel=1e-12)
    # the permutation is not the identity, and the original vertices are still there
    assert not np.array_equal(body.V[: swimmer.n_vertices], swimmer.V)
    assert len(np.unique(np.vstack([body.V, swimmer.V]), axis=0)) == body.n_vertices


def test_refine_to_rejects_coarsening():
    V, F = _octahedron()
    with pytest.raises(ConfigError, match="only adds"):
        refine_to(V, F, 4)


def test_refined_swimmer_still_clean(swimmer):
    body = refined_body(swimmer, 2 * swimmer.n_faces, seed=0)
    assert self_intersections(body.V, body.F)[0] == 0
