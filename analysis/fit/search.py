r"""The global search of a fit: elastic in closed form, ``even`` and ``odd`` branch by branch, then polish.

All three models share ``nu``; ``even`` adds ``kappa_e`` (``theta`` = 0 or pi: dipole screening without
chirality), ``odd`` adds ``kappa_o``.  Parameters are in reference units ``kappa r_ref^2``
(:mod:`oddgrowth.analysis.fit.problem`).

``even``
    With ``kappa_o = 0`` the screening matrix is diagonal and ``d_r = (1 + nu) sigma H(X_a; u)``,
    ``d_theta = 0``, with the single eigenvalue ``X_a = kappa_e r^2 (1 - nu)/2``: linear in ``1 + nu``,
    so for every ``X_a`` on a dense grid (:data:`EVEN_Z_STEP` in ``Z = sqrt(X_a)``, and negative
    ``X_a``) the best ``1 + nu`` is closed form.  The best grid point of every branch (between two
    resonances, :mod:`oddgrowth.analysis.fit.branches`) is polished by bounded Brent on ``Z`` inside the
    branch, and the best branch by Levenberg-Marquardt in ``(kappa_e, nu)``.
``odd``
    For eigenvalues ``X1, X2`` of ``A r^2`` the field is ``d_r = (1 + nu)[alpha + c_r beta]``,
    ``d_theta = (1 + nu) kappa_o beta`` with ``alpha = (H1 + H2)/2``, ``beta = (H1 - H2)/(X1 - X2)``
    (real or complex-conjugate pair), and ``nu`` fixes ``kappa_e = 2T/(3 - nu)``,
    ``kappa_o^2 = 2D/(1 - nu) - kappa_e^2``.  chi2 is a quadratic form in ``(1 + nu)`` whose
    coefficients are inner products of the grid responses ``H``: the Gram matrix of ``H`` over a 1-D
    grid of ``X`` gives them for every pair at once, and a scan of ``nu`` over each pair's admissible
    range gives the exact model's chi2 on the whole 3-D grid without any further Bessel evaluation.
    The best grid point of each branch (the pair of eigenvalue branches) is kept; the
    :data:`N_POLISH` best branches, the even optimum and the elastic optimum start
    Levenberg-Marquardt (MINPACK, analytic Jacobians) in ``(kappa_e, kappa_o, nu)``.

The search covers ``kappa r^2 <= KAPPA_HAT_MAX`` (= 2000, issue 9).
"""

from __future__ import annotations

import functools
import math
import warnings

import numpy as np
from scipy import optimize

from ...numerics import _generated as gen
from ...numerics.array_cache import cache_on_array
from .branches import J1_ZEROS
from .problem import Problem

__all__ = ["KAPPA_HAT_MAX", "EvenScan", "OddScan", "eigenvalues", "fit_elastic_params", "local_fit"]

#: Searched range of ``kappa r^2`` (reference units): ``omega r_out <= 44.7``, ~14 resonances.
KAPPA_HAT_MAX = 2000.0
Z_MAX = math.sqrt(KAPPA_HAT_MAX)
#: Even model: grid step in ``Z = sqrt(X_a)``; resonances are ``pi`` apart, so ~60 points per branch.
EVEN_Z_STEP = 0.05
#: Even model, negative ``X_a`` (``kappa_e < 0``): ``sqrt(-X_a)`` on a coarse grid (no oscillation).
EVEN_Y = np.geomspace(0.1, Z_MAX, 40)
#: Even model: relative tolerance of Brent's polish on a branch (the best branch is refined by LM after it).
BRENT_XTOL = 1e-8
#: Odd model, real eigenvalue pairs: grid step in ``Z`` (~6 points per branch and axis).
ODD_Z_STEP = 0.5
#: Odd model, real pairs: extra points at ``j_{1,k} (1 +- ODD_Z_NEAR_ZERO)`` beside every resonance below ``Z_MAX``,
#: where the response changes fastest (a grid of step 0.5 alone missed an optimum 4 % from ``j_{1,2}``).
ODD_Z_NEAR_ZERO = (0.01, 0.03)
#: Odd model, negative pairs (both ``X < 0``): ``sqrt(-X)`` grid.
ODD_Y = np.geomspace(0.25, Z_MAX, 16)
#: Odd model, complex pairs ``Z = a + ib``: ``a`` in steps of ``ODD_COMPLEX_RE_STEP`` up to
#: ``ODD_COMPLEX_RE_MAX``, ``b`` coarse (complex Bessel functions cost ~30 real ones: this grid is the
#: largest part of the scan's cost).
ODD_COMPLEX_RE_STEP = 0.75
ODD_COMPLEX_RE_MAX = 33.0
ODD_COMPLEX_IM = np.array([0.3, 1.0, 2.2, 4.0])
#: ``nu`` values per eigenvalue pair, spread over the pair's admissible range (the polish refines).
N_NU = 16
NU_SCAN_MIN, NU_SCAN_MAX = -0.999, 0.999
#: Branches whose best grid point starts a local fit (odd), or is polished on ``X_a`` (even), at most (the
#: fit_models margins prune further).  The small-kappa branches "0,0", "i,i" and "c" join analytically and
#: often lead to one optimum; on a real packing (tests/data/fits/md_P2_R6_s1.npz) the global optimum was in
#: the 4th branch, and on sliding-wall data (tests/test_fit_lammps_data.py) in the 9th and 10th, where the
#: grid chi2 of ten branches "1,k" lay within 9 % of each other while the optimum was half the grid value:
#: the grid cannot rank branches whose grid chi2 are that close.  The staged local fits keep the starts cheap.
N_POLISH = 12
#: Local fits: tolerances (relative change of parameters / chi2) and evaluation caps.
XTOL, FTOL, GTOL = 1e-8, 1e-8, 1e-8
MAX_NFEV = 60
POLISH_NFEV = 400
#: ``|nu| < NU_BOUND``: ``nu = NU_BOUND tanh(b)`` in the local fits.
NU_BOUND = 1 - 1e-9


def eigenvalues(ke: float, ko: float, nu: float) -> tuple[complex, complex]:
    """Eigenvalues ``X1, X2`` of ``A r^2`` at Cartesian screening ``(kappa_e, kappa_o) r^2`` and ``nu``."""
    T, D = (float(v) for v in gen.screening_cartesian(ke, ko, nu)[:2])
    root = np.sqrt(complex(T * T / 4 - D))
    return complex(T / 2 - root), complex(T / 2 + root)


def fit_elastic_params(problem: Problem):
    """``(a, ff, chi2)``: the closed-form weighted least-squares ``a = 1 + nu`` (unclipped), ``f.f``, chi2."""
    f = problem.elastic_base() * problem.w  # the model at (1 + nu) = 1
    y = problem.y * problem.w
    ff = float(f @ f)
    if not ff > 0:  # no growth gradient (uniform growth), or its source underflows (R enormous against r_out)
        raise ValueError("the elastic model's displacement is 0 in float64 at every bin (a growth field without a "
                         "gradient, such as uniform growth, or R too large against r_out): nothing to fit; the "
                         "profile and its tangential magnitude test need no model (oddgrowth profile)")
    return float(f @ y) / ff, ff, f, y


def _from_free(p, free):
    x = np.zeros(3)
    x[list(free)] = p[:-1]
    x[2] = NU_BOUND * math.tanh(p[-1])
    return x


#: MINPACK's ``info`` codes -> ``(status, message)`` as :func:`scipy.optimize.least_squares` reports them.
_MINPACK_STATUS = {1: (2, "`ftol` termination condition is satisfied."),
                   2: (3, "`xtol` termination condition is satisfied."),
                   3: (4, "Both `ftol` and `xtol` termination conditions are satisfied."),
                   4: (1, "`gtol` termination condition is satisfied."),
                   5: (0, "The maximum number of function evaluations is exceeded.")}


def local_fit(problem: Problem, x0, *, free=(0, 1), max_nfev: int = MAX_NFEV):
    """Levenberg-Marquardt from ``x0`` over the screening components ``free`` and ``nu = NU_BOUND tanh(b)``.

    MINPACK's ``lmder`` (through :func:`scipy.optimize.leastsq`, with MINPACK's own scaling by the Jacobian's
    column norms: what ``least_squares(method="lm", x_scale="jac")`` runs, without its per-call wrappers).
    Returns ``(x, chi2, result)`` with ``result.success``, ``.status`` (``least_squares``' codes, 0: stopped
    by ``max_nfev``), ``.message``, ``.nfev``, ``.njev``, ``.x``, ``.cost``; components not in ``free``
    stay at ``x0`` (the even model: ``free=(0,)`` with ``kappa_o = 0``).
    """
    free = list(free)
    x0 = np.asarray(x0, dtype=float)
    nu0 = float(np.clip(x0[2], -0.999, 0.999)) / NU_BOUND
    p0 = np.array([*x0[free], math.atanh(nu0)])
    fixed = x0.copy()
    last: dict = {}

    def full(p):
        x = fixed.copy()
        x[free] = p[:-1]
        x[2] = NU_BOUND * math.tanh(p[-1])
        return x

    def fun(p):
        key = p.tobytes()
        if last.get("key") != key:  # leastsq evaluates x0 twice (a shape check, then the first iterate)
            last.update(key=key, value=problem.residual(full(p)))
        return last["value"]

    def jac(p):
        J = problem.residual_jacobian(full(p))
        out = np.empty((J.shape[0], len(free) + 1))
        out[:, :-1] = J[:, free]
        out[:, -1] = J[:, 2] * (NU_BOUND * (1 - math.tanh(p[-1]) ** 2))
        return out

    with warnings.catch_warnings():  # leastsq warns when it stops at maxfev; the status says so
        warnings.simplefilter("ignore", RuntimeWarning)
        p, _, info, message, ier = optimize.leastsq(fun, p0, Dfun=jac, full_output=True, ftol=FTOL, xtol=XTOL,
                                                    gtol=GTOL, maxfev=max_nfev)
    status, message = _MINPACK_STATUS.get(ier, (-1, str(message)))
    residual = np.asarray(info["fvec"], dtype=float)  # at p
    res = optimize.OptimizeResult(x=p, cost=0.5 * float(residual @ residual), fun=residual, status=status,
                                  success=status > 0, message=message, nfev=int(info["nfev"]),
                                  njev=int(info.get("njev", 0)))
    x = full(p)
    return x, 2 * res.cost, res


@functools.cache
def _even_grid():
    """The even model's search grid ``X_a``, its branch labels and ``[(label, indices)]`` (computed once)."""
    Z = np.arange(EVEN_Z_STEP, Z_MAX + 1e-9, EVEN_Z_STEP)
    Z = Z[np.min(np.abs(Z[:, None] / J1_ZEROS[None, :20] - 1), axis=1) > 1e-9]
    X = np.concatenate([-(EVEN_Y[::-1] ** 2), Z**2])
    # branch: zeros below sqrt(X_a); negative X_a and "0" are one analytic branch (no resonance at X = 0)
    k = np.where(X > 0, np.searchsorted(J1_ZEROS, np.sqrt(np.abs(X))), 0)
    labels = np.array([str(v) for v in k])
    index = [(str(label), np.nonzero(labels == label)[0]) for label in dict.fromkeys(labels)]
    for a in (X, labels, *(i for _, i in index)):
        a.setflags(write=False)
    return X, labels, index


class EvenScan:
    """The even model's profile chi2 over the grid of ``X_a`` (weights and responses precomputed)."""

    def __init__(self, problem: Problem):
        self.problem = problem
        self.X, self.labels, self.label_index = _even_grid()
        self.w_r = problem.w[problem.rows_r]
        self.H = problem.scaled_response(self.X, interpolated=True) * self.w_r[None, :]
        self.G = np.einsum("km,km->k", self.H, self.H)

    def profile(self, X, y_r, y_t):
        """``(chi2, a)`` at eigenvalue(s) ``X`` for weighted data ``y_r``, ``y_t`` (``a = 1 + nu``, constrained)."""
        X = np.atleast_1d(np.asarray(X, dtype=float))
        H = np.array([self.problem.response_at(v) for v in X]) * self.w_r[None, :]
        return self._chi2(H @ y_r, np.einsum("km,km->k", H, H), X, y_r, y_t)

    @staticmethod
    def _chi2(p, G, X, y_r, y_t):
        a_max = np.clip(2 - 2 * np.abs(X) / KAPPA_HAT_MAX, 1e-9, 2 - 1e-9)
        a = np.clip(p / G, 1e-9, a_max)
        return float(y_r @ y_r + y_t @ y_t) + a * a * G - 2 * a * p, a

    def branches(self, y):
        """Best grid point of every branch for data ``y`` (``[n]`` interleaved): ``{label: (chi2, X, a)}``."""
        y_r, y_t = (y * self.problem.w)[self.problem.rows_r], (y * self.problem.w)[self.problem.rows_t]
        chi2, a = self._chi2(self.H @ y_r, self.G, self.X, y_r, y_t)
        out = {}
        for label, idx in self.label_index:
            k = idx[int(np.argmin(chi2[idx]))]
            out[label] = (float(chi2[k]), float(self.X[k]), float(a[k]), int(k))
        return out, (y_r, y_t)

    def polish(self, k: int, y_r, y_t):
        """Brent on ``Z`` (or ``sqrt(-X)``) between the grid neighbours of grid point ``k``: ``(chi2, X, a)``."""
        X = self.X
        lo, hi = X[max(k - 1, 0)], X[min(k + 1, X.size - 1)]
        if lo < 0 < hi or (lo < 0 and hi < 0):
            f = lambda t: float(self.profile(t, y_r, y_t)[0][0])  # noqa: E731
            res = optimize.minimize_scalar(f, bounds=(lo, hi), method="bounded",
                                           options={"xatol": BRENT_XTOL * (1 + abs(X[k]))})
            x_best = float(res.x)
        else:
            zl, zh = math.sqrt(lo), math.sqrt(hi)
            f = lambda z: float(self.profile(z * z, y_r, y_t)[0][0])  # noqa: E731
            res = optimize.minimize_scalar(f, bounds=(zl, zh), method="bounded", options={"xatol": BRENT_XTOL * zh})
            x_best = float(res.x) ** 2
        chi2, a = self.profile(x_best, y_r, y_t)
        return float(chi2[0]), x_best, float(a[0])


def even_params(X_a: float, a: float) -> np.ndarray:
    """``(kappa_e_hat, 0, nu)`` from the even model's eigenvalue ``X_a = kappa_e (1 - nu)/2`` and ``a = 1 + nu``."""
    nu = a - 1
    return np.array([2 * X_a / (1 - nu), 0.0, nu])


#: Integer branch codes on the grids: ``1000 k_low + k_high`` for real pairs, these for the others.
COMPLEX_CODE, IMAGINARY_CODE = -2, -1


def _pair_codes(X: np.ndarray, i: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Branch codes of the grid pairs ``(X[i], X[j])`` (both positive or both negative)."""
    k = np.where(X > 0, np.searchsorted(J1_ZEROS, np.sqrt(np.abs(X))), -1)
    lo, hi = np.minimum(k[i], k[j]), np.maximum(k[i], k[j])
    return np.where(lo < 0, IMAGINARY_CODE, 1000 * lo + hi)


def decode(code: int) -> str:
    """The label of a branch code (see :mod:`oddgrowth.analysis.fit.branches`).

    Examples
    --------
    >>> decode(2007), decode(-1), decode(-2)
    ('2,7', 'i,i', 'c')
    """
    if code == COMPLEX_CODE:
        return "c"
    if code == IMAGINARY_CODE:
        return "i,i"
    return f"{code // 1000},{code % 1000}"


@cache_on_array(maxsize=8)
def _label_groups(codes: np.ndarray):
    """``((label, indices), ...)`` of the branch codes of a grid's pairs (a function of the fixed grid: cached)."""
    order = np.argsort(codes, kind="stable")
    sorted_codes = codes[order]
    cuts = np.nonzero(np.diff(sorted_codes))[0] + 1
    return tuple((decode(int(part[0])), np.sort(idx)) for part, idx in
                 zip(np.split(sorted_codes, cuts), np.split(order, cuts)))


def odd_real_grid() -> np.ndarray:
    """The odd scan's real ``Z = sqrt(X)`` grid: step :data:`ODD_Z_STEP` plus points beside each resonance."""
    Z = np.arange(ODD_Z_STEP, Z_MAX + 1e-9, ODD_Z_STEP)
    zeros = J1_ZEROS[J1_ZEROS < Z_MAX]
    near = np.concatenate([zeros * (1 + s * d) for d in ODD_Z_NEAR_ZERO for s in (-1, 1)])
    Z = np.unique(np.concatenate([Z, near[near <= Z_MAX]]))
    return Z[np.min(np.abs(Z[:, None] / J1_ZEROS[None, :20] - 1), axis=1) > 1e-6]


@cache_on_array(maxsize=4)
def _pair_nu_grid(TD: np.ndarray) -> dict:
    """For pairs with trace and determinant ``TD = [T, D]`` (in reference units): the ``nu`` grid of each pair
    from its admissibility threshold to :data:`NU_SCAN_MAX`, ``(kappa_e, |kappa_o|)`` there and the
    coefficients of :meth:`OddScan._nu_grid` (a function of the fixed search grid: computed once)."""
    T, D = TD[: TD.size // 2], TD[TD.size // 2 :]
    # admissible nu: kappa_o^2 = 2D/(1 - nu) - 4T^2/(3 - nu)^2 >= 0 holds above a threshold; scan from the
    # threshold (found on a coarse grid) to NU_SCAN_MAX
    coarse = np.linspace(NU_SCAN_MIN, NU_SCAN_MAX, 40)
    ok = D[:, None] * (2 / (1 - coarse))[None, :] >= (T * T)[:, None] * (4 / (3 - coarse) ** 2)[None, :]
    first = np.where(ok.any(axis=1), np.argmax(ok, axis=1), coarse.size - 1)
    nu_lo = coarse[np.maximum(first - 1, 0)]
    # clustered towards both ends (optima of misspecified data often sit at a nu bound)
    t = 0.5 - 0.5 * np.cos(np.pi * np.linspace(0.0, 1.0, N_NU))
    nu = nu_lo[:, None] + (NU_SCAN_MAX - nu_lo[:, None]) * t[None, :]
    ke = 2 * T[:, None] / (3 - nu)
    ko2 = 2 * D[:, None] / (1 - nu) - ke**2
    valid = (ko2 >= 0) & (ke**2 + ko2 <= KAPPA_HAT_MAX**2)
    ko = np.sqrt(np.clip(ko2, 0, None))
    a = 1 + nu
    cr = -a * ke / 4
    return dict(nu=nu, ke=ke, ko=ko, Q0=np.where(valid, 0.0, np.inf), c_aa=a * a, c_ab=2 * a * a * cr,
                c_bb=(a * cr) ** 2, c_tt=a * a * ko2, A_a=-2 * a, A_b=-2 * a * cr, A_t=-2 * a * ko)


class OddScan:
    """The odd model's exact chi2 on the grid of eigenvalue pairs x ``nu`` (Gram matrices precomputed)."""

    def __init__(self, problem: Problem):
        self.problem = problem
        p = problem
        w_r, w_t = p.w[p.rows_r], p.w[p.rows_t]
        Zr = odd_real_grid()
        families = []
        for X in (Zr**2, -(ODD_Y**2)):
            H = p.scaled_response(X, interpolated=True)
            Hr, Ht = H * w_r[None, :], H * w_t[None, :]
            i, j = np.triu_indices(X.size, k=1)
            families.append(dict(X=X, Hr=Hr, Ht=Ht, Gr=Hr @ Hr.T, Gt=Ht @ Ht.T, i=i, j=j))
        self.real = families
        Zc = (np.arange(ODD_COMPLEX_RE_STEP, ODD_COMPLEX_RE_MAX + 1e-9, ODD_COMPLEX_RE_STEP)[:, None]
              + 1j * ODD_COMPLEX_IM[None, :])
        Zc = Zc.ravel()
        Xc = Zc**2
        Hc = p.scaled_response(Xc, interpolated=True)
        alpha, beta = Hc.real, Hc.imag / Xc.imag[:, None]
        self.complex = dict(X=Xc, Ar=alpha * w_r, Br=beta * w_r, Bt=beta * w_t)
        c = self.complex
        c["Gaa"] = np.einsum("km,km->k", c["Ar"], c["Ar"])
        c["Gab"] = np.einsum("km,km->k", c["Ar"], c["Br"])
        c["Gbb"] = np.einsum("km,km->k", c["Br"], c["Br"])
        c["Btt"] = np.einsum("km,km->k", c["Bt"], c["Bt"])
        # static per-pair quantities of the real families
        self.pairs = []
        for fam in families:
            X, Gr, Gt, i, j = fam["X"], fam["Gr"], fam["Gt"], fam["i"], fam["j"]
            delta = X[i] - X[j]
            dGr, dGt = np.diag(Gr), np.diag(Gt)
            stat = dict(T=X[i] + X[j], D=X[i] * X[j], delta=delta,
                        Gaa=(dGr[i] + 2 * Gr[i, j] + dGr[j]) / 4, Gab=(dGr[i] - dGr[j]) / (2 * delta),
                        Gbb=(dGr[i] - 2 * Gr[i, j] + dGr[j]) / delta**2,
                        Btt=(dGt[i] - 2 * Gt[i, j] + dGt[j]) / delta**2)
            self.pairs.append((stat, _pair_codes(X, i, j)))
        self.complex_labels = np.full(Xc.size, COMPLEX_CODE)
        c.update(T=2 * Xc.real, D=np.abs(Xc) ** 2)
        self.grids = [self._nu_grid(st["T"], st["D"], st["Gaa"], st["Gab"], st["Gbb"], st["Btt"])
                      for st, _ in self.pairs]
        self.complex_grid = self._nu_grid(c["T"], c["D"], c["Gaa"], c["Gab"], c["Gbb"], c["Btt"])

    @staticmethod
    def _nu_grid(T, D, Gaa, Gab, Gbb, Btt) -> dict:
        """The data-independent part of the ``nu`` scan of each pair (``[pairs, N_NU]`` arrays).

        ``chi2 = yy + Q + A_a pa + A_b pb + A_t |qt|`` with ``Q = a^2 (Gaa + 2 c_r Gab + c_r^2 Gbb +
        kappa_o^2 Btt)`` (``inf`` where ``nu`` is not admissible), ``A_a = -2a``, ``A_b = -2 a c_r``,
        ``A_t = -2 a kappa_o``, ``a = 1 + nu``, ``c_r = -a kappa_e/4``.  Everything but the Gram terms depends
        on the grid alone (:func:`_pair_nu_grid`, cached).
        """
        g = _pair_nu_grid(np.concatenate([T, D]))
        Q = g["Q0"] + g["c_aa"] * Gaa[:, None]
        Q += g["c_ab"] * Gab[:, None]
        Q += g["c_bb"] * Gbb[:, None]
        Q += g["c_tt"] * Btt[:, None]
        return dict(g, Q=Q)

    @staticmethod
    def _nu_scan(grid: dict, pa, pb, qt, yy):
        """Best chi2 over ``nu`` for each pair (:meth:`_nu_grid`): ``(chi2, ke, ko, nu)`` arrays."""
        chi2 = grid["A_a"] * pa[:, None]
        chi2 += grid["A_b"] * pb[:, None]
        chi2 += grid["A_t"] * np.abs(qt)[:, None]
        chi2 += grid["Q"]
        k = np.argmin(chi2, axis=1)
        rows = np.arange(chi2.shape[0])
        sign = np.where(qt >= 0, 1.0, -1.0)
        return chi2[rows, k] + yy, grid["ke"][rows, k], sign * grid["ko"][rows, k], grid["nu"][rows, k]

    def branches(self, y):
        """Best grid point of every branch for data ``y``: ``{label: (chi2, x)}`` with ``x = (ke, ko, nu)``."""
        p = self.problem
        yw = y * p.w
        y_r, y_t = yw[p.rows_r], yw[p.rows_t]
        yy = float(y_r @ y_r + y_t @ y_t)
        out: dict = {}

        def collect(groups, chi2, ke, ko, nu):
            for label, idx in groups:  # the pairs of each branch (static, :func:`_label_groups`)
                k = idx[int(np.argmin(chi2[idx]))]
                if np.isfinite(chi2[k]) and (label not in out or chi2[k] < out[label][0]):
                    out[label] = (float(chi2[k]), np.array([ke[k], ko[k], nu[k]]))

        for fam, (stat, labels), grid in zip(self.real, self.pairs, self.grids):
            pr, qt_ = fam["Hr"] @ y_r, fam["Ht"] @ y_t
            i, j, delta = fam["i"], fam["j"], stat["delta"]
            res = self._nu_scan(grid, (pr[i] + pr[j]) / 2, (pr[i] - pr[j]) / delta, (qt_[i] - qt_[j]) / delta, yy)
            collect(_label_groups(labels), *res)
        c = self.complex
        res = self._nu_scan(self.complex_grid, c["Ar"] @ y_r, c["Br"] @ y_r, c["Bt"] @ y_t, yy)
        collect(_label_groups(self.complex_labels), *res)
        return out
