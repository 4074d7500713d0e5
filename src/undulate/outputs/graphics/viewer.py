"""``viewer.html``: one self-contained page that plays a run's ``cycle.glb`` in a browser.

The page holds everything it shows, so that it opens by a double click from the run's
folder with no network and no server: the parts of three.js it uses (bundled into one
classic script, ``web/three-viewer.min.js``, since a page opened from ``file://`` may not
import ES modules from other files), the ``.glb`` as base64, and the run's error curves
and fold or self-intersection frames (from ``metrics.csv`` and ``summary.json``) as JSON.
docs/graphics.md describes it.
"""

from __future__ import annotations

import base64
import csv
import io
import json
import struct
from pathlib import Path

from undulate.atomic import atomic_write_bytes
from undulate.errors import OutputError

__all__ = ["VIEWER_NAME", "run_page_data", "viewer_html", "write_viewer"]

#: File name of the page, beside ``cycle.glb``.
VIEWER_NAME = "viewer.html"
WEB = Path(__file__).resolve().parent / "web"
#: Columns of ``metrics.csv`` the page draws or lists.
_COLUMNS = ("frame", "t", "length_error_pct", "volume_error_pct", "area_deviation_pct", "folds",
            "self_intersections_added")
_MARKERS = ("/*THREE_VIEWER*/", "/*RUN_DATA*/", "/*GLB_BASE64*/")


def _glb_json(glb: bytes, where: Path) -> dict:
    """The JSON chunk of a binary glTF (the header and first chunk of the glTF 2.0 spec)."""
    if len(glb) < 20 or glb[:4] != b"glTF":
        raise OutputError(f"{where}: not a binary glTF; write it again with --formats glb")
    (length,) = struct.unpack_from("<I", glb, 12)
    return json.loads(glb[20:20 + length])


def _metric_columns(text: str) -> dict:
    """The drawn columns of ``metrics.csv`` text, as lists of numbers."""
    rows = list(csv.DictReader(io.StringIO(text)))
    cols = {}
    for c in _COLUMNS:
        cast = float if c in ("t",) or c.endswith("_pct") else int
        cols[c] = [cast(r[c]) for r in rows]
    return cols


def run_page_data(glb: bytes, metrics_text: str, summary: dict, *, where: Path,
                  from_above: bool = False) -> dict:
    """What the page shows besides the mesh: its title, the curves and the defect frames.

    Parameters
    ----------
    glb : bytes
        The run's ``cycle.glb``.
    metrics_text : str
        The run's ``metrics.csv``.
    summary : dict
        The run's ``summary.json``.
    where : Path
        The run's folder (named in errors).
    from_above : bool
        The body bends in its horizontal plane (a fish bending sideways): the page looks
        at it from above, else from its side.

    Returns
    -------
    dict
        ``from_above``, ``title``, ``method``, ``status``, ``f_hz`` (from the animation's
        last key, the period), ``frames``, ``part_names``, ``metrics`` (column → values) and
        ``defect_frames`` (frames with a fold or a self-intersection the motion added).
    """
    doc = _glb_json(glb, where / "cycle.glb")
    mesh = doc["meshes"][0]
    sampler = doc["animations"][0]["samplers"][0]
    period = float(doc["accessors"][sampler["input"]]["max"][0])
    try:
        metrics = _metric_columns(metrics_text)
    except (KeyError, ValueError, TypeError) as exc:
        raise OutputError(f"{where / 'metrics.csv'}: not the run's per-frame measures ({exc}); "
                          "run again") from None
    bad = [k for k, (f, s) in enumerate(zip(metrics["folds"], metrics["self_intersections_added"],
                                            strict=True)) if f > 0 or s > 0]
    name = str(doc["nodes"][-1].get("name", "undulate"))
    method = str(summary.get("method", ""))
    return {"from_above": bool(from_above),
            "title": f"{name}: {method}" if method else name, "method": method,
            "status": str(summary.get("status", "")), "f_hz": 1.0 / period,
            "frames": len(mesh["primitives"][0].get("targets", [])),
            "part_names": list(mesh.get("extras", {}).get("partNames", ["body"])),
            "metrics": metrics, "defect_frames": bad}


def viewer_html(glb: bytes, data: dict) -> str:
    """The page's text: the template with the bundle, the run's data and the ``.glb`` inlined.

    Parameters
    ----------
    glb : bytes
        The ``.glb`` to play.
    data : dict
        :func:`run_page_data`.

    Returns
    -------
    str
        HTML.
    """
    template = (WEB / "viewer_page.html").read_text(encoding="utf-8")
    bundle = (WEB / "three-viewer.min.js").read_text(encoding="utf-8")
    # "</" would end the <script> element that holds the JSON; "<\/" is the same JSON string
    payload = json.dumps(data, allow_nan=False).replace("</", "<\\/")
    parts = [bundle, payload, base64.b64encode(glb).decode("ascii")]
    for marker, text in zip(_MARKERS, parts, strict=True):
        head, sep, tail = template.partition(marker)
        if not sep:   # pragma: no cover - the template is part of the package
            raise OutputError(f"{WEB / 'viewer_page.html'}: lacks {marker}; reinstall undulate")
        template = head + text + tail
    return template


def write_viewer(folder: Path, *, from_above: bool = False) -> Path:
    """Write ``viewer.html`` into a run's folder from its ``cycle.glb``, metrics and summary.

    Parameters
    ----------
    folder : Path
        The run's folder, holding ``cycle.glb``, ``metrics.csv`` and ``summary.json``.
    from_above : bool
        Look at the body from above (see :func:`run_page_data`).

    Returns
    -------
    Path
        The page (written to a temporary name, then renamed).
    """
    folder = Path(folder)
    glb = (folder / "cycle.glb").read_bytes()
    summary = json.loads((folder / "summary.json").read_text(encoding="utf-8"))
    data = run_page_data(glb, (folder / "metrics.csv").read_text(encoding="utf-8"), summary,
                         where=folder, from_above=from_above)
    return atomic_write_bytes(folder / VIEWER_NAME, viewer_html(glb, data).encode("utf-8"))
