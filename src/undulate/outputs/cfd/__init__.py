"""Flow-solver outputs (METHODS §5): OpenFOAM boundary data and moving-mesh cases.

The boundary data of a moving patch, complete cases around a swimming body (layout,
dictionaries, run scripts, the ramp into the cycle, pre-flight checks) and the forces
read back from a run.
"""
