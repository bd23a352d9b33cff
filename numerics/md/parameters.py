"""The parameters of one simulation run (paper App. D), validated once.

Errors name the fields (``N``, ``pressure``, ``max_iterations``...), never
command-line flags; :mod:`oddgrowth.cli.simulate` maps them to flags.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from ...theory import validate
from . import fire, growth, hertz, lammps_engine, neighbors, packing, relax, wall

__all__ = ["COMPRESSIONS", "DEFAULT_METHOD", "LAMMPS_DRAG", "LOOSEST_JAMMED_PACKING_FRACTION", "MAX_GROWTH_FACTOR",
           "MAX_N", "MAX_SEED", "MIN_CONTACT_FORCE_OVER_F_TOL", "MIN_N", "SimulationParameters", "check_growth",
           "lowest_pressure"]

#: Smallest number of disks: two disks on a diameter of their container are a jammed packing, and every
#: N >= 2 runs the whole protocol (tests/test_md_protocol.py).
MIN_N = 2
#: Largest number of disks: ~1 GiB of state and neighbour list in memory, and the placement and
#: first relaxations take hours on one machine beyond that (N = 15000 is the paper's size).
MAX_N = 2_000_000
#: pressure bound in units of Kn: P ~ Kn (overlap/diameter)^(3/2), so 0.03 Kn is an overlap of ~10 %
MAX_PRESSURE_OVER_KN = 0.03
#: Lowest pressure: the estimated mean contact force there (:func:`.fire.mean_contact_force_estimate`, about
#: 1.07 P for the paper's radii) must be at least this multiple of ``f_tol``.  A packing relaxed to
#: ``max_i |F_i| < f_tol`` has each contact force determined to about ``f_tol``, so its contact-virial pressure to
#: about ``f_tol / <f>`` relative: 100 resolves it to 1 % (the default ``pressure_rtol``).  The paper's lowest
#: pressure, 0.005, is 5,400 ``f_tol`` at the default 1e-6; the bound there is P >= 9.3e-5.  Measured (N = 100,
#: seeds 1 and 2, default f_tol): the barostat converges in 9,000 iterations at P = 0.005, 110,000 at 1e-6 and
#: not in 200,000 at 1e-7 (mean force 0.1 f_tol); at 1e-12 it sits at P = 0 for its 2e6 iterations.
MIN_CONTACT_FORCE_OVER_F_TOL = 100.0
#: Largest seed: the output NPZ stores it as int64 (``np.int64(2**63)`` overflows when the file is written).
MAX_SEED = 2**63 - 1
#: Growth factors ``phi(r)^a`` must lie within ``[1/2, 2]`` everywhere in the container: the paper's growth
#: changes radii by 0.35 % (R/r_out = 6, a = 1/2), and a radius grown or shrunk twofold is beyond any response
#: (grown disks overlap their neighbours by more than their radius; a shrunk packing comes apart).  At
#: R/r_out = 6 this allows |a| <= 99; at a = 1/2, R/r_out >= 0.58 (phi(0) = 4/c^2 <= 4).
MAX_GROWTH_FACTOR = 2.0
#: The loosest jammed packing of disks in a circle: two equal disks on a diameter fill half of it (more disks
#: fill more: 0.70 at N = 4, 0.84 at N >= 2000).  ``sqrt(sum R_i^2 / 0.5)`` bounds the container radius the
#: compression can end in, for the check of ``R`` before the run (:func:`check_growth`).
LOOSEST_JAMMED_PACKING_FRACTION = 0.5

#: Default relaxation method: the fastest to a converged growth response in BENCHMARKS.md.
DEFAULT_METHOD = "newton"
#: Compression protocols (:mod:`.protocol`): ``barostat`` (default) compresses the placement to the target
#: pressure in one enthalpy minimisation (:mod:`.barostat`); ``search`` is the root search on the packing
#: fraction of :mod:`.packing` (quench to ``first_packing_fraction``, then the jamming law).
COMPRESSIONS = ("barostat", "search")
#: ``drag`` of ``oddgrowth simulate --engine lammps`` when ``--drag`` is not given (the numpy engine's default
#: is 0).  LAMMPS's stop test bounds every disk's speed as well as its force (:mod:`.lammps_engine`); without
#: drag the rattlers and the weakly damped vibrations of a jammed packing keep moving after its forces are
#: below ``f_tol`` (tests/test_md_lammps.py), so a default run would end at the step limit.  The drag changes
#: the way to mechanical equilibrium and with it the packing a relaxation ends in (BENCHMARKS.md,
#: bench_relax_dynamics: the growth response and its fit with drag 0 and 0.3).
LAMMPS_DRAG = 0.3


@dataclass(frozen=True)
class SimulationParameters:
    """Everything that determines a run (validated once).

    ``R`` (sphere radius of the growth field) wins over ``R_ratio`` (``R / r_out``
    with ``r_out`` the container radius at growth; paper 450/75 = 6).
    ``max_iterations`` is per relaxation (None: the method's default).
    ``dt`` is the damped dynamics' step and FIRE's first step; ``fire_dt_max`` FIRE's largest step (None:
    from the target pressure, :meth:`fire_parameters`).
    ``compression``: ``"barostat"`` (default) or ``"search"`` (:data:`COMPRESSIONS`).
    ``first_packing_fraction``: the search's first evaluation quenches the placement straight
    to it (None: steps of ``bracket_step`` from the placement; see :mod:`.packing`).
    ``engine`` runs the relaxations in numpy (default) or in LAMMPS on ``mpi_ranks``
    MPI ranks (:mod:`.lammps_engine`; it needs ``relax="damped"`` and
    ``wall_convention="lammps"``, the set-up it computes).

    Examples
    --------
    >>> p = SimulationParameters(N=100, pressure=0.5)
    >>> p.relax, p.R_ratio, SimulationParameters.from_json(p.to_json()) == p
    ('newton', 6.0, True)
    >>> SimulationParameters(N=1, pressure=0.5)
    Traceback (most recent call last):
    ...
    ValueError: N=1 must be an integer in [2, 2000000]
    >>> SimulationParameters(N=100, pressure=1e-12)
    Traceback (most recent call last):
    ...
    ValueError: pressure=1e-12 is below what f_tol=1e-06 can resolve: ...
    """

    N: int
    pressure: float | None
    seed: int = 0
    R: float | None = None
    R_ratio: float = 6.0
    f_tol: float = relax.DEFAULT_F_TOL
    relax: str = DEFAULT_METHOD
    growth_exponent: float = growth.DEFAULT_GROWTH_EXPONENT
    wall_convention: str = "concave"
    Kn: float = hertz.KN_PAPER
    gamma_n: float = hertz.GAMMA_N_PAPER
    mass: float = 1.0
    dt: float = 0.01
    fire_dt_max: float | None = None
    drag: float = 0.0
    skin: float = neighbors.DEFAULT_SKIN
    pressure_rtol: float = 1e-2
    initial_packing_fraction: float = packing.DEFAULT_INITIAL_PACKING_FRACTION
    bracket_step: float = 0.02
    first_packing_fraction: float | None = packing.DEFAULT_FIRST_PACKING_FRACTION
    max_iterations: int | None = None
    max_compression_steps: int = 200
    radius_values: tuple = packing.PAPER_RADII
    engine: str = "numpy"
    mpi_ranks: int = 1
    compression: str = "barostat"

    def __post_init__(self):
        if isinstance(self.N, bool) or int(self.N) != self.N or not MIN_N <= self.N <= MAX_N:
            raise ValueError(f"N={self.N!r} must be an integer in [{MIN_N}, {MAX_N}]")
        object.__setattr__(self, "N", int(self.N))
        validate.positive("Kn", self.Kn)
        relax.check_f_tol(self.f_tol)
        values = tuple(float(v) for v in np.atleast_1d(self.radius_values))
        if not values or not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"radius_values={list(values)!r} must all be finite and > 0")
        object.__setattr__(self, "radius_values", values)
        if self.pressure is not None:
            pressure = validate.positive("pressure", self.pressure)
            if pressure > MAX_PRESSURE_OVER_KN * self.Kn:
                raise ValueError(f"pressure={pressure!r} must be <= {MAX_PRESSURE_OVER_KN:g} Kn = "
                                 f"{MAX_PRESSURE_OVER_KN * self.Kn:g}: beyond it Hertz overlaps exceed about 10 % of "
                                 "a grain diameter (the paper uses 0.005 ... 2 at Kn = 2000)")
            lowest = lowest_pressure(self.f_tol, values)
            if pressure < lowest:
                force = fire.mean_contact_force_estimate(pressure, values)
                raise ValueError(f"pressure={pressure!r} is below what f_tol={self.f_tol:g} can resolve: its mean "
                                 f"contact force, about {force:.3g} (2 pi <R^2> P / (z phi <R>), z = "
                                 f"{fire.JAMMED_CONTACTS}, phi = {fire.JAMMED_PACKING_FRACTION}), must be at least "
                                 f"{MIN_CONTACT_FORCE_OVER_F_TOL:g} f_tol, i.e. pressure >= {lowest:.3g}; for a lower "
                                 f"pressure lower f_tol: f_tol={force / MIN_CONTACT_FORCE_OVER_F_TOL:.3g} or less "
                                 "resolves this one")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or not 0 <= self.seed <= MAX_SEED:
            raise ValueError(f"seed={self.seed!r} must be an integer in [0, 2**63 - 1 = {MAX_SEED}] "
                             "(the output stores it as a 64-bit integer)")
        object.__setattr__(self, "seed", int(self.seed))
        validate.real_scalar("growth_exponent", self.growth_exponent)
        if self.R is not None:
            R = validate.positive("R", self.R)
            r_nom = packing.nominal_r_out(self.N)
            if not r_nom / 2 < R:
                raise ValueError(f"R={R!r} must be > r_out/2 (r_out ~ {r_nom:.4g} for N={self.N})")
        elif not validate.real_scalar("R_ratio", self.R_ratio) > 0.5:
            raise ValueError(f"R_ratio={self.R_ratio!r} must be > 0.5 (R > r_out/2)")
        else:  # the growth factors follow from R/r_out alone (with R they depend on r_out: check_growth, before a run)
            check_growth(self)
        if self.relax not in relax.METHODS:
            raise ValueError(f"relax={self.relax!r} is not one of {list(relax.METHODS)}")
        wall.check_wall_convention(self.wall_convention)
        validate.positive("Kn", self.Kn)
        validate.non_negative("gamma_n", self.gamma_n)
        validate.positive("mass", self.mass)
        validate.positive("dt", self.dt)
        if self.relax == "damped" and self.pressure is not None:
            # FIRE takes min(dt, its largest step), but damped dynamics runs at dt itself: at most FIRE's largest
            # step, 0.6 of 2/omega_max (measured at P = 0.5, N = 30: dt = 0.63 of 2/omega_max converges, 0.87 does
            # not in 50,000 steps, 0.95 diverges; the default 0.01 is 0.35 of it at the largest pressure, 60)
            limit = fire.dt_max_for_pressure(self.pressure, values, self.Kn, self.mass)
            if self.dt > limit:
                raise ValueError(f"dt={self.dt!r} is above the stable step of damped dynamics at pressure="
                                 f"{self.pressure!r}: at most {limit:.3g}, {fire.DT_MAX_FRACTION:g} of 2/omega_max of "
                                 "the stiffest contact mode (larger steps diverge or do not converge); the default "
                                 "is 0.01")
        if self.fire_dt_max is not None:
            validate.positive("fire_dt_max", self.fire_dt_max)
        validate.non_negative("drag", self.drag)
        validate.positive("skin", self.skin)
        validate.open_interval("pressure_rtol", self.pressure_rtol, 0.0, 1.0)
        validate.open_interval("initial_packing_fraction", self.initial_packing_fraction, 0.0, 0.6)
        validate.open_interval("bracket_step", self.bracket_step, 0.0, 0.5)
        if self.first_packing_fraction is not None:
            validate.open_interval("first_packing_fraction", self.first_packing_fraction, 0.0, 1.0)
        if self.max_iterations is not None:
            relax.check_max_iterations(self.max_iterations)
        if self.compression not in COMPRESSIONS:
            raise ValueError(f"compression={self.compression!r} is not one of {list(COMPRESSIONS)}")
        if self.engine not in lammps_engine.ENGINES:
            raise ValueError(f"engine={self.engine!r} is not one of {list(lammps_engine.ENGINES)}")
        object.__setattr__(self, "mpi_ranks", lammps_engine.check_mpi_ranks(self.mpi_ranks))
        if self.engine == "numpy" and self.mpi_ranks != 1:
            raise ValueError(f"mpi_ranks={self.mpi_ranks!r}: only engine='lammps' runs on several MPI ranks")
        if self.engine == "lammps" and self.relax != "damped":
            raise ValueError(f"relax={self.relax!r}: the LAMMPS engine relaxes by damped dynamics; "
                             "set relax='damped'")
        if self.engine == "lammps" and self.wall_convention != "lammps":
            raise ValueError(f"wall_convention={self.wall_convention!r}: the LAMMPS engine computes the wall "
                             "with the 'lammps' convention; set wall_convention='lammps'")

    def fire_parameters(self) -> fire.FireParameters:
        """FIRE's constants for this run: first step ``dt``, largest step ``fire_dt_max``.

        ``fire_dt_max`` None: :func:`.fire.dt_max_for_pressure` at the target pressure (10 ``dt`` without one).

        Examples
        --------
        >>> round(SimulationParameters(N=100, pressure=2.0).fire_parameters().dt_max, 4)
        0.03
        >>> SimulationParameters(N=100, pressure=2.0, fire_dt_max=0.1).fire_parameters().dt_max
        0.1
        """
        dt_max = self.fire_dt_max
        if dt_max is None and self.pressure is not None:
            dt_max = fire.dt_max_for_pressure(self.pressure, self.radius_values, self.Kn, self.mass)
        return fire.FireParameters.from_steps(self.dt, dt_max)

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> SimulationParameters:
        data = json.loads(text)
        data["radius_values"] = tuple(data["radius_values"])
        return cls(**{f.name: data[f.name] for f in fields(cls) if f.name in data})

    def resume_key(self) -> dict:
        """The parameters a checkpoint must share with a resumed run (not the iteration limit or MPI ranks)."""
        d = asdict(self)
        d.pop("max_iterations")
        d.pop("mpi_ranks")
        return d


def lowest_pressure(f_tol: float, radius_values=packing.PAPER_RADII) -> float:
    """The lowest target pressure that ``f_tol`` resolves (:data:`MIN_CONTACT_FORCE_OVER_F_TOL`).

    Examples
    --------
    >>> f"{lowest_pressure(1e-6):.3g}"  # the paper's radii, the default f_tol
    '9.34e-05'
    """
    per_pressure = fire.mean_contact_force_estimate(1.0, radius_values)  # the estimate is linear in P
    return MIN_CONTACT_FORCE_OVER_F_TOL * f_tol / per_pressure


def check_growth(params: SimulationParameters, radii=None, r_out: float | None = None) -> None:
    """Refuse, before the run, a growth that cannot be done: ``R <= r_out/2``, or factors past MAX_GROWTH_FACTOR.

    ``phi(r) = 4 c^2 / (c^2 + (r/R)^2)^2`` runs from ``4/c^2`` at the centre to ``c^2/4`` at the wall, so the
    factors ``phi^a`` of every disk lie within ``(4/c^2)^(+-|a|)``, ``c^2 = 4 - (r_out/R)^2``.  With
    ``params.R_ratio`` that depends on the ratio alone.  With ``params.R`` it depends on the container radius
    ``r_out`` the disks grow in: ``r_out`` when given (an initial packing grown as is), else the largest the
    compression of ``radii`` can end in, ``sqrt(sum R_i^2 / LOOSEST_JAMMED_PACKING_FRACTION)`` (``radii`` None:
    the run's radius cycle); the larger ``r_out``, the stronger the growth, so the check covers every container up
    to it.  ``ValueError`` naming ``R`` or ``growth_exponent``.

    Examples
    --------
    >>> check_growth(SimulationParameters(N=15000, pressure=0.005, R=450.0))
    >>> check_growth(SimulationParameters(N=15000, pressure=0.005, R=40.0))
    Traceback (most recent call last):
    ...
    ValueError: R=40.0 must be > r_out/2 = 48.61 for the largest container the compression can end in ...
    """
    a = float(params.growth_exponent)
    if params.R is None:
        ratio = 1.0 / float(params.R_ratio)  # r_out / R
        source = f"R_ratio={params.R_ratio!r}"
    else:
        if r_out is None:
            radii = packing.radii_cycle(params.N, params.radius_values) if radii is None else np.asarray(radii)
            r_out = float(np.sqrt(np.sum(np.square(radii)) / LOOSEST_JAMMED_PACKING_FRACTION))
            bound = (f"the largest container the compression can end in (r_out = {r_out:.4g} = sqrt(sum R_i^2 / "
                     f"{LOOSEST_JAMMED_PACKING_FRACTION:g}), the loosest jammed packing)")
        else:
            bound = f"the container (r_out = {r_out:.4g})"
        ratio = r_out / float(params.R)
        source = f"R={params.R!r} and {bound}"
        if not ratio < 2.0:
            raise ValueError(f"R={params.R!r} must be > r_out/2 = {r_out / 2:.4g} for {bound}")
    c2 = (2.0 - ratio) * (2.0 + ratio)
    log_factor = abs(a) * math.log(4.0 / c2)
    if log_factor > math.log(MAX_GROWTH_FACTOR):
        def power(log: float) -> str:  # exp(log), also beyond float64
            if abs(log) < 700:
                return f"{math.exp(log):.3g}"
            exponent = log / math.log(10.0)
            return f"1e{exponent:+.0f}" if abs(exponent) < 1e15 else f"10^({exponent:.3g})"

        raise ValueError(f"growth_exponent={a!r} with {source}: the growth factors phi^a span "
                         f"[{power(-log_factor)}, {power(log_factor)}]; they must lie within "
                         f"[1/{MAX_GROWTH_FACTOR:g}, {MAX_GROWTH_FACTOR:g}] (no radius more than doubled or halved; "
                         f"phi(0) = 4/c^2 = {4.0 / c2:.4g})")
