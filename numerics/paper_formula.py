r"""The paper's printed App. C solution, transcribed literally (unstable; for comparison only).

.. math::

    d_r = \frac{C}{\kappa}\Big\{J_1(\omega_m r_o)\big[\kappa^2(\omega_p^4-\omega_m^4)J_1(\omega_p r_o)\,r
          + r_o\omega_m^4(\kappa^2-\omega_p^4)J_1(\omega_p r)\big]
          - r_o\omega_p^4(\kappa^2-\omega_m^4)J_1(\omega_p r_o)J_1(\omega_m r)\Big\}

    d_\theta = C\sqrt{(\kappa^2-\omega_m^4)(\kappa^2-\omega_p^4)}\Big\{J_1(\omega_m r_o)
          \big[(\omega_m^2-\omega_p^2)J_1(\omega_p r_o)\,r - r_o\omega_m^2 J_1(\omega_p r)\big]
          + r_o\omega_p^2 J_1(\omega_p r_o)J_1(\omega_m r)\Big\}

    C = \frac{1}{R^2}\,\frac{\kappa^2-\omega_m^2\omega_p^2}{\kappa\,\omega_m^2\omega_p^2
        (\omega_m^2-\omega_p^2)(\kappa^2+\omega_m^2\omega_p^2)J_1(\omega_m r_o)J_1(\omega_p r_o)}

with ``omega_m, omega_p`` as printed (principal complex square roots) and
``lam = (1 + nu)/(1 - nu)``.  Known failures, all shown by the tests and
``BENCHMARKS.md``:

* ``kappa -> 0``: ``C ~ 1/kappa^3`` against brackets ``~ kappa^2``: catastrophic
  cancellation, and 0/0 at ``kappa = 0``;
* the double root ``omega_m = omega_p``: 0/0;
* ``theta < 0``: the square root in ``d_theta`` equals
  ``kappa^2 (lam + 2)|sin theta|/(lam + 1)`` and so loses the sign of ``theta``;
* large ``kappa r_out^2`` with complex or imaginary ``omega``: ``J1`` overflows.

Use :func:`oddgrowth.numerics.bessel_solution.displacement` for results.
"""

from __future__ import annotations

import numpy as np

from ..theory import validate
from ..theory.material import Material
from . import _special as special

__all__ = ["paper_formula"]


def _j1(z, x):
    """``J1(z x)``: real ``j1`` when ``z`` is real (as fast as the formula allows), complex ``jv`` otherwise."""
    if np.imag(z) == 0:
        return special.j1(np.real(z) * x)
    return special.jv(1, z * x)


def paper_formula(r, *, kappa: float, theta: float, nu: float, R: float, r_out: float):
    """``(d_r, d_theta)`` from the paper's printed App. C formula, literally.

    Same signature as :func:`oddgrowth.displacement`.  Returns the real parts;
    non-finite values (inf/nan) are returned as computed, not hidden.
    """
    m = Material(nu=nu, kappa=kappa, theta=theta)
    kappa, theta, nu = m.kappa, m.theta, m.nu
    r_out = validate.positive("r_out", r_out)
    R = validate.curvature_radius(R, r_out)
    r = validate.radii(r, r_out)
    lam = (1 + nu) / (1 - nu)
    with np.errstate(all="ignore"):
        root = np.sqrt(complex((lam + 2) ** 2 * np.cos(theta) ** 2 - 4 * (lam + 1)))
        pref = np.sqrt(complex(kappa / (2 * (lam + 1))))
        w_m = pref * np.sqrt((lam + 2) * np.cos(theta) - root)
        w_p = pref * np.sqrt((lam + 2) * np.cos(theta) + root)
        wm2, wp2 = w_m**2, w_p**2
        Jm_o, Jp_o = _j1(w_m, r_out), _j1(w_p, r_out)
        Jm, Jp = _j1(w_m, r), _j1(w_p, r)
        k2 = kappa**2
        C = (k2 - wm2 * wp2) / (kappa * wm2 * wp2 * (wm2 - wp2) * (k2 + wm2 * wp2) * Jm_o * Jp_o) / R**2
        d_r = (C / kappa) * (
            Jm_o * (k2 * (wp2**2 - wm2**2) * Jp_o * r + r_out * wm2**2 * (k2 - wp2**2) * Jp)
            - r_out * wp2**2 * (k2 - wm2**2) * Jp_o * Jm
        )
        d_theta = (
            C
            * np.sqrt((k2 - wm2**2) * (k2 - wp2**2))
            * (Jm_o * ((wm2 - wp2) * Jp_o * r - r_out * wm2 * Jp) + r_out * wp2 * Jp_o * Jm)
        )
    return np.real(d_r), np.real(d_theta)
