"""Regenerate ``solver_reference.json``: 40-digit mpmath values of the flattened-sphere solution.

Run ``python tests/data/make_solver_reference.py`` (about a minute).  The values
come from :mod:`oddgrowth.numerics.reference` (boundary-system method; the
power-series method where the double root makes the eigenvectors degenerate),
which shares no code with the float64 solver.  Every case where both methods
are cheap is computed by both and the pair must agree to 35 digits, or the
script stops.
"""

from __future__ import annotations

import json
import math
import os
import sys
import tempfile
from pathlib import Path

import mpmath

from oddgrowth.numerics.reference import reference_displacement

HERE = Path(__file__).resolve().parent
OUT = HERE / "solver_reference.json"
DIGITS = 40
R0, RO0 = 450.0, 75.0  # the paper's scene
N_R = 33  # radii per case, r = 0 and r = r_out included exactly


def double_root_theta(nu: float) -> float:
    """theta with (3 - nu)^2 cos^2(theta) = 8 (1 - nu), rounded to a double."""
    with mpmath.workdps(50):
        nu_m = mpmath.mpf(nu)
        return float(mpmath.acos(mpmath.sqrt(8 * (1 - nu_m)) / (3 - nu_m)))


def resonant_kappa(nu: float, zero_index: int, r_out: float) -> float:
    """kappa with omega r_out = j_{1,k} at theta = 0, where omega^2 = kappa (the d_theta mode)."""
    with mpmath.workdps(50):
        return float(mpmath.besseljzero(1, zero_index) ** 2 / mpmath.mpf(r_out) ** 2)


def cases():
    pi6 = math.pi / 6
    out = []

    def add(group, name, kappa, theta, nu, R=R0, r_out=RO0, expect="value"):
        out.append(dict(group=group, name=name, kappa=kappa, theta=theta, nu=nu, R=R, r_out=r_out, expect=expect))

    add("elastic", "kappa=0 nu=-0.1 (paper high pressure)", 0.0, 0.0, -0.1)
    add("elastic", "kappa=0 nu=0.35 theta=pi/6", 0.0, pi6, 0.35)
    for e in range(-14, 0):
        add("small-kappa", f"kappa=1e{e}", 10.0**e, pi6, 0.35)
    add("paper", "paper odd fit kappa=0.026 theta=pi/6 nu=0.35", 0.026, pi6, 0.35)
    for kappa in (1e-4, 0.026, 1.0):
        th = double_root_theta(0.35)
        add("double-root", f"kappa={kappa} theta=theta_dr", kappa, th, 0.35)
        for e in (-14, -12, -10, -8, -6, -4, -2):
            for sign in (+1, -1):
                add(
                    "double-root",
                    f"kappa={kappa} theta=theta_dr*(1{'+' if sign > 0 else '-'}1e{e})",
                    kappa,
                    th * (1 + sign * 10.0**e),
                    0.35,
                )
    for nu in (-0.5, 0.9):
        add("double-root", f"nu={nu} kappa=0.026 theta=theta_dr", 0.026, double_root_theta(nu), nu)
    for theta in (1.0, 1.4, math.pi / 2, 1.8, 2.2, 2.8, 3.1, -0.3, -pi6, -1.2, -math.pi / 2, -2.0, -3.0):
        add("complex/negative theta", f"theta={theta:.6g}", 0.026, theta, 0.35)
    add("wrapped theta", "theta=pi/6+4pi", 0.026, pi6 + 4 * math.pi, 0.35)
    add("wrapped theta", "theta=-7.5", 0.026, -7.5, 0.35)
    for X in (1e2, 1e3, 1e4, 1e5, 1e6):
        for theta in (0.3, 1.2, 2.0, 3.0):
            add("large kappa r_out^2", f"kappa r_out^2={X:g} theta={theta}", X / RO0**2, theta, 0.35)
    for nu in (0.999, -0.999, 0.999999, -0.999999):
        for kappa, theta in ((0.026, pi6), (0.026, 2.0), (1e-6, pi6), (1.0, 0.4)):
            add("extreme nu", f"nu={nu} kappa={kappa} theta={theta:.6g}", kappa, theta, nu)
    for theta in (1e-8, -1e-8, 0.0, math.pi - 1e-8, -(math.pi - 1e-8), math.pi):
        add("theta near 0 or pi", f"theta={theta!r}", 0.026, theta, 0.35)
        add("theta near 0 or pi", f"theta={theta!r} kappa=2", 2.0, theta, 0.35)
    for k in (1, 3):
        kres = resonant_kappa(0.35, k, RO0)
        for e in (-3, -6, -9, -12):
            add("near resonance", f"j1 zero {k}, kappa=k_res*(1+1e{e})", kres * (1 + 10.0**e), 0.0, 0.35)
            add("near resonance", f"j1 zero {k}, kappa=k_res*(1-1e{e})", kres * (1 - 10.0**e), 0.0, 0.35)
        add("resonance", f"j1 zero {k}, kappa=k_res (nearest double)", kres, 0.0, 0.35, expect="resonance")
    # double root next to a resonance: the eigenvalue split is a small difference of large numbers and the
    # coefficients react to it like 1/(distance to the pole)^2
    for nu in (0.35, -0.73):
        th = double_root_theta(nu)
        for k in (1, 3, 10):
            with mpmath.workdps(50):
                j2 = float(mpmath.besseljzero(1, k) ** 2)
            for e in (1e-2, -1e-3, 1e-4):
                kappa = 4 * j2 * (1 + e) / (math.cos(th) * (3 - nu)) / RO0**2
                for dth in (0.0, 1e-10):
                    add(
                        "double root at a resonance",
                        f"nu={nu} j1 zero {k} (1{e:+g}) theta_dr*(1+{dth:g})",
                        kappa,
                        th * (1 + dth),
                        nu,
                    )
    add("other scenes", "R=1 r_out=0.6 kappa=30 theta=0.7", 30.0, 0.7, 0.2, R=1.0, r_out=0.6)
    add("other scenes", "R=0.5000001 r_out=1 kappa=5 theta=-1", 5.0, -1.0, -0.3, R=0.5000001, r_out=1.0)
    add("other scenes", "R=1e6 r_out=1e3 kappa=1e-4 theta=0.2", 1e-4, 0.2, 0.1, R=1e6, r_out=1e3)
    return out


def radii(r_out: float):
    step = [r_out * i / (N_R - 1) for i in range(N_R)]
    step[-1] = r_out
    return step


def main() -> int:
    table = []
    for case in cases():
        rs = radii(case["r_out"])
        entry = dict(case, r=rs)
        if case["expect"] == "value":
            params = {k: case[k] for k in ("kappa", "theta", "nu", "R", "r_out")}
            # the eigenvectors of A degenerate at the double root: use the power series within 1e-6 of it
            near_double_root = (
                case["group"].startswith("double") and abs(case["theta"] / double_root_theta(case["nu"]) - 1) < 1e-6
            )
            method = "series" if near_double_root else "boundary"
            d_r, d_t = reference_displacement(rs, **params, method=method, digits=DIGITS)
            if case["kappa"] * case["r_out"] ** 2 <= 2e3:  # cross-check by the other method
                other = "boundary" if method == "series" else "series"
                try:
                    o_r, o_t = reference_displacement(rs, **params, method=other, digits=DIGITS)
                except (ZeroDivisionError, ArithmeticError):
                    o_r = None  # the boundary method is undefined exactly at a (numerically) defective A
                if o_r is not None:
                    with mpmath.workdps(60):
                        norm = max(mpmath.sqrt(a * a + b * b) for a, b in zip(d_r, d_t))
                        diff = max(mpmath.sqrt((a - c) ** 2 + (b - d) ** 2) for a, b, c, d in zip(d_r, d_t, o_r, o_t))
                        if norm and diff > norm * mpmath.mpf(10) ** -35:
                            raise SystemExit(f"methods disagree for {case['name']}: {mpmath.nstr(diff / norm, 5)}")
                    entry["cross_checked"] = other
            entry["method"] = method
            entry["d_r"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_r]
            entry["d_theta"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_t]
        table.append(entry)
        print(f"{case['group']:24s} {case['name']}", file=sys.stderr)
    doc = {
        "about": "40-digit reference values of (d_r, d_theta) for oddgrowth.displacement; see README.md here",
        "generator": "python tests/data/make_solver_reference.py",
        "digits": DIGITS,
        "cases": table,
    }
    fd, tmp = tempfile.mkstemp(dir=HERE, suffix=".tmp")
    with os.fdopen(fd, "w") as fh:
        json.dump(doc, fh, indent=1)
        fh.write("\n")
    os.chmod(tmp, 0o644)
    os.replace(tmp, OUT)
    print(f"wrote {OUT} ({len(table)} cases)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
