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
    FISH_METHODS,
    FORMATS,
    HUMAN_METHODS,
    INPUT_AXES,
    LANDMARKS_AUTO,
    MOTION_UNITS,
    ON_FOLD,
    PRESET_NAMES,
    SELF_INTERSECTIONS,
    SOLVERS,
    STL_ENCODINGS,
    VERTEBRAE,
)

_NUM = (int, float)
#: A joint's amplitude and phase: a number (one sinusoid) or a list (a Fourier series).
_HARMONICS = (*_NUM, list)
_JOINT = {"mean": _NUM, "amplitude": _HARMONICS, "phase": _HARMONICS}

#: Allowed keys per section with their types (a dict is a sub-table).
SCHEMA: dict[str, dict[str, Any]] = {
    "mesh": {"path": str, "unit": (str, *_NUM), **{axis: str for axis in INPUT_AXES}},
    "body": {
        "kind": str, "name": str, "fix_point": list, "nose": list, "tail": list,
        "length": _NUM, "triangles": int, "landmarks": (str, dict), "parts": str,
        "bend": str, "straighten": bool, "skeleton": list,
    },
    "motion": {"expression": str, "parameters": dict, "frequency": _NUM, "table": str,
               "degree": int, "harmonics": int, "preset": str, "units": str, "speed": _NUM},
    "kick": {
        "frequency": _NUM,
        "shoulder_heave": {"amplitude": _HARMONICS, "phase": _HARMONICS},
        **{angle: _JOINT for angle in ANGLE_NAMES},
        **{v: {"offset": _NUM, "amplitude": _NUM, "phase": _NUM} for v in VERTEBRAE},
    },
    "method": {
        "name": str, "solver": str, "tolerance": _NUM, "k": (*_NUM, dict), "k2": (*_NUM, dict),
        "volume_mode": str, "N": _NUM,
    },
    "output": {
        "folder": str, "frames": int, "formats": list, "stl": str, "self_intersections": str,
        "on_fold": str, "plots": bool, "overwrite": bool,
    },
}

_CHOICES = {
    ("body", "kind"): BODY_KINDS,
    ("body", "bend"): BEND_PLANES,
    ("motion", "preset"): PRESET_NAMES,
    ("motion", "units"): MOTION_UNITS,
    ("method", "name"): FISH_METHODS + HUMAN_METHODS,
    ("method", "solver"): SOLVERS,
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
    """

    mesh: dict = field(default_factory=dict)
    body: dict = field(default_factory=dict)
    motion: dict = field(default_factory=dict)
    kick: dict = field(default_factory=dict)
    method: dict = field(default_factory=dict)
    output: dict = field(default_factory=dict)
    source: Path | None = None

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
    _check_kind_keys(sections, where)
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
    return Settings(**sections, source=Path(where) if base is not None else None)


#: Keys only a human body reads (a section alone: the whole table).
HUMAN_ONLY = ("body.landmarks", "body.parts", "kick")


def _check_kind_keys(sections: dict, where: str) -> None:
    """Refuse a key a fish would ignore: the landmarks, labels and kick of a human."""
    if sections.get("body", {}).get("kind", "fish") != "fish":
        return
    for name in HUMAN_ONLY:
        sec, _, key = name.partition(".")
        if (key in sections.get(sec, {})) if key else (sec in sections):
            raise ConfigError(
                f"{where}: '{name}' belongs to a human body (body.kind = \"human\") and a "
                "fish does not read it; remove it, or set body.kind = \"human\"")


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
