"""motion.build: the [motion] table read into a wave, and motion.amplitude on it."""

import numpy as np
import pytest

from undulate.config import validate
from undulate.errors import ConfigError
from undulate.motion.build import fish_wave

X = np.linspace(0.0, 0.4, 9)[:, None]
T = np.linspace(0.0, 1.0, 7)[None, :]


@pytest.mark.parametrize("motion", [{"preset": "thunniform"}, {},
                                    {"expression": "0.1*X*sin(2*pi*(X - t))"},
                                    {"parameters": {"a": 0.02}}])
def test_motion_amplitude_scales_the_lateral_offset(motion):
    base = fish_wave(validate({"motion": dict(motion)}))
    half = fish_wave(validate({"motion": {**motion, "amplitude": 0.57}}))
    f, g = base.f(X, T), half.f(X, T)
    assert np.abs(f).max() > 0
    assert np.abs(g - 0.57 * f).max() <= 1e-15 * np.abs(f).max()
    # the slope too, which the length-keeping solvers integrate
    assert np.allclose(half.partial(1)(X, T), 0.57 * base.partial(1)(X, T), rtol=0, atol=1e-15)


@pytest.mark.parametrize("bad", [0.0, -0.5, float("inf")])
def test_motion_amplitude_must_be_a_positive_factor(bad):
    with pytest.raises(ConfigError, match="'motion.amplitude'"):
        validate({"motion": {"amplitude": bad}})


def test_motion_amplitude_with_a_table_is_refused():
    with pytest.raises(ConfigError, match="'motion.amplitude' scales an expression or a preset"):
        validate({"motion": {"table": "wave.csv", "degree": 4, "harmonics": 1,
                             "amplitude": 0.5}})


def test_an_amplitude_that_takes_the_wave_out_of_bounds_names_the_key():
    from undulate.errors import MotionError
    from undulate.motion.build import wave_source
    from undulate.motion.wave import check_on_body

    settings = validate({"motion": {"preset": "trout", "amplitude": 1e300}})
    with pytest.raises(MotionError, match=r"^motion.preset = 'trout' with motion.amplitude = "
                                          r"1e\+300 '1e\+300\*.*not a finite, bounded"):
        check_on_body(fish_wave(settings), X[:, 0] - 0.08, 0.4, source=wave_source(settings))
    assert wave_source(validate({"motion": {"parameters": {"a": 0.02}}})).startswith(
        "motion.parameters")
    assert wave_source(validate({})) == "motion.preset = 'trout'"
