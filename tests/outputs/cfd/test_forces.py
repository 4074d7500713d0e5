"""Reading ``postProcessing/forces``: a running case, restarts, and the rows refused."""

import re

import numpy as np
import pytest

from undulate.errors import OutputError
from undulate.outputs.cfd.forces import MAX_FORCE, read_forces

HEAD = "# Force\n# Time (total) (pressure) (viscous)\n"


def row(t, fx=1.0):
    half = fx / 2 if isinstance(fx, float) else fx
    return f"{t}\t({fx} 0.5 0) ({half} 0.5 0) ({half} 0 0)"


def write(case, text, start="0"):
    f = case / "postProcessing" / "forces" / start / "force.dat"
    f.parent.mkdir(parents=True, exist_ok=True)
    f.write_text(text)
    return f


def test_a_last_line_being_written_is_left_out_with_a_note(tmp_path):
    f = write(tmp_path, HEAD + row(0.1) + "\n" + row(0.2) + "\n" + "0.3\t(1.0 0.5 0) (0.5 0.")
    h = read_forces(tmp_path)
    np.testing.assert_array_equal(h.t, [0.1, 0.2])
    assert h.notes == (f"{f}: line 5 is incomplete (the solver is still writing it) and was "
                       "left out",)


def test_a_whole_last_row_without_a_line_end_is_kept(tmp_path):
    write(tmp_path, HEAD + row(0.1) + "\n" + row(0.2))
    h = read_forces(tmp_path)
    np.testing.assert_array_equal(h.t, [0.1, 0.2])
    assert h.notes == ()


def test_windows_line_ends_and_blank_lines(tmp_path):
    write(tmp_path, (HEAD + row(0.1) + "\n\n" + row(0.2) + "\n").replace("\n", "\r\n"))
    np.testing.assert_array_equal(read_forces(tmp_path).total[:, 0], [1.0, 1.0])


def test_a_restart_that_has_written_nothing_yet(tmp_path):
    write(tmp_path, HEAD + "".join(row(t) + "\n" for t in (0.1, 0.2, 0.3, 0.4)))
    write(tmp_path, HEAD, start="0.3")
    np.testing.assert_array_equal(read_forces(tmp_path).t, [0.1, 0.2])


def test_a_restart_whose_rows_begin_before_its_folder_name(tmp_path):
    write(tmp_path, HEAD + "".join(row(t) + "\n" for t in (0.1, 0.2, 0.3, 0.4)))
    write(tmp_path, HEAD + row(0.25, 2.0) + "\n" + row(0.5, 2.0) + "\n", start="0.3")
    h = read_forces(tmp_path)
    np.testing.assert_array_equal(h.t, [0.1, 0.2, 0.25, 0.5])
    assert np.all(np.diff(h.t) > 0)


def test_time_folders_that_are_not_finite_numbers_are_not_read(tmp_path):
    write(tmp_path, HEAD + row(0.1) + "\n")
    write(tmp_path, "garbage\n", start="nan")
    write(tmp_path, "garbage\n", start="1e999")
    np.testing.assert_array_equal(read_forces(tmp_path).t, [0.1])


@pytest.mark.parametrize("text,match", [
    (row(0.1) + "\n" + row(0.2, "nan") + "\n", "line 4: total_x = nan is not a finite number"),
    (row(0.1) + "\n" + "inf (1 0 0) (1 0 0) (0 0 0)\n", "line 4: time = inf is not a finite"),
    (row(0.1) + "\n" + row(0.2, 2 * MAX_FORCE) + "\n",
     "line 4: total_x = 2000000000000.0 N is not a plausible force"),
    (row(0.2) + "\n" + row(0.1) + "\n", "line 4: time 0.1 s is not after 0.2 s (line 3)"),
    (row(0.2) + "\n" + "0.3 (1 2 3)\n", "line 4: 4 numbers"),
    (row(0.2) + "\n" + "0.3 (1 2 x)\n", "line 4: not a row of numbers"),
    ("", "no time steps yet"),
    ("0.1 (1 2", "no time steps yet"),  # only the line being written
])
def test_refused_rows_name_the_file_line_and_value(tmp_path, text, match):
    f = write(tmp_path, HEAD + text)
    with pytest.raises(OutputError, match=re.escape(match)) as info:
        read_forces(tmp_path)
    assert str(info.value).startswith(f"{f}: ")


def test_means_of_the_largest_forces_allowed_are_finite(tmp_path):
    write(tmp_path, HEAD + "".join(row(0.001 * (k + 1), MAX_FORCE) + "\n" for k in range(1000)))
    h = read_forces(tmp_path)
    assert np.isfinite(h.total.mean(axis=0)).all()


def test_the_case_folder_and_the_force_file_must_be_what_they_say(tmp_path):
    with pytest.raises(OutputError, match="no such folder"):
        read_forces(tmp_path / "nowhere")
    (tmp_path / "case.foam").write_text("")
    with pytest.raises(OutputError, match="is a regular file, not a case folder"):
        read_forces(tmp_path / "case.foam")
    (tmp_path / "postProcessing" / "forces" / "0" / "force.dat").mkdir(parents=True)
    with pytest.raises(OutputError, match="is a folder, not a regular file"):
        read_forces(tmp_path)
