r"""FIRE minimisation of the elastic energy (Bitzek et al., PRL 97, 170201 (2006)).

Each step is an MD step of the undamped elastic force followed by the FIRE
velocity mixing and time-step control, with the power test on ``F . V``
(jax-md issue 264 shows why not ``F . P``):

1. semi-implicit Euler: ``v += dt F/m``, ``x += dt v``; new ``F``, ``E``;
2. ``P = F . v``; mix ``v <- (1 - alpha) v + alpha |v| F/|F|``;
3. if ``P > 0`` for more than ``n_min`` steps: ``dt <- min(f_inc dt, dt_max)``,
   ``alpha <- f_alpha alpha``; if ``P <= 0``: ``v <- 0``, ``dt <- f_dec dt``,
   ``alpha <- alpha_start``.

Parameters (Bitzek et al. 2006): ``n_min = 5``, ``f_inc = 1.1``,
``f_dec = 0.5``, ``alpha_start = 0.1``, ``f_alpha = 0.99``, ``dt_max = 10 dt_start`` (``oddgrowth simulate``
takes ``dt_max`` from the target pressure instead: below).

**Uphill safeguard.**  A step whose elastic energy exceeds the previous one by
more than the round-off allowance ``energy_rtol * |E|`` is rejected: the
state keeps its positions and forces, ``v <- 0``, ``dt <- f_dec dt``,
``alpha <- alpha_start`` (the same reset as ``P <= 0``; compare the half-step
back-off of FIRE 2.0, Guenole et al. 2020).  So the energy never rises across an
accepted step beyond round-off, and a too large ``dt_max`` cannot blow up.
``energy_rtol = 1e-11``: each contact's energy carries a relative error of
order ``eps |r|/delta`` ~ 1e-12 at ``P = 0.005`` (overlap ~3e-4), and the
energy changes of the last steps before ``f_tol = 1e-6`` are below that, so a
tighter allowance would reject steps on round-off noise.

**Largest step from the pressure** (:func:`dt_max_for_pressure`).  The semi-implicit Euler step is
stable for ``omega_max dt < 2``, ``omega_max^2`` the largest eigenvalue of the Hessian over the mass.
Beyond it the stiffest modes grow, FIRE rejects uphill steps and halves ``dt``, and near jamming the
kicks set off rearrangements; below it the descent slows in proportion to ``dt``.  Hertz contacts
stiffen with the load (``k = (3/2) Kn^(2/3) R_eff^(1/3) f^(1/3)``), so the limit falls as
``P^(-1/6)``: Bitzek's fixed ``dt_max = 10 dt_start = 0.1`` is twice the limit at ``P = 2`` and 0.7 of it
at ``P = 0.005``.  The estimate: the mean contact force of a jammed packing at virial pressure ``P``
(``z`` contacts per disk, packing fraction ``phi``) is ``f = 2 pi <R^2> P / (z phi <R>)``, its contact
stiffness ``k`` at ``R_eff = <R>/2``, and ``omega_max^2 = 2 z k / m`` (a disk pressed by ``z`` contacts
of stiffness ``k``, moving against its neighbours).  With ``z = 4`` (isostatic) and ``phi = 0.84`` it is on
the safe side of the largest Hessian eigenvalue of jammed packings at ``P = 2 ... 0.005``: the estimated
``2/omega_max`` is 0.92-0.95 of the measured one at N = 2000 (medians of 4 seeds) and 0.93-0.96 at N = 15000
(6 seeds at P = 2, 0.2, 0.02), 0.97 and 0.99 for the two N = 15000 packings at P = 0.005
(``benchmarks/bench_fire_step.py``, BENCHMARKS.md).  ``dt_max = DT_MAX_FRACTION * 2 / omega_max``.

**Measured** (bench_fire_step, N = 2000, 4 seeds, CPU to the end of ``oddgrowth simulate``): the fixed 0.1 takes
3.3x, 4.1x and 4.1x the rule's time at ``P = 2, 0.2, 0.02`` and 0.91x at ``P = 0.005``.  FIRE runs into a cliff
below the linear limit, between 0.85 and 0.88 of the measured ``2/omega_max`` (median 0.114) at ``P = 0.02``:
seed 1 with a largest step of 0.097 needs 36,804 iterations, with 0.1 348,942 (the other seeds alike).
Fractions 0.45-0.9 of the estimate take 0.69-1.63x the rule's time (medians); 0.75 is 20 % faster at
``P = 0.2`` and 0.02, but at N = 15000, ``P = 0.005`` it would be 0.73-0.74 of the measured limit, close to where the
cliff was seen at ``P = 0.02``; 0.6 keeps a factor 1.4-1.5 below it everywhere measured.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from . import jit, neighbors
from .forces import Disks, max_particle_force, total_force
from .hertz import hertz_stiffness
from .result import RelaxResult, check_f_tol, check_max_iterations

__all__ = ["DEFAULT_MAX_ITERATIONS", "DT_MAX_FRACTION", "JAMMED_CONTACTS", "JAMMED_PACKING_FRACTION",
           "FireParameters", "State", "dt_max_for_pressure", "init", "mean_contact_force_estimate", "run",
           "stable_step", "step"]

DEFAULT_MAX_ITERATIONS = 2_000_000
ENERGY_RTOL = 1e-11
#: Packing fraction of a jammed packing of the paper's radii (0.834-0.840 for N = 2000-15000 at P = 0.005,
#: BENCHMARKS.md); used by the barostat's wall-pressure estimate and by :func:`stable_step`.
JAMMED_PACKING_FRACTION = 0.84
#: Contacts per disk of a jammed packing of frictionless disks (isostatic: 2 d = 4 in 2D; measured 3.85-4.50
#: from P = 0.005 to 2 at N = 15000, rattlers and wall contacts included: bench_fire_step, BENCHMARKS.md).
JAMMED_CONTACTS = 4
#: FIRE's largest step as a fraction of :func:`stable_step` (module docstring; chosen from
#: ``benchmarks/bench_fire_step.py``, BENCHMARKS.md).
DT_MAX_FRACTION = 0.6


@dataclass(frozen=True)
class FireParameters:
    """FIRE constants (Bitzek et al. 2006 values); ``dt_start`` in time units."""

    dt_start: float = 0.01
    dt_max_factor: float = 10.0
    n_min: int = 5
    f_inc: float = 1.1
    f_dec: float = 0.5
    alpha_start: float = 0.1
    f_alpha: float = 0.99
    energy_rtol: float = ENERGY_RTOL

    def __post_init__(self):
        if not self.dt_start > 0:
            raise ValueError(f"dt_start={self.dt_start!r} must be > 0")
        if not self.dt_max_factor >= 1:
            raise ValueError(f"dt_max_factor={self.dt_max_factor!r} must be >= 1")
        if not (0 < self.f_dec < 1 and self.f_inc > 1 and 0 < self.f_alpha < 1 and 0 < self.alpha_start < 1):
            raise ValueError("FIRE parameters must satisfy 0<f_dec<1<f_inc, 0<f_alpha<1, 0<alpha_start<1")
        if not self.energy_rtol >= 0:
            raise ValueError(f"energy_rtol={self.energy_rtol!r} must be >= 0")

    @property
    def dt_max(self) -> float:
        return self.dt_start * self.dt_max_factor

    @classmethod
    def from_steps(cls, dt_start: float = 0.01, dt_max: float | None = None) -> FireParameters:
        """Bitzek's constants with first step ``dt_start`` and largest step ``dt_max`` (None: ``10 dt_start``).

        A ``dt_start`` above ``dt_max`` starts at ``dt_max``.

        Examples
        --------
        >>> FireParameters.from_steps(0.01, 0.05).dt_max, FireParameters.from_steps(0.01).dt_max
        (0.05, 0.1)
        >>> FireParameters.from_steps(0.01, 0.004).dt_start
        0.004
        """
        if dt_max is None:
            return cls(dt_start=dt_start)
        if not dt_max > 0:
            raise ValueError(f"dt_max={dt_max!r} must be > 0")
        start = min(dt_start, dt_max)
        return cls(dt_start=start, dt_max_factor=dt_max / start)


def mean_contact_force_estimate(pressure: float, radii, packing_fraction: float = JAMMED_PACKING_FRACTION,
                                contacts: float = JAMMED_CONTACTS) -> float:
    """The mean contact force of a jammed packing of ``radii`` at contact-virial pressure ``pressure``.

    ``f = 2 pi <R^2> P / (z phi <R>)`` (module docstring): the virial ``P = (1/(2A)) sum f_c l_c`` over the
    ``z N / 2`` contacts of length ``l_c ~ 2 <R>`` in the area ``A = N pi <R^2> / phi``.

    Examples
    --------
    >>> round(mean_contact_force_estimate(0.005, [0.4, 0.5, 0.6, 0.7]), 6)  # about 1.07 P for the paper's radii
    0.005355
    """
    radii = np.asarray(radii, dtype=float)
    return 2.0 * np.pi * float(np.mean(radii**2)) * pressure / (contacts * packing_fraction * float(np.mean(radii)))


def stable_step(pressure: float, radii, kn: float, mass: float = 1.0,
                packing_fraction: float = JAMMED_PACKING_FRACTION, contacts: float = JAMMED_CONTACTS) -> float:
    """``2 / omega_max`` of a jammed packing of ``radii`` at virial pressure ``pressure`` (module docstring).

    Examples
    --------
    >>> radii = [0.4, 0.5, 0.6, 0.7]
    >>> [round(stable_step(p, radii, 2000.0), 4) for p in (2.0, 0.2, 0.02, 0.005)]
    [0.0501, 0.0735, 0.1078, 0.1359]
    """
    if not pressure > 0:
        raise ValueError(f"pressure={pressure!r} must be > 0")
    radii = np.asarray(radii, dtype=float)
    mean_radius = float(np.mean(radii))
    force = mean_contact_force_estimate(pressure, radii, packing_fraction, contacts)
    r_eff = mean_radius / 2.0
    overlap = (force / (kn * np.sqrt(r_eff))) ** (2.0 / 3.0)
    omega_max = np.sqrt(2.0 * contacts * float(hertz_stiffness(overlap, r_eff, kn)) / mass)
    return float(2.0 / omega_max)


def dt_max_for_pressure(pressure: float, radii, kn: float, mass: float = 1.0) -> float:
    """FIRE's largest step for a packing at ``pressure``: :data:`DT_MAX_FRACTION` of :func:`stable_step`.

    Examples
    --------
    >>> [round(dt_max_for_pressure(p, [0.4, 0.5, 0.6, 0.7], 2000.0), 4) for p in (2.0, 0.2, 0.02, 0.005)]
    [0.03, 0.0441, 0.0647, 0.0815]
    """
    return DT_MAX_FRACTION * stable_step(pressure, radii, kn, mass)


@dataclass(frozen=True, eq=False)
class State:
    """FIRE state: positions, velocities, elastic forces and energy at ``positions``, controls."""

    positions: np.ndarray
    velocities: np.ndarray
    forces: np.ndarray
    energy: float
    nlist: neighbors.NeighborList
    dt: float
    alpha: float
    n_positive: int = 0
    iteration: int = 0
    rejected: int = 0
    accepted_last: bool = True
    #: Not used by FIRE: the factor on the switch threshold of :mod:`.newton`'s FIRE pre-relaxation
    #: (a stalled Newton phase returns to FIRE with a tighter threshold; kept here so that a resumed run
    #: switches at the same step).
    switch_scale: float = 1.0

    def to_arrays(self) -> dict:
        out = {
            "relax_kind": np.str_("fire"),
            "relax_switch_scale": np.float64(self.switch_scale),
            "relax_positions": self.positions,
            "relax_velocities": self.velocities,
            "relax_forces": self.forces,
            "relax_energy": np.float64(self.energy),
            "relax_dt": np.float64(self.dt),
            "relax_alpha": np.float64(self.alpha),
            "relax_n_positive": np.int64(self.n_positive),
            "relax_iteration": np.int64(self.iteration),
            "relax_rejected": np.int64(self.rejected),
        }
        out.update(self.nlist.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, a) -> State:
        return cls(
            positions=np.array(a["relax_positions"], dtype=float),
            velocities=np.array(a["relax_velocities"], dtype=float),
            forces=np.array(a["relax_forces"], dtype=float),
            energy=float(a["relax_energy"]),
            nlist=neighbors.NeighborList.from_arrays(a),
            dt=float(a["relax_dt"]),
            alpha=float(a["relax_alpha"]),
            n_positive=int(a["relax_n_positive"]),
            iteration=int(a["relax_iteration"]),
            rejected=int(a["relax_rejected"]),
            switch_scale=float(a["relax_switch_scale"]) if "relax_switch_scale" in a else 1.0,
        )


def init(positions, disks: Disks, params: FireParameters = FireParameters(),
         skin: float = neighbors.DEFAULT_SKIN) -> State:
    positions = np.array(positions, dtype=float)
    nlist = neighbors.build(positions, disks.radii, skin)
    forces, energy = total_force(positions, disks, nlist, damped=False, energy=True)
    return State(positions, np.zeros_like(positions), forces, energy, nlist, params.dt_start, params.alpha_start)


def step(state: State, disks: Disks, params: FireParameters = FireParameters()) -> State:
    """One FIRE step (pure).  ``accepted_last`` tells whether the step was kept."""
    dt = state.dt
    if disks.kernel.compiled:  # the same two lines in one compiled pass (x * 1.0 is x)
        v, x = jit.kick_drift(state.positions, state.velocities, state.forces, dt / disks.mass, dt)
    else:
        v = state.velocities + (dt / disks.mass) * state.forces
        x = state.positions + dt * v
    nlist = neighbors.update(state.nlist, x, kernel=disks.kernel)
    forces, energy = total_force(x, disks, nlist, damped=False, energy=True)
    if energy > state.energy + params.energy_rtol * abs(state.energy):
        return replace(state, velocities=np.zeros_like(v), dt=dt * params.f_dec, alpha=params.alpha_start,
                       n_positive=0, iteration=state.iteration + 1, rejected=state.rejected + 1, nlist=nlist,
                       accepted_last=False)
    power = float(np.vdot(forces, v))
    alpha, n_positive = state.alpha, state.n_positive
    if power > 0:
        f_norm = np.sqrt(np.vdot(forces, forces))
        v_norm = np.sqrt(np.vdot(v, v))
        if f_norm > 0:
            push = alpha * v_norm / f_norm
            v = jit.mix(v, forces, 1.0 - alpha, push) if disks.kernel.compiled else (1.0 - alpha) * v + push * forces
        n_positive += 1
        if n_positive > params.n_min:
            dt = min(dt * params.f_inc, params.dt_max)
            alpha *= params.f_alpha
    else:
        v = np.zeros_like(v)
        dt *= params.f_dec
        alpha = params.alpha_start
        n_positive = 0
    return State(x, v, forces, energy, nlist, dt, alpha, n_positive, state.iteration + 1, state.rejected, True,
                 state.switch_scale)


def run(positions, disks: Disks, f_tol: float, max_iterations: int = DEFAULT_MAX_ITERATIONS, *, state=None,
        callback=None, dt: float = 0.01, dt_max: float | None = None, skin: float = neighbors.DEFAULT_SKIN,
        params: FireParameters | None = None) -> RelaxResult:
    """Minimise until ``max_i |F_i| < f_tol`` or ``max_iterations`` steps in total.

    ``params`` replaces the constants built from ``dt`` and ``dt_max`` (:meth:`FireParameters.from_steps`).

    Examples
    --------
    >>> from oddgrowth.numerics.md.forces import Disks
    >>> disks = Disks([0.5, 0.5], container_radius=2.0)
    >>> res = run([[-0.45, 0.0], [0.45, 0.0]], disks, f_tol=1e-8)
    >>> bool(res.converged)
    True
    """
    f_tol = check_f_tol(f_tol)
    max_iterations = check_max_iterations(max_iterations)
    if params is None:
        params = FireParameters.from_steps(dt, dt_max)
    if state is None:
        state = init(positions, disks, params, skin)
    evaluations = 1
    while max_particle_force(state.forces, disks.kernel) >= f_tol and state.iteration < max_iterations:
        state = step(state, disks, params)
        evaluations += 1
        if callback is not None:
            callback(state)
    max_force = max_particle_force(state.forces)
    return RelaxResult(state.positions, bool(max_force < f_tol), state.iteration, max_force, state.energy, "fire",
                       evaluations, state)
