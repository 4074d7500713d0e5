"""Tests of the bench (``undulate bench``): its pairs, rounds, naive solver and figures.

No timing is asserted: only that every figure exists and every ratio is finite and positive.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from undulate.body.swimmer import swimmer_body
from undulate.deform.fish.fish import fish_deformation
from undulate.errors import ConfigError


@pytest.fixture(scope="module")
def swimmer():
    return swimmer_body()


# ------------------------------------------------------------------ bench
def test_bench_smoke(tmp_path):
    from undulate.bench.run import run_bench
    from undulate.commands import bench as command

    result = run_bench(5000, repeats=1, memory=False, log=lambda s: None)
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
    # the command: argument parsing and the JSON written
    import argparse

    p = argparse.ArgumentParser()
    command.add_args(p)
    args = p.parse_args(["--faces", "0", "--json", str(tmp_path / "b.json"),
                         "--plot", str(tmp_path / "b.png")])
    assert args.faces == 0 and args.memory and args.plot == tmp_path / "b.png"
    # the figure: bars green when met, red when not, at the pixel size asked for
    from matplotlib.image import imread

    from undulate.outputs.plots import plot_bench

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


class FakeClock:
    """``perf_counter`` and ``process_time`` of a machine where a call takes what it says.

    Put in place of the bench's ``time`` module, it makes the batch sizes and the pairing
    independent of the machine's load and of the scheduler (a real sleep of 5 ms can
    overrun by a scheduler slice on a loaded machine).
    """

    def __init__(self):
        self.now = 0.0

    def perf_counter(self) -> float:
        return self.now

    def process_time(self) -> float:
        return self.now

    def call(self, seconds: float, record: list, name: str):
        """A function that records ``name`` and takes ``seconds`` on this clock."""
        def fn():
            record.append(name)
            self.now += seconds
        return fn


def _one_ratio(reference, method, pairs, **kw):
    from undulate.bench.run import Paired, in_rounds

    return in_rounds({"x": Paired(reference, method, pairs, **kw)}, lambda s: None)["x"]


def test_paired_interleaves_and_takes_the_median_of_the_pair_ratios(monkeypatch):
    import undulate.bench.run as bench_run

    calls = []
    p = _one_ratio(lambda: calls.append("r"), lambda: calls.append("m"), 5)
    assert calls == ["r", "m"] * 6                       # one warm-up pair, then 5 pairs
    r = np.array(p["method_s"]) / np.array(p["reference_s"])
    assert p["pairs"] == len(r) == 5
    assert p["ratio"] == float(np.median(r))
    assert (p["min"], p["max"]) == (r.min(), r.max())
    assert p["q1"] == np.percentile(r, 25) and p["q3"] == np.percentile(r, 75)
    assert p["reference"] == float(np.median(p["reference_s"]))
    assert p["calls"] == [1, 1]
    # batches: each side called k times per pair, k set from one more (untimed) call,
    # and the calls of a pair merged by the share of its count each side has done
    # (the reference first on a tie), not one side's batch then the other's
    calls.clear()
    # a 15 us call against a 4 ms one, sides of 0.25 s, on a clock of their own (binary
    # fractions of a second, added exactly): the counts are 10,000 (the cap, for 16,384)
    # and 64 whatever the load of the machine
    clock = FakeClock()
    monkeypatch.setattr(bench_run, "time", clock)
    p = _one_ratio(clock.call(2**-16, calls, "r"), clock.call(2**-8, calls, "m"), 3,
                   min_seconds=0.25)
    k_r, k_m = p["calls"]
    assert (k_r, k_m) == (10_000, 64)  # the method's calls are the slower
    pair = [side for _, _, side in sorted([(i / k_r, 0, "r") for i in range(k_r)]
                                          + [(j / k_m, 1, "m") for j in range(k_m)])]
    assert calls == ["r", "m", "r", "m"] + pair * 3
    assert pair[:2] == ["r", "m"] and pair[-1] == "r"  # interleaved from the start
    assert p["cpu_min"] <= p["cpu_ratio"] <= p["cpu_max"]


def test_naive_solver_in_chunks_is_the_fish_pose_and_covers_its_sample_once(shuffled_trout):
    from undulate.bench.run import naive_fish_vertices, naive_in_chunks, naive_sample

    fd = fish_deformation(shuffled_trout)
    idx = naive_sample(shuffled_trout.n_vertices, 10, seed=3)
    whole = naive_fish_vertices(fd, 0.3, idx)
    # the direct port of (M3) and the solver along the backbone: two independent paths
    assert np.abs(whole - fd.pose(0.3).V[idx]).max() < 1e-9
    chunked = naive_in_chunks(fd, 0.3, idx, 4)
    assert np.array_equal(np.concatenate([chunked() for _ in range(4)]), whole)
    assert np.array_equal(np.concatenate([chunked() for _ in range(4)]), whole)


def test_paired_with_fixed_method_calls_makes_both_sides_as_long(monkeypatch):
    import undulate.bench.run as bench_run
    from undulate.bench.run import Paired

    calls, clock = [], FakeClock()
    monkeypatch.setattr(bench_run, "time", clock)  # the calls' times, not the machine's
    p = Paired(clock.call(2**-16, calls, "r"), clock.call(2**-9, calls, "m"), 2, method_calls=3)
    p.start()
    k_r, k_m = p.calls
    assert k_m == 3 and k_r == 3 * 2**7    # the reference side as long as 3 slow calls
    calls.clear()
    p.pair()
    assert calls.count("m") == 3 and calls.count("r") == k_r


def test_round_plan_gives_each_timing_its_pairs_spread_over_the_run():
    from undulate.bench.run import round_plan

    pairs = [21, 11, 7, 3, 1]
    plan = round_plan(pairs)
    assert len(plan) == 21
    for i, n in enumerate(pairs):
        rounds = [r for r, members in enumerate(plan) if i in members]
        assert len(rounds) == n, i
        # evenly spaced: no gap between its rounds (or to the run's ends) above R / n + 1
        gaps = np.diff([-1] + rounds + [21])
        assert gaps.max() <= 21 / n + 1, (i, rounds)
    assert round_plan([]) == []


def test_in_rounds_takes_turns_and_reports_a_timing_that_fails():
    from undulate.bench.run import Paired, in_rounds

    calls = []
    count = {"n": 0}

    def failing():
        count["n"] += 1
        if count["n"] > 3:  # warm-up and two pairs pass, then it breaks
            raise RuntimeError("gone")

    timings = {"a": Paired(lambda: calls.append("ar"), lambda: calls.append("am"), 3),
               "b": Paired(lambda: calls.append("br"), lambda: calls.append("bm"), 3),
               "c": Paired(lambda: None, failing, 3)}
    lines = []
    out = in_rounds(timings, lines.append)
    # warm-ups first, then one pair of each timing in turn
    assert calls == ["ar", "am", "br", "bm"] + ["ar", "am", "br", "bm"] * 3
    assert out["a"]["pairs"] == out["b"]["pairs"] == 3
    assert out["c"] == "error: RuntimeError: gone"
    assert any("c: error" in s for s in lines)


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


def test_peak_memory_child_starts_and_reports(tmp_path):
    # the subprocess imports the child by its module path: a run of a small cycle must
    # come back with its own peak memory
    from undulate.bench.run import start_peak_memory

    proc = start_peak_memory(2000, 3, tmp_path)
    out, err = proc.communicate(timeout=600)
    assert proc.returncode == 0, err
    rec = json.loads(out)
    assert rec["frames"] == 3 and rec["peak_rss_bytes"] > rec["mesh_bytes"] > 0
