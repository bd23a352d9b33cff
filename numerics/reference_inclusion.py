r"""High-precision oracle for the inflated-inclusion scene (mpmath): shooting with a Taylor-series integrator.

The scene (:class:`~oddgrowth.theory.growth.inclusion.Inclusion`): the annulus ``r_in <= r <= r_out``, no body
force, ``D L1 v + Gamma v = 0`` (``v = (d_r, d_theta)``, ``D = diag(1 + lam, 1)``, ``Gamma = kappa Rot(theta)``),
``d_r(r_in) = delta`` and at ``r_in`` ``d_theta = 0`` (``inner="clamped"``) or ``d_theta' - d_theta/r = 0``
(``inner="sliding"``); at ``r_out`` the wall: clamped ``d = 0``, or sliding ``d_r = 0``,
``d_theta' - d_theta/r = 0``.

The method shares nothing with the float64 evaluator (:mod:`oddgrowth.numerics.inclusion`, Bessel and Hankel
functions) nor with the closed form of :mod:`oddgrowth.derivations.inclusion`: no special function is evaluated.

* In ``u = r/r_out`` the system reads ``u^2 v'' + u v' - v + u^2 A v = 0`` with ``A = D^{-1} Gamma r_out^2``.
  About a regular point ``u0`` the Taylor coefficients of ``v(u0 + h) = sum_n c_n h^n`` obey the exact recurrence

  .. math::

      u_0^2 (n+1)(n+2) c_{n+2} = -\big[u_0 (n+1)(2n+1) c_{n+1} + (n^2 - 1) c_n
                                 + A (u_0^2 c_n + 2 u_0 c_{n-1} + c_{n-2})\big],

  whose radius of convergence is ``u0`` (the regular singular point ``u = 0``).  Steps of at most
  :data:`STEP_RATIO` ``u0`` and :data:`STEP_PHASE` ``/ sqrt(kappa r_out^2)`` carry the four fundamental solutions
  (unit initial data ``v, v'`` at ``u_in``) to ``u = 1``; every output radius is a step end.  The series of a step
  is summed until its terms fall below the working precision (and at least :data:`MIN_TERMS` terms).
* The four boundary conditions on the superposition give a 4x4 system (LU at the working precision).
* Both walls sliding at ``kappa = 0``: the rigid rotation is undetermined; the oracle returns the limit
  ``kappa -> 0+``, fixed by the torque balance ``int_{r_in}^{r_out} r^2 (sin(theta) d_r + cos(theta) d_theta) dr = 0``
  (for ``kappa > 0`` equivalent to the outer shear condition: :mod:`oddgrowth.derivations.inclusion`), integrated
  term by term from the same Taylor polynomials.  For ``kappa > 0`` the outer shear condition itself is used.

Exponentially growing fundamental solutions (complex frequencies) cost digits in the superposition (up to
``2 sqrt(kappa) r_out / ln 10``, which the starting precision adds); the precision is doubled until two evaluations
agree to the requested digits.  Float inputs are taken as the exact binary doubles
they are (``mpmath.mpf(float)`` is exact); ``r_in/r_out`` and ``r/r_out`` are formed at the working precision.
"""

from __future__ import annotations

import math

import mpmath

__all__ = ["INNER", "WALLS", "boundary_matrix", "reference_inclusion"]

INNER = ("clamped", "sliding")
WALLS = ("clamped", "sliding")
#: largest step in units of the distance to the singular point u = 0: the series' terms fall like STEP_RATIO^n
STEP_RATIO = 0.3
#: largest step times sqrt(kappa r_out^2) (an upper bound of |omega| r_out): the oscillating/exponential part of a
#: step's series then peaks at ~exp(STEP_PHASE) before it falls (a few digits of cancellation, absorbed by the
#: working precision)
STEP_PHASE = 3.0
#: fewest Taylor terms per step (so that a coefficient that vanishes by accident does not end the sum)
MIN_TERMS = 12


def _operator(kappa_hat, theta, nu):
    """``A = D^{-1} Gamma r_out^2`` as nested tuples (``1/(1 + lam) = (1 - nu)/2`` exactly)."""
    c, s = mpmath.cos(theta), mpmath.sin(theta)
    h = (1 - nu) / 2
    return ((kappa_hat * c * h, -kappa_hat * s * h), (kappa_hat * s, kappa_hat * c))


class _Fundamental:
    """The four fundamental solutions carried from ``u_in`` to ``1``: values, derivatives and torque integrals."""

    def __init__(self, A, u_in, stops, kappa_hat, theta, tol, torque=False):
        self.A, self.tol, self.with_torque = A, tol, torque
        self.sin, self.cos = mpmath.sin(theta), mpmath.cos(theta)
        # state of solution k: (v_r, v_t, v_r', v_t'); start: the unit vectors at u_in
        state = [[mpmath.mpf(int(i == k)) for i in range(4)] for k in range(4)]
        self.at = {}  # u -> list over k of (v_r, v_t, v_r', v_t')
        self.torque = [mpmath.mpf(0)] * 4  # int_{u_in}^{1} u^2 (sin v_r + cos v_t) du, per solution
        u = u_in
        self.at[u] = [list(s) for s in state]
        z_bound = mpmath.sqrt(kappa_hat) if kappa_hat > 0 else mpmath.mpf(0)
        for stop in stops:
            while u < stop:
                h_max = STEP_RATIO * u
                if z_bound > 0:
                    h_max = min(h_max, STEP_PHASE / z_bound)
                h = min(h_max, stop - u)
                state = self._step(u, h, state)
                u = u + h if stop - u > h else stop
            self.at[u] = [list(s) for s in state]

    def _step(self, u0, h, states):
        """``(v, v')`` at ``u0 + h`` from ``(v, v')`` at ``u0`` for the four solutions (and their torque integrals)."""
        (a00, a01), (a10, a11) = self.A
        u02, two_u0 = u0 * u0, 2 * u0
        sn, cs = self.sin, self.cos
        K = len(states)
        # Taylor coefficients c_n = (r, t) of each solution: c_0 = v, c_1 = v'
        coef = [[(s[0], s[1]), (s[2], s[3])] for s in states]
        value = [[s[0] + s[2] * h, s[1] + s[3] * h] for s in states]
        deriv = [[s[2], s[3]] for s in states]
        largest = [max(abs(s[0]) + abs(s[1]), (abs(s[2]) + abs(s[3])) * h, self.tol) for s in states]
        hp = [mpmath.mpf(1), h, h * h]  # h^0, h^1, h^2 (extended as needed)

        def moment(n):  # int_0^h (u0 + t)^2 t^n dt
            while len(hp) <= n + 3:
                hp.append(hp[-1] * h)
            return u02 * hp[n + 1] / (n + 1) + two_u0 * hp[n + 2] / (n + 2) + hp[n + 3] / (n + 3)

        torque = [mpmath.mpf(0)] * K
        if self.with_torque:
            for k in range(K):
                torque[k] = sum((sn * coef[k][n][0] + cs * coef[k][n][1]) * moment(n) for n in range(2))
        zero = (mpmath.mpf(0), mpmath.mpf(0))
        done = [False] * K
        small = [0] * K
        n = 0
        while not all(done):
            m = n + 2
            while len(hp) <= m:
                hp.append(hp[-1] * h)
            hm, hm1 = hp[m], hp[m - 1]
            denom = u02 * (n + 1) * (n + 2)
            f1, f0 = u0 * (n + 1) * (2 * n + 1), n * n - 1
            mom = moment(m) if self.with_torque else None
            for k in range(K):
                if done[k]:
                    continue
                c = coef[k]
                cn, cn1 = c[n], c[n + 1]
                cm1 = c[n - 1] if n >= 1 else zero
                cm2 = c[n - 2] if n >= 2 else zero
                w0 = u02 * cn[0] + two_u0 * cm1[0] + cm2[0]
                w1 = u02 * cn[1] + two_u0 * cm1[1] + cm2[1]
                nr = -(f1 * cn1[0] + f0 * cn[0] + a00 * w0 + a01 * w1) / denom
                nt = -(f1 * cn1[1] + f0 * cn[1] + a10 * w0 + a11 * w1) / denom
                c.append((nr, nt))
                value[k][0] += nr * hm
                value[k][1] += nt * hm
                deriv[k][0] += m * nr * hm1
                deriv[k][1] += m * nt * hm1
                if mom is not None:
                    torque[k] += (sn * nr + cs * nt) * mom
                size = (abs(nr) + abs(nt)) * hm * (m + 1)
                if size > largest[k]:
                    largest[k] = size
                small[k] = small[k] + 1 if size <= self.tol * largest[k] else 0
                if small[k] >= 3 and m >= MIN_TERMS:
                    done[k] = True
            n += 1
        for k in range(K):
            self.torque[k] += torque[k]
        return [[value[k][0], value[k][1], deriv[k][0], deriv[k][1]] for k in range(K)]


def _rows(fund, u_in, inner, wall, kappa_hat):
    """The 4x4 boundary matrix (rows: conditions; columns: fundamental solutions) and the right-hand side."""
    start, end = fund.at[u_in], fund.at[mpmath.mpf(1)]
    M = mpmath.matrix(4, 4)
    for k in range(4):
        v0, v1 = start[k], end[k]
        M[0, k] = v0[0]  # d_r(r_in) = delta
        M[1, k] = v0[1] if inner == "clamped" else v0[3] - v0[1] / u_in
        M[2, k] = v1[0]  # d_r(r_out) = 0
        if wall == "clamped":
            M[3, k] = v1[1]
        elif inner == "sliding" and kappa_hat == 0:
            M[3, k] = fund.torque[k]  # the limit kappa -> 0+: torque balance (rotation otherwise free)
        else:
            M[3, k] = v1[3] - v1[1]
    return M, mpmath.matrix([1, 0, 0, 0])


def boundary_matrix(*, kappa, theta, nu, r_in, r_out, inner, wall, dps=50):
    """The 4x4 boundary matrix of the fundamental solutions at ``dps`` digits (its determinant vanishes at a
    resonance of the scene: the homogeneous problem has a non-trivial solution there)."""
    with mpmath.workdps(dps):
        kappa_hat = mpmath.mpf(float(kappa)) * mpmath.mpf(float(r_out)) ** 2
        th, n = mpmath.mpf(float(theta)), mpmath.mpf(float(nu))
        u_in = mpmath.mpf(float(r_in)) / mpmath.mpf(float(r_out))
        fund = _Fundamental(_operator(kappa_hat, th, n), u_in, [mpmath.mpf(1)], kappa_hat, th,
                            mpmath.mpf(10) ** (-dps), torque=(inner == wall == "sliding" and kappa_hat == 0))
        return _rows(fund, u_in, inner, wall, kappa_hat)[0]


def reference_inclusion(r, *, kappa, theta, nu, r_in, delta, r_out, inner="clamped", wall="clamped", digits=30,
                        extra=20, max_dps=3000):
    """``(d_r, d_theta)`` of the inclusion scene as lists of ``mpmath.mpf``, to about ``digits`` digits (normwise).

    Parameters
    ----------
    r : sequence of float
        Radii in ``[r_in, r_out]``.
    kappa, theta, nu : float
        Material (``kappa >= 0``, ``nu`` in (-1, 1)); exact binary doubles.
    r_in, delta, r_out : float
        Inclusion radius, the radial displacement of its edge, the outer radius.
    inner, wall : {"clamped", "sliding"}
        Tangential condition at ``r_in``; the outer wall.

    Examples
    --------
    >>> d_r, d_t = reference_inclusion([0.5], kappa=0.0, theta=0.0, nu=0.0, r_in=0.25, delta=0.1, r_out=1.0,
    ...                                digits=20)
    >>> round(float(d_r[0]), 15), float(d_t[0])  # delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2)
    (0.04, 0.0)
    """
    if inner not in INNER:
        raise ValueError(f"inner={inner!r} is not one of {', '.join(INNER)}")
    if wall not in WALLS:
        raise ValueError(f"wall={wall!r} is not one of {', '.join(WALLS)}")
    rs_f = [float(x) for x in r]
    if not 0 < float(r_in) < float(r_out) or any(not float(r_in) <= x <= float(r_out) for x in rs_f):
        raise ValueError("need 0 < r_in < r_out and every r in [r_in, r_out]")
    # the fundamental solutions grow like exp(|Im omega| r_out) <= exp(sqrt(kappa) r_out): start with those digits
    growth = 2.0 * math.sqrt(max(float(kappa), 0.0)) * float(r_out) / math.log(10.0)
    dps = digits + extra + int(growth)
    previous = None
    while dps <= max_dps:
        with mpmath.workdps(dps):
            try:
                result = _solve(rs_f, kappa, theta, nu, r_in, delta, r_out, inner, wall, dps)
            except ZeroDivisionError:  # the superposition is singular to this precision: more digits
                previous = None
                dps *= 2
                continue
            norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(*result))
            if previous is not None:
                diff = max(mpmath.sqrt((a - c) ** 2 + (b - d) ** 2) for a, b, c, d in zip(*result, *previous))
                if norm == 0 or diff <= norm * mpmath.mpf(10) ** (-digits):
                    return result
            previous = result
        dps *= 2
    raise ArithmeticError(f"reference did not converge to {digits} digits below dps {max_dps}")


def _solve(rs_f, kappa, theta, nu, r_in, delta, r_out, inner, wall, dps):
    ro = mpmath.mpf(float(r_out))
    kappa_hat = mpmath.mpf(float(kappa)) * ro**2
    th, n = mpmath.mpf(float(theta)), mpmath.mpf(float(nu))
    u_in = mpmath.mpf(float(r_in)) / ro
    us = [mpmath.mpf(x) / ro for x in rs_f]
    stops = sorted(set(x for x in us if x > u_in) | {mpmath.mpf(1)})
    fund = _Fundamental(_operator(kappa_hat, th, n), u_in, stops, kappa_hat, th, mpmath.mpf(10) ** (-dps),
                        torque=(inner == wall == "sliding" and kappa_hat == 0))
    M, rhs = _rows(fund, u_in, inner, wall, kappa_hat)
    y0 = mpmath.lu_solve(M, rhs)
    d = mpmath.mpf(float(delta))
    d_r, d_t = [], []
    for x in us:
        cols = fund.at[x]
        d_r.append(d * sum(y0[k] * cols[k][0] for k in range(4)))
        d_t.append(d * sum(y0[k] * cols[k][1] for k in range(4)))
    return d_r, d_t

