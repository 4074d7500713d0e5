"""The cycle table prints every percentage with at least two significant digits."""

import pytest

from undulate.outputs.frames.report import _pct


@pytest.mark.parametrize(("value", "text"), [
    (0.0, "0"), (1.1e-12, "1.1e-12"), (0.0028, "2.8e-03"), (0.0067, "0.0067"),
    (0.012, "0.012"), (0.08, "0.08"), (0.17, "0.17"), (4.9, "4.90"), (-0.0067, "-0.0067"),
])
def test_a_percentage_keeps_two_significant_digits(value, text):
    assert _pct(value) == text
