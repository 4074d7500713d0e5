"""Shared test set-up: the test tree mirrors ``src/undulate``; helpers live beside their tests."""

import importlib.util
import sys
from pathlib import Path

import pytest

# helper modules are imported by name: ``foam_case``, ``graphics_tools`` and ``figure_cases``
# from the folders of their tests, ``hostile`` (the hostile-input harness) from this one, for the
# rows in every folder
sys.path.insert(0, str(Path(__file__).resolve().parent / "outputs" / "cfd"))
sys.path.insert(0, str(Path(__file__).resolve().parent / "outputs" / "graphics"))
sys.path.insert(0, str(Path(__file__).resolve().parent / "outputs" / "figures"))
sys.path.insert(0, str(Path(__file__).resolve().parent))


def shared_data() -> Path | None:
    """The ``shared/data`` folder beside the repository (or beside a folder above it)."""
    for parent in Path(__file__).resolve().parents:
        candidate = parent / "shared" / "data"
        if (candidate / "external").is_dir():
            return candidate
    return None


@pytest.fixture(scope="session")
def external():
    """``shared/data/external`` (public meshes as found); skips the test when it is absent."""
    data = shared_data()
    if data is None:
        pytest.skip("shared/data/external not present beside the repository")
    return data / "external"


@pytest.fixture
def row_folder(tmp_path, monkeypatch):
    """A fresh folder for one hostile-input row, the working folder moved beside it."""
    monkeypatch.chdir(tmp_path)  # a default output folder would land here, not in the repo
    root = tmp_path / "case"
    root.mkdir()
    return root


@pytest.fixture(scope="session")
def shuffled_trout():
    """The built-in trout at 6,000 triangles with its vertices in a random order (as scans come)."""
    from undulate.body.body import Body
    from undulate.body.refine import permute_vertices
    from undulate.body.trout import trout_body

    tr = trout_body(triangles=6000)
    V, F, _ = permute_vertices(tr.V, tr.F, seed=3)
    return Body(kind="fish", V=V, F=F, landmarks=tr.landmarks, name="trout")


@pytest.fixture(scope="session")
def makehuman():
    """MakeHuman's CC0 base body standing (A-pose) and its rig's joints, in the body frame.

    Returns ``(V, F, joints)``: vertices (m, ``x`` head → feet, ``z`` to the back), faces,
    and each landmark pair of ``tests/data/makehuman/joints.json`` as (2, 3) ``[left,
    right]`` (left at the smaller ``y``).
    """
    import json

    import numpy as np

    from undulate.body.frame import BodyFrame

    data = Path(__file__).resolve().parent / "data" / "makehuman"
    frame = BodyFrame.from_axes("-y", "-z")          # the file: +y up, facing +z
    with np.load(data / "standing.npz") as z:
        V, F = frame.to_body(z["V"].astype(np.float64)), z["F"].astype(np.int64)
    joints = {}
    for name, pair in json.loads((data / "joints.json").read_text())["joints"].items():
        P = frame.to_body(np.asarray(pair, np.float64))
        joints[name] = P[np.argsort(P[:, 1])]
    return V, F, joints


def load_tool(name: str):
    """The module ``tools/<name>.py`` (the developer tools are scripts, not a package)."""
    spec = importlib.util.spec_from_file_location(
        name, Path(__file__).resolve().parents[1] / "tools" / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
