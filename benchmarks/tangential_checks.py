"""Checks of the chirality-by-magnitude test on real packings (REPRODUCTION.md, "Chirality by magnitude").

    python benchmarks/tangential_checks.py --sweep docs/reproduce_full/sweep.csv    # combined p per group
    python benchmarks/tangential_checks.py --sectors tests/data/fits/*.npz          # p against the sector count

``--sweep``: for every group of a sweep's table (pressure, R/r_out, growth exponent; its independent seeds) the
combined magnitude p-value as the claims judge it (:func:`oddgrowth.experiments.claims._magnitude_p_values`:
the rows' per-packing p-values, Fisher's combination).  ``--sectors``: the per-packing sign-flip p-value of
:func:`oddgrowth.analysis.fit.tangential.tangential_magnitude` with 4, 8, 12 and 16 sectors (a valid test keeps
its p under the null whatever the sector count; a p that falls steadily as the sectors narrow on data without a
coherent response says the sectors are not independent).
"""

from __future__ import annotations

import argparse
import os

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import profile_data, scene_of
from oddgrowth.analysis.fit.tangential import combine_magnitudes
from oddgrowth.experiments.claims import _magnitude_p_values, select

#: Sector counts of ``--sectors`` (the fit's default is 8).
SECTOR_COUNTS = (4, 8, 12, 16)


def sweep_groups(path: str) -> list[str]:
    from judge_claims import read_rows

    rows = [r for r in read_rows(path) if r.get("status") == "ok"]
    keys = sorted({(r["pressure"], r["R_ratio"], r["growth_exponent"]) for r in rows}, reverse=True)
    lines = ["| P | R/r_out | a | packings | combined p | significant alone |", "|---:|---:|---:|---:|---:|---:|"]
    for P, q, a in keys:
        group = select(rows, pressure=P, R_ratio=q, growth_exponent=a)
        p_values, _how = _magnitude_p_values(group)
        if not p_values:
            continue
        combined = combine_magnitudes([{"p_value": max(p, 1e-300)} for p in p_values])
        lines.append(f"| {P:g} | {q:g} | {a:g} | {len(p_values)} | {combined['p_value']:.2g} | "
                     f"{combined['n_significant']} |")
    return lines


def sector_scan(path: str) -> str:
    data = read_displacements(path)
    _R, r_out, center = scene_of(data)
    cells = []
    for n in SECTOR_COUNTS:
        m = profile_data(data, r_out=r_out, center=center, bootstrap=0, n_sectors=n).tangential_magnitude
        cells.append(f"{m['p_value']:.2g}")
    return f"| {os.path.basename(path)} | " + " | ".join(cells) + " |"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sweep")
    parser.add_argument("--sectors", nargs="*", default=[])
    args = parser.parse_args()
    if args.sweep:
        print("\n".join(sweep_groups(args.sweep)))
    if args.sectors:
        print("| packing | " + " | ".join(f"p, {n} sectors" for n in SECTOR_COUNTS) + " |")
        print("|---|" + "---:|" * len(SECTOR_COUNTS))
        for path in args.sectors:
            print(sector_scan(path), flush=True)


if __name__ == "__main__":
    main()
