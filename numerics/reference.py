"""High-precision oracle for the flattened-sphere solution (mpmath), independent of the float64 path.

Two methods, neither sharing code or formulation with
:mod:`oddgrowth.numerics.bessel_solution`:

``"boundary"``
    Eigen-decomposition of ``A = D^{-1} Gamma`` in mpmath, the general
    solution ``v = r gamma + sum_i c_i J1(omega_i r) a_i`` with eigenvectors
    ``a_i``, and the 2x2 boundary system ``v(r_out) = 0`` solved by LU.  Fails
    (defective ``A``) exactly at the double root.
``"series"``
    Power series in ``r``: ``v = sum_k c_k r^{2k+1}`` with
    ``4 (k+1)(k+2) D c_{k+1} = -(Gamma c_k + delta_{k0} (lam/R^2) e_r)``; the two
    free coefficients ``c_0`` fixed by ``v(r_out) = 0``.  Valid at the double
    root; its cancellation grows like ``exp(2 |omega| r_out)``, which the
    working precision absorbs.

Both take the float inputs as the exact binary doubles they are
(``mpmath.mpf(float)`` is exact) and raise the working precision until two
evaluations ``extra`` digits apart agree to the requested digits.
"""

from __future__ import annotations

import math

import mpmath

__all__ = ["reference_displacement"]


def _exact(x: float):
    return mpmath.mpf(float(x))


def _problem(kappa, theta, nu, R):
    lam = (1 + nu) / (1 - nu)
    c, s = mpmath.cos(theta), mpmath.sin(theta)
    K = mpmath.matrix([[kappa * c, -kappa * s], [kappa * s, kappa * c]])
    D = (1 + lam, mpmath.mpf(1))
    forcing = lam / R**2  # D L1 v + K v = -forcing * r * e_r
    return lam, K, D, forcing


def _null_vector(K, D, mu):
    """A null vector of ``K - mu D`` from whichever row gives the larger one (``theta = 0`` is diagonal)."""
    from_row0 = (-K[0, 1], K[0, 0] - mu * D[0])
    from_row1 = (K[1, 1] - mu * D[1], -K[1, 0])
    size = lambda v: abs(v[0]) + abs(v[1])  # noqa: E731
    return from_row0 if size(from_row0) >= size(from_row1) else from_row1


def _boundary(rs, kappa, theta, nu, R, r_out):
    _, K, D, forcing = _problem(kappa, theta, nu, R)
    if kappa == 0:
        return [(1 + nu) * r * (r_out**2 - r**2) / (16 * R**2) for r in rs], [mpmath.mpf(0)] * len(rs)
    # particular solution r * gamma with K gamma = -forcing e_r
    gamma = mpmath.lu_solve(K, mpmath.matrix([-forcing, 0]))
    # eigenpairs of D^{-1} K from det(K - mu D) = 0: (1+lam) mu^2 - tr mu + det K = 0
    a2, a1, a0 = D[0], -(K[0, 0] * D[1] + K[1, 1] * D[0]), K[0, 0] * K[1, 1] - K[0, 1] * K[1, 0]
    root = mpmath.sqrt(mpmath.mpc(a1 * a1 - 4 * a2 * a0))
    mus = [(-a1 - root) / (2 * a2), (-a1 + root) / (2 * a2)]
    vecs = [_null_vector(K, D, mu) for mu in mus]
    omegas = [mpmath.sqrt(mu) for mu in mus]
    # amplitudes of the modes normalised at the boundary, J1(omega_i r)/J1(omega_i r_out), so that the
    # 2x2 system stays well scaled when J1 grows like exp(|Im omega| r_out)
    j1_out = [mpmath.besselj(1, w * r_out) for w in omegas]
    B = mpmath.matrix([[vecs[0][0], vecs[1][0]], [vecs[0][1], vecs[1][1]]])
    coef = mpmath.lu_solve(B, mpmath.matrix([-r_out * gamma[0], -r_out * gamma[1]]))
    d_r, d_t = [], []
    for r in rs:
        vr, vt = r * gamma[0], r * gamma[1]
        for i in range(2):
            ratio = mpmath.besselj(1, omegas[i] * r) / j1_out[i]
            vr += coef[i] * ratio * vecs[i][0]
            vt += coef[i] * ratio * vecs[i][1]
        d_r.append(mpmath.re(vr))
        d_t.append(mpmath.re(vt))
    return d_r, d_t


def _series(rs, kappa, theta, nu, R, r_out, tol):
    _, K, D, forcing = _problem(kappa, theta, nu, R)

    def coefficients(c0, forced):
        seq = [c0]
        k = 0
        scale = max(abs(kappa) * r_out**2, mpmath.mpf(1))
        largest = mpmath.mpf(0)
        while True:
            ck = seq[-1]
            rhs = [-(K[0, 0] * ck[0] + K[0, 1] * ck[1]), -(K[1, 0] * ck[0] + K[1, 1] * ck[1])]
            if forced and k == 0:
                rhs[0] -= forcing
            denom = 4 * (k + 1) * (k + 2)
            nxt = (rhs[0] / (denom * D[0]), rhs[1] / (denom * D[1]))
            seq.append(nxt)
            k += 1
            size = (abs(nxt[0]) + abs(nxt[1])) * r_out ** (2 * k + 1)
            largest = max(largest, size)
            if k > 4 * math.sqrt(float(scale)) + 10 and size <= tol * largest:
                return seq

    def evaluate(seq, r):
        vr = vt = mpmath.mpf(0)
        for k, ck in enumerate(seq):
            p = r ** (2 * k + 1)
            vr += ck[0] * p
            vt += ck[1] * p
        return vr, vt

    zero = mpmath.mpf(0)
    basis = [coefficients((mpmath.mpf(1), zero), False), coefficients((zero, mpmath.mpf(1)), False)]
    particular = coefficients((zero, zero), True)
    M = mpmath.matrix(2, 2)
    for i in range(2):
        M[0, i], M[1, i] = evaluate(basis[i], r_out)
    pr, pt = evaluate(particular, r_out)
    c0 = mpmath.lu_solve(M, mpmath.matrix([-pr, -pt]))
    d_r, d_t = [], []
    for r in rs:
        br = [evaluate(b, r) for b in basis]
        vr, vt = evaluate(particular, r)
        d_r.append(vr + c0[0] * br[0][0] + c0[1] * br[1][0])
        d_t.append(vt + c0[0] * br[0][1] + c0[1] * br[1][1])
    return d_r, d_t


def reference_displacement(r, *, kappa, theta, nu, R, r_out, method="boundary", digits=40, extra=20):
    """``(d_r, d_theta)`` as lists of ``mpmath.mpf`` correct to about ``digits`` significant digits (normwise).

    Parameters
    ----------
    r : sequence of float
        Radii in ``[0, r_out]``.
    kappa, theta, nu, R, r_out : float
        As in :func:`oddgrowth.displacement`; taken as exact binary doubles.
    method : {"boundary", "series"}
    digits : int
        Requested agreement between two evaluations ``extra`` digits apart.

    Raises
    ------
    ArithmeticError
        When the precision cannot be raised far enough (``dps > 4000``).
    """
    rs_f = [float(x) for x in r]
    dps = digits + extra
    previous = None
    while dps <= 4000:
        with mpmath.workdps(dps):
            args = [_exact(v) for v in (kappa, theta, nu, R, r_out)]
            rs = [_exact(x) for x in rs_f]
            if method == "boundary":
                result = _boundary(rs, *args)
            elif method == "series":
                result = _series(rs, *args, tol=mpmath.mpf(10) ** (-dps))
            else:
                raise ValueError(f"method={method!r} is not one of 'boundary', 'series'")
            norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(*result))
            if previous is not None:
                diff = max(mpmath.sqrt((a - c) ** 2 + (b - d) ** 2) for a, b, c, d in zip(*result, *previous))
                if norm == 0 or diff <= norm * mpmath.mpf(10) ** (-digits):
                    return result
            previous = result
        dps *= 2
    raise ArithmeticError(f"reference did not converge to {digits} digits below dps 4000")
