r"""Placement and pressure-controlled compression of a disk packing (paper App. D, steps 1-2).

**Placement.**  ``n`` disks with radii cycling through ``radius_values``
(equal numbers; paper: 0.4, 0.5, 0.6, 0.7) are placed uniformly at random,
without overlap, inside a circle whose radius gives the requested initial
packing fraction ``phi_0 = sum R_i^2 / Rc^2`` (default
:data:`DEFAULT_INITIAL_PACKING_FRACTION` = 0.35, well below random sequential
addition's saturation ~0.55 and jamming ~0.84).  Placement is
random sequential addition done in vectorised rounds: every round proposes a
centre for each unplaced disk (uniform in the disk ``|r| <= Rc - R_i``) and
accepts the proposals that overlap neither a placed disk nor an
earlier-indexed proposal of the same round.

**Compression.**  The container is shrunk by affine rescaling of all centres
(``r -> s r``, ``Rc -> s Rc``) and the packing relaxed to force balance.  The
packing fraction is the control variable: Hertzian packings obey
``P ~ (phi - phi_J)^{3/2}`` near jamming, so

.. math::  g(\phi) = P(\phi)^{2/3} - P_\mathrm{target}^{2/3}

is close to linear above jamming and constant (``-P_target^{2/3}``) below.
The root of ``g`` is found by (1) stepping ``phi`` up by ``bracket_step`` until
``P > P_target`` (a bracket) and then (2) the Illinois variant of regula falsi
on the bracket, with bisection when the interpolant falls too close to an end.
It stops when ``|P - P_target| <= pressure_rtol * P_target`` at force balance.
Every evaluation rescales the last relaxed packing (the path is deterministic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...theory import validate
from . import neighbors
from .forces import Disks
from .observables import pressures

__all__ = [
    "DEFAULT_INITIAL_PACKING_FRACTION",
    "PAPER_RADII",
    "CompressionState",
    "PlacementError",
    "container_radius_for",
    "measure_pressure",
    "next_packing_fraction",
    "nominal_r_out",
    "place_random",
    "radii_cycle",
    "rescale",
]

#: Paper App. D radii, used in equal numbers.
PAPER_RADII = (0.4, 0.5, 0.6, 0.7)
#: Well below the saturation of biggest-first random sequential addition in a circle (placement
#: at 0.45 leaves a few disks unplaced after thousands of rounds), so placement ends quickly.
DEFAULT_INITIAL_PACKING_FRACTION = 0.35
#: Paper: N = 15000 disks in r_out = 75.
PAPER_N = 15000
PAPER_R_OUT = 75.0


class PlacementError(ValueError):
    """Random placement did not place every disk within the allowed rounds (the packing fraction is too high)."""


def radii_cycle(n: int, radius_values=PAPER_RADII) -> np.ndarray:
    """``n`` radii cycling through ``radius_values`` (equal numbers when ``n`` is a multiple).

    Examples
    --------
    >>> radii_cycle(6).tolist()
    [0.4, 0.5, 0.6, 0.7, 0.4, 0.5]
    """
    if int(n) != n or n < 2:
        raise ValueError(f"N={n!r} must be an integer >= 2")
    values = np.asarray(radius_values, dtype=float)
    if values.ndim != 1 or values.size == 0 or not np.all(np.isfinite(values)) or values.min() <= 0:
        raise ValueError(f"radius_values={list(np.atleast_1d(values))!r} must be finite and > 0")
    return np.resize(values, int(n))


def container_radius_for(radii, packing_fraction: float) -> float:
    """``Rc`` such that ``sum R_i^2 / Rc^2 = packing_fraction``."""
    packing_fraction = validate.open_interval("packing_fraction", packing_fraction, 0.0, 1.0)
    return float(np.sqrt(np.sum(np.asarray(radii) ** 2) / packing_fraction))


def nominal_r_out(n: int) -> float:
    """Paper scaling ``r_out = 75 sqrt(N / 15000)`` (same packing as the paper at any ``N``)."""
    return PAPER_R_OUT * math.sqrt(n / PAPER_N)


def place_random(radii, packing_fraction: float = DEFAULT_INITIAL_PACKING_FRACTION, rng=None, max_rounds: int = 2000,
                 *, field: str = "packing_fraction"):
    """Random non-overlapping placement inside a circle of the requested packing fraction.

    Parameters
    ----------
    radii : array_like [n]
    packing_fraction : float in (0, 1)
    rng : numpy.random.Generator
        Source of randomness (required for reproducibility; ``default_rng(seed)``).
    max_rounds : int
    field : str
        How errors name ``packing_fraction`` (the caller's field name).

    Returns
    -------
    positions : ndarray [n, 2]
    container_radius : float

    Examples
    --------
    >>> pos, rc = place_random(radii_cycle(8), 0.3, np.random.default_rng(0))
    >>> pos.shape
    (8, 2)
    """
    from scipy.spatial import cKDTree

    if rng is None:
        raise ValueError("rng=None: pass numpy.random.default_rng(seed)")
    radii = np.asarray(radii, dtype=float)
    n = radii.size
    rc = container_radius_for(radii, packing_fraction)
    if rc <= radii.max():
        raise ValueError(f"packing_fraction={packing_fraction!r} gives a container smaller than the largest disk")
    rmax = radii.max()
    positions = np.full((n, 2), np.nan)
    placed = np.zeros(n, dtype=bool)
    order = np.argsort(-radii, kind="stable")  # big disks first
    for _round in range(max_rounds):
        todo = order[~placed[order]]
        if todo.size == 0:
            return positions, rc
        rho = (rc - radii[todo]) * np.sqrt(rng.random(todo.size))
        ang = 2.0 * np.pi * rng.random(todo.size)
        cand = np.column_stack((rho * np.cos(ang), rho * np.sin(ang)))
        ok = np.ones(todo.size, dtype=bool)
        done = np.flatnonzero(placed)
        if done.size:
            tree = cKDTree(positions[done])
            hits = tree.query_ball_point(cand, radii[todo] + rmax)
            for k, hit in enumerate(hits):
                if hit:
                    other = done[hit]
                    d2 = np.sum((positions[other] - cand[k]) ** 2, axis=1)
                    if np.any(d2 < (radii[other] + radii[todo[k]]) ** 2):
                        ok[k] = False
        good = np.flatnonzero(ok)
        if good.size > 1:
            pairs = cKDTree(cand[good]).query_pairs(2 * rmax, output_type="ndarray")
            if pairs.size:
                a, b = good[pairs[:, 0]], good[pairs[:, 1]]
                d2 = np.sum((cand[a] - cand[b]) ** 2, axis=1)
                clash = d2 < (radii[todo[a]] + radii[todo[b]]) ** 2
                # Keep the earlier proposal of each clashing pair, drop the later one.
                ok[np.maximum(a[clash], b[clash])] = False
        accepted = todo[ok]
        positions[accepted] = cand[ok]
        placed[accepted] = True
    raise PlacementError(f"{field}={packing_fraction}: random placement placed only {placed.sum()} of {n} "
                         f"disks in {max_rounds} rounds; use a smaller value (default "
                         f"{DEFAULT_INITIAL_PACKING_FRACTION})")


def rescale(positions, disks: Disks, packing_fraction: float):
    """Affine rescaling ``r -> s r``, ``Rc -> s Rc`` to the given packing fraction.

    Returns ``(positions, disks)`` with the new container radius.
    """
    rc_new = container_radius_for(disks.radii, packing_fraction)
    scale = rc_new / disks.container_radius
    return np.asarray(positions) * scale, disks.with_container_radius(rc_new)


def measure_pressure(positions, disks: Disks, nlist=None):
    """``(P, P_wall)`` of a packing (builds a neighbour list if none is given)."""
    if nlist is None:
        nlist = neighbors.build(positions, disks.radii, skin=0.0)
    return pressures(positions, disks, nlist)


@dataclass
class CompressionState:
    """History of the root search: packing fractions tried, pressures found (relaxed), relaxation iterations.

    ``iterations`` are the relaxation iterations of every evaluation (diagnostics, in the output).
    """

    target: float
    pressure_rtol: float = 1e-2
    bracket_step: float = 0.02
    phis: list = field(default_factory=list)
    pressures: list = field(default_factory=list)
    iterations: list = field(default_factory=list)

    def __post_init__(self):
        self.target = validate.positive("pressure", self.target)
        self.pressure_rtol = validate.open_interval("pressure_rtol", self.pressure_rtol, 0.0, 1.0)
        self.bracket_step = validate.open_interval("bracket_step", self.bracket_step, 0.0, 0.5)

    def record(self, phi: float, pressure: float, iterations: int = 0) -> None:
        self.phis.append(float(phi))
        self.pressures.append(float(pressure))
        self.iterations.append(int(iterations))

    def converged(self) -> bool:
        return bool(self.pressures) and abs(self.pressures[-1] - self.target) <= self.pressure_rtol * self.target

    def to_arrays(self) -> dict:
        return {
            "compress_phis": np.array(self.phis, dtype=float),
            "compress_pressures": np.array(self.pressures, dtype=float),
            "compress_iterations": np.array(self.iterations, dtype=np.int64),
        }


def _g(pressure: float, target: float) -> float:
    return max(pressure, 0.0) ** (2.0 / 3.0) - target ** (2.0 / 3.0)


def next_packing_fraction(state: CompressionState) -> float:
    """The next packing fraction to try, from the history alone (deterministic).

    Below the target the step is ``bracket_step`` until a bracket exists; then
    Illinois regula falsi on ``g(phi) = P^{2/3} - P_t^{2/3}`` over the tightest
    bracket (the end that has been kept twice in a row gets its ``g`` halved),
    falling back to bisection when the estimate is within 5 % of the bracket
    width from an end.
    """
    phis = np.array(state.phis)
    gs = np.array([_g(p, state.target) for p in state.pressures])
    if phis.size == 0:
        raise ValueError("CompressionState is empty: record the initial packing first")
    step = state.bracket_step
    above = gs > 0
    if not np.any(above):
        # Bracketing: fixed step, or the linear extrapolation of g through the last two
        # jammed points, clipped to [0.1, 1] steps.
        last = phis[-1]
        jammed = np.flatnonzero(np.array(state.pressures) > 0)
        if jammed.size >= 2:
            a, b = jammed[-2], jammed[-1]
            if phis[b] > phis[a] and gs[b] > gs[a]:
                guess = phis[b] - gs[b] * (phis[b] - phis[a]) / (gs[b] - gs[a])
                return float(min(max(guess, last + 0.1 * step), last + step))
        return float(last + step)
    below = ~above
    if not np.any(below):
        return float(phis.min() - step)
    lo_idx = np.flatnonzero(below)[np.argmax(phis[below])]
    hi_idx = np.flatnonzero(above)[np.argmin(phis[above])]
    lo, hi = phis[lo_idx], phis[hi_idx]
    g_lo, g_hi = gs[lo_idx], gs[hi_idx]
    # Illinois: when the last two evaluations fell on the same side, the other end was
    # retained twice; halve its g so that the estimate moves towards it.
    if gs.size >= 3 and gs[-1] > 0 and gs[-2] > 0:
        g_lo *= 0.5
    elif gs.size >= 3 and gs[-1] <= 0 and gs[-2] <= 0 and np.any(above[:-2]):
        g_hi *= 0.5
    guess = lo - g_lo * (hi - lo) / (g_hi - g_lo)
    width = hi - lo
    if not (lo + 0.05 * width <= guess <= hi - 0.05 * width):
        guess = 0.5 * (lo + hi)
    return float(guess)
