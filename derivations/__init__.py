"""Symbolic derivations of the paper's analytic results (sympy), each verified.

Builders (sympy expressions and mpmath evaluators), in dependency order; each has a ``<name>_checks``
module with ``derive() -> checks.Step`` that verifies it and records the paper's errata:

* :mod:`.metric`   App. A: curvature of ``phi eta`` (Christoffel -> Riemann), constant-curvature family, area,
  ``c``, expansion
* :mod:`.energy`   App. B: energy -> Euler-Lagrange for ``d`` and ``q`` -> ``P`` in terms of ``d`` -> odd extension
* :mod:`.polar`    axisymmetric reduction to ``D L1[v] + Gamma v = lam phi' e_r``
* :mod:`.solution` App. C: eigenvalues, closed form ``s h_r(A) e_r``, comparison with the printed solution, limits
* :mod:`.sliding`  the frictionless wall: traction identities, torque balance, ``B0``, the closed form
* :mod:`.inclusion` the inflated inclusion (annulus, no body force): ``kappa = 0`` for every wall pair, the rotation
  limit, small-``kappa`` resonances, the Bessel modes and their series, the conditioning of the plain basis
* :mod:`.fields`   other growth fields: the Gaussian bump and the scaled sphere (curvature, area, source, the
  ``kappa = 0`` response of both walls)
* :mod:`.checks`   the records (checks, errata, results); :mod:`.checkout` finds the repository source tree
* :mod:`.report`   runs all (``oddgrowth derive``), errata, JSON, ``docs/ERRATA.md``
* :mod:`.codegen`  writes ``numerics/_generated.py`` (``python -m oddgrowth.derivations.codegen``)

Importing this package does not import sympy; the modules do.
"""
