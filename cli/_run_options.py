"""The run options of ``oddgrowth sweep`` and ``oddgrowth reproduce``: one parser helper, one checker.

:func:`add_run_options` adds to a verb's parser everything that says *how* a sweep runs (where it
writes, which MD engine on how many MPI ranks, how many simulations at a time, the fit's options,
resume and progress); :func:`run_options` reads them back as a checked :class:`RunOptions` whose
:meth:`RunOptions.sweep_kwargs` are the keyword arguments of
:func:`~oddgrowth.experiments.sweeps.run_sweep`.  The checks are the library's
(:func:`~oddgrowth.experiments.sweeps.spec.check_run_resources`: ``--np`` in simulate's bounds and only for
the LAMMPS engine, ``--workers x --np`` at most the cores, the LAMMPS extra installed), run before any
folder is made; their errors name the flags (:func:`flagged`).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
from collections.abc import Callable
from dataclasses import dataclass

from . import parse_float
from ._engines import engine_name

#: library field -> command-line flag, for error messages
FLAGS = {"pressures": "--pressures", "seeds": "--seeds", "R_ratios": "--R-ratios",
         "growth_exponents": "--growth-exponents", "N": "--N", "engine": "--engine", "workers": "--workers",
         "mpi_ranks": "--np", "bins": "--bins", "bootstrap": "--bootstrap", "out": "--out", "growths": "--growth",
         "amplitudes": "--amplitudes", "widths": "--widths", "r_ins": "--r-ins", "deltas": "--deltas",
         "relax": "--relax", "drag": "--drag", "dt": "--dt", "gamma_n": "--gamma-n", "f_tol": "--f-tol",
         "compression": "--compression", "linear_N": "--linear-N", "sizes": "--sizes",
         "size_pressures": "--size-pressures"}
#: The relaxer options of simulate that ``sweep`` and ``reproduce`` pass on (:func:`add_relaxer_options`): library
#: field -> flag (:data:`~oddgrowth.experiments.sweeps.spec.RELAXER_FLAGS`, restated here so that building the parser
#: imports no numpy; a test checks they agree).
RELAXER_OPTIONS = {"relax": "--relax", "drag": "--drag", "dt": "--dt", "gamma_n": "--gamma-n", "f_tol": "--f-tol",
                   "compression": "--compression"}
#: The relaxer options that are names (the others are numbers).
_NAMED_RELAXER_OPTIONS = ("relax", "compression")


def add_run_options(p: argparse.ArgumentParser, *, workers_default: str = "1") -> None:
    """Add ``--out --engine --np --workers --bins --bootstrap --no-share-packings --chain-pressures --fit-args
    --refit --quiet``.

    ``workers_default`` is the text the help shows for ``--workers`` (the value is the ``default_workers``
    of :func:`run_options`).
    """
    p.add_argument("--out", required=True, help="output folder (created; reused to resume)")
    p.add_argument("--engine", default=None, type=engine_name, metavar="ENGINE",
                   help="MD engine passed to simulate, one of oddgrowth.numerics.md.engines.ENGINES (default: "
                        "simulate's own default, numpy)")
    p.add_argument("--np", dest="mpi_ranks", default=None, metavar="K",
                   help="MPI ranks of each LAMMPS simulation (with --engine lammps only; 1 ... 64, default 1; "
                        "--workers x --np at most the cores)")
    p.add_argument("--workers", default=None,
                   help=f"simulations at a time (default {workers_default}; --workers x --np at most the cores)")
    p.add_argument("--bins", default=None, help="radial bins of the fits (default: fit's default)")
    p.add_argument("--bootstrap", default=None, help="bootstrap replicates of the fits (default: fit's default)")
    p.add_argument("--no-share-packings", dest="share_packings", action="store_false",
                   help="simulate every run from scratch (default: runs differing only in R/r_out or growth "
                        "exponent start from one jammed packing)")
    p.add_argument("--chain-pressures", dest="chain_pressures", action="store_true",
                   help="make each seed's jammed packing above the lowest pressure by compressing its packing at "
                        "the next lower pressure (simulate --initial with another --pressure) instead of from a "
                        "random placement (default: every pressure from its own placement)")
    p.add_argument("--fit-args", dest="fit_args", default="", metavar="ARGS",
                   help="extra arguments of every oddgrowth fit as one string: --fit-args=\"--null-replicates 0\"")
    p.add_argument("--refit", action="store_true", help="redo every fit (e.g. after the fitter changed)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")


def add_relaxer_options(p: argparse.ArgumentParser) -> None:
    """Add simulate's relaxer options ``--relax --drag --dt --gamma-n --f-tol --compression``, passed to every
    simulation (part of the sweep's spec); not given, each is simulate's own default for the engine."""
    what = {"relax": "relaxation method (damped, fire, newton)", "drag": "global viscous drag of damped dynamics",
            "dt": "time step of damped dynamics / initial FIRE step", "gamma_n": "normal viscoelastic damping",
            "f_tol": "max per-disk |F| at equilibrium", "compression": "compression to the pressure (barostat, search)"}
    for name, flag in RELAXER_OPTIONS.items():
        p.add_argument(flag, dest=name, default=None, metavar="NAME" if name in _NAMED_RELAXER_OPTIONS else "X",
                       help=f"{what[name]} of every simulation, as {flag} of oddgrowth simulate (default: "
                            "simulate's for the engine; part of the sweep: a folder made with other values is "
                            "another sweep)")


def relaxer_options(args: argparse.Namespace) -> dict:
    """The relaxer options given on the command line (:func:`add_relaxer_options`), as keyword arguments of
    :class:`~oddgrowth.experiments.sweeps.SweepSpec`; ``ValueError`` naming the flag of a value that is not a number.
    Their ranges are simulate's, checked by the spec."""
    out: dict = {}
    for name, flag in RELAXER_OPTIONS.items():
        text = getattr(args, name, None)
        if text is not None:
            out[name] = str(text) if name in _NAMED_RELAXER_OPTIONS else parse_float(flag.lstrip("-"), text)
    return out


@dataclass(frozen=True)
class RunOptions:
    """The checked run options of one command line (see :func:`run_options`)."""

    out: str
    engine: str | None
    mpi_ranks: int
    workers: int
    share_packings: bool
    chain_pressures: bool
    bins: int | None
    bootstrap: int | None
    fit: dict  # the fit options --fit-args gives (FitOptions fields), the others the library's defaults
    refit: bool
    quiet: bool

    def run_kwargs(self) -> dict:
        """Keyword arguments shared by :func:`oddgrowth.experiments.sweep` and :func:`~oddgrowth.experiments.reproduce`
        (the engine goes to the specs; the fit options are each call's own: :meth:`sweep_kwargs`)."""
        return {"workers": self.workers, "mpi_ranks": self.mpi_ranks, "share_packings": self.share_packings,
                "chain_pressures": self.chain_pressures, "bins": self.bins, "bootstrap": self.bootstrap,
                "refit": self.refit, "log": progress_printer(self.quiet)}

    def sweep_kwargs(self) -> dict:
        """Keyword arguments of :func:`oddgrowth.experiments.sweep`."""
        from ..experiments.sweeps import FitOptions

        return {**self.run_kwargs(), "fit_options": FitOptions(**self.fit)}


def run_options(args: argparse.Namespace, *, default_workers: int | None = 1) -> RunOptions:
    """The options of :func:`add_run_options` in ``args``, checked; ``ValueError`` naming the flag.

    ``default_workers`` applies when ``--workers`` is not given; ``None`` means
    the library's :func:`~oddgrowth.experiments.reproduction.default_workers` (2, at most ``cores // --np``).
    """
    import shlex

    from ..experiments.reproduction import default_workers as default_parallel_workers
    from ..experiments.sweeps import check_run_resources
    from ..numerics.md.engines import engine_class
    from ..numerics.md.lammps_engine import MAX_MPI_RANKS

    cores = os.cpu_count() or 1
    # --np only with an engine that runs on several MPI ranks (its declared capabilities; the LAMMPS engine)
    if args.mpi_ranks is not None and (
            args.engine is None or engine_class(args.engine).capabilities.max_mpi_ranks == 1):
        raise ValueError(f"--np={args.mpi_ranks} is the number of MPI ranks of the LAMMPS engine: "
                         "give --engine lammps with it")
    mpi_ranks = 1 if args.mpi_ranks is None else _bounded_int("--np", args.mpi_ranks, 1, MAX_MPI_RANKS)
    workers = parse_int("--workers", args.workers)
    if workers is None:
        workers = default_workers if default_workers is not None else \
            default_parallel_workers(mpi_ranks, cores)
    if workers > cores:
        raise ValueError(f"--workers={workers} exceeds the {cores} cores of this machine")
    try:
        check_run_resources([args.engine], workers=workers, mpi_ranks=mpi_ranks, cores=cores)
    except ValueError as exc:
        raise flagged(exc) from None
    try:
        fit_options = tuple(shlex.split(args.fit_args))
    except ValueError as exc:  # unbalanced quotes
        raise ValueError(f"--fit-args={args.fit_args!r}: {exc}") from None
    fit_workers = _fit_workers(fit_options)
    if workers * fit_workers > cores:  # each of the parallel fits would fork its own null-replicate processes
        raise ValueError(f"--workers={workers} x --fit-args' --workers {fit_workers} = {workers * fit_workers} "
                         f"processes exceed the {cores} cores of this machine")
    bins, bootstrap = parse_int("--bins", args.bins), parse_int("--bootstrap", args.bootstrap)
    fit = check_fit_arguments(fit_options, bins=bins, bootstrap=bootstrap)
    return RunOptions(out=args.out, engine=args.engine, mpi_ranks=mpi_ranks, workers=workers,
                      share_packings=args.share_packings, chain_pressures=args.chain_pressures,
                      bins=bins, bootstrap=bootstrap, fit=fit, refit=args.refit, quiet=args.quiet)


#: Stands for a run file where the fits' options are checked (a sweep gives each fit its run file).
_RUN_FILE = "RUN.npz"


def check_fit_arguments(fit_options: tuple[str, ...], *, bins: int | None = None, bootstrap: int | None = None) -> dict:
    """Check the options every fit of a sweep gets as ``oddgrowth fit`` would, before any work; return those
    ``--fit-args`` gives as :class:`~oddgrowth.experiments.sweeps.fits.FitOptions` fields.

    ``--bins``/``--bootstrap`` of the sweep and then ``--fit-args`` are parsed by the fit verb's own parser
    and checked by its own :func:`~oddgrowth.cli.fit.check_options` (so their bounds are fit's, e.g.
    ``--bins`` at most :data:`~oddgrowth.analysis.defaults.MAX_BINS`); an input file in ``--fit-args`` is refused
    (each fit gets its run file).  ``ValueError``: one line naming ``--bins``, ``--bootstrap`` or
    ``--fit-args``.  The fields returned are those whose value ``--fit-args`` changes from fit's defaults (the
    library's: :class:`~oddgrowth.experiments.sweeps.fits.FitOptions`).
    """
    import contextlib
    import io

    from . import CliError, build_parser
    from .fit import check_options

    parser = build_parser()
    own = [*(["--bins", str(bins)] if bins is not None else []),
           *(["--bootstrap", str(bootstrap)] if bootstrap is not None else [])]
    fields = []
    for extra, flag in (([], ""), (own, ""), (fit_options, f"--fit-args={' '.join(fit_options)!r}: "),
                        ([*own, *fit_options], f"--fit-args={' '.join(fit_options)!r}: ")):
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # --help in --fit-args prints the help and exits
                args = parser.parse_args(["fit", _RUN_FILE, *extra])
            check_options(args)
        except SystemExit:
            raise ValueError(f"{flag}--help is not an option of a sweep's fits (see oddgrowth fit --help)") from None
        except (CliError, ValueError, TypeError) as exc:
            raise ValueError(f"{flag}{str(exc).splitlines()[0]}") from None
        inputs = [name for name in args.inputs if name != _RUN_FILE]
        if inputs:
            raise ValueError(f"{flag}{inputs[0]!r} is an input file; --fit-args gives options only (each fit reads "
                             "its run's file)")
        fields.append(_fit_fields(args))
    defaults, given = fields[0], fields[2]
    named = _named_fields(parser, fit_options)  # given at a default value still wins over a mode's (reproduce)
    return {name: value for name, value in given.items() if value != defaults[name] or name in named}


def _named_fields(parser: argparse.ArgumentParser, tokens: tuple[str, ...]) -> set[str]:
    """The :class:`~oddgrowth.experiments.sweeps.fits.FitOptions` fields whose flag of ``oddgrowth fit`` is among
    ``tokens`` (``--flag`` or ``--flag=value``); the growth flags name ``growth``."""
    from ._growth import PARAMETER_FLAGS

    growth_flags = {"--growth", *(flag for flag, _help in PARAMETER_FLAGS.values())}
    verbs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    named = set()
    for action in verbs["fit"]._actions:
        for flag in action.option_strings:
            if any(t == flag or t.startswith(flag + "=") for t in tokens):
                named.add("growth" if flag in growth_flags else action.dest)
    return named


def _fit_fields(args: argparse.Namespace) -> dict:
    """The :class:`~oddgrowth.experiments.sweeps.fits.FitOptions` fields of fit's parsed and checked ``args``."""
    from ..analysis.defaults import DEFAULT_BINS
    from ._data import BinWidth, parse_scene_options

    scene = parse_scene_options(args)
    # a bin width replaces the count (which keeps its default, unused)
    binning = {"bin_width": float(scene.bins), "bins": DEFAULT_BINS} if isinstance(scene.bins, BinWidth) else \
        {"bins": scene.bins, "bin_width": None}
    return {**binning, "bootstrap": scene.bootstrap, "seed": args.seed, "R": scene.R, "r_out": scene.r_out,
            "center": None if scene.center is None else tuple(scene.center), "r_min": scene.r_min,
            "r_max": scene.r_max, "growth": scene.growth, "null_replicates": args.null_replicates,
            "refits": args.refits, "wall": args.wall, "source": args.source, "workers": args.workers,
            "rattlers": args.rattlers}


def _fit_workers(fit_options: tuple[str, ...]) -> int:
    """The ``--workers K`` of ``oddgrowth fit`` in ``--fit-args`` (1 when absent; the last one counts, as in
    argparse); ``ValueError`` when K is not a positive integer."""
    workers = "1"
    for k, token in enumerate(fit_options):
        if token == "--workers" and k + 1 < len(fit_options):
            workers = fit_options[k + 1]
        elif token.startswith("--workers="):
            workers = token.split("=", 1)[1]
    try:
        value = int(workers)
    except ValueError:
        value = 0
    if value < 1:
        raise ValueError(f"--fit-args: --workers {workers!r} must be an integer >= 1")
    return value


def _bounded_int(flag: str, text, lowest: int, highest: int) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"{flag}={text!r} must be an integer in [{lowest}, {highest}]") from None
    if not lowest <= value <= highest:
        raise ValueError(f"{flag}={value} must be an integer in [{lowest}, {highest}]")
    return value


def parse_list(flag: str, text: str, kind=float) -> tuple:
    """Comma-separated numbers of ``--flag``; one-line errors naming the flag."""
    parts = [t.strip() for t in str(text).split(",")]
    if any(not t for t in parts):
        raise ValueError(f"{flag}={text!r}: empty item; give comma-separated numbers")
    if kind is int:
        try:
            return tuple(int(t) for t in parts)
        except ValueError:
            raise ValueError(f"{flag}={text!r}: not all integers") from None
    return tuple(parse_float(flag.lstrip("-"), t) for t in parts)


def parse_int(flag: str, text) -> int | None:
    """``--flag`` as an integer (``None`` stays ``None``); the bounds are checked by the library."""
    if text is None:
        return None
    try:
        return int(text)
    except ValueError:
        raise ValueError(f"{flag}={text!r} is not an integer") from None


_FIELD_NAMES = re.compile(r"(?<![\w-])(" + "|".join(sorted(FLAGS, key=len, reverse=True)) + r")(?=[=:])")


def flagged(exc: Exception) -> Exception:
    """The library's error with its field names (``workers=``, ``pressures:``) replaced by the flags.

    >>> str(flagged(ValueError("workers=2 x mpi_ranks=2 = 4 processes exceed the 2 cores of this machine")))
    '--workers=2 x --np=2 = 4 processes exceed the 2 cores of this machine'
    """
    message = _FIELD_NAMES.sub(lambda m: FLAGS[m.group(1)], str(exc))
    return type(exc)(message)


def progress_printer(quiet: bool) -> Callable[[str], None]:
    """Progress lines ``oddgrowth <line>`` on stderr (nothing when ``quiet``)."""

    def log(line: str) -> None:
        if not quiet:
            print(f"oddgrowth {line}", file=sys.stderr, flush=True)

    return log
