"""Which evaluator solves which growth field: one registry, keyed by the field's class.

The solvers never test a field's name.  :func:`solve` of :mod:`.bessel_solution` validates the scene and asks
:func:`solver_for` for the evaluator of its growth field: the one registered for the field's class or its
nearest base class (``SphereGrowth`` is a ``Sphere``), else, for a field with a body force
(``GrowthField.has_source``), the general spectral evaluator registered for :class:`GrowthField` itself, which
needs nothing but the field's ``dphi_dr``.  So a new smooth field needs no numerics at all; a field with a
closed form (or a scene of its own, like the inclusion's annulus) registers its evaluator here with
:func:`register_solver`.

An evaluator is ``evaluate(r, material, field, *, wall, source, tol) -> Solution`` with every argument valid:
``r`` a float array in ``[field.inner_radius, field.r_out]``, ``field`` placed on its disk, ``wall`` one of
:data:`WALLS`, ``source`` ``None`` or one of :data:`SOURCES`, ``tol`` ``None`` or ``> 0``.
"""

from __future__ import annotations

from collections.abc import Callable

from ..theory.growth import GrowthField

__all__ = ["SOLVERS", "SOURCES", "WALLS", "register_solver", "solver_for"]

WALLS = ("clamped", "sliding")
SOURCES = ("leading", "exact")
#: field class -> evaluator (see the module docstring)
SOLVERS: dict[type, Callable] = {}


def register_solver(field_class: type) -> Callable[[Callable], Callable]:
    """Decorator: ``evaluate`` solves the scenes whose growth is a ``field_class`` (or a subclass)."""

    def decorate(evaluate: Callable) -> Callable:
        SOLVERS[field_class] = evaluate
        return evaluate

    return decorate


def solver_for(field: GrowthField) -> Callable:
    """The evaluator of ``field`` (see the module docstring); ``TypeError`` when none is registered."""
    for cls in type(field).__mro__:
        if cls is GrowthField and not field.has_source:
            break  # a scene without a body force needs an evaluator of its own
        if cls in SOLVERS:
            return SOLVERS[cls]
    raise TypeError(f"no evaluator is registered for the growth field {field.describe()} "
                    f"({type(field).__name__}); see oddgrowth.numerics.fields")
