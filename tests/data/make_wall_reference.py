"""Regenerate ``wall_reference.json``: 30-digit mpmath values for both walls and both growth sources.

Run ``python tests/data/make_wall_reference.py`` (about 10 minutes; the exact source at ``kappa r_out^2 = 1e5``
is most of it).  Values come from
:mod:`oddgrowth.numerics.reference_walls` (power series in ``r``, precision doubled until two evaluations agree
to 30 digits), which shares no code or formulation with the float64 solvers.  Every sliding-wall, leading-source
case with ``kappa r_out^2 <= 2000`` away from the double root is also computed by the eigenvector/boundary-system
method and the pair must agree to 25 digits, or the script stops; beyond ``kappa r_out^2 = 1e4`` (leading source
only) the boundary method is the primary one (the series cancels like ``exp(2 |omega| r_out)``).  The sliding
wall's own resonances are located
at 50 digits (``mpmath.findroot`` on the boundary determinant of the closed form).
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import mpmath

from oddgrowth._files import atomic_write
from oddgrowth.derivations import sliding
from oddgrowth.numerics.reference_walls import reference_displacement_walls

HERE = Path(__file__).resolve().parent
OUT = HERE / "wall_reference.json"
DIGITS = 30
N_R = 17
RO = 75.0


def double_root_theta(nu: float) -> float:
    with mpmath.workdps(50):
        n = mpmath.mpf(nu)
        return float(mpmath.acos(mpmath.sqrt(8 * (1 - n)) / (3 - n)))


def sliding_determinant(X, theta, nu):
    """``Delta`` of the sliding closed form (zero at a resonance), ``X = kappa r_out^2``."""
    c = mpmath.cos(theta)
    att = X * c
    tr, det = X * c * (3 - nu) / 2, X**2 * (1 - nu) / 2
    root = mpmath.sqrt(mpmath.mpc(tr**2 - 4 * det))
    X1, X2 = (tr + root) / 2, (tr - root) / 2
    G1, G2, k1, k2 = sliding._g(X1), sliding._g(X2), sliding._k(X1), sliding._k(X2)
    omega_W, beta_W = (G1 * k2 + G2 * k1) / 2, (G1 * k2 - G2 * k1) / (X1 - X2)
    return mpmath.re((omega_W - tr / 2 * beta_W) * att + beta_W * det)


def sliding_resonance(theta, nu, X_lo, X_hi, steps=400):
    """The first ``X`` in ``[X_lo, X_hi]`` with ``Delta = 0`` (bracketed scan, then findroot at 50 digits)."""
    with mpmath.workdps(50):
        th, n = mpmath.mpf(theta), mpmath.mpf(nu)
        xs = [X_lo + (X_hi - X_lo) * i / steps for i in range(steps + 1)]
        vals = [sliding_determinant(mpmath.mpf(x), th, n) for x in xs]
        for a, b, fa, fb in zip(xs, xs[1:], vals, vals[1:]):
            if fa * fb < 0:
                return float(mpmath.findroot(lambda x: sliding_determinant(x, th, n), (a, b), solver="anderson"))
    raise SystemExit(f"no sliding resonance in [{X_lo}, {X_hi}] at theta={theta}")


def sliding_resonance_theta(X, nu):
    """The odd phase just below pi/2 where the rotation mode is resonant at small ``kappa r_out^2 = X``."""
    with mpmath.workdps(50):
        n, x = mpmath.mpf(nu), mpmath.mpf(X)
        guess = mpmath.acos(x * (1 - n) / 48)
        return float(mpmath.findroot(lambda t: sliding_determinant(x, t, n), guess))


def cases():
    pi6 = math.pi / 6
    out = []

    def add(group, name, kappa, theta, nu, R=450.0, walls=("clamped", "sliding"), sources=("leading", "exact"),
            expect="value"):
        out.extend(dict(group=group, name=name, wall=wall, source=source, kappa=kappa, theta=theta, nu=nu, R=R,
                        r_out=RO, expect=expect) for wall in walls for source in sources)

    add("elastic", "kappa=0 nu=-0.1", 0.0, 0.0, -0.1)
    add("elastic", "kappa=0 theta=pi/6 nu=0.35 (sliding: B0 r)", 0.0, pi6, 0.35)
    for e in (-14, -10, -6, -3):
        add("small-kappa", f"kappa=1e{e}", 10.0**e, pi6, 0.35)
    add("paper", "paper odd fit", 0.026, pi6, 0.35)
    for R in (300.0, 150.0, 90.0):
        add("curvature", f"paper odd fit R/r_out={R / RO:g}", 0.026, pi6, 0.35, R=R)
    th = double_root_theta(0.35)
    for kappa in (0.026, 1.0):
        add("double-root", f"kappa={kappa} theta=theta_dr", kappa, th, 0.35)
        for e in (-12, -8, -4):
            add("double-root", f"kappa={kappa} theta=theta_dr*(1+1e{e})", kappa, th * (1 + 10.0**e), 0.35)
    add("double-root", "theta=pi-theta_dr kappa=1", 1.0, math.pi - th, 0.35)
    for theta in (1.2, math.pi / 2, 2.2, 3.1, -pi6, -2.0):
        add("complex/negative theta", f"theta={theta:.6g}", 0.026, theta, 0.35)
    for X in (1e2, 1e3, 1e4):
        for theta in (0.3, 2.0):
            add("large kappa r_out^2", f"kappa r_out^2={X:g} theta={theta}", X / RO**2, theta, 0.35)
    # the exact source up to 1e5 (the series oracle costs ~1 min a case there; the spectral solver's own limit,
    # Re(omega) r_out = 1100 or kappa r_out^2 ~ 1.2e6, is checked against the closed form in test_chebyshev.py)
    for theta in (0.3, 1.2):
        add("large kappa r_out^2", f"kappa r_out^2=1e+05 theta={theta}", 1e5 / RO**2, theta, 0.35)
    for theta in (0.3, 1.2):
        add("large kappa r_out^2", f"kappa r_out^2=1e+06 theta={theta}", 1e6 / RO**2, theta, 0.35,
            sources=("leading",))
    for nu in (0.999, -0.999):
        add("extreme nu", f"nu={nu}", 0.026, pi6, nu)
    for theta in (1e-8, math.pi - 1e-8, math.pi / 2 - 1e-8):
        add("theta near 0, pi/2, pi", f"theta={theta!r}", 0.026, theta, 0.35)
    # the clamped wall's resonances J1(sqrt(kappa) r_out) = 0 at theta = 0 (the d_theta mode), both sources
    for k in (1, 3):
        with mpmath.workdps(50):
            X_res = float(mpmath.besseljzero(1, k) ** 2)
        for e in (-3, -6, -9):
            for sign in (1, -1):
                add("near resonance", f"j1 zero {k}, X_res*(1{'+' if sign > 0 else '-'}1e{e})",
                    X_res * (1 + sign * 10.0**e) / RO**2, 0.0, 0.35, walls=("clamped",))
        add("resonance", f"j1 zero {k}, X_res (nearest double)", X_res / RO**2, 0.0, 0.35, walls=("clamped",),
            expect="resonance")
    # the double root next to a clamped resonance (kappa r_out^2 ~ 26): split and pole distance both small
    for k, e in ((1, 1e-2), (1, -1e-3), (3, 1e-2)):
        with mpmath.workdps(50):
            j2 = float(mpmath.besseljzero(1, k) ** 2)
        X = 4 * j2 * (1 + e) / (math.cos(th) * (3 - 0.35))
        add("double root at a resonance", f"j1 zero {k} (1{e:+g}) theta_dr", X / RO**2, th, 0.35)
    # the sliding wall's own resonances: real eigenvalues (theta = 0.3) and the rotation mode near pi/2
    X_res = sliding_resonance(0.3, 0.35, 5.0, 120.0)
    for e in (-3, -6, -9):
        for sign in (1, -1):
            add("sliding near resonance", f"theta=0.3 X_res*(1{'+' if sign > 0 else '-'}1e{e})",
                X_res * (1 + sign * 10.0**e) / RO**2, 0.3, 0.35, walls=("sliding",))
    add("sliding resonance", "theta=0.3 X_res (nearest double)", X_res / RO**2, 0.3, 0.35, walls=("sliding",),
        sources=("leading",), expect="resonance")
    th_res = sliding_resonance_theta(0.5, 0.35)
    for e in (-4, -8):
        add("sliding near resonance", f"kappa r_out^2=0.5 theta=theta_res*(1-1e{e}) (rotation mode)",
            0.5 / RO**2, th_res * (1 - 10.0**e), 0.35, walls=("sliding",))
    # next to the raise limit (condition 1e14): the nearest double to the rotation-mode resonance has condition
    # 9.9e13 (a value, checked at 10 x condition x eps), the double below it 1.01e14 (must raise)
    add("sliding near resonance", "kappa r_out^2=0.5 theta=theta_res (rotation mode, nearest double, just under "
        "the limit)", 0.5 / RO**2, th_res, 0.35, walls=("sliding",), sources=("leading",))
    add("sliding resonance", "kappa r_out^2=0.5 theta=theta_res - 1 ulp (rotation mode, just over the limit)",
        0.5 / RO**2, math.nextafter(th_res, -math.inf), 0.35, walls=("sliding",), sources=("leading",),
        expect="resonance")
    return out


def radii():
    rs = [RO * i / (N_R - 1) for i in range(N_R)]
    rs[-1] = RO
    return rs


def main() -> int:
    table = []
    for case in cases():
        rs = radii()
        entry = dict(case, r=rs)
        if case["expect"] == "value":
            params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
            # the series cancels like exp(2 |omega| r_out): beyond kappa r_out^2 = 1e4 (leading source) the
            # eigenvector method, which does not cancel, is the primary one
            method = "boundary" if case["source"] == "leading" and case["kappa"] * RO**2 > 1e4 else "series"
            d_r, d_t = reference_displacement_walls(rs, **params, wall=case["wall"], source=case["source"],
                                                    method=method, digits=DIGITS)
            near_dr = case["group"].startswith("double")
            if (method == "series" and case["source"] == "leading" and case["kappa"] > 0
                    and case["kappa"] * RO**2 <= 2e3 and not near_dr):
                o_r, o_t = reference_displacement_walls(rs, **params, wall=case["wall"], method="boundary",
                                                        digits=DIGITS)
                with mpmath.workdps(50):
                    norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(d_r, d_t))
                    diff = max(mpmath.sqrt((a - c) ** 2 + (b - d) ** 2) for a, b, c, d in zip(d_r, d_t, o_r, o_t))
                if norm and diff > norm * mpmath.mpf(10) ** -25:
                    raise SystemExit(f"methods disagree for {case['name']} ({case['wall']}): {float(diff / norm)}")
                entry["cross_checked"] = "boundary"
            entry["method"] = method
            entry["d_r"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_r]
            entry["d_theta"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_t]
        table.append(entry)
        print(f"{case['group']:26s} {case['wall']:8s} {case['source']:8s} {case['name']}", file=sys.stderr)
    doc = {
        "about": "30-digit reference values of (d_r, d_theta) for both walls and both sources; see README.md here",
        "generator": "python tests/data/make_wall_reference.py",
        "digits": DIGITS,
        "cases": table,
    }
    with atomic_write(OUT, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    print(f"wrote {OUT} ({len(table)} cases)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
