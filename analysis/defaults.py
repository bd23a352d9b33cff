"""The analysis defaults the command line shows (importable without numpy or scipy, so ``--help`` stays fast).

Each is used by the module named in its comment; that module documents it further.
"""

from __future__ import annotations

__all__ = ["DEFAULT_BINS", "DEFAULT_BOOTSTRAP", "MAX_BINS", "MAX_BOOTSTRAP", "MAX_REPLICATES", "MAX_SEED",
           "MIN_BIN_COUNT", "N_NULL", "N_REFITS", "RATTLER_CHOICES"]

#: Equal-width radial bins on ``[r_min, r_max]`` (``profiles``): ~300 grains per bin at N = 15000.
DEFAULT_BINS = 50
#: Fewest grains in a bin (``profiles``): sparser bins are merged with their outer neighbours.  A standard error
#: from fewer than ~10 samples is itself uncertain by more than 20 %.
MIN_BIN_COUNT = 10
#: Sector-bootstrap replicates (``profiles``): the relative error of a standard deviation from ``n``
#: replicates is ``1/sqrt(2(n - 1))``, 5 % at 200.
DEFAULT_BOOTSTRAP = 200
#: Null replicates calibrating the chirality test (``chirality``): p resolves 1/(B + 1) = 0.01.
N_NULL = 99
#: Bootstrap refits for errors next to a resonance (``fit_models``): the 16-84 % range from 50 refits
#: is good to ~20 %.
N_REFITS = 50
#: Size bounds of a fit's options, checked before any allocation (each bin needs >= 10 particles, each bootstrap
#: replicate is a [bins, 2] array, and each null replicate or refit is a whole fit): the library's and the command
#: line's.
MAX_BINS = 10_000
MAX_BOOTSTRAP = 10_000
MAX_REPLICATES = 10_000
#: Largest seed of the bootstrap (numpy's generators take any integer; the command line's bound).
MAX_SEED = 2**63 - 1
#: What a fit does with the rattlers (``linearity.without_rattlers``): ``keep`` them (default) or ``drop`` them.
RATTLER_CHOICES = ("keep", "drop")
