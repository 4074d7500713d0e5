"""The human methods by name: settings → dolphin kick → a prepared deformation.

Method names (METHODS §7): ``rigid`` (M8), ``skin-stretched`` (M9),
``volume-corrected`` (M10), ``hybrid`` (§4).
"""

from __future__ import annotations

from undulate.body.body import Body
from undulate.deform.chain import DolphinKick, rigid_deformation
from undulate.errors import ConfigError

HUMAN_METHODS = ("rigid", "skin-stretched", "volume-corrected", "hybrid")
_JOINTS = ("torso", "hip", "knee", "ankle", "arms")


def kick_from_table(table: dict) -> DolphinKick:
    """Build the kinematics from the ``[kick]`` table of a configuration (METHODS §6.3).

    Parameters
    ----------
    table : dict
        ``frequency`` (Hz), ``shoulder_heave = {amplitude (m), phase (deg)}`` and per joint
        ``torso``, ``hip``, ``knee``, ``ankle``, ``arms`` = ``{mean, amplitude, phase}`` in
        degrees; missing entries keep the defaults.

    Returns
    -------
    DolphinKick
    """
    base = DolphinKick()
    kw = {}
    if "frequency" in table:
        kw["frequency"] = float(table["frequency"])
    heave = table.get("shoulder_heave", {})
    if "amplitude" in heave:
        kw["heave_amplitude"] = float(heave["amplitude"])
    if "phase" in heave:
        kw["heave_phase"] = float(heave["phase"])
    for joint in _JOINTS:
        if joint in table:
            mean, amp, phase = getattr(base, joint)
            t = table[joint]
            kw[joint] = (float(t.get("mean", mean)), float(t.get("amplitude", amp)),
                         float(t.get("phase", phase)))
    return DolphinKick(**kw)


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
    method = settings.get("method", "name", "volume-corrected")
    kick = kick_from_table(settings.kick)
    k = settings.get("method", "k", 2.0)
    if method == "rigid":
        return rigid_deformation(body, kick)
    if method == "skin-stretched":
        from undulate.deform.skin import skin_stretched_deformation

        return skin_stretched_deformation(body, kick, k=k)
    if method == "volume-corrected":
        from undulate.deform.volume import volume_corrected_deformation

        return volume_corrected_deformation(
            body, kick, mode=settings.get("method", "volume_mode", "exact"),
            N=settings.get("method", "N"), k=k, k2=settings.get("method", "k2"),
        )
    if method == "hybrid":
        from undulate.deform.hybrid import hybrid_deformation

        return hybrid_deformation(body, kick, spine=settings.kick, k=k,
                                  k2=settings.get("method", "k2"),
                                  mode=settings.get("method", "volume_mode", "exact"),
                                  N=settings.get("method", "N"))
    raise ConfigError(f"method.name = {method!r}: human methods are {', '.join(HUMAN_METHODS)}")
