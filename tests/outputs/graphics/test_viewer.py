"""``viewer.html``: its data from the run's files, and the page played by a real Chromium."""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from graphics_tools import F_HZ, FRAMES, HERE, TOOLS, trout_case
from PIL import Image

from undulate.errors import OutputError
from undulate.measure.metrics import METRIC_COLUMNS
from undulate.outputs.graphics.gltf import write_glb
from undulate.outputs.graphics.viewer import WEB, run_page_data, viewer_html, write_viewer

#: The frames of the toy run given a fold (frame 2) and an added self-intersection (frame 5).
DEFECTS = {2: (3, 0), 5: (0, 4)}
SCREENSHOT = HERE.parents[2] / "docs" / "figures" / "viewer.png"


def metrics_text(frames: int) -> str:
    """A metrics.csv of ``frames`` rows with known errors and the defects of DEFECTS."""
    rows = [",".join(METRIC_COLUMNS)]
    for k in range(frames):
        folds, added = DEFECTS.get(k, (0, 0))
        values = {c: 0.0 for c in METRIC_COLUMNS}
        values.update(frame=k, t=k / frames, length_error_pct=0.1 * np.sin(2 * np.pi * k / frames),
                      volume_error_pct=-0.05, area_deviation_pct=0.02 * k, folds=folds,
                      self_intersections=added, self_intersections_added=added,
                      self_intersections_adjacent=0)
        rows.append(",".join(str(values[c]) for c in METRIC_COLUMNS))
    return "\n".join(rows) + "\n"


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory):
    """A run folder: a 2,000-triangle trout's cycle.glb with two parts, metrics and summary."""
    body, V0, frames, _ = trout_case()
    folder = tmp_path_factory.mktemp("viewer")
    parts = (V0[:, 0] > np.median(V0[:, 0])).astype(int)
    write_glb(folder / "cycle.glb", V0, body.F, iter(frames),
              [k / (FRAMES * F_HZ) for k in range(FRAMES)], period=1 / F_HZ, parts=parts,
              part_names=["head", "tail"], name="trout")
    (folder / "metrics.csv").write_text(metrics_text(FRAMES))
    (folder / "summary.json").write_text(json.dumps({"method": "length-corrected",
                                                     "status": "complete"}))
    write_viewer(folder, from_above=True)
    return folder


def embedded(html: str, element: str) -> str:
    """The text of the ``<script id=element>`` of the page."""
    return re.search(rf'<script id="{element}"[^>]*>(.*?)</script>', html, re.S).group(1)


def test_page_holds_the_glb_and_the_run(run_folder):
    html = (run_folder / "viewer.html").read_text()
    assert base64.b64decode(embedded(html, "glb")) == (run_folder / "cycle.glb").read_bytes()
    data = json.loads(embedded(html, "run-data"))
    assert data["from_above"] and data["status"] == "complete"
    assert data["title"] == "trout: length-corrected"
    assert data["frames"] == FRAMES and data["part_names"] == ["head", "tail"]
    assert data["f_hz"] == pytest.approx(F_HZ, rel=1e-6)      # the glb's period is float32
    assert data["defect_frames"] == sorted(DEFECTS)
    assert data["metrics"]["area_deviation_pct"] == pytest.approx(0.02 * np.arange(FRAMES))
    # outside the three.js bundle, nothing on the page names a file or address to load
    bundle = (WEB / "three-viewer.min.js").read_text()
    own = html.replace(embedded(html, "glb"), "").replace(bundle, "")
    assert bundle in html and not re.search(r"\b(src|href)\s*=|url\(|https?:", own)


def test_page_data_escapes_and_refuses(run_folder):
    glb = (run_folder / "cycle.glb").read_bytes()
    data = run_page_data(glb, metrics_text(2), {"method": "</script><b>"}, where=run_folder)
    html = viewer_html(glb, data)
    assert "</script><b>" not in html
    assert json.loads(embedded(html, "run-data"))["method"] == "</script><b>"
    with pytest.raises(OutputError, match="not a binary glTF"):
        run_page_data(b"{}", metrics_text(2), {}, where=run_folder)
    with pytest.raises(OutputError, match="metrics.csv"):
        run_page_data(glb, "frame,t\n0,0\n", {}, where=run_folder)


def browser() -> tuple[str, Path] | None:
    """Chromium and the npm playwright-core package that drives it, or None."""
    chromium = os.environ.get("UNDULATE_CHROMIUM") or shutil.which("chromium")
    core = Path(os.environ.get("UNDULATE_PLAYWRIGHT_CORE",
                               TOOLS / "node_modules" / "playwright-core"))
    if chromium and (core / "package.json").is_file() and shutil.which("node"):
        return chromium, core
    return None


def test_viewer_plays_in_chromium(run_folder, tmp_path):
    found = browser()
    if found is None:
        pytest.skip("chromium or npm playwright-core (or node) is absent; set UNDULATE_CHROMIUM "
                    "and UNDULATE_PLAYWRIGHT_CORE, or run .ci/graphics.sh")
    chromium, core = found
    shot = tmp_path / "viewer.png"
    out = subprocess.run(["node", str(HERE / "browse_viewer.js"), str(core), chromium,
                          str(run_folder / "viewer.html"), str(shot), str(tmp_path / "profile")],
                         capture_output=True, text=True, timeout=600, check=True)
    report = json.loads(out.stdout)
    assert "failure" not in report, report.get("failure")
    assert report["refused"] == []                       # offline: no request but the page
    assert report["console_errors"] == [] and report["page_errors"] == []
    s = report["states"]
    assert s["first"]["ready"] and s["first"]["error"] is None
    assert s["first"]["period"] == pytest.approx(1 / F_HZ, rel=1e-6)
    assert s["playing"]["elapsed"] > s["first"]["elapsed"]        # the animation time advances
    assert s["pausedLater"]["time"] == s["paused"]["time"]         # and stops on pause
    assert s["scrubbed"]["time"] == pytest.approx(0.5 / F_HZ)      # the scrub bar sets it
    assert report["speed"] == 0.25
    assert report["part_swatches"] == 2 and report["defect_buttons"] == len(DEFECTS)
    px = report["pixels"]   # the trout covers part of the canvas, shaded in many colours
    assert 0.005 < px["differ"] / (px["width"] * px["height"]) < 0.9 and px["colours"] > 50
    with Image.open(shot) as im:   # and the screenshot shows the two part colours
        rgb = np.asarray(im.convert("RGB")).reshape(-1, 3).astype(int)
    head, tail = np.array([0x7F, 0xA8, 0x9A]), np.array([0xD2, 0x89, 0x4A])
    for colour in (head, tail):
        near = np.abs(rgb - colour).sum(axis=1) < 60
        assert near.sum() > 100
    if os.environ.get("UNDULATE_KEEP_SCREENSHOT"):
        shutil.copyfile(shot, SCREENSHOT)
