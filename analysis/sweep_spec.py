"""The grid of a sweep: every combination of pressure, seed, R/r_out and growth exponent, and each run's name.

A :class:`SweepSpec` is validated once (errors name the field); its :meth:`SweepSpec.runs` are
:class:`RunSpec`, each of which knows its file name, its ensemble (*group*: every parameter but the
seed), the jammed packing it can share (:attr:`RunSpec.packing_key`), its ``oddgrowth simulate``
command line (:meth:`RunSpec.simulate_argv`) and the library's parameters of that simulation
(:meth:`RunSpec.simulation_parameters`).  Every run of a spec is validated up front by constructing
those :class:`~oddgrowth.numerics.md.parameters.SimulationParameters`, so each limit simulate has
(the pressure the contact law resolves, the seeds it can record, ...) refuses a sweep before any work,
naming the sweep's field, with no limit restated here.  The resources a sweep runs on (workers, MPI ranks) are
not part of a run: see :func:`check_run_resources`.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterable, Sequence
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["ENGINES", "MAX_N", "MAX_RUNS", "MAX_VALUES", "MIN_N", "SPEC_FIELDS", "RunSpec", "SweepSpec",
           "check_run_resources", "check_simulation"]

#: At most this many values in each list of a sweep (pressures, seeds, R/r_out, growth exponents).
MAX_VALUES = 64
#: At most this many runs in one sweep (a sweep of this size at N = 2000 is about a day on 2 cores).
MAX_RUNS = 512
#: Smallest packing: below ~50 disks a radial profile has fewer bins than the fit has parameters.
MIN_N = 50
#: Largest packing: 4x the paper's N = 15000.
MAX_N = 60_000
#: Engines ``oddgrowth simulate --engine`` knows; ``None`` passes no ``--engine`` (its default).
ENGINES = ("numpy", "lammps")
#: Field of :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` -> the :class:`SweepSpec` field that
#: sets it, so that simulate's refusal of one run names the sweep's list (``pressures``, not ``pressure``).
SPEC_FIELDS = {"pressure": "pressures", "seed": "seeds", "R_ratio": "R_ratios", "growth_exponent": "growth_exponents",
               "N": "N", "engine": "engine", "mpi_ranks": "mpi_ranks"}


def _number_text(x: float) -> str:
    """Shortest text that reads back as ``x`` (``2``, ``0.005``, ``6``, ``0.25``)."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a sweep.  ``engine=None`` leaves simulate's default engine."""

    N: int
    pressure: float
    seed: int
    R_ratio: float
    growth_exponent: float
    engine: str | None = None

    @property
    def name(self) -> str:
        """File stem naming every parameter, e.g. ``N2000_P0.005_Rr6_a0.5_s1``."""
        tail = f"_{self.engine}" if self.engine else ""
        return (f"N{self.N}_P{_number_text(self.pressure)}_Rr{_number_text(self.R_ratio)}"
                f"_a{_number_text(self.growth_exponent)}_s{self.seed}{tail}")

    @property
    def group(self) -> str:
        """Name of the ensemble this run belongs to (every parameter but the seed)."""
        tail = f"_{self.engine}" if self.engine else ""
        return (f"N{self.N}_P{_number_text(self.pressure)}_Rr{_number_text(self.R_ratio)}"
                f"_a{_number_text(self.growth_exponent)}{tail}")

    @property
    def packing_key(self) -> tuple:
        """Runs with equal keys start from the same jammed packing."""
        return (self.N, self.pressure, self.seed, self.engine)

    def simulate_argv(self, out: str, *, initial: str | None = None, mpi_ranks: int = 1,
                      options: Sequence[str] = ()) -> list[str]:
        """Arguments of ``oddgrowth simulate`` for this run (without the program).

        ``mpi_ranks`` goes to ``--np`` of the LAMMPS engine (always stated for it); other engines run
        on one process, so ``mpi_ranks != 1`` is a ``ValueError`` for them.

        Examples
        --------
        >>> run = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5, engine="lammps")
        >>> argv = run.simulate_argv("r.npz", mpi_ranks=2)
        >>> argv[argv.index("--engine") + 1], argv[argv.index("--np") + 1]
        ('lammps', '2')
        """
        argv = ["simulate", "--N", str(self.N), "--pressure", repr(float(self.pressure)), "--seed", str(self.seed),
                "--R-ratio", repr(float(self.R_ratio)), "--growth-exponent", repr(float(self.growth_exponent)),
                "--out", out, "--resume", "--progress-interval", "30"]
        if self.engine is not None:
            argv += ["--engine", self.engine]
        if self.engine == "lammps":
            argv += ["--np", str(mpi_ranks)]
        elif mpi_ranks != 1:
            raise ValueError(f"mpi_ranks={mpi_ranks!r}: only engine='lammps' runs on several MPI ranks "
                             f"(engine={self.engine!r})")
        if initial is not None:
            argv += ["--initial", initial]
        return argv + list(options)

    def simulation_parameters(self, *, mpi_ranks: int = 1):
        """The :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` simulate builds for this run.

        The run's fields, and for the LAMMPS engine the set-up simulate gives it by default (damped
        relaxation, the ``lammps`` wall convention, :data:`~oddgrowth.numerics.md.parameters.LAMMPS_DRAG`);
        every other field at simulate's default.  Constructing them applies every check of the
        library's parameters: ``ValueError`` naming the parameter's field (``pressure=...``).

        Examples
        --------
        >>> run = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.25)
        >>> p = run.simulation_parameters()
        >>> (p.N, p.pressure, p.seed, p.growth_exponent, p.engine)
        (200, 0.5, 1, 0.25, 'numpy')
        >>> RunSpec(N=200, pressure=1e5, seed=1, R_ratio=6.0, growth_exponent=0.5).simulation_parameters()
        Traceback (most recent call last):
        ...
        ValueError: pressure=100000.0 must be <= 0.03 Kn = 60: ...
        """
        from ..numerics.md.parameters import LAMMPS_DRAG, SimulationParameters

        engine = {} if self.engine in (None, "numpy") else {
            "engine": self.engine, "relax": "damped", "wall_convention": "lammps", "drag": LAMMPS_DRAG}
        return SimulationParameters(N=self.N, pressure=self.pressure, seed=self.seed, R_ratio=self.R_ratio,
                                    growth_exponent=self.growth_exponent, mpi_ranks=mpi_ranks, **engine)


def _float_list(name: str, values: Iterable, *, lower: float, lower_open: bool = True,
                upper: float = math.inf) -> tuple[float, ...]:
    out = []
    for v in values:
        if isinstance(v, bool) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{name}: {v!r} is not a number")
        x = float(v)
        ok = math.isfinite(x) and (x > lower if lower_open else x >= lower) and x <= upper
        if not ok:
            bound = f"> {lower:g}" if lower_open else f">= {lower:g}"
            if math.isfinite(upper):
                bound += f" and <= {upper:g}"
            raise ValueError(f"{name}: {v!r} must be finite and {bound}")
        out.append(x)
    return _checked_list(name, out)


def _checked_list(name: str, values: list) -> tuple:
    if not values:
        raise ValueError(f"{name}: the list is empty; give at least one value")
    if len(values) > MAX_VALUES:
        raise ValueError(f"{name}: {len(values)} values; at most {MAX_VALUES}")
    if len(set(values)) != len(values):
        raise ValueError(f"{name}: {values!r} has repeated values")
    return tuple(values)


@dataclass(frozen=True)
class SweepSpec:
    """Every combination of ``pressures x seeds x R_ratios x growth_exponents`` at one ``N`` and engine.

    Validated once; errors name the field (``pressures: -1.0 must be finite and > 0``).

    Examples
    --------
    >>> spec = SweepSpec(pressures=(2, 0.005), seeds=(1, 2))
    >>> [run.name for run in spec.runs()][:2]
    ['N2000_P2_Rr6_a0.5_s1', 'N2000_P2_Rr6_a0.5_s2']
    >>> SweepSpec(pressures=(), seeds=(1,))
    Traceback (most recent call last):
    ...
    ValueError: pressures: the list is empty; give at least one value
    """

    pressures: tuple[float, ...]
    seeds: tuple[int, ...]
    R_ratios: tuple[float, ...] = (6.0,)
    growth_exponents: tuple[float, ...] = (0.5,)
    N: int = 2000
    engine: str | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "pressures", _float_list("pressures", self.pressures, lower=0.0))
        set_(self, "R_ratios", _float_list("R_ratios", self.R_ratios, lower=0.5))
        set_(self, "growth_exponents", _float_list("growth_exponents", self.growth_exponents, lower=0.0, upper=2.0))
        seeds = []
        for s in self.seeds:
            if isinstance(s, bool) or not isinstance(s, (int, np.integer)) or s < 0:
                raise ValueError(f"seeds: {s!r} must be an integer >= 0")
            seeds.append(int(s))
        set_(self, "seeds", _checked_list("seeds", seeds))
        if isinstance(self.N, bool) or not isinstance(self.N, (int, np.integer)) or not MIN_N <= self.N <= MAX_N:
            raise ValueError(f"N={self.N!r} must be an integer in [{MIN_N}, {MAX_N}]")
        set_(self, "N", int(self.N))
        if self.engine is not None and self.engine not in ENGINES:
            raise ValueError(f"engine={self.engine!r} must be one of {', '.join(ENGINES)}")
        n_runs = len(self.pressures) * len(self.seeds) * len(self.R_ratios) * len(self.growth_exponents)
        if n_runs > MAX_RUNS:
            raise ValueError(f"pressures x seeds x R_ratios x growth_exponents = {n_runs} runs; at most {MAX_RUNS}")
        runs = self.runs()
        names = [r.name for r in runs]
        if len(set(names)) != len(names):
            raise ValueError("pressures, R_ratios or growth_exponents: values too close to tell apart in run names")
        for run in runs:
            check_simulation(run)

    def runs(self) -> list[RunSpec]:
        """The runs, ordered by pressure, R/r_out, growth exponent, seed (so groups are contiguous)."""
        return [RunSpec(self.N, p, s, q, a, self.engine) for p in self.pressures for q in self.R_ratios
                for a in self.growth_exponents for s in self.seeds]

    def to_dict(self) -> dict:
        return {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}



def check_simulation(run: RunSpec, *, mpi_ranks: int = 1) -> None:
    """Refuse ``run`` when simulate would: ``ValueError`` naming the :class:`SweepSpec` field and the run.

    The check is the library's own (:meth:`RunSpec.simulation_parameters`); its message is kept and
    prefixed by the sweep's field (:data:`SPEC_FIELDS`), e.g. ``pressures: run N200_P1e+05_Rr6_a0.5_s1:
    pressure=100000.0 must be <= 0.03 Kn = 60: ...``.
    """
    try:
        run.simulation_parameters(mpi_ranks=mpi_ranks)
    except (ValueError, TypeError) as exc:
        field = re.match(r"[A-Za-z_]\w*", str(exc))
        where = SPEC_FIELDS.get(field.group(0), "") if field else ""
        raise type(exc)(f"{where + ': ' if where else ''}run {run.name}: {exc}") from None


def check_run_resources(engines: Iterable[str | None], *, workers: int, mpi_ranks: int = 1,
                        cores: int | None = None) -> tuple[int, int]:
    """``(workers, mpi_ranks)`` checked for runs of ``engines``; errors name the field.

    ``workers`` simulations at a time, each on ``mpi_ranks`` MPI ranks (the LAMMPS engine only; the
    bounds are simulate's, :func:`~oddgrowth.numerics.md.lammps_engine.check_mpi_ranks`): together
    at most ``workers x mpi_ranks`` busy processes, which must not exceed ``cores`` (default
    ``os.cpu_count()``), since oversubscribed MPI ranks spin against each other.  The LAMMPS engine
    must be installed (else every run would fail the same way).

    Examples
    --------
    >>> check_run_resources(["lammps"], workers=1, mpi_ranks=2, cores=4)
    (1, 2)
    >>> check_run_resources([None], workers=1, mpi_ranks=2, cores=4)
    Traceback (most recent call last):
    ...
    ValueError: mpi_ranks=2: only engine='lammps' runs on several MPI ranks (engine=None)
    """
    from ..numerics.md import lammps_engine

    cores = cores or os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or not 1 <= workers <= cores:
        raise ValueError(f"workers={workers!r} must be an integer in [1, {cores}] (the cores of this machine)")
    if isinstance(mpi_ranks, bool) or not isinstance(mpi_ranks, (int, np.integer)):
        raise ValueError(f"mpi_ranks={mpi_ranks!r} must be an integer in [1, {lammps_engine.MAX_MPI_RANKS}]")
    mpi_ranks = lammps_engine.check_mpi_ranks(mpi_ranks)
    engines = set(engines)
    for engine in sorted(engines, key=str):
        if mpi_ranks != 1 and engine != "lammps":
            raise ValueError(f"mpi_ranks={mpi_ranks}: only engine='lammps' runs on several MPI ranks "
                             f"(engine={engine!r})")
    if "lammps" in engines and not lammps_engine.available():
        raise ValueError(f"engine='lammps': {lammps_engine.MISSING_EXTRA}")
    if workers * mpi_ranks > cores:
        raise ValueError(f"workers={workers} x mpi_ranks={mpi_ranks} = {workers * mpi_ranks} processes exceed the "
                         f"{cores} cores of this machine")
    return int(workers), mpi_ranks
