"""The grid of a sweep: every combination of pressure, seed, growth field, its parameters and growth exponent.

Growth fields: ``growths`` names registered fields (``sphere``, ``gaussian``, ``inclusion``); each field's runs
are the combinations of its own parameters' lists (:data:`PARAMETER_LISTS`: ``amplitudes``, ``widths``,
``r_ins``, ``deltas``; the sphere's ``R`` by ``R_ratios``), a parameter without a list taking the field's default
(refused when it has none), so ``growths=("sphere", "gaussian"), amplitudes=(0.25, 1), widths=(15, 30)`` is two
spheres (amplitude 0.25 and the paper's) per R/r_out and four Gaussian bumps.  A list that no field of
``growths`` takes is refused.  Run names name the field: the paper's sphere keeps the names of every earlier
sweep (``N2000_P0.005_Rr6_a0.5_s1``), so its folders resume unchanged; a scaled sphere adds its amplitude
(``..._Rr6_A0.25_a0.5_s1``); another field is its name and parameters (``..._gaussian_A0.01_W15_a0.5_s1``,
``..._inclusion_rin2.7_D0.027_a0.5_s1``).

A :class:`SweepSpec` is validated once (errors name the field); its :meth:`SweepSpec.runs` are :class:`RunSpec`,
each of which knows its file name, its ensemble (*group*: every parameter but the seed), the jammed packing it can
share (:attr:`RunSpec.packing_key`) and the library's parameters of its simulation
(:meth:`RunSpec.simulation_parameters`, what the sweep's worker simulates). Every run of a spec is validated up
front by constructing those :class:`~oddgrowth.numerics.md.parameters.SimulationParameters`, so each limit simulate
has (the pressure the contact law resolves, the seeds it can record, ...) refuses a sweep before any work, naming
the sweep's field, with no limit restated here. The relaxer options of simulate (:data:`RELAXER_FIELDS`: ``relax``,
``drag``, ``dt``, ``gamma_n``, ``f_tol``, ``compression``) are part of the spec: a value given and different from
what simulate would use for the spec's engine (its declared defaults, the library's parameters) goes to every run's
simulation parameters and its name (``..._s1_damped_dt0.005``), so a folder made with other relaxer settings holds
other runs; not given (None), nothing changes: names, parameters and the spec's document are those of every earlier
sweep. The resources a sweep runs on (workers, MPI ranks) are not part of a run: see :func:`check_run_resources`.
"""

from __future__ import annotations

import itertools
import math
import os
import re
from collections.abc import Iterable
from dataclasses import MISSING, asdict, dataclass
from typing import Any

import numpy as np

from ...numerics.md.engines import ENGINES, engine_class

__all__ = ["ENGINES", "MAX_N", "MAX_RUNS", "MAX_VALUES", "MIN_N", "PARAMETER_LISTS", "PARAMETER_TOKENS",
           "RELAXER_FIELDS", "RELAXER_FLAGS", "SPEC_FIELDS", "RunSpec", "SweepSpec", "check_run_resources",
           "check_simulation", "simulate_defaults"]

#: At most this many values in each list of a sweep (pressures, seeds, R/r_out, growth exponents).
MAX_VALUES = 64
#: At most this many runs in one sweep (a sweep of this size at N = 2000 is about a day on 2 cores).
MAX_RUNS = 512
#: Smallest packing: below ~50 disks a radial profile has fewer bins than the fit has parameters.
MIN_N = 50
#: Largest packing: 4x the paper's N = 15000.
MAX_N = 60_000
# ENGINES: the MD engine registry (numerics/md/engines, defined there once); a spec's engine None passes no
# ``--engine`` (simulate's default).
#: Field of :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` -> the :class:`SweepSpec` field that
#: sets it, so that simulate's refusal of one run names the sweep's list (``pressures``, not ``pressure``).
SPEC_FIELDS = {"pressure": "pressures", "seed": "seeds", "R_ratio": "R_ratios", "growth_exponent": "growth_exponents",
               "N": "N", "engine": "engine", "mpi_ranks": "mpi_ranks", "growth": "growths", "R": "R_ratios",
               "amplitude": "amplitudes", "width": "widths", "r_in": "r_ins", "delta": "deltas",
               "relax": "relax", "drag": "drag", "dt": "dt", "gamma_n": "gamma_n", "f_tol": "f_tol",
               "compression": "compression"}
#: The relaxer options of simulate a sweep passes on (fields of both :class:`SweepSpec` and
#: :class:`~oddgrowth.numerics.md.parameters.SimulationParameters`), in the order of run names.
RELAXER_FIELDS = ("relax", "drag", "dt", "gamma_n", "f_tol", "compression")
#: relaxer field -> simulate's flag (for the command line's messages; the sweep passes the fields themselves)
RELAXER_FLAGS = {"relax": "--relax", "drag": "--drag", "dt": "--dt", "gamma_n": "--gamma-n", "f_tol": "--f-tol",
                 "compression": "--compression"}
#: relaxer field -> its token in run names (``_drag0``); the method names (``damped``, ``search``) stand alone.
RELAXER_TOKENS = {"relax": "", "drag": "drag", "dt": "dt", "gamma_n": "gn", "f_tol": "ftol", "compression": ""}
#: parameter of a growth field -> the :class:`SweepSpec` list of its values (the sphere's ``R``: ``R_ratios``).
#: A field with a new parameter adds its list here and in :class:`SweepSpec`.
PARAMETER_LISTS = {"amplitude": "amplitudes", "width": "widths", "r_in": "r_ins", "delta": "deltas"}
#: parameter -> its token in run names (``_A0.25``); a parameter not listed is named in full.
PARAMETER_TOKENS = {"amplitude": "A", "width": "W", "r_in": "rin", "delta": "D", "inner": "inner"}
#: The paper's field, whose runs are named and simulated as before growth fields existed.
PAPER_FIELD = "sphere"
#: The default ``R_ratios``: the paper's R/r_out = 450/75.
PAPER_R_RATIOS = (6.0,)


def _number_text(x: float) -> str:
    """Shortest text that reads back as ``x`` (``2``, ``0.005``, ``6``, ``0.25``)."""
    short = f"{x:g}"
    return short if float(short) == x else repr(float(x))


def _field_class(name: str):
    from ...theory.growth import FIELDS

    return FIELDS[name]


def _field_parameters(name: str) -> list:
    """The dataclass fields of the registered growth field ``name`` (not ``r_out``), in their order."""
    from dataclasses import fields

    return [f for f in fields(_field_class(name)) if f.name != "r_out"]


def simulate_defaults(engine: str | None) -> dict:
    """What simulate uses for each of :data:`RELAXER_FIELDS` when its flag is not given, on ``engine`` (None:
    simulate's default engine): the engine's declared ``default_relax`` and ``default_drag``
    (:class:`~oddgrowth.numerics.md.engines.Capabilities`), else the library's parameters' defaults.

    >>> simulate_defaults(None)["dt"], simulate_defaults("lammps")["relax"]
    (0.01, 'damped')
    """
    from dataclasses import fields

    from ...numerics.md.engines import DEFAULT_ENGINE
    from ...numerics.md.parameters import SimulationParameters

    library = {f.name: f.default for f in fields(SimulationParameters)}
    caps = engine_class(DEFAULT_ENGINE if engine is None else engine).capabilities
    return {**{name: library[name] for name in RELAXER_FIELDS}, "relax": caps.default_relax, "drag": caps.default_drag}


@dataclass(frozen=True)
class RunSpec:
    """One simulation of a sweep.  ``engine=None`` leaves simulate's default engine.

    ``growth``: the growth field's document as sorted ``(key, value)`` pairs without the sphere's ``R`` (empty:
    the paper's sphere); ``R_ratio``: ``R / r_out`` of a field with a sphere radius, None for another field.
    ``relaxer``: the relaxer options simulate gets that differ from its defaults, sorted ``(field, value)`` pairs
    of :data:`RELAXER_FIELDS` (empty: simulate's defaults, the run of every earlier sweep).
    """

    N: int
    pressure: float
    seed: int
    R_ratio: float | None
    growth_exponent: float
    engine: str | None = None
    growth: tuple = ()
    relaxer: tuple = ()

    @property
    def growth_document(self) -> dict | None:
        """``{"name": ..., parameters}`` of the run's field (without the sphere's ``R``), None: the paper's sphere."""
        return dict(self.growth) if self.growth else None

    @property
    def growth_name(self) -> str:
        return str(dict(self.growth).get("name", PAPER_FIELD))

    def _field_token(self) -> str:
        """``Rr6`` (the paper's sphere), ``Rr6_A0.25`` (scaled), ``gaussian_A0.01_W15``: the field in a name."""
        doc = dict(self.growth)
        name = doc.pop("name", PAPER_FIELD)
        parts = [f"Rr{_number_text(self.R_ratio)}"] if self.R_ratio is not None else [name]
        for f in _field_parameters(name):
            if f.name in doc and doc[f.name] != f.default:
                value = doc[f.name]
                text = _number_text(value) if isinstance(value, float) else str(value)
                parts.append(f"{PARAMETER_TOKENS.get(f.name, f.name)}{text}")
        return "_".join(parts)

    @property
    def name(self) -> str:
        """File stem naming every parameter, e.g. ``N2000_P0.005_Rr6_a0.5_s1``."""
        return f"{self.group_stem()}_s{self.seed}{self._tail()}"

    @property
    def group(self) -> str:
        """Name of the ensemble this run belongs to (every parameter but the seed)."""
        return f"{self.group_stem()}{self._tail()}"

    def group_stem(self) -> str:
        return f"N{self.N}_P{_number_text(self.pressure)}_{self._field_token()}_a{_number_text(self.growth_exponent)}"

    def _tail(self) -> str:
        """``_lammps`` (an engine given), ``_damped_drag0`` (relaxer options given): what is not simulate's default."""
        engine = f"_{self.engine}" if self.engine else ""
        relaxer = dict(self.relaxer)
        parts = [RELAXER_TOKENS[k] + (_number_text(relaxer[k]) if isinstance(relaxer[k], float) else str(relaxer[k]))
                 for k in RELAXER_FIELDS if k in relaxer]
        return engine + "".join(f"_{part}" for part in parts)

    @property
    def packing_key(self) -> tuple:
        """Runs with equal keys start from the same jammed packing (the relaxer jams it too)."""
        return (self.N, self.pressure, self.seed, self.engine, self.relaxer)

    def simulation_parameters(self, *, mpi_ranks: int = 1):
        """The :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` simulate builds for this run.

        The run's fields, and for an engine other than the default the set-up simulate gives it by default
        (its declared ``default_relax``, wall convention and ``default_drag``,
        :class:`~oddgrowth.numerics.md.engines.Capabilities`; LAMMPS: damped relaxation, the ``lammps`` wall
        convention, :data:`~oddgrowth.numerics.md.parameters.LAMMPS_DRAG`); every other field at simulate's
        default; the run's ``relaxer`` options over those.  Constructing them applies every check of the library's
        parameters: ``ValueError`` naming the parameter's field (``pressure=...``).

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
        from ...numerics.md.engines import DEFAULT_ENGINE
        from ...numerics.md.parameters import SimulationParameters

        engine = {}
        if self.engine not in (None, DEFAULT_ENGINE):
            caps = engine_class(self.engine).capabilities
            engine = {"engine": self.engine, "relax": caps.default_relax,
                      "wall_convention": caps.default_wall_convention, "drag": caps.default_drag}
        ratio = {} if self.R_ratio is None else {"R_ratio": self.R_ratio}
        return SimulationParameters(N=self.N, pressure=self.pressure, seed=self.seed, **ratio,
                                    growth_exponent=self.growth_exponent, mpi_ranks=mpi_ranks,
                                    growth=self.growth_document, **{**engine, **dict(self.relaxer)})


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
    """Every combination of ``pressures x seeds x growth fields x growth_exponents`` at one ``N`` and engine.

    The growth fields are those of ``growths``, each over the lists of its parameters (module docstring:
    ``R_ratios`` for the sphere's ``R``, ``amplitudes``, ``widths``, ``r_ins``, ``deltas``; an empty list: the
    field's default).  Validated once; errors name the field (``pressures: -1.0 must be finite and > 0``).

    Examples
    --------
    >>> spec = SweepSpec(pressures=(2, 0.005), seeds=(1, 2))
    >>> [run.name for run in spec.runs()][:2]
    ['N2000_P2_Rr6_a0.5_s1', 'N2000_P2_Rr6_a0.5_s2']
    >>> spec = SweepSpec(pressures=(2,), seeds=(1,), growths=("sphere", "gaussian"), amplitudes=(0.25, 1),
    ...                  widths=(15,))
    >>> [run.name for run in spec.runs()]
    ['N2000_P2_Rr6_A0.25_a0.5_s1', 'N2000_P2_Rr6_a0.5_s1', 'N2000_P2_gaussian_A0.25_W15_a0.5_s1',
     'N2000_P2_gaussian_A1_W15_a0.5_s1']
    >>> SweepSpec(pressures=(), seeds=(1,))
    Traceback (most recent call last):
    ...
    ValueError: pressures: the list is empty; give at least one value
    """

    pressures: tuple[float, ...]
    seeds: tuple[int, ...]
    R_ratios: tuple[float, ...] = PAPER_R_RATIOS
    growth_exponents: tuple[float, ...] = (0.5,)
    N: int = 2000
    engine: str | None = None
    growths: tuple[str, ...] = (PAPER_FIELD,)
    amplitudes: tuple[float, ...] = ()
    widths: tuple[float, ...] = ()
    r_ins: tuple[float, ...] = ()
    deltas: tuple[float, ...] = ()
    relax: str | None = None
    drag: float | None = None
    dt: float | None = None
    gamma_n: float | None = None
    f_tol: float | None = None
    compression: str | None = None

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "pressures", _float_list("pressures", self.pressures, lower=0.0))
        set_(self, "R_ratios", _float_list("R_ratios", self.R_ratios, lower=0.5))
        set_(self, "growth_exponents", _float_list("growth_exponents", self.growth_exponents, lower=0.0, upper=2.0))
        self._check_growths()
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
            raise ValueError(f"engine={self.engine!r} must be one of {', '.join(ENGINES)}")  # the registry's
        self._check_relaxer()
        n_runs = len(self.pressures) * len(self.seeds) * len(self.fields()) * len(self.growth_exponents)
        if n_runs > MAX_RUNS:
            raise ValueError(f"pressures x seeds x growth fields (R_ratios, amplitudes, ...) x growth_exponents = "
                             f"{n_runs} runs; at most {MAX_RUNS}")
        runs = self.runs()
        names = [r.name for r in runs]
        if len(set(names)) != len(names):
            raise ValueError("pressures, R_ratios, the growth parameters or growth_exponents: values too close to "
                             "tell apart in run names")
        for run in runs:
            check_simulation(run)

    def _check_relaxer(self) -> None:
        """The relaxer options as JSON values (numbers as floats); one equal to simulate's default for the engine
        becomes None (the same runs).  Their ranges are simulate's (:func:`check_simulation` of every run)."""
        defaults = simulate_defaults(self.engine)
        for name in RELAXER_FIELDS:
            value = getattr(self, name)
            if value is None:
                continue
            if isinstance(defaults[name], str):
                if not isinstance(value, str):
                    raise TypeError(f"{name}={value!r} must be a name (a string)")
            elif isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
                raise TypeError(f"{name}={value!r} is not a number")
            else:
                value = float(value)
            object.__setattr__(self, name, None if value == defaults[name] else value)

    def relaxer(self) -> tuple:
        """The relaxer options given (not None) as sorted ``(field, value)`` pairs: :attr:`RunSpec.relaxer`."""
        return tuple(sorted((name, getattr(self, name)) for name in RELAXER_FIELDS if getattr(self, name) is not None))

    def _check_growths(self) -> None:
        from ...theory.growth import FIELDS

        set_ = object.__setattr__
        if isinstance(self.growths, str) or not all(isinstance(g, str) for g in self.growths):
            raise TypeError(f"growths: {self.growths!r} must be a list of field names")
        set_(self, "growths", _checked_list("growths", list(self.growths)))
        for name in self.growths:
            if name not in FIELDS:
                raise ValueError(f"growths: {name!r} is not one of {', '.join(sorted(FIELDS))}")
        used = {f.name for name in self.growths for f in _field_parameters(name)}
        for parameter, spec_field in PARAMETER_LISTS.items():
            values = getattr(self, spec_field)
            if len(values) == 0:
                set_(self, spec_field, ())
                continue
            if parameter not in used:
                raise ValueError(f"{spec_field}: no field of growths ({', '.join(self.growths)}) has the parameter "
                                 f"{parameter}")
            # a parameter's own range is the field's check (a sweep's run is refused by simulate's rules)
            set_(self, spec_field, _float_list(spec_field, values, lower=-math.inf))
        if "R" not in used and tuple(self.R_ratios) != PAPER_R_RATIOS:
            raise ValueError(f"R_ratios: no field of growths ({', '.join(self.growths)}) has a sphere radius")
        for name in self.growths:
            for f in _field_parameters(name):
                if f.name == "R" or f.default is not MISSING or f.name not in PARAMETER_LISTS:
                    continue
                if not getattr(self, PARAMETER_LISTS[f.name]):
                    raise ValueError(f"{PARAMETER_LISTS[f.name]}: growths has {name!r}, which needs {f.name} values")

    def fields(self) -> list[tuple[float | None, tuple]]:
        """``(R_ratio, growth)`` of every growth field of the grid (:class:`RunSpec`'s), in the order of ``growths``,
        then of the lists; the paper's sphere is ``(R_ratio, ())``."""
        out = []
        for name in self.growths:
            axes: list[list[tuple[str, Any]]] = []
            ratios: list[float | None] = [None]
            for f in _field_parameters(name):
                if f.name == "R":
                    ratios = list(self.R_ratios)
                elif f.name in PARAMETER_LISTS and getattr(self, PARAMETER_LISTS[f.name]):
                    axes.append([(f.name, v) for v in getattr(self, PARAMETER_LISTS[f.name])])
            for ratio in ratios:
                for combination in itertools.product(*axes):
                    try:
                        doc = self._document(name, dict(combination))
                    except (ValueError, TypeError) as exc:  # the field's own check of a parameter: name its list
                        first = re.match(r"[A-Za-z_]\w*", str(exc))
                        where = SPEC_FIELDS.get(first.group(0), "growths") if first else "growths"
                        raise type(exc)(f"{where}: growth {name!r}: {exc}") from None
                    out.append((ratio, tuple(sorted(doc.items())) if doc else ()))
        return out

    @staticmethod
    def _document(name: str, params: dict) -> dict:
        """The field's document as :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` stores it
        (None for the paper's field), its values as the field keeps them."""
        from ...numerics.md.parameters import growth_document

        document, _R = growth_document({"name": name, **params})
        return document or {}

    def runs(self) -> list[RunSpec]:
        """The runs, ordered by pressure, growth field, growth exponent, seed (so groups are contiguous)."""
        relaxer = self.relaxer()
        return [RunSpec(self.N, p, s, q, a, self.engine, g, relaxer) for p in self.pressures for q, g in self.fields()
                for a in self.growth_exponents for s in self.seeds]

    def to_dict(self) -> dict:
        """The spec as JSON values; the growth lists only when they are not the defaults (the paper's sphere), and
        the relaxer options only when given, so that the document of a sphere sweep is that of every earlier one."""
        doc = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}
        if tuple(self.growths) == (PAPER_FIELD,):
            del doc["growths"]
        for spec_field in PARAMETER_LISTS.values():
            if not doc[spec_field]:
                del doc[spec_field]
        for name in RELAXER_FIELDS:
            if doc[name] is None:
                del doc[name]
        return doc



def check_simulation(run: RunSpec, *, mpi_ranks: int = 1) -> None:
    """Refuse ``run`` when simulate would: ``ValueError`` naming the :class:`SweepSpec` field and the run.

    The check is the library's own (:meth:`RunSpec.simulation_parameters`); its message is kept and
    prefixed by the sweep's field (:data:`SPEC_FIELDS`), e.g. ``pressures: run N200_P1e+05_Rr6_a0.5_s1:
    pressure=100000.0 must be <= 0.03 Kn = 60: ...``.
    """
    from ...numerics.md.parameters import check_growth

    try:
        params = run.simulation_parameters(mpi_ranks=mpi_ranks)
        if not params.growth_scale_free:  # simulate checks a field on its range of containers before the run
            check_growth(params)
    except (ValueError, TypeError) as exc:
        field = re.match(r"[A-Za-z_]\w*", str(exc))
        where = SPEC_FIELDS.get(field.group(0), "") if field else ""
        raise type(exc)(f"{where + ': ' if where else ''}run {run.name}: {exc}") from None


def _parallel_engines() -> str:
    """``engine='lammps'``: the registered engines that run on several MPI ranks, for the messages."""
    return " or ".join(f"engine={name!r}" for name, cls in ENGINES.items() if cls.capabilities.max_mpi_ranks > 1)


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
    from ...numerics.md import lammps_engine
    from ...numerics.md.engines import DEFAULT_ENGINE

    cores = cores or os.cpu_count() or 1
    if isinstance(workers, bool) or not isinstance(workers, (int, np.integer)) or not 1 <= workers <= cores:
        raise ValueError(f"workers={workers!r} must be an integer in [1, {cores}] (the cores of this machine)")
    if isinstance(mpi_ranks, bool) or not isinstance(mpi_ranks, (int, np.integer)):
        raise ValueError(f"mpi_ranks={mpi_ranks!r} must be an integer in [1, {lammps_engine.MAX_MPI_RANKS}]")
    mpi_ranks = lammps_engine.check_mpi_ranks(mpi_ranks)
    engines = set(engines)
    for engine in sorted(engines, key=str):  # None: simulate's default engine
        cls = engine_class(DEFAULT_ENGINE if engine is None else engine)
        if mpi_ranks > cls.capabilities.max_mpi_ranks:
            raise ValueError(f"mpi_ranks={mpi_ranks}: only {_parallel_engines()} runs on several MPI ranks "
                             f"(engine={engine!r})")
    for name in sorted(str(e) for e in engines if e is not None):  # each must be installed (else every run fails)
        cls = engine_class(name)
        if not cls.available():
            raise ValueError(f"engine={name!r}: {cls.missing_extra}")
    if workers * mpi_ranks > cores:
        raise ValueError(f"workers={workers} x mpi_ranks={mpi_ranks} = {workers * mpi_ranks} processes exceed the "
                         f"{cores} cores of this machine")
    return int(workers), mpi_ranks
