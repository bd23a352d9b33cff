"""Experiments built on the library: sweeps of the growth experiment and the verdicts on the paper's claims.

- :mod:`.sweeps`: every combination of pressure, seed, growth field and exponent simulated, fitted and
  tabulated (resumable, parallel).
- :mod:`.claims`: three-valued verdicts on the paper's claims from a sweep's rows (:mod:`.claims.rules`).
"""
