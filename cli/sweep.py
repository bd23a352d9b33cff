"""``oddgrowth sweep``: simulate and fit every combination of pressure, seed, R/r_out and growth exponent.

Each run is an ``oddgrowth simulate`` into ``OUT/runs/<name>.npz`` (skipped when already complete,
so a killed sweep resumes where it stopped), then ``oddgrowth fit`` and ``profile`` on it; one row
per run goes to ``OUT/sweep.csv`` and ``OUT/sweep.json``.  Progress with an ETA on stderr.
Exit status 0 when every run finished, 1 when some failed (their rows say why), 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import os

from . import parse_float

#: library field -> command-line flag, for error messages
FLAGS = {"pressures": "--pressures", "seeds": "--seeds", "R_ratios": "--R-ratios",
         "growth_exponents": "--growth-exponents", "N": "--N", "engine": "--engine", "workers": "--workers",
         "bins": "--bins", "bootstrap": "--bootstrap", "out": "--out"}


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="simulate and fit a grid of pressures x seeds x R/r_out x growth exponents",
                              description=__doc__.splitlines()[0])
    add_grid_arguments(p)
    p.add_argument("--pressures", required=True, help="target pressures, comma separated (e.g. 2,0.02,0.005)")
    p.add_argument("--seeds", required=True, help="placement seeds, comma separated (e.g. 1,2,3)")
    p.add_argument("--R-ratios", dest="R_ratios", default="6", help="R / r_out values, comma separated (default 6)")
    p.add_argument("--growth-exponents", dest="growth_exponents", default="0.5",
                   help="growth exponents a (radii times phi**a), comma separated (default 0.5)")
    p.add_argument("--N", default="2000", help="disks per packing (default 2000)")
    p.add_argument("--json", action="store_true", help="print the sweep document (spec, rows, groups) as JSON")
    p.set_defaults(run=run)


def add_grid_arguments(p) -> None:
    """Options shared with ``oddgrowth reproduce``."""
    p.add_argument("--out", required=True, help="output folder (created; reused to resume)")
    p.add_argument("--engine", default=None, choices=("numpy", "lammps"),
                   help="MD engine passed to simulate (default: simulate's own default)")
    p.add_argument("--workers", default="1", help="simulations at a time (default 1; at most the cores)")
    p.add_argument("--bins", default=None, help="radial bins of the fits (default: fit's default)")
    p.add_argument("--bootstrap", default=None, help="bootstrap replicates of the fits (default: fit's default)")
    p.add_argument("--no-share-packings", dest="share_packings", action="store_false",
                   help="simulate every run from scratch (default: runs differing only in R/r_out or growth "
                        "exponent start from one jammed packing)")
    p.add_argument("--fit-args", dest="fit_args", default="", metavar="ARGS",
                   help="extra arguments of every oddgrowth fit as one string: --fit-args=\"--null-replicates 0\"")
    p.add_argument("--refit", action="store_true", help="redo every fit (e.g. after the fitter changed)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def parse_list(flag: str, text: str, kind=float) -> tuple:
    """Comma-separated numbers of ``--flag``; one-line errors naming the flag."""
    parts = [t.strip() for t in str(text).split(",")]
    if any(not t for t in parts):
        raise ValueError(f"{flag}={text!r}: empty item; give comma-separated numbers")
    if kind is int:
        try:
            return tuple(int(t) for t in parts)
        except ValueError:
            raise ValueError(f"{flag}={text!r}: not all integers") from None
    return tuple(parse_float(flag.lstrip("-"), t) for t in parts)


def parse_int(flag: str, text) -> int | None:
    if text is None:
        return None
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{flag}={text!r} is not an integer") from None


def flagged(exc: Exception) -> Exception:
    """The library's error with its field names replaced by the command-line flags."""
    message = str(exc)
    for field_name, flag in FLAGS.items():
        if message.startswith(field_name + ":") or message.startswith(field_name + "="):
            message = flag + message[len(field_name):]
            break
    return type(exc)(message)


def progress_printer(quiet: bool):
    import sys

    def log(line: str) -> None:
        if not quiet:
            print(f"oddgrowth {line}", file=sys.stderr, flush=True)

    return log


def run(args: argparse.Namespace) -> int:
    import json
    import shlex

    from ..analysis.sweep import SweepSpec, run_sweep

    try:
        spec = SweepSpec(pressures=parse_list("--pressures", args.pressures),
                         seeds=parse_list("--seeds", args.seeds, int),
                         R_ratios=parse_list("--R-ratios", args.R_ratios),
                         growth_exponents=parse_list("--growth-exponents", args.growth_exponents),
                         N=parse_int("--N", args.N), engine=args.engine)
        workers = parse_int("--workers", args.workers)
        if workers is not None and workers > (os.cpu_count() or 1):
            raise ValueError(f"--workers={workers} exceeds the {os.cpu_count()} cores of this machine")
        result = run_sweep(spec, args.out, workers=workers, share_packings=args.share_packings,
                           bins=parse_int("--bins", args.bins), bootstrap=parse_int("--bootstrap", args.bootstrap),
                           log=progress_printer(args.quiet), refit=args.refit, fit_options=shlex.split(args.fit_args))
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    if args.json:
        print(json.dumps(result.to_dict(), allow_nan=True))
    else:
        print_table(result.rows)
        print(f"wrote {os.path.join(args.out, 'sweep.csv')} and sweep.json: {len(result.simulated)} simulated, "
              f"{len(result.skipped)} resumed, {len(result.failed)} failed")
    return 1 if result.failed else 0


def _g(x, spec=".3g") -> str:
    return "-" if x is None else format(x, spec)


def print_table(rows) -> None:
    head = (f"{'run':28s} {'P before':>9s} {'P after':>9s} {'phi':>7s} {'model':>7s} {'kappa':>9s} {'theta':>8s} "
            f"{'nu':>7s} {'nu_el':>7s} {'A_theta':>10s} {'hand':>4s}")
    print(head)
    for r in rows:
        if r["status"] != "ok":
            print(f"{r['name']:28s} failed: {r['error']}")
            continue
        print(f"{r['name']:28s} {_g(r['pressure_before']):>9s} {_g(r['pressure_after']):>9s} "
              f"{_g(r['packing_fraction_before'], '.4f'):>7s} {r['model'] or '-':>7s} {_g(r['odd_kappa']):>9s} "
              f"{_g(r['odd_theta']):>8s} {_g(r['odd_nu']):>7s} {_g(r['elastic_nu']):>7s} "
              f"{_g(r['tangential_amplitude'], '.2e'):>10s} {_g(r['handedness'], 'd'):>4s}")
