import pytest

from undulate.config import load_config, validate
from undulate.errors import ConfigError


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
