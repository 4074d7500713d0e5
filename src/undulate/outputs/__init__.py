"""The outputs stage: every file a run, a case or a fit writes, by concern.

``folder.py`` is the rule for every folder undulate writes; above it, in the order a
run's data flow out, ``frames/`` (one mesh a frame and the run's records), ``cfd/``
(OpenFOAM boundary data, flow cases and their results) and ``graphics/`` (one animated
glTF or USD file of a cycle), and at the top ``figures/``, the only place that draws.
"""
