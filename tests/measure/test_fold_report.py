"""Fold guidance: places along the body, the reason and the remedies."""

import dataclasses
import math

import numpy as np
import pytest

import undulate
from undulate.deform.fish.fish import FOLD_GRID
from undulate.errors import ConfigError
from undulate.measure.fold_report import (
    FoldPlace,
    fold_guidance,
    fold_places,
    merge_places,
    part_codes,
    side_name,
)
from undulate.vocabulary import FISH_PARTS


def test_places_group_by_side_and_gap():
    x = np.array([0.97, 0.98, 1.00, 0.50, 0.51, 0.97])
    side = np.array([1, 1, 1, 1, 1, -1])
    kw = np.array([1.1, 1.8, 1.2, 1.05, 1.0, 1.3])
    w0 = np.array([0.02, 0.03, 0.02, 0.01, 0.01, 0.025])
    places = fold_places(x, side, kw, w0=w0, t=0.25)
    assert [(p.x_lo, p.x_hi, p.side, p.count) for p in places] == [
        (0.50, 0.51, 1, 2), (0.97, 0.97, -1, 1), (0.97, 1.00, 1, 3)]
    tail = places[-1]
    assert tail.kw == 1.8 and tail.w0 == 0.03
    assert tail.radius == pytest.approx(0.03 / 1.8)  # w0 / (κ w0) at the worst vertex
    assert tail.times == (0.25,)


def test_merge_over_frames():
    a = fold_places([0.97, 0.99], [1, 1], [1.2, 1.5], w0=[0.02, 0.03], t=0.0)
    b = fold_places([0.98, 1.0], [1, 1], [2.0, 1.1], w0=[0.02, 0.02], t=0.5)
    c = fold_places([0.30], [-1], [1.01], w0=[0.01], t=0.5)
    m = merge_places(a + b + c)
    assert len(m) == 2
    tail = [p for p in m if p.side == 1][0]
    assert (tail.x_lo, tail.x_hi, tail.kw, tail.times) == (0.97, 1.0, 2.0, (0.0, 0.5))


def test_message_names_place_reason_and_remedies():
    places = fold_places([0.97, 0.985, 1.0], [1, 1, 1], [1.6, 1.7, 2.0], w0=[0.04, 0.045, 0.05],
                         t=0.25)
    lines = fold_guidance(places, w=1, other_reach=[0.004], came_bent=False)
    assert lines[0].startswith("folds at x/L = 0.97-1.00 on the right (+y) side (3 vertices at "
                               "t = 0.25)")
    assert "kappa*w0 reached 2 >= 1" in lines[0]
    assert "further from the backbone than the bending radius" in lines[0]
    assert "(0.05 m against 0.025 m)" in lines[0]
    assert "reduce the amplitude to about 0.5 of the present one" in lines[1]
    # at the same curvature the part across the other plane gives κ n = 2 * 0.004 / 0.05
    assert 'bend in the dorsoventral plane (body.bend = "dorsoventral")' in lines[1]
    assert "kappa*n about 0.16 at the same curvature" in lines[1]
    assert "straighten" not in lines[1]


def test_message_dorsoventral_and_bent_model():
    lines = fold_guidance(fold_places([0.5], [-1], [1.25]), w=2, came_bent=True)
    assert "belly (-z) side" in lines[0]
    assert "reduce the amplitude to about 0.8" in lines[1]
    assert "bend in the lateral plane" in lines[1] and "straighten the model first" in lines[1]


def test_no_places_no_lines():
    assert fold_guidance((), w=1) == []


def test_on_a_folding_trout():
    # The built-in trout made 2.5 times as wide, with the (M1) amplitude tripled, folds on
    # the concave side; the guidance takes the fold check's own vertices and largest κ w0.
    trout = undulate.trout_body(triangles=5000)
    body = dataclasses.replace(trout, V=trout.V * np.array([1.0, 2.5, 1.0]))
    wave = undulate.trout_wave(a=3 * 0.023, b=3 * 0.2573)
    d = undulate.fish_deformation(body, wave, method="length-corrected")
    fc = d.fold_check(0.25)
    assert fc.folded
    # the vertices themselves, as the run would pass them
    Xs = np.linspace(d.X_lo, d.X_hi, FOLD_GRID)
    Xt = Xs + d.frame_table(0.25).correction(Xs)
    fx, fxx = wave.derivative(1)(Xt, 0.25), wave.derivative(2)(Xt, 0.25)
    kappa = fxx / (1 + fx**2) ** 1.5
    w0 = d.V0[:, 1]
    kw = np.interp(d._X0, Xs, kappa) * w0
    bad = kw >= 1
    assert bad.sum() == fc.n_vertices
    places = fold_places(body.V[bad, 0] / 0.40, np.sign(w0[bad]), kw[bad], w0=w0[bad], t=0.25)
    lines = fold_guidance(places, w=1)
    assert all(p.kw >= 1 for p in places)
    assert math.isclose(max(p.kw for p in places), fc.max_kw, rel_tol=1e-9)
    assert any("folds at x/L" in line for line in lines)
    assert lines[-1].startswith("to avoid it: reduce the amplitude to about")


@pytest.mark.parametrize("w", [0, 3])
def test_bad_plane(w):
    with pytest.raises(ConfigError):
        side_name(w, 1)
    with pytest.raises(ConfigError):
        fold_guidance([FoldPlace(0.1, 0.2, 1, 1.1, 1)], w=w)


def test_mismatched_arrays():
    with pytest.raises(ConfigError, match="one value per vertex"):
        fold_places([0.1, 0.2], [1], [1.0, 1.1])


def test_a_place_is_named_by_its_part_and_a_fold_of_triangles_only_says_so():
    x = np.array([0.1, 0.3, 0.31, 0.95])
    parts = part_codes(x, [False, True, False, False], x_fix=0.2, bend_axis=1)
    assert [FISH_PARTS[i] for i in parts] == ["head", "fin", "body", "tail"]
    assert FISH_PARTS[part_codes([0.95], [False], x_fix=0.2, bend_axis=2)[0]] == "fluke"
    places = fold_places(x[1:3], [1, 1], [0.9, 0.8], w0=[0.1, 0.09], t=0.5, part=parts[1:3])
    assert len(places) == 1 and places[0].part == "fin" and places[0].mesh_only
    lines = fold_guidance(places, w=1, fins="bent")
    assert "on the right (+y) side, on the fin (2 vertices at t = 0.5)" in lines[0]
    assert "only triangles fold, kappa*w0 is at most 0.9 < 1" in lines[0]
    assert lines[1].startswith('to avoid it: carry the fin with the backbone\'s frame at its '
                               'root (method.fins = "carried"')
    assert "resample the mesh finer" in lines[1] and "of the present one" not in lines[1]
    # with the body's triangles, the count that splits each in four and keeps the shape
    assert ("undulate prepare --faces 72432: each triangle split in four, the shape kept"
            in fold_guidance(places, w=1, fins="carried", faces=18108)[1])
    # carried already: no carriage proposed; merged over frames the part is kept
    assert "method.fins" not in fold_guidance(places, w=1, fins="carried")[1]
    merged = merge_places(places + fold_places([0.32], [1], [1.2], part=[0]))
    assert merged[0].part == "fin" and not merged[0].mesh_only


def test_a_fold_of_sharp_edges_only_is_not_sent_to_a_finer_mesh():
    """Edges sharp in the model (146° prone) that crease, no face turned over: a rounder
    model, not ``--faces``, which keeps the edge; a face turned over keeps the old advice."""
    x, side, kw = [0.98, 0.99, 1.0], [1, 1, 1], [0.9, 0.85, 0.8]
    sharp = fold_places(x, side, kw, t=0.2, flipped=[False] * 3,
                        prone_crease_deg=[146.2, np.nan, 143.0])
    assert len(sharp) == 1 and sharp[0].crease_only and sharp[0].mesh_only
    assert sharp[0].prone_crease_deg == 146.2
    lines = fold_guidance(sharp, w=1, faces=11900)
    assert "no face turns over" in lines[0] and "up to 146 degrees" in lines[0]
    assert "past the crease angle, 150 degrees" in lines[0]
    assert lines[1].startswith("to avoid it: round the sharp edge in a modelling tool")
    assert "--faces" not in lines[1]
    turned = fold_places(x, side, kw, t=0.2, flipped=[False, True, False],
                         prone_crease_deg=[146.2, np.nan, 143.0])
    assert not turned[0].crease_only
    assert "--faces 47600" in fold_guidance(turned, w=1, faces=11900)[1]
    # a crease of an edge smooth in the model is the coarse mesh's, sharp or not merged
    smooth = fold_places(x, side, kw, flipped=[False] * 3, prone_crease_deg=[40.0] * 3)
    assert smooth[0].crease_only and "--faces 47600" in fold_guidance(smooth, w=1,
                                                                       faces=11900)[1]
    merged = merge_places(sharp + smooth)
    assert merged[0].crease_only and merged[0].prone_crease_deg == 146.2
    assert not merge_places(sharp + turned)[0].crease_only
    with pytest.raises(ConfigError, match="one value per vertex"):
        fold_places(x, side, kw, flipped=[False])
