"""Self-intersections are counted on the frame as written: ``metrics.csv`` = libigl on the file.

Each run below writes its frames, and every frame file is read back (binary or ASCII
STL, corners welded by :func:`undulate.mesh.io.stl.deduplicate`) and checked by libigl
alone (:func:`undulate.mesh.integrity.libigl_self_intersections`, the independent
reference): its count of non-adjacent intersecting pairs must be the one in
``metrics.csv``, and its pairs those the run's detector finds on the same frame.
Bodies: the built-in swimmer (24,812 triangles) with each human method, whose
rigid chain has pairs at the joints, and a trout whose flank is pierced by a spike
(pairs in every frame) with each fish method.  A few frames each (seconds); the
40-frame cycles at full size were compared once (docs/performance.md).
"""

import csv
import dataclasses

import numpy as np
import pytest

from undulate.body.build import build_body
from undulate.body.trout import trout_body
from undulate.config import validate
from undulate.cycle import run_cycle
from undulate.deform.build import build_deformation
from undulate.deform.fish.fish import fish_deformation
from undulate.job import job_options
from undulate.measure.metrics import frame_intersections
from undulate.measure.prone import written_vertices
from undulate.mesh.integrity import libigl_self_intersections, self_intersections
from undulate.mesh.io.stl import deduplicate, read_stl
from undulate.motion.wave import trout_wave
from undulate.pipeline import run_job
from undulate.vocabulary import FISH_METHODS, HUMAN_METHODS


def libigl_on_file(path):
    """The file's corners, and libigl's pairs on it (non-adjacent; all) after welding.

    STL stores float32: binary exactly, ASCII as the shortest decimal of each float32
    value, which reads back to it in float32 (a float64 parse of the decimal lies
    within half a float32 spacing of it).
    """
    T = read_stl(path).triangles.astype(np.float32).astype(np.float64)
    V, F = deduplicate(T)
    assert len(V) == len(np.unique(T.reshape(-1, 3), axis=0))
    return T, len(V), libigl_self_intersections(V, F), libigl_self_intersections(
        V, F, include_adjacent=True)


def check_run(tmp_path, settings, body, deformation, frames, **options):
    """Run, then compare every frame file with metrics.csv and the detector; the counts."""
    out = tmp_path / "run"
    result, summary = run_job(settings, job_options(settings, out=out, frames=frames,
                                                    intersections="all", **options),
                              body=body, deformation=deformation)
    assert summary["self_intersections_precision"] == "float32"
    rows = list(csv.DictReader((out / "metrics.csv").open()))
    files = sorted((out / "frames").glob("frame_*.stl"))
    assert len(rows) == len(files) == frames
    counts = []
    for k, (row, path) in enumerate(zip(rows, files, strict=True)):
        T, n_vertices, (n_file, pairs_file), (n_all, _) = libigl_on_file(path)
        V = deformation.pose(result.metrics[k].t).V
        W = written_vertices(body, V, "float32")
        assert np.array_equal(T, W[body.F])          # the detector's input is the file's
        assert n_vertices == body.n_vertices        # no two vertices met in float32
        assert int(float(row["self_intersections"])) == n_file, (k, path.name)
        assert int(float(row["self_intersections_adjacent"])) == n_all - n_file
        assert result.metrics[k].self_intersections == n_file
        n, pairs = frame_intersections(result.reference, body, V)
        assert n == n_file and np.array_equal(pairs, pairs_file)
        counts.append(n_file)
    return counts


@pytest.fixture(scope="module")
def human_settings():
    return {m: validate({"body": {"kind": "human"}, "method": {"name": m}})
            for m in HUMAN_METHODS}


@pytest.fixture(scope="module")
def swimmer(human_settings):
    return build_body(human_settings["rigid"])


@pytest.mark.parametrize("method", HUMAN_METHODS)
def test_swimmer_frames_as_written(tmp_path, method, human_settings, swimmer):
    settings = human_settings[method]
    d = build_deformation(swimmer, settings)
    counts = check_run(tmp_path, settings, swimmer, d, frames=4)
    if method == "rigid":
        assert min(counts) > 0       # the rigid chain's parts cross at the joints


def pierced_trout():
    """The trout with one flank vertex pushed through to the other flank."""
    body = trout_body(triangles=4000)
    V = body.V.copy()
    mid = np.abs(V[:, 0] - 0.5 * (V[:, 0].min() + V[:, 0].max())) < 0.02
    k = int(np.flatnonzero(mid)[np.argmax(V[mid, 1])])
    V[k, 1] = -1.5 * V[k, 1]
    return dataclasses.replace(body, V=V)


@pytest.mark.parametrize("method", FISH_METHODS)
def test_trout_frames_as_written(tmp_path, method):
    body = pierced_trout()
    d = fish_deformation(body, trout_wave(), method=method)
    counts = check_run(tmp_path, validate({}), body, d, frames=3)
    assert min(counts) > 0           # the spike crosses the other flank in every frame


def test_ascii_stl_is_counted_as_float32_too(tmp_path, human_settings, swimmer):
    settings = human_settings["rigid"]
    d = build_deformation(swimmer, settings)
    counts = check_run(tmp_path, settings, swimmer, d, frames=1, formats=("stl",))
    assert counts[0] > 0
    ascii_settings = validate({"body": {"kind": "human"}, "method": {"name": "rigid"},
                               "output": {"stl": "ascii"}})
    assert check_run(tmp_path / "ascii", ascii_settings, swimmer, d, frames=1) == counts


def test_rounding_to_float32_changes_the_count_and_the_float32_one_is_kept():
    """A corner 1e-9 above another face: apart in float64, touching once rounded to float32.

    Face 0 lies in ``z = 1``; face 1's lowest corner is at ``z = 1 + 1e-9`` over its
    inside.  float32 spaces values in [1, 2) by 2**-23 (1.2e-7), so that corner rounds to
    ``z = 1`` and touches face 0: libigl reports the pair on the float32 coordinates only.
    """
    V = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [0.0, 1.0, 1.0],
                  [0.2, 0.2, 1.0 + 1e-9], [0.3, 0.2, 2.0], [0.2, 0.3, 2.0]])
    F = np.array([[0, 1, 2], [3, 4, 5]])
    assert libigl_self_intersections(V, F)[0] == 0
    assert libigl_self_intersections(V, F, precision="float32")[1].tolist() == [[0, 1]]
    assert self_intersections(V, F)[0] == 0
    assert self_intersections(V, F, precision="float32")[1].tolist() == [[0, 1]]


def test_the_cycle_counts_at_the_precision_asked(human_settings, swimmer):
    d = build_deformation(swimmer, human_settings["rigid"])
    V = d.pose(0.0).V
    for precision in ("float32", "float64"):
        n, _ = libigl_self_intersections(written_vertices(swimmer, V, precision), swimmer.F)
        r = run_cycle(swimmer, d, frames=1, intersections="all", precision=precision)
        assert r.metrics[0].self_intersections == n > 0
        assert r.summary()["self_intersections_precision"] == precision


def test_float64_formats_are_counted_in_float64(tmp_path, human_settings, swimmer):
    settings = human_settings["rigid"]
    d = build_deformation(swimmer, settings)
    out = tmp_path / "vtp"
    result, summary = run_job(settings, job_options(settings, out=out, frames=1,
                                                    formats=("vtp",), intersections="all"),
                              body=swimmer, deformation=d)
    assert summary["self_intersections_precision"] == "float64"
    W = swimmer.frame.to_input(d.pose(0.0).V)       # the VTK file's Float64 points
    assert result.metrics[0].self_intersections == libigl_self_intersections(W, swimmer.F)[0]


def test_the_fast_count_is_libigls_with_and_without_adjacent_pairs(human_settings, swimmer):
    V = build_deformation(swimmer, human_settings["rigid"]).pose(0.3).V
    for adjacent in (False, True):
        n, pairs = self_intersections(V, swimmer.F, include_adjacent=adjacent)
        n_ref, pairs_ref = libigl_self_intersections(V, swimmer.F, include_adjacent=adjacent)
        assert n == n_ref and np.array_equal(pairs, pairs_ref)
