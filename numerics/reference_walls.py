"""High-precision oracle for both walls and both growth sources (mpmath), independent of the float64 solvers.

Extends :mod:`oddgrowth.numerics.reference` (clamped wall, leading source) to

* ``wall="clamped"``: ``d(r_out) = 0``; ``wall="sliding"``: ``d_r(r_out) = 0`` and zero shear traction
  ``d_theta' - d_theta/r = 0`` at ``r_out``;
* ``source="leading"``: ``-lam r/R^2`` (paper App. C); ``source="exact"``: ``lam phi'(r)`` with the exact
  flattened-sphere ``phi = 4c^2/(c^2 + (r/R)^2)^2``, ``c = sqrt(4 - (r_out/R)^2)``;
* ``growth=``: other growth fields (the scaled sphere ``Sphere(R, amplitude)``, ``GaussianBump(amplitude, width)``)
  by their Taylor coefficients, written here for mpmath (:data:`FIELD_COEFFICIENTS`).

Two methods:

``"series"``
    Power series ``v = sum_k c_k r^{2k+1}``: ``4 (k+1)(k+2) D c_{k+1} = -Gamma c_k + f_k e_r`` with the Taylor
    coefficients ``f_k`` of the source ``lam phi'(r) = sum_k f_k r^{2k+1}`` (exact source:
    ``f_j = -(16 lam/(c^4 R^2)) (-1)^j (j+1)(j+2)/2 (c R)^{-2j}``, convergent for ``r_out < c R``, i.e.
    ``R > r_out/sqrt(2)``); the two free ``c_0`` fixed by the wall's two boundary conditions.  Valid everywhere
    (double root, ``kappa -> 0``); cancellation is absorbed by raising the precision.
``"boundary"`` (leading source only)
    Eigenvectors of ``D^{-1} Gamma``, ``v = r gamma + sum_i b_i J1(omega_i r) a_i``, the 2x2 boundary system by LU
    (sliding: ``d/dr J1(w r) - J1(w r)/r = -w J2(w r)``).  Fails at the double root.

``kappa = 0`` with the sliding wall: ``d_theta`` is then only fixed up to a rigid rotation; both methods return
the limit ``kappa -> 0+`` (the rotation fixed by the torque balance
``int_0^{r_out} r^2 (sin(theta) d_r + cos(theta) d_theta) dr = 0``, see :mod:`oddgrowth.derivations.sliding`).
Float inputs are taken as the exact binary doubles they are; the precision is doubled until two evaluations
agree to the requested digits.
"""

from __future__ import annotations

import math

import mpmath

__all__ = ["FIELD_COEFFICIENTS", "SOURCES", "WALLS", "reference_displacement_walls"]

WALLS = ("clamped", "sliding")
SOURCES = ("leading", "exact")


def _problem(kappa, theta, nu, R):
    lam = (1 + nu) / (1 - nu)
    c, s = mpmath.cos(theta), mpmath.sin(theta)
    K = ((kappa * c, -kappa * s), (kappa * s, kappa * c))
    D = (1 + lam, mpmath.mpf(1))
    return lam, K, D


def _source_coefficients(lam, R, r_out, source, n):
    """``f_k`` with ``lam phi'(r) = sum_k f_k r^{2k+1}`` (first ``n``) of the paper's sphere."""
    if source == "leading":
        return [-lam / R**2] + [mpmath.mpf(0)] * (n - 1)
    c2 = 4 - (r_out / R) ** 2
    pre = -16 * lam / (c2 * c2 * R**2)
    q = 1 / (c2 * R**2)
    return [pre * (-1) ** j * (j + 1) * (j + 2) / 2 * q**j for j in range(n)]


def _sphere_field_coefficients(lam, params, r_out, source, n):
    """``Sphere(R, amplitude)``: ``phi - 1 = E (phi_sphere - 1)``, so ``E`` times the sphere's coefficients."""
    E = mpmath.mpf(float(params.get("amplitude", 1.0)))
    return [E * f for f in _source_coefficients(lam, mpmath.mpf(float(params["R"])), r_out, source, n)]


def _gaussian_coefficients(lam, params, r_out, source, n):
    """``GaussianBump(A, w)``: ``lam phi' = -lam A (r/w^2) exp(-r^2/(2 w^2))``, so
    ``f_k = -(lam A/w^2) (-1/(2 w^2))^k / k!`` (entire: the series converges for every ``r_out``)."""
    if source != "exact":
        raise ValueError(f"source={source!r}: a Gaussian bump has no leading-order part; use source='exact'")
    A, w = mpmath.mpf(float(params["amplitude"])), mpmath.mpf(float(params["width"]))
    q = -1 / (2 * w * w)
    return [-lam * A / (w * w) * q**k / mpmath.factorial(k) for k in range(n)]


#: Taylor coefficients of ``lam phi'(r)`` of each growth field, by its registered name (``GrowthField.name``),
#: written here for mpmath from the field's definition (:mod:`oddgrowth.theory.growth`), not from its float code:
#: ``coefficients(lam, params, r_out, source, n)``
FIELD_COEFFICIENTS = {"sphere": _sphere_field_coefficients, "gaussian": _gaussian_coefficients}


def _field_params(growth) -> dict:
    """``{"name": ..., params}`` of ``growth`` (a dict like that, or a growth field: only its parameters are used)."""
    doc = growth if isinstance(growth, dict) else growth.to_dict()
    if doc.get("name") not in FIELD_COEFFICIENTS:
        raise ValueError(f"growth={doc!r}: no Taylor coefficients for this field (one of "
                         f"{', '.join(FIELD_COEFFICIENTS)})")
    return doc


def _series(rs, kappa, theta, nu, R, r_out, wall, source, tol, field=None):
    lam, K, D = _problem(kappa, theta, nu, R)
    scale = max(abs(kappa) * r_out**2, mpmath.mpf(1))
    sphere_R = R if field is None else (mpmath.mpf(float(field["R"])) if field["name"] == "sphere" else None)
    if source == "exact" and sphere_R is not None and not r_out**2 < (4 - (r_out / sphere_R) ** 2) * sphere_R**2:
        raise ValueError(f"R={float(sphere_R)!r}: the series of the exact source diverges at r_out (needs "
                         "R > r_out/sqrt 2)")
    f_cache: list = []

    def coefficients_of_source(n):
        if field is None:
            return _source_coefficients(lam, R, r_out, source, n)
        return FIELD_COEFFICIENTS[field["name"]](lam, field, r_out, source, n)

    def f(k):
        while len(f_cache) <= k:
            f_cache.extend(coefficients_of_source(2 * len(f_cache) + 8)[len(f_cache):])
        return f_cache[k]

    def coefficients(c0, forced):
        seq = [c0]
        k = 0
        largest = mpmath.mpf(0)
        while True:
            ck = seq[-1]
            rhs = [-(K[0][0] * ck[0] + K[0][1] * ck[1]), -(K[1][0] * ck[0] + K[1][1] * ck[1])]
            if forced:
                rhs[0] += f(k)
            denom = 4 * (k + 1) * (k + 2)
            nxt = (rhs[0] / (denom * D[0]), rhs[1] / (denom * D[1]))
            seq.append(nxt)
            k += 1
            size = (abs(nxt[0]) + abs(nxt[1])) * r_out ** (2 * k + 1)
            largest = max(largest, size)
            if k > 4 * math.sqrt(float(scale)) + 10 and size <= tol * largest and (not forced or k > 12):
                return seq

    def evaluate(seq, r):
        vr = vt = mpmath.mpf(0)
        for k, ck in enumerate(seq):
            p = r ** (2 * k + 1)
            vr += ck[0] * p
            vt += ck[1] * p
        return vr, vt

    def traction(seq, r):  # d_theta' - d_theta/r of sum c_k r^{2k+1} = sum 2k c_k r^{2k}
        return sum(2 * k * ck[1] * r ** (2 * k) for k, ck in enumerate(seq))

    zero, one = mpmath.mpf(0), mpmath.mpf(1)
    basis = [coefficients((one, zero), False), coefficients((zero, one), False)]
    particular = coefficients((zero, zero), True)

    def conditions(seq):
        vr, vt = evaluate(seq, r_out)
        return (vr, vt) if wall == "clamped" else (vr, traction(seq, r_out))

    if wall == "sliding" and kappa == 0:
        # rotation undetermined: take the kappa -> 0+ limit, torque int r^2 (sin d_r + cos d_theta) dr = 0
        c0r = -conditions(particular)[0] / conditions(basis[0])[0]

        def moment(seq, comp):  # int_0^r_out r^2 v_comp dr = sum c_k r_out^{2k+4}/(2k+4)
            return sum(ck[comp] * r_out ** (2 * k + 4) / (2 * k + 4) for k, ck in enumerate(seq))

        st, ct = mpmath.sin(theta), mpmath.cos(theta)
        radial = moment(particular, 0) + c0r * moment(basis[0], 0)
        c0t = -st * radial / (ct * moment(basis[1], 1))
        c0 = [c0r, c0t]
    else:
        M = mpmath.matrix(2, 2)
        for i in range(2):
            M[0, i], M[1, i] = conditions(basis[i])
        pr, pt = conditions(particular)
        c0 = mpmath.lu_solve(M, mpmath.matrix([-pr, -pt]))
    d_r, d_t = [], []
    for r in rs:
        br = [evaluate(b, r) for b in basis]
        vr, vt = evaluate(particular, r)
        d_r.append(vr + c0[0] * br[0][0] + c0[1] * br[1][0])
        d_t.append(vt + c0[0] * br[0][1] + c0[1] * br[1][1])
    return d_r, d_t


def _null_vector(K, D, mu):
    from_row0 = (-K[0][1], K[0][0] - mu * D[0])
    from_row1 = (K[1][1] - mu * D[1], -K[1][0])
    size = lambda v: abs(v[0]) + abs(v[1])  # noqa: E731
    return from_row0 if size(from_row0) >= size(from_row1) else from_row1


def _boundary(rs, kappa, theta, nu, R, r_out, wall):
    lam, K, D = _problem(kappa, theta, nu, R)
    if kappa == 0:
        raise ValueError("kappa=0: the boundary method needs kappa > 0 (use method='series')")
    Km = mpmath.matrix([[K[0][0], K[0][1]], [K[1][0], K[1][1]]])
    gamma = mpmath.lu_solve(Km, mpmath.matrix([-lam / R**2, 0]))
    a2, a1, a0 = D[0], -(K[0][0] * D[1] + K[1][1] * D[0]), K[0][0] * K[1][1] - K[0][1] * K[1][0]
    root = mpmath.sqrt(mpmath.mpc(a1 * a1 - 4 * a2 * a0))
    mus = [(-a1 - root) / (2 * a2), (-a1 + root) / (2 * a2)]
    vecs = [_null_vector(K, D, mu) for mu in mus]
    omegas = [mpmath.sqrt(mu) for mu in mus]
    # modes scaled by their size at the boundary, so that the system stays well scaled for complex omega
    norms = [abs(mpmath.besselj(1, w * r_out)) + abs(w * r_out * mpmath.besselj(2, w * r_out)) for w in omegas]
    B = mpmath.matrix(2, 2)
    rhs = mpmath.matrix(2, 1)
    for i, (w, a, n) in enumerate(zip(omegas, vecs, norms)):
        B[0, i] = mpmath.besselj(1, w * r_out) * a[0] / n
        if wall == "clamped":
            B[1, i] = mpmath.besselj(1, w * r_out) * a[1] / n
        else:  # d/dr J1(w r) - J1(w r)/r = -w J2(w r)
            B[1, i] = -w * mpmath.besselj(2, w * r_out) * a[1] / n
    rhs[0] = -r_out * gamma[0]
    rhs[1] = -r_out * gamma[1] if wall == "clamped" else 0
    coef = mpmath.lu_solve(B, rhs)
    d_r, d_t = [], []
    for r in rs:
        vr, vt = r * gamma[0], r * gamma[1]
        for i in range(2):
            mode = mpmath.besselj(1, omegas[i] * r) / norms[i]
            vr += coef[i] * mode * vecs[i][0]
            vt += coef[i] * mode * vecs[i][1]
        d_r.append(mpmath.re(vr))
        d_t.append(mpmath.re(vt))
    return d_r, d_t


def reference_displacement_walls(r, *, kappa, theta, nu, R=None, r_out, wall="clamped", source="leading",
                                 method="series", digits=40, extra=20, max_dps=4000, growth=None):
    """``(d_r, d_theta)`` as lists of ``mpmath.mpf``, correct to about ``digits`` significant digits (normwise).

    Parameters
    ----------
    r : sequence of float
        Radii in ``[0, r_out]``.
    kappa, theta, nu, R, r_out : float
        As in :func:`oddgrowth.displacement`; taken as exact binary doubles.
    wall : {"clamped", "sliding"}
    source : {"leading", "exact"}
    method : {"series", "boundary"}
        ``"boundary"`` only for ``source="leading"`` and ``kappa > 0`` (the paper's sphere, ``R=``).
    growth : GrowthField or dict, optional
        Instead of ``R``: a field with Taylor coefficients in :data:`FIELD_COEFFICIENTS` (``Sphere(R, amplitude)``,
        ``GaussianBump(amplitude, width)``), or its ``to_dict()``; only its name and parameters are used (series
        method).

    Examples
    --------
    >>> d_r, d_t = reference_displacement_walls([0.5], kappa=0.0, theta=0.0, nu=0.0, R=2.0, r_out=1.0, digits=20)
    >>> float(d_r[0]) == 0.5 * (1 - 0.25) / 64, float(d_t[0])
    (True, 0.0)
    """
    if wall not in WALLS:
        raise ValueError(f"wall={wall!r} is not one of {', '.join(WALLS)}")
    if source not in SOURCES:
        raise ValueError(f"source={source!r} is not one of {', '.join(SOURCES)}")
    if method == "boundary" and (source != "leading" or growth is not None):
        raise ValueError("method='boundary' needs source='leading' and the paper's sphere (R=)")
    field = None
    if growth is not None:
        if R is not None:
            raise ValueError("R= and growth= given together")
        field = _field_params(growth)
        R = 1.0  # unused by the series with a field's coefficients (kept a number for _problem)
    elif R is None:
        raise TypeError("give R (the paper's sphere) or growth=")
    rs_f = [float(x) for x in r]
    dps = digits + extra
    previous = None
    while dps <= max_dps:
        with mpmath.workdps(dps):
            args = [mpmath.mpf(float(v)) for v in (kappa, theta, nu, R, r_out)]
            rs = [mpmath.mpf(x) for x in rs_f]
            if method == "series":
                result = _series(rs, *args, wall, source, tol=mpmath.mpf(10) ** (-dps), field=field)
            elif method == "boundary":
                result = _boundary(rs, *args, wall)
            else:
                raise ValueError(f"method={method!r} is not one of 'series', 'boundary'")
            norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(*result))
            if previous is not None:
                diff = max(mpmath.sqrt((a - c) ** 2 + (b - d) ** 2) for a, b, c, d in zip(*result, *previous))
                if norm == 0 or diff <= norm * mpmath.mpf(10) ** (-digits):
                    return result
            previous = result
        dps *= 2
    raise ArithmeticError(f"reference did not converge to {digits} digits below dps {max_dps}")
