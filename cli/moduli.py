"""``oddgrowth moduli``: bulk and shear moduli and the 2D Poisson ratio of a relaxed packing (issue 31).

The library is :mod:`oddgrowth.numerics.md.moduli` (the method, the container and the errors are explained
there and in docs/simulate.md); this verb reads the packing from the NPZ ``oddgrowth simulate`` writes, calls it
and prints a table or one JSON object (docs/formats.md).
"""

from __future__ import annotations

import math

from .._json import dumps as strict_dumps
from . import parse_float, parse_int

#: ``--state`` -> (positions key, radii key, file pressure key) of the output NPZ.
STATES = {"before": ("positions_before", "radii_before", "pressure_before"),
          "after": ("positions_after", "radii_after", "pressure_after")}
METHODS = ("hessian", "finite-strain")
#: The library's defaults (:mod:`oddgrowth.numerics.md.moduli`: ``DEFAULT_SECTORS``, ``DEFAULT_ANNULI``,
#: ``CLAMP_DEPTH``, ``EXCLUDE_DEPTH``, ``MIN_CONTACTS``), repeated here because ``oddgrowth --help`` must not
#: import numpy (tests/test_packaging.py); tests/test_moduli.py checks that they are equal.
HELP_DEFAULTS = {"sectors": 8, "annuli": 4, "clamp_depth": 1.0, "exclude_depth": 3.0, "min_contacts": 2}


def add_parser(subparsers):
    p = subparsers.add_parser(
        "moduli", help="bulk and shear moduli B, G and nu = (B - G)/(B + G) of a relaxed packing",
        description="Linear response of the packing in an NPZ of `oddgrowth simulate`: Born term minus the "
                    "non-affine relaxation through the contact Hessian (or finite strains relaxed to f_tol), "
                    "the layer at the wall clamped to the strain, the stress measured in the interior, errors "
                    "over angular sectors.")
    p.add_argument("npz", help="NPZ written by oddgrowth simulate (positions_*, radii_*, r_out; Kn if not 2000)")
    p.add_argument("--state", choices=tuple(STATES), default="before",
                   help="the relaxed packing before growth or the grown one")
    p.add_argument("--method", choices=METHODS, default="hessian",
                   help="hessian (Born minus non-affine, one sparse solve) or finite-strain (strains +-1e-6 "
                        "relaxed by Newton's method: the independent check, a few times slower)")
    p.add_argument("--sectors", type=str, default=str(HELP_DEFAULTS["sectors"]),
                   help="angular sectors of the measured disk whose spread gives the errors (2 ... 64)")
    p.add_argument("--annuli", type=str, default=str(HELP_DEFAULTS["annuli"]),
                   help="equal-area annuli of the measured disk reported as a profile (1 ... 64)")
    p.add_argument("--clamp-depth", dest="clamp_depth", type=str, default=str(HELP_DEFAULTS["clamp_depth"]),
                   help="grains within this many mean diameters of the wall follow the strain (clamped)")
    p.add_argument("--exclude-depth", dest="exclude_depth", type=str, default=str(HELP_DEFAULTS["exclude_depth"]),
                   help="the stress is measured beyond this many mean diameters from the wall (>= --clamp-depth)")
    p.add_argument("--min-contacts", dest="min_contacts", type=str, default=str(HELP_DEFAULTS["min_contacts"]),
                   help="free grains with fewer contacts are removed as rattlers, repeatedly (0 ... 6; 3 is the "
                        "usual d + 1, which also cuts straight chains: docs/moduli.md; hessian method only)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.set_defaults(run=run)
    return p


def read_packing(path, state: str):
    """``(positions [n, 2] about the centre, radii [n], r_out, Kn, file pressure or NaN, data)`` of ``state``."""
    import numpy as np

    from ..analysis.data.readers import read_npz
    from ..numerics.md.hertz import KN_PAPER

    data = read_npz(path)
    _positions_key, radii_key, pressure_key = STATES[state]
    if radii_key not in data.meta:
        raise ValueError(f"{data.source}: --state {state} needs the key {radii_key} (the grain radii), which the "
                         "file does not hold")
    if data.r_out is None:
        raise ValueError(f"{data.source}: the file has no r_out (the container radius); moduli need it")
    positions = data.positions_before if state == "before" else data.positions_after
    center = np.zeros(2) if data.center is None else data.center
    kn = data.meta.get("Kn", KN_PAPER)
    if not isinstance(kn, (int, float)) or isinstance(kn, bool) or not math.isfinite(kn) or kn <= 0:
        raise ValueError(f"{data.source}: Kn={kn!r} must be a number > 0")
    pressure = data.meta.get(pressure_key, math.nan)
    pressure = float(pressure) if isinstance(pressure, (int, float)) and not isinstance(pressure, bool) else math.nan
    radii = np.asarray(data.meta[radii_key], dtype=float)
    return positions - center, radii, float(data.r_out), float(kn), pressure, data


def run(args) -> int:
    from ..numerics.md import moduli as md_moduli

    sectors = parse_int("sectors", args.sectors, minimum=md_moduli.MIN_SECTORS, maximum=md_moduli.MAX_SECTORS)
    annuli = parse_int("annuli", args.annuli, minimum=1, maximum=md_moduli.MAX_ANNULI)
    clamp_depth = parse_float("clamp-depth", args.clamp_depth, positive=True)
    exclude_depth = parse_float("exclude-depth", args.exclude_depth, positive=True)
    min_contacts = parse_int("min-contacts", args.min_contacts, minimum=0, maximum=md_moduli.MAX_MIN_CONTACTS)
    if exclude_depth < clamp_depth:
        raise ValueError(f"--exclude-depth={exclude_depth:g} must be >= --clamp-depth={clamp_depth:g} (the "
                         "measured disk must not reach into the clamped layer)")
    positions, radii, r_out, kn, file_pressure, data = read_packing(args.npz, args.state)
    options = {"kn": kn, "clamp_depth": clamp_depth, "exclude_depth": exclude_depth, "sectors": sectors,
               "annuli": annuli}
    if args.method == "hessian":
        result = md_moduli.moduli(positions, radii, r_out, min_contacts=min_contacts, **options)
    else:
        result = md_moduli.finite_strain_moduli(positions, radii, r_out, **options)
    doc = result.to_dict()
    doc.update({"source": data.source, "state": args.state, "Kn": kn, "r_out": r_out,
                "pressure_file": file_pressure if math.isfinite(file_pressure) else None})
    if args.json:
        print(strict_dumps(doc))
        return 0
    print(f"# {data.source}, state {args.state}: {result.n_grains} grains, {result.n_clamped} clamped at the wall "
          f"(r > {result.clamp_radius:.4g}), {result.n_rattlers} rattlers removed, {result.n_measured} measured "
          f"(r < {result.measure_radius:.4g}); method {result.method}" +
          (f"; {result.negative_modes} negative Hessian modes" if result.negative_modes > 0 else ""))
    print(f"# pressure {result.pressure:.6g} (measured disk)" +
          (f", {file_pressure:.6g} (file)" if math.isfinite(file_pressure) else "") +
          f"; errors: standard error over {sectors} sectors")
    print(f"B   {result.B:.6g} +- {result.B_err:.2g}   (affine {result.B_affine:.6g})")
    print(f"G   {result.G:.6g} +- {result.G_err:.2g}   (affine {result.G_affine:.6g}; pure shear "
          f"{result.G_pure_shear:.6g}, simple shear {result.G_simple_shear:.6g})")
    print(f"nu  {result.nu:.6g} +- {result.nu_err:.2g}")
    for line in result.warnings:
        print(f"warning: {line}")
    print("# annuli: r_inner r_outer B G nu")
    ann = result.annuli
    for k in range(len(ann["B"])):
        print(f"{ann['r_inner'][k]:8.4g} {ann['r_outer'][k]:8.4g} {ann['B'][k]:10.5g} {ann['G'][k]:10.5g} "
              f"{ann['nu'][k]:8.4g}")
    return 0
