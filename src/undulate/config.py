"""Run configuration: a TOML file (or a landmarks JSON) → validated settings (METHODS §7).

Every key is checked against :data:`SCHEMA`: an unknown key, a value of the
wrong type or out of range is a :class:`~undulate.errors.ConfigError` naming
the file, the key and the fix (with the nearest known key for typos).  Paths
in a config are relative to the config file.
"""

from __future__ import annotations

import difflib
import json
import math
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from undulate.errors import ConfigError
from undulate.inputs import read_input_bytes
from undulate.limits import (
    MAX_FRAMES,
    MAX_FREQUENCY,
    MAX_LENGTH,
    MAX_TRIANGLES,
    MIN_TRIANGLES,
    check_count,
    check_number,
    check_point,
)
from undulate.vocabulary import (
    ANGLE_NAMES,
    BEND_PLANES,
    BODY_KINDS,
    DEFAULT_METHOD,
    FIN_MODES,
    FISH_METHODS,
    FORMATS,
    HUMAN_METHODS,
    INPUT_AXES,
    LANDMARKS_AUTO,
    MOTION_UNITS,
    ON_FOLD,
    POSES,
    PRESET_NAMES,
    SELF_INTERSECTIONS,
    SOLVERS,
    STL_ENCODINGS,
    VERTEBRAE,
)

_NUM = (int, float)
DEFAULT_HUMAN_METHOD = DEFAULT_METHOD["human"]
#: A joint's amplitude and phase: a number (one sinusoid) or a list (a Fourier series).
_HARMONICS = (*_NUM, list)
_JOINT = {"mean": _NUM, "amplitude": _HARMONICS, "phase": _HARMONICS}

#: Allowed keys per section with their types (a dict is a sub-table).
SCHEMA: dict[str, dict[str, Any]] = {
    "mesh": {"path": str, "unit": (str, *_NUM), **{axis: str for axis in INPUT_AXES}},
    "body": {
        "kind": str, "name": str, "fix_point": list, "nose": list, "tail": list,
        "length": _NUM, "triangles": int, "landmarks": (str, dict), "parts": str,
        "bend": str, "straighten": bool, "skeleton": list, "pose": str,
    },
    "motion": {"expression": str, "parameters": dict, "frequency": _NUM, "table": str,
               "degree": int, "harmonics": int, "preset": str, "units": str, "speed": _NUM,
               "amplitude": _NUM},
    "kick": {
        "frequency": _NUM,
        "shoulder_heave": {"amplitude": _HARMONICS, "phase": _HARMONICS},
        **{angle: _JOINT for angle in ANGLE_NAMES},
        **{v: {"offset": _NUM, "amplitude": _NUM, "phase": _NUM} for v in VERTEBRAE},
    },
    "method": {
        "name": str, "solver": str, "tolerance": _NUM, "k": (*_NUM, dict), "k2": (*_NUM, dict),
        "volume_mode": str, "N": _NUM, "fins": str,
    },
    "output": {
        "folder": str, "frames": int, "formats": list, "stl": str, "self_intersections": str,
        "on_fold": str, "plots": bool, "overwrite": bool,
    },
}

_CHOICES = {
    ("body", "kind"): BODY_KINDS,
    ("body", "bend"): BEND_PLANES,
    ("body", "pose"): POSES,
    ("motion", "preset"): PRESET_NAMES,
    ("motion", "units"): MOTION_UNITS,
    ("method", "name"): FISH_METHODS + HUMAN_METHODS,
    ("method", "solver"): SOLVERS,
    ("method", "fins"): FIN_MODES,
    ("method", "volume_mode"): ("exact", "wave", "static"),
    ("output", "stl"): STL_ENCODINGS,
    ("output", "self_intersections"): SELF_INTERSECTIONS,
    ("output", "on_fold"): ON_FOLD,
}


@dataclass(frozen=True)
class Settings:
    """A validated configuration: one table per section, paths resolved.

    Attributes
    ----------
    mesh, body, motion, kick, method, output : dict
        The sections as given (validated), missing keys absent.
    source : Path or None
        The configuration file.
    warnings : tuple of str
        Keys given that the run does not read but that are not refused (a human
        method's keys under another method), one ``warning:`` line each.
    """

    mesh: dict = field(default_factory=dict)
    body: dict = field(default_factory=dict)
    motion: dict = field(default_factory=dict)
    kick: dict = field(default_factory=dict)
    method: dict = field(default_factory=dict)
    output: dict = field(default_factory=dict)
    source: Path | None = None
    warnings: tuple = ()

    def get(self, section: str, key: str, default=None):
        """Value of ``section.key`` or ``default``."""
        return getattr(self, section).get(key, default)


def _type_name(t) -> str:
    ts = t if isinstance(t, tuple) else (t,)
    names = {str: "a string", int: "an integer", float: "a number", list: "a list",
             dict: "a table", bool: "true/false"}
    return " or ".join(dict.fromkeys(names.get(x, x.__name__) for x in ts))


def _check_table(table: dict, schema: dict, prefix: str, where: str) -> None:
    for key, value in table.items():
        name = f"{prefix}.{key}" if prefix else key
        if key not in schema:
            near = difflib.get_close_matches(key, list(schema), n=1)
            hint = f"; did you mean '{near[0]}'?" if near else f"; known keys: {', '.join(schema)}"
            raise ConfigError(f"{where}: unknown key '{name}'{hint}")
        expected = schema[key]
        if isinstance(expected, dict):
            if not isinstance(value, dict):
                raise ConfigError(f"{where}: '{name}' must be a table [{name}], got {value!r}")
            _check_table(value, expected, name, where)
            continue
        ok = isinstance(value, expected) and not (isinstance(value, bool) and expected is not bool
                                                   and bool not in _as_tuple(expected))
        if not ok:
            raise ConfigError(f"{where}: '{name}' must be {_type_name(expected)}, got {value!r}")
        if isinstance(value, float) and not math.isfinite(value):
            raise ConfigError(f"{where}: '{name}' = {value!r} must be a finite number")
        choices = _CHOICES.get(tuple(name.split(".")))
        if choices is not None and value not in choices:
            raise ConfigError(
                f"{where}: '{name}' = {value!r} is not one of: {', '.join(choices)}"
            )


def _as_tuple(t) -> tuple:
    return t if isinstance(t, tuple) else (t,)


def _check_numbers(sections: dict, where: str) -> None:
    """The stated limits of :mod:`undulate.limits` on the counts and numbers of a configuration."""
    out, body = sections.get("output", {}), sections.get("body", {})
    if "frames" in out:
        check_count(out["frames"], key="output.frames", where=where, hi=MAX_FRAMES)
    if "triangles" in body:
        check_count(body["triangles"], key="body.triangles", where=where, lo=MIN_TRIANGLES,
                    hi=MAX_TRIANGLES)
    if "length" in body:
        check_number(body["length"], key="body.length", where=where, positive=True,
                     hi=MAX_LENGTH)
    for key in ("fix_point", "nose", "tail"):
        if key in body:
            check_point(body[key], key=f"body.{key}", where=where)
    for sec in ("motion", "kick"):
        if "frequency" in sections.get(sec, {}):
            check_number(sections[sec]["frequency"], key=f"{sec}.frequency", where=where,
                         positive=True, hi=MAX_FREQUENCY)
    for name, value in sections.get("motion", {}).get("parameters", {}).items():
        check_number(value, key=f"motion.parameters.{name}", where=where)
    if "tolerance" in sections.get("method", {}):
        check_number(sections["method"]["tolerance"], key="method.tolerance", where=where,
                     positive=True)


def validate(data: dict, *, where: str = "configuration", base: Path | None = None) -> Settings:
    """Validate a configuration mapping and resolve its paths.

    Parameters
    ----------
    data : dict
        Sections as read from TOML.
    where : str
        Name of the source, used in error messages.
    base : Path, optional
        Folder that relative paths are resolved against.

    Returns
    -------
    Settings
    """
    _check_table(data, SCHEMA, "", where)
    sections = {k: dict(v) for k, v in data.items()}
    for sec, key in (("mesh", "path"), ("body", "landmarks"), ("body", "parts"),
                     ("motion", "table"), ("output", "folder")):
        value = sections.get(sec, {}).get(key)
        if isinstance(value, str) and not value.strip():
            raise ConfigError(f"{where}: '{sec}.{key}' is empty; give the path of the file "
                              "(relative to the configuration) or remove the key")
        if (sec, key) == ("body", "landmarks") and value == LANDMARKS_AUTO:
            continue  # found from the geometry, not a file
        if isinstance(value, str) and base is not None:  # the last part is not followed:
            p = base / value  # a link is named as given, and a dangling one is seen as such
            sections[sec][key] = str(p.parent.resolve() / p.name)
    warnings = _check_kind_keys(sections, where)
    _check_numbers(sections, where)
    out = sections.get("output", {})
    for fmt in out.get("formats", []):
        if fmt not in FORMATS:
            raise ConfigError(
                f"{where}: 'output.formats' has {fmt!r}; choose from {', '.join(FORMATS)}"
            )
    _check_motion(sections.get("motion", {}), where)
    for joint, sub in sections.get("kick", {}).items():
        if isinstance(sub, dict):
            for key in ("amplitude", "phase"):
                v = sub.get(key)
                if isinstance(v, list) and not all(isinstance(x, _NUM) and not isinstance(x, bool)
                                                   for x in v):
                    raise ConfigError(f"{where}: 'kick.{joint}.{key}' must be a number or a "
                                      f"list of numbers (one per harmonic), got {v!r}")
    sk = sections.get("body", {}).get("skeleton")
    if sk is not None and (len(sk) < 4 or not all(
            isinstance(p, list) and len(p) == 3 and all(isinstance(x, _NUM) for x in p)
            for p in sk)):
        raise ConfigError(f"{where}: 'body.skeleton' must be at least 4 points [x, y, z] from "
                          "nose to tail (input coordinates)")
    motion = sections.get("motion", {})
    if "preset" in motion and ("expression" in motion or "table" in motion):
        raise ConfigError(f"{where}: give either 'motion.preset' or 'motion.expression' "
                          "(or 'motion.table'), not both")
    if "amplitude" in motion and not 0 < motion["amplitude"] < math.inf:
        raise ConfigError(f"{where}: 'motion.amplitude' = {motion['amplitude']!r} must be a "
                          "positive factor on the wave's lateral offset (1: as given)")
    if "speed" in motion and not motion["speed"] > 0:
        raise ConfigError(f"{where}: 'motion.speed' = {motion['speed']!r} must be a positive "
                          "speed in m/s")
    method = sections.get("method", {}).get("name")
    kind = sections.get("body", {}).get("kind", "fish")
    allowed = {"fish": FISH_METHODS, "human": HUMAN_METHODS}.get(kind)
    if method is not None and allowed is not None and method not in allowed:
        raise ConfigError(
            f"{where}: method.name = {method!r} is not a {kind} method; use one of "
            f"{', '.join(allowed)}"
        )
    return Settings(**sections, source=Path(where) if base is not None else None,
                    warnings=warnings)


#: Keys only a human body reads (a section alone: the whole table).
HUMAN_ONLY = ("body.landmarks", "body.parts", "body.pose", "kick")
#: Keys only a fish reads: its landmarks, size, bend and straightening, its motion (a whole
#: section), the arc-length solver of the fish methods and how they carry fins.
FISH_ONLY = ("body.fix_point", "body.nose", "body.tail", "body.length", "body.triangles",
             "body.bend", "body.straighten", "body.skeleton", "motion", "method.solver",
             "method.tolerance", "method.fins")
#: The human methods that read each of the ``[method]`` keys of the human methods.
HUMAN_METHOD_KEYS = {"k": HUMAN_METHODS[1:], "k2": HUMAN_METHODS[2:],
                     "volume_mode": HUMAN_METHODS[2:], "N": HUMAN_METHODS[2:]}


def _given(sections: dict, name: str) -> bool:
    sec, _, key = name.partition(".")
    return (key in sections.get(sec, {})) if key else (sec in sections)


def unused_keys(sections: dict) -> list[tuple[str, str]]:
    """The keys a run of these sections would not read, each with why and the fix.

    Parameters
    ----------
    sections : dict
        The sections of a configuration (types already checked).

    Returns
    -------
    list of (str, str)
        ``(key, reason and fix)``, in the order of :data:`SCHEMA`; empty when every key
        given is read.

    Notes
    -----
    The situations: the body kind (a fish or a human), a mesh file or the built-in
    body, the method, the motion's kind (a preset, an expression, a table), the
    formats.  ``validate`` refuses the first (a key that does nothing is a mistake: a
    length that is not applied, a resolution that is not used), except the keys of
    :func:`method_unread`, which it only warns about.
    """
    body, mesh = sections.get("body", {}), sections.get("mesh", {})
    motion, method = sections.get("motion", {}), sections.get("method", {})
    kind, has_mesh = body.get("kind", "fish"), "path" in mesh
    out: list[tuple[str, str]] = []
    if kind == "fish":
        out += [(n, 'belongs to a human body (body.kind = "human") and a fish does not read '
                 'it; remove it, or set body.kind = "human"')
                for n in HUMAN_ONLY if _given(sections, n)]
        if not has_mesh:
            out += [(f"mesh.{k}", "describes a mesh file and the built-in trout reads none; "
                     "give mesh.path or remove it") for k in mesh]
            out += [(f"body.{k}", "is a point of a mesh file; the built-in trout's nose and "
                     "tail are its tips; give mesh.path or remove it")
                    for k in ("nose", "tail") if k in body]
        elif "triangles" in body:
            out.append(("body.triangles", "sets the built-in trout's resolution and a mesh "
                        "file keeps its own; remove it (prepare --faces N resamples a mesh)"))
        out += [(f"method.{k}", "belongs to the human methods; remove it")
                for k in HUMAN_METHOD_KEYS if k in method]
    else:
        out += [(n, "belongs to a fish (body.kind = \"fish\") and a human body does not "
                 "read it" + ("; a human moves by [kick]" if n == "motion" else "")
                 + "; remove it, or set body.kind = \"fish\"")
                for n in FISH_ONLY if _given(sections, n)]
        if "pose" in body and not has_mesh:
            out.append(("body.pose", "poses a standing mesh file and the built-in swimmer is "
                        "in streamline already; give mesh.path or remove it"))
        out += method_unread(sections)
    if "skeleton" in body and body.get("straighten") is not True and kind == "fish":
        out.append(("body.skeleton", "is read only to straighten the body; set "
                    "body.straighten = true or remove it"))
    if kind == "fish" and "units" in motion and not {"expression", "parameters"} & set(motion):
        out.append(("motion.units", "says how motion.expression or motion.parameters are "
                    "written; a preset and a table carry their own; remove it"))
    if kind == "fish" and "amplitude" in motion and "table" in motion:
        out.append(("motion.amplitude", "scales an expression or a preset and a table's "
                    "offsets are its own; scale the table instead, or remove it"))
    if kind == "fish" and "preset" in motion and "parameters" in motion \
            and "expression" not in motion:
        out.append(("motion.preset", "is not used with motion.parameters alone (they change "
                    "(M1)'s trout wave); remove one of them"))
    out_sec = sections.get("output", {})
    if "stl" in out_sec and "formats" in out_sec and "stl" not in out_sec["formats"]:
        out.append(("output.stl", "is the encoding of STL frames and output.formats writes "
                    "none; add \"stl\" to output.formats or remove it"))
    return out


def method_unread(sections: dict) -> list[tuple[str, str]]:
    """The keys of the human methods that the configured one does not read, with why.

    These are warnings, not errors: a configuration written for one method (the
    ``hybrid`` swimmer of ``examples/swimmer.toml``) is meant to be run with another
    by ``--method`` too.
    """
    method = sections.get("method", {})
    name = method.get("name", DEFAULT_HUMAN_METHOD)
    out = [(f"method.{k}", f"is not read by the method {name!r} (only by "
            f"{', '.join(users)}); it is ignored") for k, users in HUMAN_METHOD_KEYS.items()
           if k in method and name not in users]
    out += [(f"kick.{v}", f"is the spine of the method {HUMAN_METHODS[3]!r} and {name!r} "
             "does not read it; it is ignored") for v in VERTEBRAE
            if v in sections.get("kick", {}) and name != HUMAN_METHODS[3]]
    return out


def fish_method_unread(sections: dict) -> list[tuple[str, str]]:
    """``method.fins`` under a fish method that moves every vertex alike (a warning, as above).

    Only the length-corrected method carries fins by their root's frame (METHODS §2.7).
    """
    method = sections.get("method", {})
    name = method.get("name", DEFAULT_METHOD["fish"])
    if "fins" in method and name != DEFAULT_METHOD["fish"]:
        return [("method.fins", f"is not read by the method {name!r} (only by "
                 f"{DEFAULT_METHOD['fish']!r}, which carries fins by their root's frame); it "
                 "is ignored")]
    return []


def _check_kind_keys(sections: dict, where: str) -> tuple[str, ...]:
    """Refuse a key the run would not read (:func:`unused_keys`), naming it and the fix.

    Returns the warnings of the keys that only the configured human method does not
    read (:func:`method_unread`), one line each.
    """
    fish = sections.get("body", {}).get("kind", "fish") == "fish"
    soft = fish_method_unread(sections) if fish else method_unread(sections)
    unused = [u for u in unused_keys(sections) if u not in soft]
    if unused:
        key, why = unused[0]
        raise ConfigError(f"{where}: '{key}' {why}")
    return tuple(f"warning: {where}: '{key}' {why}" for key, why in soft)


def _check_motion(motion: dict, where: str) -> None:
    """``motion.table`` excludes an expression; ``degree`` and ``harmonics`` go with a table."""
    if "table" in motion:
        if "expression" in motion or "parameters" in motion:
            raise ConfigError(f"{where}: 'motion.table' and 'motion.expression'/'parameters' "
                              f"exclude each other; keep one")
        for key, lo in (("degree", 1), ("harmonics", 0)):
            if key not in motion:
                raise ConfigError(f"{where}: 'motion.table' needs 'motion.{key}' (the Chebyshev "
                                  f"degree in X and the harmonics in t the table was written "
                                  f"with)")
            if motion[key] < lo:
                raise ConfigError(f"{where}: 'motion.{key}' = {motion[key]} must be at least {lo}")
    else:
        for key in ("degree", "harmonics"):
            if key in motion:
                raise ConfigError(f"{where}: 'motion.{key}' belongs to a tabulated wave; give "
                                  f"'motion.table' too or remove it")


def load_config(path: str | Path) -> Settings:
    """Read and validate a TOML configuration, or a landmarks JSON (human body).

    Parameters
    ----------
    path : str or Path
        A ``.toml`` run configuration or a ``.landmarks.json`` file as in the
        bundled swimmer data.

    Returns
    -------
    Settings
    """
    path = Path(path)
    if not path.exists() and not path.is_symlink():
        raise ConfigError(f"{path}: no such configuration file; check the path")
    text = read_input_bytes(path, what="configuration", error=ConfigError,
                            hint="check the configuration path")
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"{path}: not valid JSON (line {exc.lineno}: {exc.msg})") from None
        if not isinstance(data, dict) or "landmarks" not in data:
            raise ConfigError(f"{path}: a landmarks JSON needs a 'landmarks' table")
        table = {
            "mesh": {k: data[k] for k in ("unit", *INPUT_AXES) if k in data},
            "body": {"kind": "human", "landmarks": str(path.resolve())},
        }
        if "mesh" in data:
            table["mesh"]["path"] = data["mesh"]
        return validate(table, where=str(path), base=path.parent)
    try:
        data = tomllib.loads(text.decode("utf-8"))
    except (UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise ConfigError(f"{path}: not valid TOML ({exc}); fix the syntax") from None
    return validate(data, where=str(path), base=path.parent)
