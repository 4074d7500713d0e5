"""The sinks writing one animated file of a cycle from the cycle runner: glTF and USD.

They keep the frames (float32, the STL frames' values) in the input's coordinates and
numbering, and write their one file on ``close()`` (docs/graphics.md).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.body.layout import input_faces, input_numbering
from undulate.deform.velocity import velocity
from undulate.errors import ConfigError
from undulate.outputs.frames.series import check_frequency, velocity_to_input
from undulate.outputs.graphics.gltf import GlbReport, write_glb
from undulate.outputs.graphics.usd import write_usd
from undulate.vocabulary import PART_NAMES

__all__ = ["GlbSeries", "UsdSeries", "up_axis"]


def up_axis(body: Body) -> np.ndarray:
    """The input axis closest to the body's dorsal ``+z``: the up direction of graphics outputs.

    Returns
    -------
    ndarray, shape (3,)
        A signed unit coordinate axis of the input (``body.frame.R[2]`` when that is one).
    """
    d = np.asarray(body.frame.R[2], dtype=float)
    i = int(np.argmax(np.abs(d)))
    up = np.zeros(3)
    up[i] = np.sign(d[i])
    return up


class _AnimationSeries:
    """Collects the frames in the input's coordinates and numbering for a one-file writer."""

    def __init__(self, path, body: Body, *, f_hz: float, frames: int):
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
            raise ConfigError(f"frames = {frames!r}: expected a positive integer")
        self.path = Path(path)
        self.body = body
        self.f_hz = check_frequency(f_hz)
        self.frames = frames
        self._V0 = input_numbering(body, body.frame.to_input(body.V))
        self._F = input_faces(body)
        parts = body.vertex_parts
        self._parts = input_numbering(body, np.zeros(body.n_vertices, np.int64) if parts is None
                                      else np.asarray(parts).astype(np.int64))
        self._names = PART_NAMES if parts is not None else ("body",)
        self._P = np.empty((frames, body.n_vertices, 3), np.float32)
        self._seen = np.zeros(frames, bool)

    def _store(self, k: int, pose) -> None:
        self._P[k] = input_numbering(self.body, self.body.frame.to_input(pose.V))
        self._seen[k] = True

    def _complete(self) -> bool:
        return bool(self._seen.all())


class GlbSeries(_AnimationSeries):
    """Sink writing ``cycle.glb`` on close: one mesh, one morph target per frame.

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.glb`` file (its folder must exist).
    body : Body
        The prone body (faces, frame, part labels, source file).
    f_hz : float
        Cycle frequency (Hz): frame ``k`` is keyed at ``τ_k = k / (K f_Hz)`` s and the
        animation loops with period ``1 / f_Hz``.
    frames : int
        Number of frames K.

    Notes
    -----
    Positions are in the input's units, axes, origin and vertex numbering (the STL
    frames' float32 values, :mod:`undulate.outputs.graphics.gltf`); the file's root node
    scales by ``mesh.unit`` to metres and turns the input axis that became the body's
    dorsal ``+z`` onto glTF's ``+Y``.
    """

    def __call__(self, k: int, pose, metrics=None) -> None:
        """Keep frame ``k`` for the file written on close."""
        self._store(k, pose)

    def close(self) -> GlbReport | None:
        """Write the file (None when not every frame was given)."""
        if not self._complete():
            return None
        K = self.frames
        b = self.body
        return write_glb(self.path, self._V0, self._F, iter(self._P),
                         np.arange(K) / (K * self.f_hz), period=1.0 / self.f_hz,
                         parts=self._parts, part_names=self._names, unit=b.frame.scale,
                         up=up_axis(b), name=b.name,
                         protect=[b.source] if b.source is not None else [])


class UsdSeries(_AnimationSeries):
    """Sink writing ``cycle.usdc`` on close: time-sampled points and velocities.

    Parameters
    ----------
    path : str or os.PathLike
        Output ``.usdc`` file (its folder must exist).
    body : Body
        The prone body.
    deformation : Deformation
        The method whose poses are written (for the velocities).
    f_hz : float
        Cycle frequency (Hz): ``timeCodesPerSecond = K f_Hz``, time code ``k`` = frame ``k``.
    frames : int
        Number of frames K.
    order : {2, 4, 6}
        Order of the velocity difference when the method has no analytic velocity.

    Notes
    -----
    Points as for :class:`GlbSeries`; velocities ``∂P/∂τ`` in the input's axes in
    input units per second (m/s divided by ``mesh.unit``, USD's convention,
    :mod:`undulate.outputs.graphics.usd`).
    """

    def __init__(self, path, body: Body, deformation, *, f_hz: float, frames: int,
                 order: int = 4):
        super().__init__(path, body, f_hz=f_hz, frames=frames)
        self.deformation = deformation
        self.order = order
        self._U = np.empty((frames, body.n_vertices, 3), np.float32)

    def __call__(self, k: int, pose, metrics=None) -> None:
        """Keep frame ``k`` and its velocity for the file written on close."""
        self._store(k, pose)
        U = velocity(self.deformation, pose.t, f_hz=self.f_hz, order=self.order)
        self._U[k] = input_numbering(self.body, velocity_to_input(self.body, U))

    def close(self) -> Path | None:
        """Write the file (None when not every frame was given)."""
        if not self._complete():
            return None
        b = self.body
        return write_usd(self.path, self._V0, self._F, iter(self._P),
                         frame_rate=self.frames * self.f_hz, count=self.frames,
                         velocities=iter(self._U), parts=self._parts, part_names=self._names,
                         unit=b.frame.scale, up=up_axis(b), name=b.name,
                         protect=[b.source] if b.source is not None else [])
