"""Graphics outputs (docs/graphics.md): the cycle as one animated file.

A glTF 2.0 binary with one morph target per frame, or a USD crate with time-sampled
points and velocities, for viewers and renderers.
"""
