"""undulate: length- and volume-consistent moving surface meshes of swimmers.

The pipeline follows the data: a mesh is read (:mod:`undulate.mesh`), mapped
into the body frame with its landmarks (:mod:`undulate.body`), deformed by one
method family (:mod:`undulate.deform`), measured (:mod:`undulate.mesh.measures`)
and written (:mod:`undulate.outputs`).  Equation numbers ``(M3)`` refer to the
method specification in ``docs/METHODS.md``.
"""

__version__ = "0.1.0"
