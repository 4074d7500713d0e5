"""Writers that plug into the cycle runner: the VTK PolyData series, and what every sink shares.

Every writer of a cycle is a sink ``sink(k, pose, metrics)`` for
:func:`undulate.cycle.run_cycle` (METHODS §5), finished with ``close()``: this one,
:class:`~undulate.outputs.cfd.boundary_series.FoamSeries` (OpenFOAM boundary data) and
the one-file animations of :mod:`undulate.outputs.graphics.animation` (glTF, USD).
They are built with the deformation so that they can evaluate velocities
(:mod:`undulate.deform.velocity`) or move other points than the body's vertices.
Everything is written in the input's coordinates (METHODS §7): positions and
displacements through ``body.frame`` (input units, axes and origin), velocities in the
input's axes but in **m/s** (METHODS §5), i.e. rotated but not rescaled.  Physical
times are ``τ = t / f_Hz``; the cycle frequency and its check are defined here.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.body.layout import input_faces, input_numbering
from undulate.deform.velocity import velocity
from undulate.errors import ConfigError
from undulate.outputs.frames.stl_frame import frame_name
from undulate.outputs.frames.vtk import write_pvd, write_vtp

__all__ = ["DEFAULT_FREQUENCY", "VtpSeries", "check_frequency", "cycle_frequency",
           "velocity_to_input"]

#: Cycle frequency (Hz) when a configuration gives none: the fish's cycle time is
#: then in seconds; the dolphin kick's default is 2 Hz (METHODS §6.3).
DEFAULT_FREQUENCY = {"fish": 1.0, "human": 2.0}


def cycle_frequency(settings, kind: str) -> float:
    """The cycle frequency ``f_Hz`` of a configuration (``motion.frequency`` or ``kick.frequency``).

    Parameters
    ----------
    settings : Settings
        Validated configuration.
    kind : {"fish", "human"}
        Body kind; decides the section and the default (:data:`DEFAULT_FREQUENCY`).

    Returns
    -------
    float
        Hz.
    """
    section = "motion" if kind == "fish" else "kick"
    f = settings.get(section, "frequency", DEFAULT_FREQUENCY[kind])
    return check_frequency(f, f"{section}.frequency")


def check_frequency(f, where: str = "f_hz") -> float:
    """``f`` as a float of Hz; a :class:`ConfigError` naming ``where`` unless a positive number."""
    if isinstance(f, bool) or not isinstance(f, int | float) or not (np.isfinite(f) and f > 0):
        raise ConfigError(f"{where} = {f!r}: the cycle frequency must be a positive number of Hz")
    return float(f)


def velocity_to_input(body: Body, U: np.ndarray) -> np.ndarray:
    """Body-frame velocities (n, 3) in m/s → the input's axes, still in m/s.

    Notes
    -----
    ``frame.vector_to_input`` converts metres to input units (divides by the
    scale); multiplying by the scale again keeps m/s: ``U_in = U R``.
    """
    return body.frame.vector_to_input(U) * body.frame.scale


class VtpSeries:
    """Sink writing ``frames/frame_0000.vtp`` … with point data, and ``cycle.pvd`` on close.

    Parameters
    ----------
    folder : str or os.PathLike
        Output folder; frames go to ``folder/frames`` (created), the
        collection to ``folder/cycle.pvd``.
    body : Body
        The prone body (faces, frame, part labels).
    deformation : Deformation
        The method whose poses are written (for the velocities).
    f_hz : float
        Cycle frequency (Hz): ``τ = t / f_Hz`` and velocities ``f_Hz ∂P/∂t``.
    frames : int
        Number of frames K of the cycle (for the file names).
    order : {2, 4, 6}
        Order of the velocity difference when the method has no analytic velocity.

    Notes
    -----
    Point arrays (METHODS §5): ``displacement`` ``P(t) − P0`` in input units and
    axes, ``velocity`` ``∂P/∂τ`` in m/s in input axes, ``part`` (int32) the
    body-part label of each vertex (zeros for a fish).  Points are in the input's
    vertex numbering even when the body was laid out in memory at load
    (:mod:`undulate.body.layout`).
    """

    def __init__(self, folder: str | os.PathLike[str], body: Body, deformation, *, f_hz: float,
                 frames: int, order: int = 4):
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
            raise ConfigError(f"frames = {frames!r}: expected a positive integer")
        self.folder = Path(folder)
        self.body = body
        self.deformation = deformation
        self.f_hz = check_frequency(f_hz)
        self.frames = frames
        self.order = order
        self.entries: list[tuple[float, str]] = []
        self._V0_input = body.frame.to_input(body.V)
        parts = body.vertex_parts
        self._parts = input_numbering(body, np.zeros(body.n_vertices, np.int32) if parts is None
                                      else np.asarray(parts).astype(np.int32))
        self._F = input_faces(body)
        (self.folder / "frames").mkdir(parents=True, exist_ok=True)

    def __call__(self, k: int, pose, metrics=None) -> Path:
        """Write frame ``k`` (its pose at cycle time ``pose.t``)."""
        V_in = self.body.frame.to_input(pose.V)
        U = velocity(self.deformation, pose.t, f_hz=self.f_hz, order=self.order)
        name = f"frames/{frame_name(k, self.frames, 'vtp')}"
        b = self.body
        path = write_vtp(self.folder / name, input_numbering(b, V_in), self._F, {
            "displacement": input_numbering(b, V_in - self._V0_input),
            "velocity": input_numbering(b, velocity_to_input(b, U)),
            "part": self._parts,
        })
        self.entries.append((float(pose.t) / self.f_hz, name))
        return path

    def close(self) -> Path | None:
        """Write ``cycle.pvd`` listing the frames written (None if there were none)."""
        if not self.entries:
            return None
        return write_pvd(self.folder / "cycle.pvd", sorted(self.entries))
