"""Tests of the whole bench (``undulate bench``): its figures, ratios, bounds and peak memory.

No timing is asserted: only that every figure exists and every ratio is finite and positive.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from undulate.bench.run import bench_table
from undulate.body.swimmer import swimmer_body
from undulate.errors import ConfigError


@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


@pytest.fixture(scope="module")
def small_bench():
    """The full bench (one repeat) at a small size, without the memory cycle.

    The tests read the keys and the pair sets, not the times: see :func:`few_calls`.
    """
    from undulate.bench.run import run_bench

    with pytest.MonkeyPatch.context() as mp:
        few_calls(mp)
        return run_bench(5000, repeats=1, memory=False, log=lambda s: None)


def few_calls(mp):
    """Each side of a pair one call, the naive solver on 2 vertices in 2 calls (keys, not times).

    The naive side otherwise spans 64 vertices, and the fish side as long takes
    hundreds of frames a pair.
    """
    import undulate.bench.timings as timings

    mp.setattr(timings, "SIDE_SECONDS", 0.0)
    mp.setattr(timings, "NAIVE_SAMPLE", 2)
    mp.setattr(timings, "NAIVE_CHUNKS", 2)


# ------------------------------------------------------------------ bench
def test_bench_smoke(tmp_path, small_bench):
    from undulate.commands import bench as command

    result = small_bench
    keys = ("fish_over_reference", "skin_over_reference", "measures_over_reference",
            "naive_over_fish", "skin_over_igl_lbs", "stl_write_over_tofile")
    for k in keys:
        v = result["ratios"][k]
        assert v is not None and np.isfinite(v) and v > 0, k
    for k in ("reference_pass", "fish_length_corrected", "skin_stretched", "measures",
              "self_intersections", "self_intersections_igl", "self_intersections_plan",
              "naive_fish", "igl_lbs", "stl_write", "stl_tofile",
              "stl_write_same_name", "stl_tofile_same_name", "layout_swimmer", "hybrid_spine"):
        assert result["figures"][k] > 0, k
    assert result["figures"]["igl_lbs_vs_skin_max_m"] < 0.05  # same bones, other blend
    # the detector's pair sets are libigl's on the bench bodies, the rigid swimmer's nonempty
    sets = result["figures"]["self_intersections_pair_sets"]
    assert set(sets) == {"swimmer_skin", "swimmer_rigid", "trout"}
    assert all(c["identical"] for c in sets.values()) and result["figures"][
        "self_intersections_identical"] is True
    assert sets["swimmer_rigid"]["pairs"] > 0
    assert set(result["targets"]) >= set(keys) | {"self_intersections_over_reference",
                                                  "self_intersections_over_igl"}
    # every ratio of two timings is the median of its interleaved pairs, spread beside it
    for name, sp in result["spread"].items():
        assert result["ratios"][name] == sp["ratio"], name
        assert sp["min"] <= sp["q1"] <= sp["ratio"] <= sp["q3"] <= sp["max"], name
    assert {k for k in result["ratios"] if k.endswith("_over_reference")} <= set(result["spread"])
    assert result["spread"]["self_intersections_over_igl"]["pairs"] == 3  # at least SLOW_PAIRS
    for when in ("before", "after"):
        load = result["load"][when]
        assert len(load["loadavg"]) == 3 and 0.0 <= load["cpu_busy"] <= 1.0
        assert 0.0 <= load["cpu_steal"] <= 1.0
    assert 0.0 <= result["figures"]["rounds_cpu_steal"] <= 1.0
    json.dumps(result)
    # the floors: the bandwidth passes ran, each step has bytes and a ratio to its floor
    bw = result["bandwidth"]
    assert set(bw["passes"]) == {"copy", "copy_threaded", "triad", "triad_threaded"}
    assert bw["floor_pass"] in bw["passes"] and bw["bytes_per_s"] > 0
    assert bw["passes"]["triad"]["bytes"] == 3 * result["figures"]["swimmer_vertices"] * 24
    fb = result["figures"]["floor_bytes"]
    nv = result["figures"]["swimmer_vertices"]
    assert fb["skin"] == {"read": 24 * nv, "written": 32 * nv, "total": 56 * nv}
    assert fb["volume_corrected"]["read"] > fb["skin"]["read"]  # the faces too
    for step in ("reference_pass", "fish", "rigid", "skin", "volume_corrected", "hybrid",
                 "measures", "self_intersections"):
        v = result["ratios"][f"{step}_over_floor"]
        assert v is not None and np.isfinite(v) and v > 0, step
    # a floor ratio is its step's paired ratio times one factor: the spread scales alike
    sp = result["spread"]["skin_over_floor"]
    f = sp["ratio"] / result["spread"]["skin_over_reference"]["ratio"]
    assert sp["q3"] == pytest.approx(f * result["spread"]["skin_over_reference"]["q3"])
    assert result["targets"]["hybrid_over_floor"]["target"] == "<= 3"
    blas = result["blas"]
    assert set(blas["environment"]) >= {"OPENBLAS_CORETYPE", "OPENBLAS_L2_SIZE"}
    assert "BLAS:" in bench_table(result)
    # the command: argument parsing and the JSON written
    import argparse

    p = argparse.ArgumentParser()
    command.add_args(p)
    args = p.parse_args(["--faces", "0", "--json", str(tmp_path / "b.json"),
                         "--plot", str(tmp_path / "b.png")])
    assert args.faces == 0 and args.memory and args.plot == tmp_path / "b.png"
    # the figure: bars green when met, red when not, at the pixel size asked for
    from matplotlib.image import imread

    from undulate.outputs.figures.curves import plot_bench

    def red_and_green(path):
        img = imread(path)[..., :3]
        red = (img[..., 0] > 0.75) & (img[..., 1] < 0.3) & (img[..., 2] < 0.3)
        green = (img[..., 1] > 0.55) & (img[..., 0] < 0.3) & (img[..., 2] < 0.3)
        return img.shape[:2], int(red.sum()), int(green.sum())

    read_back = json.loads(json.dumps(result))  # the figure is drawn from the JSON too
    for tg in read_back["targets"].values():    # colours by "met", not by this machine's load
        tg["met"] = True
    shape, red, green = red_and_green(plot_bench(read_back, tmp_path / "a.png"))
    assert shape == (440, 1260) and green > 1000
    flagged = json.loads(json.dumps(result))
    for tg in flagged["targets"].values():
        tg["met"] = False
    _, red2, green2 = red_and_green(plot_bench(flagged, tmp_path / "c.png"))
    assert red2 > 1000 and green2 < green // 10 and red2 > red


def test_plot_alone_names_the_default_file():
    import argparse

    from undulate.commands import bench as command

    p = argparse.ArgumentParser()
    command.add_args(p)
    assert p.parse_args(["--plot"]).plot == command.DEFAULT_PLOT == Path("bench.png")
    assert p.parse_args(["--plot", "b.png", "--scaling"]).plot == Path("b.png")
    assert p.parse_args(["--plot", "--scaling"]).scaling and p.parse_args([]).plot is None


def test_quick_bench_gives_every_key_of_the_full_bench(small_bench, monkeypatch):
    from undulate.bench.run import QUICK_MEMORY_FRAMES, QUICK_REPEATS, TARGETS, run_bench

    few_calls(monkeypatch)
    quick = run_bench(5000, quick=True, log=lambda s: None)
    # the memory cycle ran in its subprocess (imported by its module path) and reported
    fig = quick["figures"]
    assert fig["peak_rss_bytes"] > fig["memory_cycle_mesh_bytes"] > 0
    assert QUICK_MEMORY_FRAMES < 100
    assert quick["quick"] is True and quick["repeats"] == QUICK_REPEATS
    assert quick["pairs"] < 4 * 12 + 1
    # every ratio, figure and spread of the full bench, and the memory cycle's ratio
    assert set(quick["ratios"]) == set(small_bench["ratios"]) | {"peak_rss_over_mesh_bytes"}
    assert set(quick["ratios"]) >= set(TARGETS) - {"per_triangle_1m_over_100k"}
    assert set(quick["spread"]) == set(small_bench["spread"])
    assert set(quick["figures"]) >= set(small_bench["figures"])
    assert set(quick["targets"]) == set(small_bench["targets"]) | {"peak_rss_over_mesh_bytes"}
    for name, sp in quick["spread"].items():  # its spread: the quartiles of its pairs
        assert sp["q1"] <= sp["ratio"] <= sp["q3"], name
    assert "quick:" in bench_table(quick)


def test_bench_and_compare_sizes_are_bounded():
    import argparse

    from undulate.bench.run import MAX_BENCH_FACES, run_bench
    from undulate.commands import compare
    from undulate.limits import MAX_TRIANGLES

    with pytest.raises(ConfigError, match=f"at most {MAX_BENCH_FACES:,} triangles"):
        run_bench(MAX_BENCH_FACES + 1, memory=False, log=lambda s: None)
    with pytest.raises(ConfigError, match="at least 1000"):
        run_bench(999, memory=False, log=lambda s: None)
    p = argparse.ArgumentParser()
    compare.add_args(p)
    for n, what in ((MAX_TRIANGLES + 1, "too large"), (10, "at least")):
        args = p.parse_args(["--triangles", str(n), "--out", "unused"])
        with pytest.raises(ConfigError, match=what):
            compare.run(args)


def test_lean_edge_table_equals_integrity(shuffled_trout, swimmer):
    from undulate.errors import MeshDefectError
    from undulate.mesh.topology import edge_face_table, edge_faces

    for body in (shuffled_trout, swimmer):
        e1, f1 = edge_faces(body.F)
        e2, f2 = edge_face_table(body.F)
        assert np.array_equal(e1, e2) and np.array_equal(f1, f2)
    with pytest.raises(MeshDefectError):
        edge_face_table(shuffled_trout.F[:-1])  # open surface: the integrity error


def test_scaling_reports_time_per_vertex_and_the_per_triangle_ratio():
    from undulate.bench.run import _scaling

    def size(faces, per_vertex):  # every figure linear in the vertices but the fish's
        nv = faces // 2
        fig = {"swimmer_faces": faces, "swimmer_vertices": nv, "trout_vertices": nv}
        for k in ("skin_stretched", "rigid", "volume_corrected", "hybrid", "measures",
                  "reference_pass", "skin_stretched_kernel", "measures_kernel"):
            fig[k] = per_vertex * nv
        fig["fish_length_corrected"] = fig["fish_length_corrected_kernel"] = 1e-3 + 1e-9 * nv
        return fig

    sizes = {n: size(n, 2e-9) for n in (10_000, 100_000, 1_000_000, 5_000_000)}
    sizes[5_000_000]["hybrid"] *= 1.25  # one step 25 % slower a vertex at 5 M
    out = _scaling(sizes)
    pv = out["per_vertex_ns"]
    assert set(pv) == {"10000", "100000", "1000000", "5000000"}
    assert pv["1000000"]["skin_stretched"] == pytest.approx(2.0)
    assert pv["5000000"]["hybrid"] == pytest.approx(2.5)
    assert pv["10000"]["fish_length_corrected"] > pv["5000000"]["fish_length_corrected"]
    assert out["per_triangle_1m_over_100k"] == pytest.approx(1.25)  # the worst shipped step


@pytest.mark.parametrize("option", ["--plot", "--json"])
def test_an_output_through_a_link_is_refused_before_any_timing(option, tmp_path, monkeypatch):
    import argparse

    from undulate.commands import bench as command
    from undulate.errors import OutputError

    own = tmp_path / "mine.txt"
    own.write_text("the user's own file")
    link = tmp_path / ("bench.png" if option == "--plot" else "bench.json")
    link.symlink_to(own)
    monkeypatch.chdir(tmp_path)
    p = argparse.ArgumentParser()
    command.add_args(p)
    args = p.parse_args([option] if option == "--plot" else [option, "bench.json"])
    monkeypatch.setattr(command, "run_bench", lambda *a, **k: pytest.fail("timed anyway"))
    with pytest.raises(OutputError, match="symbolic link"):
        command.run(args)
    assert own.read_text() == "the user's own file"
