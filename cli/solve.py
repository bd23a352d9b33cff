"""``oddgrowth solve``: the displacement field of one scene, as a table or JSON."""

from __future__ import annotations

import json
import sys

from . import parse_float, parse_int
from ._growth import add_growth_arguments, growth_from_args, growth_given

#: Most radii one `solve` evaluates.  The library evaluates in blocks (``numerics/blocks.py``) and the output is
#: written in blocks of :data:`WRITE_BLOCK` rows, so memory is the radii and the two displacement arrays (24 bytes
#: per radius) plus one block's work: measured peak RSS 284-295 MB at 1e7 radii, table or ``--json``, in the
#: real-pair, complex-pair and series branches (``python benchmarks/bench_solve_memory.py``, ``BENCHMARKS.md``;
#: before the blocks 2.6 GB with ``--json``, 4.0-4.6 GB in the series branch).  Beyond it, call the library in
#: chunks.
MAX_RADII = 10_000_000
#: rows formatted per write: about 0.5 MB of text at a time, whatever the number of radii
WRITE_BLOCK = 8192


def _radii(text):
    parts = [p.strip() for p in text.split(",")]
    if not parts or any(p == "" for p in parts):
        raise ValueError(f"--r={text!r} is not a comma-separated list of numbers")
    return [parse_float("r", p) for p in parts]


def add_parser(subparsers):
    p = subparsers.add_parser(
        "solve",
        help="displacement field of the growth problem (paper App. C; other growth fields with --growth)",
        description="Solve Lap d + lam grad(div d - phi) + kappa Rot(theta) d = 0 on a disk with a clamped "
        "(d(r_out) = 0) or sliding (d_r = 0, zero shear traction) wall, leading-order or exact growth source; "
        "the growth field is the paper's sphere of --R, or --growth sphere|gaussian|inclusion.",
    )
    p.add_argument("--kappa", type=str, required=True, help="screening strength >= 0 (1/length^2)")
    p.add_argument("--theta", type=str, required=True, help="odd phase (radians)")
    p.add_argument("--nu", type=str, required=True, help="Poisson ratio in (-1, 1)")
    p.add_argument("--R", type=str, default=None,
                   help="sphere radius of the growth field, > r_out/2 (required for the sphere, the default field)")
    p.add_argument("--r-out", type=str, required=True, dest="r_out", help="disk radius > 0")
    p.add_argument("--r", type=str, default=None, help="comma-separated radii in [0, r_out]")
    p.add_argument("--n", type=str, default="50",
                   help=f"number of evenly spaced radii when --r is absent, 2 ... {MAX_RADII:.0e} (default 50)")
    p.add_argument("--wall", choices=("clamped", "sliding"), default="clamped",
                   help="clamped: d(r_out) = 0 (the paper, default); sliding: frictionless, d_r(r_out) = 0 and "
                   "d_theta' - d_theta/r = 0")
    p.add_argument("--source", choices=("leading", "exact"), default=None,
                   help="growth source: leading -lam r/R^2 (paper App. C, default for the sphere) or exact lam "
                   "phi'(r) (the only one of a Gaussian bump)")
    p.add_argument("--tol", type=str, default=None,
                   help="model only what the scene needs: the cheapest evaluator whose error bound against the "
                   "exact source meets TOL (with --source exact: its tolerance)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_growth_arguments(p)
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    from ..numerics.bessel_solution import solve
    from ..theory.scene import Scene

    params = {name: parse_float(flag, getattr(args, name)) for name, flag in
              (("kappa", "kappa"), ("theta", "theta"), ("nu", "nu"), ("r_out", "r-out"))}
    if not growth_given(args):  # the paper's sphere, as before the growth flags
        if args.R is None:
            raise ValueError("--R is required (the sphere radius of the paper's growth field), or give --growth")
        scene = Scene.from_params(**params, R=parse_float("R", args.R))
        growth = None
    else:
        field = growth_from_args(args)
        scene = Scene.from_params(**params, growth=field)
        growth = scene.growth
    if args.r is not None:
        r = _radii(args.r)
    else:
        r = scene.grid(parse_int("n", args.n, minimum=2, maximum=MAX_RADII))
    tol = None if args.tol is None else parse_float("tol", args.tol, positive=True)
    if tol is not None and args.source == "leading":
        raise ValueError("--tol chooses the source: give --source exact or no --source")
    sol = solve(r, scene=scene, wall=args.wall, source=args.source, tol=tol)
    (write_json if args.json else write_table)(sol, _params(scene), sys.stdout, growth)
    return 0


def _params(scene) -> dict:
    """The scene's numbers as today's ``params``: ``kappa, theta, nu, R, r_out`` (``R`` for a sphere only)."""
    m = scene.material
    params = dict(kappa=m.kappa, theta=m.theta, nu=m.nu, R=getattr(scene.growth, "R", None), r_out=scene.r_out)
    if params["R"] is None:
        del params["R"]
    return params


def _blocks(values):
    """``values`` (1-D) as lists of Python floats, :data:`WRITE_BLOCK` at a time."""
    for start in range(0, len(values), WRITE_BLOCK):
        yield values[start:start + WRITE_BLOCK].tolist()


def write_json(sol, params: dict, out, growth=None) -> None:
    """One JSON object (``r``, ``d_r``, ``d_theta``, then the description), written in blocks of rows.

    Byte for byte what ``json.dumps`` of the whole object prints (its default separators, the same float
    repr), without the object's lists of Python floats and the one big string (2.7 GB at 1e7 radii).  ``growth``: the
    field given by the growth flags, recorded as ``"growth": {"name": ..., parameters}`` after ``params`` (absent for
    the paper's sphere of ``--R``: the output of earlier versions).
    """
    head = {"regime": sol.regime, "condition": float(sol.condition), "params": params}
    if growth is not None:
        head["growth"] = growth.to_dict()
    description = json.dumps({
        **head,
        "wall": sol.wall,
        "source": sol.source,
        "evaluator": sol.evaluator,
        "error_bound": float(sol.error_bound),
    })
    out.write("{")
    for name, values in (("r", sol.r), ("d_r", sol.d_r), ("d_theta", sol.d_theta)):
        out.write(f"{json.dumps(name)}: [")
        for i, block in enumerate(_blocks(values.reshape(-1))):
            out.write((", " if i else "") + json.dumps(block)[1:-1])
        out.write("], ")
    out.write(description[1:] + "\n")


def write_table(sol, params: dict, out, growth=None) -> None:
    """The human table: three comment lines describing the solution, a header, one row per radius (``growth``: the
    field of the growth flags, named in the first line instead of ``R=``)."""
    p = params
    if growth is None:
        field = f"R={p['R']!r}"
    else:
        field = "growth=" + growth.name + "(" + ", ".join(f"{k}={v!r}" for k, v in growth.params().items()) + ")"
    out.write(f"# kappa={p['kappa']!r} /length^2 (kappa r_out^2 = {p['kappa'] * p['r_out'] ** 2:.6g})  "
              f"theta={p['theta']!r} rad  nu={p['nu']!r}  {field}  r_out={p['r_out']!r}  "
              "(lengths in the input's units)\n")
    out.write(f"# wall={sol.wall} source={sol.source} evaluator={sol.evaluator} "
              f"error_bound={sol.error_bound:.2g} (relative to max|d|)\n")
    out.write(f"# regime={sol.regime} condition={sol.condition:.3g} (float64 error floor = condition x 2.2e-16)\n")
    out.write(f"{'r [length]':>14s} {'d_r [length]':>24s} {'d_theta [length]':>24s}\n")
    for rows in zip(_blocks(sol.r.reshape(-1)), _blocks(sol.d_r.reshape(-1)), _blocks(sol.d_theta.reshape(-1))):
        out.write("".join(f"{r_i:14.8g} {a:24.16e} {b:24.16e}\n" for r_i, a, b in zip(*rows)))
