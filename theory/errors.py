"""Exceptions specific to the theory (domain errors, not bad arguments).

Bad arguments raise :class:`ValueError` or :class:`TypeError` naming the
argument, its value and the allowed range.  The classes here are for
situations where the arguments are admissible but the physics has no unique
answer.
"""

from __future__ import annotations

__all__ = ["ResonanceError"]


class ResonanceError(ArithmeticError):
    """The boundary-value problem is singular: a Bessel mode is resonant.

    The homogeneous problem ``D L1[v] + Gamma v = 0``, ``v(r_out) = 0`` has a
    non-trivial solution when ``J1(omega r_out) = 0`` for one of the two
    eigen-frequencies, so the forced problem has no unique solution.  Raised
    when the boundary system is singular to working precision (its condition
    number exceeds the limit named in the message).

    Attributes
    ----------
    mode : str
        ``"omega_m"`` or ``"omega_p"``: the resonant mode (clamped wall); ``"sliding"`` for a resonance of the
        sliding wall's boundary system (it couples both modes); ``"inclusion"`` for one of the inclusion scene's
        wall system (the annulus: four conditions on four modes).
    omega : complex
        The resonant eigen-frequency (1/length); nan for ``"sliding"`` and ``"inclusion"``.
    condition : float
        Condition number of the boundary system at these parameters.
    """

    def __init__(self, message: str, *, mode: str, omega: complex, condition: float):
        super().__init__(message)
        self.mode = mode
        self.omega = omega
        self.condition = condition
