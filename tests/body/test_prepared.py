"""The record a prepared STL carries: written beside it, read back, refused or ignored."""

import json

import numpy as np
import pytest

from undulate.body.prepared import (
    RECORD_VERSION,
    PreparedRecord,
    file_sha256,
    read_record,
    record_path,
    recorded_frame,
    write_record,
)
from undulate.errors import ConfigError


def a_record(stl, *, metres=True, **kw):
    fields = dict(source="raw.obj", source_sha256="0" * 64, stl_sha256=file_sha256(stl),
                  unit=0.01 if metres else None, axial="-z", dorsal="+y",
                  rotation=((0.0, 0.0, -1.0), (-1.0, 0.0, 0.0), (0.0, 1.0, 0.0)),
                  frame_from="given", confident=True, length=0.4, metres=metres,
                  length_from="--unit cm", body="fish", steps=("weld: nothing to do",))
    fields.update(kw)
    return PreparedRecord(**fields)


@pytest.fixture
def stl(tmp_path):
    p = tmp_path / "fish.stl"
    p.write_bytes(b"\0" * 84)
    return p


def test_the_record_is_named_after_the_stl_and_reads_back(stl):
    assert record_path(stl).name == "fish.undulate.json"
    rec = a_record(stl)
    path = write_record(stl, rec)
    data = json.loads(path.read_text())
    assert data["version"] == RECORD_VERSION and data["stl_sha256"] == file_sha256(stl)
    assert read_record(stl) == rec
    assert np.allclose(rec.R @ rec.R.T, np.eye(3))
    assert not list(stl.parent.glob(".*.tmp"))


def test_a_record_of_another_file_is_ignored_with_a_warning(stl):
    write_record(stl, a_record(stl))
    stl.write_bytes(b"\1" * 84)  # changed after prepare
    notes = []
    assert read_record(stl, notes) is None
    assert len(notes) == 1 and "SHA-256 differs" in notes[0] and notes[0].startswith("warning")


@pytest.mark.parametrize("text", ["{", '{"format": "other"}',
                                  '{"format": "undulate prepared body", "version": 99}'])
def test_an_unreadable_record_is_ignored_with_a_warning(stl, text):
    record_path(stl).write_text(text)
    notes = []
    assert read_record(stl, notes) is None and "ignored" in notes[0]


def test_no_record_no_note(stl, tmp_path):
    notes = []
    assert read_record(stl, notes) is None and notes == []
    assert read_record(tmp_path / "fish.obj", notes) is None


def test_the_recorded_frame_is_the_body_frame_and_conflicts_are_refused(stl):
    rec = a_record(stl)
    assert recorded_frame(rec, where=stl) == ("+x", "+z", "m")
    assert recorded_frame(rec, axial="x", dorsal="+z", unit="m", where=stl) == ("+x", "+z", "m")
    with pytest.raises(ConfigError, match=r"mesh.axial = '-z' conflicts with fish.undulate.json"):
        recorded_frame(rec, axial="-z", dorsal="+y", where=stl)
    with pytest.raises(ConfigError, match=r"mesh.unit = 'mm' conflicts with fish.undulate.json"):
        recorded_frame(rec, unit="mm", where=stl)
    with pytest.raises(ConfigError, match=r"--unit = 'mm' conflicts"):
        recorded_frame(rec, unit="mm", where=stl, option="--")
    # a file in model units takes any unit
    assert recorded_frame(a_record(stl, metres=False), unit="mm", where=stl)[2] == "mm"


def test_a_record_too_large_or_not_a_file_is_ignored_without_reading_it(stl):
    import os

    from undulate.body.prepared import is_record
    from undulate.inputs import MAX_BYTES

    rec = record_path(stl)
    with open(rec, "wb") as fh:  # sparse: larger than a record may be
        fh.truncate(MAX_BYTES["prepare record"] + 1)
    notes = []
    assert read_record(stl, notes) is None and not is_record(rec)
    assert len(notes) == 1 and "is more than the" in notes[0]
    rec.unlink()
    os.mkfifo(rec)  # a FIFO would block a plain read
    assert read_record(stl, []) is None and not is_record(rec)
