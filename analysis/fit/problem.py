"""The forward model of a fit: binned samples and the weighted residuals of the theory against them.

:class:`Sample` is one sample's binned profile with its errors and its own scene (``R``, ``r_out``,
mean grain diameter); :class:`Problem` concatenates the samples and evaluates the stable solution of
paper App. C, ``d = S (alpha + beta c_r, beta c_t)`` with ``S = s r_out^2`` and
``c = (A - trace/2) e_r r_out^2`` (see :mod:`oddgrowth.numerics.bessel_solution`), in the Cartesian
screening and ``nu``, with its analytic Jacobian.

Shared parameters across scenes: ``nu`` and the screening ``kappa`` *in grain units*
(``kappa d^2``, ``d`` the sample's mean grain diameter) when every sample knows its grain size,
else ``kappa`` in the samples' common length unit.  The screening length ``1/sqrt(kappa)`` is a
material property set by the contact network, so it is the same number of grain diameters in every
container; ``kappa r_out^2`` grows with the container and differs between scenes of one material.
The fit's parameters are ``(kappa_e, kappa_o) r_ref^2`` with ``r_ref`` the first sample's ``r_out``
(so for one sample they are ``kappa r_out^2 (cos theta, sin theta)``); sample ``i`` sees
``kappa r_out,i^2 = scale_i kappa r_ref^2``, ``scale_i = (r_out,i/d_i)^2/(r_ref/d_0)^2``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

from ...numerics import _generated as gen
from ...numerics.array_cache import cache_on_array
from ...numerics.bessel_branch import h_at
from ...numerics.bessel_solution import SOURCES, WALLS, modal_coefficients, modal_derivatives
from ...numerics.chebyshev import SpectralResolutionError
from ...theory.errors import ResonanceError
from ...theory.growth import GrowthField

__all__ = ["N_NODES", "RESONANT_RESIDUAL", "SOURCES", "WALLS", "Problem", "Sample", "central_jacobian",
           "chebyshev_interpolation_matrix", "interpolated_response", "response_on_grid"]

#: A residual for parameters exactly at a resonance (no solution), or where the scene model cannot be evaluated (the
#: exact source beyond the spectral solver's range, :class:`~oddgrowth.numerics.chebyshev.SpectralResolutionError`):
#: large, finite, so a local fit rejects the step and stays where the model is defined.
RESONANT_RESIDUAL = 1e8


@dataclass(frozen=True)
class Sample:
    """One sample's binned profile and the errors the fit uses (arrays of shape ``[m]``).

    ``R``, ``r_out`` (its scene; ``None``: the fit's defaults) and ``grain_diameter`` (mean grain
    diameter, length; ``None``: unknown) are per sample.  ``replicates`` (optional, ``[B, 2, m]``)
    are sector-bootstrap replicates of ``(d_r, d_theta)``, used for bootstrap refits and the
    calibration of the chirality test.
    """

    r: np.ndarray
    d_r: np.ndarray
    d_theta: np.ndarray
    sigma_r: np.ndarray
    sigma_theta: np.ndarray
    name: str = "sample"
    n_particles: int = 0
    R: float | None = None
    r_out: float | None = None
    grain_diameter: float | None = None
    replicates: np.ndarray | None = None
    #: the growth field the sample was grown by (:mod:`oddgrowth.theory.growth`; ``None``: the sphere of ``R``); the
    #: fit of any field but the paper's sphere is :mod:`~oddgrowth.analysis.fit.fields`'
    growth: GrowthField | None = None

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
        for key in ("R", "r_out", "grain_diameter"):
            value = getattr(self, key)
            if value is not None:
                if not (math.isfinite(value) and value > 0):
                    raise ValueError(f"{self.name}: {key}={value!r} must be finite and > 0")
                object.__setattr__(self, key, float(value))
        if self.growth is not None and not isinstance(self.growth, GrowthField):
            raise TypeError(f"{self.name}: growth={self.growth!r} is not a GrowthField (oddgrowth.theory.growth)")
        if self.replicates is not None:
            reps = np.asarray(self.replicates, dtype=float)
            if reps.ndim != 3 or reps.shape[1:] != (2, self.r.size):
                raise ValueError(f"{self.name}: replicates has shape {reps.shape}, expected [B, 2, {self.r.size}]")
            object.__setattr__(self, "replicates", reps)

    def mirrored(self) -> Sample:
        """The mirror image: ``d_theta -> -d_theta`` (and in the replicates), all else equal."""
        reps = None if self.replicates is None else self.replicates * np.array([1.0, -1.0])[None, :, None]
        return Sample(self.r, self.d_r, -self.d_theta, self.sigma_r, self.sigma_theta, name=f"{self.name} (mirror)",
                      n_particles=self.n_particles, R=self.R, r_out=self.r_out, grain_diameter=self.grain_diameter,
                      replicates=reps, growth=self.growth)


def response_on_grid(u: np.ndarray, X: np.ndarray) -> np.ndarray:
    """``H(X; u) = (J1(Z u)/J1(Z) - u)/X`` for every ``X`` (``[k]``, real or complex, ``|X| > 0``): ``[k, m]``.

    Overflow-free scalings as in :mod:`oddgrowth.numerics.bessel_solution` (``i1e`` for negative,
    ``jve`` for complex ``X``); used on the search grids, which avoid ``|X| < 0.05`` and exact poles.

    Examples
    --------
    >>> u = np.array([0.5, 1.0])
    >>> H = response_on_grid(u, np.array([2.0]))
    >>> bool(abs(H[0, 1]) < 1e-15), round(float(H[0, 0]), 4)  # H(0) = u (1 - u^2)/8 = 0.0469
    (True, 0.0548)
    """
    X = np.asarray(X)
    Z = np.sqrt(X.astype(complex))[:, None]
    u = np.asarray(u, dtype=float)[None, :]
    if np.iscomplexobj(X) and np.any(X.imag != 0):
        psi = special.jve(1, Z * u) * np.exp(np.abs(Z.imag) * (u - 1.0)) / special.jve(1, Z)
        return (psi - u) / X[:, None]
    X = X.real
    out = np.empty((X.size, u.shape[1]))
    pos, neg = X > 0, X < 0
    if np.any(pos):
        z = np.sqrt(X[pos])[:, None]
        out[pos] = (special.j1(z * u) / special.j1(z) - u) / X[pos][:, None]
    if np.any(neg):
        y = np.sqrt(-X[neg])[:, None]
        out[neg] = (special.i1e(y * u) * np.exp(y * (u - 1.0)) / special.i1e(y) - u) / X[neg][:, None]
    return out


#: Chebyshev nodes (first kind) on ``[0, 1]`` of the search grids' responses.  ``H(X; u)`` is entire in ``u``
#: of exponential type ``|Z| <= 45`` on the grids (``|Z|/2`` after mapping ``[0, 1]`` to ``[-1, 1]``), so the
#: Chebyshev coefficients beyond ``k`` fall like ``(|Z|/4)^k / k!``: below 1e-20 of ``max |H|`` at 64 nodes.
N_NODES = 64
_K = np.arange(N_NODES)
_NODES = 0.5 - 0.5 * np.cos(np.pi * (_K + 0.5) / N_NODES)
_NODE_WEIGHTS = (-1.0) ** _K * np.sin(np.pi * (_K + 0.5) / N_NODES)
#: search grids whose node responses are kept (one per grid and sample scale)
NODE_CACHE_SIZE = 16


def chebyshev_interpolation_matrix(u: np.ndarray) -> np.ndarray:
    """``B [m, N_NODES]``: values at ``u`` (in ``[0, 1]``) of the interpolant through the Chebyshev nodes.

    The barycentric formula for Chebyshev points of the first kind (Berrut and Trefethen, SIAM Rev. 46, 2004).

    Examples
    --------
    >>> u = np.array([0.0, 0.3, 1.0])
    >>> B = chebyshev_interpolation_matrix(u)
    >>> bool(np.allclose(B @ np.cos(3 * _NODES), np.cos(3 * u), rtol=0, atol=1e-14))
    True
    """
    u = np.asarray(u, dtype=float)
    diff = u[:, None] - _NODES[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    B = _NODE_WEIGHTS[None, :] / diff
    B /= B.sum(axis=1, keepdims=True)
    hit = exact.any(axis=1)
    B[hit] = exact[hit]
    return B


@cache_on_array(maxsize=NODE_CACHE_SIZE)
def _node_response(X: np.ndarray) -> np.ndarray:
    return response_on_grid(_NODES, X)


def interpolated_response(u: np.ndarray, X: np.ndarray) -> np.ndarray:
    """:func:`response_on_grid` by Chebyshev interpolation in ``u`` (``u`` in ``[0, 1]``): ``[k, m]``.

    The node responses depend on the grid ``X`` alone and are cached, so a fit evaluates the Bessel functions
    of its search grids once per process, not once per data set (complex ``jve`` costs ~1.5 us a point).
    Falls back to :func:`response_on_grid` outside ``[0, 1]``.

    Examples
    --------
    >>> u = np.linspace(0.02, 0.98, 7)
    >>> X = np.array([-400.0, 2.0, 300.0, (30 + 4j) ** 2])
    >>> bool(np.max(np.abs(interpolated_response(u, X) - response_on_grid(u, X))) < 1e-14)
    True
    """
    u = np.asarray(u, dtype=float)
    X = np.asarray(X)
    if u.size == 0 or u.min() < 0.0 or u.max() > 1.0:
        return response_on_grid(u, X)
    return _node_response(X) @ chebyshev_interpolation_matrix(u).T


class Problem:
    """The weighted residuals of all samples, evaluated group by group (samples of one scene share a group).

    Parameters ``x = (kappa_e_hat, kappa_o_hat, nu)`` with ``kappa_hat = kappa r_ref^2`` (see the module
    docstring); ``R``, ``r_out`` are defaults for samples that do not give their own.
    """

    def __init__(self, samples, R=None, r_out=None, *, wall: str = "clamped", source: str = "leading"):
        if wall not in WALLS:
            raise ValueError(f"wall={wall!r} must be one of {', '.join(WALLS)}")
        if source not in SOURCES:
            raise ValueError(f"source={source!r} must be one of {', '.join(SOURCES)}")
        #: the model of the scene: ``closed_form`` is the paper's (clamped wall, leading source), with analytic
        #: Jacobians and the search grids; any other is evaluated by :func:`~oddgrowth.numerics.bessel_solution.solve`
        self.wall, self.source = wall, source
        self.closed_form = wall == "clamped" and source == "leading"
        samples = list(samples)
        scenes = []
        for s in samples:
            if s.growth is not None:
                raise ValueError(f"{s.name}: a sample with its own growth field is fitted by "
                                 "oddgrowth.analysis.fit.fields.problems (Problem is the paper's sphere of R)")
            Ri = s.R if s.R is not None else R
            ri = s.r_out if s.r_out is not None else r_out
            if Ri is None or ri is None:
                raise ValueError(f"{s.name}: R and r_out are needed (give them to the sample or the fit)")
            Ri, ri = float(Ri), float(ri)
            if s.r.size and (s.r.min() < 0 or s.r.max() > ri):
                raise ValueError(f"{s.name}: bin radii must lie in [0, r_out={ri!r}]")
            scenes.append((Ri, ri))
        known = [s.grain_diameter is not None for s in samples]
        if any(known) and not all(known):
            a = next(s.name for s, k in zip(samples, known) if k)
            b = next(s.name for s, k in zip(samples, known) if not k)
            raise ValueError(f"samples cannot be compared as one material: the grain size is known for {a} but not "
                             f"for {b} (give every sample its radii, or none)")
        self.grain_units = all(known) and bool(samples)
        grains = [s.grain_diameter if self.grain_units else 1.0 for s in samples]
        self.samples, self.scenes, self.grains = samples, scenes, grains
        self.R, self.r_out = scenes[0]
        self.grain_diameter = samples[0].grain_diameter
        self.scales = [(ri / gi) ** 2 / (self.r_out / grains[0]) ** 2 for (_, ri), gi in zip(scenes, grains)]
        self.sizes = [s.r.size for s in samples]
        self.r = np.concatenate([s.r for s in samples])
        self.y = np.concatenate([np.concatenate([s.d_r, s.d_theta]) for s in samples])
        self.w = np.concatenate([np.concatenate([1 / s.sigma_r, 1 / s.sigma_theta]) for s in samples])
        self.n = self.y.size
        starts = np.concatenate([[0], np.cumsum(self.sizes)])
        rows_r, rows_t = [], []
        for i, m in enumerate(self.sizes):
            rows_r.append(2 * starts[i] + np.arange(m))
            rows_t.append(2 * starts[i] + m + np.arange(m))
        self.rows_r = np.concatenate(rows_r).astype(int) if rows_r else np.zeros(0, int)
        self.rows_t = np.concatenate(rows_t).astype(int) if rows_t else np.zeros(0, int)
        # groups of samples with one scene: (u, rows_r, rows_t, R, r_out, scale)
        groups: dict = {}
        for i, ((Ri, ri), sc) in enumerate(zip(scenes, self.scales)):
            groups.setdefault((Ri, ri, sc), []).append(i)
        self.groups = []
        for (Ri, ri, sc), members in groups.items():
            u = np.concatenate([samples[i].r / ri for i in members])
            self.groups.append((u, np.concatenate([rows_r[i] for i in members]),
                                np.concatenate([rows_t[i] for i in members]), Ri, ri, sc))
        #: per bin (in ``rows_r`` order): ``u``, the scale and ``r_out^3/(2 R^2)`` (``S = (1 + nu)`` times it)
        self.u = np.concatenate([s.r / ri for s, (_, ri) in zip(samples, scenes)])
        self.bin_scale = np.concatenate([np.full(m, sc) for m, sc in zip(self.sizes, self.scales)])
        self.bin_sigma = np.concatenate([np.full(m, ri**3 / (2 * Ri**2)) for m, (Ri, ri) in zip(self.sizes, scenes)])

    def scaled_response(self, X: np.ndarray, *, interpolated: bool = False) -> np.ndarray:
        """``sigma_i H(u; scale_i X)`` per bin (``rows_r`` order) for reference eigenvalues ``X``: ``[k, m]``.

        ``interpolated``: by :func:`interpolated_response` (for the fixed search grids), else directly.
        """
        X = np.asarray(X)
        response = interpolated_response if interpolated else response_on_grid
        out = np.empty((X.size, self.u.size), dtype=X.dtype if np.iscomplexobj(X) else float)
        for sc in sorted(set(self.scales)):
            cols = self.bin_scale == sc
            out[:, cols] = response(self.u[cols], X * sc) * self.bin_sigma[cols][None, :]
        return out

    def response_at(self, X: float) -> np.ndarray:
        """``sigma_i H(u; scale_i X)`` per bin (``rows_r`` order) for one real reference eigenvalue ``X``: ``[m]``
        (the solver's :func:`~oddgrowth.numerics.bessel_branch.h_at`: the series inside ``|X| <= 1``)."""
        out = np.empty(self.u.size)
        for sc in sorted(set(self.scales)):
            cols = self.bin_scale == sc
            out[cols] = h_at(self.u[cols], complex(float(X) * sc)) * self.bin_sigma[cols]
        return out

    def model(self, kappa_e_hat, kappa_o_hat, nu):
        """Model at reference Cartesian screening ``(kappa_e, kappa_o) r_ref^2``; ResonanceError at a resonance."""
        if not self.closed_form:
            return self._scene_model(kappa_e_hat, kappa_o_hat, nu)[0]
        out = np.empty(self.n)
        for u, rows_r, rows_t, Ri, ri, sc in self.groups:
            trace, det, c_r, c_t = (float(v) for v in gen.screening_cartesian(sc * kappa_e_hat, sc * kappa_o_hat, nu))
            alpha, beta, _, conditions = modal_coefficients(u, trace, det)
            if alpha is None:
                raise ResonanceError("resonant parameters",
                                     mode="omega_m" if conditions[0] >= conditions[1] else "omega_p",
                                     omega=math.nan, condition=max(conditions))
            S = float(gen.response_prefactor(nu, Ri, ri)) * ri**2
            out[rows_r] = S * (alpha + beta * c_r)
            out[rows_t] = S * beta * c_t
        return out

    def _scene_model(self, kappa_e_hat, kappa_o_hat, nu):
        """``(model, condition)`` of the scene model (``wall``, ``source``) by the solver, group by group."""
        from ...numerics.bessel_solution import solve

        out = np.empty(self.n)
        condition = 1.0
        for u, rows_r, rows_t, Ri, ri, sc in self.groups:
            ke, ko = sc * float(kappa_e_hat), sc * float(kappa_o_hat)
            sol = solve(u * ri, kappa=math.hypot(ke, ko) / ri**2, theta=math.atan2(ko, ke), nu=float(nu), R=Ri,
                        r_out=ri, wall=self.wall, source=self.source)
            out[rows_r], out[rows_t] = sol.d_r, sol.d_theta
            condition = max(condition, float(sol.condition))
        return out, condition

    def elastic_base(self) -> np.ndarray:
        """The elastic model at ``1 + nu = 1`` (``[n]``; it is linear in ``1 + nu`` for every scene model)."""
        if not self.closed_form:
            return self._scene_model(0.0, 0.0, 0.0)[0]
        base = np.zeros(self.n)
        for u, rows_r, _, Ri, ri, _ in self.groups:
            base[rows_r] = gen.elastic_displacement(u * ri, 0.0, Ri, ri)
        return base

    def condition(self, x) -> float:
        """Largest condition number of the boundary problem over the samples at ``x`` (inf at a resonance)."""
        if not self.closed_form:
            try:
                return self._scene_model(*x)[1]
            except ResonanceError:
                return math.inf
        worst = 1.0
        for u, *_, sc in self.groups:
            trace, det, _, _ = (float(v) for v in gen.screening_cartesian(sc * x[0], sc * x[1], x[2]))
            _, _, _, conditions = modal_coefficients(u[:1], trace, det)
            worst = max(worst, *conditions)
        return float(worst) if math.isfinite(worst) else math.inf

    def model_jacobian(self, x):
        """``d model / d (kappa_e_hat, kappa_o_hat, nu)``, shape ``[n, 3]``: analytic (chain rule through the
        generated ``screening_cartesian_jacobian`` and :func:`modal_derivatives`), central differences in
        the confluent regime where the analytic divided differences lose digits."""
        if not self.closed_form:  # the step in nu stays inside (-1, 1)
            x = np.asarray(x, dtype=float)
            steps = [1e-6 * max(abs(x[0]), 1.0), 1e-6 * max(abs(x[1]), 1.0), min(1e-6, 0.5 * (1.0 - abs(x[2])))]
            return central_jacobian(self.model, x, steps=steps)
        ke, ko, nu = (float(v) for v in x)
        out = np.empty((self.n, 3))
        for u, rows_r, rows_t, Ri, ri, sc in self.groups:
            trace, det, c_r, c_t = (float(v) for v in gen.screening_cartesian(sc * ke, sc * ko, nu))
            derivs = modal_derivatives(u, trace, det)
            if derivs is None:
                return central_jacobian(self.model, x)
            alpha, beta, a_T, a_D, b_T, b_D = derivs
            J = np.array(gen.screening_cartesian_jacobian(sc * ke, sc * ko, nu), dtype=float)  # trace, det, c_r, c_t
            J[:, :2] *= sc
            r2 = ri**2
            S = float(gen.response_prefactor(nu, Ri, ri)) * r2
            dS = np.array([0.0, 0.0, float(gen.response_prefactor_jacobian(nu, Ri, ri)) * r2])
            # rows k = d/d(kappa_e, kappa_o, nu): chain rule through (trace, det) and the column c
            d_alpha = np.outer(J[0], a_T) + np.outer(J[1], a_D)
            d_beta = np.outer(J[0], b_T) + np.outer(J[1], b_D)
            out[rows_r] = (np.outer(dS, alpha + beta * c_r) + S * (d_alpha + d_beta * c_r + np.outer(J[2], beta))).T
            out[rows_t] = (np.outer(dS, beta * c_t) + S * (d_beta * c_t + np.outer(J[3], beta))).T
        return out

    def residual(self, x):
        try:
            return (self.model(*x) - self.y) * self.w
        except (ResonanceError, SpectralResolutionError):
            return np.full(self.n, RESONANT_RESIDUAL)

    def residual_jacobian(self, x):
        try:
            return self.model_jacobian(x) * self.w[:, None]
        except (ResonanceError, SpectralResolutionError):
            return np.zeros((self.n, 3))

    def with_data(self, y: np.ndarray) -> Problem:
        """A shallow copy with data ``y`` (``[n]``, interleaved like :attr:`y`): for bootstrap refits."""
        copy = object.__new__(Problem)
        copy.__dict__.update(self.__dict__)
        copy.y = np.asarray(y, dtype=float)
        return copy

    def replicate_data(self):
        """Sector-bootstrap replicates of the data, ``[B, n]`` interleaved, or None if a sample has none."""
        if any(s.replicates is None for s in self.samples):
            return None
        B = min(s.replicates.shape[0] for s in self.samples)
        return np.concatenate([s.replicates[:B].reshape(B, -1) for s in self.samples], axis=1)


def central_jacobian(f, x, rel_step=1e-6, steps=None):
    """Central differences of ``f`` (returning ``[n]``) at ``x``; shape ``[n, len(x)]``.

    Steps ``rel_step max(|x_i|, 1)``, or ``steps`` when given.

    Examples
    --------
    >>> J = central_jacobian(lambda a, b: np.array([a * b, a + b]), np.array([2.0, 3.0]))
    >>> np.round(J, 6).tolist()
    [[3.0, 2.0], [1.0, 1.0]]
    """
    x = np.asarray(x, dtype=float)
    cols = []
    for i in range(x.size):
        h = rel_step * max(abs(x[i]), 1.0) if steps is None else float(steps[i])
        hi, lo = x.copy(), x.copy()
        hi[i] += h
        lo[i] -= h
        cols.append((f(*hi) - f(*lo)) / (2 * h))
    return np.array(cols).T
