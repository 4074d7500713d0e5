"""The body of a configuration: a mesh file or a built-in body, oriented, unbent and laid out.

The body stage's part of a run: from the settings' ``[mesh]`` and ``[body]`` tables
(and a preset's bend plane) to the prepared :class:`~undulate.body.body.Body` that
every later stage reads.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.body.fish import DEFAULT_FIX_FRACTION, fish_body
from undulate.body.frame import BodyFrame, parse_unit
from undulate.body.layout import laid_out
from undulate.body.orientation import (
    TILT_BOUND,
    axes_from_shape,
    check_orientation,
    guess_orientation,
)
from undulate.body.orientation_frame import tilt_angle, turn_onto_own
from undulate.body.prepared import UNIT_AGREEMENT, read_record, record_path, recorded_frame
from undulate.body.straighten import straighten
from undulate.body.swimmer import swimmer_body
from undulate.body.trout import trout_body
from undulate.config import Settings
from undulate.errors import ConfigError
from undulate.mesh.repair.load import load_body_mesh
from undulate.vocabulary import CETACEAN_SHAPE, INPUT_AXES, PRESET_BEND_PLANE

#: The keys of ``[motion]`` that choose a wave; with none given a cetacean gets its own.
WAVE_KEYS = ("preset", "expression", "table", "parameters")
#: The note of a body that :func:`read_body` bent dorsoventrally for being a cetacean.
CETACEAN_NOTE = ("a cetacean (horizontal flukes): bent dorsoventrally with the cetacean "
                 "preset; give motion.preset or body.bend for another wave")


def build_body(settings: Settings, *, repair: bool = False, posed=None) -> Body:
    """Prepare the body of a configuration, laid out in memory for the per-frame passes.

    The body of :func:`read_body` with its vertices renumbered once along the axis
    (:func:`undulate.body.layout.laid_out`): the same surface and triangle order, with
    every per-frame pass reading nearly sequential memory whatever the input's vertex
    numbering.  ``Body.input_vertices`` maps back.

    Parameters
    ----------
    settings : Settings
        Validated configuration.
    repair : bool
        Repair the mesh file's safely fixable defects on loading (``--repair``).
    posed : callable, optional
        The pose change ``body.pose = "streamline"`` uses (see :func:`read_body`).

    Returns
    -------
    Body
    """
    return laid_out(read_body(settings, repair=repair, posed=posed))


def read_body(settings: Settings, *, repair: bool = False, posed=None) -> Body:
    """The body of a configuration as read: a mesh file, or the built-in trout or swimmer.

    Parameters
    ----------
    settings : Settings
        Validated configuration.
    repair : bool
        Repair the mesh file's safely fixable defects on loading (``--repair``).
    posed : callable, optional
        ``posed(V, F, where) -> V``, the pose change of a standing body into streamline
        (:func:`undulate.deform.human.posing.streamline_vertices`), given by the stage
        that runs the body (this one cannot import it); used when ``body.pose`` is set.

    Returns
    -------
    Body
        In the input's own vertex and face numbering.

    Raises
    ------
    ConfigError
        ``body.pose`` is set and no pose change is given.
    """
    kind = settings.get("body", "kind", "fish")
    path = settings.get("mesh", "path")
    notes: list = []
    record = None if path is None else read_record(path, notes)
    if kind != "fish":  # a human: the axes and unit given, or the record's
        axial, dorsal, unit = _mesh_frame(settings, record, path, notes)
        pose = settings.get("body", "pose")
        if pose is not None and posed is None:
            raise ConfigError(f"body.pose = {pose!r}: this command does not pose a body; "
                              "pose the mesh once with undulate pose and give the posed mesh")
        body = swimmer_body(path=path, landmarks=settings.get("body", "landmarks"),
                            posed=posed if pose is not None else None,
                            parts=settings.get("body", "parts"), axial=axial, dorsal=dorsal,
                            unit=unit, name=settings.get("body", "name"), repair=repair)
        extra = (*notes, *getattr(settings, "warnings", ()))
        return dataclasses.replace(body, notes=(*body.notes, *extra)) if extra else body
    bend = bend_plane(settings)
    if path is None:
        kw = {}
        if "length" in settings.body:
            kw["length"] = float(settings.body["length"])
        if "triangles" in settings.body:
            kw["triangles"] = int(settings.body["triangles"])
        if "fix_point" in settings.body:
            kw["fix_point"] = float(settings.body["fix_point"][0])
        body = dataclasses.replace(trout_body(**kw), bend=bend, length_from=(
            "body.length" if "length" in kw else "the built-in trout's own length"))
        if "name" in settings.body:
            body = dataclasses.replace(body, name=settings.body["name"])
    else:
        V, F = load_body_mesh(path, repair=repair, notes=notes, intersections=False)
        notes.extend(getattr(settings, "warnings", ()))
        found: dict = {}
        if record is None:
            axial, dorsal = fish_axes(V, F, settings, notes, found=found)
            unit = settings.get("mesh", "unit")
        else:
            axial, dorsal, unit = _mesh_frame(settings, record, path, notes)
            found["cetacean"] = record.body == CETACEAN_SHAPE
        bend = _cetacean_bend(settings, bend, found.get("cetacean", False), notes)
        body = fish_body(
            V, F, axial=axial, dorsal=dorsal, unit="m" if unit is None else unit,
            nose=settings.get("body", "nose"), tail=settings.get("body", "tail"),
            fix_point=settings.get("body", "fix_point"),
            name=settings.get("body", "name", Path(path).stem), source=Path(path),
            notes=tuple(notes), bend=bend,
        )
    if settings.get("body", "straighten", False):
        body = straightened_body(body, skeleton=settings.get("body", "skeleton"),
                                 keep_fix_point="fix_point" in settings.body)
    return body if path is None else sized_body(body, settings, record=record)


def _mesh_frame(settings: Settings, record, path, notes: list) -> tuple:
    """``mesh.axial``, ``mesh.dorsal``, ``mesh.unit`` as given, or as the file's record says.

    A prepared STL with its record (:mod:`undulate.body.prepared`) is in the body frame:
    its axes are ``+x``/``+z`` (never guessed again) and its unit the record's; a given
    axis or unit that contradicts the record is refused.
    """
    given = (settings.get("mesh", "axial"), settings.get("mesh", "dorsal"),
             settings.get("mesh", "unit"))
    if record is None:
        return given
    axial, dorsal, unit = recorded_frame(record, axial=given[0], dorsal=given[1],
                                         unit=given[2], where=path)
    how = "found from the shape" if record.frame_from == "shape" else record.frame_from
    notes.append(f"{record_path(path).name}: prepared from {record.source} (axes "
                 f"{record.axial!r}, {record.dorsal!r}, {how}), in the body frame: the "
                 "orientation is read from the record, not guessed")
    return axial, dorsal, unit


def sized_body(body: Body, settings: Settings, *, record=None) -> Body:
    """A fish read from a mesh file at its configured length, saying where the length came from.

    ``body.length`` scales the body so that its nose-to-tail length is that many metres
    (METHODS §7): the same as a ``mesh.unit`` of ``body.length / L_file``, so frames are
    still written in the file's units.  Given together with ``mesh.unit`` the two must
    agree within :data:`undulate.body.prepared.UNIT_AGREEMENT` (relative).

    Parameters
    ----------
    body : Body
        A fish in the body frame, in the units of ``mesh.unit`` (or the record's, or metres).
    settings : Settings
        ``body.length`` and ``mesh.unit``.
    record : PreparedRecord, optional
        The record of the file, for the source of a length it states.

    Returns
    -------
    Body
        Scaled when ``body.length`` is given; ``length_from`` set.

    Raises
    ------
    ConfigError
        ``body.length`` and ``mesh.unit`` give two different lengths.
    """
    target, unit = settings.get("body", "length"), settings.get("mesh", "unit")
    L, _ = body_length(body)
    if target is None:
        if unit is not None:
            how = f"mesh.unit = {unit!r}"
        elif record is not None and record.metres:
            how = f"as prepared, {record.length_from} ({record_path(body.source).name})"
        elif record is not None:
            how = (f"{record_path(body.source).name}: prepared in model units, taken to be "
                   "metres; give body.length or mesh.unit")
        else:
            how = "mesh.unit not given: the file is taken to be in metres"
        return dataclasses.replace(body, length_from=how)
    target = float(target)
    if unit is not None:
        if abs(L - target) > UNIT_AGREEMENT * target:
            raise ConfigError(
                f"body.length = {target:g} and mesh.unit = {unit!r} scale the mesh two ways "
                f"(mesh.unit makes it {L:.6g} m long); give one of them: body.length alone "
                "scales the body to that length")
        return dataclasses.replace(body, length_from=f"body.length = {target:g}, as mesh.unit "
                                   f"= {unit!r} gives")
    k = target / L
    scaled = scaled_body(body, k)
    return dataclasses.replace(scaled, length_from=(
        f"body.length = {target:g}: the mesh scaled by {scaled.frame.scale:.6g} m per file unit"))


def scaled_body(body: Body, k: float) -> Body:
    """The body ``k`` times larger about its body-frame origin, its frame's scale with it.

    The body-frame coordinates ``s (P - o) R^T`` of an input point scale with ``s``, so
    multiplying the vertices, the landmarks and the frame's metres per unit by ``k``
    keeps every written frame in the file's own coordinates.
    """
    frame = BodyFrame(R=body.frame.R, scale=body.frame.scale * k, origin=body.frame.origin)
    landmarks = {name: np.asarray(p, float) * k for name, p in body.landmarks.items()}
    return dataclasses.replace(body, V=body.V * k, frame=frame, landmarks=landmarks)


def _cetacean_bend(settings: Settings, bend, cetacean: bool, notes: list):
    """A cetacean given no bend plane and no wave bends dorsoventrally (its own preset)."""
    if not cetacean or bend is not None or any(k in settings.motion for k in WAVE_KEYS):
        return bend
    notes.append(CETACEAN_NOTE)
    return "dorsoventral"


def cetacean_motion(settings: Settings, body: Body) -> Settings:
    """The settings with ``motion.preset = "cetacean"`` for a cetacean given no wave.

    :func:`read_body` bent such a body dorsoventrally (the body's shape or its record
    said it was a cetacean); its wave is then the ``cetacean`` preset's.
    """
    if (CETACEAN_NOTE not in body.notes or bend_plane(settings) is not None
            or any(k in settings.motion for k in WAVE_KEYS)):
        return settings
    return dataclasses.replace(settings, motion={**settings.motion, "preset": CETACEAN_SHAPE})


def fish_axes(V, F, settings: Settings, notes: list, *, found: dict | None = None
              ) -> tuple[str, str]:
    """``mesh.axial`` and ``mesh.dorsal`` of a fish mesh: given, or found from its shape.

    A given axis is kept; a missing one is taken from
    :func:`undulate.body.orientation.guess_orientation` when every decision it depends
    on is decided (a note says so, with the reasons), and refused otherwise
    (:func:`undulate.body.orientation.axes_from_shape`: the axis, its candidates with
    their margins, the config key that gives it).  A straight body found lying more than
    ``TILT_BOUND`` degrees off the input axes is refused too: ``undulate prepare``
    rotates it onto them.  Given axes that contradict the geometry add a warning note
    (:func:`check_orientation`).  Notes are printed after the run's table and kept in
    ``summary.json``.  ``found["cetacean"]`` says whether the shape found a cetacean
    (rule 5; a body bent dorsoventrally by its settings is read as one).
    """
    found = {} if found is None else found
    kind = CETACEAN_SHAPE if bend_plane(settings) == "dorsoventral" else "fish"
    axial, dorsal = settings.get("mesh", "axial"), settings.get("mesh", "dorsal")
    if axial is not None and dorsal is not None:
        g = guess_orientation(V, F, kind=kind)
        notes.extend(f"warning: {w}" for w in check_orientation(V, F, axial, dorsal, kind=kind,
                                                                 guess=g))
        turn = turn_onto_own(g, axial, dorsal, kind=kind)
        if turn is not None:
            source = settings.get("mesh", "path")
            notes.append(
                f"warning: {source}: the body lies {turn[1]:.1f}° off "
                f"the axes given (its own lines near them), and runs as given; undulate "
                f"prepare {source} --axial {axial} --dorsal {dorsal} --out BODY.stl turns it "
                "onto its own")
        return axial, dorsal
    given = dict(zip(INPUT_AXES, (axial, dorsal), strict=True))
    source = settings.get("mesh", "path")
    parse_unit(settings.get("mesh", "unit", "m"))  # a bad unit is named before the shape
    g = guess_orientation(V, F, kind=kind)
    found["cetacean"] = g.cetacean
    pick = axes_from_shape(g, given, source=source,
                           give=lambda k, c: f"give it in the config: mesh.{k} = {c[0]!r}"
                           + "".join(f" or {x!r}" for x in c[1:]))
    off = max(g.axial_off if given[k] is None and k == INPUT_AXES[0] else
              g.dorsal_off if given[k] is None else 0.0 for k in INPUT_AXES)
    if off > TILT_BOUND and not g.bent:
        raise ConfigError(
            f"{source}: the body lies {tilt_angle(g):.1f}° off the input axes (head to tail "
            f"{g.axial_off:.1f}° from {g.axial}, back {g.dorsal_off:.1f}° from {g.dorsal}, "
            f"a run takes a body within {TILT_BOUND:g}° of them); rotate it onto its axes "
            f"with undulate prepare {source} --out BODY.stl and run BODY.stl")
    missing = " and ".join(f"mesh.{k}" for k in given if given[k] is None)
    notes.append(f"{missing} not given: found from the shape, {g.summary()}")
    return pick[INPUT_AXES[0]], pick[INPUT_AXES[1]]


def bend_plane(settings: Settings) -> str | None:
    """``body.bend``, else the preset's own plane (``cetacean``: dorsoventral), else None."""
    bend = settings.get("body", "bend")
    if bend is None and settings.get("motion", "preset") is not None:
        bend = PRESET_BEND_PLANE[settings.motion["preset"]]
    return bend


def straightened_body(body: Body, *, skeleton=None, keep_fix_point: bool = False) -> Body:
    """The body unbent by :func:`undulate.body.straighten.straighten` (``body.straighten``).

    Parameters
    ----------
    body : Body
        A fish body in its body frame.
    skeleton : list of [x, y, z], optional
        Its midline nose → tail in input coordinates (``body.skeleton``).
    keep_fix_point : bool
        Map the body's fix point through the unbending (it was given); otherwise the
        default 0.2 L of the straight body.

    Returns
    -------
    Body
        Nose at ``x = 0``, tail at ``x = L``, the midline on ``w = 0``; the
        straightening's report lines added to ``notes``.
    """
    sk = None if skeleton is None else body.frame.to_body(np.asarray(skeleton, dtype=float))
    r = straighten(body.V, body.F, bend=body.bend_axis, skeleton=sk)
    L = r.length_after
    if keep_fix_point:
        s, _, _ = r.midline.project(body.landmarks["fix_point"][None, [0, body.bend_axis]])
        s_nose = float(r.midline.project(body.V[:, [0, body.bend_axis]])[0].min())
        xf = float(s[0]) - s_nose
    else:
        xf = DEFAULT_FIX_FRACTION * L
    landmarks = {**body.landmarks, "nose": np.zeros(3), "tail": np.array([L, 0.0, 0.0]),
                 "fix_point": np.array([xf, 0.0, 0.0])}
    return dataclasses.replace(body, V=r.V, landmarks=landmarks,
                               notes=tuple(body.notes) + tuple(r.report()))


def body_length(body: Body) -> tuple[float, float]:
    """Length ``L`` (m) of a fish body, nose to tail, and its fix point as ``x_f / L``."""
    nose = float(body.landmarks["nose"][0])
    L = float(body.landmarks["tail"][0]) - nose
    return L, (float(body.landmarks["fix_point"][0]) - nose) / L
