"""Ratios timed in interleaved pairs and run in rounds (:mod:`undulate.bench.pairs`).

The batch sizes and the pairing are checked on a clock of their own (:class:`FakeClock`),
never against the machine's time.
"""

from __future__ import annotations

import numpy as np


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
    from undulate.bench.pairs import Paired, in_rounds

    return in_rounds({"x": Paired(reference, method, pairs, **kw)}, lambda s: None)["x"]


def test_paired_interleaves_and_takes_the_median_of_the_pair_ratios(monkeypatch):
    import undulate.bench.pairs as bench_pairs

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
    monkeypatch.setattr(bench_pairs, "time", clock)
    p = _one_ratio(clock.call(2**-16, calls, "r"), clock.call(2**-8, calls, "m"), 3,
                   min_seconds=0.25)
    k_r, k_m = p["calls"]
    assert (k_r, k_m) == (10_000, 64)  # the method's calls are the slower
    pair = [side for _, _, side in sorted([(i / k_r, 0, "r") for i in range(k_r)]
                                          + [(j / k_m, 1, "m") for j in range(k_m)])]
    assert calls == ["r", "m", "r", "m"] + pair * 3
    assert pair[:2] == ["r", "m"] and pair[-1] == "r"  # interleaved from the start
    assert p["cpu_min"] <= p["cpu_ratio"] <= p["cpu_max"]


def test_paired_with_fixed_method_calls_makes_both_sides_as_long(monkeypatch):
    import undulate.bench.pairs as bench_pairs
    from undulate.bench.pairs import Paired

    calls, clock = [], FakeClock()
    monkeypatch.setattr(bench_pairs, "time", clock)  # the calls' times, not the machine's
    p = Paired(clock.call(2**-16, calls, "r"), clock.call(2**-9, calls, "m"), 2, method_calls=3)
    p.start()
    k_r, k_m = p.calls
    assert k_m == 3 and k_r == 3 * 2**7    # the reference side as long as 3 slow calls
    calls.clear()
    p.pair()
    assert calls.count("m") == 3 and calls.count("r") == k_r


def test_round_plan_gives_each_timing_its_pairs_spread_over_the_run():
    from undulate.bench.pairs import round_plan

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
    from undulate.bench.pairs import Paired, in_rounds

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
