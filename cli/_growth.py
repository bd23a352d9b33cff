"""The growth-field flags of a verb: ``--growth sphere|gaussian|inclusion`` and each field's parameters.

``--growth`` absent is the paper's sphere of ``--R`` (every earlier command unchanged).  Each parameter flag applies
to the fields named in :data:`APPLIES_TO`; a flag given for another field is an error naming both, so that a typo
never passes silently.  The field is built from :mod:`oddgrowth.theory.growth` (its own checks name the parameter,
which the command line turns into the flag).
"""

from __future__ import annotations

from . import parse_float

__all__ = ["APPLIES_TO", "GROWTH_CHOICES", "add_growth_arguments", "growth_from_args", "growth_given"]

GROWTH_CHOICES = ("sphere", "gaussian", "inclusion")
#: parameter flag -> the fields it belongs to (``--R`` is the sphere's radius; the other fields have none)
APPLIES_TO = {
    "R": ("sphere",),
    "amplitude": ("sphere", "gaussian"),
    "width": ("gaussian",),
    "r_in": ("inclusion",),
    "delta": ("inclusion",),
    "inner": ("inclusion",),
}
_FLAGS = {"R": "--R", "amplitude": "--amplitude", "width": "--width", "r_in": "--r-in", "delta": "--delta",
          "inner": "--inner"}


def add_growth_arguments(p) -> None:
    """``--growth``, ``--amplitude``, ``--width``, ``--r-in``, ``--delta``, ``--inner`` (``--R`` is the verb's own)."""
    g = p.add_argument_group("growth field (default: the paper's sphere of --R)")
    g.add_argument("--growth", choices=GROWTH_CHOICES, default=None,
                   help="sphere: phi = 1 + amplitude (phi_sphere(R) - 1) (--R, --amplitude, default 1: the paper's); "
                   "gaussian: area-preserving bump 1 + A [exp(-r^2/(2 w^2)) - g0] (--amplitude, --width); "
                   "inclusion: the annulus r_in <= r <= r_out, d_r(r_in) = delta (--r-in, --delta, --inner)")
    g.add_argument("--amplitude", type=str, default=None,
                   help="sphere: E of 1 + E (phi_sphere - 1) (default 1); gaussian: A (required); non-zero, phi > 0")
    g.add_argument("--width", type=str, default=None, help="gaussian: width w > 0 (length)")
    g.add_argument("--r-in", dest="r_in", type=str, default=None, help="inclusion: radius 0 < r_in < r_out")
    g.add_argument("--delta", type=str, default=None, help="inclusion: d_r at r_in, non-zero, > -r_in (length)")
    g.add_argument("--inner", choices=("clamped", "sliding"), default=None,
                   help="inclusion: at r_in d_theta = 0 (clamped, default) or zero shear strain (sliding)")


def growth_given(args) -> bool:
    """Whether any growth flag but ``--R`` was given (the output then records the field)."""
    return args.growth is not None or any(getattr(args, name) is not None for name in APPLIES_TO if name != "R")


def growth_from_args(args):
    """The unplaced growth field of the flags (``ValueError`` naming the flag for a parameter of another field, a
    missing one, or a bad value)."""
    from ..theory.growth import GaussianBump, Inclusion, Sphere

    name = args.growth or "sphere"
    for param, fields in APPLIES_TO.items():
        if getattr(args, param) is not None and name not in fields:
            raise ValueError(f"{_FLAGS[param]} applies to --growth {' or '.join(fields)}, not --growth {name}")

    def value(param, required=True, positive=False):
        text = getattr(args, param)
        if text is None:
            if required:
                raise ValueError(f"--growth {name} needs {_FLAGS[param]}")
            return None
        return parse_float(_FLAGS[param].lstrip("-"), text, positive=positive)

    if name == "sphere":
        amplitude = value("amplitude", required=False)
        return Sphere(value("R"), amplitude=1.0 if amplitude is None else amplitude)
    if name == "gaussian":
        return GaussianBump(value("amplitude"), value("width"))
    return Inclusion(value("r_in"), value("delta"), inner=args.inner or "clamped")
