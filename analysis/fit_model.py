"""The forward model of a fit: binned samples and the weighted residuals of the theory against them.

:class:`Sample` is one sample's binned profile with its errors; :class:`Problem` concatenates the
samples of one scene and evaluates the stable solution of paper App. C,
``d = S (alpha + beta c_r, beta c_t)`` with ``S = s r_out^2`` and ``c = (A - trace/2) e_r r_out^2``
(see :mod:`oddgrowth.numerics.bessel_solution`), in the Cartesian screening
``(kappa_e, kappa_o) r_out^2`` and ``nu``, with its analytic Jacobian.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..numerics import _generated as gen
from ..numerics.bessel_solution import modal_coefficients, modal_derivatives
from ..theory.errors import ResonanceError

__all__ = ["RESONANT_RESIDUAL", "Problem", "Sample", "central_jacobian"]

#: A residual for parameters exactly at a resonance (no solution): large, finite.
RESONANT_RESIDUAL = 1e8


@dataclass(frozen=True)
class Sample:
    """One sample's binned profile and the errors the fit uses (all shape ``[m]``)."""

    r: np.ndarray
    d_r: np.ndarray
    d_theta: np.ndarray
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    name: str = "sample"
    n_particles: int = 0

    def __post_init__(self):
        arrays = [np.asarray(getattr(self, k), dtype=float) for k in ("r", "d_r", "d_theta", "sigma_r", "sigma_theta")]
        if len({a.shape for a in arrays}) != 1 or arrays[0].ndim != 1:
            raise ValueError(f"{self.name}: r, d_r, d_theta, sigma_r, sigma_theta must be 1-D of one length")
        for key, a in zip(("r", "d_r", "d_theta", "sigma_r", "sigma_theta"), arrays):
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{self.name}: {key} contains NaN or inf")
            object.__setattr__(self, key, a)
        if np.any(self.sigma_r <= 0) or np.any(self.sigma_theta <= 0):
            raise ValueError(f"{self.name}: errors must be > 0 (a bin with zero spread cannot be weighted)")


class Problem:
    """The weighted residuals of all samples, evaluated on one concatenated radius array."""

    def __init__(self, samples, R, r_out):
        self.R, self.r_out = float(R), float(r_out)
        self.r = np.concatenate([s.r for s in samples])
        self.u = self.r / float(r_out)
        if self.r.size and (self.r.min() < 0 or self.r.max() > r_out):
            raise ValueError(f"bin radii must lie in [0, r_out={r_out!r}]")
        self.y = np.concatenate([np.concatenate([s.d_r, s.d_theta]) for s in samples])
        self.w = np.concatenate([np.concatenate([1 / s.sigma_r, 1 / s.sigma_theta]) for s in samples])
        self.sizes = [s.r.size for s in samples]
        self.n = self.y.size
        # positions of the d_r and d_theta entries in the interleaved vectors (see split)
        index = self.split(np.arange(self.r.size), np.arange(self.r.size) + self.r.size)
        self.rows_r = np.nonzero(index < self.r.size)[0]
        self.rows_t = np.nonzero(index >= self.r.size)[0]

    def split(self, d_r, d_t):
        """Interleave per-sample blocks: ``[d_r(sample 0), d_theta(sample 0), d_r(sample 1), ...]``."""
        parts, start = [], 0
        for m in self.sizes:
            parts += [d_r[..., start:start + m], d_t[..., start:start + m]]
            start += m
        return np.concatenate(parts, axis=-1)

    def model(self, kappa_e_hat, kappa_o_hat, nu):
        """Model at Cartesian screening ``(kappa_e, kappa_o) r_out^2 = kappa r_out^2 (cos theta, sin theta)``.

        ``d = S (alpha + beta c_r, beta c_t)`` with ``S = s r_out^2`` and ``c = (A - trace/2) e_r r_out^2``
        (see :mod:`oddgrowth.numerics.bessel_solution`); raises ResonanceError at a resonance.
        """
        trace, det, c_r, c_t = (float(v) for v in gen.screening_cartesian(kappa_e_hat, kappa_o_hat, nu))
        alpha, beta, _, conditions = modal_coefficients(self.u, trace, det)
        if alpha is None:
            raise ResonanceError("resonant parameters", mode="omega_m" if conditions[0] >= conditions[1] else "omega_p",
                                 omega=math.nan, condition=max(conditions))
        S = float(gen.response_prefactor(nu, self.R, self.r_out)) * self.r_out**2
        return self.split(S * (alpha + beta * c_r), S * beta * c_t)

    def model_jacobian(self, x):
        """``d model / d (kappa_e_hat, kappa_o_hat, nu)``, shape ``[n, 3]``: analytic (chain rule through the
        generated ``screening_cartesian_jacobian`` and :func:`modal_derivatives`), central differences in
        the confluent regime where the analytic divided differences lose digits."""
        ke, ko, nu = (float(v) for v in x)
        trace, det, c_r, c_t = (float(v) for v in gen.screening_cartesian(ke, ko, nu))
        derivs = modal_derivatives(self.u, trace, det)
        if derivs is None:
            return central_jacobian(self.model, x)
        alpha, beta, a_T, a_D, b_T, b_D = derivs
        J = np.array(gen.screening_cartesian_jacobian(ke, ko, nu), dtype=float)  # rows: trace, det, c_r, c_t
        r2 = self.r_out**2
        S = float(gen.response_prefactor(nu, self.R, self.r_out)) * r2
        dS = np.array([0.0, 0.0, float(gen.response_prefactor_jacobian(nu, self.R, self.r_out)) * r2])
        # rows k = d/d(kappa_e, kappa_o, nu): chain rule through (trace, det) and the column c
        d_alpha = np.outer(J[0], a_T) + np.outer(J[1], a_D)
        d_beta = np.outer(J[0], b_T) + np.outer(J[1], b_D)
        cols_r = np.outer(dS, alpha + beta * c_r) + S * (d_alpha + d_beta * c_r + np.outer(J[2], beta))
        cols_t = np.outer(dS, beta * c_t) + S * (d_beta * c_t + np.outer(J[3], beta))
        return self.split(cols_r, cols_t).T

    def residual(self, x):
        try:
            return (self.model(*x) - self.y) * self.w
        except ResonanceError:
            return np.full(self.n, RESONANT_RESIDUAL)

    def residual_jacobian(self, x):
        try:
            return self.model_jacobian(x) * self.w[:, None]
        except ResonanceError:
            return np.zeros((self.n, 3))


def central_jacobian(f, x, rel_step=1e-6):
    """Central differences of ``f`` (returning ``[n]``) at ``x``; shape ``[n, len(x)]``.

    Examples
    --------
    >>> J = central_jacobian(lambda a, b: np.array([a * b, a + b]), np.array([2.0, 3.0]))
    >>> np.round(J, 6).tolist()
    [[3.0, 2.0], [1.0, 1.0]]
    """
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        h = rel_step * max(abs(x[i]), 1.0)
        hi, lo = x.copy(), x.copy()
        hi[i] += h
        lo[i] -= h
        cols.append((f(*hi) - f(*lo)) / (2 * h))
    return np.array(cols).T
