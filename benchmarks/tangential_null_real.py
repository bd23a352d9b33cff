"""Chirality by magnitude on real packings that cannot respond coherently: the test's false-positive rate.

The magnitude test (:mod:`oddgrowth.analysis.fit.tangential`) asks whether a packing's angle-averaged ``d_theta``
exceeds what its disorder gives, with a sector sign-flip null that is exact when the sectors' contributions are
independent and symmetric.  Synthetic noise satisfies that by construction; real packings have swirls that
straddle sector boundaries.  Uniform growth (``phi = 1 + A``, :class:`oddgrowth.theory.growth.Uniform`) has no
gradient, so no material, odd or not, responds to it coherently: the grains' displacements are disorder alone and
a calibrated test rejects at its nominal size, 6/128 = 4.7 % at 5 % (8 sectors).  The same jammed packing is then
grown by the paper's sphere field (R / r_out = 6) for comparison.

Per (pressure, seed): the barostat jams a packing (``oddgrowth simulate``'s protocol, newton), grows it by
``Uniform(A)`` (``A`` = the largest ``|phi - 1|`` of the paper's field at R / r_out = 6, 0.007) and by the paper's
sphere from the same packing (``initial``), both relaxed by newton; ``--packings`` regrows existing run files'
packings instead (e.g. N = 15000).  Each run's profile (the fit's bins, no bootstrap: the magnitude test does not
use it) gives the test's p-value.  The table: per N, pressure and field, the packings, how many the test calls
significant at 5 % (with the 95 % Clopper-Pearson interval of the rate), the mean p (0.5 under the null) and
Fisher's combination over the packings (the ensemble test of the chirality claim)::

    python benchmarks/tangential_null_real.py --N 2000 --pressures 2,0.005 --seeds 101-140 --work W --workers 2 \\
        --out docs/tangential_null/null.json > docs/tangential_null/null.md
    python benchmarks/tangential_null_real.py --packings RUNS/N15000_*.npz --work W --workers 2 \\
        --out docs/tangential_null/null_n15000.json > docs/tangential_null/null_n15000.md

Runs already in ``--work`` are reused (delete them to remake).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from concurrent.futures import ProcessPoolExecutor

import numpy as np
from scipy import stats

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import profile_data
from oddgrowth.analysis.fit.tangential import ALPHA, combine_magnitudes
from oddgrowth.experiments.reproduction import UNIFORM_NULL_AMPLITUDE
from oddgrowth.numerics.md.parameters import SimulationParameters
from oddgrowth.numerics.md.protocol import simulate
from oddgrowth.theory.growth import Sphere

#: The reference field's R / r_out and the uniform amplitude: its largest |phi - 1| on the disk.
R_RATIO = 6.0
AMPLITUDE = UNIFORM_NULL_AMPLITUDE
assert abs(AMPLITUDE - float(max(abs(Sphere(R_RATIO, r_out=1.0).phi(np.array([0.0, 1.0])) - 1.0)))) < 1e-6
FIELDS = ("uniform", "sphere")


def _arrays(path: str) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def parameters(N: int, pressure: float, seed: int, field: str, wall_convention: str = "concave"):
    growth = {"name": "uniform", "amplitude": AMPLITUDE} if field == "uniform" else None
    return SimulationParameters(N=N, pressure=pressure, seed=seed, R_ratio=R_RATIO, growth=growth,
                                wall_convention=wall_convention)


def run_pair(job: tuple) -> list[str]:
    """The uniform and the sphere run of one packing (made or reused); their paths."""
    kind, work, args = job
    if kind == "new":
        N, pressure, seed = args
        stem = os.path.join(work, f"N{N}_P{pressure:g}_s{seed}")
        first = f"{stem}_uniform.npz"
        if not os.path.exists(first):
            simulate(parameters(N, pressure, seed, "uniform"), first, checkpoint_interval=None)
        initial = first
    else:  # an existing run file: its packing before growth, at its own pressure
        (initial,) = args
        a = _arrays(initial)
        N, pressure, seed = int(a["N"]), float(a["pressure_target"]), int(a["seed"])
        stem = os.path.join(work, os.path.basename(initial).replace(".npz", ""))
        first = f"{stem}_uniform.npz"
        if not os.path.exists(first):
            simulate(parameters(N, pressure, seed, "uniform", str(a["wall_convention"])), first, initial=initial,
                     checkpoint_interval=None)
    second = f"{stem}_sphere.npz"
    if not os.path.exists(second):
        wall = str(_arrays(first)["wall_convention"])
        simulate(parameters(N, pressure, seed, "sphere", wall), second, initial=initial, checkpoint_interval=None)
    return [first, second]


def measure(path: str) -> dict:
    a = _arrays(path)
    data = read_displacements(path)
    p = profile_data(data, r_out=float(a["r_out"]), center=a["center"], bootstrap=0)
    m = p.tangential_magnitude
    g = p.growth_to_overlap or {}
    pb, pa = float(a["pressure_before"]), float(a["pressure_after"])
    # the rigid rotation (the frictionless wall's zero mode) against the rms tangential displacement
    x, d = a["positions_before"] - a["center"], a["positions_after"] - a["positions_before"]
    r2 = np.sum(x * x, axis=1)
    cross = x[:, 0] * d[:, 1] - x[:, 1] * d[:, 0]  # r d_theta per disk
    tangential = cross / np.sqrt(r2)
    rotation = abs(float(np.sum(cross) / np.sum(r2))) * float(np.sqrt(np.mean(r2)))
    return {"file": os.path.basename(path), "N": int(a["N"]), "pressure": float(f"{pb:.2g}"), "seed": int(a["seed"]),
            "field": "uniform" if "uniform" in str(a["growth_json"]) else "sphere",
            "p_value": float(m["p_value"]), "statistic": float(m["statistic"]),
            "pressure_change": (pa - pb) / pb, "growth_to_overlap": g.get("ratio_max"),
            "rotation_to_tangential": rotation / float(np.sqrt(np.mean(tangential**2)))}


def _packing(row: dict) -> str:
    """The packing a run grew (its file's name without the field)."""
    return row["file"].rsplit("_", 1)[0]


def summary(rows: list[dict]) -> list[dict]:
    """Per N, pressure and field: the sign-flip test's rejections and Fisher combination; for the sphere, its
    statistics against the uniform null's of the same N and pressure (Mann-Whitney, one-sided: larger than the
    null's) and the rejections of each packing against that empirical null (``(1 + #{T_null >= T}) / (1 + n)``)."""
    out = []
    for key in sorted({(r["N"], r["pressure"], r["field"]) for r in rows}, key=lambda k: (k[0], -k[1], k[2])):
        group = [r for r in rows if (r["N"], r["pressure"], r["field"]) == key]
        k = sum(r["p_value"] <= ALPHA for r in group)
        ci = stats.binomtest(k, len(group)).proportion_ci(0.95, method="exact")
        fisher = combine_magnitudes([{"p_value": r["p_value"]} for r in group])
        entry = {"N": key[0], "pressure": key[1], "field": key[2], "packings": len(group), "significant": k,
                 "rate": k / len(group), "rate_lo": ci.low, "rate_hi": ci.high,
                 "mean_p": float(np.mean([r["p_value"] for r in group])), "fisher_p": float(fisher["p_value"]),
                 "median_statistic": float(np.median([r["statistic"] for r in group])),
                 "pressure_change": float(np.median([r["pressure_change"] for r in group])),
                 "rotation_to_tangential": float(np.max([r["rotation_to_tangential"] for r in group]))}
        null = np.array([r["statistic"] for r in rows if (r["N"], r["pressure"], r["field"]) == (*key[:2], "uniform")])
        if key[2] != "uniform" and null.size:
            T = np.array([r["statistic"] for r in group])
            entry["vs_uniform_p"] = float(stats.mannwhitneyu(T, null, alternative="greater").pvalue)
            empirical = (1 + (null[None, :] >= T[:, None]).sum(axis=1)) / (1 + null.size)
            entry["calibrated_significant"] = int(np.sum(empirical <= ALPHA))
            # the same packings grown both ways: the paired difference (Wilcoxon, one-sided)
            twin = {_packing(r): r["statistic"] for r in rows
                    if (r["N"], r["pressure"], r["field"]) == (*key[:2], "uniform")}
            pairs = [(r["statistic"], twin[_packing(r)]) for r in group if _packing(r) in twin]
            if len(pairs) >= 2:
                a, b = (np.array(x) for x in zip(*pairs))
                entry["paired_p"] = float(stats.wilcoxon(a, b, alternative="greater").pvalue)
                entry["paired_rank_correlation"] = float(stats.spearmanr(a, b).statistic)
        out.append(entry)
    return out


def markdown(table: list[dict]) -> str:
    lines = [f"Nominal size of the test at {ALPHA:g}: 6/128 = 4.7 % (8 sectors). Uniform growth: `phi = 1 + "
             f"{AMPLITUDE:.4g}` (no continuum response); sphere: the paper's field, R / r_out = {R_RATIO:g}, the "
             "same packings.", "",
             "| N | P | field | packings | significant at 5 % | rate [95 % interval] | mean p | Fisher p "
             "(ensemble) | median T | T above the uniform null's: Mann-Whitney p | same packings: paired "
             "Wilcoxon p (rank correlation) | significant against the uniform null | median dP/P | largest rigid "
             "rotation / rms tangential displacement |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {s['N']} | {s['pressure']:g} | {s['field']} | {s['packings']} | {s['significant']} | "
              f"{100 * s['rate']:.1f} % [{100 * s['rate_lo']:.1f}, {100 * s['rate_hi']:.1f}] | "
              f"{s['mean_p']:.2f} | {s['fisher_p']:.2g} | {s['median_statistic']:.2f} | "
              + (f"{s['vs_uniform_p']:.2g} | {s['paired_p']:.2g} ({s['paired_rank_correlation']:+.2f}) | "
                 f"{s['calibrated_significant']} |" if "paired_p" in s else "- | - | - |")
              + f" {100 * s['pressure_change']:+.1f} % | {s['rotation_to_tangential']:.1e} |" for s in table]
    return "\n".join(lines) + "\n"


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi) + 1)) if hi else [int(lo)]
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--N", type=int, default=2000)
    parser.add_argument("--pressures", default="")
    parser.add_argument("--seeds", default="")
    parser.add_argument("--packings", nargs="*", default=[], help="run files whose packings are regrown")
    parser.add_argument("--work", required=True)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--out", required=True, help="JSON of every run and the table")
    args = parser.parse_args(argv)
    os.makedirs(args.work, exist_ok=True)
    jobs = [("new", args.work, (args.N, float(P), s)) for P in args.pressures.split(",") if P
            for s in _seeds(args.seeds)] if args.seeds else []
    jobs += [("file", args.work, (f,)) for f in args.packings]
    if not jobs:
        parser.error("give --pressures and --seeds, or --packings")
    with ProcessPoolExecutor(args.workers) as pool:
        paths = [p for pair in pool.map(run_pair, jobs) for p in pair]
        rows = list(pool.map(measure, paths))
    table = summary(rows)
    with open(args.out, "w", encoding="utf-8") as fh:
        json.dump({"amplitude": AMPLITUDE, "R_ratio": R_RATIO, "alpha": ALPHA, "table": table, "runs": rows}, fh,
                  indent=1)
        fh.write("\n")
    sys.stdout.write(markdown(table))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
