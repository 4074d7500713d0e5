"""Self-intersections of the input mesh are kept apart from those the motion adds.

A trout whose flank is pierced by a spike (one vertex pushed through to the other
side) intersects itself before anything moves.  Moved by a wave of zero amplitude,
every frame is the prone mesh: all its pairs are the input's own, none is added, and
the run is clean (exit 0).  Moved by the trout wave, the pairs added are exactly the
frame's pairs that the prone mesh does not have.
"""

import dataclasses
import json

import numpy as np
import pytest

from undulate.body.trout import trout_body
from undulate.cycle import run_cycle
from undulate.deform.fish.fish import fish_deformation
from undulate.measure.metrics import added_pairs
from undulate.measure.prone import pair_keys
from undulate.mesh.integrity import self_intersections
from undulate.motion.wave import Wave, trout_wave


def pierced_trout():
    body = trout_body(triangles=4000)
    V = body.V.copy()
    mid = np.abs(V[:, 0] - 0.5 * (V[:, 0].min() + V[:, 0].max())) < 0.02
    k = int(np.flatnonzero(mid)[np.argmax(V[mid, 1])])      # on one flank (largest y)
    V[k, 1] = -1.5 * V[k, 1]                                  # through to the other flank
    return dataclasses.replace(body, V=V)


def test_pair_keys_are_order_free_and_added_pairs_exact():
    class Ref:
        intersecting_pairs = pair_keys(np.array([[5, 1], [2, 3]]), 10)

    assert np.array_equal(pair_keys(np.array([[1, 5], [5, 1], [3, 2]]), 10), [15, 23])
    got = added_pairs(Ref(), np.array([[5, 1], [3, 4], [2, 3], [4, 3]]), 10)
    assert got.tolist() == [[3, 4]]


def test_input_intersections_are_not_the_methods():
    body = pierced_trout()
    n0, pairs0 = self_intersections(body.V, body.F)
    assert n0 > 0                                            # the input's own defect
    still = fish_deformation(body, Wave.from_string("0*X*t"), method="length-corrected")
    r = run_cycle(body, still, frames=3, intersections="all")
    s = r.summary()
    assert s["self_intersections_prone"] == len(pair_keys(pairs0, body.n_faces))
    assert s["self_intersections_max"] == n0
    assert s["self_intersections_added_max"] == 0
    assert s["intersecting_frames"] == [] and s["defects"] == []
    assert all(m.self_intersections_added == 0 for m in r.metrics)


def test_added_pairs_of_a_moving_frame():
    body = pierced_trout()
    d = fish_deformation(body, trout_wave(), method="length-corrected")
    r = run_cycle(body, d, frames=4, intersections="all")
    prone = r.reference.intersecting_pairs
    for m in r.metrics:
        pose = d.pose(m.t)
        _, pairs = self_intersections(pose.V, body.F)
        keys = pair_keys(pairs, body.n_faces)
        assert m.self_intersections_added == int((~np.isin(keys, prone)).sum())
        assert 0 <= m.self_intersections_added <= m.self_intersections


def test_unchecked_frames_say_so():
    body = pierced_trout()
    still = fish_deformation(body, Wave.from_string("0*X*t"), method="length-corrected")
    r = run_cycle(body, still, frames=2, intersections="none")
    s = r.summary()
    assert s["self_intersections_prone"] is None
    assert all(m.self_intersections_added == -1 for m in r.metrics)


def test_cli_exit_status_only_for_added(tmp_path):
    """The same still run through the command line exits 0 and says what the input has."""
    pytest.importorskip("undulate.cli")
    from undulate.cli import main
    from undulate.mesh.io.stl import write_stl

    body = pierced_trout()
    mesh = tmp_path / "pierced.stl"
    write_stl(mesh, body.frame.to_input(body.V), body.F)
    cfg = tmp_path / "still.toml"
    cfg.write_text('[mesh]\npath = "pierced.stl"\naxial = "+x"\ndorsal = "+z"\n'
                   '[body]\nkind = "fish"\n'
                   '[motion]\nexpression = "0*X*t"\n[method]\nname = "length-corrected"\n')
    out = tmp_path / "out"
    assert main(["run", str(cfg), "--frames", "2", "--out", str(out)]) == 0
    s = json.loads((out / "summary.json").read_text())
    assert s["self_intersections_prone"] > 0 and s["self_intersections_added_max"] == 0
    header = (out / "metrics.csv").read_text().splitlines()[0].split(",")
    assert "self_intersections_added" in header
