"""Frame series: one mesh file per frame, in the input's own units, axes and origin.

Frame ``k`` of ``K`` is at ``t = k / K`` and is named ``frame_0000.stl`` ... so
that names sort in time order (METHODS §7).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from undulate.body.body import Body
from undulate.mesh.io.stl import write_stl


def frame_name(k: int, frames: int, ext: str = "stl") -> str:
    """File name of frame ``k`` of ``frames``: zero-padded so names sort in time order."""
    width = max(4, len(str(frames - 1)))
    return f"frame_{k:0{width}d}.{ext}"


def write_stl_frame(folder: Path, k: int, frames: int, body: Body, V_body: np.ndarray,
                    *, binary: bool = True) -> Path:
    """Write one frame as STL in the input's coordinates, with the input's triangle order.

    Parameters
    ----------
    folder : Path
        The ``frames/`` folder.
    k, frames : int
        Frame index and number of frames.
    body : Body
        The body (faces, body frame, source file that must not be overwritten).
    V_body : ndarray, shape (n, 3)
        Posed vertices in the body frame (metres).
    binary : bool
        Binary (default) or ASCII STL.

    Returns
    -------
    Path
        The written file.
    """
    path = folder / frame_name(k, frames)
    protect = [body.source] if body.source is not None else []
    write_stl(path, body.frame.to_input(V_body), body.F, binary=binary, protect=protect)
    return path
