"""Fast, stable numerics: closed forms of both walls (one module per branch), the exact source, oracles, MD.

``bessel_solution`` is the public entry (``solve``, ``displacement``: ``wall=``, ``source=``, ``tol=``, ``scene=``);
the clamped wall's branches live in ``regimes``/``series_branch``/``bessel_branch``/``confluent``/``modal``, the
sliding wall in ``sliding``, the exact source in ``exact_source`` + ``chebyshev``; other growth fields by the
evaluator registered for their class in ``fields`` (the Gaussian bump's ``gaussian_bump``; any smooth field's
``smooth_field``; the inflated-inclusion scene's ``inclusion``); ``reference``/``reference_walls``/
``reference_inclusion`` are the mpmath oracles.  Importing this package never imports sympy, nor scipy (``_special``
imports scipy.special at the first Bessel function a call needs); it imports the model from ``oddgrowth.theory``.
Inputs of more than
``blocks.BLOCK_SIZE`` radii are evaluated in blocks (bounded work arrays, :mod:`.blocks`).
"""

from . import inclusion as _inclusion  # noqa: F401  (registers the evaluator of the Inclusion scene)
from .bessel_solution import Solution, displacement, eigenvalues, solve
from .paper_formula import paper_formula

__all__ = ["Solution", "displacement", "eigenvalues", "paper_formula", "solve"]
