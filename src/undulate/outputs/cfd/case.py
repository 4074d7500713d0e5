"""A complete OpenFOAM (v1912) moving-mesh flow case around a swimming body.

:func:`write_case` writes every file a user would otherwise write by hand to
simulate the flow around an undulate body with ``pimpleFoam`` (METHODS §5.1):

- ``constant/triSurface/<patch>.stl``: the prone body, the surface that is meshed;
- ``system/blockMeshDict`` and ``system/snappyHexMeshDict``: a background box of
  cubic cells sized from the body and the volume it sweeps during the motion
  (:func:`~undulate.outputs.cfd.case_spec.case_layout`), a refinement box around
  that swept volume, the body surface refined to the requested near-wall cell size,
  ``locationInMesh`` in the fluid and checked to lie outside the body;
- ``system/meshQualityDict``, ``decomposeParDict`` (hierarchical), ``fvSchemes``,
  ``fvSolution`` (a mesh-motion solve that converges: relative tolerance 0 and
  an absolute tolerance far below the initial residual), ``controlDict`` with
  ``forces`` and ``forceCoeffs`` on the body patch;
- ``constant/dynamicMeshDict`` (displacement Laplacian), ``transportProperties``,
  ``turbulenceProperties`` (laminar, or ``kOmegaSST`` with its fields);
- ``0.orig/``: ``U`` (``movingWallVelocity`` on the body), ``p``,
  ``pointDisplacement`` (``timeVaryingMappedFixedValue`` on the body), and
  ``k``, ``omega``, ``nut`` for ``kOmegaSST``;
- ``Allrun`` / ``Allclean`` in the style of OpenFOAM's tutorials.

The boundary data themselves (the body's motion at the case's own patch
points) are written by ``undulate foam`` once the mesh exists: ``Allrun`` runs
it after ``snappyHexMesh``.  Everything here is plain text built from plain
values; nothing runs OpenFOAM.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from undulate.atomic import atomic_write_bytes
from undulate.errors import OutputError
from undulate.outputs.cfd.case_dictionaries import (
    block_mesh_dict,
    control_dict,
    decompose_par_dict,
    dynamic_mesh_dict,
    fv_schemes,
    fv_solution,
    mesh_quality_dict,
    point_displacement_field,
    pressure_field,
    snappy_hex_mesh_dict,
    transport_properties,
    turbulence_fields,
    turbulence_properties,
    velocity_field,
)
from undulate.outputs.cfd.case_folder import check_case_folder
from undulate.outputs.cfd.case_scripts import allclean_script, allrun_script
from undulate.outputs.cfd.case_spec import CaseSpec, case_layout
from undulate.outputs.cfd.foam import FIELD_NAME
from undulate.outputs.folder import OutputFolder

__all__ = ["CASE_FOLDERS", "case_claims", "case_files", "write_case"]


def case_files(spec: CaseSpec) -> dict[str, bytes]:
    """Every file of the case as ``{relative path: content}`` (the STL excluded).

    Parameters
    ----------
    spec : CaseSpec

    Returns
    -------
    dict of str to bytes
        Paths relative to the case folder with POSIX separators.

    Raises
    ------
    ConfigError
        If the spec is invalid (:func:`~.case_spec.case_layout`).
    """
    lay = case_layout(spec)
    files = {
        "system/blockMeshDict": block_mesh_dict(spec, lay),
        "system/snappyHexMeshDict": snappy_hex_mesh_dict(spec, lay),
        "system/meshQualityDict": mesh_quality_dict(),
        "system/decomposeParDict": decompose_par_dict(spec),
        "system/controlDict": control_dict(spec, lay),
        "system/fvSchemes": fv_schemes(spec),
        "system/fvSolution": fv_solution(spec),
        "constant/dynamicMeshDict": dynamic_mesh_dict(spec),
        "constant/transportProperties": transport_properties(spec),
        "constant/turbulenceProperties": turbulence_properties(spec),
        "0.orig/U": velocity_field(spec),
        "0.orig/p": pressure_field(spec),
        f"0.orig/{FIELD_NAME}": point_displacement_field(spec),
        "Allrun": allrun_script(spec, lay),
        "Allclean": allclean_script(spec),
    }
    if spec.turbulence != "laminar":
        files.update({f"0.orig/{k}": v for k, v in turbulence_fields(spec).items()})
    if not spec.moving:
        del files[f"0.orig/{FIELD_NAME}"]
    return {k: v.encode("ascii") for k, v in files.items()}


#: Folders of a case that ``undulate case`` makes (claimed in its marker with its files).
CASE_FOLDERS = ("system", "constant", "constant/triSurface", "constant/boundaryData", "0.orig")


def case_claims(spec: CaseSpec, extra: Mapping[str, bytes] | None = None) -> list[str]:
    """The names a case writes: its files, the body STL, ``extra`` and its folders.

    Parameters
    ----------
    spec : CaseSpec
    extra : mapping of str to bytes
        Further files (relative path to content), e.g. ``undulate-case.json``.

    Returns
    -------
    list of str
        Relative POSIX paths, the claims of the case folder's marker
        (:mod:`undulate.outputs.folder`).
    """
    return [*CASE_FOLDERS, *case_files(spec), f"constant/triSurface/{spec.patch}.stl",
            *(extra or {})]


def write_case(case_dir: str | os.PathLike[str], spec: CaseSpec, stl: bytes, *,
               overwrite: bool = False, inputs=(), extra: Mapping[str, bytes] | None = None,
               command: str = "") -> list[Path]:
    """Write a complete case (:func:`case_files`, the body STL and ``extra``) into ``case_dir``.

    Parameters
    ----------
    case_dir : str or os.PathLike
        The case folder; created.  It is marked as undulate's
        (:mod:`undulate.outputs.folder`) and its names claimed before they are written.
    spec : CaseSpec
    stl : bytes
        The prone body surface as STL (written to ``constant/triSurface/<patch>.stl``).
    overwrite : bool
        Replace an earlier case of ``undulate case`` in the same folder (only one that
        holds nothing else: :func:`undulate.outputs.cfd.case_folder.check_case_folder`).
    inputs : iterable of path-like
        The inputs of the case, which must not lie in ``case_dir``.
    extra : mapping of str to bytes
        Further files, relative path to content (``undulate-case.json``).
    command : str
        The command line, recorded in the marker.

    Returns
    -------
    list of Path
        The files written.

    Raises
    ------
    OutputError
        If the folder may not be used (``check_case_folder``) or a file cannot be
        written; then everything this call wrote is removed again, and the folder too
        when it made it.
    ConfigError
        If the spec is invalid.
    """
    case = Path(case_dir)
    files = {**case_files(spec), f"constant/triSurface/{spec.patch}.stl": stl, **(extra or {})}
    check_case_folder(case, overwrite=overwrite, inputs=inputs)  # the fix named, if refused
    written = []
    with OutputFolder.open(case, overwrite=overwrite, inputs=inputs, command=command,
                           claims=case_claims(spec, extra)) as folder:
        try:
            for rel, data in files.items():
                path = case / rel
                _make_folders(case, path.parent)
                written.append(atomic_write_bytes(path, data))
            for script in ("Allrun", "Allclean"):
                (case / script).chmod(0o755)
        except OSError as exc:  # a folder or a mode outside undulate.atomic
            folder.remove_claimed()
            raise OutputError(f"{case}: cannot be written ({exc.strerror or exc}); nothing "
                              "of the case was kept") from None
        except BaseException:
            folder.remove_claimed()
            raise
    return written


def _make_folders(case: Path, folder: Path) -> None:
    """Make ``folder`` and its parents below ``case``; refuse a link or a file on the way."""
    parts = folder.relative_to(case).parts
    d = case
    for part in parts:
        d = d / part
        if d.is_symlink() or (d.exists() and not d.is_dir()):
            raise OutputError(f"{d}: is {'a symbolic link' if d.is_symlink() else 'a file'}, "
                              "not a folder; undulate does not write through it")
        if not d.exists():
            d.mkdir()
