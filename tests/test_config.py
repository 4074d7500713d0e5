from types import SimpleNamespace

import numpy as np
import pytest
import trimesh

from undulate.config import SCHEMA, Settings, load_config, unused_keys, validate
from undulate.errors import ConfigError
from undulate.limits import MIN_TRIANGLES
from undulate.vocabulary import ANGLE_NAMES, VERTEBRAE


def test_valid_config_resolves_paths(tmp_path):
    cfg = tmp_path / "fish.toml"
    cfg.write_text('[mesh]\npath = "fish.stl"\nunit = "mm"\naxial = "-z"\n'
                   '[body]\nkind = "fish"\n[method]\nname = "simple"\n[output]\nframes = 8\n')
    s = load_config(cfg)
    assert s.mesh["path"] == str(tmp_path / "fish.stl")
    assert s.get("output", "frames") == 8
    assert s.get("method", "solver", "quadrature") == "quadrature"


@pytest.mark.parametrize(
    "data,fragment",
    [
        ({"mesh": {"pth": "a.stl"}}, "did you mean 'path'"),
        ({"meshes": {}}, "unknown key 'meshes'"),
        ({"output": {"frames": "ten"}}, "'output.frames' must be an integer"),
        ({"output": {"frames": 0}}, "at least 1"),
        ({"output": {"formats": ["obj"]}}, "stl, vtp, foam"),
        ({"method": {"name": "bent"}}, "is not one of"),
        ({"body": {"kind": "fish"}, "method": {"name": "rigid"}}, "not a fish method"),
        ({"body": {"fix_point": [0.1, 0.0]}}, "three numbers"),
        ({"kick": {"knee": {"amplitud": 3}}}, "did you mean 'amplitude'"),
        ({"mesh": {"unit": True}}, "'mesh.unit' must be"),
        ({"output": {"self_intersections": "every"}}, "not one of: auto, all, sampled, none"),
    ],
)
def test_bad_configs_name_the_key(data, fragment):
    with pytest.raises(ConfigError, match=fragment.replace("(", r"\(").replace(")", r"\)")):
        validate(data, where="test.toml")


def test_bad_toml_names_the_file(tmp_path):
    cfg = tmp_path / "broken.toml"
    cfg.write_text("[mesh\npath = 1\n")
    with pytest.raises(ConfigError, match="broken.toml"):
        load_config(cfg)
    with pytest.raises(ConfigError, match="no such configuration file"):
        load_config(tmp_path / "missing.toml")


@pytest.mark.parametrize("data, key", [
    ({"body": {"landmarks": "auto"}}, "body.landmarks"),
    ({"body": {"kind": "fish", "parts": "p.npy"}}, "body.parts"),
    ({"kick": {"frequency": 2.0}}, "kick"),
])
def test_a_human_key_on_a_fish_is_refused_by_name(data, key):
    with pytest.raises(ConfigError, match=f"'{key}' belongs to a human body"):
        validate(data, where="fish.toml")
    human = {**data, "body": {**data.get("body", {}), "kind": "human"}}
    validate(human, where="human.toml")  # the same keys on a human are read


@pytest.mark.parametrize("key", ["mesh.path", "motion.table", "body.parts", "output.folder"])
def test_an_empty_path_is_refused_by_its_key(tmp_path, key):
    sec, name = key.split(".")
    data = {sec: {name: " "}, "body": {"kind": "human"}} if sec != "body" else \
        {"body": {"kind": "human", name: ""}}
    with pytest.raises(ConfigError, match=f"'{key}' is empty"):
        validate(data, where="run.toml", base=tmp_path)


def test_a_path_is_resolved_but_its_last_part_is_not_followed(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "via").symlink_to(tmp_path / "real", target_is_directory=True)
    (tmp_path / "wave.csv").symlink_to(tmp_path / "gone.csv")  # dangling
    s = validate({"mesh": {"path": "via/fish.stl"}, "motion": {"table": "wave.csv",
                  "degree": 2, "harmonics": 1}}, where="run.toml", base=tmp_path)
    assert s.mesh["path"] == str(tmp_path.resolve() / "real" / "fish.stl")
    assert s.motion["table"] == str(tmp_path.resolve() / "wave.csv")  # the link, as given


# ------------------------------------------------------------------ no key ignored
# Every key of SCHEMA, given to a fish read from a mesh, the built-in trout and a human:
# either validate refuses it naming it, or the stages that build the run read it.


SECTIONS = ("mesh", "body", "motion", "kick", "method", "output")
#: A valid value of every key (a sub-table of [kick] is one key).
SAMPLE = {
    "mesh.path": "fish.stl", "mesh.unit": "m", "mesh.axial": "+x", "mesh.dorsal": "+z",
    "body.kind": None, "body.name": "named", "body.fix_point": [0.1, 0.0, 0.0],
    "body.nose": [-0.2, 0.0, 0.0], "body.tail": [0.2, 0.0, 0.0], "body.length": 0.5,
    "body.triangles": MIN_TRIANGLES, "body.landmarks": "auto", "body.parts": "parts.json",
    "body.bend": "lateral", "body.straighten": False, "body.pose": "streamline",
    "body.skeleton": [[-0.2, 0, 0], [0, 0, 0], [0.1, 0, 0], [0.2, 0, 0]],
    "motion.expression": "0.1*X*sin(2*pi*(X - t))", "motion.parameters": {"a": 0.02},
    "motion.frequency": 2.0, "motion.table": "wave.csv", "motion.degree": 4,
    "motion.harmonics": 1, "motion.preset": "carangiform", "motion.units": "body",
    "motion.speed": 1.0, "motion.amplitude": 0.5,
    "kick.frequency": 1.5, "kick.shoulder_heave": {"amplitude": 0.01},
    **{f"kick.{a}": {"amplitude": 10.0} for a in ANGLE_NAMES},
    **{f"kick.{v}": {"amplitude": 1.0} for v in VERTEBRAE},
    "method.name": None, "method.solver": "taylor", "method.tolerance": 1e-10, "method.k": 2.0,
    "method.k2": 1.0, "method.volume_mode": "static", "method.N": 1.0,
    "method.fins": "bent",
    "output.folder": "out", "output.frames": 4, "output.formats": ["stl"], "output.stl": "ascii",
    "output.self_intersections": "none", "output.on_fold": "warn", "output.plots": False,
    "output.overwrite": True,
}
#: The value of the keys that differ by situation.
BY_KIND = {"body.kind": {"fish": "fish", "human": "human"},
           "method.name": {"fish": "shift", "human": "rigid"}}
KEYS = [f"{sec}.{key}" for sec, table in SCHEMA.items() for key in table]


def test_every_key_has_a_sample():
    assert set(KEYS) == set(SAMPLE)


class Reads(dict):
    """A section that records every key read from it (``get``, ``[]``, ``in``, iteration)."""

    def __init__(self, name, data, log):
        super().__init__(data)
        self.name, self.log = name, log

    def _saw(self, key):
        self.log.add(f"{self.name}.{key}")

    def __getitem__(self, key):
        self._saw(key)
        return super().__getitem__(key)

    def get(self, key, default=None):
        self._saw(key)
        return super().get(key, default)

    def __contains__(self, key):
        self._saw(key)
        return super().__contains__(key)

    def __iter__(self):
        for k in super().keys():
            self._saw(k)
        return super().__iter__()

    def items(self):
        list(iter(self))
        return super().items()


def _ellipsoid_stl(path):
    m = trimesh.creation.icosphere(2)
    m.vertices = m.vertices * [0.2, 0.03, 0.05]
    m.export(path)
    return path


def _stub_builders(monkeypatch):
    """The run's stages as far as they read the settings, the costly parts stubbed."""
    import undulate.body.build as bb
    import undulate.deform.build as db
    import undulate.motion.build as mb
    from undulate.body.body import Body
    from undulate.motion.wave import trout_wave

    def swimmer(**kw):
        V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
        return Body(kind="human", V=V, F=np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]))

    monkeypatch.setattr(bb, "swimmer_body", swimmer)
    monkeypatch.setattr(mb, "read_wave_table", lambda *a, **kw: trout_wave())
    monkeypatch.setattr(db, "fish_deformation",
                        lambda body, wave, **kw: SimpleNamespace(
                            wave=wave, kw=kw, x_f=0.0, map_points=lambda P, t: P))
    for name in ("rigid_deformation", "skin_stretched_deformation",
                 "volume_corrected_deformation", "hybrid_deformation"):
        monkeypatch.setattr(db, name, lambda *a, **kw: SimpleNamespace(kw=kw))


def _keys_read(settings: Settings) -> set:
    from undulate.body.build import read_body
    from undulate.deform.build import build_deformation
    from undulate.job import job_options
    from undulate.measure.fish_summary import wave_summary
    from undulate.outputs.frames.series import cycle_frequency

    log: set = set()
    s = Settings(**{sec: Reads(sec, getattr(settings, sec), log) for sec in SECTIONS},
                 source=settings.source)
    body = read_body(s)
    deformation = build_deformation(body, s)
    job_options(s)
    cycle_frequency(s, body.kind)
    if body.kind == "fish":
        wave_summary(body, deformation, s)
    return log


@pytest.mark.parametrize("situation", ["fish mesh", "trout", "human"])
@pytest.mark.parametrize("key", KEYS)
def test_every_key_is_read_or_refused(key, situation, tmp_path, monkeypatch):
    _stub_builders(monkeypatch)
    kind = "human" if situation == "human" else "fish"
    mesh = str(_ellipsoid_stl(tmp_path / "fish.stl"))
    data = {"body": {"kind": kind}}
    if situation == "fish mesh":
        data["mesh"] = {"path": mesh, "axial": "+x", "dorsal": "+z"}
    sec, _, name = key.partition(".")
    value = BY_KIND[key][kind] if key in BY_KIND else SAMPLE[key]
    value = mesh if key == "mesh.path" else value
    data.setdefault(sec, {})[name] = value
    if key == "mesh.path" and kind == "fish":  # an ellipsoid: its head and back undecidable,
        data["mesh"].update(axial="+x", dorsal="+z")  # which a run refuses without the axes
    if key in ("motion.table",):
        data["motion"].update(degree=4, harmonics=1)
    try:
        settings = validate(data)
    except ConfigError as exc:
        assert f"'{key}'" in str(exc) or f"'{sec}'" in str(exc), str(exc)  # or its section
        return
    if any(f"'{key}'" in w for w in settings.warnings):
        return
    assert key in _keys_read(settings), f"{key} is accepted for a {situation} but not read"


def test_unused_keys_names_each_and_validate_refuses_the_first():
    sections = {"body": {"kind": "fish", "triangles": 2000, "skeleton": [[0, 0, 0]] * 4},
                "mesh": {"path": "a.stl"}, "motion": {"preset": "trout", "units": "body"}}
    keys = [k for k, _ in unused_keys(sections)]
    assert keys == ["body.triangles", "body.skeleton", "motion.units"]
    with pytest.raises(ConfigError, match="'body.triangles' sets the built-in trout's"):
        validate(sections)


@pytest.mark.parametrize("data,key", [
    ({"body": {"length": 2.0}, "mesh": {"unit": "mm"}}, "mesh.unit"),
    ({"body": {"kind": "human", "length": 2.0}}, "body.length"),
    ({"body": {"kind": "human"}, "motion": {"preset": "trout"}}, "motion"),
    ({"method": {"k": 2.0}}, "method.k"),
    ({"motion": {"preset": "trout", "parameters": {"a": 0.02}}}, "motion.preset"),
    ({"output": {"formats": ["vtp"], "stl": "ascii"}}, "output.stl"),
])
def test_keys_a_run_would_not_read_are_refused(data, key):
    with pytest.raises(ConfigError, match=f"'{key}'"):
        validate(data)


def test_keys_the_human_method_does_not_read_are_warned():
    s = validate({"body": {"kind": "human"}, "method": {"name": "rigid", "k": 2.0},
                  "kick": {"T7": {"amplitude": 1.0}}}, where="s.toml")
    assert s.warnings == (
        "warning: s.toml: 'method.k' is not read by the method 'rigid' (only by "
        "skin-stretched, volume-corrected, hybrid); it is ignored",
        "warning: s.toml: 'kick.T7' is the spine of the method 'hybrid' and 'rigid' does not "
        "read it; it is ignored")


def test_fins_under_a_method_that_bends_every_vertex_is_warned():
    s = validate({"body": {"kind": "fish"}, "method": {"name": "simple", "fins": "bent"}})
    assert len(s.warnings) == 1 and "'method.fins' is not read by the method 'simple'" in \
        s.warnings[0]
    assert validate({"body": {"kind": "fish"}, "method": {"fins": "bent"}}).warnings == ()
