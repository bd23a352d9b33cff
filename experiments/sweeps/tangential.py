"""The model-free tangential amplitude of one run: the sweep's own measure of the handedness.

``A`` is the least-squares amplitude of the per-particle ``d_theta`` on the fixed positive shape
``g(x) = 4 x (1 - x)``, ``x = r/r_out`` (``A`` is the peak of the fitted shape), with a
delete-one-sector jackknife error over :data:`TANGENTIAL_SECTORS` angular sectors (correlated swirls
move whole sectors; the jackknife is deterministic and mirror-invariant, so a mirror image flips ``A``
exactly and keeps its error).  A sweep uses it when the fit reports no model-free amplitude of its own.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["TANGENTIAL_SECTORS", "handedness_of_amplitude", "tangential_amplitude"]

#: Angular sectors of the jackknife error of the model-free tangential amplitude (as the fitter's bootstrap).
TANGENTIAL_SECTORS = 8


def handedness_of_amplitude(amplitude: float, stderr: float, *, sectors: int = TANGENTIAL_SECTORS) -> int:
    """The sign of ``amplitude`` when ``|amplitude| / stderr`` passes the fitter's calibrated cut, else 0.

    The cut is :func:`~oddgrowth.analysis.fit.handedness.handedness_cut` of the ``sectors`` of the jackknife error
    (the Student quantile of ``sectors - 1`` degrees of freedom at the fitter's stated false-positive rate,
    :data:`~oddgrowth.analysis.fit.handedness.HANDEDNESS_FALSE_POSITIVE`: 2.365 for 8 sectors), as the fitter signs
    a sample; it replaces the uncalibrated 2 standard errors (8.6 % false positives with 7 degrees of freedom).

    >>> handedness_of_amplitude(2.2, 1.0), handedness_of_amplitude(-2.5, 1.0)
    (0, -1)
    """
    from ...analysis.fit.handedness import handedness_cut

    return int(np.sign(amplitude)) if abs(amplitude) > handedness_cut(int(sectors)) * stderr else 0


def tangential_amplitude(positions_before, positions_after, center, r_out: float,
                         *, sectors: int = TANGENTIAL_SECTORS) -> tuple[float, float]:
    """Model-free amplitude ``A`` of the angle-averaged ``d_theta`` and its sector-jackknife error.

    ``A = sum_i g_i d_theta_i / sum_i g_i^2`` over the particles inside ``r_out`` (positions
    before growth relative to ``center``), ``g = 4 x (1 - x)``, ``x = r/r_out``: the peak of the
    best-fitting fixed positive shape.  The error is the delete-one-sector jackknife over
    ``sectors`` equal angular sectors.  Shapes: positions ``[n, 2]``, ``center`` ``[2]``.

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> x0 = rng.uniform(-1, 1, (4000, 2))
    >>> r = np.hypot(x0[:, 0], x0[:, 1]); e_t = np.stack([-x0[:, 1], x0[:, 0]], 1) / r[:, None]
    >>> x1 = x0 + 0.01 * (4 * r * (1 - r))[:, None] * e_t      # a pure swirl of peak 0.01
    >>> A, s = tangential_amplitude(x0, x1, [0, 0], 1.0)
    >>> round(A, 6), s < 1e-9
    (0.01, True)
    >>> mirror = np.array([1.0, -1.0])
    >>> round(tangential_amplitude(x0 * mirror, x1 * mirror, [0, 0], 1.0)[0], 6)
    -0.01
    """
    x0 = np.asarray(positions_before, dtype=float) - np.asarray(center, dtype=float)
    d = np.asarray(positions_after, dtype=float) - np.asarray(positions_before, dtype=float)
    r = np.hypot(x0[:, 0], x0[:, 1])
    keep = (r > 0) & (r <= r_out)
    x0, d, r = x0[keep], d[keep], r[keep]
    if r.size < 2 * sectors:
        raise ValueError(f"positions: {r.size} particles inside r_out={r_out:g}; need at least {2 * sectors}")
    d_theta = (x0[:, 0] * d[:, 1] - x0[:, 1] * d[:, 0]) / r
    x = r / r_out
    g = 4.0 * x * (1.0 - x)
    angle = np.mod(np.arctan2(x0[:, 1], x0[:, 0]), 2 * np.pi)
    sector = np.minimum((angle / (2 * np.pi / sectors)).astype(int), sectors - 1)
    gd = np.bincount(sector, weights=g * d_theta, minlength=sectors)
    gg = np.bincount(sector, weights=g * g, minlength=sectors)
    amplitude = float(gd.sum() / gg.sum())
    leave_out = (gd.sum() - gd) / (gg.sum() - gg)
    jack = math.sqrt((sectors - 1) / sectors * float(np.sum((leave_out - leave_out.mean()) ** 2)))
    return amplitude, jack
