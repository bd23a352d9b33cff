"""Evaluation in blocks of radii: the work arrays of every evaluator stay bounded, whatever the size of ``r``.

An evaluator's temporaries grow with the number of radii: the series branch holds ``N_SERIES = 24``
coefficients per radius several times over (about 400 bytes per radius: 4 GB at once for a grid of 1e7),
the confluent branch its quadrature and the exact source its Clenshaw recurrences.  :func:`in_blocks` runs
an evaluator on at most :data:`BLOCK_SIZE` radii at a time and copies each block's result into the output
arrays, so the peak is the output (three float64 per radius, with ``r``) plus one block's work.

Every evaluator computes each radius from that radius and the parameters alone, so a blocked evaluation
gives the unblocked values bit for bit, with one exception: the series branches' matrix products
(``coefficients @ powers``) are BLAS calls whose summation order can depend on a row's position in the
matrix, which moves a few values by an ulp, within the reported error bound (the same freedom a change
of ``OPENBLAS_NUM_THREADS`` has).  Inputs of at most ``BLOCK_SIZE`` radii (every fit, every table) are
evaluated in one call, exactly as without blocks.  Quantities of the whole field (the confluent branch's
input condition, the exact source's error bound) are maxima over all radii, combined exactly across blocks.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Iterator

import numpy as np

from .result import Solution

__all__ = ["BLOCK_SIZE", "block_slices", "in_blocks"]

#: Radii per block: the series branch's ~400 bytes per radius make ~26 MB of work arrays per block; the set-up
#: of one call (eigenvalues, branch choice, condition: ~0.1 ms) is then well under 1 % of a block's ~10-50 ms.
BLOCK_SIZE = 1 << 16


def block_slices(size: int, block: int | None = None) -> Iterator[slice]:
    """Consecutive slices covering ``range(size)``, each at most ``block`` (default :data:`BLOCK_SIZE`) long.

    Examples
    --------
    >>> [(s.start, s.stop) for s in block_slices(5, 2)]
    [(0, 2), (2, 4), (4, 5)]
    """
    step = BLOCK_SIZE if block is None else block
    for start in range(0, size, step):
        yield slice(start, min(start + step, size))


def in_blocks(evaluate: Callable[..., Solution], r: np.ndarray, *args) -> Solution:
    """``evaluate(r, *args)`` block by block: the same :class:`Solution`, with bounded work arrays.

    Parameters
    ----------
    evaluate : callable
        An unchecked evaluator, ``evaluate(r_block, *args) -> Solution``, whose branch (``regime``),
        condition and error bound depend on the parameters only (every closed form's do).
    r : ndarray
        Valid radii, any shape; the result's arrays have its shape (C order).

    Returns
    -------
    Solution
        ``r`` itself, the displacement of every radius, and the first block's description; ``condition`` and
        ``error_bound`` are the blocks' maxima (equal in every block).
    """
    flat = r.reshape(-1)
    d_r, d_theta = np.empty(flat.size), np.empty(flat.size)
    if flat.size == 0:  # no radii: nothing to split
        return evaluate(r, *args)
    first = None
    for part_slice in block_slices(flat.size):
        part = evaluate(flat[part_slice], *args)
        d_r[part_slice] = part.d_r
        d_theta[part_slice] = part.d_theta
        if first is None:
            first, condition, error_bound = part, part.condition, part.error_bound
            continue
        if part.regime != first.regime:  # a bug: the branch is chosen from the parameters alone
            raise RuntimeError(f"the evaluator chose the {part.regime} branch for one block of radii and the "
                               f"{first.regime} branch for another")
        condition, error_bound = max(condition, part.condition), max(error_bound, part.error_bound)
    assert first is not None
    return dataclasses.replace(first, r=r, d_r=d_r.reshape(r.shape), d_theta=d_theta.reshape(r.shape),
                               condition=condition, error_bound=error_bound)
