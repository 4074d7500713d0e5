"""The OpenFOAM dictionaries of a case as text: mesh, fields, physics, control and solution.

``system/blockMeshDict``, ``snappyHexMeshDict``, ``meshQualityDict``,
``decomposeParDict``, ``controlDict``, ``fvSchemes`` and ``fvSolution``;
``constant/dynamicMeshDict``, ``transportProperties`` and ``turbulenceProperties``;
the initial fields of ``0.orig/``.  Each is a pure function of the
:class:`~undulate.outputs.cfd.case_spec.CaseSpec` and its
:class:`~undulate.outputs.cfd.case_spec.CaseLayout` (METHODS §5.1).
"""



import numpy as np

from undulate.limits import (
    MAX_CASE_CELLS,
)
from undulate.outputs.cfd.case_spec import (
    WALL_FUNCTIONS,
    CaseLayout,
    CaseSpec,
    reference_speed,
    time_digits,
    wall_layers,
    wetted_area,
    write_interval,
)
from undulate.outputs.cfd.foam import FIELD_NAME, time_name

__all__ = [
    "block_mesh_dict",
    "control_dict",
    "decompose_par_dict",
    "dynamic_mesh_dict",
    "foam_float",
    "fv_schemes",
    "fv_solution",
    "mesh_quality_dict",
    "point_displacement_field",
    "pressure_field",
    "snappy_hex_mesh_dict",
    "transport_properties",
    "turbulence_fields",
    "turbulence_properties",
    "velocity_field",
]


_BANNER = (
    "/*--------------------------------*- C++ -*----------------------------------*\\\n"
    "  written by undulate\n"
    "\\*---------------------------------------------------------------------------*/\n"
)

def _header(cls: str, obj: str, location: str | None = None) -> str:
    loc = f'    location    "{location}";\n' if location else ""
    return (
        f"{_BANNER}FoamFile\n{{\n    version     2.0;\n    format      ascii;\n"
        f"    class       {cls};\n{loc}    object      {obj};\n}}\n"
        "// * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * * //\n\n"
    )


_FOOTER = "\n// ************************************************************************* //\n"


def foam_float(x: float) -> str:
    """A number as OpenFOAM reads it back to the same double."""
    return np.format_float_positional(float(x), precision=12, unique=True, trim="-") \
        if 1e-4 <= abs(float(x)) < 1e7 or x == 0 else f"{float(x):.12g}"


def _vec(v) -> str:
    return "(" + " ".join(foam_float(x) for x in v) + ")"


def _unit(axis: int, sign: int = 1) -> str:
    e = [0, 0, 0]
    e[axis] = sign
    return "(" + " ".join(str(x) for x in e) + ")"


# Hex vertex numbering of blockMesh: 0..3 at the low z, 4..7 at the high z.
_CORNERS = ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1))
# Outward faces of the hex, by (axis, end).
_FACES = {(0, 0): "(0 4 7 3)", (0, 1): "(1 2 6 5)", (1, 0): "(0 1 5 4)", (1, 1): "(3 7 6 2)",
          (2, 0): "(0 3 2 1)", (2, 1): "(4 5 6 7)"}


def block_mesh_dict(spec: CaseSpec, lay: CaseLayout) -> str:
    """``system/blockMeshDict``: one block of cubic cells with inlet, outlet and sides."""
    corners = "\n".join(
        "    " + _vec([lay.lo[i] if c[i] == 0 else lay.hi[i] for i in range(3)])
        for c in _CORNERS)
    a = spec.flow_axis
    inlet = _FACES[(a, lay.inlet_face)]
    outlet = _FACES[(a, lay.outlet_face)]
    sides = " ".join(_FACES[(i, e)] for i in range(3) if i != a for e in (0, 1))
    nx, ny, nz = lay.cells
    return (
        _header("dictionary", "blockMeshDict", "system")
        + "// Background mesh: cubes of "
        f"{foam_float(lay.h0)} m = the body cell {foam_float(spec.cell)} m times 2^{spec.levels}.\n"
        "scale   1;\n\nvertices\n(\n" + corners + "\n);\n\n"
        f"blocks\n(\n    hex (0 1 2 3 4 5 6 7) ({nx} {ny} {nz}) simpleGrading (1 1 1)\n);\n\n"
        "boundary\n(\n"
        f"    inlet\n    {{\n        type patch;\n        faces ({inlet});\n    }}\n"
        f"    outlet\n    {{\n        type patch;\n        faces ({outlet});\n    }}\n"
        f"    sides\n    {{\n        type patch;\n        faces ({sides});\n    }}\n"
        ");\n" + _FOOTER
    )


def _layer_controls(spec: CaseSpec) -> tuple[str, str]:
    """``addLayers`` and the sizes of ``addLayersControls``: wall-function layers with RANS."""
    if spec.turbulence == "laminar":
        return "false", ("    relativeSizes true;\n    layers {}\n    expansionRatio 1.2;\n"
                         "    finalLayerThickness 0.5;\n    minThickness 0.1;\n")
    w = wall_layers(reference_speed(spec), spec.length, spec.viscosity, spec.cell)
    return "true", (
        f"    // Wall functions: first cell centre at y+ about {w.y_plus:.0f} (flat-plate\n"
        f"    // u_tau {w.friction_velocity:.3g} m/s), {w.count} layers about one body cell.\n"
        "    relativeSizes false;\n"
        f"    layers\n    {{\n        {spec.patch}\n        {{\n"
        f"            nSurfaceLayers {w.count};\n        }}\n    }}\n"
        f"    firstLayerThickness {foam_float(w.first)};\n"
        f"    expansionRatio {foam_float(w.expansion)};\n"
        f"    minThickness {foam_float(0.1 * w.first)};\n")


def snappy_hex_mesh_dict(spec: CaseSpec, lay: CaseLayout) -> str:
    """``system/snappyHexMeshDict``: castellate, snap, and prism layers with RANS."""
    p = spec.patch
    n = spec.levels
    add, sizes = _layer_controls(spec)
    return (
        _header("dictionary", "snappyHexMeshDict", "system")
        + f"castellatedMesh true;\nsnap            true;\naddLayers       {add};\n\n"
        "geometry\n{\n"
        f"    {p}.stl\n    {{\n        type triSurfaceMesh;\n        name {p};\n    }}\n"
        "    sweptVolume\n    {\n        type searchableBox;\n"
        f"        min {_vec(lay.box_lo)};\n        max {_vec(lay.box_hi)};\n    }}\n"
        "}\n\n"
        "castellatedMeshControls\n{\n"
        f"    maxLocalCells   10000000;\n    maxGlobalCells  {MAX_CASE_CELLS};\n"
        "    minRefinementCells 0;\n    maxLoadUnbalance 0.10;\n"
        "    nCellsBetweenLevels 3;\n    resolveFeatureAngle 30;\n"
        "    allowFreeStandingZoneFaces true;\n    features ();\n\n"
        "    refinementSurfaces\n    {\n"
        f"        {p}\n        {{\n            level ({n} {n});\n"
        "            patchInfo { type wall; }\n        }\n    }\n\n"
        "    // The volume the body sweeps over its motion, one level coarser than the body.\n"
        "    refinementRegions\n    {\n"
        f"        sweptVolume\n        {{\n            mode inside;\n"
        f"            levels ((1e15 {n - 1}));\n        }}\n    }}\n\n"
        "    // In the fluid, upstream, checked to be outside the body.\n"
        f"    locationInMesh {_vec(lay.location)};\n"
        "}\n\n"
        "snapControls\n{\n    nSmoothPatch 3;\n    tolerance 2.0;\n    nSolveIter 100;\n"
        "    nRelaxIter 5;\n    nFeatureSnapIter 10;\n    implicitFeatureSnap true;\n"
        "    explicitFeatureSnap false;\n    multiRegionFeatureSnap false;\n}\n\n"
        "addLayersControls\n{\n" + sizes +
        "    // Extrude over the fins' and the tail's edges too, and relax the mesh checks\n"
        "    // when a layer fails them (snappyHexMesh kept 0.47 of 3 layers on the 2 cm\n"
        "    // trout, 6 % of the thickness, with featureAngle 60, medial ratio 0.3 and no\n"
        "    // relaxed checks; 1.34 layers, 40 % with these).\n"
        "    nGrow 0;\n    featureAngle 180;\n    nRelaxIter 5;\n    nSmoothSurfaceNormals 1;\n"
        "    nSmoothNormals 3;\n    nSmoothThickness 10;\n    maxFaceThicknessRatio 0.5;\n"
        "    maxThicknessToMedialRatio 1;\n    minMedialAxisAngle 90;\n"
        "    nBufferCellsNoExtrude 0;\n"
        "    nLayerIter 50;\n    nRelaxedIter 20;\n}\n\n"
        "meshQualityControls\n{\n    #include \"meshQualityDict\"\n}\n\n"
        "mergeTolerance 1e-6;\n" + _FOOTER
    )


def mesh_quality_dict() -> str:
    """``system/meshQualityDict``: OpenFOAM's defaults, stricter on non-orthogonality."""
    return (
        _header("dictionary", "meshQualityDict", "system")
        + '#includeEtc "caseDicts/mesh/generation/meshQualityDict.cfg"\n\n'
        "// A mesh that will move starts with margin: at most 60 degrees.\n"
        "maxNonOrtho 60;\n\n"
        "// What a prism layer may reach when it fails the checks above (nRelaxedIter).\n"
        "relaxed\n{\n    maxNonOrtho 75;\n}\n" + _FOOTER
    )


def _hierarchical_counts(spec: CaseSpec) -> tuple[int, int, int]:
    n = [1, 1, 1]
    n[spec.flow_axis] = spec.processors
    return tuple(n)


def decompose_par_dict(spec: CaseSpec) -> str:
    """``system/decomposeParDict``: hierarchical, the processors in a row along the flow."""
    nx, ny, nz = _hierarchical_counts(spec)
    return (
        _header("dictionary", "decomposeParDict", "system")
        + f"numberOfSubdomains {spec.processors};\n\n"
        "// hierarchical needs no graph partitioner (the scotch of some packages is a stub).\n"
        "method          hierarchical;\n\n"
        f"coeffs\n{{\n    n           ({nx} {ny} {nz});\n    order       xyz;\n}}\n"
        + _FOOTER
    )


def _patch(name: str, *entries: tuple[str, str], comment: str = "") -> str:
    """One ``boundaryField`` entry: ``name { key value; ... }``."""
    note = f"        // {comment}\n" if comment else ""
    body = "".join(f"        {k:<16}{v};\n" for k, v in entries)
    return f"    {name}\n    {{\n{note}{body}    }}\n"


def _field(cls: str, name: str, dims: str, internal: str, patches: list[str]) -> str:
    return (_header(cls, name, "0") + f"dimensions      {dims};\n\n"
            f"internalField   {internal};\n\nboundaryField\n{{\n" + "".join(patches) + "}\n"
            + _FOOTER)


def velocity_field(spec: CaseSpec) -> str:
    """``0.orig/U``: the free stream inside and at the inlet, ``movingWallVelocity`` on the body."""
    u = np.zeros(3)
    u[spec.flow_axis] = spec.flow_sign * spec.speed
    inflow = f"uniform {_vec(u)}"
    return _field("volVectorField", "U", "[0 1 -1 0 0 0 0]", inflow, [
        _patch("inlet", ("type", "fixedValue"), ("value", inflow)),
        _patch("outlet", ("type", "inletOutlet"), ("inletValue", "uniform (0 0 0)"),
               ("value", "$internalField")),
        _patch("sides", ("type", "slip")),
        _patch(spec.patch, ("type", "movingWallVelocity"), ("value", "uniform (0 0 0)"),
               comment="The wall moves with the mesh: the face's swept-volume velocity."),
    ])


def pressure_field(spec: CaseSpec) -> str:
    """``0.orig/p``: zero gradient at the inlet and on the body, 0 at the outlet, slip sides."""
    return _field("volScalarField", "p", "[0 2 -2 0 0 0 0]", "uniform 0", [
        _patch("inlet", ("type", "zeroGradient")),
        _patch("outlet", ("type", "fixedValue"), ("value", "uniform 0")),
        _patch("sides", ("type", "slip")),
        _patch(spec.patch, ("type", "zeroGradient")),
    ])


def point_displacement_field(spec: CaseSpec) -> str:
    """``0.orig/pointDisplacement``: the body's from its boundary data, the far patches still."""
    return _field("pointVectorField", FIELD_NAME, "[0 1 0 0 0 0 0]", "uniform (0 0 0)", [
        _patch('"(inlet|outlet|sides)"', ("type", "fixedValue"), ("value", "uniform (0 0 0)")),
        _patch(spec.patch, ("type", "timeVaryingMappedFixedValue"), ("mapMethod", "nearest"),
               ("offset", "(0 0 0)"), ("setAverage", "off"), ("value", "uniform (0 0 0)"),
               comment="constant/boundaryData/<patch>: written by `undulate foam` (Allrun)"),
    ])


def turbulence_fields(spec: CaseSpec) -> dict[str, str]:
    """k, omega, nut for kOmegaSST: 1 % intensity, eddy viscosity ratio 1 at the inlet.

    The body's ``nut`` takes the case's wall function (:data:`WALL_FUNCTIONS`); ``k``
    and ``omega`` take ``kqRWallFunction`` and ``omegaWallFunction`` (which blends its
    viscous-sublayer and log-law values) with either.
    """
    k = 1.5 * (0.01 * reference_speed(spec)) ** 2
    omega = k / spec.viscosity  # nut / nu = 1
    out = {}
    for name, dims, value, wall in (("k", "[0 2 -2 0 0 0 0]", k, "kqRWallFunction"),
                                    ("omega", "[0 0 -1 0 0 0 0]", omega, "omegaWallFunction")):
        out[name] = _field("volScalarField", name, dims, f"uniform {foam_float(value)}", [
            _patch("inlet", ("type", "fixedValue"), ("value", "$internalField")),
            _patch("outlet", ("type", "inletOutlet"), ("inletValue", "$internalField"),
                   ("value", "$internalField")),
            _patch("sides", ("type", "slip")),
            _patch(spec.patch, ("type", wall), ("value", "$internalField")),
        ])
    out["nut"] = _field("volScalarField", "nut", "[0 2 -1 0 0 0 0]", "uniform 0", [
        _patch('"(inlet|outlet)"', ("type", "calculated"), ("value", "uniform 0")),
        _patch("sides", ("type", "slip")),
        _patch(spec.patch, ("type", WALL_FUNCTIONS[spec.wall_function]),
               ("value", "uniform 0")),
    ])
    return out


def transport_properties(spec: CaseSpec) -> str:
    """``constant/transportProperties``: the kinematic viscosity."""
    return (
        _header("dictionary", "transportProperties", "constant")
        + "transportModel  Newtonian;\n\n"
        f"nu              {foam_float(spec.viscosity)};\n" + _FOOTER
    )


def turbulence_properties(spec: CaseSpec) -> str:
    """``constant/turbulenceProperties``: laminar or the k-omega SST model."""
    if spec.turbulence == "laminar":
        body = "simulationType  laminar;\n"
    else:
        body = ("simulationType  RAS;\n\nRAS\n{\n    RASModel        kOmegaSST;\n"
                "    turbulence      on;\n    printCoeffs     on;\n}\n")
    return _header("dictionary", "turbulenceProperties", "constant") + body + _FOOTER


def dynamic_mesh_dict(spec: CaseSpec) -> str:
    """``constant/dynamicMeshDict``: the displacement Laplacian and its diffusivity."""
    if not spec.moving:
        return (_header("dictionary", "dynamicMeshDict", "constant")
                + "// A rigid body at rest: the mesh does not move.\n"
                "dynamicFvMesh   staticFvMesh;\n" + _FOOTER)
    d = spec.diffusivity
    arg = f" ({spec.patch})" if "inverseDistance" in d else ""
    return (
        _header("dictionary", "dynamicMeshDict", "constant")
        + "dynamicFvMesh   dynamicMotionSolverFvMesh;\n\n"
        'motionSolverLibs ("libfvMotionSolvers.so");\n\n'
        "motionSolver    displacementLaplacian;\n\n"
        "displacementLaplacianCoeffs\n{\n"
        "    // Cells near the body move almost rigidly with it; the far ones absorb\n"
        "    // the deformation.\n"
        f"    diffusivity     {d}{arg};\n}}\n" + _FOOTER
    )


def control_dict(spec: CaseSpec, lay: CaseLayout) -> str:
    """``system/controlDict``: times, writing, and the forces on the body patch."""
    write_every = spec.write_every or max(1, lay.frames // 10)
    steps = max(1, round(lay.end_time / lay.delta_t))
    every = write_interval(steps, lay.steps_per_sample * write_every)
    lift = _unit(spec.lift_axis)
    drag = _unit(spec.flow_axis, spec.flow_sign)
    pitch = _unit(3 - spec.flow_axis - spec.lift_axis)
    area = spec.reference_area or wetted_area(spec.V, spec.F)
    return (
        _header("dictionary", "controlDict", "system")
        + "application     pimpleFoam;\n\nstartFrom       startTime;\nstartTime       0;\n"
        f"stopAt          endTime;\nendTime         {time_name(lay.end_time)};\n\n"
        f"// {lay.steps_per_sample} steps per boundary-data sample "
        f"({foam_float(lay.sample_dt)} s)\n"
        f"deltaT          {foam_float(lay.delta_t)};\n\n"
        f"// every {every} of the {steps} steps: a divisor, so that the end time is written\n"
        f"writeControl    timeStep;\nwriteInterval   {every};\n"
        "purgeWrite      0;\nwriteFormat     ascii;\nwritePrecision  12;\n"
        "writeCompression on;\ntimeFormat      general;\n"
        "// enough digits to name every time n deltaT exactly (a short decimal step)\n"
        f"timePrecision   {time_digits(lay.delta_t, lay.end_time)};\n"
        "runTimeModifiable false;\nadjustTimeStep  no;\n\n"
        "// `./Allrun mesh-motion` writes about 40 times a cycle to the last sample:\n"
        "// its copy of this folder holds that override.\n"
        '#includeIfPresent "controlDict.meshMotion"\n\n'
        "functions\n{\n"
        "    forces\n    {\n        type            forces;\n"
        '        libs            ("libforces.so");\n'
        "        writeControl    timeStep;\n        writeInterval   1;\n"
        f"        patches         ({spec.patch});\n"
        "        rho             rhoInf;\n"
        f"        rhoInf          {foam_float(spec.density)};\n"
        f"        CofR            {_vec(spec.centre)};\n    }}\n\n"
        "    forceCoeffs\n    {\n        type            forceCoeffs;\n"
        '        libs            ("libforces.so");\n'
        "        writeControl    timeStep;\n        writeInterval   1;\n"
        f"        patches         ({spec.patch});\n"
        "        rho             rhoInf;\n"
        f"        rhoInf          {foam_float(spec.density)};\n"
        f"        CofR            {_vec(spec.centre)};\n"
        f"        liftDir         {lift};\n        dragDir         {drag};\n"
        f"        pitchAxis       {pitch};\n"
        + ("        // still water: the coefficients at the fastest wall speed\n"
           if spec.speed == 0 else "") +
        f"        magUInf         {foam_float(reference_speed(spec))};\n"
        f"        lRef            {foam_float(spec.length)};\n"
        + ("        // wetted area of the prone body, m^2\n" if spec.reference_area is None
           else "        // the reference area given (a sphere: its frontal area), m^2\n") +
        f"        Aref            {foam_float(area)};\n"
        "    }\n\n"
        "    yPlus\n    {\n        type            yPlus;\n"
        '        libs            ("libfieldFunctionObjects.so");\n'
        "        writeControl    timeStep;\n        writeInterval   1;\n    }\n\n"
        "    courant\n    {\n        type            CourantNo;\n"
        '        libs            ("libfieldFunctionObjects.so");\n'
        "        writeControl    writeTime;\n    }\n"
        "}\n" + _FOOTER
    )


def fv_schemes(spec: CaseSpec) -> str:
    """``system/fvSchemes``: the discretisation schemes."""
    turb = ("    div(phi,k)      bounded Gauss limitedLinear 1;\n"
            "    div(phi,omega)  bounded Gauss limitedLinear 1;\n"
            if spec.turbulence != "laminar" else "")
    return (
        _header("dictionary", "fvSchemes", "system")
        + "// Second order in time (three time levels); the step keeps the Courant number of\n"
        "// the free stream plus the fastest wall at the body cell below MAX_COURANT.\n"
        "ddtSchemes\n{\n    default         backward;\n}\n\n"
        "gradSchemes\n{\n    default         Gauss linear;\n"
        "    grad(U)         cellLimited Gauss linear 1;\n}\n\n"
        "divSchemes\n{\n    default         none;\n"
        "    div(phi,U)      Gauss linearUpwind grad(U);\n" + turb +
        "    div((nuEff*dev2(T(grad(U))))) Gauss linear;\n}\n\n"
        "laplacianSchemes\n{\n    default         Gauss linear limited corrected 0.5;\n}\n\n"
        "interpolationSchemes\n{\n    default         linear;\n}\n\n"
        "snGradSchemes\n{\n    default         limited corrected 0.5;\n}\n\n"
        "wallDist\n{\n    method          meshWave;\n}\n" + _FOOTER
    )


def fv_solution(spec: CaseSpec) -> str:
    """``system/fvSolution``: the linear solvers, PIMPLE and the mesh-motion solve."""
    turb = ('    "(k|omega)(Final)?"\n    {\n        solver          smoothSolver;\n'
            "        smoother        symGaussSeidel;\n        tolerance       1e-8;\n"
            "        relTol          0;\n    }\n\n" if spec.turbulence != "laminar" else "")
    return (
        _header("dictionary", "fvSolution", "system") + "solvers\n{\n"
        "    p\n    {\n        solver          GAMG;\n        smoother        GaussSeidel;\n"
        "        tolerance       1e-7;\n        relTol          0.01;\n    }\n\n"
        "    pFinal\n    {\n        $p;\n        relTol          0;\n    }\n\n"
        '    "pcorr.*"\n    {\n        $p;\n        tolerance       1e-5;\n'
        "        relTol          0;\n    }\n\n"

        '    "U(Final)?"\n    {\n        solver          smoothSolver;\n'
        "        smoother        symGaussSeidel;\n        tolerance       1e-8;\n"
        "        relTol          0;\n    }\n\n" + turb +
        "    // Mesh motion.  The residual OpenFOAM normalises is dominated by the\n"
        "    // cells next to the body, where the inverse-distance diffusivity is\n"
        "    // largest: it falls below 1e-18 long before the far cells have moved\n"
        "    // (GAMG stops after 1 iteration 0.35 mm, PCG at 1e-20 1.9 mm from the\n"
        "    // solution on a 10 mm trout mesh; at 1e-24 3e-8 m).  So relTol 0 and a\n"
        "    // tolerance at the round-off floor: every step iterates (the log's\n"
        "    // 'No Iterations'; `undulate case --check` reports them).\n"
        '    "cellDisplacement.*"\n    {\n        solver          PCG;\n'
        "        preconditioner  DIC;\n        tolerance       1e-30;\n"
        "        relTol          0;\n        maxIter         1000;\n    }\n}\n\n"

        "PIMPLE\n{\n    momentumPredictor   yes;\n    correctPhi          yes;\n"
        "    moveMeshOuterCorrectors no;\n    nOuterCorrectors    1;\n"
        "    nCorrectors         2;\n    nNonOrthogonalCorrectors 1;\n"
        "    checkMeshCourantNo  yes;\n    pRefCell            0;\n"
        "    pRefValue           0;\n}\n\n"
        "relaxationFactors\n{\n    equations\n    {\n        \".*\"            1;\n    }\n}\n"
        + _FOOTER
    )
