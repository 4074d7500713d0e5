"""The record a prepared STL carries: its frame, unit, length and source (METHODS §7).

``undulate prepare MESH --out fish.stl`` writes, beside ``fish.stl``, the small JSON
``fish.undulate.json`` (:func:`record_path`) that says what it did: the source file and
its SHA-256, the unit applied (metres per source unit, or none), the frame (the source
axes that became body ``x`` and ``z`` and the rotation matrix, rows the source vectors
of body ``x``, ``y``, ``z``), the body length of the written surface and whether it is
in metres, the body kind, and the steps taken.  A run on ``fish.stl`` reads the record
(:func:`read_record`) and takes the file as it is -- already in the body frame, ``+x``
nose → tail, ``+z`` back -- without guessing the orientation again.

The record describes one file: it stores the STL's SHA-256, and a record whose hash
does not match the file beside it (the STL changed after ``prepare``, e.g. exported
again from a modelling tool) is ignored with a warning note, so that the file is read
as any mesh; an unreadable record or one of an unknown version is ignored the same
way.  What a configuration states about the same file must agree with the record
(:func:`recorded_frame`): a ``mesh.axial``/``mesh.dorsal`` other than ``+x``/``+z`` or
a ``mesh.unit`` other than metres for a file written in metres is refused, naming both.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from undulate.atomic import atomic_write_bytes
from undulate.body.frame import parse_axis, parse_unit
from undulate.errors import ConfigError, UndulateError
from undulate.inputs import read_input_text
from undulate.vocabulary import DEFAULT_AXES, INPUT_AXES

#: What the record's ``format`` field says, and the version this module writes and reads.
RECORD_FORMAT = "undulate prepared body"
RECORD_VERSION = 1
#: The record of ``NAME.stl`` is ``NAME`` + this.
RECORD_SUFFIX = ".undulate.json"
#: Relative agreement under which a given ``mesh.unit`` is the recorded one (float32 STL).
UNIT_AGREEMENT = 1e-6


def record_path(stl: str | Path) -> Path:
    """The record beside a prepared STL: ``fish.stl`` → ``fish.undulate.json``."""
    stl = Path(stl)
    return stl.with_name(stl.stem + RECORD_SUFFIX)


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes, as hexadecimal text."""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


@dataclass(frozen=True)
class PreparedRecord:
    """What ``prepare`` did to make one STL.

    Attributes
    ----------
    source : str
        The mesh file prepared, as given.
    source_sha256 : str
        Its SHA-256.
    stl_sha256 : str
        SHA-256 of the STL written: the record describes that file only.
    unit : float or None
        Metres per source unit applied (``--unit``, or the scale of ``--length``);
        None when the file was written in the source's model units.
    axial, dorsal : str
        The source axes that became body ``+x`` (nose → tail) and ``+z`` (back).
    rotation : tuple of tuple of float
        Rows: the source-frame unit vectors of body ``x``, ``y``, ``z``.
    frame_from : str
        ``"given"`` (``--axial``/``--dorsal``), ``"shape"`` (found from the shape),
        ``"record"`` (the source carried a record of its own).
    confident : bool
        Whether the orientation was given, recorded or found with high confidence.
    length : float
        Nose-to-tail length of the written surface (its ``x`` extent) in its own units.
    metres : bool
        Whether the written file is in metres (``unit`` not None).
    length_from : str
        Where the length came from (``--length``, ``--unit``, model units).
    body : str
        Shape, ``"fish"``, ``"cetacean"`` (named or told by its flukes: a run on it
        bends it dorsoventrally unless told otherwise) or ``"human"``.
    steps : tuple of str
        The steps taken, one line each.
    """

    source: str
    source_sha256: str
    stl_sha256: str
    unit: float | None
    axial: str
    dorsal: str
    rotation: tuple
    frame_from: str
    confident: bool
    length: float
    metres: bool
    length_from: str
    body: str
    steps: tuple = field(default_factory=tuple)

    def to_json(self) -> dict:
        """The record as written (``format`` and ``version`` first)."""
        return {"format": RECORD_FORMAT, "version": RECORD_VERSION, **asdict(self)}

    @classmethod
    def from_json(cls, data: dict) -> PreparedRecord:
        """The record of :meth:`to_json`; ``ValueError`` for another format or version."""
        if not isinstance(data, dict) or data.get("format") != RECORD_FORMAT:
            raise ValueError("not an undulate prepare record")
        if data.get("version") != RECORD_VERSION:
            raise ValueError(f"version {data.get('version')!r}, this undulate reads "
                             f"{RECORD_VERSION}")
        names = cls.__dataclass_fields__
        missing = [k for k in names if k not in data]
        if missing:
            raise ValueError(f"missing {', '.join(missing)}")
        kw = {k: data[k] for k in names}
        R = np.asarray(kw["rotation"], dtype=float)
        if R.shape != (3, 3) or not np.allclose(R @ R.T, np.eye(3), atol=1e-9):
            raise ValueError("the rotation is not a 3 x 3 orthogonal matrix")
        kw["rotation"] = tuple(map(tuple, R.tolist()))
        kw["steps"] = tuple(kw["steps"])
        return cls(**kw)

    @property
    def R(self) -> np.ndarray:
        """The rotation as an array (3, 3)."""
        return np.asarray(self.rotation, dtype=float)


def is_record(path: str | Path) -> bool:
    """Whether ``path`` holds a record ``prepare`` wrote (its ``format`` field), any version.

    A file that is not one (unreadable, too large, not JSON, another format) is not.
    """
    try:
        data = json.loads(read_input_text(path, what="prepare record", error=ConfigError))
    except (UndulateError, json.JSONDecodeError):
        return False
    return isinstance(data, dict) and data.get("format") == RECORD_FORMAT


def record_text(record: PreparedRecord) -> str:
    """The record as the JSON text written beside its STL."""
    return json.dumps(record.to_json(), indent=1) + "\n"


def write_record(stl: str | Path, record: PreparedRecord) -> Path:
    """Write the record of ``stl`` beside it, atomically; return its path."""
    return atomic_write_bytes(record_path(stl), record_text(record).encode())


def read_record(stl: str | Path, notes: list | None = None) -> PreparedRecord | None:
    """The record of a prepared STL, or None when there is none that describes it.

    Parameters
    ----------
    stl : str or Path
        The mesh file; only an STL has a record.
    notes : list, optional
        Receives a ``warning:`` line when a record is there but is not used (unreadable,
        of another version, or of a different file: its hash does not match).

    Returns
    -------
    PreparedRecord or None
    """
    stl = Path(stl)
    rec = record_path(stl)
    if stl.suffix.lower() != ".stl" or not rec.is_file():
        return None
    try:
        text = read_input_text(rec, what="prepare record", error=ConfigError)
        record = PreparedRecord.from_json(json.loads(text))
    except (UndulateError, json.JSONDecodeError, TypeError, ValueError) as exc:
        _note(notes, f"warning: {rec}: not a record undulate reads ({exc}); ignored: the "
                     f"orientation and unit of {stl.name} are found as for any mesh; "
                     "delete it or prepare the mesh again")
        return None
    if record.stl_sha256 != file_sha256(stl):
        _note(notes, f"warning: {rec} describes another file than {stl} (its SHA-256 "
                     "differs: the STL changed after prepare); ignored: the orientation "
                     "and unit are found as for any mesh; delete the record or prepare "
                     "the mesh again")
        return None
    return record


def _note(notes: list | None, text: str) -> None:
    if notes is not None:
        notes.append(text)


def recorded_frame(record: PreparedRecord, *, axial=None, dorsal=None, unit=None,
                   where: str = "mesh", option: str = "mesh.") -> tuple:
    """The axes and unit of a run on a recorded file, refusing what contradicts the record.

    Parameters
    ----------
    record : PreparedRecord
        The record of the mesh file.
    axial, dorsal : str, optional
        ``mesh.axial`` and ``mesh.dorsal`` as given: ``+x``/``+z`` or absent (the file
        is in the body frame).
    unit : str or float, optional
        ``mesh.unit`` as given: for a file written in metres, metres or absent; for one
        in model units, any unit.
    where : str
        The file, for the messages.
    option : str
        How the settings are spelled: ``"mesh."`` (a configuration) or ``"--"``
        (``prepare``'s options).

    Returns
    -------
    (axial, dorsal, unit)
        ``"+x"``, ``"+z"`` and the unit to read the file in (``"m"`` for a file in
        metres, the given one or None otherwise).

    Raises
    ------
    ConfigError
        A given axis or unit conflicts with the record (one line naming both).
    """
    rec = record_path(where).name
    for key, given in zip(INPUT_AXES, (axial, dorsal), strict=True):
        body_axis = parse_axis(DEFAULT_AXES[key], where=key)
        if given is not None and not np.array_equal(parse_axis(given, where=f"{option}{key}"),
                                                    body_axis):
            raise ConfigError(
                f"{option}{key} = {given!r} conflicts with {rec}, which records that the file "
                f"is already in the body frame (its {key} axis is {DEFAULT_AXES[key]!r}; "
                f"{record.source} was turned from {getattr(record, key)!r}); remove "
                f"{option}axial and {option}dorsal, or give the axes of the original file to a "
                "run on it")
    if record.metres:
        if unit is not None and abs(parse_unit(unit) - 1.0) > UNIT_AGREEMENT:
            raise ConfigError(
                f"{option}unit = {unit!r} conflicts with {rec}, which records that the file "
                f"is in metres (body length {record.length:.6g} m, {record.length_from}); "
                f"remove {option}unit ({'--length' if option == '--' else 'body.length'} "
                "rescales it)")
        unit = "m"
    return DEFAULT_AXES["axial"], DEFAULT_AXES["dorsal"], unit
