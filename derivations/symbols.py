"""The symbols every derivation shares, named as in the paper.

``results`` in ``oddgrowth derive --json`` are ``sympy.srepr`` strings built
from exactly these symbols (names and assumptions), so that a reader can
``sympy.sympify``/``eval`` them back.

* ``kappa``  screening strength (1/length^2), positive
* ``theta``  odd phase theta_k (radians), real
* ``nu``     2D Poisson ratio, real, in (-1, 1)
* ``R``      radius of curvature of the growth metric (length), positive
* ``r_out``  disk radius (length), positive
* ``r``      distance from the centre (length), positive
* ``Y``      2D Young modulus, positive;  ``kappa_p`` dipole-screening constant of App. B, positive
* ``r_in``   radius of an inflated inclusion (length), positive;  ``delta`` its edge's radial displacement (length)
* ``A``, ``w``  amplitude (real) and width (length, positive) of the Gaussian bump; ``E`` amplitude of the scaled
  sphere (real): the growth fields of :mod:`.fields`
"""

from __future__ import annotations

import sympy as sp

kappa = sp.Symbol("kappa", positive=True)
theta = sp.Symbol("theta", real=True)
nu = sp.Symbol("nu", real=True)
R = sp.Symbol("R", positive=True)
r_out = sp.Symbol("r_out", positive=True)
r = sp.Symbol("r", positive=True)
Y = sp.Symbol("Y", positive=True)
kappa_p = sp.Symbol("kappa_p", positive=True)
r_in = sp.Symbol("r_in", positive=True)
delta = sp.Symbol("delta", real=True)
A_amp = sp.Symbol("A", real=True)
width = sp.Symbol("w", positive=True)
E_amp = sp.Symbol("E", real=True)

#: ``lam = (1 + nu)/(1 - nu)``, the coefficient of ``grad div d`` (paper Eq. 3).
lam_of_nu = (1 + nu) / (1 - nu)

__all__ = [
    "A_amp", "E_amp", "R", "Y", "delta", "kappa", "kappa_p", "lam_of_nu", "nu", "r", "r_in", "r_out", "theta", "width",
]
