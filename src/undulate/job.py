"""What a run is asked to do: its output folder, frames and formats, the files it reads and writes.

:class:`JobOptions` merges the command line over the configuration's ``[output]``
table; :func:`run_inputs` and :func:`run_claims` name the files a run reads (none of
them may lie in its output folder) and the ones it writes there.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from undulate.body.body import Body
from undulate.config import Settings
from undulate.errors import ConfigError
from undulate.limits import MAX_FRAMES, check_count
from undulate.vocabulary import FORMATS, LANDMARKS_AUTO, SELF_INTERSECTIONS


@dataclass(frozen=True)
class JobOptions:
    """How a run writes: folder, frames, formats and what to do on folds.

    ``intersections`` is the self-intersection check of :func:`undulate.cycle.run_cycle`:
    ``"auto"`` (default), ``"all"``, ``"sampled"`` or ``"none"``.
    """

    out: Path
    frames: int = 40
    formats: tuple = ("stl",)
    stl_binary: bool = True
    intersections: str = "auto"
    on_fold: str = "warn"
    overwrite: bool = False
    plots: bool = False
    progress: bool | None = None
    repair: bool = False
    momentum_free: bool = False


def job_options(settings: Settings, *, out=None, frames=None, formats=None, overwrite=None,
                on_fold=None, plots=None, intersections=None, repair=False,
                momentum_free=False) -> JobOptions:
    """Merge command-line overrides (not None) over the configuration's ``[output]`` table."""
    o = settings.output
    default_out = Path("out") / (settings.get("body", "kind", "fish"))
    fmts = formats if formats is not None else tuple(o.get("formats", ("stl",)))
    if frames is not None:
        n_frames = check_count(frames, key="--frames", hi=MAX_FRAMES)
    else:
        n_frames = check_count(o.get("frames", 40), key="output.frames", hi=MAX_FRAMES,
                               where=str(settings.source or "configuration"))
    unknown = [f for f in fmts if f not in FORMATS]
    if unknown:
        raise ConfigError(
            f"--formats {','.join(fmts)}: unknown {', '.join(map(repr, unknown))}; choose from "
            f"{', '.join(FORMATS)}"
        )
    checks = intersections or o.get("self_intersections", "auto")
    if checks not in SELF_INTERSECTIONS:
        raise ConfigError(
            f"--self-intersections {checks!r} is not one of: {', '.join(SELF_INTERSECTIONS)}"
        )
    return JobOptions(
        out=Path(out if out is not None else o.get("folder", default_out)),
        frames=n_frames,
        formats=tuple(fmts),
        stl_binary=o.get("stl", "binary") == "binary",
        intersections=checks,
        on_fold=on_fold or o.get("on_fold", "warn"),
        overwrite=bool(overwrite if overwrite is not None else o.get("overwrite", False)),
        plots=bool(plots if plots is not None else o.get("plots", False)),
        repair=bool(repair),
        momentum_free=bool(momentum_free),
    )


def run_inputs(settings: Settings, body: Body | None = None) -> list:
    """Every input file of a run: mesh, configuration, landmarks, part labels and wave table.

    Parameters
    ----------
    settings : Settings
        Validated configuration.
    body : Body, optional
        The body read, whose ``source`` is added.

    Returns
    -------
    list of str or Path
        The paths given (none of them may lie in the output folder).
    """
    landmarks = settings.get("body", "landmarks")
    out = [settings.get("mesh", "path"), settings.source,
           landmarks if isinstance(landmarks, str) and landmarks != LANDMARKS_AUTO else None,
           settings.get("body", "parts"), settings.get("motion", "table")]
    if body is not None:
        out.append(body.source)
    return [p for p in out if p is not None]


def run_claims(options: JobOptions) -> list[str]:
    """What a run writes into its output folder: the claims of its marker.

    Parameters
    ----------
    options : JobOptions
        Formats and figures of the run.

    Returns
    -------
    list of str
        Names and patterns relative to the folder (see :mod:`undulate.outputs.folder`).
    """
    claims = ["metrics.csv", "summary.json", "frames", "landmarks.json", "landmarks.png"]
    if "stl" in options.formats:
        claims.append("frames/frame_*.stl")
    if "vtp" in options.formats:
        claims += ["frames/frame_*.vtp", "cycle.pvd"]
    if "foam" in options.formats:
        claims += ["foam", "foam/*"]
    if "glb" in options.formats:
        claims += ["cycle.glb", "viewer.html"]
    if "usd" in options.formats:  # and the crate USD exports before the atomic rename
        claims += ["cycle.usdc", ".cycle.usdc.*.tmp.usdc"]
    if options.plots:
        claims += ["plots", "plots/*"]
    return claims
