"""Ratios of two timings measured in interleaved pairs, the pairs of many ratios in rounds.

Absolute seconds depend on the machine; ratios against a reference computed in the
same process do much less.  Every ratio of two timings is measured in interleaved
pairs (reference, method, reference, method …, after one warm-up pair): the ratio is
the median of the pairs' ratios, and its spread (min, quartiles, max over the pairs)
is reported beside it, so that a load that comes and goes falls on both sides of each
pair (:class:`Paired`); the ratios' pairs run in rounds, one pair of each in turn
(:func:`in_rounds`), so that a slow stretch of the machine meets a few pairs of every
ratio rather than all of one.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


class Paired:
    """One ratio timed in interleaved pairs, a pair at a time.

    The state of a ratio whose pairs are spread over a run, between the pairs of
    other ratios (:func:`in_rounds`): its two functions, the calls per side and the
    times so far.  :meth:`start` runs one untimed warm-up pair, :meth:`pair` one
    timed pair, :meth:`result` gives the median of the pairs' ratios.

    Parameters
    ----------
    reference, method : callable
        The two sides of the ratio, called without arguments.
    pairs : int
        Timed pairs wanted.
    min_seconds : float
        Each side of a pair calls its function ``k`` times, ``k`` set once from one
        warm call so that the side lasts at least this long (s); the side's time is
        the batch's over ``k``.
    method_calls : int, optional
        Calls of ``method`` per pair, fixed (a method that does one share of its work
        per call, :func:`naive_in_chunks`); the reference's ``k`` is then set so that
        its side lasts as long as one warm batch of them.

    Notes
    -----
    Within a pair the calls of the two sides alternate one by one, in proportion to
    their counts (``r m r m r r m`` …), and each call is timed alone, so a load that
    comes and goes, or a machine whose speed changes from one call to the next, slows
    both sides of the pair alike; the median of the pairs' ratios drops the pairs it
    distorted most.  On a machine with more runnable processes than cores a call of a
    few milliseconds either gets a core for its whole length or waits a scheduler
    slice, so single calls are not paired fairly; sides of ``min_seconds`` spread each
    over many slices.  (Running the side's batch whole, then the other's, left each
    side's 0.2 s to a different state of the machine: on a quiet machine two runs read
    the volume-corrected frame 1.39 and 2.10 reference passes.)
    """

    def __init__(self, reference: Callable[[], object], method: Callable[[], object],
                 pairs: int, *, min_seconds: float = 0.0, method_calls: int | None = None):
        self.reference, self.method = reference, method
        self.pairs = max(int(pairs), 1)
        self.min_seconds = float(min_seconds)
        self.method_calls = method_calls
        self.calls = [1, 1]
        self.wall: list = [[], []]  # [side] seconds per call, one entry a pair
        self.cpu: list = [[], []]

    def start(self) -> None:
        """The untimed warm-up pair (compilation, caches, first-touch allocation); ``k``."""
        self.reference()
        self.method()
        if self.method_calls is not None:
            k = max(int(self.method_calls), 1)
            t0 = time.perf_counter()
            for _ in range(k):
                self.method()
            self.calls = [self._calls(self.reference, time.perf_counter() - t0), k]
        elif self.min_seconds > 0:
            self.calls = [self._calls(self.reference, self.min_seconds),
                          self._calls(self.method, self.min_seconds)]

    @staticmethod
    def _calls(fn, seconds: float) -> int:
        t0 = time.perf_counter()
        fn()
        took = max(time.perf_counter() - t0, 1e-9)
        return int(min(max(np.ceil(seconds / took), 1), 10_000))

    def pair(self) -> None:
        """Time one pair: the two sides' calls merged one by one in proportion.

        The side further from its count goes next (``r m r m r r m`` …, the reference
        first on a tie), each call timed alone, so both sides meet the same moments of
        a machine whose speed changes within the pair.
        """
        k_ref, k_m = self.calls
        spent = [[0.0, 0.0], [0.0, 0.0]]  # [side][wall, cpu]
        done = [0, 0]
        while done[0] < k_ref or done[1] < k_m:
            side = 0 if done[1] >= k_m or (done[0] < k_ref
                                            and done[0] * k_m <= done[1] * k_ref) else 1
            w0, c0 = time.perf_counter(), time.process_time()
            (self.reference if side == 0 else self.method)()
            spent[side][0] += time.perf_counter() - w0
            spent[side][1] += time.process_time() - c0
            done[side] += 1
        for side, k in ((0, k_ref), (1, k_m)):
            self.wall[side].append(spent[side][0] / k)
            self.cpu[side].append(spent[side][1] / k)

    def result(self) -> dict:
        """The median of the pair ratios and its spread.

        Returns
        -------
        dict
            ``reference`` and ``method``: the median seconds per call of each side;
            ``ratio``: the median of ``method_i / reference_i`` over the pairs ``i``;
            ``min``, ``q1``, ``q3``, ``max``: their spread; ``pairs``; ``calls``: ``k``
            of each side; ``cpu_ratio``, ``cpu_min``, ``cpu_max``: the same on the
            process's CPU time (``time.process_time``, all its threads), which does not
            count the time the process waited for a core; ``reference_s`` and
            ``method_s``: every pair's wall seconds per call.
        """
        ref_t, m_t = np.array(self.wall[0]), np.array(self.wall[1])
        r = m_t / ref_t
        rc = np.array(self.cpu[1]) / np.maximum(np.array(self.cpu[0]), 1e-12)
        out = spread_of(r, float(np.median(ref_t)), float(np.median(m_t)))
        out.update(calls=list(self.calls), cpu_ratio=float(np.median(rc)),
                   cpu_min=float(rc.min()), cpu_max=float(rc.max()),
                   reference_s=[float(x) for x in ref_t], method_s=[float(x) for x in m_t])
        return out


def round_plan(pairs: list[int]) -> list[list[int]]:
    """Which timings run a pair in each round: timing ``i``'s ``pairs[i]`` spread evenly.

    Over ``R = max(pairs)`` rounds, timing ``i`` runs in round ``r`` when
    ``floor((r + 1) n_i / R) > floor(r n_i / R)``: every timing gets exactly its
    pairs, the ones with fewer spaced across the whole run rather than bunched at
    its start.
    """
    R = max(pairs, default=0)
    return [[i for i, n in enumerate(pairs) if ((r + 1) * n) // R > (r * n) // R]
            for r in range(R)]


def in_rounds(timings: dict[str, Paired], log: Callable[[str], None] = print) -> dict:
    """Run the pairs of every timing in rounds, one pair of each in turn; their results.

    A ratio whose pairs all ran in a row had them all in one stretch of the machine's
    state, and a slow stretch of half a minute (another process on one of two cores,
    a neighbour on the host) moved the whole median: two back-to-back runs read the
    measure pass 2.63 and 3.61 reference passes, its CPU-time ratio 4.45 and 4.53.
    In rounds, such a stretch falls on one or two pairs of each ratio, which the
    median drops.  Each timing warms up (:meth:`Paired.start`) before the first
    round; one that raises, there or in a pair, is reported and left out.

    Returns
    -------
    dict
        ``name: result`` (:meth:`Paired.result`) of the timings that ran, and
        ``name: "error: …"`` for those that raised.
    """
    out: dict = {}
    live = {}
    for name, p in timings.items():
        try:
            p.start()
            live[name] = p
        except Exception as exc:  # report, do not stop the bench
            out[name] = f"error: {type(exc).__name__}: {exc}"
            log(f"  {name}: {out[name]}")
    names = list(live)
    plan = round_plan([live[n].pairs for n in names])
    for r, members in enumerate(plan):
        for i in members:
            name = names[i]
            if name in out:
                continue
            try:
                live[name].pair()
            except Exception as exc:
                out[name] = f"error: {type(exc).__name__}: {exc}"
                log(f"  {name}: {out[name]}")
        if (r + 1) % 5 == 0 or r + 1 == len(plan):
            log(f"  round {r + 1}/{len(plan)}")
    for name in names:
        if name not in out:
            out[name] = live[name].result()
    return out


def at_new_times(pose: Callable[[float], object], t0: float = 0.3) -> Callable[[], object]:
    """``pose`` as a call without arguments, at a new cycle time on every call."""
    ts = iter(t0 + 1e-3 * np.arange(1, 10**6))
    return lambda: pose(float(next(ts)))


def spread_of(r: np.ndarray, reference: float, method: float) -> dict:
    """The median of the pair ratios ``r``, their spread and count, and each side's median."""
    q1, med, q3 = np.percentile(r, [25, 50, 75])
    return {"reference": float(reference), "method": float(method), "ratio": float(med),
            "min": float(r.min()), "q1": float(q1), "q3": float(q3), "max": float(r.max()),
            "pairs": len(r)}


def scaled(result: dict, factor: float) -> dict:
    """A :class:`Paired` result with the method side (and so the ratio) times ``factor``."""
    out = dict(result)
    for k in ("method", "ratio", "min", "q1", "q3", "max", "cpu_ratio", "cpu_min", "cpu_max"):
        out[k] = result[k] * factor
    out["method_s"] = [x * factor for x in result["method_s"]]
    return out
