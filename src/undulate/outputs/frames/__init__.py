"""Frame series and the run's records (METHODS §7).

One STL or VTK PolyData file per frame of a cycle, in the input's own units, axes and
origin; the sinks that write them from the cycle runner; the run's ``metrics.csv`` and
``summary.json``.
"""
