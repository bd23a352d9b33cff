r"""The inflated inclusion: the annulus ``r_in <= r <= r_out`` without body force (builders; checks in
:mod:`.inclusion_checks`).

The scene (:class:`~oddgrowth.theory.growth.inclusion.Inclusion`): ``D L1 v + Gamma v = 0``, ``d_r(r_in) = delta``,
at ``r_in`` ``d_theta = 0`` (inner clamped, "C") or zero shear ``d_theta' - d_theta/r = 0`` (inner sliding, "S"),
at ``r_out`` the wall (clamped: ``d = 0``; sliding: ``d_r = 0`` and zero shear).  Combinations are named
inner-outer: ``CC, CS, SC, SS``.

* ``kappa = 0``: the components decouple, ``L1 d_r = L1 d_theta = 0``, so both are ``a r + b/r``.
  ``d_r = delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2)`` for every combination (both walls fix ``d_r``): the
  response depends on the geometry only.  ``d_theta = c r + e/r`` with homogeneous conditions: the 2x2 system for
  ``(c, e)`` (:func:`tangential_system`) is regular for ``CC``, ``CS``, ``SC`` (``d_theta = 0``) and singular for
  ``SS``: a rigid rotation ``B r`` (no shear anywhere) is free.
* The torque identity ``r^2 L1 f = (r^2 (f' - f/r))'`` and the theta equation
  ``L1 d_theta + kappa (sin d_r + cos d_theta) = 0`` give, on the annulus,
  ``[r^2 (d_theta' - d_theta/r)]_{r_in}^{r_out} = -kappa int_{r_in}^{r_out} r^2 (sin d_r + cos d_theta) dr``:
  with the inner shear zero, the outer shear condition is (for ``kappa > 0``) the torque balance.  As
  ``kappa -> 0+`` (``SS``) it fixes the rotation: ``B = -delta r_in tan(theta)/(r_out^2 + r_in^2)``
  (:func:`rotation_limit`), also the solvability condition of the ``O(kappa)`` problem
  (:func:`rotation_limit_from_perturbation`, whose particular solution carries ``r log r``).
* Resonances at small ``kappa``.  ``SS``: the rotation is pinned by ``kappa cos(theta)`` only, so near
  ``theta = pi/2`` the pinning cancels against the ``O(kappa^2)`` coupling: ``cos(theta_res) = kappa (1 - nu)
  (r_out^2 - r_in^2)^2/(48 (r_out^2 + r_in^2)) + ...`` (:func:`ss_rotation_resonance`; ``r_in -> 0`` gives the full
  disk's ``kappa r_out^2 (1 - nu)/48``).  ``CS``: the rotation is pinned by the inner clamp through the lever
  ``r_in`` (the clamped rotation ``B (r - r_in^2/r)`` has inner shear ``2 B``), so
  ``kappa_res cos(theta) = 8 r_in^2/r_out^4 + O(r_in^4)`` (:func:`cs_rotation_resonance`).
* The Bessel solution: ``Z1(omega r) a`` with ``Z1`` = ``J1``, ``Y1`` (or ``H1``, and ``I1``, ``K1`` of
  ``sqrt(-omega^2) r``) solves the system when ``A a = omega^2 a`` (:func:`mode_identities`); the shear of a mode is
  ``-omega Z2(omega r)`` (``+k I2``, ``-k K2``: :func:`shear_identities`); the torque of a mode
  ``int r^2 Z1(omega r) dr = r^2 Z2(omega r)/omega`` (:func:`torque_identities`); four modes and a 4x4 boundary
  system (:func:`closed_form_mp`).  The frequency derivatives used by the float64 confluent branch are
  :func:`frequency_derivative_identities`.  For small ``|x| = |omega^2| r_out^2`` the modes as entire functions of
  ``x``: :func:`outward_series`, :func:`inward_series` (the float64 ``"series"`` branch).  The plain ``J1/Y1``
  basis is ill-conditioned for complex frequencies
  (:func:`wall_system_condition`): the reason for the scaled Hankel basis of :mod:`oddgrowth.numerics.inclusion`.
"""

from __future__ import annotations

import functools

import mpmath
import sympy as sp

from . import polar
from .sliding import traction
from .symbols import delta, kappa, nu, r, r_in, r_out, theta

__all__ = [
    "COMBINATIONS",
    "B",
    "closed_form_mp",
    "closed_form_solution",
    "cs_rotation_resonance",
    "elastic_coefficients",
    "elastic_d_r",
    "frequency_derivative_identities",
    "inward_bessel_mp",
    "inward_coefficients",
    "inward_series",
    "lower_cylinder",
    "mode_identities",
    "outward_series",
    "rotation_limit",
    "rotation_limit_from_perturbation",
    "shear_identities",
    "ss_rotation_resonance",
    "tangential_system",
    "torque_identities",
    "torque_identity",
    "unit_operator",
    "wall_determinant_mp",
    "wall_system_condition",
]

#: (inner, outer) conditions on the tangential displacement
COMBINATIONS = (("clamped", "clamped"), ("clamped", "sliding"), ("sliding", "clamped"), ("sliding", "sliding"))
B = sp.Symbol("B", real=True)  # amplitude of a rigid rotation d_theta = B r
k = sp.Symbol("k", positive=True)  # a frequency
z = sp.Symbol("z", positive=True)


def lower_cylinder(expr: sp.Expr) -> sp.Expr:
    """Rewrite ``J_n, Y_n, I_n, K_n`` of integer order ``n >= 2`` by their three-term recurrences
    (``C_n = 2(n-1)/z C_{n-1} - C_{n-2}`` for ``J, Y``; ``I_n = I_{n-2} - 2(n-1)/z I_{n-1}``;
    ``K_n = K_{n-2} + 2(n-1)/z K_{n-1}``), so that identities reduce to orders 0 and 1."""
    rules = {
        sp.besselj: lambda n, x: 2 * (n - 1) / x * sp.besselj(n - 1, x) - sp.besselj(n - 2, x),
        sp.bessely: lambda n, x: 2 * (n - 1) / x * sp.bessely(n - 1, x) - sp.bessely(n - 2, x),
        sp.besseli: lambda n, x: sp.besseli(n - 2, x) - 2 * (n - 1) / x * sp.besseli(n - 1, x),
        sp.besselk: lambda n, x: sp.besselk(n - 2, x) + 2 * (n - 1) / x * sp.besselk(n - 1, x),
    }
    while True:
        new = expr.replace(
            lambda e: type(e) in rules and e.args[0].is_Integer and e.args[0] >= 2,
            lambda e: rules[type(e)](e.args[0], e.args[1]),
        )
        if new == expr:
            return expr
        expr = new


def _reduce(expr):
    return sp.simplify(sp.expand(lower_cylinder(sp.expand_func(expr))))


# --- kappa = 0 ---------------------------------------------------------------------------------------------------
def elastic_coefficients() -> tuple[sp.Expr, sp.Expr]:
    """``(a, b)`` of the elastic ``d_r = a r + b/r`` with ``d_r(r_in) = delta``, ``d_r(r_out) = 0``."""
    a, b = sp.symbols("a b")
    solution = sp.solve([(a * r + b / r).subs(r, r_in) - delta, (a * r + b / r).subs(r, r_out)], [a, b], dict=True)[0]
    return sp.factor(solution[a]), sp.factor(solution[b])


def elastic_d_r() -> sp.Expr:
    """``d_r`` at ``kappa = 0``: ``a r + b/r = delta r_in (r_out^2/r - r)/(r_out^2 - r_in^2)`` (every combination)."""
    a, b = elastic_coefficients()
    return a * r + b / r


def tangential_system(inner: str, wall: str) -> sp.Matrix:
    """Rows of the homogeneous conditions on ``d_theta = c r + e/r`` at ``kappa = 0`` (columns ``c``, ``e``)."""
    modes = (r, 1 / r)

    def row(kind, at):
        return [(f if kind == "clamped" else traction(f)).subs(r, at) for f in modes]

    return sp.Matrix([row(inner, r_in), row(wall, r_out)])


def rotation_limit() -> sp.Expr:
    """``B``: the rotation the torque balance fixes with the elastic ``d_r`` (both walls sliding, ``kappa -> 0+``)."""
    torque = sp.integrate(r**2 * (sp.sin(theta) * elastic_d_r() + sp.cos(theta) * B * r), (r, r_in, r_out))
    (solution,) = sp.solve(sp.Eq(torque, 0), B)
    return sp.factor(sp.simplify(solution))


def rotation_limit_from_perturbation() -> sp.Expr:
    """``B`` from the ``O(kappa)`` theta equation ``L1 d1 = -(sin d_r0 + cos B r)`` with zero shear at both walls.

    The elastic ``d_r0 = a r + b/r`` makes the particular solution ``a3 r^3 + a1 r log r``
    (``L1 r^3 = 8 r``, ``L1 (r log r) = 2/r``); ``C r`` has no shear and ``C2/r`` has ``-2 C2/r^2``: the two wall
    conditions fix ``C2`` and ``B``.
    """
    a3, a1, C1, C2 = sp.symbols("a3 a1 C1 C2")
    d1 = a3 * r**3 + a1 * r * sp.log(r) + C1 * r + C2 / r
    residual = polar.L1(d1) + sp.sin(theta) * elastic_d_r() + sp.cos(theta) * B * r
    numerator = sp.Poly(sp.numer(sp.together(sp.expand(residual * r))), r)  # a polynomial in r: r^0 and r^2
    if numerator.degree() > 2 or numerator.coeff_monomial(r) != 0:
        raise ArithmeticError(f"the O(kappa) residual is not in span(r, 1/r): {residual}")
    coeffs = sp.solve([numerator.coeff_monomial(r**2), numerator.coeff_monomial(1)], [a3, a1], dict=True)[0]
    walls = [sp.simplify(traction(d1.subs(coeffs)).subs(r, at)) for at in (r_in, r_out)]
    solution = sp.solve(walls, [B, C2], dict=True)[0]
    return sp.factor(sp.simplify(solution[B]))


def torque_identity() -> sp.Expr:
    """``r^2 [L1 g + kappa (sin f + cos g)] - (r^2 (g' - g/r))' - kappa r^2 (sin f + cos g)`` for any ``f, g``
    (zero): the theta equation times ``r^2`` is the derivative of the shear moment plus the odd torque density."""
    f, g = sp.Function("f")(r), sp.Function("g")(r)
    density = kappa * (sp.sin(theta) * f + sp.cos(theta) * g)
    return r**2 * (polar.L1(g) + density) - sp.diff(r**2 * traction(g), r) - r**2 * density


def ss_rotation_resonance() -> sp.Expr:
    """``gamma`` with ``cos(theta_res) = gamma kappa + ...`` for both walls sliding (the rotation mode).

    ``theta = pi/2 - O(kappa)``, homogeneous data: ``d_theta = B r + ...``, ``d_r = kappa d_r1 + ...`` with
    ``(1 + lam) L1 d_r1 = B r`` (sin = 1), ``d_r1(r_in) = d_r1(r_out) = 0``; the ``O(kappa^2)`` theta equation
    ``L1 d_theta2 + d_r1 + gamma B r = 0`` with zero shear at both walls is solvable iff
    ``int r^2 (d_r1 + gamma B r) dr = 0``.
    """
    a, b, gamma = sp.symbols("a b gamma")
    lam_plus_1 = 2 / (1 - nu)
    d_r1 = B * r**3 / (8 * lam_plus_1) + a * r + b / r
    ab = sp.solve([d_r1.subs(r, r_in), d_r1.subs(r, r_out)], [a, b], dict=True)[0]
    d_r1 = d_r1.subs(ab)
    torque = sp.integrate(r**2 * (d_r1 + gamma * B * r), (r, r_in, r_out))
    (solution,) = sp.solve(sp.Eq(torque, 0), gamma)
    return sp.factor(sp.simplify(solution))


def cs_rotation_resonance() -> sp.Expr:
    """Leading ``kappa_res cos(theta)`` of the inner-clamped, outer-sliding scene as ``r_in -> 0``.

    The clamped rotation ``d_theta = B (r - r_in^2/r)`` has shear ``2 B`` at ``r_in`` and ``2 B r_in^2/r_out^2`` at
    ``r_out``; the outer condition needs the torque identity ``r_in^2 shear(r_in) = kappa torque`` (zero outer
    shear), whose leading torque is ``cos(theta) B int r^2 (r - r_in^2/r) dr``: at leading order in ``r_in^2`` the
    product ``kappa cos(theta)`` solves ``2 B r_in^2 = kappa cos(theta) B r_out^4/4``.
    """
    kc = sp.Symbol("kc")
    mode = B * (r - r_in**2 / r)
    inner_moment = r_in**2 * traction(mode).subs(r, r_in)
    torque = kc * sp.integrate(r**2 * mode, (r, r_in, r_out))
    (solution,) = sp.solve(sp.Eq(inner_moment, sp.series(torque, r_in, 0, 2).removeO()), kc)
    return sp.factor(solution)


# --- the Bessel solution --------------------------------------------------------------------------------------------
def unit_operator() -> sp.Matrix:
    """``A/kappa = D^{-1} Rot(theta) = [[(1 - nu) cos/2, -(1 - nu) sin/2], [sin, cos]]`` (``1/(1 + lam)``
    ``= (1 - nu)/2``)."""
    return sp.Matrix([[(1 - nu) * sp.cos(theta) / 2, -(1 - nu) * sp.sin(theta) / 2], [sp.sin(theta), sp.cos(theta)]])


def mode_identities() -> sp.Matrix:
    """``L1 Z1(k r) + k^2 Z1(k r)`` for ``J, Y`` and ``L1 C1(k r) - k^2 C1(k r)`` for ``I, K`` (all zero)."""
    out = [polar.L1(f(1, k * r)) + k**2 * f(1, k * r) for f in (sp.besselj, sp.bessely)]
    out += [polar.L1(f(1, k * r)) - k**2 * f(1, k * r) for f in (sp.besseli, sp.besselk)]
    return sp.Matrix([_reduce(e) for e in out])


def shear_identities() -> sp.Matrix:
    """``(d/dr - 1/r) Z1(k r) + k Z2(k r)`` (``J, Y``), ``- k I2``, ``+ k K2`` (all zero)."""
    out = [traction(f(1, k * r)) + k * f(2, k * r) for f in (sp.besselj, sp.bessely)]
    out += [traction(sp.besseli(1, k * r)) - k * sp.besseli(2, k * r),
            traction(sp.besselk(1, k * r)) + k * sp.besselk(2, k * r)]
    return sp.Matrix([_reduce(e) for e in out])


def torque_identities() -> sp.Matrix:
    """``(r^2 Z2(k r)/k)' - r^2 Z1(k r)`` (``J, Y``), ``(r^2 I2/k)' - r^2 I1``, ``(-r^2 K2/k)' - r^2 K1`` (zero)."""
    out = [sp.diff(r**2 * f(2, k * r) / k, r) - r**2 * f(1, k * r) for f in (sp.besselj, sp.bessely)]
    out += [sp.diff(r**2 * sp.besseli(2, k * r) / k, r) - r**2 * sp.besseli(1, k * r),
            sp.diff(-(r**2) * sp.besselk(2, k * r) / k, r) - r**2 * sp.besselk(1, k * r)]
    return sp.Matrix([_reduce(e) for e in out])


def frequency_derivative_identities() -> sp.Matrix:
    """The frequency derivatives of the confluent branch (all zero), ``u`` the radius, ``Z`` (``w``) the frequency:

    ``d/dZ J1(Zu) = u J0(Zu) - J1(Zu)/Z``; ``d/dZ [-Z J2(Zu)] = J2(Zu) - Zu J1(Zu)`` (and ``Y``);
    ``d/dw I1(wu) = u I0 - I1/w``; ``d/dw K1(wu) = -u K0 - K1/w``; ``d/dw [w I2(wu)] = wu I1 - I2``;
    ``d/dw [-w K2(wu)] = wu K1 + K2``.
    """
    u, Z = sp.symbols("u Z", positive=True)
    out = []
    for f in (sp.besselj, sp.bessely):
        out.append(sp.diff(f(1, Z * u), Z) - (u * f(0, Z * u) - f(1, Z * u) / Z))
        out.append(sp.diff(-Z * f(2, Z * u), Z) - (f(2, Z * u) - Z * u * f(1, Z * u)))
    I_, K_ = sp.besseli, sp.besselk
    out.append(sp.diff(I_(1, Z * u), Z) - (u * I_(0, Z * u) - I_(1, Z * u) / Z))
    out.append(sp.diff(K_(1, Z * u), Z) - (-u * K_(0, Z * u) - K_(1, Z * u) / Z))
    out.append(sp.diff(Z * I_(2, Z * u), Z) - (Z * u * I_(1, Z * u) - I_(2, Z * u)))
    out.append(sp.diff(-Z * K_(2, Z * u), Z) - (Z * u * K_(1, Z * u) + K_(2, Z * u)))
    return sp.Matrix([_reduce(e) for e in out])


def modal_residual() -> sp.Matrix:
    """``D L1 [f a] + Gamma f a`` for ``L1 f = -mu f`` and ``a = (mu - kappa cos, kappa sin)``, divided by ``f``, plus
    ``(det(Gamma - mu D), 0)`` (zero): the residual is ``-det(Gamma - mu D) e_r``, zero at the eigenvalues of ``A``."""
    mu = sp.Symbol("mu")
    lam_ = (1 + nu) / (1 - nu)
    a = sp.Matrix([mu - kappa * sp.cos(theta), kappa * sp.sin(theta)])
    Gamma = kappa * sp.Matrix([[sp.cos(theta), -sp.sin(theta)], [sp.sin(theta), sp.cos(theta)]])
    D = sp.diag(1 + lam_, 1)
    residual = (Gamma - mu * D) * a  # L1 f = -mu f
    char = (Gamma - mu * D).det()
    return sp.Matrix([sp.cancel(sp.expand_trig(residual[0] + char)), sp.simplify(residual[1])])


# --- series of the modes in x = omega^2 r_out^2 (the float64 "series" branch) --------------------------------
@functools.cache
def inward_coefficients(n: int = 30) -> tuple:
    """Exact ``h_k = (H_k + H_{k+1})/4`` (harmonic numbers) of the inward series (:func:`inward_series`)."""
    return tuple(sp.Rational(sp.harmonic(k) + sp.harmonic(k + 1), 4) for k in range(n))


def outward_series(x: sp.Symbol, u: sp.Symbol, n: int) -> sp.Expr:
    """``P(x; u) = 2 J1(sqrt(x) u)/sqrt(x) = sum_k c_k x^k u^(2k+1)``, ``c_k = (-1/4)^k/(k! (k+1)!)`` (entire in
    ``x``; ``P(0; u) = u``), to ``n`` terms."""
    from .solution import bessel_series_coeffs

    c = bessel_series_coeffs(n)
    return sum(c[j] * x**j * u ** (2 * j + 1) for j in range(n))


def inward_series(x: sp.Symbol, u: sp.Symbol, n: int) -> sp.Expr:
    """``F(x; u) = 1/u + sum_k c_k x^(k+1) u^(2k+1) (h_k - log(u)/2)``, to ``n`` terms: entire in ``x``,
    ``F(0; u) = 1/u``, ``L1 F = -x F``.

    It is ``-(pi sqrt(x)/2) [Y1(sqrt(x) u) - (2/pi) J1(sqrt(x) u) log(sqrt(x)/2)] + (gamma_E/2) x P(x; u)``
    (DLMF 10.8.1: the ``log(sqrt x)`` and Euler's constant are multiples of the outward solution, dropped), so the
    pair ``P, F`` spans the modes of each eigenvalue with no branch point at ``x = 0``: matrix functions of ``A`` by
    power sums of its eigenvalues, exact through ``kappa -> 0`` and the double root.
    """
    from .solution import bessel_series_coeffs

    c, h = bessel_series_coeffs(n), inward_coefficients(n)
    return 1 / u + sum(c[j] * x ** (j + 1) * u ** (2 * j + 1) * (h[j] - sp.log(u) / 2) for j in range(n))


def inward_bessel_mp(x, u):
    """The closed form of :func:`inward_series` (mpmath, ``x > 0``)."""
    Z = mpmath.sqrt(x)
    jy = mpmath.bessely(1, Z * u) - 2 / mpmath.pi * mpmath.besselj(1, Z * u) * mpmath.log(Z / 2)
    return -(mpmath.pi * Z / 2) * jy + mpmath.euler / 2 * x * (2 / Z) * mpmath.besselj(1, Z * u)


# --- mpmath: the closed form and its wall system ----------------------------------------------------------------
def _operator_mp(kappa_hat, theta_, nu_):
    c, s = mpmath.cos(theta_), mpmath.sin(theta_)
    h = (1 - nu_) / 2
    return mpmath.matrix([[kappa_hat * c * h, -kappa_hat * s * h], [kappa_hat * s, kappa_hat * c]])


def _eigenpairs(A):
    tr, det = A[0, 0] + A[1, 1], A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]
    root = mpmath.sqrt(mpmath.mpc(tr * tr - 4 * det))
    pairs = []
    for mu in ((tr - root) / 2, (tr + root) / 2):
        from_row0 = (-A[0, 1], A[0, 0] - mu)
        from_row1 = (A[1, 1] - mu, -A[1, 0])
        size = lambda v: abs(v[0]) + abs(v[1])  # noqa: E731
        pairs.append((mu, from_row0 if size(from_row0) >= size(from_row1) else from_row1))
    return pairs


def _jy_columns(A, u_in):
    """Real columns from the textbook modes: ``J1(Z u) a``, ``Y1(Z u) a`` (``Z = sqrt(mu)``) for a real ``mu > 0``,
    ``I1(y u) a``, ``K1(y u) a`` (``y = sqrt(-mu)``) for a real ``mu < 0``, and the real and imaginary parts of the
    first mode's ``J1, Y1`` for a complex pair (the second mode is their conjugate).  Each column is
    ``(value(u), shear(u), a, part)``, ``part`` picking ``re`` or ``im`` of complex values."""
    pairs = _eigenpairs(A)
    cols = []
    if mpmath.im(pairs[0][0]) != 0:
        mu, a = pairs[0]
        Z = mpmath.sqrt(mu)
        return [(lambda u, f=f, Z=Z: f(1, Z * u), lambda u, f=f, Z=Z: -Z * f(2, Z * u), a, part)
                for f in (mpmath.besselj, mpmath.bessely) for part in (mpmath.re, mpmath.im)]
    for mu, a in pairs:
        a = (mpmath.re(a[0]), mpmath.re(a[1]))
        mu = mpmath.re(mu)
        if mu > 0:
            Z = mpmath.sqrt(mu)
            cols.extend((lambda u, f=f, Z=Z: f(1, Z * u), lambda u, f=f, Z=Z: -Z * f(2, Z * u), a, None)
                        for f in (mpmath.besselj, mpmath.bessely))
        else:
            y = mpmath.sqrt(-mu)
            cols.append((lambda u, y=y: mpmath.besseli(1, y * u), lambda u, y=y: y * mpmath.besseli(2, y * u), a,
                         None))
            cols.append((lambda u, y=y: mpmath.besselk(1, y * u), lambda u, y=y: -y * mpmath.besselk(2, y * u), a,
                         None))
    return cols


def _scaled_columns(A, u_in):
    """The float64 evaluator's basis at high precision: ``J1(Zu)`` normalised at 1, ``H1(Zu)`` at ``u_in``, with
    ``Z`` of non-negative imaginary part (``H1`` is then the mode that decays outward)."""
    cols = []
    for mu, a in _eigenpairs(A):
        Z = mpmath.sqrt(mu)
        if mpmath.im(Z) < 0 or (mpmath.im(Z) == 0 and mpmath.re(Z) < 0):
            Z = -Z
        n_p = mpmath.sqrt(abs(mpmath.besselj(1, Z)) ** 2 + abs(mpmath.besselj(2, Z)) ** 2)
        # H1(Z u) = -(2/pi) K1(-i Z u) (DLMF 10.27.8), evaluated as K (mpmath's H1 is J + iY, which cancels like
        # exp(2 Im Z u)); the shear of K1(c u) is -c K2(c u)
        c = -1j * Z
        n_q = abs(mpmath.besselk(1, c * u_in))
        cols.append((lambda u, Z=Z, n=n_p: mpmath.besselj(1, Z * u) / n,
                     lambda u, Z=Z, n=n_p: -Z * mpmath.besselj(2, Z * u) / n, a, None))
        cols.append((lambda u, c=c, n=n_q: mpmath.besselk(1, c * u) / n,
                     lambda u, c=c, n=n_q: -c * mpmath.besselk(2, c * u) / n, a, None))
    return cols


def _entry(part, x):
    return x if part is None else part(x)


def _wall_matrix(cols, u_in, inner, wall):
    M = mpmath.matrix(4, 4)
    for j, (f, fs, a, part) in enumerate(cols):
        M[0, j] = _entry(part, f(u_in) * a[0])
        M[1, j] = _entry(part, (f(u_in) if inner == "clamped" else fs(u_in)) * a[1])
        M[2, j] = _entry(part, f(1) * a[0])
        M[3, j] = _entry(part, (f(1) if wall == "clamped" else fs(1)) * a[1])
    return M


def wall_system_condition(kappa_hat, theta_, nu_, u_in, inner, wall, basis="JY"):
    """2-norm condition number of the 4x4 wall system (rows: the four conditions, columns: the modes) in the plain
    ``J1/Y1`` basis (``basis="JY"``) or the scaled ``J1/H1`` basis of the float64 evaluator (``"scaled"``), at the
    current mpmath precision (raise it: the plain basis needs many digits).  For complex frequencies the plain
    basis's two functions of a mode both grow like ``exp(Im Z u)``: nearly parallel columns, and the same factor of
    cancellation when the solution is summed from them."""
    A = _operator_mp(mpmath.mpf(kappa_hat), mpmath.mpf(theta_), mpmath.mpf(nu_))
    u_in = mpmath.mpf(u_in)
    cols = _jy_columns(A, u_in) if basis == "JY" else _scaled_columns(A, u_in)
    sv = mpmath.svd_c(_wall_matrix(cols, u_in, inner, wall), compute_uv=False)
    return max(sv) / min(sv)


def closed_form_solution(kappa_, theta_, nu_, r_in_, delta_, r_out_, inner="clamped", wall="clamped", basis="JY"):
    """``r -> (d_r, d_theta)`` from the ``J1/Y1`` modes and the 4x4 wall system (current mpmath precision).

    ``kappa = 0``: the elastic solution (both walls sliding: plus the rotation limit ``B r``).  Fails exactly at
    the double root (the eigenvectors coincide).  ``basis="scaled"``: the float64 evaluator's ``J1/H1`` basis instead
    (for ``kappa r_out^2`` far beyond 1e4, where the plain basis would need hundreds of digits).
    """
    u_in = r_in_ / r_out_
    if kappa_ == 0:
        slope = -u_in * mpmath.tan(theta_) / (1 + u_in**2) if inner == wall == "sliding" else 0

        def elastic(r_):
            u = r_ / r_out_
            return delta_ * u_in * (1 / u - u) / (1 - u_in**2), delta_ * slope * u

        return elastic
    A = _operator_mp(kappa_ * r_out_**2, theta_, nu_)
    cols = _jy_columns(A, u_in) if basis == "JY" else _scaled_columns(A, u_in)
    c = mpmath.lu_solve(_wall_matrix(cols, u_in, inner, wall), mpmath.matrix([1, 0, 0, 0]))

    def solution(r_):
        u = r_ / r_out_
        d_r = sum(c[j] * _entry(part, f(u) * a[0]) for j, (f, _, a, part) in enumerate(cols))
        d_t = sum(c[j] * _entry(part, f(u) * a[1]) for j, (f, _, a, part) in enumerate(cols))
        return delta_ * mpmath.re(d_r), delta_ * mpmath.re(d_t)

    return solution


def closed_form_mp(r_, kappa_, theta_, nu_, r_in_, delta_, r_out_, inner="clamped", wall="clamped"):
    """``(d_r, d_theta)`` at ``r_`` (:func:`closed_form_solution`)."""
    return closed_form_solution(kappa_, theta_, nu_, r_in_, delta_, r_out_, inner, wall)(r_)


def wall_determinant_mp(kappa_hat, theta_, nu_, u_in, inner, wall):
    """Determinant of the real ``J1/Y1`` wall system (zero at a resonance of the scene; real, so that a resonance is
    a sign change along a line of parameters)."""
    A = _operator_mp(kappa_hat, theta_, nu_)
    return mpmath.det(_wall_matrix(_jy_columns(A, u_in), u_in, inner, wall))
