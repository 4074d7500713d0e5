"""A smooth start for a CFD motion: ramp from the prone body into the periodic cycle.

A flow solver's mesh is made around the prone (undeformed) body, but the
periodic motion of a cycle is already far from it at ``t = 0`` (the trout's
tail is 7 cm off the prone line; its cells are 5 mm).  The boundary data of a
case therefore start from the prone surface and blend into the periodic motion
over ``R`` cycles (METHODS §5.1):

    D_r(τ) = w(τ / T_R) · D(τ),      T_R = R / f_Hz                          (M17)
    U_r(τ) = w(τ / T_R) · U(τ) + w'(τ / T_R) / T_R · D(τ)                     (M18)

with ``D`` the periodic displacement from the prone surface at physical time
``τ`` (cycle time ``t = f_Hz τ``), ``U = ∂D/∂τ`` its velocity and ``w`` the
quintic smoothstep ``w(s) = 10 s³ − 15 s⁴ + 6 s⁵`` on ``0 ≤ s ≤ 1`` (0 before,
1 after).  ``w`` has ``w(0) = w'(0) = w''(0) = 0`` and ``w(1) = 1``,
``w'(1) = w''(1) = 0``, so the ramped displacement is C² in time: the wall
velocity (M18) and acceleration are continuous, at the start (from rest) and
where the ramp hands over to the periodic motion.  After the ramp ``D_r = D``.
"""

from __future__ import annotations

import numpy as np

from undulate.errors import ConfigError

__all__ = ["ramp_weight", "ramped", "ramped_samples", "sample_times"]


def _check_ramp_time(ramp_time) -> float:
    if isinstance(ramp_time, bool) or not isinstance(ramp_time, int | float) or not (
        np.isfinite(ramp_time) and ramp_time >= 0
    ):
        raise ConfigError(f"ramp time {ramp_time!r}: expected a number of seconds >= 0")
    return float(ramp_time)


def ramp_weight(tau, ramp_time: float) -> tuple[np.ndarray, np.ndarray]:
    """The ramp weight ``w(τ / T_R)`` and its time derivative (M17).

    Parameters
    ----------
    tau : float or array_like
        Physical times in seconds.
    ramp_time : float
        Duration ``T_R`` of the ramp in seconds (``R / f_Hz``); 0 means no ramp
        (weight 1 at every time).

    Returns
    -------
    w : ndarray
        The weight, same shape as ``tau``: 0 for ``τ ≤ 0``, the quintic
        smoothstep ``10 s³ − 15 s⁴ + 6 s⁵`` of ``s = τ / T_R`` inside, 1 for
        ``τ ≥ T_R``.
    dw : ndarray
        ``dw/dτ`` in 1/s: ``30 s² (1 − s)² / T_R`` inside, 0 outside.

    Raises
    ------
    ConfigError
        If ``ramp_time`` is negative or not a number.
    """
    T = _check_ramp_time(ramp_time)
    tau = np.asarray(tau, dtype=np.float64)
    if T == 0.0:
        return np.ones_like(tau), np.zeros_like(tau)
    s = np.clip(tau / T, 0.0, 1.0)
    w = s**3 * (10.0 + s * (-15.0 + 6.0 * s))
    dw = 30.0 * s**2 * (1.0 - s) ** 2 / T
    return w, dw


def ramped(D: np.ndarray, U: np.ndarray | None, tau: float, ramp_time: float
           ) -> tuple[np.ndarray, np.ndarray | None]:
    """Displacement and velocity of the ramped motion at one time (M17, M18).

    Parameters
    ----------
    D : ndarray, shape (n, 3)
        Periodic displacement from the prone surface at time ``tau``, any length unit.
    U : ndarray, shape (n, 3) or None
        Its time derivative ``∂D/∂τ`` (length unit per second), or None when
        only displacements are needed.
    tau : float
        Physical time in seconds.
    ramp_time : float
        Ramp duration ``T_R`` in seconds (0: no ramp).

    Returns
    -------
    D_r : ndarray, shape (n, 3)
        ``w D``.
    U_r : ndarray, shape (n, 3) or None
        ``w U + w' D``: the exact time derivative of ``D_r`` (None when ``U`` is None).
    """
    w, dw = ramp_weight(float(tau), ramp_time)
    D = np.asarray(D, dtype=np.float64)
    D_r = float(w) * D
    if U is None:
        return D_r, None
    return D_r, float(w) * np.asarray(U, dtype=np.float64) + float(dw) * D


def sample_times(frames: int, cycles: int, ramp_cycles: int, f_hz: float) -> np.ndarray:
    """Sample times of a ramped run: ``R`` ramp cycles then ``N`` cycles, ``K`` frames each.

    Parameters
    ----------
    frames : int
        Frames per cycle K ≥ 1.
    cycles : int
        Full-amplitude cycles N ≥ 1 after the ramp.
    ramp_cycles : int
        Ramp cycles R ≥ 0.
    f_hz : float
        Cycle frequency in Hz.

    Returns
    -------
    ndarray, shape ((R + N) K + 1,)
        ``τ_j = j / (K f_Hz)``, from 0 to ``(R + N) / f_Hz`` inclusive, in seconds.
        Sample ``j`` has the cycle time ``t = (j mod K) / K``.

    Raises
    ------
    ConfigError
        If a count is not a positive integer (R may be 0) or ``f_hz`` is not positive.
    """
    for name, value, least in (("frames", frames, 1), ("cycles", cycles, 1),
                               ("ramp cycles", ramp_cycles, 0)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < least:
            raise ConfigError(f"{name} = {value!r}: expected an integer >= {least}")
    if isinstance(f_hz, bool) or not isinstance(f_hz, int | float) or not (
        np.isfinite(f_hz) and f_hz > 0
    ):
        raise ConfigError(f"f_hz = {f_hz!r}: the cycle frequency must be a positive number of Hz")
    count = (int(ramp_cycles) + int(cycles)) * int(frames)
    return np.arange(count + 1, dtype=np.float64) / (int(frames) * float(f_hz))


def ramped_samples(D_cycle: np.ndarray, f_hz: float, *, cycles: int, ramp_cycles: int):
    """The ramped displacement at every sample time of ``R`` ramp and ``N`` full cycles.

    Parameters
    ----------
    D_cycle : ndarray, shape (K, n, 3)
        Periodic displacement of n points at the cycle times ``t = k/K``.
    f_hz : float
        Cycle frequency (Hz).
    cycles : int
        Full-amplitude cycles N ≥ 1.
    ramp_cycles : int
        Ramp cycles R ≥ 0.

    Yields
    ------
    tau : float
        Sample time ``j / (K f_Hz)`` (s), ``j = 0 … (R + N) K``.
    D : ndarray, shape (n, 3)
        ``w(τ / T_R) D_cycle[j mod K]`` (M17); the last sample closes the cycle
        with the displacement of ``t = 0``.
    """
    D_cycle = np.asarray(D_cycle, dtype=np.float64)
    if D_cycle.ndim != 3 or D_cycle.shape[2] != 3 or D_cycle.shape[0] < 1:
        raise ConfigError(f"cycle displacements must be (K, n, 3), got shape {D_cycle.shape}")
    K = D_cycle.shape[0]
    taus = sample_times(K, cycles, ramp_cycles, f_hz)
    T_R = ramp_cycles / float(f_hz)
    for j, tau in enumerate(taus):
        yield float(tau), ramped(D_cycle[j % K], None, float(tau), T_R)[0]
