r"""The global search of a fit: the closed-form elastic fit and the multistart odd-model fit.

Strategy (deterministic), for a landscape that is multimodal (Bessel oscillations, resonances, the
double root):

1. *Pair scan* (variable projection): for real eigenvalues the field is a linear combination of two
   mode shapes ``J1(Z u) - u J1(Z)``; with the amplitudes free, chi2 over all pairs of a grid of mode
   frequencies ``Z = omega r_out`` (and over complex pairs) costs one Bessel evaluation per grid value.
   The local minima of that relaxed chi2 are the candidates.
2. *Exact model on the candidates*: at each candidate's eigenvalues the exact model is scanned over
   ``nu`` and the sign of ``kappa_o`` (:func:`_best_on_eigenvalues`, vector arithmetic only).
3. *Local fits*: Levenberg-Marquardt (MINPACK) with analytic Jacobians
   (:meth:`~oddgrowth.analysis.fit_model.Problem.model_jacobian`) from the elastic optimum, the
   :data:`N_REFINE` best candidates by exact chi2 and the :data:`N_RELAXED` best by relaxed chi2.
   Starts that end within :data:`AGREE_CHI2` of the best chi2 are counted as agreeing.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import optimize, special

from ..numerics import _generated as gen
from ..numerics.array_cache import cache_on_array
from ..numerics.bessel_solution import modal_coefficients
from .fit_model import Problem
from .fit_results import ModelFit, covariance, information

__all__ = ["KAPPA_HAT_MAX", "fit_elastic", "fit_odd"]

#: Upper bound of ``kappa r_out^2``: ``omega r_out <= 100``, i.e. at most ~16
#: wavelengths across the disk, more than 50 bins resolve.
KAPPA_HAT_MAX = 1e4
#: Global stage (variable projection).  For real eigenvalues the field is a linear combination of two
#: mode shapes, ``d = c1 b(X1; u) + c2 b(X2; u)`` per component, ``b(X; u) = J1(Z u) - u J1(Z)``,
#: ``Z = sqrt(X) = omega r_out``; for a complex pair it lies in the span of ``Re b``, ``Im b``.  With the
#: amplitudes free, chi2 over every pair of a 1-D grid of ``Z`` costs one Bessel evaluation per grid value
#: and a 2x2 solve per pair.  chi2 oscillates in ``Z`` with minima ~pi apart: step ``GRID_Z_STEP`` (real
#: and the real part of complex ``Z``) up to ``GRID_Z_MAX`` (``kappa r_out^2`` up to ~1000-5000).
GRID_Z_STEP = 0.5
GRID_Z_MAX = 35.0
#: Imaginary ``Z = i y`` (both eigenvalues negative): non-oscillatory, a coarse grid suffices.
GRID_Y = np.array([0.5, 1.0, 2.0, 3.5, 5.0, 7.5, 11.0, 16.0, 24.0, 35.0])
#: Complex ``Z = a + ib``: real part on the ``GRID_Z_STEP`` grid up to ``GRID_Z_COMPLEX_MAX``, imaginary part
#: coarse (the shapes vary smoothly with the decay rate b).
GRID_Z_IMAG = np.array([0.3, 1.0, 2.2, 4.0])
GRID_Z_COMPLEX_MAX = 25.0
#: Candidate eigenvalue pairs (local minima of the pair scan, best first) passed to the exact-model scan.
N_CANDIDATES = 24

_GRID_Z_REAL = np.arange(GRID_Z_STEP, GRID_Z_MAX + 1e-9, GRID_Z_STEP)
_GRID_Z_COMPLEX = (_GRID_Z_REAL[_GRID_Z_REAL <= GRID_Z_COMPLEX_MAX][:, None] + 1j * GRID_Z_IMAG[None, :]).ravel()
#: Local fits start from the elastic optimum, the N_REFINE best grid candidates by exact chi2 and the
#: N_RELAXED best by relaxed chi2.
N_REFINE = 2
N_RELAXED = 2
#: Local refinement tolerances (relative change of the parameters / of chi2): a chi2 change of
#: 1e-8 chi2 is far below any statistically meaningful one (Delta chi2 ~ 1).
XTOL, FTOL, GTOL = 1e-8, 1e-8, 1e-8
MAX_NFEV = 60
POLISH_NFEV = 400
#: Starts whose final chi2 is within this of the best agree with the optimum.
AGREE_CHI2 = 1e-3
NU_BOUND = 1 - 1e-9
#: Radius grids whose grid mode shapes are kept: repeated fits on the same bins (bootstrap, ensembles)
#: reuse them.
SHAPE_CACHE_SIZE = 4


@cache_on_array(maxsize=SHAPE_CACHE_SIZE)
def _grid_mode_shapes(u: np.ndarray):
    """The three families of grid mode shapes (real, imaginary, complex ``Z``) for radii ``u``."""
    return (_mode_shapes(u, _GRID_Z_REAL, False), _mode_shapes(u, GRID_Y, True),
            _mode_shapes(u, _GRID_Z_COMPLEX, False))


def fit_elastic(problem: Problem) -> ModelFit:
    """Closed-form weighted least squares for ``a = 1 + nu`` (``d_theta`` model is 0)."""
    base = gen.elastic_displacement(problem.r, 0.0, problem.R, problem.r_out)  # (1 + nu) = 1
    f = problem.split(base, np.zeros_like(base)) * problem.w
    y = problem.y * problem.w
    ff = float(f @ f)
    a = float(f @ y) / ff
    warnings = []
    if not 0 < a < 2:
        warnings.append(f"elastic: 1 + nu = {a:.4g} lies outside (0, 2); nu clipped to the bound")
        a = min(max(a, 1 - NU_BOUND), 1 + NU_BOUND)
    chi2 = float(np.sum((a * f - y) ** 2))
    dof = problem.n - 1
    scale = max(1.0, chi2 / dof) if dof > 0 else 1.0
    aic, bic = information(chi2, 1, problem.n)
    return ModelFit("elastic", {"nu": a - 1}, {"nu": math.sqrt(scale / ff)}, np.ones((1, 1)), chi2, dof, aic,
                    bic, True, message="closed-form linear least squares", warnings=warnings,
                    covariance=np.array([[scale / ff]]), covariance_names=("nu",))


def _mode_shapes(u: np.ndarray, Zs: np.ndarray, imaginary: bool) -> np.ndarray:
    """Unit-norm mode shapes ``b = J1(Z u) - u J1(Z)`` for every ``Z`` in ``Zs``; shape ``[len(Zs), len(u)]``.

    ``b`` vanishes at ``u = 0`` and ``u = 1`` and never divides by ``J1(Z)`` (no resonance).  Real ``Zs``:
    ``j1``; ``imaginary``: ``Z = i y`` with ``i1e`` (``I1`` scaled by ``exp(-y)``); complex: ``jve``
    (scaled by ``exp(-|Im Z|)``).  Scale factors are irrelevant since amplitudes are free.
    """
    Z = np.asarray(Zs)[:, None]
    if imaginary:
        shapes = special.i1e(Z * u) * np.exp(Z * (u - 1.0)) - u * special.i1e(Z)
    elif np.iscomplexobj(Z):
        shapes = special.jve(1, Z * u) * np.exp(np.abs(Z.imag) * (u - 1.0)) - u * special.jve(1, Z)
    else:
        shapes = special.j1(Z * u) - u * special.j1(Z)
    norms = np.sqrt(np.sum(np.abs(shapes) ** 2, axis=1, keepdims=True))
    return shapes / np.where(norms > 0, norms, 1.0)


def _local_minima(surface: np.ndarray):
    """Indices ``(i, j)`` of the cells not larger than any of their (up to 8) finite neighbours."""
    padded = np.pad(surface, 1, constant_values=np.inf)
    core = padded[1:-1, 1:-1]
    is_min = np.isfinite(core)
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di or dj:
                is_min &= core <= padded[1 + di: padded.shape[0] - 1 + di, 1 + dj: padded.shape[1] - 1 + dj]
    return list(zip(*np.nonzero(is_min)))


def _pair_chi2(basis_r, basis_t, y_r, y_t, pairs):
    """chi2 of the best 2-function fit of each component for each ``(i, j)`` in ``pairs`` (vectorised).

    ``basis_*`` are weighted basis functions ``[k, m]``; returns ``[len(pairs)]``.
    """
    out = np.zeros(len(pairs))
    i, j = pairs[:, 0], pairs[:, 1]
    for basis, y in ((basis_r, y_r), (basis_t, y_t)):
        gram = basis @ basis.T
        proj = basis @ y
        a, b, c = gram[i, i], gram[i, j], gram[j, j]
        p, q = proj[i], proj[j]
        det = a * c - b * b
        with np.errstate(divide="ignore", invalid="ignore"):
            explained = (c * p * p - 2 * b * p * q + a * q * q) / det
        out += float(y @ y) - np.where(det > 1e-12 * a * c, explained, np.maximum(p * p / a, q * q / c))
    return out


#: ``nu`` values scanned for each candidate eigenvalue pair (step 0.025; the local fit refines).
_NU_SCAN = np.linspace(-0.95, 0.95, 77)


def _best_on_eigenvalues(problem, u_alpha_beta, trace_hat, det_hat, w_r, w_t, y_r, y_t):
    """The exact model's best ``(chi2, kappa_e, kappa_o, nu)`` among parameters with these eigenvalues.

    Fixing trace ``T`` and determinant ``D`` of ``A r_out^2`` fixes ``alpha(u)``, ``beta(u)``; the remaining
    freedom is ``nu`` (then ``kappa_e = 2T/(3 - nu)`` and ``kappa_o^2 = 2D/(1 - nu) - kappa_e^2``) and the
    sign of ``kappa_o``, scanned on ``_NU_SCAN`` with vector arithmetic only (no Bessel evaluation).
    """
    alpha, beta = u_alpha_beta
    nus = _NU_SCAN
    kappa_e = 2 * trace_hat / (3 - nus)
    ko2 = 2 * det_hat / (1 - nus) - kappa_e**2
    ok = ko2 >= 0
    if not np.any(ok):
        return None
    nus, kappa_e, kappa_o = nus[ok], kappa_e[ok], np.sqrt(ko2[ok])
    S = gen.response_prefactor(nus, problem.R, problem.r_out) * problem.r_out**2
    _, _, c_r, _ = gen.screening_cartesian(kappa_e, kappa_o, nus)
    model_r = S[:, None] * (alpha[None, :] + beta[None, :] * c_r[:, None])
    chi2_r = np.sum((model_r * w_r - y_r) ** 2, axis=1)
    best = None
    for sign in (1.0, -1.0):
        model_t = (S * sign * kappa_o)[:, None] * beta[None, :]
        chi2 = chi2_r + np.sum((model_t * w_t - y_t) ** 2, axis=1)
        k = int(np.argmin(chi2))
        if best is None or chi2[k] < best[0]:
            best = (float(chi2[k]), float(kappa_e[k]), float(sign * kappa_o[k]), float(nus[k]))
    return best


def _grid_starts(problem: Problem):
    """Starting points for the local fits, best first: ``[(chi2, kappa_e_hat, kappa_o_hat, nu)]``.

    1. Pair scan (see ``GRID_Z_STEP``): the local minima of the relaxed chi2 over each family's grid, the
       ``N_CANDIDATES`` lowest of them (local minima, not merely the lowest cells: chi2 is flat along
       the amplitude of a weak mode, and the lowest cells crowd one valley).
    2. For each, the exact model restricted to that trace and determinant (``alpha``, ``beta`` from
       :func:`~oddgrowth.numerics.bessel_solution.modal_coefficients`, once) is scanned over ``nu`` and
       the sign of ``kappa_o`` (:func:`_best_on_eigenvalues`): the starts carry true chi2 values.
    """
    u = problem.u
    rows_r, rows_t = problem.rows_r, problem.rows_t
    w_r, w_t = problem.w[rows_r], problem.w[rows_t]
    y_r, y_t = problem.y[rows_r] * w_r, problem.y[rows_t] * w_t

    candidates = []  # (relaxed chi2, trace_hat, det_hat) at the local minima of each family's chi2 surface
    real_shapes, imaginary_shapes, complex_shapes = _grid_mode_shapes(u)
    # real pairs, both positive (Z real) or both negative (Z imaginary): chi2 on the (i < j) grid
    for Zs, imaginary, shapes in ((_GRID_Z_REAL, False, real_shapes), (GRID_Y, True, imaginary_shapes)):
        n = len(Zs)
        i, j = np.triu_indices(n, k=1)
        surface = np.full((n, n), np.inf)
        surface[i, j] = _pair_chi2(shapes * w_r, shapes * w_t, y_r, y_t, np.stack([i, j], axis=1))
        X = -(Zs**2) if imaginary else Zs**2
        for a, b in _local_minima(surface):
            candidates.append((surface[a, b], X[a] + X[b], X[a] * X[b]))
    # complex pairs Z = a + ib: the span of Re b, Im b, all grid points at once
    shapes = complex_shapes  # [k, m] complex
    chi2 = np.zeros(len(_GRID_Z_COMPLEX))
    for w, y in ((w_r, y_r), (w_t, y_t)):
        re, im = shapes.real * w, shapes.imag * w
        a, b, c = np.sum(re * re, 1), np.sum(re * im, 1), np.sum(im * im, 1)
        p, q = re @ y, im @ y
        det = a * c - b * b
        with np.errstate(divide="ignore", invalid="ignore"):
            explained = np.where(det > 1e-12 * a * c, (c * p * p - 2 * b * p * q + a * q * q) / det, p * p / a)
        chi2 += float(y @ y) - explained
    X = _GRID_Z_COMPLEX**2
    surface = chi2.reshape(-1, GRID_Z_IMAG.size)
    for a, b in _local_minima(surface):
        k = a * GRID_Z_IMAG.size + b
        candidates.append((chi2[k], 2 * X[k].real, abs(X[k]) ** 2))
    candidates.sort()

    scored = []  # (exact chi2, kappa_e, kappa_o, nu, rank by relaxed chi2)
    for rank, (_, trace_hat, det_hat) in enumerate(candidates[:N_CANDIDATES]):
        alpha, beta, _, _ = modal_coefficients(u, trace_hat, det_hat)
        if alpha is None:  # resonant
            continue
        best = _best_on_eigenvalues(problem, (alpha, beta), trace_hat, det_hat, w_r, w_t, y_r, y_t)
        if best is not None:
            scored.append((*best, rank))
    # best by the exact model's chi2 first; then the best by the relaxed chi2, which a nearby J1 zero can
    # make look bad on the grid although its basin holds the optimum
    by_exact = sorted(scored)[:N_REFINE]
    by_relaxed = [s for s in sorted(scored, key=lambda s: s[4]) if s not in by_exact][:N_RELAXED]
    return [s[:4] for s in by_exact + by_relaxed]


def _from_free(p):
    """Free parameters ``(kappa_e, kappa_o, b)`` -> ``(kappa_e, kappa_o, nu)`` with ``nu = NU_BOUND tanh(b)``."""
    return np.array([p[0], p[1], NU_BOUND * math.tanh(p[2])])


def _free_scale(p):
    """Column scaling of the Jacobian for the change of variables: ``dnu/db = NU_BOUND (1 - tanh^2 b)``."""
    return np.array([1.0, 1.0, NU_BOUND * (1 - math.tanh(p[2]) ** 2)])


def fit_odd(problem: Problem, elastic: ModelFit) -> ModelFit:
    """Multi-start Levenberg-Marquardt in the Cartesian screening ``(kappa_e, kappa_o) r_out^2`` and ``nu``.

    The model is analytic in ``(kappa_e, kappa_o)`` (trace, determinant and the column of ``A`` are
    polynomials in them), so ``kappa = 0`` is an ordinary interior point, and uncertainties are computed
    there; ``kappa`` and ``theta`` and their errors follow by the polar transform.
    """
    lower = np.array([-KAPPA_HAT_MAX, -KAPPA_HAT_MAX, -NU_BOUND])
    upper = np.array([KAPPA_HAT_MAX, KAPPA_HAT_MAX, NU_BOUND])
    starts = [(0.0, 0.0, elastic.params["nu"])]
    starts += [(ke, ko, nu) for _, ke, ko, nu in _grid_starts(problem)]

    def local_fit(x0, max_nfev):
        """Levenberg-Marquardt (MINPACK) in ``(kappa_e, kappa_o, b)``, ``nu = NU_BOUND tanh(b)``: unconstrained."""
        nu0 = float(np.clip(x0[2], -0.999, 0.999)) / NU_BOUND
        p0 = np.array([x0[0], x0[1], math.atanh(nu0)])
        res = optimize.least_squares(lambda p: problem.residual(_from_free(p)), p0,
                                     jac=lambda p: problem.residual_jacobian(_from_free(p)) * _free_scale(p),
                                     method="lm", x_scale="jac", xtol=XTOL, ftol=FTOL, gtol=GTOL, max_nfev=max_nfev)
        res.x = _from_free(res.x)
        return res

    runs = [local_fit(np.clip(np.array(x0, dtype=float), lower, upper), MAX_NFEV) for x0 in starts]
    best = min(runs, key=lambda r: r.cost)
    if not best.success:  # polish the best start: the cap above only bounds the cost of poor starts
        best = local_fit(best.x, POLISH_NFEV)
        runs.append(best)
    chi2 = 2 * float(best.cost)
    n_agree = sum(2 * r.cost <= chi2 + AGREE_CHI2 * max(1.0, chi2) for r in runs)
    ke, ko, nu = (float(v) for v in best.x)
    dof = problem.n - 3
    J = problem.residual_jacobian(best.x)
    cov, sd, _ = covariance(J, chi2, dof)
    kappa_hat = math.hypot(ke, ko)
    theta = math.atan2(ko, ke)
    warnings = []
    converged = bool(best.success and best.status > 0)
    if not converged:
        warnings.append(f"odd: the optimiser did not converge ({best.message})")
    if kappa_hat > 0:
        # polar transform of the (kappa_e, kappa_o) covariance
        T = np.array([[ke / kappa_hat, ko / kappa_hat, 0.0], [-ko / kappa_hat**2, ke / kappa_hat**2, 0.0],
                      [0.0, 0.0, 1.0]])
        polar = T @ cov @ T.T
        sd_kappa, sd_theta = math.sqrt(max(polar[0, 0], 0.0)), math.sqrt(max(polar[1, 1], 0.0))
        psd = np.sqrt(np.clip(np.diag(polar), 0, None))
        with np.errstate(invalid="ignore", divide="ignore"):
            corr_polar = polar / np.outer(psd, psd)
    else:
        sd_kappa, sd_theta, corr_polar = math.hypot(sd[0], sd[1]), math.inf, np.full((3, 3), np.nan)
    if kappa_hat < 2 * sd_kappa:
        warnings.append(f"odd: kappa r_out^2 = {kappa_hat:.3g} is within 2 standard errors of 0; theta is "
                        "poorly determined (use kappa_e, kappa_o and their errors)")
    if abs(nu) >= NU_BOUND * (1 - 1e-6):
        warnings.append(f"odd: nu={nu:.6g} is at its bound")
    if max(abs(ke), abs(ko)) >= KAPPA_HAT_MAX * (1 - 1e-9):
        warnings.append(f"odd: kappa r_out^2 is at its upper bound {KAPPA_HAT_MAX:g}")
    aic, bic = information(chi2, 3, problem.n)
    r2 = problem.r_out**2
    return ModelFit(
        "odd",
        {"kappa": kappa_hat / r2, "theta": math.pi if theta == -math.pi else theta, "nu": nu,
         "kappa_e": ke / r2, "kappa_o": ko / r2},
        {"kappa": sd_kappa / r2, "theta": sd_theta, "nu": float(sd[2]), "kappa_e": float(sd[0]) / r2,
         "kappa_o": float(sd[1]) / r2},
        corr_polar, chi2, dof, aic, bic, converged, n_starts=len(runs), n_agree=int(n_agree),
        message=str(best.message), warnings=warnings,
        covariance=cov / np.array([r2, r2, 1.0])[:, None] / np.array([r2, r2, 1.0])[None, :],
        covariance_names=("kappa_e", "kappa_o", "nu"),
    )
