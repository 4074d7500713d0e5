"""The timings of ``undulate bench`` at one mesh size: the bodies, each ratio's two sides.

Bodies: the built-in trout at ``faces`` triangles and the built-in swimmer
refined to ``faces`` triangles (:mod:`undulate.body.refine`), both with their
vertices shuffled, as scans come, then laid out in memory as a run does at load
(:mod:`undulate.body.layout`; that one-time cost is reported as ``layout_*``).
The ``*_kernel`` figures are compiled kernels on bodies ordered for them alone
(along the axis, by part).  Every method is timed at a new cycle time on every
call, as in a cycle, so that no state kept per time (the fish's frame table, the
hybrid's spine) is reused.  The reference is ``V @ R.T + t`` on all vertices in
numpy, the least work any deformation must do per frame.  The figures are the
medians of each side, in seconds per frame unless their name says otherwise.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from undulate.bench.bandwidth import bandwidth_passes, step_bytes
from undulate.bench.chain_kernel import ChainKernel, part_order
from undulate.bench.machine import cpu_counters, steal_share
from undulate.bench.pairs import Paired, at_new_times, in_rounds, scaled, spread_of
from undulate.body.body import Body
from undulate.body.layout import axial_order, laid_out, renumbered
from undulate.body.refine import permute_vertices, refined_body
from undulate.body.swimmer import swimmer_body
from undulate.body.trout import trout_body
from undulate.deform.fish.fish import fish_deformation
from undulate.deform.human.chain import rigid_deformation
from undulate.deform.human.hybrid import hybrid_deformation
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.deform.human.volume import volume_corrected_deformation
from undulate.measure.metrics import MeasureKernel, measure_kernel, measure_pose
from undulate.measure.prone import ProneReference, prone_skeleton
from undulate.mesh.intersect.pairs import SelfIntersectionPlan, as_written
from undulate.mesh.intersect.pairs import self_intersections as find_self_intersections
from undulate.mesh.io.stl import write_stl
from undulate.vocabulary import ANKLE, FISH_METHODS, HIP, KNEE, SHOULDER

NAIVE_SAMPLE = 64
#: Pairs per ratio: ``PAIRS_PER_REPEAT * repeats + 1`` (49 at the default 12 repeats;
#: odd, so the median is one pair's ratio).  A pair's ratio spreads by 5 to 17 % (one
#: standard deviation) on this 2-vCPU machine; with 21 pairs, three pairs of back-to-back
#: runs had 2, 0 and 4 ratios of 21 more than 10 % apart.  libigl's
#: self-intersection test (seconds a call at 1 M triangles) takes ``pairs // 7`` pairs,
#: at least ``SLOW_PAIRS``.
PAIRS_PER_REPEAT = 4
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
        spread["stl_write_over_tofile" + suffix] = spread_of(
            r, fig["stl_tofile" + suffix], fig["stl_write" + suffix])
    fig["stl_write_over_tofile_pairs"] = spread["stl_write_over_tofile"]["ratio"]
    fig["spread_stl"] = spread
    return fig


def _flush_file_system() -> None:
    """Write back every dirty page (``os.sync``) so that a figure starts from a quiet disk."""
    if hasattr(os, "sync"):
        os.sync()


@dataclass
class TimingSet:
    """The timings of one size as they are set up, to run in rounds together.

    Attributes
    ----------
    pairs : int
        Timed pairs of each ratio added by :meth:`add`.
    timings : dict
        Timing name -> :class:`~undulate.bench.pairs.Paired`, in the order added.
    use : dict
        Timing name -> ``(figure, ratio, scale)``: the figure its method side gives (or
        None), whether it is kept as a ratio under ``"spread"``, the factor on its
        method side.
    """

    pairs: int
    timings: dict = field(default_factory=dict)
    use: dict = field(default_factory=dict)

    def add(self, name: str, figure: str | None, reference, method, *, ratio: bool = True,
            scale: float = 1.0, method_calls: int | None = None) -> None:
        """Time ``method`` against ``reference`` in :attr:`pairs` pairs, sides of 0.2 s at least."""
        self.timings[name] = Paired(reference, method, self.pairs, min_seconds=SIDE_SECONDS,
                                    method_calls=method_calls)
        self.use[name] = (figure, ratio, scale)


@dataclass(frozen=True)
class Methods:
    """The deformations one size times: the paths a run takes and the compiled kernels.

    Attributes
    ----------
    fish, fish_kernel : FishDeformation
        The length-corrected trout as laid out at load, and on the trout ordered along
        its axis.
    rigid, skin : ChainDeformation
        The swimmer's rigid and skin-stretched chains.
    kernel_swimmer : Body
        The swimmer ordered by part, and ``kernel_skin`` its skin-stretched chain, which
        ``skin_kernel`` (:class:`~undulate.bench.chain_kernel.ChainKernel`) runs.
    """

    fish: object
    fish_kernel: object
    rigid: object
    skin: object
    kernel_swimmer: Body
    kernel_skin: object
    skin_kernel: ChainKernel


def size_figures(faces: int, repeats: int, log: Callable[[str], None], *,
                 heavy: bool = True, folder: Path | None = None) -> dict:
    """All per-frame figures at one mesh size (see the module docstring).

    Every timing is set up first, then all run in rounds (:func:`in_rounds`); the
    STL writers, which need a quiet disk, run after them.
    """
    t = 0.3
    fig: dict = {"faces_requested": int(faces)}
    trout, swimmer = _laid_out_bodies(faces, fig, log)
    pairs = PAIRS_PER_REPEAT * max(int(repeats), 1) + 1
    ref_trout, ref_swimmer = reference_fn(trout.V), reference_fn(swimmer.V)
    ts = TimingSet(pairs)
    for name, ref_fn in (("reference_pass_trout", ref_trout),
                         ("reference_pass_swimmer", ref_swimmer)):
        ts.add(name, name, ref_fn, ref_fn, ratio=False)
    threads = os.cpu_count() or 1
    pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="bandwidth")
    # the machine's bandwidth over arrays of the swimmer frame's bytes, in the same rounds
    for name, (fn, nbytes) in bandwidth_passes(swimmer.V.nbytes, pool, threads).items():
        ts.add(f"bandwidth_{name}_over_reference", f"bandwidth_{name}", ref_swimmer, fn)
        fig[f"bandwidth_{name}_bytes"] = nbytes
    fig["bandwidth_threads"] = threads
    # every method at a new cycle time per call, as in a cycle: no state kept per
    # time (the fish's frame table, the hybrid's spine) is reused
    m = _method_timings(ts, trout, swimmer, ref_trout, ref_swimmer, fig, log)
    pose, fpose, refs = _measure_timings(ts, m, trout, swimmer, ref_trout, ref_swimmer, t)
    if heavy:
        _heavy_timings(ts, m, trout, swimmer, pose, fpose, ref_swimmer, t, fig)
    fig["floor_bytes"] = floor_bytes(trout, swimmer, measure_kernel(refs[0], swimmer),
                                     measure_kernel(refs[1], trout))
    log(f"  {len(ts.timings)} timings set up; their pairs in rounds")
    counters = cpu_counters()
    t0 = time.perf_counter()
    try:
        results = in_rounds(ts.timings, log)
    finally:
        pool.shutdown()
    fig["rounds_seconds"] = time.perf_counter() - t0
    fig["rounds_cpu_steal"] = steal_share(counters, cpu_counters())
    spread = _gathered(results, ts.use, trout, fig)
    if not heavy:
        return fig
    stl = stl_figures(pose.V, swimmer.F, folder, min(pairs, STL_PAIRS))
    spread.update(stl.pop("spread_stl"))
    fig.update(stl)
    fig["mesh_bytes_swimmer"] = int(swimmer.V.nbytes + swimmer.F.nbytes)
    return fig


def floor_bytes(trout: Body, swimmer: Body, measures: MeasureKernel,
                measures_fish: MeasureKernel) -> dict:
    """Bytes each step reads and writes at least (:func:`~undulate.bench.bandwidth.step_bytes`).

    - the reference pass: reads ``V``, writes ``V @ R.T + t`` (as many bytes);
    - every deformation: reads the rest vertices ``V0`` and writes the posed vertices
      and their bend angles (``n`` float64); the volume-corrected and hybrid frames
      also read the faces once (the volume cubic sums every face), counted as int32
      indices (``12 m`` bytes), as the compiled passes read them;
    - the measures: read the posed vertices, their bend angles, the faces and the
      prone reference the passes compare with (unit normals, edges and their rest
      lengths; the crease test reads only the few edges that can crease), write a few
      numbers;
    - the self-intersection test: reads the float32 frame and the faces (int32
      indices), writes the pairs (none on the bench's frame).

    Returns
    -------
    dict
        ``step: {"read", "written", "total"}`` in bytes, the steps named as their
        ``*_over_reference`` ratios without the suffix.
    """
    def deformation(body, faces=False):
        return step_bytes(read=(body.V,) + ((face_bytes(body),) if faces else ()),
                          written=(body.V, 8 * body.n_vertices))

    def face_bytes(body):  # int32 indices: what the compiled passes read below 2**31
        return 4 * 3 * body.n_faces

    def measured(body, mk):
        return step_bytes(read=(body.V, 8 * body.n_vertices, mk.F, mk.normals, mk.edges,
                                mk.edge_length0))

    out = {"reference_pass": step_bytes(read=(swimmer.V,), written=(swimmer.V,))}
    for name in ("fish", "fish_kernel", "fish_shift", "fish_simple"):
        out[name] = deformation(trout)
    for name in ("rigid", "skin", "skin_kernel"):
        out[name] = deformation(swimmer)
    for name in ("volume_corrected", "hybrid"):
        out[name] = deformation(swimmer, faces=True)
    out["measures"] = out["measures_kernel"] = measured(swimmer, measures)
    out["measures_fish"] = measured(trout, measures_fish)
    out["self_intersections"] = step_bytes(read=(4 * 3 * swimmer.n_vertices,
                                                 face_bytes(swimmer)))
    return out


def _laid_out_bodies(faces: int, fig: dict, log: Callable[[str], None]) -> tuple[Body, Body]:
    """The bench's trout and swimmer laid out as at load; the layout's seconds into ``fig``."""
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
    return trout, swimmer


def _method_timings(ts: TimingSet, trout: Body, swimmer: Body, ref_trout, ref_swimmer,
                    fig: dict, log: Callable[[str], None]) -> Methods:
    """Every method's frame against the reference pass, the compiled kernels' too."""
    fd = fish_deformation(trout)
    for name in (m for m in FISH_METHODS if m != "length-corrected"):  # no solve
        d = fish_deformation(trout, method=name)
        ts.add(f"fish_{name}_over_reference", f"fish_{name}", ref_trout, at_new_times(d.pose))
    ts.add("fish_over_reference", "fish_length_corrected", ref_trout, at_new_times(fd.pose))
    trout_k = renumbered(trout, axial_order(trout.V))
    fdk = fish_deformation(trout_k)
    ts.add("fish_kernel_over_reference", "fish_length_corrected_kernel", ref_trout,
           at_new_times(fdk.pose))
    rd = rigid_deformation(swimmer)
    ts.add("rigid_over_reference", "rigid", ref_swimmer, at_new_times(rd.pose))
    sd = skin_stretched_deformation(swimmer)
    ts.add("skin_over_reference", "skin_stretched", ref_swimmer, at_new_times(sd.pose))
    order = part_order(sd.weights, swimmer.V[:, 0])
    swimmer_k = renumbered(swimmer, order)
    sdk = skin_stretched_deformation(swimmer_k)
    ck = ChainKernel.build(sdk)
    ts.add("skin_kernel_over_reference", "skin_stretched_kernel", ref_swimmer,
           at_new_times(ck.pose))
    fig["volume_corrected"] = fig["hybrid"] = None
    try:
        vd = volume_corrected_deformation(swimmer)
        ts.add("volume_corrected_over_reference", "volume_corrected", ref_swimmer,
               at_new_times(vd.pose))
    except Exception as exc:  # report, do not stop the bench
        log(f"  volume-corrected: {type(exc).__name__}: {exc}")
    try:
        hd = hybrid_deformation(swimmer, sd.kick)
        ts.add("hybrid_over_reference", "hybrid", ref_swimmer, at_new_times(hd.pose))
        # the spine alone at a new time: u_H, lengths and the backbone tables
        ts.add("hybrid_spine_over_reference", "hybrid_spine", ref_swimmer,
               at_new_times(lambda tt: hd.state(tt).table, t0=0.6), ratio=False)
    except ImportError:
        fig["hybrid_status"] = "missing"
    except Exception as exc:
        fig["hybrid_status"] = f"error: {type(exc).__name__}: {exc}"
    return Methods(fish=fd, fish_kernel=fdk, rigid=rd, skin=sd, kernel_swimmer=swimmer_k,
                   kernel_skin=sdk, skin_kernel=ck)


def _measure_timings(ts: TimingSet, m: Methods, trout: Body, swimmer: Body, ref_trout,
                     ref_swimmer, t: float) -> tuple:
    """The measures of one frame (shipped path and kernel) against the reference pass.

    Returns the skin-stretched swimmer's and the trout's poses at ``t`` they measure,
    and the two prone references.
    """
    pose = m.skin.pose(t)
    ref = ProneReference.of(swimmer, prone_skeleton(m.skin, swimmer))
    ts.add("measures_over_reference", "measures", ref_swimmer,
           lambda: measure_pose(ref, swimmer, pose, intersections=False))
    pose_k = m.skin_kernel.pose(t)
    swimmer_k = m.kernel_swimmer
    ref_k = ProneReference.of(swimmer_k, prone_skeleton(m.kernel_skin, swimmer_k))
    mk = MeasureKernel.build(ref_k, swimmer_k)
    ts.add("measures_kernel_over_reference", "measures_kernel", ref_swimmer,
           lambda: mk.measure(pose_k))
    fpose = m.fish.pose(t)
    fref = ProneReference.of(trout, prone_skeleton(m.fish, trout))
    ts.add("measures_fish_over_reference", "measures_fish", ref_trout,
           lambda: measure_pose(fref, trout, fpose, intersections=False))
    return pose, fpose, (ref, fref)


def _heavy_timings(ts: TimingSet, m: Methods, trout: Body, swimmer: Body, pose, fpose,
                   ref_swimmer, t: float, fig: dict) -> None:
    """The self-intersection detector, the naive solver and libigl's skinning, against theirs."""
    fig_si, si = intersection_timings(swimmer, trout, pose.V, m.rigid.pose(t).V, fpose.V,
                                      ref_swimmer, ts.pairs)
    fig.update(fig_si)
    ts.timings.update(si)
    ts.use["self_intersections_over_reference"] = ("self_intersections", True, 1.0)
    ts.use["self_intersections_over_igl"] = (None, True, 1.0)
    # the naive solver on its vertex sample against the fish frame it replaces (the
    # method's and the kernel's): each pair's naive side is the whole sample in
    # NAIVE_CHUNKS calls, merged one by one with as long a side of fish frames (the
    # machine's speed for such compute-bound Python code swings by up to 2x from
    # one second to the next); the ratio scales the sample to all vertices
    sample = naive_sample(trout.n_vertices, NAIVE_SAMPLE)
    for name, pose_at in (("naive_over_fish", at_new_times(m.fish.pose)),
                          ("naive_over_fish_kernel", at_new_times(m.fish_kernel.pose, t0=0.5))):
        ts.add(name, None, pose_at, naive_in_chunks(m.fish, t, sample, NAIVE_CHUNKS),
               method_calls=NAIVE_CHUNKS,  # a call: one chunk of the sample
               scale=NAIVE_CHUNKS * trout.n_vertices / len(sample))
    M, transforms = lbs_setup(m.skin)
    T = transforms(t)
    ts.add("skin_over_igl_lbs", None, lambda: M @ transforms(t), at_new_times(m.skin.pose))
    ts.add("skin_kernel_over_igl_lbs", None, lambda: M @ transforms(t),
           at_new_times(m.skin_kernel.pose))
    fig["igl_lbs_vs_skin_max_m"] = float(np.abs(M @ T - pose.V).max())


def _gathered(results: dict, use: dict, trout: Body, fig: dict) -> dict:
    """The rounds' results into ``fig`` (figures, errors) and its ``"spread"`` (the ratios)."""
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
            res = scaled(res, scale)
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
    return spread
