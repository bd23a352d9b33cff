"""Data in, fit out: readers of displacement files, angle-averaged profiles, the fitter, ensembles.

Builds on :mod:`oddgrowth.numerics` (the solver); used by the command line and the figures.
"""
