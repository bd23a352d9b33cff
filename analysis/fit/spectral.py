r"""The fit model of any smooth growth field on the clamped wall: spectral responses and an exact Jacobian.

A field with no closed form (the Gaussian bump; the scaled sphere's exact source) is fitted through the same
discretisation as its registered evaluator (:mod:`oddgrowth.numerics.smooth_field`, the ultraspherical method of
:mod:`oddgrowth.numerics.chebyshev`), specialised to what a fit needs: many parameter points on one fixed set of
bin radii.  In ``t = u^2`` (``u = r/r_out``), with ``(d_r, d_theta) = (1 + nu) r_out u w(t)``,

.. math::

    4\,(t\,w'' + 2\,w') + K w = f_0(t)\,e_r, \qquad f_0 = \frac{r_\mathrm{out}^2\,\phi'(r)}{2 r}, \qquad
    K = A r_\mathrm{out}^2 = \begin{pmatrix} k_e (1-\nu)/2 & -k_o (1-\nu)/2 \\ k_o & k_e \end{pmatrix},
    \qquad w(1) = 0,

``(k_e, k_o) = kappa r_out^2 (cos theta, sin theta)`` (the clamped wall: ``d(r_out) = 0``).  Two uses:

* **Search grids** (:meth:`SpectralResponse.scalar`): the scalar responses ``R(X; u) = r_out u w`` of
  ``4 (t w'' + 2 w') + X w = f_0``, for every eigenvalue ``X`` of a grid at once (one batched solve).  They play the
  part of ``sigma H(X; u)`` of the sphere's closed form (:mod:`~oddgrowth.analysis.fit.problem`): ``d = (1 + nu)
  [alpha + beta c_r, beta c_t]`` with ``alpha``, ``beta`` the mean and divided difference of ``R`` over the
  eigenvalues of ``K`` (``K``'s eigenvectors do not depend on the source), so the grid scans of
  :mod:`~oddgrowth.analysis.fit.search` work unchanged.
* **The model at one point** (:meth:`SpectralResponse.model`): the 2x2 system itself (no eigen-decomposition, so
  no divided difference and nothing special at the double root), with the **Jacobian by implicit
  differentiation of the discrete system**: ``M(p) a = b`` gives ``da/dp = -M^{-1} (dM/dp) a``, one more solve per
  parameter with the same LU factors.  It is the exact derivative of the discrete model (which is itself
  accurate to :data:`FIT_TOL`); ``tests/test_fit_spectral.py`` checks it against central differences.

Resolution: ``N`` (Chebyshev intervals in ``t``) starts where the source is resolved
(:func:`~oddgrowth.numerics.chebyshev.source_resolution`) and doubles until the last three coefficients of every
solution fall below :data:`FIT_TOL` of the largest, up to :data:`N_FIT_MAX`
(:class:`~oddgrowth.numerics.chebyshev.SpectralResolutionError` beyond).
"""

from __future__ import annotations

import numpy as np
from numpy.polynomial import chebyshev as cheb
from scipy import linalg

from ...numerics.chebyshev import (
    N_MIN,
    SpectralResolutionError,
    _boundary_rows,
    _coefficients,
    _lobatto,
    _operators,
    _source_rhs,
    source_resolution,
)
from ...theory.growth import GrowthField

__all__ = ["FIT_TOL", "N_FIT_MAX", "N_FIT_START", "SpectralResponse"]

#: Relative size of the last three Chebyshev coefficients at which a solution counts as resolved.  The data's own
#: relative errors are 1e-3 or larger, so 1e-11 leaves the model's truncation 8 orders below them, and the grid
#: scan and the local fits (solved at different ``N``) agree on chi2 to ~1e-20 relative.
FIT_TOL = 1e-11
#: First ``N`` of the doubling: ``J1(Z u)`` with ``|Z|`` up to ~20 is resolved at 32 in ``t`` (most of the grid).
N_FIT_START = 32
#: Largest ``N``: the dense systems are ``2 (N + 1)`` square; the searched range (``|Z| <= 45``, a bump wider than
#: ``r_out/50``) needs at most 128.
N_FIT_MAX = 256
#: Largest ``N`` solved by dense LU in :meth:`SpectralResponse.model` (``2 (N + 1) = 130`` unknowns); beyond, sparse.
DENSE_FIT_UP_TO = 64
#: Eigenvalues solved together in one batched LU (bounds the work array at ``BATCH (N + 1)^2`` complex numbers).
BATCH = 256


class SpectralResponse:
    """The clamped-wall fit model of the placed ``field`` at bin radii ``u = r/r_out`` (``[m]``, in ``[0, 1]``).

    Examples
    --------
    >>> from oddgrowth.theory.growth import Sphere
    >>> from oddgrowth.analysis.fit.problem import response_on_grid
    >>> u = np.linspace(0.05, 0.95, 5)
    >>> resp = SpectralResponse(Sphere(450.0, r_out=75.0).dphi_dr, 75.0, u)
    >>> R = resp.scalar(np.array([30.0]))  # the exact source: the leading closed form to O((r_out/R)^2)
    >>> sigma = 75.0**3 / (2 * 450.0**2)
    >>> bool(np.max(np.abs(R - sigma * response_on_grid(u, np.array([30.0])))) < 0.02 * sigma * 0.1)
    True
    """

    def __init__(self, dphi_dr, r_out: float, u: np.ndarray):
        self.r_out = float(r_out)
        self.u = np.asarray(u, dtype=float)
        self.dphi_dr = dphi_dr
        _, n_source = source_resolution(0.0, self.r_out, dphi_dr, FIT_TOL)
        self.n = min(max(n_source, N_FIT_START, N_MIN), N_FIT_MAX)
        self._bases: dict = {}

    @classmethod
    def of_field(cls, field: GrowthField, u: np.ndarray) -> SpectralResponse:
        """The response of a placed field's exact source ``field.dphi_dr``."""
        return cls(field.dphi_dr, float(field._placed()), u)

    def _basis(self, n: int):
        """``(L, S, b, V)`` at ``n``: operators, right-hand side ``S f_0`` (wall row 0) and the evaluation matrix
        ``V [m, n + 1]`` (``R = V a``: ``r_out u T_k(2 u^2 - 1)``)."""
        if n not in self._bases:
            L, S = _operators(n)
            f = _coefficients(_source_rhs(_lobatto(n), 0.0, self.r_out, self.dphi_dr)[:, None])[:, 0]
            b = S @ f
            b[n] = 0.0
            V = cheb.chebvander(2.0 * self.u * self.u - 1.0, n) * (self.r_out * self.u)[:, None]
            self._bases[n] = (L, S, b, V)
        return self._bases[n]

    @staticmethod
    def _tail(a: np.ndarray) -> np.ndarray:
        """Relative size of the last three coefficients (axis -1 is the degree)."""
        scale = np.maximum(np.max(np.abs(a), axis=-1), np.finfo(float).tiny)
        return np.max(np.abs(a[..., -3:]), axis=-1) / scale

    def _scalar_coeffs(self, X: np.ndarray, n: int) -> np.ndarray:
        L, S, b, _ = self._basis(n)
        value = _boundary_rows(n)[0]
        out = np.empty((X.size, n + 1), dtype=X.dtype)
        for start in range(0, X.size, BATCH):
            part = X[start : start + BATCH]
            M = L[None, :, :] + part[:, None, None] * S[None, :, :]
            M[:, n, :] = value
            out[start : start + BATCH] = np.linalg.solve(M, np.broadcast_to(b, (part.size, n + 1))[..., None])[..., 0]
        return out

    def scalar(self, X) -> np.ndarray:
        """``R(X; u)`` for every eigenvalue ``X`` (``[k]``, real or complex, none at a resonance): ``[k, m]``."""
        X = np.atleast_1d(np.asarray(X))
        X = X.astype(complex if np.iscomplexobj(X) else float)
        out = np.empty((X.size, self.u.size), dtype=X.dtype)
        todo, n = np.arange(X.size), self.n
        while todo.size:
            a = self._scalar_coeffs(X[todo], n)
            ok = self._tail(a) <= FIT_TOL
            V = self._basis(n)[3]
            done = todo[ok] if n < N_FIT_MAX else todo
            out[done] = (a[ok] if n < N_FIT_MAX else a) @ V.T
            if n >= N_FIT_MAX and not np.all(ok):
                raise SpectralResolutionError(
                    f"the fit's spectral response is not resolved with {N_FIT_MAX} Chebyshev points at "
                    f"X = {X[todo[~ok]][0]:.6g} (tail {float(np.max(self._tail(a[~ok]))):.2g} > {FIT_TOL:g})")
            todo = todo[~ok]
            n *= 2
        return out

    def _factor(self, K: np.ndarray, n: int):
        """``(solve, rhs)``: the factorised system ``M(K)`` at ``n`` (``solve(b)`` solves ``M x = b``) and its
        right-hand side.  Dense LU up to :data:`DENSE_FIT_UP_TO`; beyond, the sparse LU of the two components
        interleaved (a band of width ~10 but for the two wall rows, as :mod:`~oddgrowth.numerics.chebyshev` does):
        the local fits visit points far outside the searched range (``nu -> 1``, ``kappa r_out^2 ~ 1e5``), where
        ``N`` reaches 256 and a dense LU would cost 100 times the sparse one."""
        L, S, b, _ = self._basis(n)
        m = n + 1
        value = _boundary_rows(n)[0]
        rhs = np.zeros(2 * m)
        rhs[:m] = b
        if n <= DENSE_FIT_UP_TO:
            M = np.empty((2 * m, 2 * m))
            M[:m, :m] = L + K[0, 0] * S
            M[:m, m:] = K[0, 1] * S
            M[m:, :m] = K[1, 0] * S
            M[m:, m:] = L + K[1, 1] * S
            for row, col in ((n, 0), (2 * m - 1, m)):
                M[row] = 0.0
                M[row, col : col + m] = value
            lu = linalg.lu_factor(M, check_finite=False)
            return (lambda v: linalg.lu_solve(lu, v, check_finite=False)), rhs
        from scipy import sparse
        from scipy.sparse.linalg import splu

        Ls, Ss = sparse.csr_matrix(L), sparse.csr_matrix(S)
        keep = np.ones(m)
        keep[n] = 0.0
        P = sparse.diags(keep)
        body = sparse.bmat([[P @ (Ls + K[0, 0] * Ss), P @ (K[0, 1] * Ss)],
                            [P @ (K[1, 0] * Ss), P @ (Ls + K[1, 1] * Ss)]])
        rows = np.concatenate([np.full(m, n), np.full(m, 2 * m - 1)])
        cols = np.concatenate([np.arange(m), m + np.arange(m)])
        walls = sparse.coo_matrix((np.concatenate([value, value]), (rows, cols)), shape=(2 * m, 2 * m))
        order = np.empty(2 * m, dtype=int)
        order[0::2], order[1::2] = np.arange(m), m + np.arange(m)
        lu = splu((body + walls).tocsr()[order][:, order].tocsc())

        def solve(v):
            out = np.empty(2 * m)
            out[order] = lu.solve(v[order])
            return out

        return solve, rhs

    def model(self, ke: float, ko: float, nu: float, *, jacobian: bool = False):
        """``(d_r, d_theta)`` at the bins for screening ``(ke, ko) = kappa r_out^2 (cos, sin theta)`` and ``nu``;
        with ``jacobian``, also ``(J_r, J_theta)`` (``[m, 3]``: ``d/d(ke, ko, nu)``, by implicit differentiation).
        """
        h = (1.0 - nu) / 2.0
        K = np.array([[ke * h, -ko * h], [ko, ke]])
        n = self.n
        while True:
            solve, rhs = self._factor(K, n)
            a = solve(rhs)
            m = n + 1
            tail = max(np.max(np.abs(a[m - 3 : m])), np.max(np.abs(a[-3:]))) / max(np.max(np.abs(a)), 1e-300)
            if tail <= FIT_TOL:
                break
            if n >= N_FIT_MAX:
                raise SpectralResolutionError(
                    f"the fit's spectral model is not resolved with {N_FIT_MAX} Chebyshev points at ke={ke!r}, "
                    f"ko={ko!r}, nu={nu!r} (tail {tail:.2g} > {FIT_TOL:g})")
            n *= 2
        V = self._basis(n)[3]
        scale = 1.0 + nu
        d_r, d_t = scale * (V @ a[:m]), scale * (V @ a[m:])
        if not jacobian:
            return d_r, d_t
        S = self._basis(n)[1]
        dK = (np.array([[h, 0.0], [0.0, 1.0]]), np.array([[0.0, -h], [1.0, 0.0]]),
              np.array([[-ke / 2.0, ko / 2.0], [0.0, 0.0]]))
        J_r, J_t = np.empty((self.u.size, 3)), np.empty((self.u.size, 3))
        Sa_r, Sa_t = S @ a[:m], S @ a[m:]
        for k, D in enumerate(dK):
            dM_a = np.concatenate([D[0, 0] * Sa_r + D[0, 1] * Sa_t, D[1, 0] * Sa_r + D[1, 1] * Sa_t])
            dM_a[n] = dM_a[2 * m - 1] = 0.0  # the wall rows do not depend on K
            da = -solve(dM_a)
            J_r[:, k], J_t[:, k] = scale * (V @ da[:m]), scale * (V @ da[m:])
        J_r[:, 2] += V @ a[:m]
        J_t[:, 2] += V @ a[m:]
        return d_r, d_t, J_r, J_t

    def elastic(self) -> np.ndarray:
        """``d_r`` at ``kappa = 0`` and ``1 + nu = 1`` (``R(0; u)``): ``[m]``."""
        return self.scalar(np.array([0.0]))[0]

