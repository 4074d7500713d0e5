"""Ctrl-C during a run: only complete frames stay, the summary says how many (exit 130)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import undulate.outputs.frames.stl_frame as frames_module
import undulate.pipeline as pipeline
from undulate.atomic import atomic_path
from undulate.cli import EXIT_INTERRUPTED, main
from undulate.deform.pose import Deformation
from undulate.mesh.io.stl import RECORD_DTYPE, read_stl

FRAMES = 6
STOP = 3  # the interrupt arrives while frame 3 is made


class _InterruptAt(Deformation):
    """A deformation that behaves as ``inner`` but raises KeyboardInterrupt at one frame."""

    def __init__(self, inner, t_stop: float):
        self._inner, self._t_stop = inner, t_stop
        self.name = inner.name
        self.prone_skeleton = inner.prone_skeleton

    def pose(self, t: float):
        if t >= self._t_stop:
            raise KeyboardInterrupt
        return self._inner.pose(t)

    def map_points(self, P0, t):
        return self._inner.map_points(P0, t)

    def velocity(self, t):
        return self._inner.velocity(t)

    def fold_check(self, t):
        return self._inner.fold_check(t)

    def report(self):
        return self._inner.report()


def _config(tmp_path):
    cfg = tmp_path / "fish.toml"
    cfg.write_text('[body]\ntriangles = 2000\n[method]\nname = "simple"\n')
    return cfg


def _check_run(out, completed: int, faces: int):
    written = sorted((out / "frames").iterdir())
    assert [p.name for p in written] == [f"frame_{k:04d}.stl" for k in range(completed)]
    for p in written:
        assert p.stat().st_size == 84 + RECORD_DTYPE.itemsize * faces
        tri = read_stl(p).triangles
        assert tri.shape == (faces, 3, 3) and np.isfinite(tri).all()
    assert not list(out.parent.rglob("*.tmp"))
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    assert summary["frames"] == completed
    rows = (out / "metrics.csv").read_text().strip().splitlines()
    assert len(rows) == 1 + completed


def test_interrupt_in_pose_keeps_complete_frames(tmp_path, monkeypatch, capsys):
    real = pipeline.build_deformation
    monkeypatch.setattr(pipeline, "build_deformation",
                        lambda body, settings: _InterruptAt(real(body, settings), STOP / FRAMES))
    out = tmp_path / "out"
    code = main(["run", str(_config(tmp_path)), "--frames", str(FRAMES), "--out", str(out)])
    assert code == EXIT_INTERRUPTED
    assert "interrupted" in capsys.readouterr().err
    _check_run(out, STOP, 2000)


def test_interrupt_while_a_frame_is_written(tmp_path, monkeypatch):
    """Ctrl-C in the middle of writing frame 3: its temporary file goes, it is not counted."""
    real = frames_module.write_stl

    def write_stl(path, V, F, **kw):
        if path.name == f"frame_{STOP:04d}.stl":
            with atomic_path(path) as tmp:
                tmp.write_bytes(b"half a frame")
                raise KeyboardInterrupt
        return real(path, V, F, **kw)

    monkeypatch.setattr(frames_module, "write_stl", write_stl)
    out = tmp_path / "out"
    code = main(["run", str(_config(tmp_path)), "--frames", str(FRAMES), "--out", str(out)])
    assert code == EXIT_INTERRUPTED
    assert not (out / "frames" / f"frame_{STOP:04d}.stl").exists()
    assert not list(tmp_path.rglob("*.tmp"))
    _check_run(out, STOP, 2000)


def test_a_half_written_frame_leaves_no_temporary_file(tmp_path):
    """The atomic writer alone: an interrupt inside the block removes the temporary file."""
    target = tmp_path / "frame.stl"
    target.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), atomic_path(target) as tmp:
        tmp.write_bytes(b"new but incomplete")
        raise KeyboardInterrupt
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frame.stl"]
