r"""Material of the odd dipole-screening theory: Poisson ratio and screening tensor.

The equilibrium equation (paper Eq. 3, main-text convention)

.. math::

    \Delta\mathbf d + \lambda\nabla(\nabla\cdot\mathbf d - \phi)
        + \Gamma\,\mathbf d = 0,
    \qquad \Gamma = \kappa\begin{pmatrix}\cos\theta & -\sin\theta\\
                                         \sin\theta & \cos\theta\end{pmatrix},

with ``lam = (1 + nu)/(1 - nu)``: the paper writes this coefficient in Eq. 3
and never defines the ``lambda`` of App. C, whose characteristic equation
holds exactly for this value.  App. B prints the transposed rotation
(``[[k_e, k_o], [-k_o, k_e]]``); we follow the main text.

For axisymmetric ``d = d_r(r) e_r + d_theta(r) e_theta`` the system is
``D L1[v] + Gamma v = lam phi'(r) e_r`` with ``v = (d_r, d_theta)``,
``D = diag(1 + lam, 1)`` and ``L1 = d^2/dr^2 + (1/r) d/dr - 1/r^2``.  Bessel
modes ``J1(omega r) a`` solve the homogeneous part when ``omega^2`` is an
eigenvalue of ``A = D^{-1} Gamma``:

.. math::

    \omega_\mp^2 = \frac{\kappa}{2(\lambda+1)}\Big[(\lambda+2)\cos\theta
        \mp\sqrt{(\lambda+2)^2\cos^2\theta - 4(\lambda+1)}\Big],

real and distinct, a double root when ``(lam+2)^2 cos^2(theta) = 4(lam+1)``
(equivalently ``(3 - nu)^2 cos^2(theta) = 8 (1 - nu)``), and a complex
conjugate pair beyond it.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass

import numpy as np

from . import validate

__all__ = ["Material", "double_root_theta", "eigenvalues", "eigenvalues_from_invariants", "rotation",
           "screening_invariants"]


def rotation(theta: float) -> np.ndarray:
    """``Rot(theta) = [[cos, -sin], [sin, cos]]`` (main-text sign convention)."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


def screening_invariants(kappa: float, theta: float, nu: float) -> tuple[float, float]:
    """``(trace A, det A) = (kappa cos(theta) (3 - nu)/2, kappa^2 (1 - nu)/2)`` of ``A = D^{-1} Gamma``.

    The model's characteristic equation is ``omega^4 - trace omega^2 + det = 0`` (derived and checked in
    :mod:`oddgrowth.derivations.solution`; ``tests/test_material.py`` compares with the generated code).

    Examples
    --------
    >>> screening_invariants(2.0, 0.0, 0.5)
    (2.5, 1.0)
    """
    # the same operations, in the same order, as the generated ``screening_invariants`` (bit-identical)
    return -0.5 * kappa * (nu - 3) * math.cos(theta), -0.5 * kappa**2 * (nu - 1)


def eigenvalues_from_invariants(trace: float, det: float, disc: float) -> tuple[complex, complex]:
    """Roots of ``x^2 - trace x + det`` given ``disc = trace^2 - 4 det`` (see :func:`eigenvalues`)."""
    if disc >= 0.0:
        root = math.sqrt(disc)
        if trace == 0.0:
            return complex(-root / 2), complex(root / 2)
        big = (trace + math.copysign(root, trace)) / 2.0
        small = det / big
        return (complex(small), complex(big)) if trace > 0 else (complex(big), complex(small))
    half_im = math.sqrt(-disc) / 2.0
    return complex(trace / 2.0, -half_im), complex(trace / 2.0, half_im)


def eigenvalues(kappa: float, theta: float, nu: float) -> tuple[complex, complex]:
    """``(omega_m^2, omega_p^2)``: eigenvalues of ``A = D^{-1} Gamma`` without cancellation.

    ``omega_m^2 = (T - sqrt(T^2 - 4 det))/2`` with the principal square root,
    as in the paper; the root of smaller magnitude of a real pair is taken as
    ``det / (larger root)``.

    Examples
    --------
    >>> eigenvalues(2.0, 0.0, 0.5)
    ((0.5+0j), (2+0j))
    """
    trace, det = screening_invariants(kappa, theta, nu)
    return eigenvalues_from_invariants(trace, det, trace * trace - 4.0 * det)


def double_root_theta(nu: float) -> float:
    """The odd phase in ``[0, pi/2)`` of the double root ``(3 - nu)^2 cos^2(theta) = 8 (1 - nu)``.

    Examples
    --------
    >>> round(double_root_theta(0.35), 10)
    0.5345268686
    """
    return math.acos(math.sqrt(8.0 * (1.0 - nu)) / (3.0 - nu))


@dataclass(frozen=True)
class Material:
    """Poisson ratio and odd screening of a 2D granular solid.

    Parameters
    ----------
    nu : float
        2D Poisson ratio, in (-1, 1).
    kappa : float, default 0
        Screening strength (1/length^2), ``>= 0``; 0 is linear elasticity.
    theta : float, default 0
        Odd phase (radians), any finite real; stored wrapped to (-pi, pi].

    Examples
    --------
    >>> m = Material(nu=0.35, kappa=0.026, theta=math.pi / 6)
    >>> round(m.lam, 6)
    2.076923
    """

    nu: float
    kappa: float = 0.0
    theta: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "nu", validate.open_interval("nu", self.nu, -1.0, 1.0))
        object.__setattr__(self, "kappa", validate.non_negative("kappa", self.kappa))
        theta = validate.real_scalar("theta", self.theta)
        object.__setattr__(self, "theta", validate.wrap_angle(theta))

    @property
    def lam(self) -> float:
        """``lam = (1 + nu)/(1 - nu)``, the grad-div coefficient of Eq. 3."""
        return (1.0 + self.nu) / (1.0 - self.nu)

    @property
    def screening_tensor(self) -> np.ndarray:
        """``Gamma = kappa Rot(theta)`` (1/length^2)."""
        return self.kappa * rotation(self.theta)

    @property
    def double_root_discriminant(self) -> float:
        """``(3 - nu)^2 cos^2(theta) - 8 (1 - nu)``: > 0 real, = 0 double, < 0 complex roots.

        This is ``(1 - nu)^2 [(lam+2)^2 cos^2 theta - 4 (lam+1)]``, written without
        ``lam`` so that it stays accurate for ``nu -> 1``.
        """
        return (3.0 - self.nu) ** 2 * math.cos(self.theta) ** 2 - 8.0 * (1.0 - self.nu)

    @property
    def omega_sq(self) -> tuple[complex, complex]:
        """``(omega_m^2, omega_p^2)``, the eigenvalues of ``A = D^{-1} Gamma``.

        Computed from the trace and determinant of ``A`` without cancellation;
        ``omega_m^2`` is the root with the smaller real part (for real roots)
        or the negative imaginary part (for a complex pair), as in the paper's
        formula with the principal square root.
        """
        mu_m, mu_p = eigenvalues(self.kappa, self.theta, self.nu)
        return complex(mu_m), complex(mu_p)

    @property
    def omega_m(self) -> complex:
        return cmath.sqrt(self.omega_sq[0])

    @property
    def omega_p(self) -> complex:
        return cmath.sqrt(self.omega_sq[1])
