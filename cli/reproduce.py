"""``oddgrowth reproduce``: the paper's experiment and analysis: sweeps, figures, a verdict on every claim.

The experiment is the library's (:func:`oddgrowth.experiments.reproduce`, :mod:`oddgrowth.experiments.reproduction`:
its modes, sizes, fit options, figures and claims); this verb parses its flags into that call and prints the
claims.

Runs four sweeps into ``OUT`` (resumable, see ``oddgrowth sweep``): a pressure series at
R/r_out = 6, a curvature series at P = 0.005, the pressure series again with growth exponent
a = 1/4 (the printed PDE grows radii by phi^(1/2), the authors' public inflation script by phi^(1/4)) and the
P = 0.005 packings grown uniformly (the chirality claim's null: no material responds to it coherently); then
writes the paper's ``fig1.png`` ... ``fig5.png``, the referee's ``fig6.png``, ``fig7.png``, ``fig9.png`` and
``fig10.png`` (nu under both exponents, the pressure change against the growth-to-overlap ratio,
``d(a = 1/2)`` against ``2 d(a = 1/4)``, the paper's curves over its scenes' data), ``claims.json`` and
``claims.md``.  ``--quick`` (the default) is
N = 2000, 3 seeds, P in {2, 0.005}, R/r_out in {4, 6, 10}; ``--full`` is the paper's size, N = 15000,
6 seeds, P in {2, 0.2, 0.02, 0.005}, R/r_out in {4, 6, 8, 10}; ``--N``, ``--seeds``, ``--pressures`` and
``--R-ratios`` override a mode's sizes (the pressures must keep the paper's scenes 2 and 0.005, the curvatures
R/r_out = 6).  The quick mode's fits calibrate their
odd-versus-even test with 39 null replicates (p resolves 0.025; see
:data:`~oddgrowth.experiments.reproduction.QUICK_NULL_REPLICATES`).
The claims are judged at a = 1/2 (simulate's default); the same rules at a = 1/4 are reported beside them.
``--engine lammps --np K`` runs every simulation in LAMMPS on K MPI ranks (``--workers`` defaults to 2,
at most cores / K).  ``--relax --drag --dt --gamma-n --f-tol --compression`` go to every simulate, as in
``oddgrowth sweep``; ``claims.json`` records the relaxer the runs used (``relaxer``).
Everything that can be checked is checked before any folder is made, as in ``oddgrowth sweep`` (every
run's simulation parameters, the fits' options, ``--out`` and the figures and claims files it will hold,
and that ``--out`` holds no finished sweep of other runs).
Exit status 0 when every run was simulated and fitted; 1 when a simulate or a fit failed (the claims are
still judged, from the other rows); 2 bad arguments; 130/143 interrupted/terminated (checkpoints kept; one line
says how far it got and that the same command resumes).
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
from .sweep import before_the_sweep, in_the_sweep

#: The paper's scenes for the help: the library's :data:`~oddgrowth.experiments.reproduction.HIGH_PRESSURE`,
#: ``LOW_PRESSURE`` and ``REFERENCE_R_RATIO``, restated so that building the parser imports no numpy (a test checks
#: they agree); the checks and the runs use the library's.
_SCENES = {"high": 2.0, "low": 0.005, "R_ratio": 6.0}


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="run the paper's experiment: sweeps, figures, claims table",
                              description=__doc__.splitlines()[0])
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", dest="mode", action="store_const", const="quick",
                      help="N = 2000, 3 seeds, P in {2, 0.005}, R/r_out in {4, 6, 10}; 24 runs from 6 jammed packings "
                           "(default; its cost, mostly the 3 compressions at P = 0.005: see docs/simulate.md, 'Cost')")
    mode.add_argument("--full", dest="mode", action="store_const", const="full",
                      help="paper size: N = 15000, 6 seeds, 4 pressures, 4 curvatures (hours)")
    p.set_defaults(mode="quick")
    add_run_options(p, workers_default="2, at most cores / --np")
    p.add_argument("--N", default=None, help="override the mode's number of disks (e.g. a tiny test run)")
    p.add_argument("--seeds", default=None, help="override the mode's seeds, comma separated")
    p.add_argument("--pressures", default=None,
                   help=f"override the mode's pressures, comma separated (they must include the paper's scenes "
                        f"{_SCENES['high']:g} and {_SCENES['low']:g}; e.g. the paper's size without its slowest "
                        "pressures)")
    p.add_argument("--R-ratios", dest="R_ratios", default=None,
                   help=f"override the mode's curvature series R/r_out, comma separated (must include "
                        f"{_SCENES['R_ratio']:g})")
    add_relaxer_options(p)
    p.add_argument("--no-figures", dest="figures", action="store_false",
                   help="judge the claims without drawing the figures (a second or two each)")
    p.add_argument("--json", action="store_true",
                   help='print {"claims": [{"id", "paper", "measured", "verdict", "evidence"}, ...], ...}')
    p.set_defaults(run=run, on_interrupt=before_the_sweep)


def run(args: argparse.Namespace) -> int:
    from ..experiments import reproduce

    try:
        N = parse_int("--N", args.N)
        seeds = parse_list("--seeds", args.seeds, int) if args.seeds is not None else None
        pressures = parse_list("--pressures", args.pressures) if args.pressures is not None else None
        R_ratios = parse_list("--R-ratios", args.R_ratios) if args.R_ratios is not None else None
        relaxer = relaxer_options(args)
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    options = run_options(args, default_workers=None)

    def before_sweeps() -> None:  # until here (arguments and folder checked) nothing was done
        args.on_interrupt = in_the_sweep

    def after_sweeps() -> None:
        args.on_interrupt = after_the_sweeps

    try:
        done = reproduce(options.out, mode=args.mode, N=N, seeds=seeds, pressures=pressures, R_ratios=R_ratios,
                         engine=args.engine, relaxer=relaxer, fit=options.fit, before_sweeps=before_sweeps,
                         after_sweeps=after_sweeps, figures=args.figures, **options.run_kwargs())
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    doc = done.claims
    if args.json:
        print(strict_dumps(doc))
    else:
        claims = doc["claims"]
        width = max(len(c["id"]) for c in claims)
        for c in claims:
            print(f"{c['id']:<{width}}  {c['verdict']:<12s}  {c['measured']}")
        figures = ", ".join(done.figures) or "none (--no-figures)"
        print(f"figures: {figures}; claims: {os.path.join(args.out, 'claims.md')}; "
              f"runs: {len(done.result.rows)} ({len(done.result.failed)} failed)")
    return 0 if done.ok else 1


def after_the_sweeps(args: argparse.Namespace) -> str:
    """The rest of the line of a reproduce interrupted after its sweeps, while the figures and claims were made
    (each written atomically: a file is whole or absent, never partial)."""
    return (f": the sweeps are complete (kept in {args.out}) but not every figure and claims file was written; "
            "rerun the same command to make them (the sweeps are not redone)")
