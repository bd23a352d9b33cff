r"""The Gaussian bump's evaluator: its elastic closed form at ``kappa = 0``, the general spectral method otherwise.

:class:`~oddgrowth.theory.growth.GaussianBump` has no closed form for ``kappa > 0``; those scenes are solved by
:func:`~.smooth_field.solve_smooth_field` from ``dphi_dr`` alone.  At ``kappa = 0`` the response is the generated
closed form of :mod:`oddgrowth.derivations.fields` (``numerics/_generated.py``):

* both walls: ``d_r = (1 + nu) A r/4 [E1(r^2/(2w^2)) - E1(r_out^2/(2w^2))]``, ``E1(s) = (1 - e^{-s})/s``;
* clamped: ``d_theta = 0``; sliding: ``d_theta = B0 r``, the rotation of the limit ``kappa -> 0+``,
  ``B0 = -(1 + nu) A tan(theta)/2 (1 - E1(x)(1 + x/2))/x``, ``x = r_out^2/(2w^2)`` (at ``kappa = 0`` itself the
  rotation is undetermined; the closed forms of the sphere return the same limit).

Conditioning as for the sphere's elastic branch: 1 (clamped), ``1 + |tan(theta)|`` (sliding: ``B0 ~ tan(theta)``);
error bound :data:`~.result.ROUNDING_FACTOR` ``x condition x eps`` (the series of the generated helpers keep every
width, ``r_out/100`` to ``10^8 r_out``, within it of the 30-digit values: ``tests/test_gaussian_bump.py``).
"""

from __future__ import annotations

import math

import numpy as np

from ..theory.errors import ResonanceError
from ..theory.growth import GaussianBump
from ..theory.material import Material, eigenvalues
from . import _generated as gen
from .fields import register_solver
from .regimes import RESONANCE_CONDITION_LIMIT
from .result import ROUNDING_FACTOR, Solution
from .smooth_field import solve_smooth_field

__all__ = ["solve_gaussian_bump"]

EPS = float(np.finfo(float).eps)


@register_solver(GaussianBump)
def solve_gaussian_bump(r: np.ndarray, material: Material, field: GaussianBump, *, wall: str, source: str | None,
                        tol: float | None) -> Solution:
    """The bump (arguments valid, see :mod:`.fields`): closed form at ``kappa = 0``, else the general evaluator.

    Examples
    --------
    >>> bump = GaussianBump(0.01, 20.0, r_out=75.0)
    >>> sol = solve_gaussian_bump(np.array([0.0, 75.0]), Material(nu=0.3), bump, wall="clamped", source=None,
    ...                           tol=None)
    >>> sol.regime, sol.evaluator, sol.d_r.tolist()
    ('elastic', 'closed form', [0.0, 0.0])
    """
    if material.kappa != 0.0 or source == "leading":  # (the general evaluator refuses the leading source)
        return solve_smooth_field(r, material, field, wall=wall, source=source, tol=tol)
    nu, theta = material.nu, material.theta
    A, w, r_out = field.amplitude, field.width, float(field._placed())
    d_r = np.asarray(gen.gaussian_elastic_displacement(r, nu, A, w, r_out), dtype=float) + 0.0
    if wall == "clamped":
        d_theta, condition = np.zeros_like(r), 1.0
    else:
        condition = 1.0 + abs(math.tan(theta))  # B0 ~ tan(theta): its sensitivity to theta
        if not condition <= RESONANCE_CONDITION_LIMIT:  # theta = pi/2 to working precision: no finite rotation
            raise ResonanceError(
                f"the sliding wall's rigid rotation at kappa=0 is unbounded at theta={theta!r} (B0 ~ tan(theta), "
                f"condition {condition:.3g} > {RESONANCE_CONDITION_LIMIT:.0e}) for the growth field "
                f"{field.describe()}", mode="sliding", omega=complex(math.nan), condition=condition)
        d_theta = float(gen.gaussian_sliding_rotation_limit(theta, nu, A, w, r_out)) * r + 0.0
    return Solution(r, d_r, np.asarray(d_theta, dtype=float), "elastic", condition,
                    eigenvalues(material.kappa, theta, nu), wall, "exact", "closed form",
                    ROUNDING_FACTOR * condition * EPS)
