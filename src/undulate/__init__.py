"""undulate: length- and volume-consistent moving surface meshes of swimmers.

The pipeline follows the data: a mesh is read (:mod:`undulate.mesh`), mapped
into the body frame with its landmarks (:mod:`undulate.body`), deformed by one
method family (:mod:`undulate.deform`) by a motion (:mod:`undulate.motion`),
measured (:mod:`undulate.measure`) frame by frame over a cycle
(:mod:`undulate.cycle`) and written (:mod:`undulate.outputs`).  Equation
numbers ``(M3)`` refer to the method specification in ``docs/METHODS.md``.

The names below are the small Python API::

    body = undulate.trout_body()
    method = undulate.fish_deformation(body, undulate.trout_wave())
    result = undulate.run_cycle(body, method, frames=40)
"""

from importlib import import_module

__version__ = "0.1.0"

_API = {
    "Body": "undulate.body.body",
    "BodyFrame": "undulate.body.frame",
    "fish_body": "undulate.body.fish",
    "trout_body": "undulate.body.trout",
    "swimmer_body": "undulate.body.swimmer",
    "Wave": "undulate.motion.wave",
    "trout_wave": "undulate.motion.wave",
    "DolphinKick": "undulate.motion.kick",
    "fish_deformation": "undulate.deform.fish.fish",
    "rigid_deformation": "undulate.deform.human.chain",
    "skin_stretched_deformation": "undulate.deform.human.skin",
    "volume_corrected_deformation": "undulate.deform.human.volume",
    "hybrid_deformation": "undulate.deform.human.hybrid",
    "run_cycle": "undulate.cycle",
    "load_mesh": "undulate.mesh.io.read",
    "load_config": "undulate.config",
}

__all__ = sorted(_API)


def __getattr__(name):
    """Import the API lazily, so ``import undulate`` stays fast."""
    if name in _API:
        return getattr(import_module(_API[name]), name)
    raise AttributeError(f"module 'undulate' has no attribute {name!r}")
