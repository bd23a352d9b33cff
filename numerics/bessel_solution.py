r"""Stable closed-form solution of the flattened-sphere problem (paper App. C).

The problem
-----------
For ``r_out << R`` the axisymmetric displacement ``v = (d_r, d_theta)`` obeys

.. math::

    D\,L_1[v] + \Gamma v = -\frac{\lambda r}{R^2}\,e_r, \qquad v(r_\mathrm{out}) = 0,

``D = diag(1 + lam, 1)``, ``Gamma = kappa Rot(theta)``, ``L1 = d^2/dr^2 + (1/r)
d/dr - 1/r^2`` (see :mod:`oddgrowth.theory.material`).

The formulation used here
-------------------------
With ``A = D^{-1} Gamma`` the solution is ``v = [r I - r_out psi(A)] gamma``,
``Gamma gamma = -(lam/R^2) e_r``, ``psi(x) = J1(sqrt(x) r)/J1(sqrt(x) r_out)``.
Because ``psi(0) = r/r_out`` the ``1/kappa`` of ``gamma`` cancels exactly:

.. math::

    v(r) = s\, h(A)\, e_r, \qquad s = \frac{\lambda r_\mathrm{out}}{(1+\lambda)R^2}
         = \frac{(1+\nu) r_\mathrm{out}}{2R^2}, \qquad
    h(x) = \frac{\psi(x) - r/r_\mathrm{out}}{x},

and ``h`` is an entire function of ``x`` away from the resonances
``J1(sqrt(x) r_out) = 0``.  In the dimensionless variable ``X = x r_out^2``,
``H(X) = h(x)/r_out^2``, ``u = r/r_out``, the 2x2 matrix function is the
midpoint form of the divided difference over the eigenvalues ``X1, X2`` of
``A r_out^2`` (``omega_m^2 r_out^2``, ``omega_p^2 r_out^2``), mean ``m``:

.. math::

    H(\hat A)\,e_r = \alpha\, e_r + \beta\,(\hat A - m I)\,e_r,\qquad
    \alpha = \tfrac12\,[H(X_1) + H(X_2)],\quad \beta = H[X_1, X_2],

with ``(A - m I) e_r = kappa (-(1 + nu) cos(theta)/4, sin(theta))`` free of
cancellation.  ``alpha`` and ``beta`` are symmetric in ``X1, X2``, hence real
also for a complex-conjugate pair.  So

.. math::

    d_r = s\,r_\mathrm{out}^2\,[\alpha - \beta\,\hat\kappa\,(1+\nu)\cos\theta/4],
    \qquad d_\theta = s\,r_\mathrm{out}^2\,\beta\,\hat\kappa\sin\theta,
    \qquad \hat\kappa = \kappa r_\mathrm{out}^2 .

Branches (the ``regime`` reported)
----------------------------------
``"elastic"``
    ``kappa == 0``: ``d_r = (1 + nu) r (r_out^2 - r^2)/(16 R^2)``, ``d_theta = 0``.
``"series"``
    ``max |X_i| <= SERIES_RADIUS``: ``H(X) = sum_m eta_m(u) X^m`` (radius of
    convergence ``j_{1,1}^2 ~ 14.68``), and ``alpha``, ``beta`` from the power
    sums ``(X1^m + X2^m)/2`` and complete symmetric polynomials
    ``S_{m-1}(X1, X2)``, both by real three-term recurrences in the trace and
    determinant.  No division by ``kappa`` or by ``X1 - X2``: exact through
    ``kappa -> 0`` and through the double root.
``"bessel"``
    Eigenvalues well separated: ``H(X_i)`` from exponentially scaled Bessel
    ratios (``j1`` for real ``Z = sqrt(X)``, ``i1e`` for imaginary, ``jve`` for
    complex; ``H`` by its series where ``|X_i| <= SERIES_RADIUS``), then the
    divided difference ``(H1 - H2)/(X1 - X2)`` with ``X1 - X2`` taken from the
    discriminant, not by subtraction.  Real eigenvalues both outside the series
    disk (real frequencies, the paper's fits): the same algebra summed as
    ``a1 J1(z1 u) + a2 J1(z2 u) + a0 u`` per component (two ``j1`` calls per
    point, the printed formula's cost; ``_real_positive_pair``).
``"confluent"``
    ``|X1 - X2| <= CONFLUENT_RATIO * 2 sqrt|m|`` (near the double root
    ``(3 - nu)^2 cos^2 theta = 8 (1 - nu)``): ``beta = int_0^1 H'(...) dt`` by
    Gauss-Legendre quadrature on the segment between the eigenvalues, with
    ``dPsi/dZ = [u J0(Zu) - Psi J0(Z)]/J1(Z)``.

Conditioning
------------
The sensitivity of ``psi`` to a relative perturbation of ``Z = omega r_out`` is
``|Z J1'(Z)/J1(Z)|``; we report ``condition = max_i (1 + |Z_i J0(Z_i)/J1(Z_i)|)``
(1 in the series branch).  Near a resonance it is ``~ 1/|Z/j_{1,k} - 1|``;
above :data:`RESONANCE_CONDITION_LIMIT` the problem is singular to working
precision and :class:`~oddgrowth.theory.errors.ResonanceError` is raised.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ..theory import validate
from ..theory.growth import GrowthField, Sphere, SphereGrowth
from ..theory.material import Material, eigenvalues
from ..theory.scene import Scene
from .clamped import evaluate_unchecked
from .exact_source import evaluate_exact_unchecked, leading_order_error_bound
from .fields import SOURCES, WALLS, register_solver, solver_for
from .gaussian_bump import solve_gaussian_bump  # noqa: F401  (registers the bump's evaluator)
from .modal import modal_coefficients, modal_derivatives, wall_profile
from .regimes import (
    CONFLUENT_RATIO,
    RESONANCE_CONDITION_LIMIT,
    SERIES_RADIUS,
)
from .result import Solution
from .sliding import evaluate_sliding_unchecked
from .smooth_field import solve_smooth_field  # noqa: F401  (registers the general evaluator for GrowthField)

__all__ = [
    "CONFLUENT_RATIO",
    "RESONANCE_CONDITION_LIMIT",
    "SERIES_RADIUS",
    "SOURCES",
    "WALLS",
    "Solution",
    "displacement",
    "eigenvalues",
    "evaluate_unchecked",
    "modal_coefficients",
    "modal_derivatives",
    "scene_of",
    "scene_params",
    "solve",
    "solve_sphere",
    "wall_profile",
]

_PARAM_NAMES = ("kappa", "theta", "nu", "R", "r_out")
#: spectral tolerance of ``source="exact"`` without ``tol``: a few ulps above the rounding floor
DEFAULT_SPECTRAL_TOL = 1e-13
EPS = float(np.finfo(float).eps)


def scene_params(scene, **params) -> dict:
    """The keyword parameters of a scene: from ``scene=`` (a :class:`~oddgrowth.theory.scene.Scene`) or given.

    Exactly one of the two forms: ``scene`` alone, or all of ``kappa, theta, nu, R, r_out``.

    Examples
    --------
    >>> sorted(scene_params(None, kappa=0.0, theta=0.0, nu=0.1, R=2.0, r_out=1.0))
    ['R', 'kappa', 'nu', 'r_out', 'theta']
    """
    given = {k: v for k, v in params.items() if v is not None}
    if scene is not None:
        if not isinstance(scene, Scene):
            raise TypeError(f"scene={scene!r} is not a Scene")
        if given:
            raise ValueError(f"scene= and {', '.join(sorted(given))} given together; "
                             "give either a scene or the parameters")
        return scene.params()
    names = _PARAM_NAMES if "growth" not in given else ("kappa", "theta", "nu", "r_out", "growth")
    if "growth" in given and "R" in given:
        raise ValueError("R= and growth= given together; R= is the shorthand of growth=Sphere(R)")
    missing = [k for k in names if k not in given]
    if missing:
        raise TypeError(f"missing parameter(s) {', '.join(missing)} (or give scene=)")
    return {k: given[k] for k in names}


def scene_of(scene=None, **params) -> Scene:
    """The validated :class:`~oddgrowth.theory.scene.Scene` of ``scene=`` or of the keyword parameters."""
    if scene is not None and not params.get("growth"):
        scene_params(scene, **params)  # the same errors for a scene given with parameters
        return scene
    p = scene_params(scene, **params)
    if "growth" in p:
        growth = p["growth"]
        if not isinstance(growth, GrowthField):
            raise TypeError(f"growth={growth!r} is not a growth field (oddgrowth.theory.growth)")
        return Scene(Material(nu=p["nu"], kappa=p["kappa"], theta=p["theta"]), growth, r_out=p["r_out"])
    r_out = validate.positive("r_out", p["r_out"])
    R = validate.curvature_radius(p["R"], r_out)
    return Scene(Material(nu=p["nu"], kappa=p["kappa"], theta=p["theta"]), SphereGrowth(R=R, r_out=r_out))


def solve(r, *, kappa: float | None = None, theta: float | None = None, nu: float | None = None,
          R: float | None = None, r_out: float | None = None, growth: GrowthField | None = None,
          scene: Scene | None = None, wall: str = "clamped", source: str | None = None,
          tol: float | None = None) -> Solution:
    """Displacement field of the flattened-sphere growth problem, every regime (paper App. C).

    Parameters
    ----------
    r : array_like
        Radii in ``[0, r_out]`` (any shape; length unit of ``R``).
    kappa : float
        Screening strength ``>= 0`` (1/length^2).
    theta : float
        Odd phase (radians), any finite value.
    nu : float
        Poisson ratio in (-1, 1).
    R : float
        Sphere radius of the paper's growth field, ``> r_out/2``: the shorthand of ``growth=Sphere(R)``.
    r_out : float
        Disk radius ``> 0``.
    growth : GrowthField, optional
        Instead of ``R``: any growth field (:mod:`oddgrowth.theory.growth`: ``Sphere(R, amplitude)``,
        ``GaussianBump(amplitude, width)``, ``Inclusion(r_in, delta, inner)``), solved by the evaluator
        registered for it (:mod:`oddgrowth.numerics.fields`); for an inclusion ``r`` lies in ``[r_in, r_out]``.
    scene : Scene, optional
        Instead of the parameters: a :class:`~oddgrowth.theory.scene.Scene`.
    wall : {"clamped", "sliding"}
        ``"clamped"``: ``d(r_out) = 0`` (the paper).  ``"sliding"``: frictionless wall, ``d_r(r_out) = 0`` and
        zero shear traction ``d_theta' - d_theta/r = 0`` (:mod:`oddgrowth.numerics.sliding`).
    source : {"leading", "exact"}, optional
        Growth source: ``"leading"`` ``-lam r/R^2`` (paper App. C, the default without ``tol``), ``"exact"``
        ``lam phi'(r)`` of the exact flattened sphere (:mod:`oddgrowth.numerics.exact_source`).  A field without a
        closed-form leading part (``GaussianBump``) has only ``"exact"`` (also without ``source``), solved by the
        general spectral evaluator (:mod:`oddgrowth.numerics.smooth_field`); ``"leading"`` is a ``ValueError``.
    tol : float, optional
        Model only what the scene needs: without ``source``, the cheapest evaluator whose error bound against
        the exact-source model meets ``tol`` (the leading closed form when its model error
        :func:`~oddgrowth.numerics.exact_source.leading_order_error_bound` (``~0.5 (r_out/R)^2``) ``+ 64 condition eps
        <= tol``, else the exact source solved to ``tol``); with ``source="exact"``, the spectral tolerance.
        The result's ``source``, ``evaluator`` and ``error_bound`` say what was done.  For a field solved by the
        general evaluator: the error bound to reach.

    Returns
    -------
    Solution
        ``d_r``, ``d_theta`` shaped like ``r``, the branch used, the condition number and the error bound.

    Raises
    ------
    ValueError, TypeError
        An argument outside its range (the message names it).
    ResonanceError
        The boundary system is singular to working precision: no unique solution.
    SpectralResolutionError
        ``source="exact"`` (or chosen by ``tol``) beyond the spectral solver's resolution, ``Re(omega) r_out > 1100``
        (:data:`~oddgrowth.numerics.chebyshev.MAX_OMEGA_R_OUT`; ``kappa r_out^2 ~ 1.2e6`` for real frequencies), or a
        field varying faster than the spectral solver resolves (a Gaussian bump narrower than ~``r_out/150``).

    Examples
    --------
    >>> sol = solve([0.0, 37.5, 75.0], kappa=0.0, theta=0.0, nu=-0.1, R=450.0, r_out=75.0)
    >>> sol.regime, [round(float(x), 6) for x in sol.d_r]
    ('elastic', [0.0, 0.043945, 0.0])
    >>> solve([37.5], kappa=0.026, theta=0.5236, nu=0.35, R=450.0, r_out=75.0, tol=2e-2).source
    'leading'
    >>> solve([37.5], kappa=0.026, theta=0.5236, nu=0.35, R=450.0, r_out=75.0, tol=1e-6, wall="sliding").source
    'exact'
    """
    the_scene = scene_of(scene, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out, growth=growth)
    field = the_scene.growth
    r_arr = validate.radii(r, the_scene.r_out, field.inner_radius)
    if wall not in WALLS:
        raise ValueError(f"wall={wall!r} is not one of {', '.join(WALLS)}")
    if source is not None and source not in SOURCES:
        raise ValueError(f"source={source!r} is not one of {', '.join(SOURCES)}")
    if tol is not None:
        tol = validate.positive("tol", tol)
        if source == "leading":
            raise ValueError("tol= chooses the source (or sets the exact source's tolerance); with "
                             "source='leading' give no tol")
    return solver_for(field)(r_arr, the_scene.material, field, wall=wall, source=source, tol=tol)


@register_solver(Sphere)
def solve_sphere(r: np.ndarray, material: Material, field: Sphere, *, wall: str, source: str | None,
                 tol: float | None) -> Solution:
    """The flattened sphere (arguments valid, see :mod:`.fields`): the closed forms of paper App. C for the
    leading source, plus the spectral remainder for the exact one; ``Sphere(R, amplitude)`` is ``amplitude`` times
    the paper's field (both sources are linear in it)."""
    R, r_out = field.R, field.r_out
    args = (r, material.kappa, material.theta, material.nu, R, r_out)
    if source == "exact" or (source is None and tol is not None and leading_order_error_bound(R, r_out) > tol):
        sol = evaluate_exact_unchecked(*args, wall=wall, tol=DEFAULT_SPECTRAL_TOL if tol is None else tol)
        return _scaled(sol, field.amplitude)
    sol = evaluate_sliding_unchecked(*args) if wall == "sliding" else evaluate_unchecked(*args)
    if tol is not None:
        bound = leading_order_error_bound(R, r_out) + sol.error_bound
        if bound > tol:  # the numerical floor (next to a resonance) spoils the leading form: use the exact source
            return _scaled(evaluate_exact_unchecked(*args, wall=wall, tol=tol), field.amplitude)
        sol = dataclasses.replace(sol, error_bound=bound)
    return _scaled(sol, field.amplitude)


def _scaled(sol: Solution, amplitude: float) -> Solution:
    """``sol`` times ``amplitude`` (in place: the arrays are the evaluator's own; ``amplitude = 1``: unchanged)."""
    if amplitude != 1.0:
        d_r, d_theta = sol.d_r, sol.d_theta
        d_r *= amplitude
        d_theta *= amplitude
    return sol


def displacement(r, *, kappa: float | None = None, theta: float | None = None, nu: float | None = None,
                 R: float | None = None, r_out: float | None = None, growth: GrowthField | None = None,
                 scene: Scene | None = None, wall: str = "clamped", source: str | None = None,
                 tol: float | None = None):
    """``(d_r, d_theta)`` of the flattened-sphere growth problem: the stable functional API.

    Same parameters as :func:`solve` (the scene's parameters, ``R=`` or ``growth=``, or ``scene=``; ``wall``,
    ``source``, ``tol``);
    returns two float arrays shaped like ``r``.
    This signature is stable: other tools and checks rely on it.

    Examples
    --------
    >>> d_r, d_theta = displacement(37.5, kappa=0.026, theta=0.5235987755982988, nu=0.35, R=450.0, r_out=75.0)
    >>> d_r.shape, bool(d_theta < 0)
    ((), True)
    """
    sol = solve(r, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out, growth=growth, scene=scene, wall=wall,
                source=source, tol=tol)
    return sol.d_r, sol.d_theta
