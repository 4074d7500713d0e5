"""Resurfacing a self-intersecting surface: the boundary of the solid it encloses.

The reference is exact: two thin plates crossing at right angles (a "+" in section, as
the fins of a low-poly toy fish cross at its tail) enclose the union of two boxes,
``2 (a b t) - a t^2``; their surface counts the shared bar twice (signed volume
``2 a b t``), and MeshFix's local repair removes the plates almost whole.
"""

import numpy as np
import pytest
import trimesh
from scipy.spatial import cKDTree

from undulate.mesh.measures import volume
from undulate.mesh.repair import prepare as P
from undulate.mesh.repair import repair
from undulate.mesh.repair.verdict import count_self_intersections, surface_defects

A, B, T = 3.0, 2.0, 0.2  # plate length, width, thickness
CELLS = 100  # the grid of these tests: A / 100 (the default L / 200 takes 8× the samples)


def crossing_plates(t=T):
    """Two a × b × t plates through each other along x: one surface of two shells."""
    p = trimesh.creation.box(extents=(A, B, t))
    q = trimesh.creation.box(extents=(A, t, B))
    V = np.r_[p.vertices, q.vertices].astype(float)
    F = np.r_[p.faces, q.faces + len(p.vertices)].astype(np.int64)
    return V, F


def union_volume(t=T):
    return 2 * A * B * t - A * t * t


def test_the_plates_cross_and_count_their_bar_twice():
    V, F = crossing_plates()
    assert count_self_intersections(V, F)[0] > 0
    assert volume(V, F) == pytest.approx(2 * A * B * T, rel=1e-12)


def test_resurface_encloses_the_union_within_a_cell():
    V, F = crossing_plates()
    V2, F2 = repair.resurface(V, F, cells=CELLS)
    assert not surface_defects(V2, F2)  # one closed, clean surface
    assert count_self_intersections(V2, F2)[0] == 0
    # marching cubes cuts each of the 24 sharp edges by under a cell: the volume within 1 %
    assert volume(V2, F2) == pytest.approx(union_volume(), rel=0.01)
    assert len(F2) == repair.RESURFACE_FACES


def test_resurface_volume_error_shrinks_with_the_grid():
    V, F = crossing_plates()
    err = [abs(volume(*repair.resurface(V, F, cells=n, faces=20000)) / union_volume() - 1)
           for n in (50, 100)]
    assert err[1] < 0.7 * err[0]


def test_remove_self_intersections_resurfaces_where_meshfix_cuts_the_body_away():
    V, F = crossing_plates()
    V1, F1, _ = repair.remove_intersections(V, F)  # MeshFix alone
    kept = abs(volume(V1, F1)) / union_volume() if len(F1) >= 4 else 0.0
    assert kept < 0.5
    V2, F2, step = P.remove_self_intersections(V, F, cells=CELLS)
    assert "resurfaced instead" in step.summary and step.changed
    assert volume(V2, F2) == pytest.approx(union_volume(), rel=0.01)
    assert count_self_intersections(V2, F2)[0] == 0


def test_a_local_repair_within_the_bound_is_kept():
    """A sphere whose pole is pushed through its south side: MeshFix changes the volume by
    about 1 %, within :data:`RESURFACE_ABOVE`, so its local repair stays: the surface away
    from the spike where it was (to MeshFix's single-precision round-off, 7e-7 here)."""
    ico = trimesh.creation.icosphere(subdivisions=3)
    V, F = np.asarray(ico.vertices, float).copy(), np.asarray(ico.faces, np.int64)
    V[int(np.argmax(V[:, 2]))] = [0.0, 0.0, -1.4]
    V2, F2, step = P.remove_self_intersections(V, F)
    assert "resurfaced" not in step.summary and step.changed
    assert count_self_intersections(V2, F2)[0] == 0
    assert abs(volume(V2, F2) / volume(V, F) - 1) < P.RESURFACE_ABOVE
    far = np.hypot(V[:, 0], V[:, 1]) > 0.6
    moved, _ = cKDTree(V2).query(V[far])
    assert moved.max() < 1e-6


def _plate_with_a_spike(depth):
    """A 1 × 1 × 0.1 plate (3,072 faces) with one top vertex pushed to ``z = -depth``:
    through the bottom face when ``depth`` > 0.05, a crossing of 16 face pairs."""
    p = trimesh.creation.box(extents=(1.0, 1.0, 0.1))
    V, F = np.asarray(p.vertices, float), np.asarray(p.faces, np.int64)
    for _ in range(4):
        V, F = repair.subdivide(V, F)
    top = np.flatnonzero((V[:, 2] > 0.04) & (np.abs(V[:, 0]) < 0.2) & (np.abs(V[:, 1]) < 0.2))
    V = V.copy()
    V[top[np.argmin(np.abs(V[top, 0]) + np.abs(V[top, 1]))], 2] = -depth
    return V, F


def test_a_straightened_body_keeps_only_a_local_repair(monkeypatch):
    """After straightening, crossings are repaired when MeshFix leaves the body clean within
    STRAIGHTENED_REPAIR of its volume, and left (for prepare to fall back) otherwise."""
    V, F = _plate_with_a_spike(0.08)
    assert count_self_intersections(V, F)[0] > 0
    steps = []
    V2, F2 = P._repaired_again(V, F, steps, "after straightening")
    assert not surface_defects(V2, F2)
    assert [s.name for s in steps] == ["self-intersections (after straightening)"]
    change = volume(V2, F2) / volume(V, F) - 1
    assert abs(change) <= P.STRAIGHTENED_REPAIR and f"{100 * change:+.3f} %" in steps[0].summary
    # the same crossing, with the bound below its change: left as it was
    steps = []
    monkeypatch.setattr(P, "STRAIGHTENED_REPAIR", abs(change) / 2)
    V3, F3 = P._repaired_again(V, F, steps, "after straightening")
    assert V3 is V and F3 is F and not steps


def test_the_grid_of_a_compact_body_is_capped_and_a_long_one_kept():
    cube = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])
    G, n, h = repair.resurface_grid(cube, 200)
    assert len(G) == np.prod(n) <= repair.RESURFACE_SAMPLES
    assert len(G) > 0.8 * repair.RESURFACE_SAMPLES        # coarsened no more than needed
    # x fastest, spacing h, the box inside the grid
    assert np.allclose(G[1] - G[0], [h, 0.0, 0.0])
    assert np.all(G.min(axis=0) < 0.0) and np.all(G.max(axis=0) > 1.0)
    fish = np.array([[0.0, 0.0, 0.0], [1.0, 0.2, 0.1]])
    G, n, h = repair.resurface_grid(fish, 200)
    assert h == pytest.approx(1.0 / 200)                   # below the cap: the cell asked for


def _capsule_with_flukes():
    """A capsule (length 2.6) with a thin plate (1.2 × 0.03 × 0.4) through its tail end,
    as a whale's flukes through its tail stock: 185 crossing pairs."""
    body = trimesh.creation.capsule(height=2.0, radius=0.3, count=[24, 24])
    plate = trimesh.creation.box(extents=[1.2, 0.03, 0.4])
    plate.apply_translation([0.0, 0.0, 1.25])
    plate = plate.subdivide().subdivide().subdivide()
    V = np.vstack([body.vertices, plate.vertices])
    F = np.vstack([body.faces, plate.faces + len(body.vertices)]).astype(np.int64)
    return V, F


def test_a_thin_part_cut_away_by_meshfix_is_resurfaced():
    # MeshFix removes the plate's crossing with its neighbourhood: a volume change under
    # RESURFACE_ABOVE, but much of the plate's surface gone
    V, F = _capsule_with_flukes()
    V1, F1, _ = repair.remove_intersections(V, F)
    assert abs(volume(V1, F1) / volume(V, F) - 1) < P.RESURFACE_ABOVE
    assert repair.lost_surface(V, F, V1, F1) > P.RESURFACE_LOST
    V2, F2, step = P.remove_self_intersections(V, F)
    assert "cut away" in step.summary and "resurfaced instead" in step.summary
    assert count_self_intersections(V2, F2)[0] == 0
    assert repair.lost_surface(V, F, V2, F2) < 0.5 * P.RESURFACE_LOST
    # the plate's tips are still there
    tips = V[np.abs(V[:, 0]) > 0.55]
    assert cKDTree(V2).query(tips)[0].max() < repair.LOST_DISTANCE * np.ptp(V, axis=0).max()


def test_lost_surface_counts_only_what_is_outside_and_gone():
    V, F = _capsule_with_flukes()
    assert repair.lost_surface(V, F, V, F) == 0.0
    # the capsule alone: the plate's outer surface is lost, the capsule's is not
    body = trimesh.creation.capsule(height=2.0, radius=0.3, count=[24, 24])
    share = repair.lost_surface(V, F, body.vertices, body.faces)
    a = trimesh.Trimesh(V, F, process=False).area_faces
    plate = np.arange(len(body.faces), len(F))
    assert 0.5 * a[plate].sum() / a.sum() < share < a[plate].sum() / a.sum()
