"""From a surface as read to one clean closed body.

The one integrity verdict and its words, the safe repairs of ``--repair``, the steps of
``undulate prepare``, and the loading of a body for a run.
"""
