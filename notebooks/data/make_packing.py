"""Write ``packing_N600_P0.005_seed1.npz``: the jammed packing notebook 03 starts from (``simulate --initial``).

Jamming is the slow part of a simulation (notebook 04 shows it); notebook 03 is about fitting, so it starts from
this stored packing and only grows and relaxes it. Regenerate with ``python notebooks/data/make_packing.py``
(about a minute): it runs ``oddgrowth simulate --N 600 --pressure 0.005 --seed 1`` and keeps the relaxed packing
before growth, in the ``--initial`` format (``positions``, ``radii``, ``container_radius``, ``center``) plus the
pressure it was jammed to.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

N, PRESSURE, SEED = 600, 0.005, 1
OUT = Path(__file__).resolve().parent / f"packing_N{N}_P{PRESSURE}_seed{SEED}.npz"


def main() -> None:
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run.npz"
        subprocess.run([sys.executable, "-m", "oddgrowth", "simulate", "--N", str(N), "--pressure", str(PRESSURE),
                        "--seed", str(SEED), "--out", str(run), "--quiet"], check=True)
        with np.load(run) as data:
            arrays = dict(positions=data["positions_before"], radii=data["radii_before"],
                          container_radius=data["r_out"], center=data["center"],
                          pressure=data["pressure_before"], seed=data["seed"])
    partial = OUT.with_name(OUT.name + ".tmp.npz")
    np.savez_compressed(partial, **arrays)
    partial.replace(OUT)
    print(f"wrote {OUT} (pressure {float(arrays['pressure']):.6g})")


if __name__ == "__main__":
    main()
