"""Growth fields: one interface (:mod:`.base`), one file per field, one registry (:data:`FIELDS`).

=========================  ==========================================================================
:class:`Sphere`            the flattened sphere of paper Eq. 4, scaled by ``amplitude`` (1: the paper's)
:class:`SphereGrowth`      ``Sphere(R, r_out=r_out)``: the paper's field on its disk (the earlier name)
:class:`GaussianBump`      an area-preserving Gaussian bump (no closed form)
:class:`Inclusion`         an inflated central inclusion: the annulus ``[r_in, r_out]``, no body force
:class:`Uniform`           ``phi = 1 + A``: no gradient, so no continuum response at all (the null probe)
=========================  ==========================================================================

A new field is one file here with one ``@register`` class (see :mod:`.base`) and its derivation.
"""

from .base import FIELDS, GrowthField, field_from_dict, field_from_json, register
from .gaussian import GaussianBump
from .inclusion import INNER_CONDITIONS, Inclusion
from .sphere import (
    Sphere,
    SphereGrowth,
    dphi_dr,
    leading_order_error_bound,
    phi_sphere,
    phi_sphere_leading,
    sphere_c,
)
from .uniform import Uniform

__all__ = [
    "FIELDS",
    "INNER_CONDITIONS",
    "GaussianBump",
    "GrowthField",
    "Inclusion",
    "Sphere",
    "SphereGrowth",
    "Uniform",
    "dphi_dr",
    "field_from_dict",
    "field_from_json",
    "leading_order_error_bound",
    "phi_sphere",
    "phi_sphere_leading",
    "register",
    "sphere_c",
]
