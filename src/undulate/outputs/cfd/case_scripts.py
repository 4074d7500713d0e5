"""The ``Allrun`` and ``Allclean`` scripts of a case, in the style of OpenFOAM's tutorials.

``Allrun`` meshes the body (``blockMesh``, ``snappyHexMesh``), writes the boundary data
at the mesh's own patch points (``undulate foam``), checks the mesh motion and runs
the solver, each step only when its inputs changed; ``Allclean`` removes what it made.
"""


import shlex

from undulate.outputs.cfd.case_dictionaries import foam_float
from undulate.outputs.cfd.case_spec import CHECKS_PER_CYCLE, CaseLayout, CaseSpec, min_body_faces
from undulate.outputs.cfd.foam import time_name

__all__ = ["allclean_script", "allrun_script"]


def allrun_script(spec: CaseSpec, lay: CaseLayout) -> str:
    """``Allrun``: each step of the case, run only when its inputs changed."""
    return (_allrun_head(spec) + _allrun_steps(spec) + _allrun_checks(spec)
            + _allrun_run(spec, lay))


def _allrun_head(spec: CaseSpec) -> str:
    """What the script does and how, its folder, OpenFOAM's and the undulate to call."""
    n = spec.processors
    run = 'decompose, solve, reconstruct' if n > 1 else 'solve'
    modes = (f"""# Flow around a swimming body with pimpleFoam, written by undulate.
#
#   ./Allrun              mesh, boundary data, {run}
#   ./Allrun mesh-motion  mesh, boundary data, moveMesh only, checkMesh about
#                         40 times a cycle -> mesh_quality.csv""" if spec.moving else
             f"""# Flow around a body at rest with pimpleFoam, written by undulate.
#
#   ./Allrun              mesh, {run}""")
    return f"""#!/bin/sh
{modes}
#
# Each step writes log.<step> and, when it succeeded, log.<step>.done.  A re-run
# skips what succeeded before and redoes every step from the first that did not
# (the mesh as a whole: snappyHexMesh refines constant/polyMesh in place); a step
# that runs forgets the success of every step after it, in both modes.  The
# first step that fails stops the script, naming its log, with its exit status.
# ./Allclean removes the logs, the records and what the steps wrote.
# OpenFOAM v1912 (ESI); the Debian package needs WM_PROJECT_DIR (set below when unset).
cd "${{0%/*}}" || exit 1
: "${{WM_PROJECT_DIR:=/usr/share/openfoam}}"
export WM_PROJECT_DIR
# The undulate that wrote this case (override: UNDULATE=/path/to/undulate ./Allrun).
if [ -z "$UNDULATE" ]; then
    UNDULATE={shlex.quote(spec.program)}
    [ -x "$UNDULATE" ] || UNDULATE=undulate
fi

"""


def _allrun_steps(spec: CaseSpec) -> str:
    """The steps of both modes, and ``runStep``, which runs one unless it succeeded before."""
    n = spec.processors
    return f"""# The steps in order: those both modes share, then each mode's own.
SHARED="blockMesh snappyHexMesh checkMesh.initial checkBody initialFields{
    ' undulate' if spec.moving else ''}"
MOTION="moveMesh checkMesh.motion"
SOLVE="{'decomposePar pimpleFoam reconstructPar' if n > 1 else 'pimpleFoam'}"

# Forget the success of a step and of every step that depends on it, in either mode.
forgetFrom()
{{
    for chain in "$SHARED $MOTION" "$SHARED $SOLVE"; do
        forget=
        for s in $chain; do
            [ "$s" = "$1" ] && forget=yes
            [ -n "$forget" ] && rm -f "log.$s.done"
        done
    done
}}

redo=
runStep()
{{
    step=$1
    shift
    if [ -z "$redo" ] && [ -f "log.$step.done" ]; then
        echo "$step: done before (./Allclean to redo everything)"
        return 0
    fi
    redo=yes
    forgetFrom "$step"
    echo "Running $step"
    "$@" > "log.$step" 2>&1
    status=$?
    if [ "$status" -ne 0 ]; then
        echo "$step failed (exit status $status): see log.$step" >&2
        exit "$status"
    fi
    touch "log.$step.done" || exit 1
}}

"""


def _allrun_checks(spec: CaseSpec) -> str:
    """``checkBody`` (the meshed body patch holds enough faces), ``initialFields``, the mode."""
    patch = shlex.quote(spec.patch)
    least = min_body_faces(spec)
    return f"""# After meshing, the body patch {spec.patch} must hold at least {least} faces: half
# its wetted area over the body cell squared ({foam_float(spec.cell)} m).  snappyHexMesh
# drops the patch, or part of it, where it loses the body.
checkBody()
{{
    faces=$(awk -v p={patch} '
        $1 == p && NF == 1 {{ inside = 1; next }}
        inside && $1 == "nFaces" {{ sub(";", "", $2); print $2; exit }}
        inside && $1 == "}}" {{ exit }}' constant/polyMesh/boundary) || return 1
    if [ -z "$faces" ]; then
        echo "constant/polyMesh/boundary has no patch {spec.patch}: snappyHexMesh lost" \\
             "the body (see log.snappyHexMesh); write the case with a finer --cell"
        return 1
    fi
    echo "body patch {spec.patch}: $faces faces, at least {least} expected"
    if [ "$faces" -lt {least} ]; then
        echo "too few: snappyHexMesh lost part of the body (see log.snappyHexMesh);" \\
             "write the case with a finer --cell"
        return 1
    fi
}}

initialFields()
{{
    rm -rf 0 && cp -r 0.orig 0
}}

mode=${{1:-solve}}
case "$mode" in
    {'solve|mesh-motion' if spec.moving else 'solve'}) ;;
    *) echo "usage: ./Allrun{' [mesh-motion]' if spec.moving else ' (a body at rest)'}" >&2
       exit 2 ;;
esac

"""


def _allrun_run(spec: CaseSpec, lay: CaseLayout) -> str:
    """The steps run in order: mesh, boundary data, then the mesh motion or the solver."""
    foam = " ".join(shlex.quote(a) for a in ("--patch", spec.patch, *spec.foam_args,
                                             "--overwrite"))
    mesh = """# 1. Mesh: background block, snapped onto the prone body; redone as a whole unless
#    all of it succeeded.
[ -f log.checkBody.done ] || rm -f log.blockMesh.done
runStep blockMesh blockMesh
runStep snappyHexMesh snappyHexMesh -overwrite
runStep checkMesh.initial checkMesh
runStep checkBody checkBody
runStep initialFields initialFields

"""
    if not spec.moving:
        return mesh + "# 2. A body at rest: no boundary data, no mesh motion.\n\n" + \
            _solver_lines(spec)
    return mesh + f"""# 2. The motion at the mesh's own body points: ramp from the prone surface,
#    then the periodic cycles (constant/boundaryData/{spec.patch}).
runStep undulate $UNDULATE foam --case . {foam}

if [ "$mode" = mesh-motion ]; then
    # In a sub-case meshMotion/ (sharing constant/), so that the solver's run
    # here starts clean.  moveMesh takes the solver's steps (the diffusivity is
    # evaluated on the moved mesh, so the mesh depends on the path: stepping
    # from sample to sample moved the 5 mm trout mesh up to 2 mm differently)
    # over all the boundary data and writes about 40 times a cycle.
    moveMeshSubcase()
    {{
        rm -rf meshMotion
        mkdir meshMotion && cp -r system 0 meshMotion/ && \\
            ln -s ../constant meshMotion/constant || return 1
        echo "writeInterval {_motion_write(lay)}; endTime {time_name(lay.last_sample)};" \\
            > meshMotion/system/controlDict.meshMotion || return 1
        (cd meshMotion && moveMesh -noFunctionObjects)
    }}
    checkMeshMotion()
    {{
        (cd meshMotion && checkMesh -noTopology -noZero)
    }}
    runStep moveMesh moveMeshSubcase
    runStep checkMesh.motion checkMeshMotion
    $UNDULATE case --check . > log.check 2>&1
    status=$?
    cat log.check
    exit $status
fi

{_solver_lines(spec)}"""


def _motion_write(lay: CaseLayout) -> int:
    """Solver steps between the meshes ``./Allrun mesh-motion`` writes (about 40 a cycle)."""
    return lay.steps_per_sample * max(1, lay.frames // CHECKS_PER_CYCLE)


def _solver_lines(spec: CaseSpec) -> str:
    n = spec.processors
    if n == 1:
        return "# 3. Solve.\nrunStep pimpleFoam pimpleFoam\n"
    return f"""# 3. Solve on {n} processes.  OpenFOAM v1912 reads the boundary data of
#    the processors from "../constant/boundaryData", relative to the working
#    directory, not to the case: the run starts inside processor0 so that
#    "../constant" is this case's constant/ for every process.
runStep decomposePar decomposePar -force
# Open MPI refuses to start as root (containers) unless told.
MPIRUN="mpirun --oversubscribe -np {n}"
if [ "$(id -u)" = 0 ]; then MPIRUN="$MPIRUN --allow-run-as-root"; fi
parallelSolve()
{{
    (cd processor0 && $MPIRUN pimpleFoam -parallel -case ..)
}}
runStep pimpleFoam parallelSolve
# 4. The written times (fields and moved points) back into the case folder.
runStep reconstructPar reconstructPar
"""


def allclean_script(spec: CaseSpec) -> str:
    """``Allclean``: removes what ``./Allrun`` and the solver wrote."""
    return f"""#!/bin/sh
# Remove what ./Allrun and the solver wrote (logs and success records too); keep what
# undulate case wrote, so that `undulate case --overwrite` may replace the case.
cd "${{0%/*}}" || exit 1
rm -rf constant/polyMesh constant/boundaryData/{shlex.quote(spec.patch)} processor[0-9]* \\
    postProcessing 0 meshMotion dynamicCode constant/extendedFeatureEdgeMesh
rmdir constant/boundaryData 2>/dev/null
rm -f log.* mesh_quality.csv constant/triSurface/*.eMesh
# Time folders (numbers other than the initial 0.orig copy).
for d in [0-9]*; do
    case "$d" in
        *[!0-9.e+-]*) ;;
        *) [ -d "$d" ] && rm -rf "$d" ;;
    esac
done
exit 0
"""
