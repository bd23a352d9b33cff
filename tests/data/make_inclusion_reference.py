"""Regenerate ``inclusion_reference.json``: 30-digit mpmath values of the inflated-inclusion scene.

Run ``python tests/data/make_inclusion_reference.py`` (about 20 minutes on one core).  Values come from
:func:`oddgrowth.numerics.reference_inclusion.reference_inclusion`: Taylor-series shooting of the ODE system from
``r_in`` (exact Taylor recurrence, no special function), the four fundamental solutions superposed to meet the
boundary conditions, the precision doubled until two evaluations agree to 30 digits.  It shares no code or
formulation with the float64 evaluator (:mod:`oddgrowth.numerics.inclusion`: Bessel/Hankel bases).  Every case
with ``kappa > 0``, ``kappa r_out^2 <= 3000`` and the eigenvalues apart (relative split above 1e-3) is also
computed from the ``J1/Y1`` closed form of :mod:`oddgrowth.derivations.inclusion` at 70 digits and the pair must
agree to 25 digits, or the script stops (``cross_checked``).  Resonances (the wall determinant's zeros) are
located at 50 digits by ``mpmath.findroot`` on the oracle's own boundary determinant
(:func:`~oddgrowth.numerics.reference_inclusion.boundary_matrix`), bracketed by a scan.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import mpmath

from oddgrowth._files import atomic_write
from oddgrowth.derivations import inclusion as derivation
from oddgrowth.numerics.reference_inclusion import boundary_matrix, reference_inclusion

HERE = Path(__file__).resolve().parent
OUT = HERE / "inclusion_reference.json"
DIGITS = 30
CROSS_DIGITS = 25
#: working precision of the closed-form cross-check: 25 digits plus the ~16 the J1/Y1 basis cancels at
#: kappa r_out^2 = 3000 (complex frequencies), with margin
CROSS_DPS = 70
#: working precision of the boundary determinant whose zeros are the resonances
ROOT_DPS = 50
RO = 75.0
DELTA = 0.75  # one hundredth of r_out
#: fractions of [r_in, r_out] where the values are given (denser near r_in, where the inward modes live); the
#: radii are ``r_in + (r_out - r_in) t`` with both ends exact (:func:`radii`; the tests form them alike)
FRACTIONS = (0.0, 0.01, 0.05, 0.15, 0.35, 0.6, 0.85, 1.0)
COMBOS = (("clamped", "clamped"), ("clamped", "sliding"), ("sliding", "clamped"), ("sliding", "sliding"))
TAG = {"clamped": "C", "sliding": "S"}


def double_root_theta(nu: float) -> float:
    with mpmath.workdps(50):
        n = mpmath.mpf(nu)
        return float(mpmath.acos(mpmath.sqrt(8 * (1 - n)) / (3 - n)))


def determinant(kappa_hat, theta, nu, u_in, inner, wall):
    M = boundary_matrix(kappa=float(kappa_hat) / RO**2, theta=float(theta), nu=nu, r_in=u_in * RO, r_out=RO,
                        inner=inner, wall=wall, dps=ROOT_DPS)
    with mpmath.workdps(ROOT_DPS):
        return mpmath.det(M)


def _root(f, a, b):
    """A zero of ``f`` in ``[a, b]`` (a sign change): the Illinois method at ``ROOT_DPS`` digits, then checked by the
    sign change across ``x (1 -+ 1e-13)`` (``f`` takes its parameters as doubles, like the cases: a few hundred ulps,
    far finer than the 1e-9 the cases come closest)."""
    with mpmath.workdps(ROOT_DPS):
        x = mpmath.findroot(f, (mpmath.mpf(a), mpmath.mpf(b)), solver="illinois", verify=False)
        step = abs(x) * mpmath.mpf(10) ** -13
        if mpmath.sign(f(x - step)) == mpmath.sign(f(x + step)):
            raise SystemExit(f"the root {x} in [{a}, {b}] is not a sign change to 13 digits")
        return float(x)


def kappa_resonance(theta, nu, u_in, inner, wall, lo, hi, steps=24):
    """The first ``kappa r_out^2`` in ``[lo, hi]`` where the boundary determinant changes sign (then findroot)."""
    xs = [lo * (hi / lo) ** (i / steps) for i in range(steps + 1)]
    vals = [determinant(x, theta, nu, u_in, inner, wall) for x in xs]
    for a, b, fa, fb in zip(xs, xs[1:], vals, vals[1:]):
        if mpmath.sign(fa) != mpmath.sign(fb):
            return _root(lambda x: determinant(x, theta, nu, u_in, inner, wall), a, b)
    raise SystemExit(f"no resonance of {inner}/{wall} in [{lo}, {hi}] at theta={theta}, nu={nu}, u_in={u_in}")


def theta_resonance(kappa_hat, nu, u_in):
    """The odd phase just below pi/2 where the both-sliding rotation mode is resonant (findroot from the
    leading-order ``cos(theta) = gamma kappa``, on the oracle's determinant)."""
    gamma = (1 - nu) * (1 - u_in**2) ** 2 / (48 * (1 + u_in**2))
    guess = math.acos(kappa_hat * gamma)
    a, b = guess * (1 - 1e-3), min(guess * (1 + 1e-3), math.pi / 2)
    return _root(lambda t: determinant(kappa_hat, t, nu, u_in, "sliding", "sliding"), a, b)


def cases():
    out = []

    def add(group, name, X, theta, nu, u_in, combos=COMBOS, expect="value"):
        for inner, wall in combos:
            out.append(dict(group=group, name=name, inner=inner, wall=wall, kappa=X / RO**2, theta=theta, nu=nu,
                            r_in=u_in * RO, delta=DELTA, r_out=RO, expect=expect))

    pi6 = math.pi / 6
    CC, CS, SC, SS = COMBOS
    add("elastic", "kappa=0 theta=0.3", 0.0, 0.3, 0.35, 0.05)
    add("elastic", "kappa=0 theta=-2 (SS: B r, B ~ tan theta)", 0.0, -2.0, -0.5, 0.2)
    for e in (-14, -3):
        add("small kappa", f"kappa r_out^2=1e{e}", 10.0**e, 0.5, -0.5, 0.01)
    for u_in in (0.01, 0.2):
        add("paper-like", f"kappa=0.026 theta=pi/6 nu=0.35 r_in/r_out={u_in}", 0.026 * RO**2, pi6, 0.35, u_in)
    add("complex", "kappa r_out^2=10 theta=1.2", 10.0, 1.2, 0.1, 0.03)
    add("complex", "kappa r_out^2=300 theta=-1.9", 300.0, -1.9, 0.6, 0.1)
    add("complex", "kappa r_out^2=3000 theta=1.2", 3000.0, 1.2, 0.35, 0.05)
    add("complex", "kappa r_out^2=3000 theta=pi/2", 3000.0, math.pi / 2, -0.3, 0.01)
    add("negative real", "kappa r_out^2=3000 theta=-3.1", 3000.0, -3.1, -0.6, 0.02)
    th = double_root_theta(0.35)
    add("double root", "kappa r_out^2=100 theta=theta_dr", 100.0, th, 0.35, 0.05)
    add("double root", "kappa r_out^2=100 theta=theta_dr*(1+1e-8)", 100.0, th * (1 + 1e-8), 0.35, 0.05)
    add("double root", "kappa r_out^2=0.5 theta=theta_dr (series)", 0.5, th, 0.35, 0.05)
    add("double root", "kappa r_out^2=3000 theta=theta_dr", 3000.0, th, 0.35, 0.05)
    add("double root", "kappa r_out^2=100 theta=pi-theta_dr (negative mean)", 100.0, math.pi - th, 0.35, 0.05)
    add("double root", "kappa r_out^2=100 theta=theta_dr nu=-0.7", 100.0, double_root_theta(-0.7), -0.7, 0.05,
        combos=(CC, SS))
    for nu in (-0.9, 0.95):
        add("extreme nu", f"nu={nu}", 146.25, 0.7, nu, 0.05)
    for nu in (-0.999, 0.999):
        add("extreme nu", f"nu={nu}", 146.25, 0.7, nu, 0.05, combos=(CC, SS))
    for theta in (1e-8, math.pi - 1e-8):
        add("theta near 0, pi", f"theta={theta!r}", 146.25, theta, 0.35, 0.05)
    add("r_in/r_out beyond 0.2", "r_in/r_out=0.5", 146.25, 1.0, 0.35, 0.5)
    add("r_in/r_out beyond 0.2", "r_in/r_out=0.9", 146.25, 1.0, 0.35, 0.9, combos=(CC, SS))
    add("large kappa r_out^2", "kappa r_out^2=1e4 theta=0.3", 1e4, 0.3, 0.35, 0.05, combos=(CC, SS))
    add("large kappa r_out^2", "kappa r_out^2=1e4 theta=1.2", 1e4, 1.2, 0.35, 0.05, combos=(CC, SS))
    for theta in (0.3, 1.2):  # the oracle costs ~20 s a case here (steps of 3/sqrt(kappa r_out^2), ~400 digits)
        add("large kappa r_out^2", f"kappa r_out^2=1e5 theta={theta}", 1e5, theta, 0.35, 0.05, combos=(CS, SC))
    # resonances of each pair: real frequencies (theta = 0.3), the first zero of the boundary determinant
    brackets = {("clamped", "clamped"): (12.0, 20.0), ("clamped", "sliding"): (24.0, 33.0),
                ("sliding", "clamped"): (12.0, 20.0), ("sliding", "sliding"): (24.0, 33.0)}
    for inner, wall in COMBOS:
        X_res = kappa_resonance(0.3, 0.35, 0.05, inner, wall, *brackets[(inner, wall)])
        tag = TAG[inner] + TAG[wall]
        for e in (-3, -9):
            for sign in (1, -1):
                add("near resonance", f"{tag} theta=0.3 X_res*(1{'+' if sign > 0 else '-'}1e{e})",
                    X_res * (1 + sign * 10.0**e), 0.3, 0.35, 0.05, combos=((inner, wall),))
        add("resonance", f"{tag} theta=0.3 X_res (nearest double)", X_res, 0.3, 0.35, 0.05, combos=((inner, wall),),
            expect="resonance")
    # the weakly pinned rotation: inner clamped, outer sliding, kappa_res cos(theta) ~ 8 (r_in/r_out)^2
    X_res = kappa_resonance(0.3, 0.35, 0.01, "clamped", "sliding", 4e-4, 2e-3)
    for e in (-3, -6):
        for sign in (1, -1):
            add("small-kappa resonance", f"CS weak pinning r_in/r_out=0.01 X_res*(1{'+' if sign > 0 else '-'}1e{e})",
                X_res * (1 + sign * 10.0**e), 0.3, 0.35, 0.01, combos=(("clamped", "sliding"),))
    add("resonance", "CS weak pinning r_in/r_out=0.01 X_res (nearest double)", X_res, 0.3, 0.35, 0.01,
        combos=(("clamped", "sliding"),), expect="resonance")
    # both sliding: the rotation mode just below theta = pi/2 at small kappa
    th_res = theta_resonance(0.5, 0.35, 0.05)
    for e in (-4, -8):
        add("small-kappa resonance", f"SS rotation mode kappa r_out^2=0.5 theta=theta_res*(1-1e{e})", 0.5,
            th_res * (1 - 10.0**e), 0.35, 0.05, combos=(("sliding", "sliding"),))
    add("resonance", "SS rotation mode kappa r_out^2=0.5 theta=theta_res (nearest double)", 0.5, th_res, 0.35, 0.05,
        combos=(("sliding", "sliding"),), expect="resonance")
    return out


def radii(case):
    r_in, r_out = case["r_in"], case["r_out"]
    rs = [r_in + (r_out - r_in) * t for t in FRACTIONS]
    rs[0], rs[-1] = r_in, r_out
    return rs


def separated(case) -> bool:
    """Eigenvalues apart (relative split > 1e-3): the J1/Y1 closed form is defined there."""
    c, n = math.cos(case["theta"]), case["nu"]
    disc = (3 - n) ** 2 * c * c - 8 * (1 - n)
    return abs(disc) > 1e-3 * max((3 - n) ** 2 * c * c, 8 * (1 - n))


def cross_check(case, rs, d_r, d_t):
    with mpmath.workdps(CROSS_DPS):
        args = [mpmath.mpf(case[k]) for k in ("kappa", "theta", "nu", "r_in", "delta", "r_out")]
        sol = derivation.closed_form_solution(*args, case["inner"], case["wall"])
        other = [sol(mpmath.mpf(x)) for x in rs]
        norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(d_r, d_t))
        diff = max(mpmath.sqrt((a - o[0]) ** 2 + (b - o[1]) ** 2) for a, b, o in zip(d_r, d_t, other))
    if diff > norm * mpmath.mpf(10) ** -CROSS_DIGITS:
        raise SystemExit(f"oracle and closed form disagree for {case['name']} ({case['inner']}/{case['wall']}): "
                         f"{float(diff / norm):.3g}")


def main() -> int:
    table = []
    for case in cases():
        rs = radii(case)
        entry = dict(case, method="shooting")
        if case["expect"] == "value":
            params = {k: case[k] for k in ("kappa", "theta", "nu", "r_in", "delta", "r_out", "inner", "wall")}
            d_r, d_t = reference_inclusion(rs, **params, digits=DIGITS)
            if 0 < case["kappa"] * RO**2 <= 3000 and separated(case):
                cross_check(case, rs, d_r, d_t)
                entry["cross_checked"] = "closed form J1/Y1 (derivations.inclusion, 70 digits)"
            entry["d_r"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_r]
            entry["d_theta"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_t]
        table.append(entry)
        print(f"{case['group']:24s} {TAG[case['inner']]}{TAG[case['wall']]} {case['name']}", file=sys.stderr,
              flush=True)
    doc = {
        "about": "30-digit reference values of (d_r, d_theta) of the inflated-inclusion scene; see README.md here",
        "generator": "python tests/data/make_inclusion_reference.py",
        "digits": DIGITS,
        "fractions": FRACTIONS,
        "cases": table,
    }
    with atomic_write(OUT, "w") as fh:
        json.dump(doc, fh, separators=(",", ":"))
        fh.write("\n")
    print(f"wrote {OUT} ({len(table)} cases)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
