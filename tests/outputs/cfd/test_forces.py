"""Reading ``postProcessing/forces``: a running case, restarts, and the rows refused."""

import re

import numpy as np
import pytest

from undulate.errors import OutputError
from undulate.outputs.cfd.forces import (
    MAX_FORCE,
    PERIODIC_CHANGE,
    cycle_forces,
    read_forces,
    window_mean,
)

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


def synthetic(f_hz=1.0, steps=200, cycles=4, decay=0.3):
    """Drag 0.3 + 0.015 cos(4π f t) + a start transient 2 exp(-t/decay), lateral 0.6 sin(2π f t)."""
    t = np.arange(1, steps * cycles + 1) / (steps * f_hz)
    drag = 0.3 + 0.015 * np.cos(4 * np.pi * f_hz * t) + 2.0 * np.exp(-t / decay)
    lateral = 0.6 * np.sin(2 * np.pi * f_hz * t)
    return t, drag, lateral


def test_window_mean_of_a_sinusoid_over_a_period_is_zero():
    t = np.linspace(0.0, 3.0, 3001)
    assert abs(window_mean(t, np.sin(2 * np.pi * t), 0.25, 1.25)) < 1e-5
    assert window_mean(t, 2 * t, 1.0, 2.0) == pytest.approx(3.0, rel=1e-12)


def test_cycle_forces_mean_amplitude_and_the_change_that_shows_periodicity():
    t, drag, lateral = synthetic()
    cycles = cycle_forces(t, drag, lateral, f_hz=1.0, start=1.0)
    assert [(c.start, c.end, c.steps) for c in cycles] == [(1.0, 2.0, 200), (2.0, 3.0, 200),
                                                            (3.0, 4.0, 200)]
    for c in cycles:  # the transient's mean over [a, b] in closed form, the rest exact
        transient = 2.0 * 0.3 * (np.exp(-c.start / 0.3) - np.exp(-c.end / 0.3))
        assert c.drag_mean == pytest.approx(0.3 + transient, abs=2e-6)
        assert c.lateral_mean == pytest.approx(0.0, abs=1e-6)
        assert c.lateral_amplitude == pytest.approx(0.6, rel=1e-3)
    assert cycles[0].change is None
    # the transient's mean falls by 0.6 (e^-10/3 - 2 e^-20/3 + e^-10) = 0.0199 N from cycle 1
    # to 2: 3.3 % of the 0.6 N lateral peak
    fall = 0.6 * (np.exp(-10 / 3) - 2 * np.exp(-20 / 3) + np.exp(-10))
    assert cycles[1].change == pytest.approx(fall / 0.6, rel=1e-4)
    assert cycles[2].change < PERIODIC_CHANGE


def test_cycle_forces_counts_only_whole_cycles_from_the_first_row():
    t, drag, lateral = synthetic(cycles=3)
    t, drag, lateral = t[:-50], drag[:-50], lateral[:-50]  # 2.75 s
    cycles = cycle_forces(t, drag, lateral, f_hz=1.0, start=0.5)
    assert [c.start for c in cycles] == [0.5, 1.5]
    assert cycle_forces(t, drag, lateral, f_hz=1.0, start=2.5) == ()
