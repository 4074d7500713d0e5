"""Figures: every picture undulate draws, and only here.

A run's error curves, motion sheets, close-ups and animation; comparisons, benchmarks,
fits, landmarks and forces: drawn from the data the stages below return, on
matplotlib's Agg canvas, never through pyplot.
"""
