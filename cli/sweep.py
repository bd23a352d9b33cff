"""``oddgrowth sweep``: simulate and fit every combination of pressure, seed, growth field and growth exponent.

Growth fields: ``--growth sphere,gaussian,inclusion`` (default sphere), each over the lists of its own
parameters: the sphere over ``--R-ratios`` and ``--amplitudes`` (default: the paper's field), the Gaussian bump
over ``--amplitudes`` and ``--widths``, the inclusion over ``--r-ins`` and ``--deltas``; e.g. ``--growth
sphere,gaussian --amplitudes 0.25,0.5,1 --widths 15,30`` is three spheres and six bumps per pressure, seed and
growth exponent, all grown from one jammed packing per pressure and seed.

Each run is an ``oddgrowth simulate`` into ``OUT/runs/<name>.npz`` (skipped when already complete,
so a killed sweep resumes where it stopped), then ``oddgrowth fit`` and ``profile`` on it; one row
per run goes to ``OUT/sweep.csv`` and ``OUT/sweep.json``.  Progress with an ETA on stderr.
``--engine lammps --np K`` runs each simulation on K MPI ranks (``--workers x --np`` at most the cores);
each row records the engine and MPI ranks of its run.  ``--relax --drag --dt --gamma-n --f-tol --compression``
go to every simulate (``--relax damped --drag 0``: the paper's own dynamics); values other than simulate's
defaults name the runs (``..._s1_damped_dt0.005``) and are recorded in ``sweep.json``'s spec.
Everything that can be checked is checked before any folder is made (one line, exit status 2): every
run's simulation parameters (simulate's own limits), ``--bins``/``--bootstrap``/``--fit-args`` (fit's own
parser and limits), ``--out`` (a folder that can hold the sweep: its ``runs``/``fits``/``logs`` folders,
writable), and that ``--out`` holds no finished sweep of other runs: a folder holds one sweep; a different
grid there is refused (give another ``--out``), never merged into its table or written over it.  The same
spec again resumes it.
Exit status 0 when every run was simulated and fitted (and every ensemble fitted); 1 when a simulate or a
fit failed (its row is ``failed`` and says why; the summary counts it); 2 bad arguments; 130 interrupted
(Ctrl-C) and 143 terminated (SIGTERM): the running simulations are stopped keeping their checkpoints (the fits
that finished are kept, the raw output of a stopped one removed, and the folder's lock released), one line says
so, and the same command resumes.
"""

from __future__ import annotations

import argparse
import os

from .._json import dumps as strict_dumps
from ._run_options import (
    add_relaxer_options,
    add_run_options,
    flagged,
    parse_int,
    parse_list,
    relaxer_options,
    run_options,
)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("sweep", help="simulate and fit a grid of pressures x seeds x growth fields x growth "
                                            "exponents",
                              description=__doc__.splitlines()[0])
    add_run_options(p)
    p.add_argument("--pressures", required=True, help="target pressures, comma separated (e.g. 2,0.02,0.005)")
    p.add_argument("--seeds", required=True, help="placement seeds, comma separated (e.g. 1,2,3)")
    p.add_argument("--R-ratios", dest="R_ratios", default="6", help="R / r_out values, comma separated (default 6)")
    p.add_argument("--growth-exponents", dest="growth_exponents", default="0.5",
                   help="growth exponents a (radii times phi**a), comma separated (default 0.5)")
    p.add_argument("--growth", dest="growths", default=None, metavar="NAMES",
                   help="growth fields, comma separated: sphere, gaussian, inclusion, uniform (default: sphere, "
                        "the paper's)")
    p.add_argument("--amplitudes", default=None,
                   help="amplitudes of the fields that have one (the sphere's scale E: default the paper's field; "
                        "the Gaussian bump's A: required with gaussian), comma separated")
    p.add_argument("--widths", default=None, help="widths of the Gaussian bump (length), comma separated")
    p.add_argument("--r-ins", dest="r_ins", default=None, help="radii of the inclusion (length), comma separated")
    p.add_argument("--deltas", default=None,
                   help="radial displacements of the inclusion's edge (length), comma separated")
    p.add_argument("--N", default="2000", help="disks per packing (default 2000)")
    add_relaxer_options(p)
    p.add_argument("--json", action="store_true", help="print the sweep document (spec, rows, groups) as JSON")
    p.set_defaults(run=run, on_interrupt=before_the_sweep)


def build_spec(args: argparse.Namespace):
    """The :class:`~oddgrowth.experiments.sweeps.SweepSpec` of the command line; errors name the flags."""
    from ..experiments.sweeps import SweepSpec

    growth = {}  # given only: the spec's defaults otherwise
    if args.growths is not None:
        names = tuple(t.strip() for t in str(args.growths).split(","))
        if any(not t for t in names):
            raise ValueError(f"--growth={args.growths!r}: empty item; give comma-separated field names")
        growth["growths"] = names
    for name, flag in (("amplitudes", "--amplitudes"), ("widths", "--widths"), ("r_ins", "--r-ins"),
                       ("deltas", "--deltas")):
        if getattr(args, name) is not None:
            growth[name] = parse_list(flag, getattr(args, name))
    try:
        relaxer = relaxer_options(args)
        return SweepSpec(pressures=parse_list("--pressures", args.pressures),
                         seeds=parse_list("--seeds", args.seeds, int),
                         R_ratios=parse_list("--R-ratios", args.R_ratios),
                         growth_exponents=parse_list("--growth-exponents", args.growth_exponents),
                         N=parse_int("--N", args.N), engine=args.engine, **growth, **relaxer)
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None


def run(args: argparse.Namespace) -> int:

    from ..experiments import sweep

    spec = build_spec(args)
    options = run_options(args, default_workers=1)
    args.on_interrupt = in_the_sweep
    try:
        result = sweep(spec, options.out, **options.sweep_kwargs())
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    args.on_interrupt = after_the_sweep
    if args.json:
        print(strict_dumps(result.to_dict()))
    else:
        print_table(result.rows)
        print(f"wrote {os.path.join(args.out, 'sweep.csv')} and sweep.json: {result.summary()}")
    return 0 if result.ok else 1


# The rest of the line of an interrupted (Ctrl-C) or terminated (SIGTERM) sweep, by how far it got
# (oddgrowth.cli._interrupted); `reproduce` uses them too.

def before_the_sweep(args: argparse.Namespace) -> str:
    """Interrupted before the sweep started (its arguments checked, the library imported): nothing done.

    >>> before_the_sweep(argparse.Namespace(out="out"))
    ': before the sweep started, nothing was simulated or fitted; rerun the same command to run it'
    """
    return ": before the sweep started, nothing was simulated or fitted; rerun the same command to run it"


def in_the_sweep(args: argparse.Namespace) -> str:
    """Interrupted in the sweep: its children stopped, the finished runs and fits and the checkpoints kept.

    >>> in_the_sweep(argparse.Namespace(out="out"))
    ': the running simulations and fits were stopped, checkpoints kept in out/runs; rerun the same command to resume'
    """
    return (f": the running simulations and fits were stopped, checkpoints kept in {os.path.join(args.out, 'runs')}; "
            "rerun the same command to resume")


def after_the_sweep(args: argparse.Namespace) -> str:
    """Interrupted while the finished sweep's table was printed: nothing is left to do but print it."""
    return (f": the sweep is complete ({os.path.join(args.out, 'sweep.csv')} written); rerun the same command to "
            "print its table (nothing is redone)")


def _g(x, spec=".3g") -> str:
    return "-" if x is None else format(x, spec)


def preferred_parameters(row) -> tuple:
    """``(kappa_e, theta, nu)`` of the row's preferred model (``model``): elastic ``(0, None, nu)``, even ``(kappa_e,
    0 or pi, nu)``, odd ``(kappa cos theta, theta, nu)``; all None without a fit.

    >>> preferred_parameters({"model": "elastic", "elastic_nu": 0.3})
    (0.0, None, 0.3)
    """
    import math

    model = row.get("model")
    if model == "elastic":
        return 0.0, None, row.get("elastic_nu")
    if model == "even":
        ke = row.get("even_kappa_e")
        return ke, (None if ke is None else (math.pi if ke < 0 else 0.0)), row.get("even_nu")
    if model == "odd":
        kappa, theta = row.get("odd_kappa"), row.get("odd_theta")
        ke = None if kappa is None or theta is None else kappa * math.cos(theta)
        return ke, theta, row.get("odd_nu")
    return None, None, None


def print_table(rows) -> None:
    print("# kappa_e = kappa cos theta (signed, 1/length^2 in the run's length unit), theta in rad and nu of the "
          "preferred model (elastic: kappa = 0); nu_el: the elastic model's nu; A_theta: tangential amplitude "
          "(length); hand: handedness; dropped: fraction of the grains in the fitted range no bin uses")
    head = (f"{'run':28s} {'P before':>9s} {'P after':>9s} {'phi':>7s} {'model':>7s} {'kappa_e':>9s} {'theta':>8s} "
            f"{'nu':>7s} {'nu_el':>7s} {'A_theta':>10s} {'hand':>4s} {'dropped':>7s}")
    print(head)
    for r in rows:
        if r["status"] != "ok":
            print(f"{r['name']:28s} failed: {r['error']}")
            continue
        ke, theta, nu = preferred_parameters(r)
        dropped = r.get("dropped_fraction")
        print(f"{r['name']:28s} {_g(r['pressure_before']):>9s} {_g(r['pressure_after']):>9s} "
              f"{_g(r['packing_fraction_before'], '.4f'):>7s} {r['model'] or '-':>7s} {_g(ke):>9s} "
              f"{_g(theta):>8s} {_g(nu):>7s} {_g(r['elastic_nu']):>7s} "
              f"{_g(r['tangential_amplitude'], '.2e'):>10s} {_g(r['handedness'], 'd'):>4s} "
              f"{'-' if dropped is None else format(dropped, '.0%'):>7s}")
