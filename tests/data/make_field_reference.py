"""Regenerate ``field_reference.json``: 30-digit mpmath values for growth fields other than the paper's sphere.

Run ``python tests/data/make_field_reference.py`` (a few minutes).  Fields: Gaussian bumps
``GaussianBump(amplitude, width)`` from ``width = r_out/10`` to ``3 r_out`` (both signs of the amplitude) and scaled
spheres ``Sphere(R, amplitude)``; both walls; ``kappa r_out^2`` from 0 to 3000, ``theta`` over ``(-pi, pi]``, ``nu``
from -0.9 to 0.95 (and +-0.999), the double root, and next to the clamped wall's and the sliding wall's
resonances (the resonances themselves are marked ``"expect": "resonance"``).

Values come from :func:`oddgrowth.numerics.reference_walls.reference_displacement_walls` with ``growth=``: the power
series ``v = sum_k c_k r^(2k+1)`` of the ODE system with the Taylor coefficients of ``lam phi'(r)`` written for mpmath
from the field's definition (``FIELD_COEFFICIENTS``: for the bump ``-(lam A/w^2) (-1/(2w^2))^k/k!``), the two free
coefficients fixed by the wall's conditions (for the sliding wall at ``kappa = 0``, the limit ``kappa -> 0+`` by the
torque balance), the precision doubled until two evaluations agree to 30 digits.  It shares no code or
formulation with the float64 evaluators (the ultraspherical spectral method in ``t = (r/r_out)^2``; the closed
forms).  Before any case, the script stops unless each field's Taylor series equals ``lam phi'(r)`` obtained by
numerical differentiation of ``phi`` (written here for mpmath) to 30 digits at ``r_out/2`` and ``r_out``; the
``kappa = 0`` values are checked against the derived closed forms in ``tests/test_reference_walls.py``.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import mpmath

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from make_wall_reference import double_root_theta, sliding_resonance, sliding_resonance_theta  # noqa: E402

from oddgrowth._files import atomic_write  # noqa: E402
from oddgrowth.numerics.reference_walls import FIELD_COEFFICIENTS, reference_displacement_walls  # noqa: E402

OUT = HERE / "field_reference.json"
DIGITS = 30
RO = 75.0
#: denser near the centre, where a narrow bump (width 7.5) has its peak (d_r is largest at r ~ 1.6 width)
RADII = (0.0, 3.75, 7.5, 11.25, 15.0, 30.0, 45.0, 60.0, 75.0)

FIELDS = {
    "narrow bump": {"name": "gaussian", "amplitude": 0.01, "width": RO / 10},
    "bump": {"name": "gaussian", "amplitude": -0.02, "width": RO / 3},
    "wide bump": {"name": "gaussian", "amplitude": 0.05, "width": RO},
    "widest bump": {"name": "gaussian", "amplitude": 0.01, "width": 3 * RO},
    "small sphere": {"name": "sphere", "R": 450.0, "amplitude": 0.05},
    "inverted sphere": {"name": "sphere", "R": 150.0, "amplitude": -0.5},
}


def cases():
    pi6 = math.pi / 6
    out = []

    def add(fields, group, name, X, theta, nu, walls=("clamped", "sliding"), expect="value"):
        out.extend(dict(field=label, growth=FIELDS[label], group=group, name=name, wall=wall, kappa=X / RO**2,
                        theta=theta, nu=nu, r_out=RO, expect=expect) for label in fields for wall in walls)

    everyone, hard = tuple(FIELDS), ("narrow bump", "bump")  # the table stays under 100 kB: the rest for two bumps
    add(everyone, "elastic", "kappa=0 nu=-0.1", 0.0, 0.0, -0.1)
    add(everyone, "elastic", "kappa=0 theta=pi/6 nu=0.35 (sliding: B0 r)", 0.0, pi6, 0.35)
    add(hard, "small kappa", "kappa r_out^2=1e-10", 1e-10, pi6, 0.35)
    add(everyone, "paper", "kappa r_out^2=146.25 theta=pi/6", 146.25, pi6, 0.35)
    add(everyone, "complex/negative theta", "kappa r_out^2=146.25 theta=1.2", 146.25, 1.2, 0.35)
    add(everyone, "complex/negative theta", "kappa r_out^2=146.25 theta=-2", 146.25, -2.0, 0.35)
    add(hard, "complex/negative theta", "kappa r_out^2=146.25 theta=pi", 146.25, math.pi, 0.35)
    add(everyone, "large kappa r_out^2", "kappa r_out^2=3000 theta=0.3", 3000.0, 0.3, 0.35)
    add(hard, "large kappa r_out^2", "kappa r_out^2=3000 theta=2", 3000.0, 2.0, 0.35)
    add(everyone, "nu range", "nu=-0.9", 146.25, pi6, -0.9)
    add(hard, "nu range", "nu=0.95", 146.25, pi6, 0.95)
    add(hard, "small kappa", "kappa r_out^2=1", 1.0, -pi6, 0.35)
    add(hard, "large kappa r_out^2", "kappa r_out^2=1000 theta=pi/2", 1000.0, math.pi / 2, 0.35)
    for nu in (-0.999, 0.999):
        add(hard[:1], "extreme nu", f"nu={nu}", 146.25, pi6, nu)
    th = double_root_theta(0.35)
    add(hard, "double root", "kappa r_out^2=146.25 theta=theta_dr", 146.25, th, 0.35)
    add(hard, "double root", "kappa r_out^2=146.25 theta=theta_dr*(1+1e-8)", 146.25, th * (1 + 1e-8), 0.35)
    # the clamped wall's first resonance J1(sqrt(kappa) r_out) = 0 at theta = 0 (the d_theta mode)
    with mpmath.workdps(50):
        X_res = float(mpmath.besseljzero(1, 1) ** 2)
    for e, sign in ((-3, 1), (-6, -1), (-9, -1)):
        add(hard, "near resonance", f"j1 zero 1, X_res*(1{'+' if sign > 0 else '-'}1e{e})",
            X_res * (1 + sign * 10.0**e), 0.0, 0.35, walls=("clamped",))
    add(hard, "resonance", "j1 zero 1, X_res (nearest double)", X_res, 0.0, 0.35, walls=("clamped",),
        expect="resonance")
    # the sliding wall's own: real eigenvalues at theta = 0.3, and the rotation mode just below pi/2
    X_sl = sliding_resonance(0.3, 0.35, 5.0, 120.0)
    for e, sign in ((-3, 1), (-6, -1), (-9, -1)):
        add(hard, "sliding near resonance", f"theta=0.3 X_res*(1{'+' if sign > 0 else '-'}1e{e})",
            X_sl * (1 + sign * 10.0**e), 0.3, 0.35, walls=("sliding",))
    add(hard, "sliding resonance", "theta=0.3 X_res (nearest double)", X_sl, 0.3, 0.35, walls=("sliding",),
        expect="resonance")
    th_res = sliding_resonance_theta(0.5, 0.35)
    add(hard, "sliding near resonance", "kappa r_out^2=0.5 theta=theta_res*(1-1e-6) (rotation mode)", 0.5,
        th_res * (1 - 1e-6), 0.35, walls=("sliding",))
    return out


def _values(case):
    params = {k: case[k] for k in ("kappa", "theta", "nu", "r_out")}
    return reference_displacement_walls(list(RADII), **params, wall=case["wall"], source="exact",
                                        growth=case["growth"], digits=DIGITS)


def _phi_mp(field, r):
    """``phi(r)`` of ``field`` on the disk ``RO``, written here for mpmath from the definitions of
    :mod:`oddgrowth.theory.growth` (for the check of the oracle's Taylor coefficients only)."""
    ro = mpmath.mpf(RO)
    if field["name"] == "gaussian":
        A, w = mpmath.mpf(field["amplitude"]), mpmath.mpf(field["width"])
        g0 = 2 * w**2 / ro**2 * (1 - mpmath.exp(-(ro**2) / (2 * w**2)))
        return 1 + A * (mpmath.exp(-(r**2) / (2 * w**2)) - g0)
    R, E = mpmath.mpf(field["R"]), mpmath.mpf(field["amplitude"])
    c2 = 4 - (ro / R) ** 2
    return 1 + E * (4 * c2 / (c2 + (r / R) ** 2) ** 2 - 1)


def check_taylor_coefficients(field, nu=0.35):
    """Stop unless ``sum_k f_k r^(2k+1)`` (the oracle's source) is ``lam phi'(r)`` by numerical differentiation of
    :func:`_phi_mp`, to 30 digits at ``r = r_out/2`` and ``r_out``."""
    with mpmath.workdps(150):  # the bump's series cancels like exp(r^2/(2 w^2)): ~22 digits at r_out = 10 w
        lam = (1 + mpmath.mpf(nu)) / (1 - mpmath.mpf(nu))
        f = FIELD_COEFFICIENTS[field["name"]](lam, field, mpmath.mpf(RO), "exact", 400)
        for r in (mpmath.mpf(RO) / 2, mpmath.mpf(RO)):
            series = mpmath.fsum(fk * r ** (2 * k + 1) for k, fk in enumerate(f))
            direct = lam * mpmath.diff(lambda x: _phi_mp(field, x), r)
            if abs(series - direct) > abs(direct) * mpmath.mpf(10) ** -30:
                raise SystemExit(f"Taylor coefficients of {field} disagree with phi' at r={r}: {series} {direct}")


def main() -> int:
    for field in FIELDS.values():
        check_taylor_coefficients(field)
    table = []
    for case in cases():
        entry = {k: v for k, v in case.items() if k not in ("r_out", "growth")}
        if case["expect"] == "value":
            d_r, d_t = _values(case)
            entry["d_r"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_r]
            entry["d_theta"] = [mpmath.nstr(x, DIGITS, strip_zeros=False) for x in d_t]
        table.append(entry)
        print(f"{case['field']:16s} {case['group']:24s} {case['wall']:8s} {case['name']}", file=sys.stderr)
    doc = {
        "about": "30-digit reference values of (d_r, d_theta) for Gaussian bumps and scaled spheres, both walls; "
                 "see README.md here",
        "generator": "python tests/data/make_field_reference.py",
        "digits": DIGITS,
        "r_out": RO,
        "fields": FIELDS,
        "r": list(RADII),
        "cases": table,
    }
    with atomic_write(OUT, "w") as fh:
        json.dump(doc, fh, indent=None, separators=(",", ":"))
        fh.write("\n")
    print(f"wrote {OUT} ({len(table)} cases)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
