"""The forces figure of a run, drawn from a force history."""

import numpy as np
from figure_cases import assert_png

from undulate.outputs.cfd.forces import ForceHistory
from undulate.outputs.figures.force_history import plot_forces


def test_drag_and_lateral_force_png(tmp_path):
    t = np.linspace(0.0, 2.0, 200)
    total = np.column_stack([np.sin(6 * t), 0.1 * t, np.cos(3 * t)])
    h = ForceHistory(t=t, total=total, pressure=0.5 * total, viscous=0.5 * total)
    p = plot_forces(h, tmp_path / "forces.png", f_hz=2.0, ramp_time=0.5, title="toy")
    img = assert_png(p, (5 * 120, 8 * 120))
    assert img[..., :3].std() > 0.05
