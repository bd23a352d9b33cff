r"""Pressure-controlled FIRE: the container radius is a degree of freedom (isotropic compression to a pressure).

The packing is compressed (or expanded) to a target pressure ``P*`` in one minimisation of the
enthalpy

.. math::  H(\xi, L) = E(e^{L} \xi;\ R_c = e^{L}) + P^{*} \pi R_c^2 ,

over the scaled centres ``xi_i = r_i / Rc`` and the log container radius ``L = ln Rc``, with FIRE
(Bitzek et al. 2006, as in :mod:`.fire`).  A change of ``L`` at fixed ``xi`` is the affine
rescaling of the protocol (``r -> s r``, ``Rc -> s Rc``), so the packing is compressed everywhere at
once, as the paper's isotropic reduction of the outer radius, not pushed in from the wall.

**Forces.**  The disks feel their elastic forces ``F_i`` (:func:`~.forces.total_force`); the
generalised force on ``L`` is

.. math::  G = -\partial H/\partial L = \sum_i F_i\cdot r_i + R_c \sum_{\rm wall} \partial_{\delta} e_w
           - R_c\, \partial_{R_c} e_w|_{\delta} - 2 P^{*} \pi R_c^2 ,

(the wall energy ``e_w(delta, R_eff,w)`` depends on ``Rc`` through the overlap
``delta = |r_i| + R_i - Rc`` and, weakly, through the wall's effective radius).  At a stationary
point ``F_i = 0`` and ``G = 0``: the wall pressure ``P_w = sum |F_wall| / (2 pi Rc)`` equals ``P*``.

**Wall and virial pressure.**  At force balance ``sum_i r_i . F_i = 0`` for the total forces; the
pair terms give ``2 A P`` (the contact-virial pressure ``P`` of :mod:`.observables`, ``A = pi Rc^2``)
and a wall contact, force ``f_w`` along ``-r_i/|r_i|`` at ``|r_i| = Rc - R_i + delta_i``, gives
``-f_w |r_i|``.  Hence, exactly at force balance,

.. math::  P = P_w - \frac{\sum_{\rm wall} f_w (R_i - \delta_i)}{2 \pi R_c^2}
             \approx P_w \left(1 - \frac{\langle R \rangle}{R_c}\right),

so ``P`` is smaller by about ``<R_i>/Rc`` (2 % at N = 2000, 0.7 % at N = 15000).  The protocol
starts the enthalpy at :func:`wall_pressure_for` the target and corrects the rest by
:func:`retarget`.

**Dynamics.**  The peculiar velocities ``u_i`` (mass ``m``) and ``dL/dt`` (mass
``M = sum_i m |r_i|^2`` at the start, the inertia of the affine breathing mode) are integrated by
semi-implicit Euler, ``r_i <- (r_i + dt u_i) e^{dt dL/dt}``; FIRE's power, mixing and time-step
control act on the mass-weighted vector ``(sqrt(m) u, sqrt(M) dL/dt)``.  A step that raises ``H``
beyond ``energy_rtol |H|`` is rejected as in :mod:`.fire`.

**Convergence**: ``max_i |F_i| < f_tol`` and ``|G| / (2 pi Rc^2) < pressure_tol`` (the pressure
residual).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ...theory import validate
from . import jit, neighbors
from .fire import JAMMED_PACKING_FRACTION, FireParameters
from .forces import Disks, hertz_neighbor_list, max_particle_force
from .hertz import hertz_energy, hertz_force
from .kernel import NUMPY, Kernel
from .result import check_f_tol, check_max_iterations
from .wall import wall_contacts, wall_curvature_radius, wall_force

__all__ = ["DEFAULT_MAX_ITERATIONS", "DEFAULT_PARAMETERS", "JAMMED_PACKING_FRACTION", "BarostatResult", "State",
           "converged", "enthalpy_force", "init", "retarget", "run", "step", "wall_pressure_for"]

DEFAULT_MAX_ITERATIONS = 2_000_000
# JAMMED_PACKING_FRACTION (from .fire) estimates the jammed container radius in wall_pressure_for: a 1 % error
# in it changes the estimate by 1e-4 of the pressure.
#: :func:`wall_pressure_for` corrects for the wall only in containers larger than this many mean radii (its
#: docstring: below, a handful of disks, the expansion in ``<R>/Rc`` does not hold).
FEW_DISKS_RADIUS_RATIO = 2.0
#: FIRE constants of :mod:`.fire` (Bitzek et al. 2006), time step 0.01.
DEFAULT_PARAMETERS = FireParameters()


@dataclass(frozen=True, eq=False)
class State:
    """Barostat FIRE state: positions, container log-radius, their velocities, forces and enthalpy.

    ``pressure`` is the ``P*`` of the enthalpy; ``radius_force`` is ``G``; ``radius_mass`` is ``M``.
    """

    positions: np.ndarray
    velocities: np.ndarray
    log_radius: float
    log_radius_velocity: float
    forces: np.ndarray
    radius_force: float
    enthalpy: float
    nlist: neighbors.NeighborList
    dt: float
    alpha: float
    radius_mass: float
    pressure: float
    n_positive: int = 0
    iteration: int = 0
    rejected: int = 0

    @property
    def container_radius(self) -> float:
        return float(np.exp(self.log_radius))

    def pressure_residual(self) -> float:
        """``G / (2 pi Rc^2)``: how far the wall is from pressure balance (pressure units, signed)."""
        return self.radius_force / (2.0 * np.pi * self.container_radius**2)

    def to_arrays(self) -> dict:
        out = {
            "relax_kind": np.str_("barostat"),
            "relax_positions": self.positions,
            "relax_velocities": self.velocities,
            "relax_forces": self.forces,
            "relax_log_radius": np.float64(self.log_radius),
            "relax_log_radius_velocity": np.float64(self.log_radius_velocity),
            "relax_radius_force": np.float64(self.radius_force),
            "relax_enthalpy": np.float64(self.enthalpy),
            "relax_dt": np.float64(self.dt),
            "relax_alpha": np.float64(self.alpha),
            "relax_radius_mass": np.float64(self.radius_mass),
            "relax_pressure": np.float64(self.pressure),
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
            log_radius=float(a["relax_log_radius"]),
            log_radius_velocity=float(a["relax_log_radius_velocity"]),
            forces=np.array(a["relax_forces"], dtype=float),
            radius_force=float(a["relax_radius_force"]),
            enthalpy=float(a["relax_enthalpy"]),
            nlist=neighbors.NeighborList.from_arrays(a),
            dt=float(a["relax_dt"]),
            alpha=float(a["relax_alpha"]),
            radius_mass=float(a["relax_radius_mass"]),
            pressure=float(a["relax_pressure"]),
            n_positive=int(a["relax_n_positive"]),
            iteration=int(a["relax_iteration"]),
            rejected=int(a["relax_rejected"]),
        )


@dataclass(frozen=True, eq=False)
class BarostatResult:
    """Outcome of :func:`run`: the state, whether both tolerances were met, and the steps used."""

    state: State
    converged: bool
    iterations: int
    max_force: float
    pressure_residual: float


def enthalpy_force(positions, disks: Disks, nlist, pressure: float):
    """``(F [n, 2], G, H)``: elastic forces, generalised force on ``ln Rc`` and enthalpy (module docstring).

    Examples
    --------
    >>> from oddgrowth.numerics.md import neighbors
    >>> disks = Disks([0.5, 0.5], container_radius=5.0)
    >>> pos = np.array([[-1.0, 0.0], [1.0, 0.0]])  # no contact: G = -2 P pi Rc^2
    >>> f, g, h = enthalpy_force(pos, disks, neighbors.build(pos, disks.radii), 0.01)
    >>> round(g, 6), round(h, 6)
    (-1.570796, 0.785398)
    """
    forces, energy = hertz_neighbor_list(positions, disks, nlist, damped=False, energy=True)
    rc = disks.container_radius
    contacts = wall_contacts(positions, disks)  # once: shared by the wall force and the wall term below
    wall, wall_energy = wall_force(positions, disks, damped=False, energy=True, contacts=contacts)
    forces += wall
    energy += wall_energy
    virial = float(np.vdot(forces, positions))  # sum_i F_i . r_i (pairs and wall)
    touching, _s, delta, reff = contacts
    wall_term = 0.0
    if touching.size:
        radius = disks.radii[touching]
        f_wall = hertz_force(delta, reff, disks.kn)  # = d e_w / d delta
        rho = wall_curvature_radius(rc, disks.wall_convention)
        # d e_w / d Rc at fixed delta: e_w ~ sqrt(R_eff); R_eff = R rho/(R + rho), rho = k Rc
        de_dreff = 0.5 * hertz_energy(delta, reff, disks.kn) / reff
        dreff_drc = (radius / (radius + rho)) ** 2 * (rho / rc)
        wall_term = rc * float(np.sum(f_wall)) - rc * float(np.sum(de_dreff * dreff_drc))
    area = np.pi * rc**2
    return forces, virial + wall_term - 2.0 * pressure * area, energy + pressure * area


def wall_pressure_for(pressure: float, radii, packing_fraction: float = JAMMED_PACKING_FRACTION) -> float:
    """The enthalpy pressure ``P*`` whose packing has contact-virial pressure about ``pressure``.

    ``P* = P / (1 - <R> / Rc)`` (module docstring) with ``Rc = sqrt(sum R_i^2 / phi)`` the container
    radius at ``packing_fraction``.  What it leaves is the difference between the force-weighted
    radius of the wall disks and the mean ``<R>``, divided by ``Rc``: 2e-3 of the pressure for 100
    disks (tests/test_md_barostat.py), less for more disks (more wall contacts, larger ``Rc``);
    :func:`retarget` removes the rest.

    The correction is an expansion in ``<R>/Rc``; for a handful of disks (``Rc <= 2 <R>``: N = 2 and 3 of
    the paper's radii) it would be a factor of 2 or more, from a packing fraction that does not hold either (two
    disks on a diameter fill about 0.5 of their container, not 0.84).  There ``P*`` starts at the target itself
    and :func:`retarget` makes the whole correction (tests/test_md_protocol.py: N = 2 and 3 reach the target).

    Examples
    --------
    >>> from oddgrowth.numerics.md import packing
    >>> round(wall_pressure_for(0.005, packing.radii_cycle(2000)) / 0.005, 4)  # 1 / (1 - 0.55 / 27.4)
    1.0205
    >>> wall_pressure_for(0.005, packing.radii_cycle(2))  # too few disks for the correction
    0.005
    """
    pressure = validate.positive("pressure", pressure)
    radii = np.asarray(radii, dtype=float)
    container_radius = float(np.sqrt(np.sum(radii**2) / packing_fraction))
    mean_radius = float(np.mean(radii))
    if not container_radius > FEW_DISKS_RADIUS_RATIO * mean_radius:
        return pressure
    return pressure / (1.0 - mean_radius / container_radius)


def _with_radius(disks: Disks, log_radius: float) -> Disks:
    return disks.with_container_radius(float(np.exp(log_radius)))


def init(positions, disks: Disks, pressure: float, params: FireParameters = DEFAULT_PARAMETERS,
         skin: float = neighbors.DEFAULT_SKIN) -> State:
    """The barostat state at rest at ``positions`` in ``disks``' container, enthalpy at ``pressure``."""
    pressure = validate.positive("pressure", pressure)
    positions = np.array(positions, dtype=float)
    nlist = neighbors.build(positions, disks.radii, skin, scale=disks.container_radius)
    forces, g, h = enthalpy_force(positions, disks, nlist, pressure)
    mass = disks.mass * float(np.sum(positions**2))
    return State(positions, np.zeros_like(positions), float(np.log(disks.container_radius)), 0.0, forces, g, h,
                 nlist, params.dt_start, params.alpha_start, max(mass, disks.mass), pressure)


def retarget(state: State, disks: Disks, pressure: float, params: FireParameters = DEFAULT_PARAMETERS) -> State:
    """``state`` with the enthalpy's pressure set to ``pressure`` (at rest; FIRE controls restarted)."""
    pressure = validate.positive("pressure", pressure)
    forces, g, h = enthalpy_force(state.positions, _with_radius(disks, state.log_radius), state.nlist, pressure)
    return replace(state, velocities=np.zeros_like(state.velocities), log_radius_velocity=0.0, forces=forces,
                   radius_force=g, enthalpy=h, pressure=pressure, alpha=params.alpha_start, n_positive=0)


def step(state: State, disks: Disks, params: FireParameters = DEFAULT_PARAMETERS) -> State:
    """One barostat FIRE step (pure); ``disks`` gives radii and contact law (its container is ignored)."""
    pressure = state.pressure
    dt = state.dt
    m, big_m = disks.mass, state.radius_mass
    vl = state.log_radius_velocity + dt * state.radius_force / big_m
    log_radius = state.log_radius + dt * vl
    if disks.kernel.compiled:  # the same two lines in one compiled pass
        u, x = jit.kick_drift(state.positions, state.velocities, state.forces, dt / m, dt, np.exp(dt * vl))
    else:
        u = state.velocities + (dt / m) * state.forces
        x = (state.positions + dt * u) * np.exp(dt * vl)
    moved = _with_radius(disks, log_radius)  # ValueError if the container shrank below the largest disk
    nlist = neighbors.update(state.nlist, x, scale=moved.container_radius, kernel=disks.kernel)  # the affine criterion
    forces, g, h = enthalpy_force(x, moved, nlist, pressure)
    if h > state.enthalpy + params.energy_rtol * abs(state.enthalpy):
        return replace(state, velocities=np.zeros_like(u), log_radius_velocity=0.0, dt=dt * params.f_dec,
                       alpha=params.alpha_start, n_positive=0, iteration=state.iteration + 1,
                       rejected=state.rejected + 1, nlist=nlist)
    power = float(np.vdot(forces, u)) + g * vl
    alpha, n_positive = state.alpha, state.n_positive
    if power > 0:
        # FIRE mixing in mass-weighted coordinates w = (sqrt(m) u, sqrt(M) vl), force (F/sqrt(m), G/sqrt(M)).
        w_norm = np.sqrt(m * float(np.vdot(u, u)) + big_m * vl * vl)
        g_norm = np.sqrt(float(np.vdot(forces, forces)) / m + g * g / big_m)
        if g_norm > 0:
            mix = alpha * w_norm / g_norm
            if disks.kernel.compiled:
                u = jit.mix(u, forces, 1.0 - alpha, mix / m)
            else:
                u = (1.0 - alpha) * u + (mix / m) * forces
            vl = (1.0 - alpha) * vl + mix * g / big_m
        n_positive += 1
        if n_positive > params.n_min:
            dt = min(dt * params.f_inc, params.dt_max)
            alpha *= params.f_alpha
    else:
        u = np.zeros_like(u)
        vl = 0.0
        dt *= params.f_dec
        alpha = params.alpha_start
        n_positive = 0
    return State(x, u, log_radius, vl, forces, g, h, nlist, dt, alpha, big_m, pressure, n_positive,
                 state.iteration + 1, state.rejected)


def converged(state: State, f_tol: float, pressure_tol: float, kernel: Kernel = NUMPY) -> bool:
    """``max_i |F_i| < f_tol`` and ``|G| / (2 pi Rc^2) < pressure_tol`` (``kernel``: the one to compute it with)."""
    return max_particle_force(state.forces, kernel) < f_tol and abs(state.pressure_residual()) < pressure_tol


def run(positions, disks: Disks, pressure: float, f_tol: float, pressure_tol: float,
        max_iterations: int = DEFAULT_MAX_ITERATIONS, *, state=None, callback=None, dt: float = 0.01,
        dt_max: float | None = None, skin: float = neighbors.DEFAULT_SKIN, tolerance=None,
        params: FireParameters | None = None) -> BarostatResult:
    """Minimise the enthalpy at ``pressure`` until both tolerances hold or ``max_iterations`` steps in total.

    ``state`` resumes a previous run (its own ``pressure`` counts; ``positions`` and ``pressure``
    are then ignored).  ``tolerance(state) -> (f_tol, pressure_tol)``, if given, replaces the two
    tolerances (checked every step).

    Examples
    --------
    >>> from oddgrowth.numerics.md import packing
    >>> radii = packing.radii_cycle(60)
    >>> pos, rc = packing.place_random(radii, 0.35, np.random.default_rng(0))
    >>> res = run(pos, Disks(radii, rc), pressure=0.5, f_tol=1e-5, pressure_tol=1e-4)
    >>> bool(res.converged), abs(res.pressure_residual) < 1e-4
    (True, True)
    """
    pressure = validate.positive("pressure", pressure)
    f_tol = check_f_tol(f_tol)
    pressure_tol = validate.positive("pressure_tol", pressure_tol)
    max_iterations = check_max_iterations(max_iterations)
    if params is None:
        params = FireParameters.from_steps(dt, dt_max)
    if state is None:
        state = init(positions, disks, pressure, params, skin)
    goal = (f_tol, pressure_tol) if tolerance is None else tolerance(state)
    while not converged(state, goal[0], goal[1], disks.kernel) and state.iteration < max_iterations:
        state = step(state, disks, params)
        if callback is not None:
            callback(state)
        if tolerance is not None:
            goal = tolerance(state)
    return BarostatResult(state, converged(state, *goal), state.iteration, max_particle_force(state.forces),
                          state.pressure_residual())
