"""read_surface: OFF and glTF/GLB files, and the defects every reader names."""

import numpy as np
import pytest
import trimesh

from undulate.errors import MeshReadError
from undulate.mesh.io.formats import read_surface


def test_off_and_glb_through_trimesh(tmp_path):
    tm = trimesh.creation.box(extents=(3.0, 2.0, 1.0))
    V, F = np.asarray(tm.vertices, float), np.asarray(tm.faces, np.int64)
    (tmp_path / "b.off").write_text(
        f"OFF\n# a box\n{len(V)} {len(F)} 0\n"
        + "".join(f"{x!r} {y!r} {z!r}\n" for x, y, z in V.tolist())
        + "".join(f"3 {a} {b} {c}\n" for a, b, c in F)
    )
    s = read_surface(tmp_path / "b.off")
    assert np.array_equal(s.V, V) and np.array_equal(s.F, F) and s.groups is None
    # Two nodes: the second box moved by a node transform; each node is a group.
    scene = trimesh.Scene()
    scene.add_geometry(trimesh.Trimesh(V, F, process=False), node_name="body")
    T = np.eye(4)
    T[:3, 3] = [10.0, 0.0, 0.0]
    scene.add_geometry(trimesh.Trimesh(V, F, process=False), node_name="fin", transform=T)
    scene.export(tmp_path / "two.glb")
    s = read_surface(tmp_path / "two.glb")
    assert s.format == "GLB" and len(s.F) == 2 * len(F)
    assert sorted(s.group_names) == ["body", "fin"]
    moved = s.group_names.index("fin")
    c = [s.V[np.unique(s.F[s.groups == g])].mean(axis=0) for g in range(2)]
    np.testing.assert_allclose(c[moved] - c[1 - moved], [10.0, 0.0, 0.0], atol=1e-6)


@pytest.mark.parametrize(
    "name,content,match",
    [
        ("a.vtp", b"<VTKFile type='ImageData'><ImageData/></VTKFile>", "no surface cells"),
        ("a.vtp", b"not xml at all", "cannot be read as VTK XML"),
        ("a.vtk", b"hello\n", "not a legacy VTK file"),
        ("a.vtk", b"# vtk DataFile Version 4.2\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                  b"0 0 0 1", "truncated"),
        ("a.vtk", b"# vtk DataFile Version 4.2\nt\nASCII\nDATASET POLYDATA\nPOINTS 3 float\n"
                  b"0 0 0 1 0 0 0 1 0\nPOLYGONS 1 4\n3 0 1 7\n", "do not exist"),
        ("a.xyz", b"", "unknown surface format"),
    ],
)
def test_bad_files_name_the_file_and_defect(tmp_path, name, content, match):
    p = tmp_path / name
    p.write_bytes(content)
    with pytest.raises(MeshReadError, match=match) as exc:
        read_surface(p)
    assert str(p) in str(exc.value)


def test_missing_file(tmp_path):
    with pytest.raises(MeshReadError, match="no such file"):
        read_surface(tmp_path / "none.vtp")


@pytest.mark.parametrize("text", [
    "OFF 4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n3 0 2 3\n",  # counts on the OFF line
    "# made by hand\nCOFF\n4 2 0\n0 0 0 255 0 0\n1 0 0 0 255 0\n1 1 0 0 0 255\n0 1 0 9 9 9\n"
    "4 0 1 2 3 1 1 1\n\n3 0 2 3 # a comment\n",  # colours after the values, comments
])
def test_off_variants(tmp_path, text):
    p = tmp_path / "q.off"
    p.write_text(text)
    s = read_surface(p)
    assert s.V.shape == (4, 3) and s.F.tolist() == [[0, 1, 2], [0, 2, 3], [0, 2, 3]]


@pytest.mark.parametrize("text, match", [
    ("OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
     "4,000,000,000 faces, which need at least 16,000,000,018 bytes"),
    ("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "but 4 lines follow"),
    ("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n", "fewer vertex numbers than its count"),
    ("OFF\n3 1 0\n0 0 0\n1 0 x\n0 1 0\n3 0 1 2\n", "not three numbers"),
    ("OFF\nthree 1 0\n", "vertex and face counts"),
    ("OFF BINARY\n", "binary OFF"),
    ("ply\n", "does not start with the keyword OFF"),
])
def test_off_header_counts_are_checked_against_the_file(tmp_path, text, match):
    p = tmp_path / "bad.off"
    p.write_text(text)
    with pytest.raises(MeshReadError, match=match):
        read_surface(p)


def test_an_empty_file_is_named_empty(tmp_path):
    for name in ("e.vtk", "e.vtp", "e.off", "e.gltf", "e.glb"):
        (tmp_path / name).write_bytes(b"")
        with pytest.raises(MeshReadError, match="the file is empty"):
            read_surface(tmp_path / name)
