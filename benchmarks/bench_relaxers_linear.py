"""The paper's damped dynamics against energy minimisation inside the linear range, rattlers in and out.

For each run of a regime-map folder at the given pressure and amplitudes (newton-relaxed), the same packing
(the run file as ``initial``: no re-relaxation before growth) is grown by the same field and relaxed by damped
dynamics without drag, as in the paper (App. D: contact damping only).  The two responses are compared over every
disk and without the packing's rattlers (:func:`oddgrowth.analysis.data.linearity.rattlers`: disks held by
fewer than 3 load-bearing contacts, which energy minimisation leaves in place and damped dynamics lets coast).
Pairs of run files made elsewhere (``--pair NEWTON.npz DAMPED.npz``) are compared the same way.

Usage::

    python benchmarks/bench_relaxers_linear.py /work/rm/medium --pressure 2 --amplitudes 0.01,0.1 \\
        --seeds 1,2,3 --work /tmp/relaxers --out docs/regime_map/relaxers.json > docs/regime_map/relaxers.md

About 30 s per damped relaxation at N = 2000 on the shared 2-core machine (the damped runs are kept in
``--work`` and reused).
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from dataclasses import replace

import numpy as np

from oddgrowth.analysis.data.linearity import contact_changes, rattlers, response_collapse
from oddgrowth.experiments.regime_map import FIT_DEFAULTS, calibration
from oddgrowth.experiments.sweeps import FitOptions
from oddgrowth.experiments.sweeps.fits import fit_document
from oddgrowth.numerics.md.protocol import simulate

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_damped_step import damped_parameters  # a sibling script

#: The fit of each response: the regime map's calibrated one (99 null replicates), rattlers left out.
CALIBRATED = replace(calibration.calibrated_options(FitOptions(**FIT_DEFAULTS), workers=2), rattlers="drop")


def _arrays(path: str) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def damped_twin(newton_path: str, work: str) -> tuple[str, float | None]:
    """The damped (drag 0) relaxation of ``newton_path``'s packing grown by its field: (path, seconds; None when
    reused: the run file's ``wall_time_relax`` has the time it took)."""
    out = os.path.join(work, os.path.basename(newton_path).replace(".npz", "_damped0.npz"))
    if os.path.exists(out):
        return out, None
    params = damped_parameters(_arrays(newton_path))
    start = time.perf_counter()
    simulate(params, out, initial=newton_path, checkpoint_interval=None)
    return out, time.perf_counter() - start


def compare(newton_path: str, damped_path: str, seconds: float | None) -> dict:
    n, d = _arrays(newton_path), _arrays(damped_path)
    keep = ~rattlers(n["positions_before"], n["radii_before"], float(n["r_out"]), n["center"])
    every, held = (response_collapse(n, d, without_rattlers=w) for w in (False, True))
    # how far the rattlers moved under each relaxer, against the largest displacement of a held disk
    move_n = np.hypot(*(n["positions_after"] - n["positions_before"]).T)
    move_d = np.hypot(*(d["positions_after"] - d["positions_before"]).T)
    # the calibrated odd-versus-even verdict of each relaxer's response, rattlers left out (newton leaves them in
    # place, damped dynamics lets them coast): does the map's verdict depend on the relaxer?
    pair = (("newton", newton_path), ("damped", damped_path))
    verdict = {k: fit_document([path], CALIBRATED) for k, path in pair}
    kept = {k: fit_document([path], FitOptions(**FIT_DEFAULTS)) for k, path in pair}  # the map's fit, rattlers in
    changes = {k: contact_changes(a["positions_before"], a["radii_before"], a["positions_after"],
                                  a["radii_after"])["changed_fraction"] for k, a in (("newton", n), ("damped", d))}
    return {"newton": os.path.basename(newton_path), "damped": os.path.basename(damped_path),
            "N": int(n["N"]), "pressure": float(n["pressure_target"]), "seed": int(n["seed"]),
            "amplitude": float(json.loads(str(n["growth_json"])).get("amplitude", 1.0)),
            "damped_steps": int(d["iterations_after"]), "damped_seconds": seconds,
            "damped_wall_time_relax": float(d["wall_time_relax"]),
            "rattlers": int((~keep).sum()),
            "disk_deviation": every["disk_deviation"], "profile_deviation": every["profile_deviation"],
            "tangential_deviation": every["tangential_deviation"],
            "disk_deviation_without_rattlers": held["disk_deviation"],
            "profile_deviation_without_rattlers": held["profile_deviation"],
            "tangential_deviation_without_rattlers": held["tangential_deviation"],
            "rattler_move_newton": float(move_n[~keep].max()) if (~keep).any() else 0.0,
            "rattler_move_damped": float(move_d[~keep].max()) if (~keep).any() else 0.0,
            "held_move_max": float(move_n[keep].max()),
            "contacts_changed_newton": changes["newton"], "contacts_changed_damped": changes["damped"],
            "pressure_after_newton": float(n["pressure_after"]), "pressure_after_damped": float(d["pressure_after"]),
            **{f"calibrated_model_{k}": v["model"] for k, v in verdict.items()},
            **{f"calibrated_odd_vs_even_p_{k}": v["chirality"]["p_value"] for k, v in verdict.items()},
            **{f"elastic_nu_{k}": v["elastic"]["params"]["nu"] for k, v in verdict.items()},
            **{f"elastic_nu_{k}_with_rattlers": v["elastic"]["params"]["nu"] for k, v in kept.items()}}


def markdown(rows: list[dict]) -> str:
    lines = ["# Damped dynamics (drag 0) against energy minimisation, same packing, same growth", "",
             "Deviations of the damped response from newton's (relative to newton's), over every disk and without "
             "the packing's rattlers; `E` is the amplitude of the paper's field.", "",
             "| N | P | seed | E | damped steps | rattlers | disk dev. | profile dev. | d_theta dev. | disk dev. "
             "w/o rattlers | profile dev. w/o | d_theta dev. w/o | largest rattler move (damped / newton) / "
             "largest held move | contacts changed (newton / damped) | calibrated model w/o rattlers, newton / damped "
             "(p) | elastic nu w/o rattlers, newton / damped | elastic nu with them |", "|" + "---|" * 17]
    lines += [f"| {r['N']} | {r['pressure']:g} | {r['seed']} | {r['amplitude']:g} | {r['damped_steps']:,} | "
              f"{r['rattlers']} | {r['disk_deviation']:.3g} | {r['profile_deviation']:.3g} | "
              f"{r['tangential_deviation']:.3g} | {r['disk_deviation_without_rattlers']:.3g} | "
              f"{r['profile_deviation_without_rattlers']:.3g} | {r['tangential_deviation_without_rattlers']:.3g} | "
              f"{r['rattler_move_damped'] / r['held_move_max']:.3g} / "
              f"{r['rattler_move_newton'] / r['held_move_max']:.3g} | {100 * r['contacts_changed_newton']:.2g} % / "
              f"{100 * r['contacts_changed_damped']:.2g} % | {r['calibrated_model_newton']} "
              f"({r['calibrated_odd_vs_even_p_newton']:.2g}) / {r['calibrated_model_damped']} "
              f"({r['calibrated_odd_vs_even_p_damped']:.2g}) | {r['elastic_nu_newton']:.4f} / "
              f"{r['elastic_nu_damped']:.4f} | {r['elastic_nu_newton_with_rattlers']:.4f} / "
              f"{r['elastic_nu_damped_with_rattlers']:.4f} |"
              for r in rows]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", nargs="?", help="a regime-map folder (its runs/)")
    ap.add_argument("--pressure", type=float, default=2.0)
    ap.add_argument("--amplitudes", default="0.01,0.1")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--N", type=int, default=2000)
    ap.add_argument("--pair", nargs=2, action="append", default=[], metavar=("NEWTON", "DAMPED"),
                    help="a newton and a damped run file of one packing, compared as they are")
    ap.add_argument("--work", default="relaxers", help="folder of the damped runs (made, reused)")
    ap.add_argument("--out", help="write the rows as JSON here too")
    args = ap.parse_args(argv)
    os.makedirs(args.work, exist_ok=True)
    rows = []
    if args.folder:
        with open(os.path.join(args.folder, "regime_map.json"), encoding="utf-8") as fh:
            table = json.load(fh)["linear"]  # the map's amplitude series names its runs
        seeds = {int(s) for s in args.seeds.split(",")}
        amplitudes = {float(a) for a in args.amplitudes.split(",")}
        runs = {(e["seed"], e["amplitude"]): e["name"] for e in table if e["series"] == "amplitude"
                and e["N"] == args.N and e["pressure"] == args.pressure and e["growth_exponent"] == 0.5
                and e["seed"] in seeds and e["amplitude"] in amplitudes}
        names = [runs[k] for k in sorted(runs)]
        for name in names:
            newton = os.path.join(args.folder, "runs", f"{name}.npz")
            damped, seconds = damped_twin(newton, args.work)
            rows.append(compare(newton, damped, seconds))
            print(f"{os.path.basename(newton)}: {rows[-1]['damped_steps']} damped steps, profile deviation "
                  f"{rows[-1]['profile_deviation']:.3g} -> {rows[-1]['profile_deviation_without_rattlers']:.3g} "
                  "without rattlers", file=sys.stderr, flush=True)
    rows += [compare(n, d, None) for n, d in args.pair]  # made elsewhere: no time of ours
    if args.out:
        with open(args.out, "w") as fh:
            json.dump({"rows": rows}, fh, indent=1)
            fh.write("\n")
    sys.stdout.write(markdown(rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
