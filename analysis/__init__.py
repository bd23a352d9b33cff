"""Data in, fit out: builds on :mod:`oddgrowth.numerics` (the solver); used by the experiments, the command
line and the figures.

- :mod:`.data`: particle displacement data (:mod:`.data.readers` for every file format,
  :mod:`.data.displacement`), angle-averaged profiles (:mod:`.data.profiles`), synthetic data from the theory.
- :mod:`.fit`: the fit of the theory to profiles (forward model, global search, the three nested models,
  every growth field, the chirality and handedness tests, the brute-force oracle) and the whole path from
  particle data to a fit (:mod:`.fit.datasets`).
- :mod:`.defaults`: the defaults the command line shows (importable without numpy).
"""
