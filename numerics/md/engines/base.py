r"""The interface every MD engine implements: :class:`Engine`, its declared :class:`Capabilities`, its errors.

An engine relaxes a packing at a fixed container (the step every phase of :mod:`..protocol` is made of);
placement, growth, checkpoints and the output are the protocol's, shared by all engines.  What an engine can
do is declared, not tested by name: the protocol, the parameters and the command line read
:attr:`Engine.capabilities` (which relaxers, wall conventions, how many MPI ranks, whether it keeps a
relaxation's state in the checkpoint or in a progress file of its own...) and call the engine's methods.
tests/test_engine_conformance.py runs the same checks on every engine of the registry (:mod:`.engines`).

Convergence is judged with oddgrowth's own force law (:mod:`..forces`) at the positions an engine returns,
whatever it computes inside: ``converged`` only if ``max_i |F_i| < f_tol``.
"""

from __future__ import annotations

import abc
import math
import sys
from dataclasses import dataclass
from typing import ClassVar

from ..forces import Disks
from ..kernel import Kernel, default_kernel, kernel_for
from ..result import RelaxResult

__all__ = ["Capabilities", "Engine", "EngineError", "mpi_ranks_phrase"]


class EngineError(RuntimeError):
    """An engine's own process failed (the message says how, in one line first)."""


@dataclass(frozen=True)
class Capabilities:
    """What an engine can do; the protocol, the parameters and the command line ask these, never the name.

    Attributes
    ----------
    relaxers : tuple of str
        The relaxation methods it runs (:data:`..relax.METHODS` names); ``default_relax`` is the one
        ``oddgrowth simulate`` takes when ``--relax`` is not given.
    wall_conventions : tuple of str
        The wall conventions it computes (:data:`..wall.WALL_CONVENTIONS` names); the first is its default.
    default_drag : float
        ``drag`` of ``oddgrowth simulate`` when ``--drag`` is not given.
    max_mpi_ranks : int
        The most MPI ranks a run may take (1: a single process).
    compresses : bool
        It jams a packing itself: the compression of a run is the engine's, by :meth:`Engine.compress` (the
        LAMMPS engine: the paper's stepwise protocol in one LAMMPS process) or, where that returns None, the
        protocol's own (:mod:`..compression`: the barostat or the root search, in this process on the engine's
        kernel, its relaxations in the engine: the numpy engine).  False: the protocol's compression runs in numpy
        with the engine's force law and wall convention, and only the relaxations at fixed container run in it.
        The output's ``engine_compress`` names the engine that jammed the packing.
    loose_relaxations : bool
        It can stop a relaxation at a tolerance the protocol recomputes every ``LOOSE_CHECK_EVERY`` steps
        (the loose evaluations of the compression search).
    state_in_checkpoint : bool
        The relaxer's state goes into the run's checkpoint (a resume continues it exactly).
    progress_file : bool
        It keeps the relaxation in progress in a file of its own beside the checkpoint
        (:func:`..checkpoint.lammps_progress_path`), saved every checkpoint interval and resumed from.
    stops_on_speed : bool
        Its stopping test bounds the speeds as well as the forces (at its step limit a packing may be within
        ``f_tol`` and still not converged).
    fire_step : bool
        Its relaxers take FIRE's largest step ``fire_dt_max`` (recorded in the output; NaN otherwise).
    kernels : tuple of str
        The pair-force kernels its relaxations run on: :data:`..kernel.KERNEL_NAMES` for ours, or the name of
        its own (the engine's :attr:`Engine.kernel` still computes every check and the numpy compression).
    """

    relaxers: tuple[str, ...]
    default_relax: str
    wall_conventions: tuple[str, ...]
    default_drag: float
    max_mpi_ranks: int
    compresses: bool
    loose_relaxations: bool
    state_in_checkpoint: bool
    progress_file: bool
    stops_on_speed: bool
    fire_step: bool
    kernels: tuple[str, ...]

    def __post_init__(self):
        if self.default_relax not in self.relaxers:
            raise ValueError(f"default_relax={self.default_relax!r} is not one of relaxers={self.relaxers!r}")
        if not self.wall_conventions or self.max_mpi_ranks < 1:
            raise ValueError("an engine computes at least one wall convention on at least one MPI rank")

    @property
    def default_wall_convention(self) -> str:
        return self.wall_conventions[0]


def _choices(values) -> str:
    return " or ".join(repr(v) for v in values)


class Engine(abc.ABC):
    """One MD engine: its :attr:`name`, :attr:`capabilities`, the :class:`~..kernel.Kernel` our own forces run
    on (:attr:`kernel`) and the MPI ranks it runs on; :meth:`relax` is the one step it must implement.

    Parameters
    ----------
    kernel : Kernel or str, optional
        The kernel of every force oddgrowth computes for this engine (default
        :func:`~..kernel.default_kernel`); ``"numpy"``, ``"numba"``, ``"auto"`` name one.
    mpi_ranks : int
        MPI ranks of each relaxation, at most ``capabilities.max_mpi_ranks`` (:meth:`check_options`).
    """

    #: The engine's name in the registry, ``SimulationParameters.engine`` and ``--engine``.
    name: ClassVar[str]
    #: Its name in messages ("the LAMMPS engine").
    title: ClassVar[str]
    capabilities: ClassVar[Capabilities]
    #: One line saying how to install what it needs, when :meth:`available` is False.
    missing_extra: ClassVar[str] = ""

    def __init__(self, kernel: Kernel | str | None = None, mpi_ranks: int = 1):
        self.kernel = default_kernel() if kernel is None else kernel_for(kernel)
        self.check_options(mpi_ranks=mpi_ranks)
        self.mpi_ranks = int(mpi_ranks)

    def __repr__(self) -> str:
        return f"{type(self).__name__}(kernel={self.kernel.name!r}, mpi_ranks={self.mpi_ranks})"

    @classmethod
    def available(cls) -> bool:
        """Whether what the engine needs is installed (else :attr:`missing_extra` says what to install)."""
        return True

    @classmethod
    def check_options(cls, *, relax: str | None = None, wall_convention: str | None = None,
                      mpi_ranks: int | None = None) -> None:
        """``ValueError`` naming the first option the engine does not support and the values it allows.

        Examples
        --------
        >>> from oddgrowth.numerics.md.engines import engine_for
        >>> type(engine_for("lammps", kernel="numpy")).check_options(relax="fire")
        Traceback (most recent call last):
        ...
        ValueError: relax='fire': the LAMMPS engine relaxes by damped dynamics only; allowed: 'damped'
        """
        caps = cls.capabilities
        if mpi_ranks is not None and mpi_ranks > caps.max_mpi_ranks:
            from . import ENGINES  # the engines that do, named from the registry

            several = " or ".join(f"engine={name!r}" for name, other in ENGINES.items()
                                  if other.capabilities.max_mpi_ranks > 1)
            raise ValueError(f"mpi_ranks={mpi_ranks!r}: only {several} runs on several MPI ranks"
                             if caps.max_mpi_ranks == 1 else
                             f"mpi_ranks={mpi_ranks!r}: the {cls.title} engine runs on at most "
                             f"{caps.max_mpi_ranks} MPI ranks")
        if relax is not None and relax not in caps.relaxers:
            how = "damped dynamics only" if caps.relaxers == ("damped",) else "its relaxers only"
            raise ValueError(f"relax={relax!r}: the {cls.title} engine relaxes by {how}; allowed: "
                             f"{_choices(caps.relaxers)}")
        if wall_convention is not None and wall_convention not in caps.wall_conventions:
            raise ValueError(f"wall_convention={wall_convention!r}: the {cls.title} engine computes the wall with "
                             f"the {_choices(caps.wall_conventions)} convention; set "
                             f"wall_convention={caps.default_wall_convention!r}")

    @classmethod
    def default_max_iterations(cls, method: str) -> int:
        """Iteration limit of one relaxation by ``method`` when ``max_iterations`` is not given."""
        from .. import relax

        return relax.default_max_iterations(method)

    def disks(self, radii, container_radius, kn, gamma_n, mass, wall_convention) -> Disks:
        """The :class:`~..forces.Disks` of a run of this engine (its kernel)."""
        return Disks(radii, container_radius, kn, gamma_n, mass, wall_convention, self.kernel)

    def describe(self) -> str:
        """What the progress line of the placement says about the engine (``""``: nothing)."""
        return ""

    @abc.abstractmethod
    def forces(self, positions, disks: Disks):
        """The elastic forces ``[n, 2]`` (disk-disk and wall, no damping) this engine computes on ``positions``:
        the Hertz law of :mod:`..hertz` with ``disks``' wall convention (tests/test_engine_conformance.py checks
        them against a brute-force sum)."""

    def compress(self, positions, disks: Disks, compression, anchors: dict, current_phi: float, f_tol: float,
                 max_iterations: int, *, dt: float, drag: float, skin: float, max_steps: int,
                 progress: str | None = None, save_interval: float = math.inf, report=None, evaluation=None):
        """Jam ``positions`` of ``disks`` to ``compression.target`` in the engine itself, or None: the protocol's
        own compression (:mod:`..compression`) with this engine's relaxations (the default).

        ``compression`` (a :class:`~..packing.CompressionState`) and ``anchors`` (:func:`~..packing.update_anchors`):
        the root search so far, ``current_phi`` its next packing fraction; ``max_iterations``: the steps of each
        evaluation; ``max_steps``: the most evaluations in all; ``progress``/``save_interval``/``report`` as in
        :meth:`relax`; ``evaluation(words)`` at each evaluation's start and end.  Returns an object with the
        attributes of :class:`~..lammps_engine.CompressionOutcome`, whose ``converged`` means on target and
        ``max_i |F_i| < f_tol`` by :mod:`..forces` at its positions.
        """
        del positions, disks, compression, anchors, current_phi, f_tol, max_iterations, dt, drag, skin, max_steps
        del progress, save_interval, report, evaluation
        return None

    @abc.abstractmethod
    def relax(self, method: str, positions, disks: Disks, f_tol: float, max_iterations: int, *, state=None,
              callback=None, dt: float, dt_max: float | None, drag: float, skin: float,
              progress: str | None = None, save_interval: float = math.inf, report=None) -> RelaxResult:
        """Relax ``positions`` (``[n, 2]``) of ``disks`` at their container by ``method`` to ``f_tol``.

        ``state``: a previous result's ``state`` to continue (``max_iterations`` counts from the first step
        of the relaxation it continues); ``callback(state)`` after every step where the engine can call it;
        ``progress``/``save_interval``: the file and period of an engine with ``capabilities.progress_file``;
        ``report(iteration, max_force, force_target, max_speed, speed_target, elastic_force=nan)``: where the
        engine cannot call ``callback`` (a relaxation in another process), its progress every so many steps (the
        force and the speed of the engine's own stop test, which wants them below their targets; and, where its
        force is the total one and already below target, the elastic force, which must be too:
        :data:`..damped.STOPPING_RULE`).
        Returns a :class:`~..result.RelaxResult` whose ``converged`` means ``max_i |F_i| < f_tol`` by
        :mod:`..forces` at the returned positions (and the engine's own stop test, if stricter).
        """


def speed_phrase(max_speed: float, bound: float) -> str:
    """The progress lines' largest speed with the stop test's bound on it, or ``no bound`` where the test bounds none
    (LAMMPS's, :data:`~..lammps_engine.NO_SPEED_BOUND`: the largest float, or an infinite bound).

    Examples
    --------
    >>> speed_phrase(2.5e-3, 1e-6)
    'max speed 2.500e-03 (target 1.0e-06)'
    >>> import sys; speed_phrase(2.5e-3, sys.float_info.max)
    'max speed 2.500e-03 (no bound)'
    """
    if math.isfinite(bound) and bound < sys.float_info.max:
        return f"max speed {max_speed:.3e} (target {bound:.1e})"
    return f"max speed {max_speed:.3e} (no bound)"


def force_phrase(max_force: float, target: float, title: str, elastic_force: float = math.nan) -> str:
    """The progress lines' largest force against the stop test's target, and the elastic force where the engine's
    total force is already below target (NaN: not known): the stopping rule waits for both
    (:data:`..damped.STOPPING_RULE`), so a run whose total force is below target goes on while disks creep
    against the damping and the drag.

    Examples
    --------
    >>> force_phrase(1.6e-2, 1e-6, "LAMMPS")
    'max|F| 1.600e-02 (LAMMPS total force, target 1.0e-06)'
    >>> force_phrase(3.5e-8, 1e-6, "LAMMPS", 2.1e-6)
    'max|F| 3.500e-08 (LAMMPS total force, target 1.0e-06), elastic 2.100e-06 (target 1.0e-06)'
    """
    phrase = f"max|F| {max_force:.3e} ({title} total force, target {target:.1e})"
    return phrase if math.isnan(elastic_force) else phrase + f", elastic {elastic_force:.3e} (target {target:.1e})"


def force_waits(max_force: float, target: float, elastic_force: float = math.nan) -> bool:
    """Whether the stopping rule's force test still fails although the total force ``max_force`` is below
    ``target``: the elastic force is known and not below it (the progress lines' ETA is then unknown: the total
    force's decay says nothing about it).

    Examples
    --------
    >>> force_waits(3.5e-8, 1e-6, 2.1e-6), force_waits(3.5e-8, 1e-6), force_waits(2e-6, 1e-6, 2.1e-6)
    (True, False, False)
    """
    return max_force < target and elastic_force >= target


def mpi_ranks_phrase(mpi_ranks: int) -> str:
    """``"1 MPI rank"``, ``"2 MPI ranks"``: the ranks in words (progress lines, the run's summary).

    Examples
    --------
    >>> mpi_ranks_phrase(1), mpi_ranks_phrase(4)
    ('1 MPI rank', '4 MPI ranks')
    """
    return f"{mpi_ranks} MPI rank" + ("" if mpi_ranks == 1 else "s")
