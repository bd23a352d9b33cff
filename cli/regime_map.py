"""``oddgrowth regime-map``: when is the response to growth linear, probe-independent and material, and how does it
scale with N.

The experiment is the library's (:func:`oddgrowth.experiments.regime_map.regime_map`, :mod:`.studies`: its modes
and sizes, :mod:`.tables`: its criteria); this verb parses its flags into that call and prints the verdicts.

Four studies into ``OUT`` (resumable, like ``oddgrowth sweep``): the linear-response scan (the scaled sphere over
amplitudes at R/r_out = 6 and the paper's sphere over R/r_out, per pressure, seed and growth exponent), the probe
study (sphere, Gaussian bump at two widths, inflated inclusion at the linear strength found), each packing's own
moduli, and the size study (the sphere at that strength over N).  Writes ``linear.csv``, ``linear_ranges.csv``,
``probes.csv``, ``moduli.csv``, ``size.csv``, ``regime_map.json``, ``regime_map.md`` and four figures.
``--quick`` (default): N = 2000, 2 seeds, P in {2, 0.005}, sizes 500-2000 (3-4 min on 2 cores);
``--full``: N = 2000 and 15000, 3 seeds, 4 pressures, sizes 2000-60000 (hours).  ``--linear-N``, ``--seeds``,
``--pressures``, ``--amplitudes``, ``--R-ratios``, ``--growth-exponents``, ``--sizes`` and ``--size-pressures``
override a mode's lists.  Exit status 0 when every run was simulated and fitted, 1 when some failed (the tables
are made from the others), 2 bad arguments, 130/143 interrupted (the same command resumes).
"""

from __future__ import annotations

import argparse
import math
import os

from .._json import dumps as strict_dumps
from ._run_options import add_relaxer_options, add_run_options, flagged, parse_list, relaxer_options, run_options
from .sweep import before_the_sweep, in_the_sweep

#: flag -> (library argument, element type) of the size lists
LISTS = {"--linear-N": ("linear_N", int), "--seeds": ("seeds", int), "--pressures": ("pressures", float),
         "--amplitudes": ("amplitudes", float), "--R-ratios": ("R_ratios", float),
         "--growth-exponents": ("growth_exponents", float), "--sizes": ("sizes", int),
         "--size-pressures": ("size_pressures", float)}


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("regime-map", help="map the linear range, probe independence, moduli and size scaling",
                              description=__doc__.splitlines()[0])
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", dest="mode", action="store_const", const="quick",
                      help="N = 2000, 2 seeds, P in {2, 0.005}, sizes 500, 1000, 2000 (default; 3-4 min on 2 cores)")
    mode.add_argument("--full", dest="mode", action="store_const", const="full",
                      help="N = 2000 and 15000, 3 seeds, 4 pressures, sizes up to 60000 (hours)")
    p.set_defaults(mode="quick")
    add_run_options(p, workers_default="2, at most cores / --np")
    for flag, (name, _kind) in LISTS.items():
        p.add_argument(flag, dest=name, default=None,
                       help=f"override the mode's {name.replace('_', ' ')}, comma separated"
                            + (" (R-ratios may be 'none': no curvature series)" if name == "R_ratios" else ""))
    add_relaxer_options(p)
    p.add_argument("--json", action="store_true", help="print the document of regime_map.json")
    p.set_defaults(run=run, on_interrupt=before_the_sweep)


def _lists(args: argparse.Namespace) -> dict:
    out = {}
    for flag, (name, kind) in LISTS.items():
        text = getattr(args, name)
        if text is None:
            continue
        out[name] = () if name == "R_ratios" and text.strip().lower() == "none" else parse_list(flag, text, kind)
    return out


def run(args: argparse.Namespace) -> int:
    from ..experiments.regime_map import regime_map

    try:
        lists = _lists(args)
        relaxer = relaxer_options(args)
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    options = run_options(args, default_workers=None)

    def before_sweeps() -> None:
        args.on_interrupt = in_the_sweep

    try:
        done = regime_map(options.out, mode=args.mode, engine=args.engine, relaxer=relaxer, fit=options.fit,
                          before_sweeps=before_sweeps, **lists, **options.run_kwargs())
    except (ValueError, TypeError) as exc:
        raise flagged(exc) from None
    doc = done.document
    if args.json:
        print(strict_dumps(doc))
    else:
        for r in doc["linear_ranges"]:
            s = r["linear_strength"]
            print(f"linear range N={r['N']} P={r['pressure']:g} a={r['growth_exponent']:g}: "
                  + (f"strength <= {s:.3g} (growth/overlap {r['linear_growth_to_overlap']:.2g})"
                     if not math.isnan(s) else f"none down to strength {r['smallest_strength']:.3g}"))
        for c in doc["probe_consistency"]:
            if c["agree"] is not None:
                print(f"probes N={c['N']} P={c['pressure']:g} {c['parameter']}: "
                      f"{'agree' if c['agree'] else 'DIFFER'} (p = {c['p_value']:.2g})")
        for t in doc["size_trends"]:
            if not math.isnan(t["slope"]):
                print(f"size P={t['pressure']:g} {t['quantity']}: slope {t['slope']:.2f} +- {t['slope_stderr']:.2f}")
        print(f"tables and figures: {os.path.join(args.out, 'regime_map.md')}; runs: {doc['runs']['total']} "
              f"({len(doc['runs']['failed'])} failed)")
    return 0 if done.ok else 1
