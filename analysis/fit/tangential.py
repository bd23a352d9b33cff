r"""Chirality by magnitude: does a packing's own tangential response exceed what its disorder gives?

Why a magnitude.  Random placement, compression and growth are mirror-symmetric, so the ensemble mean of
``d_theta`` vanishes by symmetry whatever the material: a preferred handedness over packings
(:mod:`~oddgrowth.analysis.fit.handedness`) is forbidden, not tested.  The paper's claim is spontaneous
breaking: each packing has a coherent tangential response of its own handedness.  Its test is whether the
packing's angle-averaged ``d_theta`` profile, whatever its shape and sign, is larger than what the disorder of
that packing gives.  The shape must be free: a torque-free container forces the averaged ``d_theta`` to change
sign (the paper's Fig. 2a), which a projection on one single-signed shape can cancel.

Statistic (one packing).  The binned ``d_theta`` is projected on the span of :data:`TANGENTIAL_BASIS` odd
powers ``u, u^3, u^5`` of ``u = r/r_out`` (a smooth tangential field behaves as ``r`` times a function of
``r^2`` at the centre; three powers describe a profile with up to two sign changes), by least squares with
every grain weighted alike (bin weights = counts).  The angular sectors of the sector bootstrap
(:mod:`~oddgrowth.analysis.data.profiles`: ``n_s`` sectors on a grid anchored to the positions) split the
coefficients into sector contributions ``v_k`` (``[n_s, p]``, summing to the coefficients ``beta``).  The
statistic is the chi-square of ``beta`` against zero with the sector covariance ``C = sum_k v_k v_k^T``,

.. math::  T = \beta^T C^{-1} \beta = 1^T P_V 1, \qquad 0 \le T \le n_s,

``P_V`` the projector on the column space of ``V = [v_k]`` (``T`` is the squared length of the all-ones vector
of sectors projected on it).  ``T`` does not depend on which basis of the span is used (a change of basis is an
invertible map of ``V``'s columns), nor on the order or the sign of the sectors' labels; it is exactly unchanged
by a rotation of the data and by a mirror image (which negates ``V`` and permutes its rows).  It is the one-sample
Hotelling statistic of the sector contributions up to a monotone map (Sherman-Morrison: ``C`` uncentred).

Null: sector sign-randomisation.  Disorder (non-affine swirls, frozen at jamming) contributes to each sector
with a sign of its own; a coherent response adds the same profile to every sector.  Under the null "no
coherent tangential response" the sector contributions are independent and symmetric about zero (mirror
symmetry of the packing ensemble and its rotation invariance make each sector's distribution symmetric), so
flipping each sector's contribution by a sign ``e_k`` (``T(e) = e^T P_V e``) keeps the disorder's magnitude and
destroys a coherent response (on the flipped grid ``C`` is unchanged).  The sector grid's offset is arbitrary, so, as
for the jackknife errors, the statistic is the mean of ``T`` over the
:data:`~oddgrowth.analysis.data.profiles.SECTOR_ROTATIONS` rotations of the grid (each grid's sectors are unions
of ``n_s M`` fine wedges: :func:`~oddgrowth.analysis.data.profiles.wedge_sums`).  The randomisation group is the
sign flips of the anchored grid's ``n_s`` sectors, applied to the data (to the wedges they contain) before the
mean over the rotated grids is recomputed: a group acting on the data and a fixed statistic, so the test is
exact.  All ``2^(n_s - 1)`` distinct patterns are enumerated (``e`` and ``-e`` give the same ``T``; up to
:data:`EXACT_MAX_SECTORS` sectors), ``p = #{e: T(e) >= T(1)} / 2^(n_s - 1)``, no ``p`` below ``2^(1 - n_s)``
(``1/128`` with 8 sectors), and the size at :data:`ALPHA` is ``6/128 = 4.7 %``.  Measured on 300 achiral
synthetic packings (N = 1000, independent grain noise; tests/test_tangential.py): 6.0 % rejections at 5 %,
within binomial error of 4.7 %.  The anchored grid is tied to the positions: a rotation of the data leaves
``T`` and ``p`` unchanged, a mirror image maps the anchored grid onto itself and leaves them unchanged too.

What the null does not separate: disorder coherent over all sectors, e.g. a swirl centred within a swirl
radius of the growth centre, counts as a coherent response (it is one, of that packing); and disorder
correlated across sector boundaries (swirls straddling them) makes the test liberal, the more so the narrower
the sectors are compared with a swirl, i.e. near the centre.  Measured on real packings grown uniformly, to which
no material responds coherently (:data:`REAL_PACKING_NULL`): it rejects 4-5 times as often as its size.  The
sign-flip p therefore says that a response exceeds the sector null, not the packing's disorder; the chirality
claim compares ``T`` with uniformly grown packings of the same scene instead
(:func:`oddgrowth.experiments.claims.judge_chirality_magnitude`).

Ensemble (independent packings).  Fisher's combination ``X = -2 sum_i ln p_i``, referred to ``chi2(2 n)``
(:func:`combine_magnitudes`): exact for independent uniform ``p_i`` and conservative for discrete ones, whose
``p`` cannot reach 0.  Each packing tests its own response whatever its sign, so mirror images combine like
any two packings (the same ``p`` each).

Examples
--------
>>> import numpy as np
>>> V = np.array([[1.0, 0.5], [1.0, -0.2], [1.0, 0.1], [1.0, 0.0]])  # 4 sectors sharing a component
>>> round(sign_flip_statistic(V), 6)
4.0
>>> combine_magnitudes([{"p_value": 0.5}, {"p_value": 0.5}])["dof"]
4
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy import stats

from ..data.profiles import SECTOR_ROTATIONS, ParticleDisplacements, Profile, wedge_sums

__all__ = ["ALPHA", "EXACT_MAX_SECTORS", "RANK_RTOL", "REAL_PACKING_NULL", "TANGENTIAL_BASIS", "combine_magnitudes",
           "grid_aggregation", "sector_contributions", "sign_flip_null", "sign_flip_statistic", "tangential_magnitude"]

#: Significance level of the magnitude claim (per packing and for the ensemble).
ALPHA = 0.05
#: What the sign-flip null gives on real packings that cannot respond coherently (grown uniformly, phi = 1 + A:
#: :class:`oddgrowth.theory.growth.Uniform`), measured by ``benchmarks/tangential_null_real.py``
#: (docs/tangential_null/README.md): quoted by the chirality rule, which therefore needs uniformly grown packings
#: of the scene to call a response chiral (:func:`oddgrowth.experiments.claims.judge_chirality_magnitude`).
REAL_PACKING_NULL = ("grown uniformly, where no material responds coherently, 10 of 40 packings at N = 2000, "
                     "P = 2 and 7 of 40 at P = 0.005 reject it at 5 % (its size: 4.7 %), and Fisher's combination "
                     "over the 40 gives p = 3e-06 at P = 2; docs/tangential_null")
#: Odd powers ``u, u^3, ..., u^(2p - 1)`` spanning the tangential profile: 3 describe up to two sign changes (the
#: torque-free container forces one) with 8 - 3 = 5 sector degrees of freedom left for the covariance; the statistic
#: is the same for any basis of the same span.
TANGENTIAL_BASIS = 3
#: Up to this many sectors every sign pattern is enumerated (2^15 = 32768 distinct patterns); beyond, refused.
EXACT_MAX_SECTORS = 16
#: Singular values of ``V`` below this fraction of the largest are dropped (``V`` of rank < p: a basis function
#: without data, or no tangential displacement at all); the rank is reported as ``dof``.
RANK_RTOL = 1e-10


def _basis(u: np.ndarray, n_basis: int) -> np.ndarray:
    """``[m, p]``: ``u^(2q - 1)``, ``q = 1 ... p``."""
    return np.stack([u ** (2 * q - 1) for q in range(1, n_basis + 1)], axis=1)


def sector_contributions(sums_t: np.ndarray, u: np.ndarray, n_basis: int = TANGENTIAL_BASIS) -> np.ndarray:
    """Each sector's contribution ``v_k`` to the basis coefficients, up to a common invertible map: ``[n_s, p]``.

    ``sums_t``: per-sector (or per-wedge), per-bin sums of ``d_theta`` (``[n_s, m]``, :func:`wedge_sums`); ``u``: the
    bins' mean radii over ``r_out`` (``[m]``).  With every grain weighted alike the least-squares coefficients are
    ``G^{-1} B^T s``, ``G`` common to all sectors; ``G`` changes no statistic here, so it is left out.
    """
    return np.asarray(sums_t, dtype=float) @ _basis(np.asarray(u, dtype=float), n_basis)


def _column_space(V: np.ndarray) -> np.ndarray:
    """An orthonormal basis ``[n_s, rank]`` of the column space of ``V`` (singular values below RANK_RTOL dropped)."""
    scale = np.max(np.abs(V)) if V.size else 0.0
    if not scale > 0:
        return np.zeros((V.shape[0], 0))
    U, s, _ = np.linalg.svd(V / scale, full_matrices=False)
    return U[:, s > RANK_RTOL * s[0]]


def sign_flip_statistic(V) -> float:
    """``T = 1^T P_V 1`` of the module docstring for sector contributions ``V`` (``[n_s, p]``).

    >>> sign_flip_statistic(np.zeros((8, 3)))
    0.0
    """
    Q = _column_space(np.asarray(V, dtype=float))
    return float(np.sum(Q.sum(axis=0) ** 2))


def _patterns(n_sectors: int) -> np.ndarray:
    """The ``2^(n_s - 1)`` sign patterns with the first sign +1 (``T(e) = T(-e)``), ``[2^(n_s-1), n_s]``."""
    rest = np.array(list(itertools.product((1.0, -1.0), repeat=n_sectors - 1))).reshape(-1, n_sectors - 1)
    return np.hstack([np.ones((rest.shape[0], 1)), rest])


def sign_flip_null(V, patterns: np.ndarray | None = None) -> np.ndarray:
    """``T(e) = e^T P_V e`` for every distinct sign pattern ``e`` (first the observed one, ``e = 1``)."""
    V = np.asarray(V, dtype=float)
    E = _patterns(V.shape[0]) if patterns is None else patterns
    Q = _column_space(V)
    return np.sum((E @ Q) ** 2, axis=1)


def grid_aggregation(n_sectors: int, rotations: int) -> np.ndarray:
    """``[rotations, n_sectors, n_sectors rotations]``: 1 where fine wedge ``q`` is in sector ``k`` of grid ``g``."""
    q = np.arange(n_sectors * rotations)
    g = np.arange(rotations)[:, None]
    sector = ((q[None, :] - g) // rotations) % n_sectors  # [rotations, wedges], as profiles.sector_grids
    return (sector[:, None, :] == np.arange(n_sectors)[None, :, None]).astype(float)


def _mean_statistic(wedge_basis: np.ndarray, signs: np.ndarray, aggregation: np.ndarray) -> np.ndarray:
    """``T`` averaged over the grids for each row of wedge ``signs`` (``[P, wedges]``): ``[P]``.

    ``wedge_basis``: each fine wedge's basis moments (``[wedges, p]``); ``aggregation``: :func:`grid_aggregation`.
    """
    V = np.einsum("gkq,Pqb->Pgkb", aggregation, signs[:, :, None] * wedge_basis[None])  # [P, grids, n_s, p]
    scale = np.max(np.abs(V), axis=(2, 3), keepdims=True)
    V = V / np.where(scale > 0, scale, 1.0)
    U, sv, _ = np.linalg.svd(V, full_matrices=False)  # U [P, grids, n_s, p]
    keep = sv > RANK_RTOL * sv[..., :1]
    keep &= scale[..., 0] > 0
    T = np.sum(keep * np.sum(U, axis=2) ** 2, axis=2)  # [P, grids]
    return T.mean(axis=1)


def tangential_magnitude(particles: ParticleDisplacements, profile: Profile, r_out: float, *, n_sectors: int,
                         rotations: int = SECTOR_ROTATIONS, n_basis: int = TANGENTIAL_BASIS) -> dict:
    """One packing's magnitude test (module docstring).

    Returns
    -------
    dict
        ``statistic`` (``T``, mean over the grid rotations; in ``[0, n_sectors]``), ``dof`` (``n_basis``, the
        dimension of the profile's span), ``p_value`` (exact sign-flip p-value of that mean), ``min_possible_p``
        (``2^(1 - n_sectors)``), ``null_mean`` (the mean of ``T`` over the sign patterns), ``significant``
        (``p_value < ALPHA``), ``n_sectors``, ``rotations``, ``basis``, ``method``.

    Raises
    ------
    ValueError
        ``n_basis`` not an integer in ``[1, n_sectors - 1]`` (with ``n_basis >= n_sectors``, ``T = n_sectors``
        always), ``n_sectors`` not in ``[2, EXACT_MAX_SECTORS]``.
    """
    if isinstance(n_sectors, bool) or not isinstance(n_sectors, (int, np.integer)) or \
            not 2 <= n_sectors <= EXACT_MAX_SECTORS:
        raise ValueError(f"n_sectors={n_sectors!r} must be an integer in [2, {EXACT_MAX_SECTORS}] for the enumerated "
                         "sign-flip null")
    if isinstance(n_basis, bool) or not isinstance(n_basis, (int, np.integer)) or not 1 <= n_basis < n_sectors:
        raise ValueError(f"n_basis={n_basis!r} must be an integer in [1, {n_sectors - 1}] (below n_sectors="
                         f"{n_sectors}: with as many basis functions as sectors the statistic is n_sectors always)")
    n_sectors, rotations, n_basis = int(n_sectors), int(rotations), int(n_basis)
    wedge_basis = sector_contributions(wedge_sums(particles, profile, n_sectors, rotations), profile.r / r_out, n_basis)
    signs = np.repeat(_patterns(n_sectors), rotations, axis=1)  # grid 0's sector k = wedges k M ... k M + M - 1
    null = _mean_statistic(wedge_basis, signs, grid_aggregation(n_sectors, rotations))
    observed = float(null[0])
    p = np.count_nonzero(null >= observed * (1 - 1e-12)) / null.size
    powers = ", ".join(f"u^{2 * q - 1}" for q in range(1, n_basis + 1))
    return {"statistic": observed, "dof": n_basis, "p_value": float(p),
            "min_possible_p": float(2.0 ** (1 - n_sectors)), "null_mean": float(math.fsum(null) / null.size),
            "significant": bool(p < ALPHA), "n_sectors": n_sectors, "rotations": rotations,
            "basis": f"{powers} (u = r/r_out), every grain weighted alike",
            "method": f"chi-square of the basis coefficients against 0 with the sector covariance (T = 1^T P_V 1, "
                      f"0 <= T <= {n_sectors}, mean over {rotations} rotations of the sector grid anchored to the "
                      f"particle positions), exact sign-flip null: all {2 ** (n_sectors - 1)} distinct sign patterns "
                      f"of the anchored grid's {n_sectors} sectors"}


def combine_magnitudes(results, *, alpha: float = ALPHA) -> dict:
    """Fisher's combination of independent packings' magnitude tests (module docstring).

    ``results``: per-packing dicts with ``p_value`` (:func:`tangential_magnitude`).  Returns ``statistic``
    (``X = -2 sum ln p_i``), ``dof`` (``2 n``), ``p_value`` (``chi2(2 n)`` upper tail), ``significant``
    (``p < alpha``), ``n_samples``, ``n_significant`` (packings with ``p_i < alpha``), ``sample_p_values``,
    ``method``.

    >>> round(combine_magnitudes([{"p_value": 0.01}, {"p_value": 0.01}])["p_value"], 5)
    0.00102
    """
    p = [float(r["p_value"]) for r in results]
    if not p:
        raise ValueError("results: no packings to combine")
    if any(not 0 < x <= 1 for x in p):
        raise ValueError(f"p_value: each must be in (0, 1], got {p!r}")
    statistic = -2.0 * math.fsum(math.log(x) for x in p)
    dof = 2 * len(p)
    combined = float(stats.chi2.sf(statistic, dof))
    return {"statistic": float(statistic), "dof": dof, "p_value": combined, "significant": bool(combined < alpha),
            "n_samples": len(p), "n_significant": sum(x < alpha for x in p), "sample_p_values": p,
            "method": f"Fisher's combination of the {len(p)} packings' sign-flip p-values, X = -2 sum ln p_i against "
                      f"chi2({dof}) (conservative for the discrete per-packing p)"}
