"""The sink writing OpenFOAM boundary data of one patch from the cycle runner (METHODS §5).

Sample points in the input's (the case's) coordinates, displacements ``P(t) − P0`` in
input units and axes at physical times ``τ = t / f_Hz``, and on ``close()`` the case
template for the times written (:mod:`undulate.outputs.cfd.foam`).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.body.layout import input_numbering
from undulate.errors import ConfigError, OutputError
from undulate.outputs.cfd import foam
from undulate.outputs.frames.series import check_frequency

__all__ = ["FoamSeries"]


class FoamSeries:
    """Sink writing OpenFOAM ``timeVaryingMappedFixedValue`` boundary data of one patch.

    Parameters
    ----------
    case_dir : str or os.PathLike
        OpenFOAM case folder (created if missing).
    patch : str
        Name of the moving patch.
    body : Body
        The prone body.
    deformation : Deformation
        The method; its ``map_points`` moves ``points`` when they are given.
    f_hz : float
        Cycle frequency (Hz); sample times are ``τ = t / f_Hz``.
    frames : int
        Number of frames K of the cycle; when all K were written, ``close()``
        adds the time ``τ = 1 / f_Hz`` with the displacement of ``t = 0`` so that
        the data cover the whole, periodic cycle.
    points : ndarray, shape (p, 3), optional
        Sample points in the input's (the case's) coordinates, e.g. the patch
        points from :func:`undulate.outputs.cfd.foam_read.read_patch_points`.  Default:
        the body's vertices.
    overwrite : bool
        Replace an existing ``0/pointDisplacement`` and ``constant/dynamicMeshDict``.

    Notes
    -----
    Writes ``constant/boundaryData/<patch>/points`` once (the sample points as
    given), ``constant/boundaryData/<patch>/<τ>/pointDisplacement`` per frame
    (``P(t) − P0`` in input units and axes) and, on ``close()``, the case
    template of :func:`undulate.outputs.cfd.foam.write_case_template` for the times
    written.
    """

    def __init__(self, case_dir: str | os.PathLike[str], patch: str, body: Body, deformation, *,
                 f_hz: float, frames: int, points: np.ndarray | None = None,
                 overwrite: bool = False):
        if isinstance(frames, bool) or not isinstance(frames, int) or frames < 1:
            raise ConfigError(f"frames = {frames!r}: expected a positive integer")
        self.case = Path(case_dir)
        self.patch = patch
        self.body = body
        self.deformation = deformation
        self.f_hz = check_frequency(f_hz)
        self.frames = frames
        self.overwrite = overwrite
        self.times: list[float] = []
        self._first = None
        self.case.mkdir(parents=True, exist_ok=True)
        if points is None:  # the vertices, in the input's numbering
            self._P_input = input_numbering(body, body.frame.to_input(body.V))
            self._P0 = None
        else:
            self._P_input = np.asarray(points, dtype=np.float64)
            self._P0 = body.frame.to_body(self._P_input)
        foam.write_boundary_points(self.case, patch, self._P_input)

    def displacement(self, t: float, V: np.ndarray | None = None) -> np.ndarray:
        """Displacement (p, 3) of the sample points at cycle time ``t``, input units and axes.

        ``V`` is the posed body (body frame), used when the sample points are its vertices.
        """
        if self._P0 is None:
            V = self.deformation.pose(float(t)).V if V is None else V
            return input_numbering(self.body, self.body.frame.vector_to_input(V - self.body.V))
        return self.body.frame.vector_to_input(self.deformation.map_points(self._P0, float(t))
                                               - self._P0)

    def write_time(self, t: float, V: np.ndarray | None = None) -> Path:
        """Write the displacement at cycle time ``t`` (physical time ``t / f_Hz``)."""
        D = self.displacement(t, V)
        if not self.times:
            self._first = (float(t), D)
        tau = float(t) / self.f_hz
        path = foam.write_point_displacement(self.case, self.patch, tau, D)
        self.times.append(tau)
        return path

    def __call__(self, k: int, pose, metrics=None) -> Path:
        """Write frame ``k`` of the cycle runner."""
        return self.write_time(pose.t, pose.V if self._P0 is None else None)

    def close(self, *, close_cycle: bool = True) -> list[Path]:
        """Close a full cycle with ``τ = 1/f_Hz`` and write the case template for the times written.

        Parameters
        ----------
        close_cycle : bool
            Add ``τ = 1/f_Hz`` (the displacement of ``t = 0``) when all K frames
            from ``t = 0`` were written (default True).

        Returns
        -------
        list of Path
            The files of the case template.

        Raises
        ------
        OutputError
            If fewer than two times were written (the template needs a time step).
        """
        if (close_cycle and len(self.times) == self.frames and self._first is not None
                and self._first[0] == 0.0):
            tau = 1.0 / self.f_hz
            foam.write_point_displacement(self.case, self.patch, tau, self._first[1])
            self.times.append(tau)
        if len(self.times) < 2:
            raise OutputError(
                f"{self.case}: only {len(self.times)} sample time(s) written; OpenFOAM boundary "
                "data need at least two (use more frames)"
            )
        return foam.write_case_template(self.case, self.patch, times=sorted(self.times),
                                        overwrite=self.overwrite)
