"""The parameters of one simulation run (paper App. D), validated once.

Errors name the fields (``N``, ``pressure``, ``max_iterations``...), never
command-line flags; :mod:`oddgrowth.cli.simulate` maps them to flags.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import MISSING, asdict, dataclass, fields
from typing import Any

import numpy as np

from ...theory import validate
from ...theory.growth import FIELDS, GrowthField, Sphere, field_from_dict
from . import fire, growth, hertz, lammps_engine, neighbors, packing, relax, wall
from .engines import DEFAULT_ENGINE, NumpyEngine, engine_class
from .engines.lammps import DEFAULT_DRAG as _LAMMPS_DEFAULT_DRAG

__all__ = ["COMPRESSIONS", "DEFAULT_METHOD", "LAMMPS_DRAG", "LOOSEST_JAMMED_PACKING_FRACTION", "MAX_GROWTH_FACTOR",
           "MAX_N", "MAX_SEED", "MIN_CONTACT_FORCE_OVER_F_TOL", "MIN_N", "SimulationParameters", "check_factors",
           "check_growth", "growth_document", "label", "lowest_pressure"]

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
#: The densest a compressed packing can be: the disks' areas (overlaps counted twice) fill the container at most
#: once.  At the largest allowed pressure (``MAX_PRESSURE_OVER_KN``, overlaps of ~10 % of a diameter) a jammed
#: packing fills ~0.9 of it; ``sqrt(sum R_i^2 / 1)`` bounds the container from below for the checks of a field
#: that depends on the container radius (:func:`check_growth`).
DENSEST_PACKING_FRACTION = 1.0
#: Container radii at which :func:`check_growth` checks a field whose factors depend on the container (all but
#: the sphere given by ``R_ratio``), geometrically spaced over the range the compression can end in (a factor
#: sqrt(2) = sqrt(1 / 0.5)): the factors change smoothly with ``r_out`` (through the sphere's ``c``, the
#: Gaussian's ``g0``), 33 points resolve that to a fraction of a per cent; the grow step checks the factors
#: of the actual disks exactly (:func:`check_factors`).
CONTAINER_SAMPLES = 33
#: Radii ``r`` in ``[0, r_out]`` at which :func:`check_growth` evaluates a field's ``phi`` (its ends included:
#: the extremes of the sphere, the Gaussian and the inclusion lie there); a field with a feature narrower than
#: ``r_out / 1024`` may pass this check and is then refused by :func:`check_factors` at the grow step.
DISK_SAMPLES = 1025

#: Default relaxation method: the numpy engine's (the fastest to a converged growth response in BENCHMARKS.md).
DEFAULT_METHOD = NumpyEngine.capabilities.default_relax
#: Compression protocols (:mod:`.protocol`): ``barostat`` (default) compresses the placement to the target
#: pressure in one enthalpy minimisation (:mod:`.barostat`); ``search`` is the root search on the packing
#: fraction of :mod:`.packing` (quench to ``first_packing_fraction``, then the jamming law).
COMPRESSIONS = ("barostat", "search")
#: ``drag`` of ``oddgrowth simulate --engine lammps`` when ``--drag`` is not given: the LAMMPS engine's declared
#: default (:data:`.engines.lammps.DEFAULT_DRAG` says why 0.3; the numpy engine's is 0).
LAMMPS_DRAG = _LAMMPS_DEFAULT_DRAG


@dataclass(frozen=True)
class SimulationParameters:
    """Everything that determines a run (validated once).

    ``growth``: the growth field (a :class:`~oddgrowth.theory.growth.GrowthField` without ``r_out``, or its
    document ``{"name": ..., parameters}``; stored as the document, without the sphere's ``R``, which goes to
    ``R``).  None (the
    default): the paper's flattened sphere, ``Sphere(R)`` at amplitude 1, the field of every earlier run; a
    sphere at amplitude 1 given explicitly is stored as None, so that its runs, checkpoints and
    ``parameters_json`` are those of the default.  The MD places the field on the container radius at growth.
    ``R`` (sphere radius of the growth field) wins over ``R_ratio`` (``R / r_out``
    with ``r_out`` the container radius at growth; paper 450/75 = 6): they give the ``R`` of every field that
    has one (the sphere, scaled or not).  For a field without ``R`` (the Gaussian bump, the inclusion) ``R``
    must be None and ``R_ratio`` means nothing (kept at its value, recorded as NaN in the output).
    ``max_iterations`` is per relaxation (None: the method's default).
    ``dt`` is the damped dynamics' step and FIRE's first step; ``fire_dt_max`` FIRE's largest step (None:
    from the target pressure, :meth:`fire_parameters`).
    ``compression``: ``"barostat"`` (default) or ``"search"`` (:data:`COMPRESSIONS`), the protocol's own
    compression; an engine that compresses by itself (:meth:`.engines.Engine.compress`: LAMMPS, by the search)
    does not read it.
    ``first_packing_fraction``: the search's first evaluation quenches the placement straight
    to it (None: steps of ``bracket_step`` from the placement; see :mod:`.packing`).
    ``engine`` runs the relaxations: a name of the registry :data:`.engines.ENGINES`, ``"numpy"`` (default)
    or ``"lammps"`` on ``mpi_ranks`` MPI ranks (:mod:`.lammps_engine`); ``relax``, ``wall_convention`` and
    ``mpi_ranks`` must be among what the engine declares (:class:`.engines.Capabilities`; LAMMPS:
    ``relax="damped"``, ``wall_convention="lammps"``).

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
    >>> from oddgrowth.theory.growth import GaussianBump
    >>> g = SimulationParameters(N=100, pressure=0.5, growth=GaussianBump(0.01, 3.0))
    >>> g.growth, g.growth_field(7.5).describe()
    ({'name': 'gaussian', 'amplitude': 0.01, 'width': 3.0}, 'gaussian(amplitude=0.01, width=3)')
    >>> SimulationParameters(N=100, pressure=0.5, growth={"name": "sphere", "amplitude": 1.0}).growth is None
    True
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
    engine: str = DEFAULT_ENGINE
    mpi_ranks: int = 1
    compression: str = "barostat"
    growth: Any = None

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
        document, R = growth_document(self.growth, self.R)
        object.__setattr__(self, "growth", document)
        object.__setattr__(self, "R", R)
        if document is not None and "R" not in _parameter_names(document):
            pass  # a field without R: its checks need the container (check_growth, before the run)
        elif self.R is not None:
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
        engine = engine_class(self.engine)  # the registry's: "engine='x' is not one of [...]"
        object.__setattr__(self, "mpi_ranks", lammps_engine.check_mpi_ranks(self.mpi_ranks))
        # what the engine declares it supports (engines.Capabilities); each error names the option and the values
        engine.check_options(mpi_ranks=self.mpi_ranks, relax=self.relax, wall_convention=self.wall_convention)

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

    @property
    def growth_scale_free(self) -> bool:
        """True when the growth factors follow from ``R_ratio`` alone (a field with a sphere radius, ``R`` not
        given): checked here; otherwise they depend on the container and :func:`check_growth` runs before the
        run (``simulate``, a sweep's up-front check)."""
        return self.R is None and (self.growth is None or "R" in _parameter_names(self.growth))

    def growth_field(self, r_out: float) -> GrowthField:
        """The run's growth field placed on the container radius ``r_out`` (its own checks run there).

        The ``R`` of a field that has one is ``R``, else ``R_ratio * r_out``.

        Examples
        --------
        >>> SimulationParameters(N=100, pressure=0.5).growth_field(7.5)
        Sphere(R=45.0, amplitude=1.0, r_out=7.5)
        """
        r_out = validate.positive("r_out", r_out)
        document = {"name": Sphere.name} if self.growth is None else dict(self.growth)
        if "R" in _parameter_names(document):
            document["R"] = self.R if self.R is not None else self.R_ratio * r_out
        return field_from_dict(document, r_out)

    def to_json(self) -> str:
        """All parameters as JSON; ``growth`` only when it is not the paper's field (so that the JSON of a
        sphere run is that of every earlier run)."""
        d = asdict(self)
        if d["growth"] is None:
            del d["growth"]
        return json.dumps(d, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> SimulationParameters:
        data = json.loads(text)
        data["radius_values"] = tuple(data["radius_values"])
        return cls(**{f.name: data[f.name] for f in fields(cls) if f.name in data})

    def resume_key(self) -> dict:
        """The parameters a checkpoint must share with a resumed run (not the iteration limit or MPI ranks).

        It includes ``growth`` (None for the paper's field, also in a checkpoint written before fields existed).
        """
        d = asdict(self)
        d.pop("max_iterations")
        d.pop("mpi_ranks")
        return d


def _parameter_names(document: Mapping) -> set[str]:
    """The parameters of the registered field ``document["name"]`` (not ``r_out``)."""
    cls = FIELDS[document["name"]]
    return {f.name for f in fields(cls)} - {"r_out"}


def growth_document(growth, R=None):
    """``(document, R)``: ``growth`` as stored by :class:`SimulationParameters` (None for the paper's field), and the
    sphere radius (a field's own ``R`` moves to ``SimulationParameters.R``).  ``ValueError`` naming the parameter.

    Examples
    --------
    >>> growth_document({"name": "sphere", "R": 450.0, "amplitude": 0.25})
    ({'name': 'sphere', 'amplitude': 0.25}, 450.0)
    >>> growth_document({"name": "inclusion", "r_in": 2, "delta": 0.02})
    ({'name': 'inclusion', 'r_in': 2.0, 'delta': 0.02, 'inner': 'clamped'}, None)
    """
    if growth is None:
        return None, R
    if isinstance(growth, GrowthField):
        if growth.r_out is not None:
            raise ValueError(f"growth={growth!r} is placed on r_out={growth.r_out!r}: the simulation places the field "
                             "on its container at growth; give it without r_out")
        document = growth.to_dict()
    elif isinstance(growth, Mapping):
        document = dict(growth)
    else:
        raise TypeError(f"growth={growth!r} must be a GrowthField, a mapping {{'name': ..., parameters}} or None")
    name = document.get("name")
    if not isinstance(name, str) or name not in FIELDS:
        raise ValueError(f"growth={name!r} is not one of {', '.join(sorted(FIELDS))}")
    names = _parameter_names(document)
    if "R" in names:
        given = document.pop("R", None)
        if given is not None:
            if R is not None and float(given) != float(R):
                raise ValueError(f"R={R!r} differs from the growth field's R={given!r}: give it once")
            R = given
    elif R is not None:
        raise ValueError(f"R={R!r}: the {name} growth field has no sphere radius R (R and R_ratio give the sphere's)")
    cls = FIELDS[name]
    required = [f.name for f in fields(cls) if f.name != "R" and f.default is MISSING and f.default_factory is MISSING]
    missing = [p for p in required if p not in document]
    if missing:
        raise ValueError(f"growth={name!r} needs the parameter {', '.join(missing)} "
                         f"(it has {', '.join(sorted(names))})")
    # The field's own checks of its parameters (those that do not need the container), on a trial field: a
    # stand-in R for a field with one (its value is checked against the container later)
    trial = field_from_dict({**document, "R": 1.0} if "R" in names else document)
    document = {k: v for k, v in trial.to_dict().items() if k != "R"}
    paper = {k: v for k, v in Sphere(1.0).to_dict().items() if k != "R"}
    return (None if document == paper else document), R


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

    For the paper's field (``params.growth`` None) as follows; for any other field, its own checks
    (:meth:`~oddgrowth.theory.growth.GrowthField.on_disk`: e.g. ``phi > 0`` on the disk, ``r_in < r_out``) and the
    factors ``phi(r)^a`` on :data:`DISK_SAMPLES` radii of the disk, at ``r_out`` when given, else at
    :data:`CONTAINER_SAMPLES` container radii from ``sqrt(sum R_i^2 / DENSEST_PACKING_FRACTION)`` to the largest
    below (a sphere by ``R_ratio``: at one, its factors depend on the ratio alone); ``ValueError`` naming the
    field's parameter or ``growth``.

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
    if params.growth is not None:
        _check_field(params, radii, r_out)
        return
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


def label(field: GrowthField) -> str:
    """``name (p1 v1, p2 v2)``: the field in a message, its parameters without ``=`` (so that the command line's
    renaming of ``field=`` into flags leaves them alone).

    Examples
    --------
    >>> from oddgrowth.theory.growth import GaussianBump
    >>> label(GaussianBump(0.01, 15.0))
    'gaussian (amplitude 0.01, width 15)'
    """
    args = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in field.params().items())
    return f"{field.name} ({args})"


def _factor_span(factors) -> tuple[float, float]:
    factors = np.asarray(factors, dtype=float)
    return float(np.min(factors)), float(np.max(factors))


def _outside(lo: float, hi: float) -> bool:
    return not (lo >= 1.0 / MAX_GROWTH_FACTOR and hi <= MAX_GROWTH_FACTOR)


def _check_field(params: SimulationParameters, radii, r_out) -> None:
    """:func:`check_growth` for a field other than the paper's (see there)."""
    a = float(params.growth_exponent)
    assert params.growth is not None
    if r_out is not None:
        containers = [float(r_out)]
        where = "the container radius"
    elif "R" in _parameter_names(params.growth) and params.R is None:  # R = R_ratio r_out: scale-free
        containers = [packing.nominal_r_out(params.N)]
        where = f"R_ratio={params.R_ratio!r} (any container: the factors depend on R/r_out alone)"
    else:
        radii = packing.radii_cycle(params.N, params.radius_values) if radii is None else np.asarray(radii)
        area = float(np.sum(np.square(radii)))
        low, high = math.sqrt(area / DENSEST_PACKING_FRACTION), math.sqrt(area / LOOSEST_JAMMED_PACKING_FRACTION)
        containers = list(np.geomspace(low, high, CONTAINER_SAMPLES))
        where = f"within [{low:.4g}, {high:.4g}], the container radii the compression can end in"
    for rc in containers:
        at = f"at r_out = {float(rc):.4g}, {where}"
        try:
            field = params.growth_field(float(rc))
        except ValueError as exc:
            raise ValueError(f"{exc} ({at})") from None
        with np.errstate(over="ignore", divide="ignore", invalid="ignore"):
            lo, hi = _factor_span(field.phi(np.linspace(0.0, float(rc), DISK_SAMPLES)) ** a)
        if _outside(lo, hi):
            raise ValueError(f"growth={label(field)} with growth_exponent={a!r}: the growth factors phi^a span "
                             f"[{lo:.3g}, {hi:.3g}] on the disk ({at}); they must lie within [1/{MAX_GROWTH_FACTOR:g}, "
                             f"{MAX_GROWTH_FACTOR:g}] (no radius more than doubled or halved)")


def check_factors(field: GrowthField, factors, growth_exponent: float, positions=None, center=(0.0, 0.0)) -> None:
    """Refuse, at the grow step, the factors ``phi(r_i)^a`` of the actual disks: outside ``[1/2, 2]``
    (:data:`MAX_GROWTH_FACTOR`), or all exactly 1 with ``a != 0`` (no disk grows: an inclusion with no disk centre
    within ``r_in``).  ``ValueError`` naming ``growth`` (and, for an empty inclusion, the nearest centre).

    Examples
    --------
    >>> from oddgrowth.theory.growth import Inclusion
    >>> check_factors(Inclusion(0.5, 0.01, r_out=10.0), [1.0, 1.0], 0.5, [[1.0, 0.0], [0.0, 2.0]])
    Traceback (most recent call last):
    ...
    ValueError: growth=inclusion (r_in 0.5, delta 0.01, inner clamped) grows no disk: ... the nearest is at 1 ...
    """
    lo, hi = _factor_span(factors)
    if _outside(lo, hi):
        raise ValueError(f"growth={label(field)} with growth_exponent={growth_exponent!r}: the growth factors "
                         f"phi^a of the disks span [{lo:.3g}, {hi:.3g}]; they must lie within "
                         f"[1/{MAX_GROWTH_FACTOR:g}, {MAX_GROWTH_FACTOR:g}] (no radius more than doubled or halved)")
    if growth_exponent != 0 and lo == hi == 1.0:
        detail = []
        if field.inner_radius:
            detail.append(f"no disk centre lies within its inner radius {field.inner_radius:g}")
        if positions is not None and len(positions):
            pos = np.asarray(positions, dtype=float)
            distance = float(np.min(np.hypot(pos[:, 0] - center[0], pos[:, 1] - center[1])))
            detail.append(f"the nearest is at {distance:.4g} from the centre")
        raise ValueError(f"growth={label(field)} grows no disk: every factor phi^a is 1"
                         + (f" ({'; '.join(detail)})" if detail else ""))
