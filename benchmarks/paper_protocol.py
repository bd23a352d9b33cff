"""The paper's whole protocol against ours, packing by packing: does growth keep the packing jammed, and its pressure?

Three protocols per (pressure, growth exponent, seed), each with the paper's force law (Hertz, Kn = 2000,
gamma_n = 100, f_tol = 1e-6) and field (the flattened sphere, R / r_out = 6):

- ``barostat + newton``: our ensembles' protocol (the barostat jams, energy minimisation relaxes after growth);
- ``barostat + damped``: the same jammed packing, grown and relaxed by damped dynamics without drag (App. D's
  relaxer, only the relaxer changed; ``benchmarks/bench_damped_step.py`` makes these runs);
- ``damped search + damped``: App. D's protocol as a whole: the container set in steps (the root search on the
  packing fraction) with a damped relaxation (drag 0) after each, then growth and a damped relaxation
  (``oddgrowth sweep --relax damped --drag 0 --compression search``).

Per run: the pressure before and after growth, whether the packing kept its contacts (``unjammed``: the pressure
after growth below what f_tol resolves, :func:`oddgrowth.numerics.md.output.unjammed`), the mean contact number
before and after, the fraction of contacts changed, the relaxation's steps, and the fit without null replicates
(elastic nu; the tangential magnitude test's p-value).

How the runs of docs/paper_protocol were made (N = 2000; ``RM`` a regime-map folder of newton-relaxed runs,
``oddgrowth regime-map`` at N = 2000, whose runs ``N2000_P{P}_Rr6_a{a}_s{s}.npz`` are the paper's scene)::

    python benchmarks/bench_damped_step.py RM/runs/N2000_P2_Rr6_a{0.5,0.25}_s{1,2,3}.npz --dts 0.01 --work W
    python benchmarks/bench_damped_step.py RM/runs/N2000_P0.005_Rr6_a{0.5,0.25}_s{1,2,3}.npz --dts 0.05 --work W
    oddgrowth sweep --out S --N 2000 --pressures 2,0.005 --seeds 1,2,3 --growth-exponents 0.5,0.25 \\
        --relax damped --drag 0 --compression search --workers 2
    oddgrowth simulate --initial RM/runs/N2000_P0.005_Rr6_a0.5_s1.npz --engine lammps --relax damped --drag 0 \\
        --dt 0.05 --out L/N2000_P0.005_Rr6_a0.5_s1_lammps_dt0.05.npz   (and --wall-convention lammps, numpy engine)
    python benchmarks/paper_protocol.py --protocol "barostat + newton=RM/runs/N2000_P{P}_Rr6_a{a}_s{s}.npz" \\
        --protocol "barostat + damped=W/N2000_P{P}_Rr6_a{a}_s{s}_damped0_dt{dt}.npz" \\
        --protocol "barostat + damped, LAMMPS=L/N2000_P{P}_Rr6_a{a}_s{s}_lammps_dt{dt}.npz" \\
        --protocol "damped search + damped=S/runs/N2000_P{P}_Rr6_a{a}_s{s}_damped_search.npz" \\
        --dt 2=0.01,0.005=0.05 --out docs/paper_protocol/protocols.json > docs/paper_protocol/protocols.md

``{dt}`` is the damped time step of the pressure (``--dt``); a pattern may hold a glob, which must match one file.
A missing file is a run not made (listed at the end), not an error.
"""

from __future__ import annotations

import argparse
import glob
import json
import os
import sys

import numpy as np

from oddgrowth.analysis.data.linearity import contact_changes, contact_overlaps
from oddgrowth.experiments.claims import NU_BOUNDS, ensemble_interval
from oddgrowth.experiments.regime_map import FIT_DEFAULTS
from oddgrowth.experiments.sweeps import FitOptions
from oddgrowth.experiments.sweeps.fits import fit_document
from oddgrowth.numerics.md.output import unjammed

FIT = FitOptions(**FIT_DEFAULTS)


def _arrays(path: str) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def _contact_number(a: dict, when: str) -> float:
    """Mean contacts per disk (disk-disk counted at both disks, wall contacts at their disk)."""
    x, r = a[f"positions_{when}"], a[f"radii_{when}"]
    pairs = contact_overlaps(x, r, float(a["r_out"]), a["center"], include_wall=False).size
    wall = int(np.count_nonzero(np.hypot(*(x - a["center"]).T) + r > float(a["r_out"])))  # contact_overlaps' wall rule
    return (2 * pairs + wall) / r.size


def measure(path: str) -> dict:
    a = _arrays(path)
    fit = fit_document([path], FIT)
    magnitude = fit["samples"][0].get("tangential_magnitude") or {}
    odd = (fit.get("odd") or {}).get("params") or {}
    p_before, p_after = float(a["pressure_before"]), float(a["pressure_after"])
    return {"file": path, "pressure_before": p_before, "pressure_after": p_after,
            "pressure_change": p_after / p_before - 1.0,
            "unjammed": unjammed(p_after, float(a["f_tol"]), a["radii_after"]),
            "z_before": _contact_number(a, "before"), "z_after": _contact_number(a, "after"),
            "contacts_changed": contact_changes(a["positions_before"], a["radii_before"], a["positions_after"],
                                                a["radii_after"])["changed_fraction"],
            "steps_after": int(a["iterations_after"]), "dt": float(a["dt"]), "relax": str(a["relax_method"]),
            "elastic_nu": fit["elastic"]["params"]["nu"], "elastic_nu_stderr": fit["elastic"]["stderr"]["nu"],
            "tangential_magnitude_p": magnitude.get("p_value"), "odd_kappa": odd.get("kappa"),
            "odd_theta": odd.get("theta"), "odd_nu": odd.get("nu")}


def _one(pattern: str) -> str | None:
    hits = sorted(glob.glob(pattern))
    if len(hits) > 1:
        raise SystemExit(f"{pattern!r} matches {len(hits)} files: {hits}")
    return hits[0] if hits else None


def markdown(rows: list[dict]) -> str:
    lines = ["| P | a | seed | protocol | P after / before | unjammed | z before / after | contacts changed | "
             "steps after growth (dt) | elastic nu | magnitude p |", "|" + "---|" * 11]
    for r in rows:
        if r.get("missing"):
            continue
        head = f"| {r['pressure']:g} | {r['exponent']:g} | {r['seed']} | {r['protocol']} |"
        p = r["tangential_magnitude_p"]
        step = f" ({r['dt']:g})" if r["relax"] == "damped" else ""
        flag = "**yes**" if r["unjammed"] else "no"
        lines.append(head + f" {r['pressure_after'] / r['pressure_before']:.3g} | {flag}"
                     f" | {r['z_before']:.2f} / {r['z_after']:.2f} | {100 * r['contacts_changed']:.3g} % | "
                     f"{r['steps_after']:,}{step} | {r['elastic_nu']:.3f} +- {r['elastic_nu_stderr']:.3f} | "
                     f"{'-' if p is None else f'{p:.2g}'} |")
    return "\n".join(lines) + "\n"


def _interval(values, bounds=None) -> str:
    values = [v for v in values if v is not None]
    return ensemble_interval(values, bounds=bounds).text() if len(values) > 1 else "-"


def ensembles(rows: list[dict]) -> str:
    """Per pressure, exponent and protocol: the 95 % t-intervals over its packings (the claims' rule,
    :func:`oddgrowth.experiments.claims.ensemble_interval`; nu within ``NU_BOUNDS``) of the pressure change and
    the odd fit's kappa, abs(theta) and nu."""
    lines = ["| P | a | protocol | packings | (P after - P before) / P before | odd kappa | odd abs(theta) | odd nu |",
             "|" + "---|" * 8]
    for P, a, name in dict.fromkeys((r["pressure"], r["exponent"], r["protocol"]) for r in rows):
        got = [r for r in rows
               if (r["pressure"], r["exponent"], r["protocol"]) == (P, a, name) and not r.get("missing")]
        if len(got) < 2:
            continue
        lines.append(f"| {P:g} | {a:g} | {name} | {len(got)} | {_interval([r['pressure_change'] for r in got])} | "
                     f"{_interval([r.get('odd_kappa') for r in got])} | "
                     f"{_interval([abs(r['odd_theta']) for r in got if r.get('odd_theta') is not None])} | "
                     f"{_interval([r.get('odd_nu') for r in got], bounds=NU_BOUNDS)} |")
    return "\n".join(lines) + "\n"


def summary(rows: list[dict]) -> str:
    lines = ["| P | a | protocol | runs | unjammed | P after / before (each run) | elastic nu (jammed runs) |",
             "|" + "---|" * 7]
    keys = dict.fromkeys((r["pressure"], r["exponent"], r["protocol"]) for r in rows)
    for P, a, name in keys:
        got = [r for r in rows
               if (r["pressure"], r["exponent"], r["protocol"]) == (P, a, name) and not r.get("missing")]
        if not got:
            continue
        ratios = ", ".join(f"{r['pressure_after'] / r['pressure_before']:.2g}" for r in got)
        nus = [r["elastic_nu"] for r in got if not r["unjammed"]]
        nu = f"{np.mean(nus):.3f} (sd {np.std(nus, ddof=1):.3f})" if len(nus) > 1 else \
            (f"{nus[0]:.3f}" if nus else "-")
        lines.append(f"| {P:g} | {a:g} | {name} | {len(got)} | {sum(r['unjammed'] for r in got)} | {ratios} | {nu} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pressures", default="2,0.005")
    ap.add_argument("--exponents", default="0.5,0.25")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--protocol", action="append", required=True, metavar="NAME=PATTERN",
                    help="a protocol's name and its run files' pattern ({P}, {a}, {s}, {dt})")
    ap.add_argument("--dt", default="", help="damped time step per pressure, e.g. 2=0.01,0.005=0.05")
    ap.add_argument("--out", help="write the rows as JSON here too")
    args = ap.parse_args(argv)
    dts = dict(item.split("=") for item in args.dt.split(",") if item)
    protocols = [item.split("=", 1) for item in args.protocol]
    rows = []
    for P in args.pressures.split(","):
        for a in args.exponents.split(","):
            for s in args.seeds.split(","):
                for name, pattern in protocols:
                    path = _one(pattern.format(P=P, a=a, s=s, dt=dts.get(P, "")))
                    row = {"pressure": float(P), "exponent": float(a), "seed": int(s), "protocol": name}
                    row.update(measure(path) if path else {"missing": True})
                    rows.append(row)
                    print(f"P {P} a {a} seed {s} {name}: {'missing' if path is None else 'measured'}",
                          file=sys.stderr, flush=True)
    if args.out:
        with open(args.out, "w") as fh:
            # file names without their folder: the document does not depend on where the runs were made
            json.dump({"rows": [dict(r, file=os.path.basename(r["file"])) if "file" in r else r for r in rows]}, fh,
                      indent=1)
            fh.write("\n")
    partial = []
    for name, _pattern in protocols:
        made = [r for r in rows if r["protocol"] == name and not r.get("missing")]
        if len(made) < sum(r["protocol"] == name for r in rows):
            partial.append(f"{name}: only " + ", ".join(f"P = {r['pressure']:g}, a = {r['exponent']:g}, seed "
                                                         f"{r['seed']}" for r in made))
    sys.stdout.write("# The paper's protocol against ours, packing by packing\n\n" + summary(rows) + "\n"
                     + ensembles(rows) + "\n"
                     + markdown(rows) + ("\nRuns made in part: " + "; ".join(partial) + ".\n" if partial else ""))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
