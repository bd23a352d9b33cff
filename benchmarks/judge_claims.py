"""Judge the paper's claims anew from a finished sweep's table, under both growth exponents.

    python benchmarks/judge_claims.py docs/reproduce_full/sweep.csv > docs/reproduce_full/claims_by_exponent.md

Reads ``sweep.csv`` (what ``oddgrowth reproduce`` and ``oddgrowth sweep`` write), converts its numeric columns,
and prints the verdicts of :func:`oddgrowth.experiments.claims.evaluate_claims_by_exponent` with the current rules
(chirality by magnitude, the elastic model's nu, "no screening" as ``kappa r_out^2`` against its bound, nu
intervals within [-1, 1]) as Markdown: one table per exponent, labelled "printed PDE (a = 1/2)" and "authors'
script (a = 1/4)".  Runs nothing: the rows hold every number the rules use (a table written before the
``tangential_magnitude_p`` column judges chirality by ``|A|/s`` against t(7), which the evidence says).
"""

from __future__ import annotations

import argparse
import csv

from oddgrowth.experiments.claims import evaluate_claims_by_exponent

#: Columns that stay text (every other non-empty cell is a number).
TEXT_COLUMNS = {"name", "status", "error", "growth", "growth_params", "engine", "model", "initial_from",
                "fit_warnings", "tangential_source", "relax_method", "relaxer", "unjammed_after"}


def read_rows(path: str) -> list[dict]:
    """The rows of ``sweep.csv`` with numbers as floats (empty cells None)."""
    rows = []
    with open(path, newline="", encoding="utf-8") as fh:
        for raw in csv.DictReader(fh):
            row: dict = {}
            for key, value in raw.items():
                if value == "":
                    row[key] = None
                elif key in TEXT_COLUMNS:
                    row[key] = value
                else:
                    try:
                        row[key] = float(value)
                    except ValueError:
                        row[key] = value
            rows.append(row)
    return rows


def markdown(by_exponent: dict) -> str:
    lines = []
    for block in by_exponent.values():
        lines += [f"### {block['label']}", "", "| claim | verdict | measured | evidence |", "|---|---|---|---|"]
        for c in block["claims"]:
            cells = [c["id"], f"**{c['verdict']}**", c["measured"], c["evidence"]]
            lines.append("| " + " | ".join(str(x).replace("|", "/") for x in cells) + " |")
        lines.append("")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("sweep_csv")
    parser.add_argument("--high-pressure", type=float, default=2.0)
    parser.add_argument("--low-pressure", type=float, default=0.005)
    parser.add_argument("--R-ratio", type=float, default=6.0)
    args = parser.parse_args()
    rows = read_rows(args.sweep_csv)
    out = evaluate_claims_by_exponent(rows, high_pressure=args.high_pressure, low_pressure=args.low_pressure,
                                      R_ratio=args.R_ratio)
    ok = sum(1 for r in rows if r.get("status") == "ok")
    print(f"Claims judged by `python benchmarks/judge_claims.py {args.sweep_csv}` ({ok} runs of {len(rows)} ok; "
          f"the rules of oddgrowth.experiments.claims).\n")
    print(markdown(out))


if __name__ == "__main__":
    main()
