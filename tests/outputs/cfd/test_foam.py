"""OpenFOAM boundary-data writers, polyMesh patch reader and case template (no OpenFOAM needed)."""

from __future__ import annotations

import gzip
import os
import re
import stat
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from undulate.atomic import atomic_path, atomic_write_bytes
from undulate.errors import MeshDefectError, MeshReadError, OutputError
from undulate.outputs.cfd import foam, foam_read

# --------------------------------------------------------------------------- helpers

_ROW = re.compile(r"^\(([^ ()]+) ([^ ()]+) ([^ ()]+)\)$")


def _parse_bare_list(path: Path) -> np.ndarray:
    """Independent line-by-line reader of the bare list format `N ( (x y z) ... )`."""
    lines = path.read_text().splitlines()
    assert not lines[0].startswith("FoamFile")
    n = int(lines[0])
    assert lines[1] == "(" and lines[-1] == ")" and len(lines) == n + 3
    rows = []
    for line in lines[2:-1]:
        m = _ROW.match(line)
        assert m, line
        rows.append([float(v) for v in m.groups()])
    return np.array(rows)


HEADER = """/*--- banner with a {{ brace ---*/
FoamFile
{{
    version     2.0;
    format      {fmt};
    class       {cls};
    location    "constant/polyMesh";
    object      {obj};
}}
// * * * * * //
"""

# A unit cube as one hex cell; every face is a boundary face.
CUBE = np.array(
    [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 0, 1], [1, 0, 1], [1, 1, 1], [0, 1, 1]],
    dtype=float,
) * [0.5, 0.25, 0.125]
CUBE_FACES = [
    [0, 3, 2, 1],  # bottom (z = 0)
    [0, 1, 5, 4],  # sides
    [1, 2, 6, 5],
    [2, 3, 7, 6],
    [0, 4, 7, 3],
    [4, 5, 6, 7],  # top (z = 1)
]
BOUNDARY = """
3
(
    bottom
    {
        type            wall;
        inGroups        1(wall);
        nFaces          1;
        startFace       0;
    }
    sides
    {
        type            patch;
        nFaces          4;
        startFace       1;
    }
    top
    {
        type            wall;
        inGroups        List<word> 1(wall);
        nFaces          1;
        startFace       5;
    }
)
"""


def _write_cube(case: Path, *, compact: bool = False, gz: bool = False, fmt="ascii") -> None:
    mesh = case / "constant" / "polyMesh"
    mesh.mkdir(parents=True)
    # Short lists are written inline by OpenFOAM: `8((x y z) ...)`.
    pts = "8(" + " ".join("({:.17g} {:.17g} {:.17g})".format(*p) for p in CUBE) + ")\n"
    if compact:
        offsets = np.arange(0, 25, 4)
        faces = (
            f"{len(offsets)}\n(\n" + "\n".join(map(str, offsets)) + "\n)\n\n"
            "24\n(" + " ".join(str(v) for f in CUBE_FACES for v in f) + ")\n"
        )
        cls = "faceCompactList"
    else:
        faces = "6\n(\n" + "\n".join(f"4({' '.join(map(str, f))})" for f in CUBE_FACES) + "\n)\n"
        cls = "faceList"
    files = {
        "points": HEADER.format(fmt=fmt, cls="vectorField", obj="points") + pts,
        "faces": HEADER.format(fmt=fmt, cls=cls, obj="faces") + faces,
        "boundary": HEADER.format(fmt=fmt, cls="polyBoundaryMesh", obj="boundary") + BOUNDARY,
    }
    for name, text in files.items():
        if gz and name != "boundary":
            (mesh / f"{name}.gz").write_bytes(gzip.compress(text.encode()))
        else:
            (mesh / name).write_text(text)


# ------------------------------------------------------------------------ time names


@pytest.mark.parametrize(
    ("t", "name"),
    [
        (0.0, "0"),
        (0.05, "0.05"),
        (0.1 + 0.2, "0.3"),
        (2.0, "2"),
        (1e-7, "0.0000001"),
        (12.5, "12.5"),
        (-0.25, "-0.25"),
        (1 / 3, "0.333333333333"),
    ],
)
def test_time_name(t: float, name: str) -> None:
    assert foam.time_name(t) == name


@settings(database=None, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.integers(0, 10**6), min_size=2, max_size=20, unique=True))
def test_time_names_parse_back_and_sort_by_value(ks: list[int]) -> None:
    dt = 1e-3
    names = [foam.time_name(k * dt) for k in ks]
    assert len(set(names)) == len(names)
    for k, name in zip(ks, names, strict=True):
        assert float(name) == pytest.approx(k * dt, rel=1e-12, abs=1e-15)
        assert "e" not in name
    assert sorted(names, key=float) == [foam.time_name(k * dt) for k in sorted(ks)]


def test_time_name_rejects_nan() -> None:
    with pytest.raises(OutputError, match="not finite"):
        foam.time_name(float("nan"))


# ------------------------------------------------------------------------ writers


def test_boundary_data_round_trip_is_exact(tmp_path: Path) -> None:
    rng = np.random.default_rng(3)
    P = rng.normal(size=(500, 3)) * [0.2, 0.02, 0.04]
    P[0] = [1e-300, -0.0, 1 / 3]
    D = rng.normal(size=P.shape) * 1e-3
    p_file = foam.write_boundary_points(tmp_path, "body", P)
    d_file = foam.write_point_displacement(tmp_path, "body", 0.05, D)
    assert p_file == tmp_path / "constant/boundaryData/body/points"
    assert d_file == tmp_path / "constant/boundaryData/body/0.05/pointDisplacement"
    np.testing.assert_array_equal(_parse_bare_list(p_file), P)
    np.testing.assert_array_equal(_parse_bare_list(d_file), D)


def test_displacement_count_must_match_points(tmp_path: Path) -> None:
    foam.write_boundary_points(tmp_path, "body", np.zeros((10, 3)))
    with pytest.raises(OutputError, match="holds 10 points"):
        foam.write_point_displacement(tmp_path, "body", 0.1, np.zeros((9, 3)))


@pytest.mark.parametrize(
    ("X", "error"),
    [
        (np.zeros((4, 2)), OutputError),
        (np.zeros((0, 3)), OutputError),
        (np.zeros(3), OutputError),
        (np.array([[0, 0, 0], [0, np.nan, 0]]), MeshDefectError),
    ],
)
def test_writers_reject_bad_arrays(tmp_path: Path, X, error) -> None:
    with pytest.raises(error):
        foam.write_boundary_points(tmp_path, "body", X)
    with pytest.raises(error):
        foam.write_point_displacement(tmp_path, "body", 0.0, X)


@pytest.mark.parametrize("patch", ["", "a b", "../up", "x/y"])
def test_writers_reject_bad_patch_names(tmp_path: Path, patch: str) -> None:
    with pytest.raises(OutputError, match="patch name"):
        foam.write_boundary_points(tmp_path, patch, np.zeros((2, 3)))


def test_writers_need_an_existing_case(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="does not exist"):
        foam.write_boundary_points(tmp_path / "missing", "body", np.zeros((2, 3)))


# ----------------------------------------------------------------------- mesh reader

# Expected: the labels of each patch's faces, unique in first-seen order (by hand).
EXPECTED = {
    "bottom": [0, 3, 2, 1],
    "sides": [0, 1, 5, 4, 2, 6, 3, 7],
    "top": [4, 5, 6, 7],
}


@pytest.mark.parametrize("variant", [{}, {"compact": True}, {"gz": True}])
@pytest.mark.parametrize("patch", sorted(EXPECTED))
def test_read_patch_points_of_a_cube(tmp_path: Path, variant: dict, patch: str) -> None:
    _write_cube(tmp_path, **variant)
    labels, points = foam_read.read_patch_points(tmp_path, patch)
    assert labels.dtype == np.int64
    np.testing.assert_array_equal(labels, EXPECTED[patch])
    np.testing.assert_array_equal(points, CUBE[EXPECTED[patch]])


def test_read_patch_points_of_a_moved_time(tmp_path: Path) -> None:
    _write_cube(tmp_path)
    moved = tmp_path / "0.5" / "polyMesh"
    moved.mkdir(parents=True)
    shifted = CUBE + [0.0, 0.01, 0.0]
    rows = "\n".join("({:.17g} {:.17g} {:.17g})".format(*p) for p in shifted)
    (moved / "points").write_text(
        HEADER.format(fmt="ascii", cls="vectorField", obj="points") + f"8\n(\n{rows}\n)\n"
    )
    labels, points = foam_read.read_patch_points(tmp_path, "top", time=0.5)
    np.testing.assert_array_equal(points, shifted[EXPECTED["top"]])
    _, same = foam_read.read_patch_points(tmp_path, "top", time="0.5")
    np.testing.assert_array_equal(same, points)


def test_read_patch_points_round_trips_the_writer(tmp_path: Path) -> None:
    # Points written by write_boundary_points are a valid OpenFOAM list for the reader.
    _write_cube(tmp_path)
    P = np.random.default_rng(0).normal(size=(8, 3))
    path = foam.write_boundary_points(tmp_path, "top", P)
    (tmp_path / "constant/polyMesh/points").write_bytes(path.read_bytes())
    _, points = foam_read.read_patch_points(tmp_path, "top")
    np.testing.assert_array_equal(points, P[EXPECTED["top"]])


def test_missing_patch_lists_the_patches(tmp_path: Path) -> None:
    _write_cube(tmp_path)
    with pytest.raises(MeshReadError, match="bottom, sides, top"):
        foam_read.read_patch_points(tmp_path, "body")


def test_missing_case_or_mesh(tmp_path: Path) -> None:
    with pytest.raises(MeshReadError, match="does not exist"):
        foam_read.read_patch_points(tmp_path / "nope", "body")
    with pytest.raises(MeshReadError, match="blockMesh"):
        foam_read.read_patch_points(tmp_path, "body")


def test_binary_mesh_is_refused(tmp_path: Path) -> None:
    _write_cube(tmp_path, fmt="binary")
    with pytest.raises(MeshReadError, match="foamFormatConvert"):
        foam_read.read_patch_points(tmp_path, "top")


@pytest.mark.parametrize(
    ("file", "old", "new"),
    [
        ("points", "8(", "9("),
        ("points", "(0.5 0 0)", "(0.5 zero 0)"),
        ("faces", "6\n(", "7\n("),
        ("faces", "4(4 5 6 7)", "4(4 5 6 77)"),
        ("faces", "4(4 5 6 7)\n)", "4(4 5 6 7"),
    ],
)
def test_malformed_mesh_files(tmp_path: Path, file: str, old: str, new: str) -> None:
    _write_cube(tmp_path)
    path = tmp_path / "constant/polyMesh" / file
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new))
    with pytest.raises(MeshReadError):
        foam_read.read_patch_points(tmp_path, "top")


# -------------------------------------------------------------------- case template


def test_case_template(tmp_path: Path) -> None:
    written = foam.write_case_template(tmp_path, "body", times=[0.0, 0.05, 0.1, 0.15])
    names = {p.relative_to(tmp_path).as_posix() for p in written}
    assert names == {
        "0/pointDisplacement",
        "constant/dynamicMeshDict",
        "system/controlDict",
        "system/fvSchemes",
        "system/fvSolution",
    }
    pd = (tmp_path / "0/pointDisplacement").read_text()
    body = re.search(r"\bbody\s*\{([^}]*)\}", pd).group(1)
    assert re.search(r"type\s+timeVaryingMappedFixedValue;", body)
    assert re.search(r"mapMethod\s+nearest;", body)
    assert re.search(r"offset\s+\(0 0 0\);", body)
    assert re.search(r"setAverage\s+off;", body)
    assert re.search(r'"\.\*"\s*\{\s*type\s+fixedValue;\s*value\s+uniform \(0 0 0\);', pd)
    dyn = (tmp_path / "constant/dynamicMeshDict").read_text()
    assert re.search(r"dynamicFvMesh\s+dynamicMotionSolverFvMesh;", dyn)
    assert re.search(r"motionSolver\s+displacementLaplacian;", dyn)
    assert re.search(r"diffusivity\s+inverseDistance \(body\);", dyn)
    ctrl = (tmp_path / "system/controlDict").read_text()
    assert re.search(r"endTime\s+0.15;", ctrl) and re.search(r"deltaT\s+0.05;", ctrl)
    for text in (pd, dyn, ctrl):
        assert text.count("{") == text.count("}")


def test_case_template_keeps_existing_system_files(tmp_path: Path) -> None:
    (tmp_path / "system").mkdir()
    (tmp_path / "system/controlDict").write_text("mine")
    written = foam.write_case_template(tmp_path, "body", times=[1.0, 2.0], other_patches="slip")
    assert (tmp_path / "system/controlDict").read_text() == "mine"
    assert tmp_path / "system/controlDict" not in written
    assert (tmp_path / "1/pointDisplacement").is_file()
    assert re.search(r'"\.\*"\s*\{\s*type\s+slip;', (tmp_path / "1/pointDisplacement").read_text())


def test_case_template_refuses_to_overwrite(tmp_path: Path) -> None:
    foam.write_case_template(tmp_path, "body", times=[0.0, 0.1])
    with pytest.raises(OutputError, match="overwrite=True"):
        foam.write_case_template(tmp_path, "body", times=[0.0, 0.1])
    foam.write_case_template(tmp_path, "fin", times=[0.0, 0.1], overwrite=True)
    assert "fin" in (tmp_path / "0/pointDisplacement").read_text()


@pytest.mark.parametrize(
    "kwargs",
    [
        {"times": [0.0]},
        {"times": [0.0, 0.1, 0.3]},
        {"times": [0.2, 0.1]},
        {"times": [0.0, float("inf")]},
        {"times": [0.0, 0.1], "other_patches": "zeroGradient"},
        {"times": [0.0, 0.1], "diffusivity": "magic"},
    ],
)
def test_case_template_rejects_bad_options(tmp_path: Path, kwargs: dict) -> None:
    with pytest.raises(OutputError):
        foam.write_case_template(tmp_path, "body", **kwargs)
    assert list(tmp_path.iterdir()) == []


# -------------------------------------------------------------------------- atomic


def test_atomic_path_keeps_the_old_file_on_error(tmp_path: Path) -> None:
    target = tmp_path / "f.txt"
    target.write_text("old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("boom")
    assert target.read_text() == "old"
    assert list(tmp_path.iterdir()) == [target]


def test_atomic_write_replaces_and_has_ordinary_permissions(tmp_path: Path) -> None:
    target = tmp_path / "f.bin"
    target.write_bytes(b"old")
    atomic_write_bytes(target, b"new")
    assert target.read_bytes() == b"new"
    assert list(tmp_path.iterdir()) == [target]
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask


def test_atomic_write_into_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match="does not exist"):
        atomic_write_bytes(tmp_path / "no" / "f", b"x")


def test_vector_list_round_trip_and_refusals(tmp_path: Path) -> None:
    X = np.array([[0.0, 1.5, -2.0], [1e-300, 3.0, 4.0]])
    p = tmp_path / "points"
    p.write_bytes(foam.format_vector_list(X))
    np.testing.assert_array_equal(foam_read.read_vector_list(p), X)
    for text, error, needle in (("2\n(\n(0 0 0)\n(0 nan 0)\n)\n", MeshDefectError,
                                 "vector 1 is not finite"),
                                ("2\n(\n(0 0 inf)\n(0 0 0)\n)\n", MeshDefectError,
                                 "vector 0 is not finite"),
                                ("2\n(\n(0 0 zero)\n(0 0 0)\n)\n", MeshReadError, "not a valid"),
                                ("3\n(\n(0 0 0)\n(0 0 0)\n)\n", MeshReadError, "announces 3"),
                                ("(0 0 0)\n", MeshReadError, "no list size"),
                                ("2\n(\n(0 0 0)\n", MeshReadError, "not closed")):
        p.write_text(text)
        with pytest.raises(error, match=re.escape(needle)):
            foam_read.read_vector_list(p)
    os.mkfifo(tmp_path / "fifo")
    with pytest.raises(MeshReadError, match="FIFO"):
        foam_read.read_vector_list(tmp_path / "fifo")


def test_case_paths_with_a_link_or_a_file_in_the_way_are_refused(tmp_path: Path) -> None:
    case = tmp_path / "case"
    (case / "constant").mkdir(parents=True)
    assert foam.check_case_path(case, "constant/dynamicMeshDict") == case / "constant" / \
        "dynamicMeshDict"
    assert foam.check_case_path(case, "constant/boundaryData/body", folder=True)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    (case / "constant" / "boundaryData").symlink_to(elsewhere, target_is_directory=True)
    with pytest.raises(OutputError, match="symbolic link"):
        foam.check_case_path(case, "constant/boundaryData/body/points")
    (case / "0").write_text("a file where a folder goes\n")
    with pytest.raises(OutputError, match="not a folder"):
        foam.check_case_path(case, "0/pointDisplacement")
    (case / "system").mkdir()
    (case / "system" / "controlDict").mkdir()
    with pytest.raises(OutputError, match="is a folder"):
        foam.check_case_path(case, "system/controlDict")
    (case / "0").unlink()
    (case / "constant" / "dynamicMeshDict").symlink_to(tmp_path / "mine")
    with pytest.raises(OutputError, match="symbolic link"):
        foam.write_case_template(case, "body", times=[0.0, 0.5, 1.0], overwrite=True)
    assert not (tmp_path / "mine").exists()
    with pytest.raises(OutputError, match="symbolic link"):
        foam.write_boundary_points(case, "body", np.zeros((2, 3)))
    assert list(elsewhere.iterdir()) == []


@pytest.mark.parametrize("fail_at", [1, 3, 5])
def test_case_template_is_written_whole_or_not_at_all(tmp_path, monkeypatch, fail_at):
    case = tmp_path / "case"
    (case / "constant").mkdir(parents=True)
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    real, calls = Path.write_bytes, []

    def full_disk(self, data):
        calls.append(self)
        if len(calls) == fail_at:
            raise OSError(28, "No space left on device")
        return real(self, data)

    monkeypatch.setattr(Path, "write_bytes", full_disk)
    with pytest.raises(OutputError, match="No space left"):
        foam.write_case_template(case, "body", times=[0.0, 0.1])
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    monkeypatch.setattr(Path, "write_bytes", real)
    written = foam.write_case_template(case, "body", times=[0.0, 0.1])
    assert len(written) == 5 and all(p.is_file() for p in written)
