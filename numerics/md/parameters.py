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

__all__ = ["COMPRESSIONS", "DEFAULT_METHOD", "LAMMPS_DRAG", "MAX_N", "SimulationParameters"]

#: Largest number of disks: ~1 GiB of state and neighbour list in memory, and the placement and
#: first relaxations take hours on one machine beyond that (N = 15000 is the paper's size).
MAX_N = 2_000_000
#: pressure bound in units of Kn: P ~ Kn (overlap/diameter)^(3/2), so 0.03 Kn is an overlap of ~10 %
MAX_PRESSURE_OVER_KN = 0.03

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
        if isinstance(self.N, bool) or int(self.N) != self.N or not 2 <= self.N <= MAX_N:
            raise ValueError(f"N={self.N!r} must be an integer in [2, {MAX_N}]")
        object.__setattr__(self, "N", int(self.N))
        validate.positive("Kn", self.Kn)
        if self.pressure is not None:
            pressure = validate.positive("pressure", self.pressure)
            if pressure > MAX_PRESSURE_OVER_KN * self.Kn:
                raise ValueError(f"pressure={pressure!r} must be <= {MAX_PRESSURE_OVER_KN:g} Kn = "
                                 f"{MAX_PRESSURE_OVER_KN * self.Kn:g}: beyond it Hertz overlaps exceed about 10 % of "
                                 "a grain diameter (the paper uses 0.005 ... 2 at Kn = 2000)")
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed={self.seed!r} must be an integer >= 0")
        if self.R is not None:
            R = validate.positive("R", self.R)
            r_nom = packing.nominal_r_out(self.N)
            if not r_nom / 2 < R:
                raise ValueError(f"R={R!r} must be > r_out/2 (r_out ~ {r_nom:.4g} for N={self.N})")
        elif not validate.real_scalar("R_ratio", self.R_ratio) > 0.5:
            raise ValueError(f"R_ratio={self.R_ratio!r} must be > 0.5 (R > r_out/2)")
        relax.check_f_tol(self.f_tol)
        if self.relax not in relax.METHODS:
            raise ValueError(f"relax={self.relax!r} is not one of {list(relax.METHODS)}")
        validate.real_scalar("growth_exponent", self.growth_exponent)
        wall.check_wall_convention(self.wall_convention)
        validate.positive("Kn", self.Kn)
        validate.non_negative("gamma_n", self.gamma_n)
        validate.positive("mass", self.mass)
        validate.positive("dt", self.dt)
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
        values = tuple(float(v) for v in np.atleast_1d(self.radius_values))
        if not values or not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"radius_values={list(values)!r} must all be finite and > 0")
        object.__setattr__(self, "radius_values", values)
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
