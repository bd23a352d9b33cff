r"""Handedness from the data, not from a fitted sign: the model-free tangential amplitude and the ensemble test.

Per sample, the tangential amplitude ``A`` is the weighted least-squares amplitude of the binned
``d_theta`` on a fixed positive shape, ``d_theta(r) ~ A f(r/r_out)`` with
``f(u) = u (1 - u^2) 3 sqrt(3)/2`` (zero at the centre and at the wall, maximum 1 at ``u = 1/sqrt(3)``),
weights ``1/se^2`` (naive errors: invariant under mirroring).  ``A`` is in length units: the typical
angle-averaged tangential displacement.  Its error ``s`` is the delete-one-sector jackknife over the
same angular sectors as the sector bootstrap, its variance averaged over the
:data:`~oddgrowth.analysis.data.profiles.SECTOR_ROTATIONS` rotations of the sector grid, which is anchored
to the particle positions (:mod:`oddgrowth.analysis.data.profiles`): so ``s`` does not depend on how the
data are oriented (a rotated copy has the same ``A`` and ``s`` up to rounding), and it is
deterministic and exactly symmetric under mirroring (sums are exactly rounded with ``math.fsum``), so
a mirror image (``y -> -y``) has exactly ``-A`` and the same ``s``.  ``handedness`` is ``sign(A)``
where ``|A| > t s``, else 0, with ``t = t_{1 - HANDEDNESS_FALSE_POSITIVE/2}(n_sectors - 1)`` the Student quantile
of the jackknife's ``n_sectors - 1`` degrees of freedom (:func:`handedness_cut`; 2.365 for 8 sectors): an achiral
packing is given a handedness with probability at most :data:`HANDEDNESS_FALSE_POSITIVE` = 5 %.  The old cut
``|A| > 2 s`` gave 8.6 % with 7 degrees of freedom (``2 P(t_7 > 2)``); on achiral synthetic packings (N = 1000,
independent grain noise, 500 draws: tests/test_tangential.py) it gave 9.0 % and this cut 4.2 % (the variance
averaged over the grid rotations has somewhat more than ``n_sectors - 1`` degrees of freedom, so the cut errs on
the safe side).  The handedness says which way a packing turns, not whether its response is coherent: that is
the magnitude test of :mod:`~oddgrowth.analysis.fit.tangential`, which any profile shape passes.

Ensemble: by mirror symmetry an achiral material makes each packing with either handedness equally
likely, so under the null the amplitudes are symmetric about 0.  The test is the exact sign-flip
(randomisation) test of the mean amplitude, two-sided, over all ``2^n`` sign patterns (Monte Carlo with
:data:`N_FLIPS` seeded draws above :data:`EXACT_MAX` samples).  It is exact for any ``n``: no normality
is assumed (a t-test is not: packings of random handedness give bimodal amplitudes, for which a
t-test on 3 samples rejects 25 % of the time).  The price: with ``n`` samples no ``p`` below
``2^(1-n)`` exists, so at least 6 samples are needed to claim chirality at 5 %.

Examples
--------
>>> ensemble_test([1.0, -1.0], [+1, -1])["p_value"]
1.0
>>> round(ensemble_test([1.0, 1.1, 0.9, 1.2, 1.05, 0.95], [1] * 6)["p_value"], 4)
0.0312
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy import stats

from ..data.profiles import SECTOR_ROTATIONS, ParticleDisplacements, Profile, sector_sums

__all__ = ["ALPHA", "EXACT_MAX", "HANDEDNESS_FALSE_POSITIVE", "N_FLIPS", "ensemble_test", "handedness_cut", "shape",
           "tangential_amplitude"]

#: Largest probability that an achiral packing is given a handedness (two-sided; :func:`handedness_cut`).
HANDEDNESS_FALSE_POSITIVE = 0.05


def handedness_cut(n_sectors: int) -> float:
    """``|A| / s`` beyond which a sample is signed: the two-sided Student quantile of ``n_sectors - 1`` dof.

    >>> round(handedness_cut(8), 3)
    2.365
    """
    if isinstance(n_sectors, bool) or not isinstance(n_sectors, (int, np.integer)) or n_sectors < 2:
        raise ValueError(f"n_sectors={n_sectors!r} must be an integer >= 2")
    return float(stats.t.ppf(1 - HANDEDNESS_FALSE_POSITIVE / 2, int(n_sectors) - 1))
#: Significance level of the ensemble claim.
ALPHA = 0.05
#: Up to this many samples every sign pattern is enumerated (2^16 = 65536).
EXACT_MAX = 16
#: Monte Carlo sign patterns above EXACT_MAX (seeded); p resolves 1/N_FLIPS.
N_FLIPS = 20000


def shape(u):
    """The fixed positive shape ``f(u) = u (1 - u^2) 3 sqrt(3)/2`` (max 1 at ``u = 1/sqrt(3)``)."""
    u = np.asarray(u, dtype=float)
    return u * (1 - u * u) * (3 * math.sqrt(3) / 2)


def _amplitude(means, f, w) -> float:
    return math.fsum(w * f * means) / math.fsum(w * f * f)


def tangential_amplitude(particles: ParticleDisplacements, profile: Profile, r_out: float, *, n_sectors: int) -> dict:
    """``{"amplitude", "stderr", "handedness", "cut", "false_positive_rate", "shape", "error_method"}`` for one
    sample (module docstring; ``cut``: :func:`handedness_cut`)."""
    f = shape(profile.r / r_out)
    se = np.where(profile.se_theta > 0, profile.se_theta, np.inf)
    w = np.where(np.isfinite(se), 1 / se**2, 0.0)
    A = _amplitude(profile.d_theta, f, w)
    counts, _, sums_t = sector_sums(particles, profile, n_sectors, SECTOR_ROTATIONS)
    variances = [_jackknife_variance(counts[k], sums_t[k], profile, f, w, n_sectors) for k in range(SECTOR_ROTATIONS)]
    # a mirror image permutes the grids (and each grid's sectors): exactly rounded sums do not see the order
    var = math.fsum(variances) / SECTOR_ROTATIONS
    s = math.sqrt(var)
    cut = handedness_cut(n_sectors)
    sign = 0
    if abs(A) > cut * s:
        sign = 1 if A > 0 else -1
    return {"amplitude": float(A), "stderr": float(s), "handedness": sign, "cut": cut,
            "false_positive_rate": HANDEDNESS_FALSE_POSITIVE,
            "shape": "u (1 - u^2) 3 sqrt(3)/2, u = r/r_out",
            "error_method": f"delete-one-sector jackknife ({n_sectors} sectors), variance averaged over "
                            f"{SECTOR_ROTATIONS} rotations of the sector grid anchored to the particle positions"}


def _jackknife_variance(counts, sums_t, profile: Profile, f, w, n_sectors: int) -> float:
    """Delete-one-sector jackknife variance of the amplitude on one sector grid (``[n_sectors, m]`` sums)."""
    # exactly rounded sums over sectors: independent of the sector order, which mirroring reverses
    total_c = counts.sum(axis=0)
    total_t = np.array([math.fsum(column) for column in sums_t.T])
    jack_list = []
    for j in range(n_sectors):
        c = total_c - counts[j]
        with np.errstate(invalid="ignore", divide="ignore"):
            means = np.where(c > 0, (total_t - sums_t[j]) / c, profile.d_theta)
        jack_list.append(_amplitude(means, f, w))
    jack = np.array(jack_list)
    mean = math.fsum(jack) / n_sectors
    return (n_sectors - 1) / n_sectors * math.fsum(np.sort(np.abs(jack - mean)) ** 2)


def ensemble_test(amplitudes, handedness, *, seed: int = 0) -> dict:
    """The exact sign-flip test of the module docstring for per-sample ``amplitudes`` and ``handedness``."""
    A = np.asarray(amplitudes, dtype=float)
    n = A.size
    observed = abs(math.fsum(A)) / n
    if n <= EXACT_MAX:
        signs = np.array(list(itertools.product((1.0, -1.0), repeat=n)))
        kind = f"exact sign-flip randomisation test of the mean amplitude (two-sided, all {2**n} sign patterns)"
        extreme = np.count_nonzero(np.abs(signs @ A) / n >= observed * (1 - 1e-12))
        p = extreme / signs.shape[0]
    else:
        rng = np.random.default_rng(seed)
        signs = rng.choice((1.0, -1.0), size=(N_FLIPS, n))
        kind = f"sign-flip randomisation test of the mean amplitude (two-sided, {N_FLIPS} random patterns)"
        extreme = np.count_nonzero(np.abs(signs @ A) / n >= observed * (1 - 1e-12))
        p = (1 + extreme) / (1 + N_FLIPS)
    h = list(handedness)
    stderr = float(np.std(A, ddof=1) / math.sqrt(n)) if n > 1 else math.inf
    return {"chiral": bool(p < ALPHA), "p_value": float(p), "test": kind, "n_plus": h.count(1),
            "n_minus": h.count(-1), "n_zero": h.count(0), "mean_amplitude": float(math.fsum(A) / n),
            "stderr": stderr, "n_samples": int(n), "min_possible_p": float(2.0 ** (1 - n)) if n <= EXACT_MAX else
            1 / (1 + N_FLIPS)}
