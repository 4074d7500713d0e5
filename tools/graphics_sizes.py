"""Sizes, writing times and float32 exactness of the frame outputs of the built-in cycles.

Usage: ``python tools/graphics_sizes.py [--frames 40] [--out DIR] [--json FILE]``.  For the
built-in trout and swimmer (their default methods and frequencies) the K poses are
computed once; then each writer is fed the same poses (best of two repetitions): STL
frames, the ``.vtp`` series, ``cycle.glb`` and ``cycle.usdc`` (the last two also need
``usd-core`` for USD).  Prints, per body, the bytes written, the seconds and their ratio
to the STL frames', and how many glTF position components float32 addition cannot
bring exactly onto the STL value (docs/graphics.md).
"""

from __future__ import annotations

import argparse
import json
import shutil
import tempfile
import time
from pathlib import Path

from undulate.body.build import build_body
from undulate.config import validate
from undulate.deform.build import build_deformation
from undulate.outputs.frames.series import VtpSeries, cycle_frequency
from undulate.outputs.frames.stl_frame import write_stl_frame
from undulate.outputs.graphics.animation import GlbSeries, UsdSeries

FORMATS = ("stl", "vtp", "glb", "usd")


def _size(p: Path) -> int:
    return p.stat().st_size if p.is_file() else sum(q.stat().st_size for q in p.rglob("*")
                                                    if q.is_file())


def _write(fmt: str, folder: Path, body, deformation, poses, f_hz: float):
    """Write one format; (path measured, GlbReport or None)."""
    K = len(poses)
    (folder / "frames").mkdir(parents=True)
    if fmt == "stl":
        for k, p in enumerate(poses):
            write_stl_frame(folder / "frames", k, K, body, p.V)
        return folder / "frames", None
    sink = {"vtp": lambda: VtpSeries(folder, body, deformation, f_hz=f_hz, frames=K),
            "glb": lambda: GlbSeries(folder / "cycle.glb", body, f_hz=f_hz, frames=K),
            "usd": lambda: UsdSeries(folder / "cycle.usdc", body, deformation, f_hz=f_hz,
                                     frames=K)}[fmt]()
    for k, p in enumerate(poses):
        sink(k, p)
    report = sink.close()
    target = {"vtp": folder, "glb": folder / "cycle.glb", "usd": folder / "cycle.usdc"}[fmt]
    return target, (report if fmt == "glb" else None)


def measure(kind: str, frames: int, root: Path) -> dict:
    """The figures of one built-in body (``kind`` "fish" or "human")."""
    settings = validate({"body": {"kind": kind}})
    body = build_body(settings)
    deformation = build_deformation(body, settings)
    f_hz = cycle_frequency(settings, kind)
    poses = [deformation.pose(k / frames) for k in range(frames)]
    out = {"body": body.name, "vertices": body.n_vertices, "faces": body.n_faces,
           "frames": frames, "f_hz": f_hz}
    for fmt in FORMATS:
        best = float("inf")
        for _ in range(2):
            folder = root / kind / fmt
            shutil.rmtree(folder, ignore_errors=True)
            t0 = time.perf_counter()
            target, report = _write(fmt, folder, body, deformation, poses, f_hz)
            best = min(best, time.perf_counter() - t0)
        out[fmt] = {"bytes": _size(target), "seconds": best}
        if report is not None:
            out["glb_components"] = 3 * frames * body.n_vertices
            out["glb_inexact"] = report.inexact
            out["glb_max_error_m"] = report.max_error * body.frame.scale
    for fmt in FORMATS:
        out[fmt]["ratio_to_stl"] = out[fmt]["seconds"] / out["stl"]["seconds"]
    return out


def main(argv=None) -> int:
    """Measure both built-in bodies and print (and optionally save) the figures."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=40)
    p.add_argument("--out", type=Path, help="keep the files here (default: a temporary folder)")
    p.add_argument("--json", type=Path, help="also write the figures to this file")
    args = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        root = args.out or Path(tmp)
        figures = {kind: measure(kind, args.frames, root) for kind in ("fish", "human")}
    for f in figures.values():
        print(f"{f['body']}: {f['vertices']} vertices, {f['faces']} triangles, {f['frames']} "
              f"frames; glTF components not reachable in float32: {f['glb_inexact']} of "
              f"{f['glb_components']}, largest {f['glb_max_error_m']:.2g} m")
        for fmt in FORMATS:
            print(f"  {fmt}: {f[fmt]['bytes']:>12,} B  {f[fmt]['ratio_to_stl']:5.2f} x STL time")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
