"""The self-intersection detector: the face pairs libigl's ``find_self_intersections`` reports.

A plan prepared once per mesh orders the faces for a broad phase that each frame refits;
certificates settle most pairs at once, and an exact decision evaluates the rest in
floating point with a bound on its rounding, handing libigl the few the bound cannot decide.
"""
