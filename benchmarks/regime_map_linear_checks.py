"""The regime map's linear-range fits: the calibrated odd-versus-even verdict and the mirror images (issue 31).

For every run at the linear strength of a regime-map folder (``linear_ranges[i].linear_strength``: the largest
growth at which every seed's response per unit growth collapsed):

1. **Calibrated odd-versus-even test**, as the map makes it (:mod:`oddgrowth.experiments.regime_map.calibration`,
   read from its cache in ``fits/``), beside the map's own uncalibrated fit (chi2(1) reference).
2. **Mirror image.**  The packing reflected through a line through its centre
   (:meth:`~oddgrowth.analysis.data.displacement.DisplacementData.mirrored`) is an equally valid packing of the
   same material.  A material handedness would show as a tangential response that keeps its sign from packing to
   packing; by symmetry the mirror flips it.  Checked: the tangential amplitude ``A`` flips exactly, the
   magnitude statistic and the elastic ``nu`` stay, the odd phase goes to ``-theta``.

Usage::

    python benchmarks/regime_map_linear_checks.py MAP_FOLDER... [--out docs/regime_map/linear_checks.json]
        > docs/regime_map/linear_checks.md

(the folders with their ``runs/``: the committed docs/regime_map/* hold the tables, the runs stay where the map
ran).  Seconds per run once the map has its calibrated fits.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from dataclasses import replace

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.experiments.regime_map import FIT_DEFAULTS, calibration
from oddgrowth.experiments.sweeps import FitOptions
from oddgrowth.experiments.sweeps.fits import fit_document

#: The calibration of the check: the map's (the fit's default null replicates over the map's fit options).
CALIBRATED = calibration.calibrated_options(FitOptions(**FIT_DEFAULTS), workers=2)


def linear_runs(folder: str) -> list[dict]:
    """The map's table entries at each linear range's strength (amplitude series)."""
    with open(os.path.join(folder, "regime_map.json")) as fh:
        doc = json.load(fh)
    return calibration.at_linear_strength(doc["linear"], doc["linear_ranges"])


def _wrap(theta: float) -> float:
    """``theta`` in (-pi, pi]."""
    return float(math.atan2(math.sin(theta), math.cos(theta)))


def check(folder: str, entry: dict) -> dict:
    path = os.path.join(folder, "runs", entry["name"] + ".npz")
    data = read_displacements(path)
    # the map's own calibrated fit (its cache in fits/, made here if the map had none)
    calibrated = calibration.calibrate(folder, [entry], CALIBRATED)[entry["name"]]
    # the same calibrated test with the rattlers left out (newton leaves them in place: their zero displacement
    # enters the profile); does the verdict depend on them?
    dropped = fit_document([path], replace(CALIBRATED, rattlers="drop"))
    quick = FitOptions(**FIT_DEFAULTS).fit_kwargs()
    plain, mirror = (fit_datasets([d], **quick).to_dict() for d in (data, data.mirrored()))

    def tang(doc):
        s = doc["samples"][0]
        return s["tangential"]["amplitude"], s["tangential"]["stderr"], s["tangential_magnitude"]["statistic"]

    (a, sa, q), (am, _, qm) = tang(plain), tang(mirror)
    th, thm = plain["odd"]["params"]["theta"], mirror["odd"]["params"]["theta"]
    return {
        "name": entry["name"], "N": entry["N"], "pressure": entry["pressure"], "seed": entry["seed"],
        "growth_exponent": entry["growth_exponent"], "amplitude": entry["amplitude"],
        "map_model": entry.get("model", ""), "map_odd_vs_even_p": plain["chirality"]["p_value"],
        "calibrated_model": calibrated["model"], "calibrated_odd_vs_even_p": calibrated["odd_vs_even_p"],
        "calibrated_n_null": calibrated["n_null"],
        "calibrated_model_without_rattlers": dropped["model"],
        "calibrated_odd_vs_even_p_without_rattlers": dropped["chirality"]["p_value"],
        "odd_theta": th, "odd_theta_stderr": plain["odd"]["stderr"].get("theta"),
        "odd_kappa_r_out2": plain["odd"]["kappa_r_out2"],
        "tangential_amplitude": a, "tangential_stderr": sa, "tangential_magnitude": q,
        "tangential_magnitude_p": plain["samples"][0]["tangential_magnitude"]["p_value"],
        "mirror_tangential_amplitude": am, "mirror_tangential_magnitude": qm,
        "mirror_odd_theta": thm, "mirror_elastic_nu": mirror["elastic"]["params"]["nu"],
        "elastic_nu": plain["elastic"]["params"]["nu"],
        # the mirror's deviations from the symmetry (0 up to rounding and the optimiser's path)
        "mirror_amplitude_error": abs(am + a) / max(abs(a), sa),
        "mirror_magnitude_error": abs(qm - q) / max(abs(q), 1e-300),
        "mirror_nu_error": abs(mirror["elastic"]["params"]["nu"] - plain["elastic"]["params"]["nu"]),
        "mirror_theta_error": abs(_wrap(thm + th)),
    }


def markdown(rows: list[dict]) -> str:
    lines = ["# Linear-range fits: calibrated odd-versus-even test and mirror images", "",
             f"Runs at each linear range's strength: {len(rows)}. Preferred model with the calibrated test "
             f"({CALIBRATED.null_replicates} sector-bootstrap null replicates): "
             + ", ".join(f"{m} {sum(r['calibrated_model'] == m for r in rows)}"
                         for m in ("elastic", "even", "odd")) + "; odd-versus-even p < 0.05 in "
             f"{sum(r['calibrated_odd_vs_even_p'] < 0.05 for r in rows)} of {len(rows)} "
             f"(the map's chi2(1) reference: {sum(r['map_odd_vs_even_p'] < 0.05 for r in rows)}). With the rattlers "
             "left out (`fit --rattlers drop`): " + ", ".join(
                 f"{m} {sum(r['calibrated_model_without_rattlers'] == m for r in rows)}"
                 for m in ("elastic", "even", "odd")) + "; the verdict changes in "
             f"{sum(r['calibrated_model_without_rattlers'] != r['calibrated_model'] for r in rows)} of "
             f"{len(rows)}.", "",
             "Mirror images: largest |A' + A| / max(|A|, s) = "
             f"{max(r['mirror_amplitude_error'] for r in rows):.2g}, largest relative change of the magnitude "
             f"statistic {max(r['mirror_magnitude_error'] for r in rows):.2g}, of elastic nu "
             f"{max(r['mirror_nu_error'] for r in rows):.2g}; odd theta' + theta within "
             f"{max(r['mirror_theta_error'] for r in rows):.2g} rad. Tangential amplitudes beyond the handedness "
             f"cut (2.365 s) per sign: "
             f"+{sum(r['tangential_amplitude'] > 2.365 * r['tangential_stderr'] for r in rows)} / "
             f"-{sum(r['tangential_amplitude'] < -2.365 * r['tangential_stderr'] for r in rows)}.", "",
             "| run | map model (p, chi2(1)) | calibrated model (p) | without rattlers (p) | odd theta | A / s | "
             "magnitude p | mirror A' / s | elastic nu (mirror) |", "|---|---|---|---|---|---|---|---|---|"]
    lines += [f"| {r['name']} | {r['map_model']} ({r['map_odd_vs_even_p']:.3g}) | {r['calibrated_model']} "
                     f"({r['calibrated_odd_vs_even_p']:.3g}) | {r['calibrated_model_without_rattlers']} "
                     f"({r['calibrated_odd_vs_even_p_without_rattlers']:.3g}) | {r['odd_theta']:.3f} | "
                     f"{r['tangential_amplitude'] / r['tangential_stderr']:.2f} | {r['tangential_magnitude_p']:.3g} | "
                     f"{r['mirror_tangential_amplitude'] / r['tangential_stderr']:.2f} | "
                     f"{r['elastic_nu']:.4f} ({r['mirror_elastic_nu']:.4f}) |" for r in rows]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", nargs="+", help="regime-map output folders (with runs/)")
    ap.add_argument("--out", help="write the rows as JSON here too")
    args = ap.parse_args(argv)
    rows = []
    for folder in args.folders:
        for entry in linear_runs(folder):
            rows.append(check(folder, entry))
            print(f"{entry['name']}: {rows[-1]['calibrated_model']} p={rows[-1]['calibrated_odd_vs_even_p']:.3g}",
                  file=sys.stderr, flush=True)
    if not rows:
        print("no run at a linear strength in these folders", file=sys.stderr)
        return 1
    if args.out:
        with open(args.out, "w") as fh:
            clean = [{k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in r.items()}
                     for r in rows]  # strict JSON: a missing error is null
            json.dump({"folders": args.folders, "null_replicates": CALIBRATED.null_replicates, "rows": clean}, fh,
                      indent=1)
            fh.write("\n")
    sys.stdout.write(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
