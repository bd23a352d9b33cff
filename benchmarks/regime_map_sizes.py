"""The size study of several regime-map folders together (e.g. N <= 8000 in one, N = 15000 in another).

    python benchmarks/regime_map_sizes.py DIR [DIR ...] [--out docs/regime_map/sizes.json]

Reads each folder's ``regime_map.json`` (written by ``oddgrowth regime-map``), concatenates their ``size`` tables
(a run in two folders counted once, by name) and computes the log-log slopes of the fitted screening length and
the tangential ratio against N per pressure (:func:`oddgrowth.experiments.regime_map.tables.size_trends`).  Prints
one line per trend and a table per pressure (median over seeds per N); ``--out`` also writes them as JSON.  The
folders must share the probe strength of each pressure (the script refuses folders that do not).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys


def main(argv=None) -> int:
    from oddgrowth._json import dump as strict_dump
    from oddgrowth.experiments.regime_map.tables import size_trends

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", nargs="+")
    p.add_argument("--out", default=None, help="also write the table and trends to this JSON file")
    args = p.parse_args(argv)
    rows: dict[str, dict] = {}
    strengths: dict[str, set] = {}
    for folder in args.folders:
        with open(os.path.join(folder, "regime_map.json"), encoding="utf-8") as fh:
            doc = json.load(fh)
        size_pressures = {f"{p:g}" for p in doc["config"]["size_pressures"]}
        for pressure, s in doc["probe_strengths"].items():
            if pressure in size_pressures:  # the strengths of the size study (the probes' at other pressures too)
                strengths.setdefault(pressure, set()).add(round(s["strength"], 12))
        for e in doc["size"]:
            rows.setdefault(e["name"], {k: (math.inf if v is None and k == "screening_length" else
                                            math.nan if v is None else v) for k, v in e.items()})
    mixed = {p: s for p, s in strengths.items() if len(s) > 1}
    if mixed:
        print(f"folders: their probe strengths differ ({mixed}): not one size study", file=sys.stderr)
        return 2
    table = sorted(rows.values(), key=lambda e: (-e["pressure"], e["N"], e["seed"]))
    trends = size_trends(table)
    lines = []
    for t in trends:
        z = ", ".join(f"{v:+.1f} s.e. from {k}" for k, v in t["z_from"].items())
        lines.append(f"- P = {t['pressure']:g}, {t['quantity']}: slope {t['slope']:.3f} +- {t['slope_stderr']:.3f} "
                     f"over {t['n']} runs, N = {', '.join(map(str, t['sizes']))} ({t['n_unusable']} unusable fits "
                     f"left out); {z}")
    for pressure in sorted({e["pressure"] for e in table}, reverse=True):
        lines += ["", f"P = {pressure:g}:", "", "| N | packings | median screening length / diameter | "
                  "median tangential ratio |", "|---|---|---|---|"]
        for n in sorted({e["N"] for e in table if e["pressure"] == pressure}):
            at = [e for e in table if e["pressure"] == pressure and e["N"] == n]
            length = [e["screening_length"] for e in at if e.get("usable", True)]
            lines.append(f"| {n} | {len(at)} | {statistics.median(length) if length else math.nan:.3g} | "
                         f"{statistics.median(e['tangential_ratio'] for e in at):.3g} |")
    print("\n".join(lines))
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            strict_dump({"folders": args.folders, "size": table, "size_trends": trends}, fh, indent=1)
            fh.write("\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
