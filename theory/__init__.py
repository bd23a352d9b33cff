"""The model: validated, immutable descriptions of a material, a growth field and a scene."""

from .errors import ResonanceError
from .growth import (
    FIELDS,
    GaussianBump,
    GrowthField,
    Inclusion,
    Sphere,
    SphereGrowth,
    dphi_dr,
    phi_sphere,
    phi_sphere_leading,
    sphere_c,
)
from .material import Material, rotation

__all__ = [
    "FIELDS",
    "GaussianBump",
    "GrowthField",
    "Inclusion",
    "Material",
    "ResonanceError",
    "Sphere",
    "SphereGrowth",
    "dphi_dr",
    "phi_sphere",
    "phi_sphere_leading",
    "rotation",
    "sphere_c",
]

from .scene import Scene

__all__ += ["Scene"]
