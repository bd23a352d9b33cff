"""The growth-field options: ``--growth NAME`` and the fields' parameters, for ``simulate``, ``fit`` and ``profile``.

``--growth`` names a registered field (:data:`oddgrowth.theory.growth.FIELDS`: ``sphere``, ``gaussian``,
``inclusion``, ``uniform``); each parameter of a field has one flag (:data:`PARAMETER_FLAGS`: ``--amplitude``,
``--width``, ``--r-in``, ``--delta``, ``--inner``; the sphere's ``R`` is ``--R``, and ``--R-ratio`` in simulate). No
default is restated here: a parameter not given takes the field's own default (the sphere's amplitude: the paper's
field), and one without a default must be given. :func:`growth_options` reads them back as a document ``{"name": ...,
parameter: value}`` (only what was given), checked as far as it can be before any file is read; errors name the flags.
A new field with a new parameter adds its flag here (tests/test_cli_growth.py checks that every parameter of every
registered field has one).
"""

from __future__ import annotations

import argparse

from . import parse_float

#: parameter -> (flag, help); the flags of :func:`add_growth_arguments`.
PARAMETER_FLAGS = {
    "amplitude": ("--amplitude", "the field's amplitude: the sphere's scale E (phi = 1 + E (phi_sphere - 1); default: "
                                 "the field's own, the paper's E), the Gaussian bump's A (required with "
                                 "--growth gaussian) or the uniform growth's A (phi = 1 + A; required with --growth "
                                 "uniform)"),
    "width": ("--width", "width w of the Gaussian bump exp(-r^2 / (2 w^2)) (length; required with --growth gaussian)"),
    "r_in": ("--r-in", "radius of the inclusion (length; required with --growth inclusion): the disks whose centres "
                       "lie within it"),
    "delta": ("--delta", "radial displacement of the inclusion's edge (length; required with --growth inclusion): "
                         "its disks' radii grow by the factor 1 + delta/r_in (at --growth-exponent 0.5)"),
    "inner": ("--inner", "tangential condition of the model at the inclusion's edge: clamped (d_theta = 0) or "
                         "sliding (no shear strain); default: the field's own"),
}
#: parameters whose flag takes text, not a number
TEXT_PARAMETERS = ("inner",)
#: The sphere's radius: set by --R (and, in simulate, --R-ratio), not by a flag of this module.
SPHERE_RADIUS = "R"
#: ``--inner`` in simulate: the grains decide the inclusion's edge; the condition is the fit's model.
INNER_IN_SIMULATE = ("--inner: the tangential condition at the inclusion's edge is a choice of the model that fit "
                     "and profile take (--inner there); in the MD frictionless grains decide it, so simulate has "
                     "no --inner")


def add_growth_arguments(p: argparse.ArgumentParser, *, inner: bool = True) -> None:
    """Add ``--growth`` and one flag per field parameter; ``inner=False``: ``--inner`` is refused (simulate)."""
    p.add_argument("--growth", default=None, metavar="NAME",
                   help="growth field: sphere (the paper's flattened sphere, optionally scaled by --amplitude), "
                        "gaussian (an area-preserving Gaussian bump: --amplitude, --width), inclusion (an "
                        "inflated central inclusion: --r-in, --delta) or uniform (phi = 1 + --amplitude: no "
                        "continuum response, the null probe; profile only, fit refuses it); default: sphere")
    for name, (flag, text) in PARAMETER_FLAGS.items():
        if name == "inner" and not inner:
            p.add_argument(flag, dest=name, default=None, help=argparse.SUPPRESS)
        else:
            p.add_argument(flag, dest=name, default=None, metavar="A" if name == "amplitude" else None, help=text)


def given_parameters(args: argparse.Namespace) -> dict:
    """The field parameters given on the command line: ``{parameter: value}`` (numbers parsed and finite)."""
    out = {}
    for name, (flag, _text) in PARAMETER_FLAGS.items():
        text = getattr(args, name, None)
        if text is None:
            continue
        out[name] = str(text) if name in TEXT_PARAMETERS else parse_float(flag[2:], str(text))
    return out


def growth_options(args: argparse.Namespace, *, simulate: bool = False, complete: bool | None = None) -> dict | None:
    """The growth document of ``args``: ``{"name": ..., parameter: value}`` with what was given, None for nothing.

    Checked here (``ValueError`` naming the flag): ``--growth`` a registered field; every parameter given one of
    the named field's (of the file's field, in fit and profile, when ``--growth`` is not given: checked when the
    file is read); in simulate (``simulate=True``), ``--inner`` refused, the field ``--growth`` names (default
    sphere) complete (every parameter without a default given, the sphere's ``R`` aside: ``--R``/``--R-ratio``)
    and built once, so that its own checks (e.g. ``--amplitude=0`` refused) run before any work.  ``complete``
    (default: ``simulate``) asks for the complete field without simulate's refusal of ``--inner`` (solve).
    """
    from dataclasses import MISSING, fields

    from ..theory.growth import FIELDS, Sphere, field_from_dict

    complete = simulate if complete is None else complete
    if simulate and getattr(args, "inner", None) is not None:
        raise ValueError(INNER_IN_SIMULATE)
    name = args.growth
    params = given_parameters(args)
    if name is None and not params:
        return None
    if name is not None and name not in FIELDS:
        raise ValueError(f"--growth={name!r} is not one of {', '.join(sorted(FIELDS))}")
    if name is None and not complete:  # parameters of the file's field: checked against it once it is read
        return params
    field_name = name or Sphere.name
    cls = FIELDS[field_name]
    own = [f for f in fields(cls) if f.name not in ("r_out", SPHERE_RADIUS)]
    for key in params:
        if key not in {f.name for f in own}:
            flags = ", ".join(PARAMETER_FLAGS[f.name][0] for f in own) or "none"
            raise ValueError(f"{PARAMETER_FLAGS[key][0]}: the {field_name} field has no {key} (its flags: {flags})")
    doc = {"name": field_name, **params} if name is not None or complete else {**params}
    required = [f.name for f in own if f.default is MISSING and f.default_factory is MISSING]
    missing = [PARAMETER_FLAGS[k][0] for k in required if k not in params]
    if complete and missing:
        raise ValueError(f"{', '.join(missing)} {'is' if len(missing) == 1 else 'are'} required with --growth "
                         f"{field_name}")
    if not missing:  # complete: the field's own checks of its parameters, now (a stand-in sphere radius)
        has_radius = SPHERE_RADIUS in {f.name for f in fields(cls)}
        field_from_dict({"name": field_name, **params, **({SPHERE_RADIUS: 1.0} if has_radius else {})})
    return doc


def check_sphere_radius_flags(args: argparse.Namespace, doc: dict | None) -> None:
    """Simulate: ``--R`` and ``--R-ratio`` only with a field that has a sphere radius (``ValueError`` naming them)."""
    from dataclasses import fields

    from ..theory.growth import FIELDS, Sphere

    name = (doc or {}).get("name") or Sphere.name
    if SPHERE_RADIUS in {f.name for f in fields(FIELDS[name])}:
        return
    for flag, value in (("--R", args.R), ("--R-ratio", args.R_ratio)):
        if value is not None:
            raise ValueError(f"{flag}={value!r}: the {name} field has no sphere radius (--R and --R-ratio give the "
                             "sphere's)")


def growth_given(args: argparse.Namespace) -> bool:
    """Whether a growth flag was given (``--R`` aside): solve's output then records the field."""
    return args.growth is not None or bool(given_parameters(args))


def growth_from_args(args: argparse.Namespace):
    """Solve: the (unplaced) field of the flags, ``--growth`` defaulting to the sphere, whose radius is ``--R``;
    ``ValueError`` naming the flag."""
    from dataclasses import fields

    from ..theory.growth import FIELDS, Sphere, field_from_dict

    doc = growth_options(args, complete=True)
    if doc is None:  # no growth flag: the paper's sphere of --R
        doc = {"name": Sphere.name}
    name = doc["name"]
    if SPHERE_RADIUS in {f.name for f in fields(FIELDS[name])}:
        if args.R is None:
            raise ValueError(f"--growth {name} needs --R (the sphere radius, > r_out/2)")
        doc = {**doc, SPHERE_RADIUS: parse_float("R", str(args.R))}
    elif args.R is not None:
        raise ValueError(f"--R={args.R!r}: the {name} field has no sphere radius (--R gives the sphere's)")
    return field_from_dict(doc)
