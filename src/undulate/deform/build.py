"""The method of a configuration prepared on its body: a fish method or a human one (METHODS §7).

The deform stage's part of a run: ``[method]`` (and, for a swimmer, ``[kick]``) read
into the prepared :class:`~undulate.deform.pose.Deformation`; the motion it moves by is
built by the motion stage below.
"""

from __future__ import annotations

import numpy as np

from undulate.body.body import Body
from undulate.config import Settings
from undulate.deform.fish.fish import fish_deformation
from undulate.deform.human.chain import rigid_deformation
from undulate.deform.human.hybrid import hybrid_deformation
from undulate.deform.human.skin import skin_stretched_deformation
from undulate.deform.human.volume import volume_corrected_deformation
from undulate.errors import ConfigError
from undulate.motion.build import fish_wave, wave_source
from undulate.motion.kick import kick_from_table
from undulate.motion.wave import check_on_body
from undulate.vocabulary import CARRIED, DEFAULT_METHOD, HUMAN_METHODS


def build_deformation(body: Body, settings: Settings):
    """Prepare the configured method on ``body``.

    Returns
    -------
    Deformation
        An object with ``name``, ``pose(t)`` and ``map_points(P0, t)``.
    """
    method = settings.get("method", "name", DEFAULT_METHOD[body.kind])
    if body.kind == "fish":
        wave = fish_wave(settings, body)
        x_fix = float(np.asarray(body.landmarks["fix_point"]).ravel()[0])
        check_on_body(wave, body.V[:, 0] - x_fix, float(np.ptp(body.V[:, 0])),
                      source=wave_source(settings))
        return fish_deformation(
            body, wave, method=method,
            solver=settings.get("method", "solver", "quadrature"),
            tol=float(settings.get("method", "tolerance", 1e-12)),
            fins=settings.get("method", "fins", CARRIED),
        )
    return human_deformation(body, settings)


def human_deformation(body: Body, settings) -> object:
    """Prepare the configured human method on ``body``.

    Parameters
    ----------
    body : Body
        A prepared swimmer (:func:`undulate.body.swimmer.swimmer_body`).
    settings : Settings
        Validated configuration (``[method]`` and ``[kick]`` tables).

    Returns
    -------
    Deformation
    """
    method = settings.get("method", "name", DEFAULT_METHOD["human"])
    kick = kick_from_table(settings.kick)
    k = settings.get("method", "k", 2.0)
    if method == "rigid":
        return rigid_deformation(body, kick)
    if method == "skin-stretched":
        return skin_stretched_deformation(body, kick, k=k)
    if method == "volume-corrected":
        return volume_corrected_deformation(
            body, kick, mode=settings.get("method", "volume_mode", "exact"),
            N=settings.get("method", "N"), k=k, k2=settings.get("method", "k2"),
        )
    if method == "hybrid":
        return hybrid_deformation(body, kick, spine=settings.kick, k=k,
                                  k2=settings.get("method", "k2"),
                                  mode=settings.get("method", "volume_mode", "exact"),
                                  N=settings.get("method", "N"))
    raise ConfigError(f"method.name = {method!r}: human methods are {', '.join(HUMAN_METHODS)}")
