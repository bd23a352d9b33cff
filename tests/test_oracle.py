"""The fitter against a brute-force oracle (dense grid over the branches + Nelder-Mead on the solver).

On real packings (our numpy MD, tests/data/fits) and on misspecified synthetic data (correlated swirls,
sliding-wall-like slip), not only on data from the model.  Agreement: the fitter's chi2 is at most the
oracle's plus 1e-6 relative (the oracle's polish converges to ~1e-8; a lower fitter chi2 is fine).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.oracle import oracle_odd
from oddgrowth.analysis.fit.problem import Problem

FITS = Path(__file__).resolve().parent / "data" / "fits"


def _data(name):
    if name.startswith("md_"):
        return read_displacements(str(FITS / f"{name}.npz"))
    if name == "swirls":
        return synthetic_particles(kappa=0.01, theta=0.4, nu=0.3, swirl=1.5, n=8000, rng=np.random.default_rng(4))
    if name == "sliding wall":
        return synthetic_particles(kappa=0.02, theta=0.2, nu=0.4, wall_slip=0.5, n=8000, rng=np.random.default_rng(5))
    return synthetic_particles(kappa=0.08, theta=0.3, nu=0.6, rng=np.random.default_rng(6))  # kappa r_out^2 = 450


@pytest.mark.parametrize("name", ["md_P2_R6_s1", "md_P0.005_R10_s1", "swirls", "sliding wall", "strong"])
def test_fitter_reaches_the_brute_force_optimum(name):
    fit = fit_datasets([_data(name)], bootstrap=0 if name == "strong" else 200, null_replicates=0, refits=0)
    oracle = oracle_odd(Problem([fit.samples[0].as_sample()]), z_step=0.3)
    assert fit.joint.odd.chi2 <= oracle["chi2"] * (1 + 1e-6) + 1e-9, (fit.joint.odd.params, oracle["x"])
    assert fit.joint.odd.branches[0]["chi2"] == fit.joint.odd.chi2  # the global optimum heads the branch list
    assert fit.joint.even.chi2 >= fit.joint.odd.chi2 * (1 - 1e-9)  # nested
    labels = [b["branch"] for b in fit.joint.odd.branches]
    assert len(labels) == len(set(labels)) >= 10 and math.isfinite(fit.joint.odd.chi2)
