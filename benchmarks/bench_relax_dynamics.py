"""The growth response, relaxer against relaxer: energy minimiser or damped dynamics, with and without drag.

Run: ``python benchmarks/bench_relax_dynamics.py RUN.npz [RUN.npz ...] [--settings newton damped-drag0
damped-drag0.3] [--max-iterations K]``, each ``RUN.npz`` an output of ``oddgrowth simulate`` (``bench_md_protocol.py
--workdir DIR`` keeps them).  Each run's compressed packing is grown again (``simulate --initial RUN.npz`` with the
run's ``R_ratio``, growth exponent, wall and force law: the same grown packing for every setting) and relaxed by

* ``newton``: the numpy engine's default (FIRE, then trust-region Newton; an energy minimiser);
* ``damped-drag0``: damped Newtonian dynamics with the contact damping ``gamma_n`` only, as the paper's App. D
  describes its dynamics (it names no drag) (``--relax damped --drag 0``);
* ``damped-drag0.3``: the same with a global drag 0.3, the LAMMPS engine's default
  (``parameters.LAMMPS_DRAG``; LAMMPS's own stop test needs it, docs/simulate.md).

Each relaxed packing is fitted by ``oddgrowth fit --json`` (its defaults, with the chirality test).  Reported per
run and setting: CPU time, iterations, the pressure after growth, how far the angle-averaged profiles lie from
``newton``'s (largest difference over the bins of ``d_r`` and of ``d_theta``, both in units of the largest
``|d_r|`` of ``newton``'s profile), the model-free tangential amplitude and the fit (model, odd ``kappa r_out^2``,
``theta``, ``nu``, elastic ``nu``, the odd-versus-even p-value).  The question it answers: does the relaxation
protocol, which the paper's theory does not model, change the measured response?  Writes the
``bench_relax_dynamics`` section of BENCHMARKS.md (rows in benchmarks/bench_relax_dynamics.json).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads: as the MD verbs run
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merge_rows, write_section

from oddgrowth.analysis.data.profiles import radial_components, radial_profile
from oddgrowth.experiments.sweeps.rows import fit_summary
from oddgrowth.numerics.md.parameters import LAMMPS_DRAG, SimulationParameters
from oddgrowth.numerics.md.protocol import simulate
from oddgrowth.numerics.md.result import RelaxationError

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_relax_dynamics.json")
SETTINGS = {"newton": {"relax": "newton"}, "damped-drag0": {"relax": "damped", "drag": 0.0},
            f"damped-drag{LAMMPS_DRAG:g}": {"relax": "damped", "drag": LAMMPS_DRAG}}
REFERENCE = "newton"


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def regrown(path: str, setting: str, out: str, max_iterations: int | None) -> dict:
    """Grow ``path``'s compressed packing again and relax it with ``setting``; the row's run fields."""
    with np.load(path) as f:
        params = json.loads(str(f["parameters_json"]))
        label = {"N": int(f["N"]), "P": float(f["pressure_target"]), "seed": int(f["seed"]),
                 "R_ratio": float(f["R_ratio"]), "a": float(f["growth_exponent"]),
                 "P_before": float(f["pressure_before"]), "source": os.path.basename(path)}
    keep = ("f_tol", "growth_exponent", "wall_convention", "Kn", "gamma_n", "mass", "dt", "skin", "R", "R_ratio")
    p = SimulationParameters(N=label["N"], pressure=None, max_iterations=max_iterations,
                             **{k: params[k] for k in keep}, **SETTINGS[setting])
    start = time.process_time()
    try:
        simulate(p, out, initial=path, checkpoint_interval=None)
        converged, error = True, ""
    except RelaxationError as exc:
        converged, error = False, str(exc).splitlines()[0]
    row = {**label, "setting": setting, "cpu_seconds": time.process_time() - start, "converged": converged,
           "error": error}
    if converged:
        with np.load(out) as f:
            row.update(iterations=int(f["iterations_after"]), P_after=float(f["pressure_after"]))
    return row


def profile(path: str):
    with np.load(path) as f:
        r_out = float(f["r_out"])
        parts = radial_components(f["positions_before"], f["positions_after"], f["center"], r_out)
    return radial_profile(parts, r_out)


def fitted(path: str) -> dict:
    """The fit of ``oddgrowth fit PATH --json``, as the sweep summarises it."""
    proc = subprocess.run([sys.executable, "-m", "oddgrowth", "fit", path, "--json"], capture_output=True, text=True,
                          check=True)
    s = fit_summary(json.loads(proc.stdout))
    odd = (s.get("odd") or {}).get("params", {})
    tangential = (s.get("tangential") or [None])[0] or {}
    return {"model": s.get("model"), "odd_kappa_r_out2": odd.get("kappa_r_out2"), "odd_theta": odd.get("theta"),
            "odd_nu": odd.get("nu"), "elastic_nu": ((s.get("elastic") or {}).get("params") or {}).get("nu"),
            "elastic_nu_stderr": ((s.get("elastic") or {}).get("stderr") or {}).get("nu"),
            "tangential_amplitude": tangential.get("amplitude"), "tangential_stderr": tangential.get("stderr"),
            "odd_vs_even_p": (s.get("odd_vs_even") or {}).get("p_value")}


def compare(path: str, settings, max_iterations: int | None, workdir: str) -> list[dict]:
    rows, profiles, befores = [], {}, {}
    stem = os.path.splitext(os.path.basename(path))[0]
    for setting in settings:
        out = os.path.join(workdir, f"{stem}_{setting}.npz")
        row = regrown(path, setting, out, max_iterations)
        if row["converged"]:
            profiles[setting] = profile(out)
            with np.load(out) as f:
                befores[setting] = np.array(f["positions_before"])
            row.update(fitted(out))
        rows.append(row)
        log(json.dumps(row))
    reference = profiles.get(REFERENCE)
    if reference is not None:
        scale = float(np.max(np.abs(reference.d_r)))
        for row in rows:
            p = profiles.get(row["setting"])
            if p is not None:
                assert np.array_equal(befores[row["setting"]], befores[REFERENCE])  # the same packing grown
                row["d_r_gap"] = float(np.max(np.abs(p.d_r - reference.d_r)) / scale)
                row["d_theta_gap"] = float(np.max(np.abs(p.d_theta - reference.d_theta)) / scale)
    return rows


def _fmt(value, spec: str) -> str:
    return "-" if value is None else format(value, spec)


def table(rows: list[dict]) -> str:
    order = list(SETTINGS)
    header = ["N", "P", "seed", "run file", "relaxation", "CPU [s]", "iterations", "P before -> after",
              "d_r / d_theta vs newton (of max\\|d_r\\|)", "tangential amplitude", "model",
              "odd kappa r_out^2 / theta / nu", "elastic nu", "odd vs even p"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for r in sorted(rows, key=lambda r: (r["N"], -r["P"], r["seed"], order.index(r["setting"]))):
        cells = [str(r["N"]), f"{r['P']:g}", str(r["seed"]), r["source"], r["setting"], f"{r['cpu_seconds']:.0f}"]
        if not r["converged"]:
            cells += [f"not converged: {r['error'][:120]}"] + [""] * (len(header) - len(cells) - 1)
        else:
            gap = "-" if "d_r_gap" not in r else f"{r['d_r_gap']:.2f} / {r['d_theta_gap']:.2f}"
            amp = "-" if r["tangential_amplitude"] is None else \
                f"{r['tangential_amplitude']:.2e} +- {_fmt(r['tangential_stderr'], '.1e')}"
            odd = f"{_fmt(r['odd_kappa_r_out2'], '.3g')} / {_fmt(r['odd_theta'], '.3f')} / {_fmt(r['odd_nu'], '.3f')}"
            cells += [str(r["iterations"]), f"{r['P_before']:.4g} -> {r['P_after']:.4g}", gap, amp, str(r["model"]),
                      odd, f"{_fmt(r['elastic_nu'], '.3f')} +- {_fmt(r.get('elastic_nu_stderr'), '.3f')}",
                      _fmt(r["odd_vs_even_p"], ".2f")]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="*", metavar="RUN.npz")
    parser.add_argument("--settings", nargs="+", default=list(SETTINGS), choices=list(SETTINGS))
    parser.add_argument("--max-iterations", type=int, default=None,
                        help="iteration limit of each relaxation (default: the method's)")
    parser.add_argument("--workdir", default=None, help="keep the relaxed packings here (default: a temporary one)")
    parser.add_argument("--add-rows", nargs="+", default=None, metavar="JSON",
                        help="no runs: merge the rows of these results files (bench_relax_dynamics.json of a run of "
                             "this script in another clone of the repository)")
    args = parser.parse_args(argv)
    if not args.runs and not args.add_rows:
        parser.error("give RUN.npz files or --add-rows")
    started = time.monotonic()
    if args.add_rows:
        rows = []
        for path in args.add_rows:
            with open(path) as fh:
                rows += json.load(fh)
    else:
        with tempfile.TemporaryDirectory(prefix="bench-relax-dynamics-") as tmp:
            workdir = args.workdir or tmp
            os.makedirs(workdir, exist_ok=True)
            rows = [row for path in args.runs for row in compare(path, args.settings, args.max_iterations, workdir)]
    merged = merge_rows(RESULTS, rows, lambda r: (r["N"], r["P"], r["seed"], r["source"], r["setting"]))
    limit = "" if args.max_iterations is None else f" --max-iterations {args.max_iterations}"
    took = ("rows of runs in other clones, merged with --add-rows" if args.add_rows else
            f"this run took {(time.monotonic() - started) / 60:.1f} min")
    body = "\n\n".join([
        "## The growth response, relaxer against relaxer: energy minimiser or damped dynamics (issue 11)",
        machine_line(),
        " ".join([
            f"Command: `python benchmarks/bench_relax_dynamics.py{limit} RUN.npz ...` on outputs of",
            "`python benchmarks/bench_md_protocol.py --workdir DIR` or `oddgrowth reproduce --quick` (its runs/",
            f"folder), named in the table (rows in benchmarks/bench_relax_dynamics.json; {took}). Each run's",
            "compressed packing grown again and relaxed by the numpy engine's default (newton), by damped dynamics",
            "with contact damping only (drag 0: App. D names contact damping and no drag) and with the LAMMPS",
            f"engine's default drag {LAMMPS_DRAG:g}; each result fitted by `oddgrowth fit --json`. Profile",
            "differences: the largest over the bins of the angle-averaged d_r and d_theta against newton's, in",
            "units of newton's largest |d_r|. Tangential amplitude: the fit's model-free amplitude of d_theta.",
            "CPU: the relaxation's (the fit, in its own process, is not counted). A relaxation stopped at the",
            "iteration limit is not fitted.",
        ]),
        table(merged),
    ])
    write_section("bench_relax_dynamics", body)


if __name__ == "__main__":
    main()
