"""Time ``oddgrowth regime-map --quick`` (goal: <= 15 min on 2 cores), and check its linearity criterion against
the relaxation's tolerance (the hard case: is a missing collapse the physics or the f_tol?).

    python benchmarks/bench_regime_map.py [--out DIR] [--workers 2]         # fresh quick map + tolerance check
    python benchmarks/bench_regime_map.py --tolerance-only DIR              # the check on DIR's packings only

The quick map runs into DIR (a fresh temporary folder by default; an existing one is resumed, and the table says
so); its wall time and the sums of its simulation and fit phases are written to section ``bench_regime_map`` of
BENCHMARKS.md.  The tolerance check regrows the P = 0.005 packing of seed 1 (the map's, from its run file) by the
scaled sphere at E = 0.001 and 0.01 with ``f_tol`` = 1e-6 (the map's) and 1e-9, and reports the profile and disk
deviation of the two responses per unit strength, the contacts changed and the final max|F|: if the collapse
failed only through the tolerance, the deviation would fall about 1000-fold at 1e-9.  Its numbers go to
``docs/regime_map/tolerance.json`` and the same section.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _report import machine_line, write_section

ROOT = Path(__file__).resolve().parent.parent
TOLERANCE_JSON = ROOT / "docs" / "regime_map" / "tolerance.json"
PACKING_RUN = "runs/N2000_P0.005_Rr6_A0.001_a0.5_s1.npz"
AMPLITUDES = (0.001, 0.01)
F_TOLS = (1e-6, 1e-9)


def tolerance_check(folder: str) -> dict:
    """The two amplitudes' collapse at each f_tol, from the packing of ``folder``'s seed-1 P = 0.005 run."""
    from oddgrowth.analysis.data.linearity import contact_changes, response_collapse
    from oddgrowth.numerics.md import protocol
    from oddgrowth.numerics.md.parameters import SimulationParameters

    source = os.path.join(folder, PACKING_RUN)
    out = {"packing": PACKING_RUN, "amplitudes": list(AMPLITUDES), "by_f_tol": {}}
    with tempfile.TemporaryDirectory() as tmp:
        for f_tol in F_TOLS:
            runs = []
            for amplitude in AMPLITUDES:
                params = SimulationParameters(N=2000, pressure=0.005, seed=1, f_tol=f_tol, relax="newton",
                                              growth={"name": "sphere", "amplitude": amplitude})
                path = os.path.join(tmp, f"E{amplitude:g}_f{f_tol:g}.npz")
                protocol.simulate(params, path, initial=source, checkpoint_interval=None, progress_interval=1e9)
                with np.load(path) as z:
                    runs.append({k: z[k] for k in z.files})
            collapse = response_collapse(runs[0], runs[1])
            out["by_f_tol"][f"{f_tol:g}"] = {
                "profile_deviation": collapse["profile_deviation"], "disk_deviation": collapse["disk_deviation"],
                "contacts_changed": [contact_changes(a["positions_before"], a["radii_before"], a["positions_after"],
                                                     a["radii_after"])["changed_fraction"] for a in runs],
                "max_force_after": [float(a["max_force_after"]) for a in runs]}
    return out


def tolerance_lines(check: dict) -> list[str]:
    lines = ["| f_tol | profile deviation E=0.01 vs 0.001 | disk deviation | contacts changed (0.001, 0.01) | "
             "final max\\|F\\| |", "|---|---:|---:|---|---|"]
    for f_tol, c in check["by_f_tol"].items():
        lines.append(f"| {f_tol} | {c['profile_deviation']:.3f} | {c['disk_deviation']:.2f} | "
                     f"{100 * c['contacts_changed'][0]:.2f} %, {100 * c['contacts_changed'][1]:.2f} % | "
                     f"{c['max_force_after'][0]:.1e}, {c['max_force_after'][1]:.1e} |")
    return lines


def phase_sums(folder: str) -> dict:
    with open(os.path.join(folder, "sweep.json"), encoding="utf-8") as fh:
        runs = json.load(fh)["runs"]
    sums = {"compress": 0.0, "relax": 0.0, "fit": 0.0}
    for r in runs:
        with np.load(os.path.join(folder, r["run_file"])) as z:
            sums["compress"] += float(z["wall_time_compress"])
            sums["relax"] += float(z["wall_time_relax"])
        sums["fit"] += float(r.get("fit_seconds") or 0.0)
    return {"runs": len(runs), **sums}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", default=None, help="folder of the quick map (default: a fresh temporary one)")
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--tolerance-only", metavar="DIR", default=None,
                   help="only the tolerance check, on DIR's packing (printed, nothing written)")
    args = p.parse_args(argv)
    if args.tolerance_only:
        print("\n".join(tolerance_lines(tolerance_check(args.tolerance_only))))
        return 0
    from oddgrowth.experiments.regime_map import regime_map

    folder = args.out or tempfile.mkdtemp(prefix="bench_regime_map_")
    fresh = not os.path.exists(os.path.join(folder, "sweep.json"))
    start = time.perf_counter()
    result = regime_map(folder, mode="quick", workers=args.workers, log=lambda line: print(line, file=sys.stderr))
    wall = time.perf_counter() - start
    sums = phase_sums(folder)
    check = tolerance_check(folder)
    TOLERANCE_JSON.parent.mkdir(parents=True, exist_ok=True)
    TOLERANCE_JSON.write_text(json.dumps(check, indent=1) + "\n")
    body = ["## `oddgrowth regime-map --quick`", "", machine_line(), "",
            f"Command: `python benchmarks/bench_regime_map.py --workers {args.workers}`.  Total wall time "
            f"{wall / 60:.1f} min ({'fresh run' if fresh else 'resumed folder: not a fresh run'}); "
            f"{sums['runs']} runs, {len(result.result.failed)} failed.  Core-seconds summed over the runs: "
            f"compression {sums['compress']:.0f}, relaxation after growth {sums['relax']:.0f}, fits "
            f"{sums['fit']:.0f} (with {args.workers} workers the wall time is at least half their sum; the map's "
            "tables, moduli and figures take the rest).", "",
            "### Is a missing collapse the tolerance?  (P = 0.005, N = 2000, seed 1; `docs/regime_map/tolerance.json`)",
            "", *tolerance_lines(check), "",
            "A tighter tolerance by 1000x leaves the deviation of the same order: the response at P = 0.005 is not "
            "linear at these amplitudes because contacts open and close, not because the relaxation stops early."
            if all(c["profile_deviation"] > 0.05 for c in check["by_f_tol"].values()) else
            "The deviation falls with the tolerance: the collapse failed through the relaxation's tolerance."]
    write_section("bench_regime_map", "\n".join(body))
    print("\n".join(body))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
