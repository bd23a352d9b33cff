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
packing fraction is the control variable: Hertzian packings obey the jamming law
``P = K (phi - phi_J)^{3/2}`` near jamming, i.e. ``phi = phi_J + b P^{2/3}``,
linear in ``P^{2/3}``.  The search (:func:`next_packing_fraction`) steps ``phi``
up by ``bracket_step`` until a jammed packing appears, then fits the jamming law
to the jammed evaluations and aims at the target pressure, at most a factor
:data:`MAX_PRESSURE_FACTOR` per step, inside the bracket of the evaluations
below and above the target.  Every evaluation rescales the last jammed relaxed
packing (the last relaxed one before any is jammed): decompressing a jammed
packing a little is a cheap warm start, jamming an unjammed one is not.  It stops
when ``|P - P_target| <= pressure_rtol * P_target`` at force balance (``f_tol``);
the evaluations before may be relaxed only loosely (``tight`` False, see
:mod:`.protocol`).  The path is deterministic.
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
    "DEFAULT_FIRST_PACKING_FRACTION",
    "DEFAULT_INITIAL_PACKING_FRACTION",
    "JAMMED_FRACTION",
    "MAX_PRESSURE_FACTOR",
    "PAPER_RADII",
    "CompressionState",
    "PlacementError",
    "container_radius_for",
    "jamming_law",
    "measure_pressure",
    "nearest_anchor",
    "next_packing_fraction",
    "nominal_r_out",
    "place_random",
    "radii_cycle",
    "rescale",
    "update_anchors",
]

#: Paper App. D radii, used in equal numbers.
PAPER_RADII = (0.4, 0.5, 0.6, 0.7)
#: Well below the saturation of biggest-first random sequential addition in a circle (placement
#: at 0.45 leaves a few disks unplaced after thousands of rounds), so placement ends quickly.
DEFAULT_INITIAL_PACKING_FRACTION = 0.35
#: The first compression evaluation quenches the placement straight to this packing fraction,
#: just above where packings of the paper's radii jam (phi_J ~ 0.835-0.84): one relaxation from
#: the dilute placement (measured at N = 2000: 6900 FIRE steps to a loose balance at P ~ 0.4) instead
#: of ~25 compression steps of 0.02 whose last ones, near jamming, are the slowest relaxations of
#: the run (4600 + 14600 steps).
DEFAULT_FIRST_PACKING_FRACTION = 0.845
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


#: A relaxed packing with ``P > JAMMED_FRACTION * P_target`` counts as jammed: it enters the fit of
#: the jamming law and later evaluations start from it (an unjammed packing relaxed only loosely keeps
#: a residual pressure of order ``LOOSE_FORCE_RATIO * P_target``, see the protocol).
JAMMED_FRACTION = 0.1
#: A relaxed packing with ``P <= UNJAMMED_FRACTION * P_target`` counts as unjammed (a lower bound of phi_J).
UNJAMMED_FRACTION = 0.01
#: A jammed packing more than this factor above the target is not decompressed towards it (each
#: decade of decompression costs ~7000-9000 FIRE steps at N = 2000 through slow creep): the search
#: unjams it instead and approaches the target from just below jamming (measured: 120 steps to
#: unjam, 2800 to jam again at 2 x the target).  A compression from a jammed packing below the
#: target aims at most this factor higher.
MAX_PRESSURE_FACTOR = 10.0
#: The unjamming evaluation sits this fraction of ``phi_high - phi_J`` below the law's ``phi_J``.
UNJAM_FRACTION = 0.25
#: See :meth:`CompressionState.final_digits` (measured N = 2000, P = 0.005: a loose 0.0050 became
#: 0.0025 in the tight relaxation, so a factor 1.5 left the search among biased loose evaluations).
TIGHT_FACTOR = 10.0
#: Prior of the jamming law ``P = K (phi - phi_J)^{3/2}`` used while only one jammed evaluation
#: exists: ``K = JAMMING_LAW_PRIOR * Kn`` (measured: K ~ 0.2 Kn for the paper's radii, N = 2000).
JAMMING_LAW_PRIOR = 0.2


@dataclass
class CompressionState:
    """History of the root search: packing fractions tried, pressures found, relaxation iterations.

    ``iterations`` are the relaxation iterations of every evaluation (diagnostics, in the output);
    ``tight`` tells whether the evaluation was relaxed to ``f_tol`` (True) or only loosely (see
    the protocol).  ``kn`` scales the prior of the jamming law.  ``first``: until a jammed
    evaluation exists, step to at least this packing fraction (a quench straight from the
    placement to near jamming; None: steps of ``bracket_step`` only).
    """

    target: float
    pressure_rtol: float = 1e-2
    bracket_step: float = 0.02
    phis: list = field(default_factory=list)
    pressures: list = field(default_factory=list)
    iterations: list = field(default_factory=list)
    tight: list = field(default_factory=list)
    kn: float = 2000.0
    first: float | None = None

    def __post_init__(self):
        self.target = validate.positive("pressure", self.target)
        self.pressure_rtol = validate.open_interval("pressure_rtol", self.pressure_rtol, 0.0, 1.0)
        self.bracket_step = validate.open_interval("bracket_step", self.bracket_step, 0.0, 0.5)
        self.kn = validate.positive("Kn", self.kn)
        if len(self.tight) < len(self.phis):  # histories written before the flag existed: all tight
            self.tight = [True] * (len(self.phis) - len(self.tight)) + list(self.tight)

    def record(self, phi: float, pressure: float, iterations: int = 0, tight: bool = True) -> None:
        self.phis.append(float(phi))
        self.pressures.append(float(pressure))
        self.iterations.append(int(iterations))
        self.tight.append(bool(tight))

    def within_rtol(self) -> bool:
        """The last evaluation's pressure is within ``pressure_rtol`` of the target (tight or not)."""
        return bool(self.pressures) and abs(self.pressures[-1] - self.target) <= self.pressure_rtol * self.target

    def converged(self) -> bool:
        """The last evaluation is relaxed to ``f_tol`` and its pressure within ``pressure_rtol``."""
        return self.within_rtol() and bool(self.tight[-1])

    def is_jammed(self, pressure: float) -> bool:
        return pressure > JAMMED_FRACTION * self.target

    def final_digits(self) -> bool:
        """A tight evaluation within a factor :data:`TIGHT_FACTOR` of the target exists: the search is
        in its last digits, where loosely relaxed pressures are not accurate enough (they creep by
        tens of per cent during the first tight relaxation near jamming), so every further evaluation
        is tight (and cheap: a small rescaling of a tightly relaxed packing)."""
        return any(t and max(self.target / TIGHT_FACTOR, JAMMED_FRACTION * self.target) < p < self.target * TIGHT_FACTOR
                   for p, t in zip(self.pressures, self.tight))

    def to_arrays(self) -> dict:
        return {
            "compress_phis": np.array(self.phis, dtype=float),
            "compress_pressures": np.array(self.pressures, dtype=float),
            "compress_iterations": np.array(self.iterations, dtype=np.int64),
            "compress_tight": np.array(self.tight, dtype=bool),
        }


def _two_thirds(pressure: float) -> float:
    return max(pressure, 0.0) ** (2.0 / 3.0)


def _effective(state: CompressionState):
    """``(phis, pressures)`` of the evaluations that count.

    A loose evaluation followed by a tight one at the same packing fraction is superseded by it.
    In the final digits (:meth:`CompressionState.final_digits`) only tight evaluations count, and
    loose ones that found the packing unjammed: a loose pressure is biased high (measured at
    N = 2000, P = 0.005: 0.00499 loose, 0.00337 after the tight relaxation), so a loose evaluation
    above the target bounds nothing, while one below stays below.
    """
    phis = np.array(state.phis, dtype=float)
    ps = np.array(state.pressures, dtype=float)
    tight = np.array(state.tight, dtype=bool)
    keep = np.ones(phis.size, dtype=bool)
    for k in range(phis.size):
        if not tight[k] and np.any(tight[k + 1:] & (phis[k + 1:] == phis[k])):
            keep[k] = False
    if state.final_digits():
        keep &= tight | (ps <= JAMMED_FRACTION * state.target)
    return phis[keep], ps[keep]


def jamming_law(state: CompressionState):
    """``(phi_J, b)`` of ``phi = phi_J + b P^{2/3}`` from the jammed evaluations, or None without any.

    Two jammed evaluations (the closest to the target in ``log P`` and the next closest whose
    pressure differs from it by more than 20 %, with the pressure increasing with ``phi``) fix the
    line; with one, ``b`` is the prior ``(JAMMING_LAW_PRIOR Kn)^{-2/3}`` and ``phi_J`` is not below
    an unjammed evaluation (``P <= UNJAMMED_FRACTION P_target``) under the jammed one.

    Examples
    --------
    >>> s = CompressionState(0.01)
    >>> for phi in (0.85, 0.86):
    ...     s.record(phi, 400.0 * (phi - 0.84) ** 1.5)
    >>> [round(v, 6) for v in jamming_law(s)]  # b = 400^(-2/3)
    [0.84, 0.01842]
    """
    phis, ps = _effective(state)
    jammed = np.flatnonzero(ps > JAMMED_FRACTION * state.target)
    if jammed.size == 0:
        return None
    order = jammed[np.argsort(np.abs(np.log(ps[jammed] / state.target)), kind="stable")]
    a = order[0]
    b_slope = (JAMMING_LAW_PRIOR * state.kn) ** (-2.0 / 3.0)
    fitted = False
    for c in order[1:]:
        dphi = phis[c] - phis[a]
        dg = _two_thirds(ps[c]) - _two_thirds(ps[a])
        # Pressures closer than 20 % give a slope dominated by their noise (loose evaluations).
        if dphi != 0 and abs(math.log(ps[c] / ps[a])) > math.log(1.2) and dphi / dg > 0:
            b_slope = dphi / dg
            fitted = True
            break
    phi_j = phis[a] - b_slope * _two_thirds(ps[a])
    unjammed_below = phis[(ps <= UNJAMMED_FRACTION * state.target) & (phis < phis[jammed].min())]
    if unjammed_below.size and not fitted:  # the prior's phi_J is not below an unjammed packing
        phi_j = max(phi_j, float(unjammed_below.max()))
    return float(phi_j), float(b_slope)


def next_packing_fraction(state: CompressionState) -> float:
    """The next packing fraction to try, from the history alone (deterministic).

    1. Until a jammed evaluation exists (``P > JAMMED_FRACTION * P_target``): ``phi + bracket_step``,
       at least ``first``.
    2. Then the jamming law ``phi = phi_J + b P^{2/3}`` of :func:`jamming_law` (linear in
       ``P^{2/3}``, so its root is Newton-like) gives the packing fraction of the pressure aimed at:
       the target, or :data:`MAX_PRESSURE_FACTOR` times the pressure of the jammed evaluation
       nearest to the target if that is lower.  When every jammed evaluation is more than
       :data:`MAX_PRESSURE_FACTOR` above the target and no evaluation lies just below jamming, the
       next one unjams the packing: ``phi_J - UNJAM_FRACTION (phi_high - phi_J)``; the target is
       then approached from there (the protocol starts every evaluation from the nearest relaxed
       packing in ``phi``).
    3. The result is kept strictly inside the bracket (largest phi below the target, smallest above;
       bisection when the law points outside it or at a packing fraction already evaluated).
    4. When the last evaluation was within ``pressure_rtol`` but loose, the same packing fraction
       is returned (the protocol then relaxes it tightly).
    """
    if not state.phis:
        raise ValueError("CompressionState is empty: record the initial packing first")
    if state.within_rtol() and not state.tight[-1]:
        return float(state.phis[-1])
    phis, ps = _effective(state)
    target = state.target
    above = ps > target
    law = jamming_law(state)
    hi = float(phis[above].min()) if np.any(above) else None
    below_ok = ~above & ((phis < hi) if hi is not None else True)
    lo = float(phis[below_ok].max()) if np.any(below_ok) else None
    if law is None:
        if hi is None:  # nothing jammed, nothing above: step up (to ``first`` at least)
            return float(max((lo if lo is not None else phis[-1]) + state.bracket_step, state.first or 0.0))
        guess = float("nan")
    else:
        phi_j, b_slope = law
        jammed = np.flatnonzero(ps > JAMMED_FRACTION * target)
        nearest = jammed[np.argmin(np.abs(np.log(ps[jammed] / target)))]
        p_near = ps[nearest]
        if hi is not None and p_near > MAX_PRESSURE_FACTOR * target:
            # Far above the target: unjam just below the law's phi_J (a cheap decompression: the
            # contacts open), then jump to the target from there (jamming from below with small
            # overlaps), instead of decompressing decade by decade through slow creep.
            unjam = phi_j - UNJAM_FRACTION * (hi - phi_j)
            if lo is None or lo < unjam - (hi - phi_j):
                return float(unjam)
        aim = min(target, p_near * MAX_PRESSURE_FACTOR)
        guess = phi_j + b_slope * _two_thirds(aim)
    if lo is None and hi is not None:  # above everywhere so far: decompress, never below the law's phi_J
        if not math.isfinite(guess) or guess >= hi:
            guess = hi - state.bracket_step
        return float(guess)
    if hi is None:  # below everywhere so far
        assert lo is not None
        if not math.isfinite(guess) or guess <= lo:
            # the law contradicts the history: step up from lo by the prior law
            p_lo = float(ps[below_ok][np.argmax(phis[below_ok])])
            step = (JAMMING_LAW_PRIOR * state.kn) ** (-2.0 / 3.0) * (_two_thirds(target) - _two_thirds(p_lo))
            guess = lo + min(max(step, 1e-6), state.bracket_step)
        return float(guess)
    assert lo is not None and hi is not None
    if not (math.isfinite(guess) and lo < guess < hi) or guess in phis:
        guess = 0.5 * (lo + hi)
    if not lo < guess < hi:
        raise ValueError(f"the pressure bracket [{lo!r}, {hi!r}] of the packing fraction has collapsed "
                         f"without reaching P={target:g} within pressure_rtol={state.pressure_rtol:g}")
    return float(guess)


def update_anchors(anchors: dict, comp: CompressionState, phi: float, positions, container_radius, pressure,
                   tight) -> None:
    """Keep in ``anchors`` (side -> packing) the relaxed packings closest to the target from below and from above
    (their ``phi``); the search rescales the nearest one (:func:`nearest_anchor`) for a new evaluation.

    In the final digits a loose packing above the target is no anchor (its pressure is biased
    high, see :func:`next_packing_fraction`)."""
    side = "above" if pressure > comp.target else "below"
    if comp.final_digits():
        for key in [k for k, a in anchors.items() if not a["tight"] and comp.is_jammed(a["pressure"])]:
            del anchors[key]
    old = anchors.get(side)
    closer = old is not None and (phi >= old["phi"] if side == "below" else phi <= old["phi"])
    better = old is None or closer or (tight and not old["tight"])
    if side == "above" and comp.final_digits() and not tight:
        better = False
    if better:
        anchors[side] = {"positions": np.array(positions), "container_radius": float(container_radius),
                         "phi": float(phi), "pressure": float(pressure), "tight": bool(tight)}


def nearest_anchor(anchors: dict, phi: float, positions, container_radius):
    """``(positions, container_radius)`` of the anchor nearest to ``phi`` (below on a tie), else the ones given."""
    ordered = sorted(anchors.items(), key=lambda kv: (abs(kv[1]["phi"] - phi), kv[0] != "below"))
    if not ordered:
        return positions, container_radius
    a = ordered[0][1]
    return a["positions"], a["container_radius"]
