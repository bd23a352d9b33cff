"""The time step of the paper's damped dynamics: speed against error, same packing, same growth.

The paper (App. D) gives the force law (Hertz, Kn = 2000, gamma_n = 100), the mass and the force tolerance of
its damped relaxation, not its time step.  Ours defaults to ``dt = 0.01``, a fifth of the stable step at
P = 2 (:func:`oddgrowth.numerics.md.fire.stable_step`); at low pressure the contacts are softer and the same
accuracy per oscillation of the stiffest mode allows a larger step.  This benchmark grows each given
(newton-relaxed) packing again with damped dynamics at drag 0 and several steps, and compares each response with
the one at the reference step: steps, seconds, pressure after growth, the response's deviation over every disk
and without rattlers (:func:`oddgrowth.analysis.data.linearity.response_collapse`) and the elastic fit's nu.

A step ``dt (1 - 1e-3)`` measures the floor: how far two trajectories of the same dynamics end apart when their
integration errors differ by a tiny amount.  Where the packing rearranges (low pressure, the paper's field) the
end state is chaotic in the trajectory and that floor is large; a larger step is acceptable when its deviation
is no larger than the floor's.  Inside the linear range the end state is unique and the deviations measure the
integration error itself (the stop at ``max|F| < f_tol`` then dominates).

Usage::

    python benchmarks/bench_damped_step.py RUN.npz [RUN.npz ...] --dts 0.01,0.00999,0.02,0.03 \\
        --work /tmp/damped_step --out docs/damped_step.json > docs/damped_step.md

The first step of ``--dts`` is the reference.  Damped runs are kept in ``--work`` and reused.
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from oddgrowth.analysis.data.linearity import response_collapse
from oddgrowth.experiments.regime_map import FIT_DEFAULTS
from oddgrowth.experiments.sweeps import FitOptions
from oddgrowth.experiments.sweeps.fits import fit_document
from oddgrowth.numerics.md import fire
from oddgrowth.numerics.md.parameters import SimulationParameters
from oddgrowth.numerics.md.protocol import simulate

#: The fit of each response (the regime map's, without null replicates: its nu, not a chirality verdict).
FIT = FitOptions(**FIT_DEFAULTS)


def _arrays(path: str) -> dict:
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def damped_parameters(arrays: dict, **relaxer) -> SimulationParameters:
    """The parameters that grow a run file's packing (``arrays``) by its own field again, at its pressure, seed,
    ``R / r_out``, exponent and wall convention, relaxed by damped dynamics without drag (``relaxer``: other
    ``SimulationParameters`` fields, e.g. ``dt``).  Used with the file as ``initial``."""
    growth = json.loads(str(arrays["growth_json"]))
    growth.pop("R", None)
    return SimulationParameters(N=int(arrays["N"]), pressure=float(arrays["pressure_target"]),
                                seed=int(arrays["seed"]), R_ratio=float(arrays["R_ratio"]),
                                growth_exponent=float(arrays["growth_exponent"]), growth=growth,
                                wall_convention=str(arrays["wall_convention"]),
                                **{"relax": "damped", "drag": 0.0, **relaxer})


def damped_run(newton_path: str, dt: float, work: str) -> str:
    """``newton_path``'s packing grown by its field and relaxed by damped dynamics (drag 0) at step ``dt``."""
    out = os.path.join(work, os.path.basename(newton_path).replace(".npz", f"_damped0_dt{dt:g}.npz"))
    if os.path.exists(out):
        return out
    simulate(damped_parameters(_arrays(newton_path), dt=dt), out, initial=newton_path, checkpoint_interval=None)
    return out


def row(newton_path: str, dt: float, path: str, reference: str) -> dict:
    d, ref = _arrays(path), _arrays(reference)
    every, held = (response_collapse(ref, d, without_rattlers=w) for w in (False, True))
    stable = fire.stable_step(float(d["pressure_target"]), d["radii_before"], float(d["Kn"]), float(d["mass"]))
    nu = fit_document([path], FIT)["elastic"]["params"]["nu"]
    return {"run": os.path.basename(newton_path), "N": int(d["N"]), "pressure": float(d["pressure_target"]),
            "seed": int(d["seed"]), "amplitude": float(json.loads(str(d["growth_json"])).get("amplitude", 1.0)),
            "dt": dt, "dt_over_stable_step": dt / stable, "steps": int(d["iterations_after"]),
            "seconds": float(d["wall_time_relax"]), "converged": bool(d["converged_after"]),
            "pressure_after": float(d["pressure_after"]), "elastic_nu": nu,
            "disk_deviation": every["disk_deviation"], "profile_deviation": every["profile_deviation"],
            "tangential_deviation": every["tangential_deviation"],
            "profile_deviation_without_rattlers": held["profile_deviation"],
            "tangential_deviation_without_rattlers": held["tangential_deviation"]}


def markdown(rows: list[dict], reference_dt: float) -> str:
    lines = ["# Damped dynamics (drag 0): the time step's speed against its error", "",
             f"Each response against the same packing's at dt = {reference_dt:g} (relative deviations; `w/o`: "
             "rattlers left out). dt / stable: the step over 2/omega_max of the target pressure "
             "(`fire.stable_step`). Seconds: the relaxation after growth alone.", "",
             "| N | P | seed | E | dt | dt / stable | steps | seconds | converged | P after | elastic nu | "
             "disk dev. | profile dev. | d_theta dev. | profile dev. w/o | d_theta dev. w/o |", "|" + "---|" * 16]
    lines += [f"| {r['N']} | {r['pressure']:g} | {r['seed']} | {r['amplitude']:g} | {r['dt']:g} | "
              f"{r['dt_over_stable_step']:.3f} | {r['steps']:,} | {r['seconds']:.0f} | {r['converged']} | "
              f"{r['pressure_after']:.4g} | {r['elastic_nu']:.4f} | {r['disk_deviation']:.3g} | "
              f"{r['profile_deviation']:.3g} | {r['tangential_deviation']:.3g} | "
              f"{r['profile_deviation_without_rattlers']:.3g} | {r['tangential_deviation_without_rattlers']:.3g} |"
              for r in rows]
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("runs", nargs="+", help="newton-relaxed run files (their packings and fields are reused)")
    ap.add_argument("--dts", default="0.01,0.00999,0.02,0.03", help="the steps; the first is the reference")
    ap.add_argument("--work", default="damped_step", help="folder of the damped runs (made, reused)")
    ap.add_argument("--out", help="write the rows as JSON here too")
    args = ap.parse_args(argv)
    dts = [float(s) for s in args.dts.split(",")]
    os.makedirs(args.work, exist_ok=True)
    rows = []
    for newton in args.runs:
        paths = {}
        for dt in dts:
            paths[dt] = damped_run(newton, dt, args.work)
            print(f"{os.path.basename(newton)} dt {dt:g}: done", file=sys.stderr, flush=True)
        rows += [row(newton, dt, paths[dt], paths[dts[0]]) for dt in dts]
    if args.out:
        with open(args.out, "w") as fh:
            json.dump({"reference_dt": dts[0], "rows": rows}, fh, indent=1)
            fh.write("\n")
    sys.stdout.write(markdown(rows, dts[0]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
