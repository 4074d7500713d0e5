"""Performance of undulate measured as ratios within one run (``undulate bench``).

:func:`run_bench` measures the timings of :mod:`undulate.bench.timings` at the mesh
size asked for (and at 10 k and 100 k triangles with ``scaling``), each ratio in
interleaved pairs run in rounds (:mod:`undulate.bench.pairs`), then the peak memory of
a cycle in a subprocess, and gathers the ratios, their targets and the scaling.  The
machine's load (:func:`undulate.bench.machine.machine_load`) is recorded before and
after.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

from undulate.bench.bandwidth import floor_ratio
from undulate.bench.machine import blas_info, blas_thread_note, machine_load, own_peak_rss
from undulate.bench.timings import PAIRS_PER_REPEAT, shuffled_trout, size_figures
from undulate.body.layout import laid_out
from undulate.cycle import run_cycle
from undulate.deform.fish.fish import fish_deformation
from undulate.errors import ConfigError
from undulate.mesh.io.stl import write_stl
from undulate.vocabulary import HYBRID, RIGID

#: ``ratio: (comparison, bound)`` at 1 M triangles.
TARGETS = {
    "fish_over_reference": ("<=", 1.5),
    "skin_over_reference": ("<=", 1.0),
    "rigid_over_reference": ("<=", 2.0),
    "volume_corrected_over_reference": ("<=", 2.0),
    "hybrid_over_reference": ("<=", 2.0),
    "fish_over_floor": ("<=", 3.0),
    "skin_over_floor": ("<=", 3.0),
    "rigid_over_floor": ("<=", 3.0),
    "volume_corrected_over_floor": ("<=", 3.0),
    "hybrid_over_floor": ("<=", 3.0),
    "measures_over_reference": ("<=", 2.0),
    "naive_over_fish": (">=", 3000.0),
    "skin_over_igl_lbs": ("<=", 1.0),
    "stl_write_over_tofile": ("<=", 4.0),
    "peak_rss_over_mesh_bytes": ("<=", None),  # 6 x (V + F bytes) + 300 MB, set per run
    "per_triangle_1m_over_100k": ("<=", 1.5),
    "self_intersections_over_reference": ("<=", 10.0),
    "self_intersections_over_igl": ("<=", 0.05),
}
#: The steps whose time is also reported over its floor (``<step>_over_floor``), the
#: bytes of :func:`undulate.bench.timings.floor_bytes` at the machine's bandwidth.
FLOOR_STEPS = ("reference_pass", "fish", "fish_kernel", "fish_shift", "fish_simple", RIGID,
               "skin", "skin_kernel", "volume_corrected", HYBRID, "measures",
               "measures_kernel", "measures_fish", "self_intersections")
#: The bandwidth passes (:func:`undulate.bench.bandwidth.bandwidth_passes`).
BANDWIDTH_PASSES = ("copy", "copy_threaded", "triad", "triad_threaded")
MEMORY_FRAMES = 100
#: The smaller sizes ``--scaling`` measures besides ``--faces`` (those below it).
SCALING_FACES = (10_000, 100_000, 1_000_000)
DEFAULT_REPEATS = 12
#: ``--quick``: one repeat (5 pairs a ratio, libigl's 3), a 20-frame memory cycle (the
#: peak of a cycle is reached in its first frames).
QUICK_REPEATS = 1
QUICK_MEMORY_FRAMES = 20
#: Largest ``--faces``: the bench holds both bodies, their reference structures, the
#: detector's plan and libigl's arrays at once (about 1.7 GB at 1 M triangles,
#: ``bench_peak_rss_bytes``), so 5 M stays well inside a 24 GB machine.
MAX_BENCH_FACES = 5_000_000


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


def start_peak_memory(faces: int, frames: int, folder: Path) -> subprocess.Popen:
    """Start :func:`memory_child` in a subprocess (one BLAS thread); returns the process."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    code = ("import json, sys; from undulate.bench.run import memory_child; "
            f"print(json.dumps(memory_child({int(faces)}, {int(frames)}, {str(folder)!r})))")
    return subprocess.Popen([sys.executable, "-c", code], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def peak_memories(sizes: list[int], frames: int, folder: Path,
                  log: Callable[[str], None]) -> dict:
    """:func:`memory_child` at each of ``sizes`` triangles in turn; ``size: record or None``."""
    out: dict = {}
    for n in sizes:
        log(f"peak memory: {frames}-frame cycle at {n} triangles in a subprocess")
        child = start_peak_memory(n, frames, folder)
        stdout, err = child.communicate()
        out[n] = None
        if child.returncode == 0:
            out[n] = json.loads(stdout.strip().splitlines()[-1])
        else:
            log(f"memory subprocess failed: {err.strip().splitlines()[-1:]}")
    return out


def run_bench(faces: int = 1_000_000, *, repeats: int | None = None,
              scaling: bool = False, memory: bool = True, quick: bool = False,
              log: Callable[[str], None] = print) -> dict:
    """Measure everything of ``undulate bench`` and return the figures and ratios.

    Parameters
    ----------
    faces : int
        Triangles of both bodies.
    repeats : int, optional
        Repeats per median (:data:`DEFAULT_REPEATS`, or :data:`QUICK_REPEATS` with
        ``quick``).
    scaling : bool
        Also measure at 10 k and 100 k triangles.
    memory : bool
        Measure the peak memory of a cycle in a subprocess (:data:`MEMORY_FRAMES`
        frames, :data:`QUICK_MEMORY_FRAMES` with ``quick``).
    quick : bool
        Every ratio of the full bench with fewer pairs (``undulate bench --quick``).
    log : callable
        Progress lines.

    Returns
    -------
    dict
        ``figures`` (seconds, bytes), ``ratios``, ``spread``, ``targets`` (with
        ``met``), ``bandwidth``, ``blas``, ``scaling``, ``load`` and ``notes``.
    """
    if repeats is None:
        repeats = QUICK_REPEATS if quick else DEFAULT_REPEATS
    memory_frames = QUICK_MEMORY_FRAMES if quick else MEMORY_FRAMES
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
        smaller = [n for n in SCALING_FACES if n < faces] if scaling else []
        for n in smaller:
            log(f"scaling at {n} triangles")
            sizes[n] = size_figures(n, repeats, log, heavy=False, folder=tmp)
        sizes[faces] = {k: fig[k] for k in fig}
        # After the timings: a concurrent cycle shares the memory bus and slows them.
        mems = peak_memories(smaller + [faces] if memory else [], memory_frames,
                             tmp / "mem", log)
    mem = mems.get(faces)
    if mem:
        fig["peak_rss_bytes"] = mem["peak_rss_bytes"]
        fig["memory_cycle_mesh_bytes"] = mem["mesh_bytes"]
        fig["memory_cycle_seconds"] = mem["seconds"]
    ratios = _ratios(fig, mem)
    bandwidth = _bandwidth(fig)
    ratios.update(_floor_ratios(fig, bandwidth))
    scal = _scaling(sizes)
    if len(sizes) > 1:
        scal["peak_rss_over_mesh_bytes"] = {
            str(n): m["peak_rss_bytes"] / m["mesh_bytes"] for n, m in mems.items() if m}
    if scal.get("per_triangle_1m_over_100k") is not None:
        ratios["per_triangle_1m_over_100k"] = scal["per_triangle_1m_over_100k"]
    targets = _targets(ratios, mem)
    spread = fig.pop("spread")
    for n in sizes:
        sizes[n].pop("spread", None)
    fig["bench_peak_rss_bytes"] = own_peak_rss()
    return {"faces": faces, "quick": bool(quick), "repeats": repeats,
            "pairs": PAIRS_PER_REPEAT * repeats + 1,
            "blas_threads": blas_thread_note(), "blas": blas_info(), "bandwidth": bandwidth,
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
    for name in BANDWIDTH_PASSES:  # the machine's bandwidth passes, in reference passes
        r[f"bandwidth_{name}_over_reference"] = pr(f"bandwidth_{name}_over_reference")
    if mem:
        r["peak_rss_over_mesh_bytes"] = mem["peak_rss_bytes"] / mem["mesh_bytes"]
    return r


def _bandwidth(fig: dict) -> dict:
    """The bandwidth passes' rates and the fastest, from their pairs with the reference pass.

    Returns
    -------
    dict
        ``passes``: each pass's ``bytes``, median ``seconds``, ``bytes_per_s`` and
        ``over_reference`` (the median of its pairs' ratios); ``floor_pass``: the pass
        whose paired ratio moves the most bytes per reference pass, whose rate
        ``bytes_per_s`` the floors use; empty where no pass ran.
    """
    sp = fig.get("spread", {})
    passes = {}
    for name in BANDWIDTH_PASSES:
        key = f"bandwidth_{name}_over_reference"
        if key in sp:
            b = fig[f"bandwidth_{name}_bytes"]
            passes[name] = {"bytes": b, "seconds": sp[key]["method"],
                            "bytes_per_s": b / sp[key]["method"],
                            "over_reference": sp[key]["ratio"]}
    if not passes:
        return {}
    best = max(passes, key=lambda k: passes[k]["bytes"] / passes[k]["over_reference"])
    return {"passes": passes, "floor_pass": best, "bytes_per_s": passes[best]["bytes_per_s"],
            "threads": fig.get("bandwidth_threads")}


def _floor_ratios(fig: dict, bandwidth: dict) -> dict:
    """Each step of :data:`FLOOR_STEPS` over its floor (:func:`floor_ratio`), spread too.

    The floor's seconds go into ``fig`` (``floor_<step>``); the spread of a floor
    ratio is its step's pairs scaled by the same factor (under ``spread``).
    """
    sp = fig.get("spread", {})
    nbytes = fig.get("floor_bytes", {})
    out: dict = {}
    if not bandwidth:
        return out
    best = bandwidth["passes"][bandwidth["floor_pass"]]
    ref_sw = fig.get("reference_pass_swimmer")
    for step in FLOOR_STEPS:
        key = f"{step}_over_reference"
        if step not in nbytes or not ref_sw or (step != "reference_pass" and key not in sp):
            continue
        on_trout = step.startswith("fish") or step == "measures_fish"
        ref_s = fig["reference_pass_trout"] if on_trout else ref_sw
        over_ref = 1.0 if step == "reference_pass" else sp[key]["ratio"]
        r = floor_ratio(over_ref, ref_s, best["over_reference"], best["bytes"], ref_sw,
                        nbytes[step]["total"])
        fig[f"floor_{step}"] = nbytes[step]["total"] / bandwidth["bytes_per_s"]
        out[f"{step}_over_floor"] = r
        if step != "reference_pass":
            f = r / over_ref
            sp[f"{step}_over_floor"] = {k: sp[key][k] * f for k in ("min", "q1", "q3", "max")
                                        } | {"ratio": r, "pairs": sp[key]["pairs"],
                                             "scaled_from": key}
    return out


def _scaling(sizes: dict) -> dict:
    """Per-frame seconds at each size, the same per vertex (ns), and the per-triangle ratio.

    ``per_vertex_ns``: each figure over its body's vertices (the trout's for the fish,
    the swimmer's otherwise), in nanoseconds, so that a flat row is linear cost.
    """
    keys = ("fish_length_corrected", "fish_length_corrected_kernel", "skin_stretched",
            "skin_stretched_kernel", RIGID, "volume_corrected", HYBRID, "measures",
            "measures_kernel", "reference_pass")
    out = {str(n): {k: sizes[n].get(k) for k in keys} | {"faces": sizes[n]["swimmer_faces"]}
           for n in sorted(sizes)}
    if len(sizes) > 1:
        def per_vertex(fig, k):
            nv = fig["trout_vertices"] if k.startswith("fish") else fig["swimmer_vertices"]
            return None if fig.get(k) is None else 1e9 * fig[k] / nv
        out["per_vertex_ns"] = {str(n): {k: per_vertex(sizes[n], k) for k in keys}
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


def bench_table(result: dict) -> str:
    """A readable table: figure, value, quartiles of its pairs, target, met?.

    The bandwidth passes' rates follow the figures (GB/s), then the BLAS numpy uses.
    """
    rows = [("figure", "value", "q1-q3", "target", "met?")]
    for k, v in result["figures"].items():
        if isinstance(v, float):
            plain = (k == "naive_fish_per_vertex" or "bytes" in k or k.endswith(("_m", "_steal"))
                     or "_over_" in k)
            rows.append((k, f"{v:.4g}" if plain else f"{v * 1e3:.3f} ms", "", "", ""))
        elif isinstance(v, int):
            rows.append((k, str(v), "", "", ""))
    for name, p in result.get("bandwidth", {}).get("passes", {}).items():
        best = " (floor)" if name == result["bandwidth"]["floor_pass"] else ""
        rows.append((f"bandwidth_{name}_rate", f"{p['bytes_per_s'] / 1e9:.3g} GB/s{best}", "", "",
                     ""))
    for k, v in result["ratios"].items():
        tg = result["targets"].get(k)
        sp = result.get("spread", {}).get(k)
        q = "" if sp is None else f"{sp['q1']:.3g}-{sp['q3']:.3g}"
        met = "" if tg is None else {True: "yes", False: "NO", None: "n/a"}[tg["met"]]
        rows.append((k, "n/a" if v is None else f"{v:.3g}", q, tg["target"] if tg else "", met))
    w = [max(len(r[i]) for r in rows) for i in range(5)]
    lines = ["  ".join(c.ljust(w[i]) for i, c in enumerate(r)).rstrip() for r in rows]
    lines.insert(1, "  ".join("-" * x for x in w))
    blas = result.get("blas") or {}
    rt = blas.get("runtime") or {}
    env = {k: v for k, v in (blas.get("environment") or {}).items() if v is not None}
    lines.append(f"BLAS: {rt.get('corename', 'unknown kernel')} "
                 f"({(blas.get('build') or {}).get('name', 'unknown')}, numpy "
                 f"{blas.get('numpy', '?')}); set: "
                 + (", ".join(f"{k}={v}" for k, v in env.items()) or "none"))
    if result.get("quick"):
        lines.append(f"quick: {result['pairs']} pairs a ratio; the spread is its quartiles; "
                     "the full bench is the record")
    return "\n".join(lines)
