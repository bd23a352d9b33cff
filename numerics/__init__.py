"""Fast, stable numerics: the Bessel solution, the paper's formula, the mpmath oracle, MD.

Importing this package never imports sympy (derivations only).
"""

from .bessel_solution import Solution, displacement, eigenvalues, solve
from .paper_formula import paper_formula

__all__ = ["Solution", "displacement", "eigenvalues", "paper_formula", "solve"]
