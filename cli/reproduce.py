"""``oddgrowth reproduce``: the paper's experiment and analysis: sweeps, Figs. 1-5, a verdict on every claim.

Runs three sweeps into ``OUT`` (resumable, see ``oddgrowth sweep``): a pressure series at
R/r_out = 6, a curvature series at P = 0.005 and the pressure series again with growth exponent
a = 1/4 (the paper leaves open whether radii grow by phi^(1/2) or phi^(1/4)); then writes
``fig1.png`` ... ``fig5.png``, ``claims.json`` and ``claims.md``.  ``--quick`` (the default) is
N = 2000, 3 seeds, P in {2, 0.005}, R/r_out in {4, 6, 10}; ``--full`` is the paper's size, N = 15000,
6 seeds, P in {2, 0.2, 0.02, 0.005}, R/r_out in {4, 6, 8, 10}; ``--N``, ``--seeds``, ``--pressures`` and
``--R-ratios`` override a mode's sizes (the pressures must keep the paper's scenes 2 and 0.005, the curvatures
R/r_out = 6).  The quick mode's fits calibrate their
odd-versus-even test with 39 null replicates (p resolves 0.025; see :data:`QUICK_NULL_REPLICATES`).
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

from .._json import dump as strict_dump
from .._json import dumps as strict_dumps
from .._json import nan_for_null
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

#: Null replicates calibrating the fits' odd-versus-even test in the quick mode.  A Monte Carlo p-value
#: ``(1 + k)/(1 + B)`` is valid for any ``B``; ``B`` sets its floor, here ``1/40 = 0.025``, half the test's
#: level 0.05, so the test can still reject (``B = 19`` could not: its floor is 0.05).  The full mode keeps
#: fit's default (99: floor 0.01).  The test decides only a row's preferred ``model``, no claim's verdict
#: (those use the fitted parameters, the model-free handedness and the ensemble sign-flip test).
QUICK_NULL_REPLICATES = 39
#: The experiment's sizes.  Both modes contain the paper's two representative pressures and R/r_out = 6.  The full
#: mode's 6 seeds are the fewest with which the chirality test can reject at 5 % (its smallest p is 2^(1 - n):
#: 0.0625 for 5 seeds, 0.031 for 6; :mod:`oddgrowth.analysis.fit.handedness`); the quick mode's 3 can only refute.
MODES = {
    "quick": {"N": 2000, "seeds": (1, 2, 3), "pressures": (2.0, 0.005), "R_ratios": (4.0, 6.0, 10.0)},
    "full": {"N": 15000, "seeds": (1, 2, 3, 4, 5, 6), "pressures": (2.0, 0.2, 0.02, 0.005),
             "R_ratios": (4.0, 6.0, 8.0, 10.0)},
}
#: Extra arguments of every fit of a mode, before the user's ``--fit-args`` (which win: argparse keeps the
#: last value of an option).
MODE_FIT_ARGS: dict[str, tuple[str, ...]] = {"quick": ("--null-replicates", str(QUICK_NULL_REPLICATES)),
                                             "full": ()}
#: The paper's representative scenes: P = 2 (quasi-elastic) and P = 0.005 (odd), R_curv/r_out = 450/75.
HIGH_PRESSURE, LOW_PRESSURE, REFERENCE_R_RATIO = 2.0, 0.005, 6.0
#: Growth exponent of the claims (phi is an area factor: radii by phi^(1/2)) and the alternative reading.
MAIN_GROWTH_EXPONENT, OTHER_GROWTH_EXPONENTS = 0.5, (0.25,)
#: The files ``reproduce`` writes at the top of its folder after the sweeps (checked before them).
FIGURE_FILES = ("fig1.png", "fig2.png", "fig3.png", "fig4.png", "fig5.png")
CLAIMS_FILES = ("claims.json", "claims.md")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("reproduce", help="run the paper's experiment: sweeps, Figs. 1-5, claims table",
                              description=__doc__.splitlines()[0])
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", dest="mode", action="store_const", const="quick",
                      help="N = 2000, 3 seeds, P in {2, 0.005}, R/r_out in {4, 6, 10}; 18 runs from 6 jammed packings "
                           "(default; its cost, mostly the 3 compressions at P = 0.005: see docs/simulate.md, 'Cost')")
    mode.add_argument("--full", dest="mode", action="store_const", const="full",
                      help="paper size: N = 15000, 6 seeds, 4 pressures, 4 curvatures (hours)")
    p.set_defaults(mode="quick")
    add_run_options(p, workers_default="2, at most cores / --np")
    p.add_argument("--N", default=None, help="override the mode's number of disks (e.g. a tiny test run)")
    p.add_argument("--seeds", default=None, help="override the mode's seeds, comma separated")
    p.add_argument("--pressures", default=None,
                   help=f"override the mode's pressures, comma separated (they must include the paper's scenes "
                        f"{HIGH_PRESSURE:g} and {LOW_PRESSURE:g}; e.g. the paper's size without its slowest "
                        "pressures)")
    p.add_argument("--R-ratios", dest="R_ratios", default=None,
                   help=f"override the mode's curvature series R/r_out, comma separated (must include "
                        f"{REFERENCE_R_RATIO:g})")
    add_relaxer_options(p)
    p.add_argument("--json", action="store_true",
                   help='print {"claims": [{"id", "paper", "measured", "verdict", "evidence"}, ...], ...}')
    p.set_defaults(run=run, on_interrupt=before_the_sweep)


def experiment(mode: str, *, N: int | None = None, seeds: tuple | None = None, engine: str | None = None,
               pressures: tuple | None = None, R_ratios: tuple | None = None, relaxer: dict | None = None):
    """The three :class:`~oddgrowth.experiments.sweeps.SweepSpec` of a mode (pressure, curvature, growth exponent).

    ``N``, ``seeds``, ``pressures`` and ``R_ratios`` override the mode's; the pressures must contain the
    paper's two scenes and the curvatures its R/r_out (Figs. 2-5 and the claims are about them).  ``relaxer``:
    simulate's relaxer options of every run (:data:`~oddgrowth.experiments.sweeps.spec.RELAXER_FIELDS`; none: its
    defaults).

    >>> [spec.pressures for spec in experiment("full", pressures=(2.0, 0.005))]
    [(2.0, 0.005), (0.005,), (2.0, 0.005)]
    >>> experiment("full", pressures=(0.2, 0.005))
    Traceback (most recent call last):
    ...
    ValueError: --pressures=0.2,0.005 must include 2 and 0.005 (the paper's two scenes)
    """
    from ..experiments.sweeps import SweepSpec

    cfg = dict(MODES[mode])
    if N is not None:
        cfg["N"] = N
    if seeds is not None:
        cfg["seeds"] = seeds
    if pressures is not None:
        if not {HIGH_PRESSURE, LOW_PRESSURE} <= set(pressures):
            raise ValueError(f"--pressures={','.join(f'{x:g}' for x in pressures)} must include {HIGH_PRESSURE:g} "
                             f"and {LOW_PRESSURE:g} (the paper's two scenes)")
        cfg["pressures"] = pressures
    if R_ratios is not None:
        if REFERENCE_R_RATIO not in R_ratios:
            raise ValueError(f"--R-ratios={','.join(f'{x:g}' for x in R_ratios)} must include "
                             f"{REFERENCE_R_RATIO:g} (the paper's R/r_out)")
        cfg["R_ratios"] = R_ratios
    common = {"seeds": cfg["seeds"], "N": cfg["N"], "engine": engine, **(relaxer or {})}
    return [SweepSpec(pressures=cfg["pressures"], R_ratios=(REFERENCE_R_RATIO,),
                      growth_exponents=(MAIN_GROWTH_EXPONENT,), **common),
            SweepSpec(pressures=(LOW_PRESSURE,), R_ratios=cfg["R_ratios"], growth_exponents=(MAIN_GROWTH_EXPONENT,),
                      **common),
            SweepSpec(pressures=cfg["pressures"], R_ratios=(REFERENCE_R_RATIO,),
                      growth_exponents=OTHER_GROWTH_EXPONENTS, **common)]


def fit_arguments(mode: str, user: tuple[str, ...] = ()) -> tuple[str, ...]:
    """Extra arguments of every ``oddgrowth fit`` of ``mode``: the mode's, then the user's (which win).

    >>> fit_arguments("quick", ("--refits", "0"))
    ('--null-replicates', '39', '--refits', '0')
    """
    return (*MODE_FIT_ARGS[mode], *user)


def _profile_entry(row: dict, out: str, label: str) -> dict | None:
    import json

    try:
        with open(os.path.join(out, row["profile_file"]), encoding="utf-8") as fh:
            doc = json.load(fh)
        if not (isinstance(doc, dict) and doc.get("ok")):
            return None
        s = doc["document"]["samples"][0]
        # null (a non-finite number of the strict document) back to NaN, as the figures drew it before
        entry = {"label": label, **{k: nan_for_null(s[k]) for k in ("r", "d_r", "sigma_r", "d_theta",
                                                                               "sigma_theta")}}
    except (OSError, ValueError, KeyError, IndexError, TypeError):  # no usable profile: the figure leaves it out
        return None
    if row.get("odd_kappa") is not None:
        entry["model"] = {"kappa": row["odd_kappa"], "theta": row["odd_theta"], "nu": row["odd_nu"], "R": row["R"],
                          "r_out": row["r_out"]}
    entry["elastic_nu"] = row.get("elastic_nu")
    return entry


def figure_inputs(rows: list[dict], out: str, seeds: tuple) -> dict:
    """What Figs. 2-5 draw, chosen from the sweep's rows (one representative seed for profiles)."""
    from ..experiments.claims import QUANTITIES, group_intervals, select

    a = MAIN_GROWTH_EXPONENT

    def representative(**where):
        for seed in seeds:
            found = select(rows, seed=seed, growth_exponent=a, **where)
            if found:
                return found[0]
        return None

    def entries(rows_, label):
        return [e for e in (_profile_entry(r, out, label(r)) for r in rows_ if r) if e]

    by_pressure = [representative(pressure=p, R_ratio=REFERENCE_R_RATIO)
                   for p in sorted({float(r["pressure"]) for r in rows}, reverse=True)]
    by_curvature = [representative(pressure=LOW_PRESSURE, R_ratio=q)
                    for q in sorted({float(r["R_ratio"]) for r in rows})]
    fig2 = entries([representative(pressure=p, R_ratio=REFERENCE_R_RATIO) for p in (HIGH_PRESSURE, LOW_PRESSURE)],
                   lambda r: f"P = {r['pressure']:g}, R/r_out = {r['R_ratio']:g}, seed {r['seed']}")
    fig3_p = entries(by_pressure, lambda r: f"P = {r['pressure']:g}")
    fig3_c = entries(by_curvature, lambda r: f"R/r_out = {r['R_ratio']:g}")

    def series(by, x_of, **where):
        groups = group_intervals(rows, by, QUANTITIES, growth_exponent=a, **where)
        out_ = []
        for g in groups:
            members = [r for r in rows if r.get("name") in g["runs"]]
            g = {**g, "x": x_of(g, members),
                 "points": {q: [fn(r) for r in members] for q, fn in QUANTITIES.items()}}
            out_.append(g)
        return out_

    fig4 = series("R_ratio", lambda g, m: g["R_ratio"] * sum(r["r_out"] for r in m) / len(m), pressure=LOW_PRESSURE)
    fig5 = series("pressure", lambda g, m: g["pressure"], R_ratio=REFERENCE_R_RATIO)
    return {"fig2": fig2, "fig3": (fig3_p, fig3_c), "fig4": fig4, "fig5": fig5}


def write_figures(out: str, inputs: dict, R_ratios) -> list[str]:
    from ..paper_figs import fig1, fig2, fig3, fig4, fig5

    path = [os.path.join(out, name) for name in FIGURE_FILES]
    return [fig1.plot(path[0], R_ratios=R_ratios),
            fig2.plot(path[1], inputs["fig2"]),
            fig3.plot(path[2], *inputs["fig3"]),
            fig4.plot(path[3], inputs["fig4"], pressure=LOW_PRESSURE),
            fig5.plot(path[4], inputs["fig5"], R_ratio=REFERENCE_R_RATIO)]


def claims_markdown(doc: dict) -> str:
    """The claims table (and the alternative growth exponent's verdicts) as Markdown."""
    lines = [f"Growth exponent a = {doc['growth_exponent']:g}", "",
             "| claim | paper | measured (mean [95 % interval]) | verdict | evidence |", "|---|---|---|---|---|"]
    for c in doc["claims"]:
        cells = [c["id"], c["paper"], c["measured"], f"**{c['verdict']}**", c["evidence"]]
        lines.append("| " + " | ".join(x.replace("|", "/") for x in cells) + " |")
    for other in doc.get("other_growth_exponents", []):
        lines += ["", f"Growth exponent a = {other['growth_exponent']:g} (same rules)", "",
                  "| claim | measured | verdict |", "|---|---|---|"]
        for c in other["claims"]:
            lines.append(f"| {c['id']} | {c['measured'].replace('|', '/')} | **{c['verdict']}** |")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:

    from .._files import atomic_write
    from ..experiments.claims import evaluate_claims
    from ..experiments.sweeps import run_sweep

    try:
        N = parse_int("--N", args.N)
        seeds = parse_list("--seeds", args.seeds, int) if args.seeds is not None else None
        pressures = parse_list("--pressures", args.pressures) if args.pressures is not None else None
        R_ratios = parse_list("--R-ratios", args.R_ratios) if args.R_ratios is not None else None
        specs = experiment(args.mode, N=N, seeds=seeds, engine=args.engine, pressures=pressures, R_ratios=R_ratios,
                           relaxer=relaxer_options(args))
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    options = run_options(args, default_workers=None)
    kwargs = options.sweep_kwargs()
    kwargs["fit_options"] = fit_arguments(args.mode, kwargs["fit_options"])
    check_outputs(options.out)
    args.on_interrupt = in_the_sweep
    try:
        result = run_sweep(specs, options.out, **kwargs)
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    args.on_interrupt = after_the_sweeps
    rows = result.rows
    kw = {"high_pressure": HIGH_PRESSURE, "low_pressure": LOW_PRESSURE, "R_ratio": REFERENCE_R_RATIO}
    claims = evaluate_claims(rows, result.groups, growth_exponent=MAIN_GROWTH_EXPONENT, **kw)
    doc = {"claims": [c.to_dict() for c in claims], "growth_exponent": MAIN_GROWTH_EXPONENT, "mode": args.mode,
           "N": specs[0].N, "seeds": list(specs[0].seeds), "pressures": list(specs[0].pressures),
           "R_ratios": list(specs[1].R_ratios), "out": args.out,
           "engine": args.engine or "", "mpi_ranks": options.mpi_ranks, "relaxer": relaxer_record(specs[0]),
           "other_growth_exponents": [{"growth_exponent": a,
                                       "claims": [c.to_dict() for c in evaluate_claims(rows, result.groups,
                                                                                       growth_exponent=a, **kw)]}
                                      for a in OTHER_GROWTH_EXPONENTS],
           "runs": {"total": len(rows), "simulated": len(result.simulated), "resumed": len(result.skipped),
                    "failed": result.failed, "failed_groups": result.failed_groups}}
    figures = write_figures(args.out, figure_inputs(rows, args.out, specs[0].seeds), specs[1].R_ratios)
    doc["figures"] = figures
    with atomic_write(os.path.join(args.out, CLAIMS_FILES[0]), "w") as fh:
        strict_dump(doc, fh, indent=1)
        fh.write("\n")
    with atomic_write(os.path.join(args.out, CLAIMS_FILES[1]), "w") as fh:
        fh.write(claims_markdown(doc))
    if args.json:
        print(strict_dumps(doc))
    else:
        width = max(len(c.id) for c in claims)
        for c in claims:
            print(f"{c.id:<{width}}  {c.verdict:<12s}  {c.measured}")
        print(f"figures: {', '.join(figures)}; claims: {os.path.join(args.out, 'claims.md')}; "
              f"runs: {len(rows)} ({len(result.failed)} failed)")
    return 0 if result.ok else 1


def relaxer_record(spec) -> dict:
    """The relaxer every run of ``spec`` simulated with, each option's value as simulate used it (given, or its
    default for the engine), for ``claims.json``.

    >>> from oddgrowth.experiments.sweeps import SweepSpec
    >>> relaxer_record(SweepSpec(pressures=(2,), seeds=(1,), N=100, relax="damped", drag=0))["drag"]
    0.0
    """
    from ..experiments.sweeps.spec import RELAXER_FIELDS

    params = spec.runs()[0].simulation_parameters()
    return {name: getattr(params, name) for name in RELAXER_FIELDS}


def after_the_sweeps(args: argparse.Namespace) -> str:
    """The rest of the line of a reproduce interrupted after its sweeps, while the figures and claims were made
    (each written atomically: a file is whole or absent, never partial)."""
    return (f": the sweeps are complete (kept in {args.out}) but not every figure and claims file was written; "
            "rerun the same command to make them (the sweeps are not redone)")


def check_outputs(out: str) -> None:
    """Refuse, before the sweeps, a folder whose figure or claims files could not be written afterwards."""
    from .._files import check_output_target

    if out and os.path.isdir(out):
        for name in (*FIGURE_FILES, *CLAIMS_FILES):
            check_output_target(os.path.join(out, name), what="--out")
