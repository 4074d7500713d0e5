"""Performance of undulate measured as ratios within one run (``undulate bench``).

Absolute seconds depend on the machine; ratios against a reference computed in
the same process do much less.  The reference is ``V @ R.T + t`` on all vertices
in numpy, the least work any deformation must do per frame.  Every ratio of two
timings is measured in interleaved pairs (reference, method, reference, method …,
after one warm-up pair): the ratio is the median of the pairs' ratios, and its
spread (min, quartiles, max over the pairs) is reported beside it, so that a load
that comes and goes falls on both sides of each pair (:class:`Paired`); the ratios'
pairs run in rounds, one pair of each in turn (:func:`in_rounds`), so that a slow
stretch of the machine meets a few pairs of every ratio rather than all of one.  The
figures are the medians of each side, in seconds per frame unless their name says otherwise.
The machine's load (:func:`machine_load`) is recorded before and after.

Bodies: the built-in trout at ``faces`` triangles and the built-in swimmer
refined to ``faces`` triangles (:mod:`undulate.body.refine`), both with their
vertices shuffled, as scans come, then laid out in memory as a run does at load
(:mod:`undulate.body.layout`; that one-time cost is reported as ``layout_*``).
The ``*_kernel`` figures are compiled kernels on bodies ordered for them alone
(along the axis, by part).  Every method is timed at a new cycle time on every
call, as in a cycle, so that no state kept per time (the fish's frame table, the
hybrid's spine) is reused.
"""

from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from undulate.bench.chain_kernel import ChainKernel, part_order
from undulate.body.body import Body
from undulate.body.layout import axial_order, laid_out, renumbered
from undulate.body.refine import permute_vertices, refined_body
from undulate.body.swimmer import swimmer_body
from undulate.body.trout import trout_body
from undulate.cycle import run_cycle
from undulate.deform.fish.fish import fish_deformation
from undulate.deform.human.chain import rigid_deformation
from undulate.deform.human.hybrid import hybrid_deformation
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.deform.human.volume import volume_corrected_deformation
from undulate.errors import ConfigError
from undulate.measure.metrics import MeasureKernel, measure_pose
from undulate.measure.prone import ProneReference, prone_skeleton
from undulate.mesh.self_intersections import SelfIntersectionPlan, as_written
from undulate.mesh.self_intersections import self_intersections as find_self_intersections
from undulate.mesh.stl import write_stl
from undulate.vocabulary import ANKLE, FISH_METHODS, HIP, KNEE, SHOULDER

#: ``ratio: (comparison, bound)`` at 1 M triangles.
TARGETS = {
    "fish_over_reference": ("<=", 1.5),
    "skin_over_reference": ("<=", 1.0),
    "hybrid_over_reference": ("<=", 2.0),
    "measures_over_reference": ("<=", 8.0),
    "naive_over_fish": (">=", 3000.0),
    "skin_over_igl_lbs": ("<=", 1.0),
    "stl_write_over_tofile": ("<=", 4.0),
    "peak_rss_over_mesh_bytes": ("<=", None),  # 6 x (V + F bytes) + 300 MB, set per run
    "per_triangle_1m_over_100k": ("<=", 1.5),
    "self_intersections_over_reference": ("<=", 20.0),
    "self_intersections_over_igl": ("<=", 0.1),
}
NAIVE_SAMPLE = 64
MEMORY_FRAMES = 100
#: Pairs per ratio: ``PAIRS_PER_REPEAT * repeats + 1`` (49 at the default 12 repeats;
#: odd, so the median is one pair's ratio).  A pair's ratio spreads by 5 to 17 % (one
#: standard deviation) on this 2-vCPU machine; with 21 pairs, three pairs of back-to-back
#: runs had 2, 0 and 4 ratios of 21 more than 10 % apart.  libigl's
#: self-intersection test (seconds a call at 1 M triangles) takes ``pairs // 7`` pairs,
#: at least ``SLOW_PAIRS``.
PAIRS_PER_REPEAT = 4
DEFAULT_REPEATS = 12
SLOW_PAIRS = 3
#: Pairs of the STL writers at most: each pair writes two new frame files, kept until
#: the end as a run keeps its frames; 49 pairs at 1 M triangles (4.9 GB) met the
#: kernel's write-back throttling (the writer 135 ms a frame against 86 ms with 21).
STL_PAIRS = 21
#: Calls the naive solver's sample is split into (a naive side, the whole sample,
#: lasts about 0.6 s at 1 M triangles).
NAIVE_CHUNKS = 16
#: Shortest side of a pair (s): a call shorter than this is repeated in a batch
#: (:class:`Paired`), so that a side spans many scheduler slices of a loaded machine.
SIDE_SECONDS = 0.2
#: Largest ``--faces``: the bench holds both bodies, their reference structures, the
#: detector's plan and libigl's arrays at once (about 1.7 GB at 1 M triangles,
#: ``bench_peak_rss_bytes``), so 5 M stays well inside a 24 GB machine.
MAX_BENCH_FACES = 5_000_000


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
        out = _spread_of(r, float(np.median(ref_t)), float(np.median(m_t)))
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


def cpu_counters() -> tuple[int, int, int] | None:
    """All, idle (idle + iowait) and stolen CPU ticks of the machine (``/proc/stat``).

    Stolen ticks are those in which the hypervisor ran something else on a virtual
    CPU that had work; None where there is no ``/proc/stat``.
    """
    try:
        with open("/proc/stat") as fh:
            v = [int(x) for x in fh.readline().split()[1:]]
    except OSError:
        return None
    return sum(v), v[3] + (v[4] if len(v) > 4 else 0), v[7] if len(v) > 7 else 0


def steal_share(a, b) -> float | None:
    """The share of CPU time stolen between two :func:`cpu_counters` readings."""
    if not a or not b or b[0] <= a[0]:
        return None
    return float((b[2] - a[2]) / (b[0] - a[0]))


def machine_load(sample: float = 1.0) -> dict:
    """The machine's load now: load averages and the busy share of the CPUs over ``sample`` s.

    Returns
    -------
    dict
        ``loadavg``: ``os.getloadavg()`` (1, 5, 15 minutes); ``cpu_busy``: the share of
        CPU time not idle (``/proc/stat``, idle and iowait counted idle) over the
        ``sample`` seconds, during which this process sleeps, so it is the other
        processes' load (None where there is no ``/proc/stat``); ``cpu_steal``: the
        share stolen by the hypervisor over those seconds; ``cpus``.
    """
    a = cpu_counters()
    time.sleep(sample)
    b = cpu_counters()
    busy = None
    if a and b and b[0] > a[0]:
        busy = 1.0 - (b[1] - a[1]) / (b[0] - a[0])
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return {"loadavg": None if load is None else [float(x) for x in load],
            "cpu_busy": None if busy is None else float(busy),
            "cpu_steal": steal_share(a, b), "cpus": os.cpu_count()}


def shuffled_trout(faces: int, *, seed: int = 0):
    """The built-in trout at ``faces`` triangles with its vertices in a random order."""
    tr = trout_body(triangles=int(faces))
    V, F, _ = permute_vertices(tr.V, tr.F, seed=seed)
    return Body(kind="fish", V=V, F=F, frame=tr.frame, landmarks=tr.landmarks, name="trout")


def bench_bodies(faces: int, *, seed: int = 0):
    """The trout and the refined swimmer at ``faces`` triangles, vertices shuffled."""
    trout = shuffled_trout(faces, seed=seed)
    base = swimmer_body()
    swimmer = refined_body(base, max(int(faces), base.n_faces), seed=seed)
    return trout, swimmer


def reference_fn(V: np.ndarray) -> Callable[[], np.ndarray]:
    """The reference pass: ``V @ R.T + t`` (a rigid motion in numpy) on all vertices."""
    a = 0.3
    R = np.array([[np.cos(a), 0.0, -np.sin(a)], [0.0, 1.0, 0.0], [np.sin(a), 0.0, np.cos(a)]])
    tv = np.array([0.01, 0.0, 0.02])
    return lambda: V @ R.T + tv


def _spread_of(r: np.ndarray, reference: float, method: float) -> dict:
    """The median of the pair ratios ``r``, their spread and count, and each side's median."""
    q1, med, q3 = np.percentile(r, [25, 50, 75])
    return {"reference": float(reference), "method": float(method), "ratio": float(med),
            "min": float(r.min()), "q1": float(q1), "q3": float(q3), "max": float(r.max()),
            "pairs": len(r)}


def intersection_timings(swimmer: Body, trout: Body, V_skin: np.ndarray, V_rigid: np.ndarray,
                         V_fish: np.ndarray, reference: Callable[[], object],
                         pairs: int) -> tuple[dict, dict]:
    """The self-intersection detector against the reference pass and against libigl.

    The detector runs as a run does: its plan of the faces built once (the one-time
    ``self_intersections_plan``), then each frame on its float32 coordinates (the STL
    frames').  It is timed on the skin-stretched swimmer in ``pairs // 2 + 1`` pairs
    with the reference pass (``self_intersections_over_reference``; each of its calls
    lasts hundreds of reference passes) and in ``pairs // 7`` pairs (at least
    :data:`SLOW_PAIRS`) with
    libigl's ``find_self_intersections`` on the same coordinates
    (``self_intersections_over_igl``).  The pair sets of the two are compared on that
    frame, on the rigid swimmer (whose parts cross at the joints) and on the trout.

    Returns
    -------
    fig : dict
        The plan's seconds and the pair-set comparison.
    timings : dict
        The two ratios' :class:`Paired`, to run in rounds.
    """
    import igl.predicates

    fig: dict = {}
    t0 = time.perf_counter()
    plan = SelfIntersectionPlan.build(swimmer.V, swimmer.F)
    fig["self_intersections_plan"] = time.perf_counter() - t0
    F64 = np.ascontiguousarray(swimmer.F, dtype=np.int64)
    W = as_written(V_skin, "float32")

    def fast():
        return find_self_intersections(V_skin, swimmer.F, plan=plan, precision="float32")

    def igl_pairs(V, F):
        P = np.asarray(igl.predicates.find_self_intersections(V, F, False)[1],
                       dtype=np.int64).reshape(-1, 2)
        P = np.unique(np.sort(P, axis=1), axis=0) if len(P) else np.empty((0, 2), np.int64)
        return P

    checks = {}
    for name, body, V in (("swimmer_skin", swimmer, V_skin), ("swimmer_rigid", swimmer, V_rigid),
                          ("trout", trout, V_fish)):
        Wc = as_written(V, "float32")
        mine = (fast() if name == "swimmer_skin" else
                find_self_intersections(Wc, body.F, plan=plan if body is swimmer else None))
        ref = igl_pairs(Wc, np.ascontiguousarray(body.F, dtype=np.int64))
        checks[name] = {"pairs": int(len(ref)), "identical": bool(np.array_equal(mine, ref))}
    fig["self_intersections_pair_sets"] = checks
    fig["self_intersections_identical"] = all(c["identical"] for c in checks.values())
    timings = {
        "self_intersections_over_reference": Paired(reference, fast, pairs // 2 + 1,
                                                    min_seconds=SIDE_SECONDS),
        "self_intersections_over_igl": Paired(
            lambda: igl.predicates.find_self_intersections(W, F64, False), fast,
            max(SLOW_PAIRS, pairs // 7))}
    return fig, timings


def naive_sample(n: int, sample: int, *, seed: int = 0) -> np.ndarray:
    """The vertices the naive solver is timed on: ``sample`` of ``n`` drawn without repeats."""
    rng = np.random.default_rng(seed)
    return rng.choice(n, size=min(sample, n), replace=False)


def naive_fish_vertices(deformation, t: float, idx: np.ndarray) -> np.ndarray:
    """A direct port of (M3) on the vertices ``idx``: Newton on ``quad`` of ``g`` for each.

    Returns
    -------
    ndarray, shape (len(idx), 3)
        Their posed positions (m).

    Notes
    -----
    ``X ← X − (∫_0^X g − X0)/g(X)`` with the integral by ``scipy.integrate.quad`` at
    every step, to ``1e-12`` relative, then (P6) for the one point.  Its cost grows
    with the vertex's distance from the head (quad subdivides more): on the 1 M
    trout from 1.4 to 28 ms a vertex.
    """
    from scipy.integrate import quad

    fx = deformation.wave.derivative(1)
    f = deformation.wave.f

    def g(x):
        return float(np.sqrt(1.0 + fx(np.float64(x), t) ** 2))

    out = np.empty((len(idx), 3))
    for row, k in enumerate(idx):
        p = deformation.V0[k]
        X0 = p[0] - deformation.x_f
        X = X0
        for _ in range(50):
            r = quad(g, 0.0, X, epsabs=1e-14, epsrel=1e-12)[0] - X0
            X -= r / g(X)
            if abs(r) < 1e-13:
                break
        s = float(fx(np.float64(X), t))
        gg = np.sqrt(1.0 + s * s)
        out[row] = (deformation.x_f + X - p[1] * s / gg, float(f(np.float64(X), t)) + p[1] / gg,
                    p[2])
    return out


def naive_in_chunks(deformation, t: float, idx: np.ndarray, chunks: int) -> Callable[[], object]:
    """:func:`naive_fish_vertices` on the next of ``chunks`` slices of ``idx`` at each call.

    ``chunks`` calls in a row cover ``idx`` once, so a side of that many calls does the
    same work whichever call it starts on.
    """
    parts = np.array_split(np.asarray(idx), chunks)
    turn = iter(range(10**12))
    return lambda: naive_fish_vertices(deformation, t, parts[next(turn) % len(parts)])


def lbs_setup(deformation):
    """Linear blend skinning (libigl) of a chain method: sparse ``M`` and the bone transforms.

    Bones: torso (shoulder), arms (shoulder), thigh (hip), shank (knee), foot (ankle).
    A vertex in blend zone ``j`` with step ``β`` weighs the bone distal to ``j`` by
    ``β`` and the proximal one by ``1 − β``; elsewhere its part's bone has weight 1.
    """
    import igl
    import scipy.sparse as sp

    w = deformation.weights
    V = deformation.body.V
    n = len(V)
    # bone ids: 0 torso, 1 arms, 2 thigh, 3 shank, 4 foot; coeff columns 1..3 are the
    # hip, knee, ankle blends, column 4 minus the arm blend.
    W = np.zeros((n, 5))
    arm = w.coeff[:, 4] != 0.0
    arm |= (w.pivot == SHOULDER) & (np.asarray(deformation.body.vertex_parts) == 1)
    W[arm, 1] = -w.coeff[arm, 4]
    W[arm, 0] = 1.0 - W[arm, 1]
    legs = ~arm
    c = w.coeff[legs]
    W[legs, 0] = 1.0 - c[:, 1]
    W[legs, 2] = c[:, 1] - c[:, 2]
    W[legs, 3] = c[:, 2] - c[:, 3]
    W[legs, 4] = c[:, 3]
    M = sp.csr_matrix(igl.lbs_matrix(V, W))
    M.eliminate_zeros()
    pivot_of = (SHOULDER, SHOULDER, HIP, KNEE, ANKLE)

    def transforms(t: float) -> np.ndarray:
        Pt = deformation.kick.pivots(t, deformation.prone)
        a = deformation.kick.absolute_angles(t)  # torso, thigh, shank, foot, arms
        angle = (a[0], a[4], a[1], a[2], a[3])
        T = np.zeros((4 * 5, 3))
        for b in range(5):
            ca, sa = np.cos(angle[b]), np.sin(angle[b])
            R = np.array([[ca, 0.0, -sa], [0.0, 1.0, 0.0], [sa, 0.0, ca]])
            P0, P1 = deformation.prone[pivot_of[b]], Pt[pivot_of[b]]
            A = np.hstack([R, (P1 - R @ P0)[:, None]])
            # lbs_matrix layout: column b*(dim + 1) + d multiplies coordinate d (x, y, z, 1).
            for d in range(4):
                T[b * 4 + d] = A[:, d]
        return T

    return M, transforms


def stl_figures(V: np.ndarray, F: np.ndarray, folder: Path, repeats: int) -> dict:
    """Median seconds of ``write_stl`` of a frame and of ``ndarray.tofile`` of the same bytes.

    ``stl_write`` / ``stl_tofile``: as a run writes its frame series, each call onto a
    new file name, the files kept until the end (an output folder is emptied before a
    run, so a frame never replaces a file).  The two writers run in pairs, in
    alternating order, each pair from a quiet disk (``os.sync`` before it, not
    timed), so that neither meets the other's write-back; ``stl_write_over_tofile``
    is the median of the pairs' ratios.  ``stl_write_same_name`` /
    ``stl_tofile_same_name``: one name rewritten, where the atomic writer's rename
    over an existing file makes ext4 allocate and start writing the new blocks at
    once (``auto_da_alloc``), which a plain rewrite in place does not; timed in
    pairs the same way.  The spread of both ratios is under ``spread_stl``.
    """
    out = folder / "frame.stl"
    write_stl(out, V, F)
    payload = np.fromfile(out, dtype=np.uint8)
    k = iter(range(10**9))
    raw = folder / "raw.bin"
    fig: dict = {}
    spread: dict = {}
    for same, suffix in ((False, ""), (True, "_same_name")):
        times: dict = {"stl_write": [], "stl_tofile": []}
        if same:
            writers = [("stl_write", lambda p: write_stl(out, V, F)),
                       ("stl_tofile", lambda p: payload.tofile(raw))]
        else:
            writers = [("stl_write", lambda p: write_stl(p, V, F)),
                       ("stl_tofile", payload.tofile)]
        for r in range(max(int(repeats), 1) + 1):
            _flush_file_system()
            for name, fn in (writers if r % 2 else writers[::-1]):
                t0 = time.perf_counter()
                fn(folder / f"s_{next(k)}.bin")
                if r:  # the first pair warms up
                    times[name].append(time.perf_counter() - t0)
        for p in folder.glob("s_*.bin"):
            p.unlink()
        for name, v in times.items():
            fig[name + suffix] = float(np.median(v))
        r = np.array(times["stl_write"]) / np.array(times["stl_tofile"])
        spread["stl_write_over_tofile" + suffix] = _spread_of(
            r, fig["stl_tofile" + suffix], fig["stl_write" + suffix])
    fig["stl_write_over_tofile_pairs"] = spread["stl_write_over_tofile"]["ratio"]
    fig["spread_stl"] = spread
    return fig


def _flush_file_system() -> None:
    """Write back every dirty page (``os.sync``) so that a figure starts from a quiet disk."""
    if hasattr(os, "sync"):
        os.sync()


def memory_child(faces: int, frames: int, folder: str) -> dict:
    """Run a cycle of the length-corrected trout with binary STL frames; report ru_maxrss.

    Called in a fresh interpreter by :func:`peak_memory` so the parent's arrays do
    not count.
    """
    trout = laid_out(shuffled_trout(faces))  # one copy of the mesh, as a real run holds
    out = Path(folder)

    def sink(k, pose, metrics):
        write_stl(out / f"frame_{k:04d}.stl", pose.V, trout.F)
        if k >= 2:
            (out / f"frame_{k - 2:04d}.stl").unlink(missing_ok=True)  # keep the disk small

    t0 = time.perf_counter()
    run_cycle(trout, fish_deformation(trout), frames=frames, intersections="none", sink=sink,
              progress=False)
    return {"peak_rss_bytes": own_peak_rss(),
            "mesh_bytes": int(trout.V.nbytes + trout.F.nbytes), "frames": frames,
            "seconds": time.perf_counter() - t0}


def own_peak_rss() -> int:
    """Peak resident set (bytes) of this process's own address space.

    ``VmHWM`` of ``/proc/self/status`` where there is one.  ``ru_maxrss`` is the
    fallback only: Linux carries it across ``execve``, so a child started by a
    large parent (``vfork`` + exec) reports the parent's peak.
    """
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def start_peak_memory(faces: int, frames: int, folder: Path) -> subprocess.Popen:
    """Start :func:`memory_child` in a subprocess (one BLAS thread); returns the process."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    code = ("import json, sys; from undulate.bench.run import memory_child; "
            f"print(json.dumps(memory_child({int(faces)}, {int(frames)}, {str(folder)!r})))")
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def _scaled(result: dict, factor: float) -> dict:
    """A :class:`Paired` result with the method side (and so the ratio) times ``factor``."""
    out = dict(result)
    for k in ("method", "ratio", "min", "q1", "q3", "max", "cpu_ratio", "cpu_min", "cpu_max"):
        out[k] = result[k] * factor
    out["method_s"] = [x * factor for x in result["method_s"]]
    return out


def size_figures(faces: int, repeats: int, log: Callable[[str], None], *,
                 heavy: bool = True, folder: Path | None = None) -> dict:
    """All per-frame figures at one mesh size (see the module docstring).

    Every timing is set up first, then all run in rounds (:func:`in_rounds`); the
    STL writers, which need a quiet disk, run after them.
    """
    t = 0.3
    fig: dict = {"faces_requested": int(faces)}
    trout_in, swimmer_in = bench_bodies(faces)
    t0 = time.perf_counter()
    trout = laid_out(trout_in)
    fig["layout_trout"] = time.perf_counter() - t0
    t0 = time.perf_counter()
    swimmer = laid_out(swimmer_in)
    fig["layout_swimmer"] = time.perf_counter() - t0
    del trout_in, swimmer_in
    fig.update(trout_faces=trout.n_faces, trout_vertices=trout.n_vertices,
               swimmer_faces=swimmer.n_faces, swimmer_vertices=swimmer.n_vertices)
    log(f"  bodies: trout {trout.n_faces} faces, swimmer {swimmer.n_faces} faces")
    pairs = PAIRS_PER_REPEAT * max(int(repeats), 1) + 1
    ref_trout, ref_swimmer = reference_fn(trout.V), reference_fn(swimmer.V)
    timings: dict = {}
    #: timing name -> (figure its method side gives or None, kept as a ratio under
    #: "spread", factor on its method side)
    use: dict = {}

    def timed(name: str, figure: str | None, reference, method, n=pairs, *,
              ratio: bool = True, scale: float = 1.0, method_calls: int | None = None):
        timings[name] = Paired(reference, method, n, min_seconds=SIDE_SECONDS,
                               method_calls=method_calls)
        use[name] = (figure, ratio, scale)

    for name, ref_fn in (("reference_pass_trout", ref_trout),
                         ("reference_pass_swimmer", ref_swimmer)):
        timed(name, name, ref_fn, ref_fn, ratio=False)
    # every method at a new cycle time per call, as in a cycle: no state kept per
    # time (the fish's frame table, the hybrid's spine) is reused
    fd = fish_deformation(trout)
    for name in (m for m in FISH_METHODS if m != "length-corrected"):  # no solve
        d = fish_deformation(trout, method=name)
        timed(f"fish_{name}_over_reference", f"fish_{name}", ref_trout, at_new_times(d.pose))
    timed("fish_over_reference", "fish_length_corrected", ref_trout, at_new_times(fd.pose))
    trout_k = renumbered(trout, axial_order(trout.V))
    fdk = fish_deformation(trout_k)
    timed("fish_kernel_over_reference", "fish_length_corrected_kernel", ref_trout,
          at_new_times(fdk.pose))
    rd = rigid_deformation(swimmer)
    timed("rigid_over_reference", "rigid", ref_swimmer, at_new_times(rd.pose))
    sd = skin_stretched_deformation(swimmer)
    timed("skin_over_reference", "skin_stretched", ref_swimmer, at_new_times(sd.pose))
    order = part_order(sd.weights, swimmer.V[:, 0])
    swimmer_k = renumbered(swimmer, order)
    sdk = skin_stretched_deformation(swimmer_k)
    ck = ChainKernel.build(sdk)
    timed("skin_kernel_over_reference", "skin_stretched_kernel", ref_swimmer,
          at_new_times(ck.pose))
    fig["volume_corrected"] = fig["hybrid"] = None
    try:
        vd = volume_corrected_deformation(swimmer)
        timed("volume_corrected_over_reference", "volume_corrected", ref_swimmer,
              at_new_times(vd.pose))
    except Exception as exc:  # report, do not stop the bench
        log(f"  volume-corrected: {type(exc).__name__}: {exc}")
    try:
        hd = hybrid_deformation(swimmer, sd.kick)
        timed("hybrid_over_reference", "hybrid", ref_swimmer, at_new_times(hd.pose))
        # the spine alone at a new time: u_H, lengths and the backbone tables
        timed("hybrid_spine_over_reference", "hybrid_spine", ref_swimmer,
              at_new_times(lambda tt: hd.state(tt).table, t0=0.6), ratio=False)
    except ImportError:
        fig["hybrid_status"] = "missing"
    except Exception as exc:
        fig["hybrid_status"] = f"error: {type(exc).__name__}: {exc}"

    pose = sd.pose(t)
    ref = ProneReference.of(swimmer, prone_skeleton(sd, swimmer))
    timed("measures_over_reference", "measures", ref_swimmer,
          lambda: measure_pose(ref, swimmer, pose, intersections=False))
    pose_k = ck.pose(t)
    ref_k = ProneReference.of(swimmer_k, prone_skeleton(sdk, swimmer_k))
    mk = MeasureKernel.build(ref_k, swimmer_k)
    timed("measures_kernel_over_reference", "measures_kernel", ref_swimmer,
          lambda: mk.measure(pose_k))
    fpose = fd.pose(t)
    fref = ProneReference.of(trout, prone_skeleton(fd, trout))
    timed("measures_fish_over_reference", "measures_fish", ref_trout,
          lambda: measure_pose(fref, trout, fpose, intersections=False))
    if heavy:
        fig_si, si = intersection_timings(swimmer, trout, pose.V, rd.pose(t).V, fpose.V,
                                          ref_swimmer, pairs)
        fig.update(fig_si)
        timings.update(si)
        use["self_intersections_over_reference"] = ("self_intersections", True, 1.0)
        use["self_intersections_over_igl"] = (None, True, 1.0)
        # the naive solver on its vertex sample against the fish frame it replaces (the
        # method's and the kernel's): each pair's naive side is the whole sample in
        # NAIVE_CHUNKS calls, merged one by one with as long a side of fish frames (the
        # machine's speed for such compute-bound Python code swings by up to 2x from
        # one second to the next); the ratio scales the sample to all vertices
        sample = naive_sample(trout.n_vertices, NAIVE_SAMPLE)
        for name, pose_at in (("naive_over_fish", at_new_times(fd.pose)),
                              ("naive_over_fish_kernel", at_new_times(fdk.pose, t0=0.5))):
            timed(name, None, pose_at, naive_in_chunks(fd, t, sample, NAIVE_CHUNKS),
                  method_calls=NAIVE_CHUNKS,  # a call: one chunk of the sample
                  scale=NAIVE_CHUNKS * trout.n_vertices / len(sample))
        M, transforms = lbs_setup(sd)
        T = transforms(t)
        timed("skin_over_igl_lbs", None, lambda: M @ transforms(t), at_new_times(sd.pose))
        timed("skin_kernel_over_igl_lbs", None, lambda: M @ transforms(t),
              at_new_times(ck.pose))
        fig["igl_lbs_vs_skin_max_m"] = float(np.abs(M @ T - pose.V).max())
    log(f"  {len(timings)} timings set up; their pairs in rounds")
    counters = cpu_counters()
    t0 = time.perf_counter()
    results = in_rounds(timings, log)
    fig["rounds_seconds"] = time.perf_counter() - t0
    fig["rounds_cpu_steal"] = steal_share(counters, cpu_counters())
    spread: dict = {}
    fig["spread"] = spread
    for name, res in results.items():
        if isinstance(res, str):
            fig.setdefault("errors", {})[name] = res
            if name == "hybrid_over_reference":
                fig["hybrid_status"] = res
            continue
        figure, ratio, scale = use[name]
        if scale != 1.0:
            res = _scaled(res, scale)
        if figure is not None:
            fig[figure] = res["method"]
        if ratio:
            spread[name] = res
    fig["reference_pass"] = fig.get("reference_pass_swimmer")
    if "self_intersections_over_igl" in spread:
        fig["self_intersections_igl"] = spread["self_intersections_over_igl"]["reference"]
    if "naive_over_fish" in spread:
        fig["naive_fish"] = spread["naive_over_fish"]["method"]
        fig["naive_fish_per_vertex"] = fig["naive_fish"] / trout.n_vertices
    if "skin_over_igl_lbs" in spread:
        fig["igl_lbs"] = spread["skin_over_igl_lbs"]["reference"]
    if not heavy:
        return fig
    stl = stl_figures(pose.V, swimmer.F, folder, min(pairs, STL_PAIRS))
    spread.update(stl.pop("spread_stl"))
    fig.update(stl)
    fig["mesh_bytes_swimmer"] = int(swimmer.V.nbytes + swimmer.F.nbytes)
    return fig


def run_bench(faces: int = 1_000_000, *, repeats: int = DEFAULT_REPEATS,
              scaling: bool = False, memory: bool = True,
              log: Callable[[str], None] = print) -> dict:
    """Measure everything of ``undulate bench`` and return the figures and ratios.

    Parameters
    ----------
    faces : int
        Triangles of both bodies.
    repeats : int
        Repeats per median.
    scaling : bool
        Also measure at 10 k and 100 k triangles.
    memory : bool
        Measure the peak memory of a 100-frame cycle in a subprocess.
    log : callable
        Progress lines.

    Returns
    -------
    dict
        ``figures`` (seconds, bytes), ``ratios``, ``targets`` (with ``met``),
        ``scaling`` and ``notes``.
    """
    faces = int(faces)
    if faces < 1000:
        raise ConfigError(f"--faces {faces}: give at least 1000 triangles")
    if faces > MAX_BENCH_FACES:
        raise ConfigError(
            f"--faces {faces:,}: at most {MAX_BENCH_FACES:,} triangles (the bench holds "
            "two bodies of that size and their working arrays at once, about 1.7 GB per "
            "million triangles); give fewer")
    load_before = machine_load()
    with tempfile.TemporaryDirectory(prefix="undulate-bench-") as tmp:
        tmp = Path(tmp)
        (tmp / "mem").mkdir()
        log(f"bench at {faces} triangles")
        fig = size_figures(faces, repeats, log, folder=tmp)
        sizes = {}
        if scaling:
            for n in (10_000, 100_000):
                if n < faces:
                    log(f"scaling at {n} triangles")
                    sizes[n] = size_figures(n, repeats, log, heavy=False, folder=tmp)
        sizes[faces] = {k: fig[k] for k in fig}
        mem = None
        # After the timings: a concurrent cycle shares the memory bus and slows them.
        child = start_peak_memory(faces, MEMORY_FRAMES, tmp / "mem") if memory else None
        if child is not None:
            log(f"peak memory: {MEMORY_FRAMES}-frame cycle in a subprocess")
            out, err = child.communicate()
            if child.returncode == 0:
                mem = json.loads(out.strip().splitlines()[-1])
            else:
                log(f"memory subprocess failed: {err.strip().splitlines()[-1:]}")
    if mem:
        fig["peak_rss_bytes"] = mem["peak_rss_bytes"]
        fig["memory_cycle_mesh_bytes"] = mem["mesh_bytes"]
        fig["memory_cycle_seconds"] = mem["seconds"]
    ratios = _ratios(fig, mem)
    scal = _scaling(sizes)
    if scal.get("per_triangle_1m_over_100k") is not None:
        ratios["per_triangle_1m_over_100k"] = scal["per_triangle_1m_over_100k"]
    targets = _targets(ratios, mem)
    spread = fig.pop("spread")
    for n in sizes:
        sizes[n].pop("spread", None)
    fig["bench_peak_rss_bytes"] = own_peak_rss()
    return {"faces": faces, "repeats": repeats, "pairs": PAIRS_PER_REPEAT * repeats + 1,
            "blas_threads": blas_thread_note(),
            "load": {"before": load_before, "after": machine_load()},
            "figures": fig, "ratios": ratios, "spread": spread, "targets": targets,
            "scaling": scal, "notes": _notes(fig)}


def _ratios(fig: dict, mem: dict | None) -> dict:
    """Every ratio: the median of its pairs' ratios where it was timed in pairs."""
    sp = fig.get("spread", {})

    def pr(name):
        return sp[name]["ratio"] if name in sp else None

    r = {
        "fish_over_reference": pr("fish_over_reference"),
        "fish_kernel_over_reference": pr("fish_kernel_over_reference"),
        "fish_shift_over_reference": pr("fish_shift_over_reference"),
        "fish_simple_over_reference": pr("fish_simple_over_reference"),
        "skin_over_reference": pr("skin_over_reference"),
        "skin_kernel_over_reference": pr("skin_kernel_over_reference"),
        "rigid_over_reference": pr("rigid_over_reference"),
        "volume_corrected_over_reference": pr("volume_corrected_over_reference"),
        "hybrid_over_reference": pr("hybrid_over_reference"),
        "measures_over_reference": pr("measures_over_reference"),
        "measures_kernel_over_reference": pr("measures_kernel_over_reference"),
        "measures_fish_over_reference": pr("measures_fish_over_reference"),
        "self_intersections_over_reference": pr("self_intersections_over_reference"),
        "self_intersections_over_igl": pr("self_intersections_over_igl"),
        "naive_over_fish": pr("naive_over_fish"),
        "naive_over_fish_kernel": pr("naive_over_fish_kernel"),
        "skin_over_igl_lbs": pr("skin_over_igl_lbs"),
        "skin_kernel_over_igl_lbs": pr("skin_kernel_over_igl_lbs"),
        "stl_write_over_tofile": pr("stl_write_over_tofile"),
        "stl_write_over_tofile_same_name": pr("stl_write_over_tofile_same_name"),
    }
    if mem:
        r["peak_rss_over_mesh_bytes"] = mem["peak_rss_bytes"] / mem["mesh_bytes"]
    return r


def _scaling(sizes: dict) -> dict:
    keys = ("fish_length_corrected", "fish_length_corrected_kernel", "skin_stretched",
            "skin_stretched_kernel", "volume_corrected", "hybrid", "measures",
            "measures_kernel", "reference_pass")
    out = {str(n): {k: sizes[n].get(k) for k in keys} | {"faces": sizes[n]["swimmer_faces"]}
           for n in sorted(sizes)}
    if 100_000 in sizes and len(sizes) > 1:
        big = max(sizes)
        if big > 100_000:
            def per_tri(n, k):
                return sizes[n][k] / sizes[n]["swimmer_faces"]
            shipped = ("fish_length_corrected", "skin_stretched", "volume_corrected",
                       "hybrid", "measures")
            worst = {k: per_tri(big, k) / per_tri(100_000, k)
                     for k in shipped + ("fish_length_corrected_kernel",
                                         "skin_stretched_kernel", "measures_kernel")
                     if sizes[big].get(k) and sizes[100_000].get(k)}
            out["per_triangle_ratio_big_over_100k"] = worst
            # the paths a run takes, each on its own body as laid out at load
            out["per_triangle_1m_over_100k"] = max(worst[k] for k in shipped if k in worst)
    return out


def _targets(ratios: dict, mem: dict | None) -> dict:
    out = {}
    for name, (op, bound) in TARGETS.items():
        if name == "peak_rss_over_mesh_bytes":
            if not mem:
                continue
            bound = (6 * mem["mesh_bytes"] + 300e6) / mem["mesh_bytes"]
        value = ratios.get(name)
        met = None if value is None else (value <= bound if op == "<=" else value >= bound)
        out[name] = {"value": value, "target": f"{op} {bound:.4g}", "met": met}
        kname = name.replace("_over", "_kernel_over", 1)
        if kname in ratios and kname != name:
            v = ratios[kname]
            out[kname] = {"value": v, "target": f"{op} {bound:.4g}",
                          "met": None if v is None else (v <= bound if op == "<=" else v >= bound)}
    return out


def _notes(fig: dict) -> list:
    notes = ["fish figures: trout, length-corrected, quadrature solver, pose with the "
             "200 001-point skeleton line; human figures: refined swimmer",
             "self-intersections: the detector on the float32 skin-stretched swimmer, its "
             "plan of the faces built once; libigl on the same coordinates",
             "ratios: median of interleaved (reference, method) pairs; spread in 'spread'",
             "naive: Newton on scipy quad per vertex on a sample, scaled to all vertices",
             "peak memory: 100-frame length-corrected trout cycle with STL frames, "
             "no self-intersection check, in a subprocess"]
    if fig.get("hybrid") is None:
        notes.append(f"hybrid: {fig.get('hybrid_status', 'missing')}")
    return notes


def blas_thread_note() -> str:
    """How the BLAS thread count was limited in this process."""
    v = os.environ.get("OPENBLAS_NUM_THREADS")
    return (f"OPENBLAS_NUM_THREADS={v} set before numpy import (threadpoolctl not installed)"
            if v == "1" else "not limited")


def bench_table(result: dict) -> str:
    """A readable table: figure, value, target, met?."""
    rows = [("figure", "value", "target", "met?")]
    for k, v in result["figures"].items():
        if isinstance(v, float):
            plain = (k == "naive_fish_per_vertex" or "bytes" in k or k.endswith(("_m", "_steal"))
                     or "_over_" in k)
            rows.append((k, f"{v:.4g}" if plain else f"{v * 1e3:.3f} ms", "", ""))
        elif isinstance(v, int):
            rows.append((k, str(v), "", ""))
    for k, v in result["ratios"].items():
        tg = result["targets"].get(k)
        met = "" if tg is None else {True: "yes", False: "NO", None: "n/a"}[tg["met"]]
        rows.append((k, "n/a" if v is None else f"{v:.3g}", tg["target"] if tg else "", met))
    w = [max(len(r[i]) for r in rows) for i in range(4)]
    lines = ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)) for r in rows]
    lines.insert(1, "  ".join("-" * x for x in w))
    return "\n".join(lines)
