"""The moduli of committed and generated packings, and what they cost (issue 31).

Run: ``python benchmarks/bench_moduli.py RUN.npz [RUN.npz ...] [--finite-strain]``, each ``RUN.npz`` an output
of ``oddgrowth simulate`` (or a reduced copy, as in tests/data/fits).  For every file and state before growth:
:func:`oddgrowth.numerics.md.moduli.moduli` (Born minus non-affine), its wall and CPU time, and with
``--finite-strain`` also :func:`~oddgrowth.numerics.md.moduli.finite_strain_moduli` (strains +-1e-6 relaxed to
1e-11), its time and the relative difference of ``B`` and ``G`` from the linear response.  Rows are merged into
``bench_moduli.json`` by file (so runs on different files add up) and the ``bench_moduli`` section of
BENCHMARKS.md is rewritten from all rows.
"""

from __future__ import annotations

import argparse
import os
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy loads
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _report import machine_line, merge_rows, write_section

from oddgrowth.cli.moduli import read_packing
from oddgrowth.numerics.md import moduli as md

RESULTS = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bench_moduli.json")


def _timed(fn, *args, **kwargs):
    wall, cpu = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, time.perf_counter() - wall, time.process_time() - cpu


def measure(path: str, finite: bool) -> dict:
    positions, radii, r_out, kn, _file_pressure, _data = read_packing(path, "before")
    res, wall, cpu = _timed(md.moduli, positions, radii, r_out, kn=kn)
    row = {"file": os.path.basename(path), "N": int(radii.size), "pressure": res.pressure, "B": res.B,
           "B_err": res.B_err, "G": res.G, "G_err": res.G_err, "nu": res.nu, "nu_err": res.nu_err,
           "B_affine": res.B_affine, "G_affine": res.G_affine, "n_rattlers": res.n_rattlers,
           "n_measured": res.n_measured, "G_annuli": res.annuli["G"], "wall_s": wall, "cpu_s": cpu}
    if finite:
        fin, wall, cpu = _timed(md.finite_strain_moduli, positions, radii, r_out, kn=kn)
        row.update({"finite_wall_s": wall, "finite_cpu_s": cpu, "finite_dB": fin.B / res.B - 1,
                    "finite_dG": fin.G / res.G - 1})
    print(row, flush=True)
    return row


def _table(rows: list[dict]) -> str:
    lines = [
        "## Moduli of a relaxed packing: Born minus non-affine (issue 31)",
        "",
        "`python benchmarks/bench_moduli.py RUN.npz ... [--finite-strain]` (`oddgrowth moduli RUN.npz` computes "
        "one row). State before growth; the layer within one mean diameter of the wall clamped to the strain, the "
        "stress measured in `r < r_out - 3 d`; free grains with fewer than 2 contacts removed; errors: standard "
        "error over 8 sectors ([docs/moduli.md](docs/moduli.md)). "
        "Time: wall and CPU seconds of the library call (reading the file excluded), one BLAS thread. "
        "`fs dB, dG`: finite strains +-1e-6 relaxed to 1e-11 against the linear response (relative).",
        "",
        machine_line(),
        "",
        "| file | N | P | B | G | nu | B affine | G affine | rattlers | G by annulus (centre -> wall) | wall s | "
        "CPU s | finite-strain s | fs dB, dG |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: (r["N"], -r["pressure"], r["file"])):
        finite = (f"{r['finite_wall_s']:.1f} | {r['finite_dB']:.1e}, {r['finite_dG']:.1e}"
                  if "finite_wall_s" in r else "- | -")
        annuli = " / ".join(f"{g:.3g}" for g in r["G_annuli"])
        lines.append(f"| {r['file']} | {r['N']} | {r['pressure']:.3g} | {r['B']:.4g} +- {r['B_err']:.2g} | "
                     f"{r['G']:.4g} +- {r['G_err']:.2g} | {r['nu']:.3f} +- {r['nu_err']:.3f} | {r['B_affine']:.4g} | "
                     f"{r['G_affine']:.4g} | {r['n_rattlers']} | {annuli} | {r['wall_s']:.2f} | {r['cpu_s']:.2f} | "
                     f"{finite} |")
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="NPZ outputs of oddgrowth simulate")
    parser.add_argument("--finite-strain", action="store_true", help="also the finite-strain check (slower)")
    args = parser.parse_args(argv)
    rows = [measure(path, args.finite_strain) for path in args.runs]
    merged = merge_rows(RESULTS, rows, key=lambda r: r["file"])
    write_section("bench_moduli", _table(merged))
    return 0


if __name__ == "__main__":
    sys.exit(main())
