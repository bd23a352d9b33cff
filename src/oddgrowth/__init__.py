"""oddgrowth: odd dipole screening with differential growth in disordered granular matter.

Public API (imported lazily, so ``import oddgrowth`` stays fast):

- :func:`displacement` ``(r, *, kappa, theta, nu, R, r_out | scene, wall, source, tol) -> (d_r, d_theta)``:
  the stable solver (clamped or sliding wall, leading-order or exact growth source);
- :func:`solve`: the same, returning a :class:`Solution` with the regime and condition number;
- :func:`paper_formula`: the paper's printed App. C formula (unstable, for comparison);
- :class:`Scene`, :class:`Material`: the validated model; growth fields :class:`Sphere` (the paper's,
  scaled; :class:`SphereGrowth` is the paper's on its disk), :class:`GaussianBump`, :class:`Inclusion`;
- :func:`phi_sphere`: the growth (area) factor; :class:`ResonanceError`;
- :func:`read_displacements`, :func:`profile_data`, :func:`fit_datasets`: data in, fit out;
  :func:`synthetic_particles`: particle data from the theory with noise.

Subpackages: ``oddgrowth.theory`` (model), ``oddgrowth.derivations`` (sympy),
``oddgrowth.numerics`` (evaluation, MD), ``oddgrowth.analysis`` (data and fits), ``oddgrowth.cli``,
``oddgrowth.paper_figs``.
"""

from __future__ import annotations

import importlib

__version__ = "0.1.0"

_EXPORTS = {
    "displacement": "oddgrowth.numerics.bessel_solution",
    "solve": "oddgrowth.numerics.bessel_solution",
    "Solution": "oddgrowth.numerics.bessel_solution",
    "paper_formula": "oddgrowth.numerics.paper_formula",
    "Scene": "oddgrowth.theory.scene",
    "Material": "oddgrowth.theory.material",
    "SphereGrowth": "oddgrowth.theory.growth",
    "Sphere": "oddgrowth.theory.growth",
    "GaussianBump": "oddgrowth.theory.growth",
    "Inclusion": "oddgrowth.theory.growth",
    "phi_sphere": "oddgrowth.theory.growth",
    "ResonanceError": "oddgrowth.theory.errors",
    "read_displacements": "oddgrowth.analysis.data.readers",
    "fit_datasets": "oddgrowth.analysis.fit.datasets",
    "profile_data": "oddgrowth.analysis.fit.datasets",
    "synthetic_particles": "oddgrowth.analysis.data.synthetic",
}

__all__ = [
    "GaussianBump",
    "Inclusion",
    "Material",
    "ResonanceError",
    "Scene",
    "Solution",
    "Sphere",
    "SphereGrowth",
    "displacement",
    "fit_datasets",
    "paper_formula",
    "phi_sphere",
    "profile_data",
    "read_displacements",
    "solve",
    "synthetic_particles",
]  # the keys of _EXPORTS (tests/test_packaging.py checks)


def __getattr__(name):
    if name in _EXPORTS:
        value = getattr(importlib.import_module(_EXPORTS[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'oddgrowth' has no attribute {name!r}")


def __dir__():
    return sorted(list(globals()) + __all__)
