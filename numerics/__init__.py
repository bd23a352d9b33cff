"""Fast, stable numerics: the Bessel solution (one module per branch), the paper's formula, the mpmath oracle, MD.

Importing this package never imports sympy (derivations only); it imports the model from ``oddgrowth.theory``.
"""

from .bessel_solution import Solution, displacement, eigenvalues, solve
from .paper_formula import paper_formula

__all__ = ["Solution", "displacement", "eigenvalues", "paper_formula", "solve"]
