r"""The fit of the inflated-inclusion scene: ``delta`` a free amplitude, projected out; grids, then local fits.

The scene (:class:`~oddgrowth.theory.growth.inclusion.Inclusion`, evaluator :mod:`oddgrowth.numerics.inclusion`) has
no body force: the annulus ``r_in <= r <= r_out`` is driven by the displacement ``d_r(r_in) = delta`` alone, and
the response is linear in ``delta``, ``d = delta g(kappa, theta, nu; r)``.  In an MD run the grains inside and at
the inclusion rearrange, so the *effective* displacement at ``r_in`` is not the imposed one: ``delta`` is a fitted
amplitude, one per group of samples of one field (``r_in``, imposed ``delta``, ``inner``) on one disk, reported
with its error and its ratio to the imposed value.

The three nested models
-----------------------
``elastic``: ``delta`` only.  There is no ``nu``: at ``kappa = 0`` the response is
``d_r = delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2)`` for every wall and inner condition (the derivation
:mod:`oddgrowth.derivations.inclusion`), a function of the geometry alone.  ``d_theta = 0``, except with both walls
sliding, where the rigid rotation is free at ``kappa = 0`` and the evaluator returns the limit ``kappa -> 0+``,
``d_theta = B r`` with ``B = -delta r_in tan(theta)/(r_out^2 + r_in^2)`` (torque balance): it depends on ``theta``,
which the elastic model does not have, so the elastic model of that scene is ``theta = 0``, ``d_theta = 0``.
``even``: ``(kappa_e, nu, delta)`` with ``theta`` = 0 or pi.  The screening matrix is then diagonal, the tangential
equation has no drive, ``d_theta = 0``, and ``d_r`` sees only ``X_a = kappa_e (1 - nu)/2``: ``kappa_e`` and ``nu``
are not separately determined.  The even model is fitted in ``X_a`` (2 parameters with ``delta``) and reported
with ``kappa_e = 2 X_a`` at ``nu = 0``, ``nu``'s error inf and a warning saying so.
``odd``: ``(kappa, theta, nu, delta)``: the odd coupling drives ``d_theta``, and both rows of the screening matrix
(so ``kappa_e``, ``kappa_o`` and ``nu``) enter.

Variable projection
-------------------
For fixed nonlinear parameters the best ``delta`` of each group is the weighted least-squares ratio
``delta = sum w^2 g y / sum w^2 g^2`` over the group's bins; the local fits minimise the projected residual
``w (y - delta(x) g(x))`` over ``x = (kappa_e, kappa_o, nu)`` in the reference units of
:class:`~oddgrowth.analysis.fit.problem.Problem` (shared screening in grain units across samples).  The model is
:func:`~oddgrowth.numerics.inclusion.inclusion_response` (the evaluator without its condition estimate, ~0.4 ms a
call); the full condition (:func:`~oddgrowth.numerics.inclusion.inclusion_profile`) is taken at each optimum only.
Errors: the curvature of the full residual in ``(x, delta_1, ...)`` (for a separable least-squares problem the
marginal errors of ``x`` equal those of the projected problem).

Search (:class:`InclusionScan`)
-------------------------------
The unit responses on a grid are computed once per problem and reused by every data set (the data, its null
replicates, its mirror image): ``chi2(x) = yy - sum_groups (g.Wy)^2/(g.Wg)`` is a matrix-vector product.
Even: ``X_a`` over the sphere's even grid (negative ``X_a``: ``theta = pi``), best grid points polished by Brent.
Odd: ``sqrt(kappa r_out^2)`` in steps of :data:`ODD_S_STEP` up to the searched range
(:data:`~oddgrowth.analysis.fit.search.KAPPA_HAT_MAX`), ``theta`` in steps of :data:`ODD_THETA_STEPS` over
``(-pi, pi]`` (the responses at ``-theta`` are the mirror images of those at ``theta``: ``d_theta`` flips), ``nu``
on :data:`ODD_NU`; the :data:`N_ODD_STARTS` best grid local minima and the even optimum start local fits.
Resonances of the annulus wall system: grid points the evaluator cannot solve are skipped; an optimum whose full
condition exceeds :data:`~oddgrowth.analysis.fit.branches.NEAR_RESONANCE_CONDITION` is flagged ``"resonance"``.
"""

from __future__ import annotations

import contextlib
import functools
import math

import numpy as np
from scipy import optimize

from ...numerics.inclusion import inclusion_profile, inclusion_response
from ...numerics.regimes import RESONANCE_CONDITION_LIMIT
from ...theory.errors import ResonanceError
from ...theory.growth import GrowthField
from ...theory.growth.inclusion import Inclusion
from .branches import NEAR_RESONANCE_CONDITION
from .chirality import LOCAL_NULL_NFEV, N_NULL, _likelihood_ratio_test, check_local_nfev, check_workers
from .fields import _with_scene, scene_fields
from .models import AGREE_CHI2, RANGE_END, _nu_bound_warnings, _screening_params, polish_starts
from .problem import RESONANT_RESIDUAL, Problem
from .results import COVARIANCE_SCALING, FitResult, ModelFit, covariance, information, unique
from .search import BRENT_XTOL, EVEN_Y, EVEN_Z_STEP, KAPPA_HAT_MAX, MAX_NFEV, Z_MAX
from .verdict import MIN_BINS, verdict

__all__ = ["N_ODD_STARTS", "ODD_NU", "ODD_S_STEP", "ODD_THETA_STEPS", "InclusionProblem", "InclusionScan",
           "fit_inclusion", "is_inclusion"]

#: Odd grid: step in ``s = sqrt(kappa r_out^2)``.  The annulus' resonances are ``~pi/(1 - r_in/r_out)`` apart in
#: the eigenvalues' ``Z`` (about ``pi`` for a small inclusion), so ~4 points a branch; the local fits do the rest.
ODD_S_STEP = 0.75
#: Odd grid: ``theta`` steps over ``[0, pi]`` (15 degrees; mirrored to ``(-pi, 0)``).
ODD_THETA_STEPS = 12
#: Odd grid: ``nu`` values (the local fits move ``nu`` freely in (-1, 1)).
ODD_NU = (-0.6, -0.2, 0.2, 0.5, 0.8)
#: Local fits started from the best grid local minima (plus the even optimum).
N_ODD_STARTS = 8
#: Grid minima whose chi2 exceeds the best by more than this (relative, at least absolute 1) start no local fit.
START_CHI2 = 5.0
#: Even search: grid local minima polished by Brent.
N_EVEN_POLISH = 4
#: Null replicates: the replicate's best odd grid minima refitted locally (with the data's optima).
N_NULL_GRID_STARTS = 3
#: Relative step of the difference Jacobians (``~sqrt(eps)`` for the forward differences of the local fits; the
#: central ones of the errors then are accurate to ``~1e-9``, far below the errors they give).
JACOBIAN_STEP = 1e-7
#: Grid responses kept per process (one per group geometry, bins and wall: the data, its replicates, its mirror).
SCAN_CACHE_SIZE = 16


def is_inclusion(field: GrowthField | None) -> bool:
    """Whether ``field`` is an inflated inclusion (fitted here, not by :mod:`~oddgrowth.analysis.fit.fields`)."""
    return isinstance(field, Inclusion)


def _unit(u: np.ndarray, kappa_hat: float, theta: float, nu: float, u_in: float, inner: str, wall: str):
    """``(d_r, d_theta)`` per unit ``delta`` at ``u``; :class:`ResonanceError` where the wall system is singular."""
    d_r, d_t, amplification = inclusion_response(u, kappa_hat, theta, nu, u_in, inner=inner, wall=wall)
    if not amplification <= RESONANCE_CONDITION_LIMIT or not (np.all(np.isfinite(d_r)) and np.all(np.isfinite(d_t))):
        raise ResonanceError("resonance of the inclusion scene", mode="inclusion", omega=complex(math.nan),
                             condition=amplification)
    return d_r, d_t


class InclusionProblem(Problem):
    """The weighted residuals of inclusion samples, ``delta`` of each group projected out (module docstring).

    Parameters
    ----------
    samples : sequence of Sample
        Each with ``growth`` an :class:`~oddgrowth.theory.growth.inclusion.Inclusion` and its own ``r_out``
        (or the fit's); bins in ``[r_in, r_out]``.
    r_out : float, optional
        Default disk radius.
    wall : {"clamped", "sliding"}
        The outer wall (the inner condition is each field's ``inner``).
    """

    def __init__(self, samples, r_out=None, *, wall: str = "clamped"):
        samples = list(samples)
        fields = scene_fields(samples, None, r_out)
        for s, f in zip(samples, fields):
            if not is_inclusion(f):
                raise ValueError(f"{s.name}: the {f.name} field is not an inclusion; samples of one fit are all "
                                 "inclusions or none")
        super().__init__([_with_scene(s, f) for s, f in zip(samples, fields)], wall=wall)
        self.samples, self.fields = samples, fields
        self.closed_form = False
        self.source = "none"
        self.R = math.nan
        groups: dict = {}
        for i, (f, sc) in enumerate(zip(fields, self.scales)):
            groups.setdefault((f.to_json(), float(f.r_out), sc), []).append(i)
        starts = np.concatenate([[0], np.cumsum(self.sizes)]).astype(int)
        self.groups = []
        self.row_group = np.zeros(self.n, dtype=int)
        for g, ((_, ri, sc), members) in enumerate(groups.items()):
            field = fields[members[0]]
            u = np.concatenate([samples[i].r / ri for i in members])
            rows_r = np.concatenate([2 * starts[i] + np.arange(self.sizes[i]) for i in members]).astype(int)
            rows_t = np.concatenate([2 * starts[i] + self.sizes[i] + np.arange(self.sizes[i])
                                     for i in members]).astype(int)
            self.groups.append((u, rows_r, rows_t, field, ri, sc))
            self.row_group[rows_r] = g
            self.row_group[rows_t] = g
        self.n_groups = len(self.groups)
        self._last: tuple = (None, None)

    # ---- the model ------------------------------------------------------------------------------------------
    def unit(self, x) -> np.ndarray:
        """The response per unit ``delta`` of every group at ``x = (kappa_e, kappa_o, nu)`` (reference units): ``[n]``.

        Raises :class:`~oddgrowth.theory.errors.ResonanceError` where a group's wall system is singular.
        """
        key = np.asarray(x, dtype=float).tobytes()
        if self._last[0] == key:
            return self._last[1]
        ke, ko, nu = (float(v) for v in x)
        out = np.empty(self.n)
        for u, rows_r, rows_t, field, ri, sc in self.groups:
            kh = sc * math.hypot(ke, ko)
            out[rows_r], out[rows_t] = _unit(u, kh, math.atan2(ko, ke), nu, field.r_in / ri, field.inner, self.wall)
        self._last = (key, out)
        return out

    def deltas(self, g: np.ndarray, y: np.ndarray | None = None) -> np.ndarray:
        """The best ``delta`` of each group for unit responses ``g`` and data ``y`` (default: the problem's)."""
        y = self.y if y is None else y
        w2 = self.w * self.w
        num = np.bincount(self.row_group, weights=w2 * g * y, minlength=self.n_groups)
        den = np.bincount(self.row_group, weights=w2 * g * g, minlength=self.n_groups)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(den > 0, num / den, 0.0)

    def model(self, kappa_e_hat, kappa_o_hat, nu):
        """The model at ``x`` with each group's ``delta`` projected on the data; ResonanceError at a resonance."""
        g = self.unit((kappa_e_hat, kappa_o_hat, nu))
        return g * self.deltas(g)[self.row_group]

    def model_with(self, x, deltas) -> np.ndarray:
        """The model at ``x`` with the given ``delta`` of each group."""
        return self.unit(x) * np.asarray(deltas, dtype=float)[self.row_group]

    def model_jacobian(self, x):
        """``d model / d x`` of the projected model for the local fits: forward differences (half the cost of
        central ones; their ``~1e-7`` relative error only slows Levenberg-Marquardt's last steps, and the reported
        errors use the central differences of :meth:`full_jacobian`); the step in ``nu`` stays in (-1, 1)."""
        x = np.asarray(x, dtype=float)
        base = self.model(*x)
        cols = []
        for i, h in enumerate(self._steps(x)):
            hi = x.copy()  # the screening steps follow the signs of x: the mirror image (kappa_o -> -kappa_o) exactly
            hi[i] += (math.copysign(h, x[i]) if i < 2 else h if x[2] + h < 1 else -h)
            cols.append((self.model(*hi) - base) / (hi[i] - x[i]))
        return np.array(cols).T

    @staticmethod
    def _steps(x):
        """Difference steps: :data:`JACOBIAN_STEP` relative (absolute below 1), ``nu``'s inside (-1, 1)."""
        h = JACOBIAN_STEP
        return [h * max(abs(x[0]), 1.0), h * max(abs(x[1]), 1.0), min(h, 0.5 * (1.0 - abs(x[2])))]

    def full_jacobian(self, x, deltas) -> np.ndarray:
        """``d model / d (kappa_e, kappa_o, nu, delta_1, ...)`` at fixed ``deltas``: ``[n, 3 + groups]``."""
        x = np.asarray(x, dtype=float)
        d = np.asarray(deltas, dtype=float)[self.row_group]
        cols = []
        for i, h in enumerate(self._steps(x)):
            hi, lo = x.copy(), x.copy()
            hi[i] += h
            lo[i] -= h
            cols.append(d * (self.unit(hi) - self.unit(lo)) / (2 * h))
        g = self.unit(x)
        cols.extend(np.where(self.row_group == k, g, 0.0) for k in range(self.n_groups))
        return np.array(cols).T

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

    def elastic_base(self) -> np.ndarray:
        """The unit response at ``kappa = 0`` (``[n]``: the geometry alone)."""
        return self.unit((0.0, 0.0, 0.0))

    def condition(self, x) -> float:
        """The largest full condition (:func:`~oddgrowth.numerics.inclusion.inclusion_profile`) over the groups."""
        ke, ko, nu = (float(v) for v in x)
        worst = 1.0
        for u, _, _, field, ri, sc in self.groups:
            cond = inclusion_profile(u[:1], sc * math.hypot(ke, ko), math.atan2(ko, ke), nu, field.r_in / ri,
                                     inner=field.inner, wall=self.wall)[3]
            worst = max(worst, float(cond))
        return worst if math.isfinite(worst) else math.inf

    def with_data(self, y: np.ndarray) -> InclusionProblem:
        copy = object.__new__(InclusionProblem)
        copy.__dict__.update(self.__dict__)
        copy.y = np.asarray(y, dtype=float)
        return copy

    def imposed(self) -> np.ndarray:
        """The imposed ``delta`` of each group."""
        return np.array([float(g[3].delta) for g in self.groups])

    def scene(self) -> dict:
        """What the fit result records of the scene."""
        return {"wall": self.wall, "source": "none", "growth": [f.to_dict() for f in self.fields],
                "model_by_field": {g[3].describe(): "closed form (scaled Bessel basis), delta projected out"
                                   for g in self.groups},
                "search": f"grids (even: X_a; odd: sqrt(kappa r_out^2) step {ODD_S_STEP} to {KAPPA_HAT_MAX:g}, "
                          f"theta step {180 / ODD_THETA_STEPS:g} deg, nu {list(ODD_NU)}), then Levenberg-Marquardt "
                          "on the projected residual (central-difference Jacobians)"}


# --------------------------------------------------------------------------------------------------------------
# grids
# --------------------------------------------------------------------------------------------------------------
def _even_X() -> np.ndarray:
    """The even grid of ``X_a`` (reference units): the sphere's (:mod:`~oddgrowth.analysis.fit.search`)."""
    Z = np.arange(EVEN_Z_STEP, Z_MAX + 1e-9, EVEN_Z_STEP)
    return np.concatenate([-(EVEN_Y[::-1] ** 2), Z**2])


def _odd_points() -> np.ndarray:
    """The odd grid's half ``theta in [0, pi]``: ``[k, 3]`` of ``(s, theta, nu)`` in index order."""
    s = np.arange(ODD_S_STEP, math.sqrt(KAPPA_HAT_MAX) + 1e-9, ODD_S_STEP)
    theta = np.linspace(0.0, math.pi, ODD_THETA_STEPS + 1)
    S, T, N = np.meshgrid(s, theta, np.array(ODD_NU), indexing="ij")
    return np.stack([S.ravel(), T.ravel(), N.ravel()], axis=1)


def _even_x(X_a: float) -> np.ndarray:
    """``(kappa_e, 0, 0)``: the even point of eigenvalue ``X_a`` at ``nu = 0``."""
    return np.array([2.0 * X_a, 0.0, 0.0])


def _odd_x(s: float, theta: float, nu: float) -> np.ndarray:
    return np.array([s * s * math.cos(theta), s * s * math.sin(theta), nu])


def _responses(problem: InclusionProblem, xs) -> np.ndarray:
    """Unit responses ``[k, n]`` at the points ``xs`` (NaN rows where the wall system is singular)."""
    out = np.full((len(xs), problem.n), np.nan)
    for k, x in enumerate(xs):
        with contextlib.suppress(ResonanceError):
            out[k] = problem.unit(x)
    return out


@functools.lru_cache(maxsize=SCAN_CACHE_SIZE)
def _cached_grids(key: bytes, problem_ref):
    problem = problem_ref()
    even = _responses(problem, [_even_x(X) for X in _even_X()])
    pts = _odd_points()
    half = _responses(problem, [_odd_x(*p) for p in pts])
    return even, half


class InclusionScan:
    """The grid responses of one :class:`InclusionProblem` and the chi2 of any data on them (module docstring)."""

    def __init__(self, problem: InclusionProblem):
        self.problem = problem
        key = b"".join([problem.wall.encode(), problem.row_group.tobytes(),
                        *(g[0].tobytes() + g[3].to_json().encode() + np.float64(g[4] * g[5]).tobytes()
                          for g in problem.groups)])
        holder = _Holder(problem)
        even, half = _cached_grids(key, holder)
        self.even_X = _even_X()
        self.even_G = even
        pts = _odd_points()
        # mirror: theta -> -theta flips d_theta (rows_t) exactly; theta = 0 and pi are their own mirror images
        inner = (pts[:, 1] > 0) & (pts[:, 1] < math.pi)
        flip = np.ones(problem.n)
        flip[np.concatenate([g[2] for g in problem.groups])] = -1.0
        mirrored = pts[inner] * np.array([1.0, -1.0, 1.0])
        self.odd_pts = np.concatenate([pts, mirrored])
        self.odd_G = np.concatenate([half, half[inner] * flip[None, :]])
        self._even_W = self._weighted(self.even_G)
        self._odd_W = self._weighted(self.odd_G)
        # neighbours on the (s, theta, nu) index grid (theta periodic through the mirror)
        self._shape = (np.unique(pts[:, 0]).size, ODD_THETA_STEPS + 1, len(ODD_NU))

    def _weighted(self, G: np.ndarray):
        p = self.problem
        Gw = np.nan_to_num(G) * p.w[None, :]
        bad = ~np.all(np.isfinite(G), axis=1)
        dens = np.stack([np.sum(Gw[:, p.row_group == k] ** 2, axis=1) for k in range(p.n_groups)], axis=1)
        return Gw, dens, bad

    def _chi2(self, weighted, y: np.ndarray) -> np.ndarray:
        p = self.problem
        Gw, dens, bad = weighted
        yw = y * p.w
        out = np.full(Gw.shape[0], float(yw @ yw))
        for k in range(p.n_groups):
            cols = p.row_group == k
            num = Gw[:, cols] @ yw[cols]
            with np.errstate(invalid="ignore", divide="ignore"):
                out -= np.where(dens[:, k] > 0, num * num / dens[:, k], 0.0)
        out[bad] = np.inf
        return out

    def even_chi2(self, y) -> np.ndarray:
        return self._chi2(self._even_W, y)

    def odd_chi2(self, y) -> np.ndarray:
        return self._chi2(self._odd_W, y)

    def odd_minima(self, y, n: int) -> list:
        """The ``n`` best local minima of the odd grid (no lower neighbour): ``[(chi2, x)]``."""
        chi2 = self.odd_chi2(y)
        ns, nt, nn = self._shape
        half = chi2[: ns * nt * nn].reshape(ns, nt, nn)
        mirror = chi2[ns * nt * nn :].reshape(ns, nt - 2, nn)
        full = np.concatenate([mirror[:, ::-1], half], axis=1)  # theta from -pi + step to pi
        pad = np.pad(full, 1, mode="constant", constant_values=np.inf)
        pad[:, 0, :], pad[:, -1, :] = pad[:, -2, :], pad[:, 1, :]  # theta periodic
        centre = pad[1:-1, 1:-1, 1:-1]
        is_min = np.isfinite(centre)
        for ds in (-1, 0, 1):
            for dt in (-1, 0, 1):
                for dn in (-1, 0, 1):
                    if ds or dt or dn:
                        is_min &= centre <= pad[1 + ds : pad.shape[0] - 1 + ds, 1 + dt : pad.shape[1] - 1 + dt,
                                                1 + dn : pad.shape[2] - 1 + dn]
        s_vals = np.unique(self.odd_pts[:, 0])
        grid = np.linspace(0.0, math.pi, nt)
        thetas = np.concatenate([-grid[1:-1][::-1], grid])
        idx = np.argwhere(is_min)
        found = sorted(((float(centre[tuple(i)]), _odd_x(s_vals[i[0]], thetas[i[1]], ODD_NU[i[2]])) for i in idx),
                       key=lambda f: f[0])
        if not found:
            return []
        best = found[0][0]
        return [f for f in found if f[0] <= best + START_CHI2 * max(1.0, best)][:n]


class _Holder:
    """A hashable handle on the problem whose grids are computed (the cache key is the geometry, not the object)."""

    def __init__(self, problem):
        self.problem = problem

    def __call__(self):
        return self.problem

    def __hash__(self):
        return 0

    def __eq__(self, other):
        return isinstance(other, _Holder)


# --------------------------------------------------------------------------------------------------------------
# the models
# --------------------------------------------------------------------------------------------------------------
def _projected_chi2(problem: InclusionProblem, x, y=None) -> float:
    y = problem.y if y is None else y
    try:
        g = problem.unit(x)
    except ResonanceError:
        return math.inf
    r = (g * problem.deltas(g, y)[problem.row_group] - y) * problem.w
    return float(r @ r)


def _delta_params(problem: InclusionProblem, deltas, sd) -> tuple[dict, dict]:
    params, stderr = {}, {}
    imposed = problem.imposed()
    names = ["delta"] if problem.n_groups == 1 else [f"delta_{k}" for k in range(problem.n_groups)]
    for name, d, e, d0 in zip(names, deltas, sd, imposed):
        params[name], stderr[name] = float(d), float(e)
        params[f"{name}_imposed"], stderr[f"{name}_imposed"] = float(d0), 0.0
        params[f"{name}_ratio"], stderr[f"{name}_ratio"] = float(d / d0), float(e / abs(d0))
    return params, stderr


def fit_elastic_inclusion(problem: InclusionProblem) -> ModelFit:
    """``delta`` of each group by closed-form weighted least squares on the ``kappa = 0`` response (no ``nu``)."""
    g = problem.elastic_base()
    deltas = problem.deltas(g)
    r = (g * deltas[problem.row_group] - problem.y) * problem.w
    chi2 = float(r @ r)
    k = problem.n_groups
    dof = problem.n - k
    J = np.array([np.where(problem.row_group == j, g, 0.0) * problem.w for j in range(k)]).T
    cov, sd, corr = covariance(J, chi2, dof)
    params, stderr = _delta_params(problem, deltas, sd)
    aic, bic = information(chi2, k, problem.n)
    return ModelFit("elastic", params, stderr, corr, chi2, dof, aic, bic, True,
                    message="closed-form linear least squares (delta; the kappa = 0 response has no nu)",
                    covariance=cov, covariance_names=tuple(n for n in params if not n.endswith(("_imposed", "_ratio"))),
                    error_method="closed form: scale/(g.g)")


def _report(problem: InclusionProblem, name: str, x, chi2: float, *, converged: bool, message: str, n_starts: int,
            n_agree: int, branches: list, extra_warnings=()) -> ModelFit:
    """A :class:`ModelFit` of the even or odd model at ``x`` (``delta`` projected): curvature errors, flags."""
    x = np.asarray(x, dtype=float)
    deltas = problem.deltas(problem.unit(x))
    J = problem.full_jacobian(x, deltas) * problem.w[:, None]
    warnings = list(extra_warnings)
    if name == "even":
        # only X_a = kappa_e (1 - nu)/2 enters: columns X_a (at nu = 0: d/dX_a = 2 d/dkappa_e) and the deltas
        J = np.concatenate([2.0 * J[:, :1], J[:, 3:]], axis=1)
        k = 1 + problem.n_groups
        nu_at_bound = False
    else:
        J = np.concatenate([J[:, :3], J[:, 3:]], axis=1)
        k = 3 + problem.n_groups
        nu_at_bound = bool(_nu_bound_warnings(name, float(x[2])))
    dof = problem.n - k
    fixed = [False] * k
    if name == "odd":
        fixed[2] = nu_at_bound
    cov, sd, corr = covariance(J, chi2, dof, fixed=fixed)
    cov3 = np.zeros((2, 2))
    if name == "even":
        cov3[0, 0] = 4.0 * cov[0, 0]
    else:
        cov3[:, :] = cov[:2, :2]
    condition = problem.condition(x)
    resonant = not condition <= NEAR_RESONANCE_CONDITION
    if resonant:
        warnings.append(f"{name}: next to a resonance of the annulus: errors unreliable (condition {condition:.3g})")
    params, stderr = _screening_params(problem, float(x[0]), float(x[1]), cov3)
    params["nu"] = float(x[2])
    if name == "even":
        stderr["nu"] = math.inf
        X_a = float(x[0]) / 2.0
        params["X_a"], stderr["X_a"] = X_a, float(sd[0])
        warnings.append("even: only kappa_e (1 - nu)/2 enters the inclusion's even response (d_theta = 0): nu is not "
                        "determined; kappa_e is given at nu = 0")
        names: tuple[str, ...] = ("X_a",)
    else:
        stderr["nu"] = float(sd[2])
        warnings += _nu_bound_warnings(name, float(x[2]))
        names = ("kappa_e", "kappa_o", "nu")
    dp, ds = _delta_params(problem, deltas, sd[-problem.n_groups:])
    params.update(dp)
    stderr.update(ds)
    k_hat = math.hypot(x[0], x[1])
    flags = (["resonance"] if resonant else []) + (["nu_bound"] if nu_at_bound else [])
    if k_hat > KAPPA_HAT_MAX * (1 + 1e-9):
        warnings.append(f"{name}: kappa r_out^2 = {k_hat:.4g} is beyond the searched range {KAPPA_HAT_MAX:g}")
        flags.append("beyond_range")
    elif k_hat > KAPPA_HAT_MAX * (1 - RANGE_END):
        warnings.append(f"{name}: kappa r_out^2 = {k_hat:.4g} is at the end of the searched range {KAPPA_HAT_MAX:g}")
        flags.append("range_end")
    if not converged:
        warnings.append(f"{name}: the optimiser did not converge ({message})")
        flags.append("not_converged")
    aic, bic = information(chi2, k, problem.n)
    delta_names = tuple(n for n in dp if not n.endswith(("_imposed", "_ratio")))
    return ModelFit(name, params, stderr, corr, chi2, dof, aic, bic, converged, n_starts=n_starts, n_agree=n_agree,
                    message=message, warnings=warnings, covariance=cov, covariance_names=names + delta_names,
                    branches=branches, condition=float(condition), flags=flags)


def _polish_even(problem: InclusionProblem, X: np.ndarray, k: int, y) -> tuple[float, float]:
    """Brent on ``X_a`` between the grid neighbours of grid point ``k``: ``(chi2, X_a)``."""
    lo, hi = X[max(k - 1, 0)], X[min(k + 1, X.size - 1)]
    f = lambda t: _projected_chi2(problem, _even_x(t), y)  # noqa: E731
    res = optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded",
                                   options={"xatol": BRENT_XTOL * (1 + abs(X[k]))})
    best = float(res.x)
    return f(best), best


def search_even(problem: InclusionProblem, scan: InclusionScan, y=None, *, polish: bool = True):
    """``(x, chi2, branches)`` of the even model: the grid in ``X_a``, its best local minima polished by Brent."""
    y = problem.y if y is None else y
    chi2 = scan.even_chi2(y)
    X = scan.even_X
    pad = np.concatenate([[np.inf], chi2, [np.inf]])
    minima = np.flatnonzero(np.isfinite(chi2) & (chi2 <= pad[:-2]) & (chi2 <= pad[2:]))
    minima = minima[np.argsort(chi2[minima])][:N_EVEN_POLISH]
    if minima.size == 0:
        raise ValueError("the inclusion's even model cannot be evaluated on any grid point")
    branches: list[dict] = []
    for k in minima:
        c, Xa = _polish_even(problem, X, int(k), y) if polish else (float(chi2[k]), float(X[k]))
        branches.append({"x": _even_x(Xa), "chi2": c, "polished": polish})
    branches.sort(key=lambda b: float(b["chi2"]))
    return branches[0]["x"], branches[0]["chi2"], branches


def search_odd(problem: InclusionProblem, scan: InclusionScan, y=None, *, starts=(), n_grid: int = N_ODD_STARTS,
               max_nfev: int = MAX_NFEV):
    """``(x, chi2, runs, best_res)`` of the odd model: local fits from the best grid minima and ``starts``."""
    y = problem.y if y is None else y
    target = problem if y is problem.y else problem.with_data(y)
    x0s = [x for _, x in scan.odd_minima(y, n_grid)] + [np.asarray(s, dtype=float) for s in starts]
    runs, (chi2, x, res) = polish_starts(target, x0s, max_nfev=max_nfev)
    return x, chi2, runs, res


def _listing(problem: InclusionProblem, runs) -> list:
    out = []
    for chi2, x, _ in runs[:N_ODD_STARTS]:
        kh, th = math.hypot(x[0], x[1]), math.atan2(x[1], x[0])
        out.append({"branch": f"kappa r_out^2 = {kh:.4g}, theta = {th:.3g}, nu = {x[2]:.3g}",
                    "x": [float(v) for v in x],
                    "chi2": float(chi2), "polished": True,
                    "kappa_r_out2": float(math.hypot(x[0], x[1])), "theta": float(math.atan2(x[1], x[0])),
                    "nu": float(x[2])})
    return out


def fit_inclusion(samples, *, r_out: float | None = None, wall: str = "clamped", null_replicates: int = N_NULL,
                  ensemble: dict | None = None, seed: int = 0, workers: int = 1,
                  local_null_nfev: int = LOCAL_NULL_NFEV) -> FitResult:
    """Fit the three nested models of the inclusion scene jointly to ``samples`` (module docstring).

    Parameters as :func:`~.fit_profiles.fit_samples` (which calls this for inclusion samples).  The
    chirality test is the likelihood ratio of odd against even, calibrated by null replicates (the even fit plus the
    deviation of each sector-bootstrap replicate, or parametric ones), each refitted on the grids and locally
    (``local_null_nfev`` evaluations a start).
    """

    local_null_nfev = check_local_nfev(local_null_nfev)
    workers = check_workers(workers)
    problem = InclusionProblem(samples, r_out, wall=wall)
    n_bins = sum(problem.sizes)
    if n_bins < MIN_BINS:
        raise ValueError(f"{n_bins} bins; need at least {MIN_BINS} (more bins than the 3 parameters of the odd model)")
    rng = np.random.default_rng(seed)
    scan = InclusionScan(problem)
    elastic = fit_elastic_inclusion(problem)
    x_e, c_e, even_branches = search_even(problem, scan)
    even = _report(problem, "even", x_e, c_e, converged=True, message="Brent on X_a from the grid",
                   n_starts=len(even_branches),
                   n_agree=sum(b["chi2"] <= c_e + AGREE_CHI2 * max(1.0, c_e) for b in even_branches),
                   branches=[{"branch": f"X_a = {b['x'][0] / 2:.4g}", "x": [float(v) for v in b["x"]],
                              "chi2": float(b["chi2"]), "polished": b["polished"],
                              "X_a": float(b["x"][0] / 2)} for b in even_branches])
    x_o, c_o, runs, res = search_odd(problem, scan, starts=[x_e])
    if c_e < c_o:  # the even optimum is a point of the odd model: never report an odd fit worse than it
        x_o, c_o = x_e.copy(), c_e
    n_agree = sum(c <= c_o + AGREE_CHI2 * max(1.0, c_o) for c, _, _ in runs)
    odd = _report(problem, "odd", x_o, c_o, converged=bool(res.success and res.status > 0), message=str(res.message),
                  n_starts=len(runs), n_agree=int(n_agree), branches=_listing(problem, runs))

    def refit(y):
        _, ce, _ = search_even(problem, scan, y, polish=False)
        _, co, _, _ = search_odd(problem, scan, y, starts=[x_o, x_e], n_grid=N_NULL_GRID_STARTS,
                                 max_nfev=local_null_nfev)
        return ce, co

    chirality = _likelihood_ratio_test(problem, refit, x_e, c_e, c_o, odd.dof, null_replicates, rng,
                                       ", refitted on the grids and locally", workers)
    chirality, model, notes, units = verdict(elastic, even, odd, chirality, ensemble=ensemble,
                                             n_samples=len(problem.samples), grain_units=problem.grain_units)
    return FitResult(elastic, even, odd, model, chirality, problem.n, n_bins, COVARIANCE_SCALING,
                     unique(odd.warnings + even.warnings + elastic.warnings + notes), R=math.nan,
                     r_out=float(problem.r_out), units=units, scene=problem.scene())
