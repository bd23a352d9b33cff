"""``oddgrowth simulate``: jam, grow and relax frictionless Hertzian disks (paper App. D).

The growth field: the paper's flattened sphere by default (``--R-ratio``/``--R``), scaled by ``--amplitude``;
``--growth gaussian --amplitude A --width W``; ``--growth inclusion --r-in A --delta D`` (the disks whose centres
lie within ``r_in`` grow by ``1 + D/A`` in radius at ``--growth-exponent 0.5``).  ``--inner`` is not taken: the
grains decide the inclusion's edge (it is a choice of fit's and profile's model).

Exit status: 0 done; 2 bad arguments or input, or LAMMPS failed (one line on stderr);
3 a relaxation or the compression did not converge (nothing saved as relaxed,
the checkpoint is kept for ``--resume``).
"""

from __future__ import annotations

import argparse
import contextlib
import logging
import math
import os
import re
import sys

from .._json import dumps as strict_dumps
from ._engines import engine_name
from ._growth import PARAMETER_FLAGS, add_growth_arguments, check_sphere_radius_flags, growth_options

EXIT_NOT_CONVERGED = 3
#: The library's "resume with a larger max_iterations", in flags.
RESUME_HINT = "rerun with --resume and a larger --max-iterations"
#: The logger of the MD library whose INFO records are the progress lines.
PROGRESS_LOGGER = "oddgrowth.numerics.md"
#: library field -> flag, for the fields the library's messages name after their first word
#: (``cli.flag_message`` renames the leading one): ``... lower f_tol: f_tol=1e-14 ...`` -> ``--f-tol=1e-14``
FLAGS = {"N": "--N", "pressure": "--pressure", "seed": "--seed", "R": "--R", "R_ratio": "--R-ratio",
         "f_tol": "--f-tol", "growth_exponent": "--growth-exponent", "out": "--out", "initial": "--initial",
         "growth": "--growth", **{name: flag for name, (flag, _help) in PARAMETER_FLAGS.items()}}
_FIELDS = re.compile(r"(?<![\w.'/-])(" + "|".join(sorted(FLAGS, key=len, reverse=True)) + r")(?==)")


def flagged(message: str) -> str:
    """``message`` with every ``field=`` of :data:`FLAGS` written as its flag.

    >>> flagged("pressure=1e-12 is below what f_tol=1e-06 can resolve; f_tol=1e-14 resolves it")
    '--pressure=1e-12 is below what --f-tol=1e-06 can resolve; --f-tol=1e-14 resolves it'
    """
    return _FIELDS.sub(lambda m: FLAGS[m.group(1)], message)


@contextlib.contextmanager
def _progress_on_stderr(enabled: bool):
    """Print the MD library's INFO records as ``oddgrowth simulate: ...`` lines on stderr while active."""
    logger = logging.getLogger(PROGRESS_LOGGER)
    if not enabled:
        yield
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("oddgrowth simulate: %(message)s"))
    old_level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old_level)


class LibraryDefault:
    """The default of a simulate flag: the library's value, read when it is needed (help printed, run built).

    ``field`` is a :class:`~oddgrowth.numerics.md.parameters.SimulationParameters` field (its dataclass default),
    or with ``capability`` the engine's declared default (:class:`~oddgrowth.numerics.md.engines.Capabilities`
    ``default_relax``, ``default_wall_convention``, ``default_drag``: it depends on ``--engine``), or with
    ``protocol=True`` the default of :func:`~oddgrowth.numerics.md.protocol.simulate`'s keyword ``field``.  Nothing
    is retyped here, so a library default changed changes the command line; building the parser imports no numpy.
    In the help, ``%(default)s`` prints it (every engine's, for an engine's default).

    >>> str(LibraryDefault("dt")), str(LibraryDefault("relax", capability="default_relax"))
    ('0.01', 'newton with --engine numpy, damped with --engine lammps')
    """

    def __init__(self, field: str, *, capability: str | None = None, protocol: bool = False):
        self.field, self.capability, self.protocol = field, capability, protocol

    def value(self, engine: str | None = None):
        """The default on ``engine`` (None: simulate's default engine)."""
        from dataclasses import fields

        from ..numerics.md.engines import DEFAULT_ENGINE, engine_class
        from ..numerics.md.parameters import SimulationParameters

        if self.capability is not None:
            return getattr(engine_class(engine or DEFAULT_ENGINE).capabilities, self.capability)
        if self.protocol:
            import inspect

            from ..numerics.md.protocol import simulate

            return inspect.signature(simulate).parameters[self.field].default
        return next(f.default for f in fields(SimulationParameters) if f.name == self.field)

    def __str__(self) -> str:
        if self.capability is None:
            return _text(self.value())
        from ..numerics.md.engines import ENGINES

        return ", ".join(f"{_text(self.value(name))} with --engine {name}" for name in ENGINES)

    def __repr__(self) -> str:
        return f"LibraryDefault({self.field!r})"


def _text(value) -> str:
    return f"{value:g}" if isinstance(value, float) else str(value)


#: Flags whose absence means something (``--R-ratio`` not given: a field without a sphere radius may be asked
#: for): not given, they stay None and the library applies its default.
_GIVEN_ONLY = ("R_ratio",)


def library_defaults(args: argparse.Namespace) -> argparse.Namespace:
    """``args`` with every flag not given (a :class:`LibraryDefault`) replaced by the library's value for the
    engine (``args.engine``, itself first), those of :data:`_GIVEN_ONLY` by None."""
    values = dict(vars(args))
    if isinstance(values.get("engine"), LibraryDefault):
        values["engine"] = values["engine"].value()
    for key, value in values.items():
        if isinstance(value, LibraryDefault):
            values[key] = None if key in _GIVEN_ONLY else value.value(values.get("engine"))
    return argparse.Namespace(**values)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "simulate",
        help="jam, grow and relax a packing of frictionless Hertzian disks; write an NPZ",
        description=__doc__.splitlines()[0].replace("``", ""),
        epilog='Speed: pip install "oddgrowth[fast]" (numba) runs the MD inner loops compiled, bitwise the same '
               "results; ODDGROWTH_KERNEL=numpy|numba|auto (default auto: numba when installed) chooses.",
    )
    default = LibraryDefault
    p.add_argument("--N", type=int, default=None,
                   help="number of disks (2 ... 2000000; paper 15000; default: from --initial)")
    p.add_argument("--pressure", type=float, default=None,
                   help="target contact-virial pressure (paper 0.005 ... 2): at most 0.03 Kn (60), and its mean "
                        "contact force (about 1.07 P) at least 100 --f-tol, so at least 9.34e-5 at the default "
                        "--f-tol (lower --f-tol for lower pressures)")
    size = p.add_mutually_exclusive_group()
    size.add_argument("--R-ratio", type=float, default=default("R_ratio"),
                      help="R / r_out of the sphere field, r_out the container radius (> 0.5; default %(default)s; "
                           "the paper's 450/75 = 6)")
    size.add_argument("--R", type=float, default=None,
                      help="sphere radius R of the sphere field (> r_out/2 for every container the compression can "
                           "end in: r_out <= sqrt(sum R_i^2 / 0.5))")
    add_growth_arguments(p, inner=False)
    p.add_argument("--seed", type=int, default=default("seed"),
                   help="seed of the random placement (0 ... 2**63 - 1; default %(default)s)")
    p.add_argument("--out", required=True, help="output NPZ (written atomically)")
    p.add_argument("--f-tol", type=float, default=default("f_tol"),
                   help="max per-disk |F| at equilibrium (> 0; default %(default)s)")
    p.add_argument("--engine", type=engine_name, default=default("engine"), metavar="ENGINE",
                   help="MD engine of the relaxations, one of oddgrowth.numerics.md.engines.ENGINES (default "
                        '%(default)s; lammps needs pip install "oddgrowth[lammps]")')
    p.add_argument("--np", type=int, default=default("mpi_ranks"), dest="mpi_ranks", metavar="K",
                   help="MPI ranks of the LAMMPS engine (1 ... 64; default %(default)s)")
    p.add_argument("--relax", choices=("damped", "fire", "newton"),
                   default=default("relax", capability="default_relax"),
                   help="relaxation method (newton: FIRE then trust-region Newton; default the engine's: "
                        "%(default)s; the LAMMPS engine runs damped only)")
    p.add_argument("--growth-exponent", type=float, default=default("growth_exponent"),
                   help="radii scale by phi**a (default %(default)s: phi is an area factor); every factor within "
                        "[1/2, 2]")
    p.add_argument("--wall-convention", choices=("concave", "lammps"),
                   default=default("wall_convention", capability="default_wall_convention"),
                   help="wall effective radius: Rc R/(Rc-R) (concave) or 2Rc R/(2Rc-R) (LAMMPS wall/gran/region; "
                        "the only choice of --engine lammps); default the engine's: %(default)s")
    p.add_argument("--Kn", type=float, default=default("Kn"), help="Hertz constant (default %(default)s)")
    p.add_argument("--gamma-n", type=float, default=default("gamma_n"),
                   help="normal viscoelastic damping (default %(default)s)")
    p.add_argument("--dt", type=float, default=default("dt"),
                   help="time step of damped dynamics / initial FIRE step (default %(default)s)")
    p.add_argument("--fire-dt-max", type=float, default=None,
                   help="largest FIRE step (> 0; default: 0.6 of the stability limit at the target pressure, "
                        "0.030 at P = 2 ... 0.082 at P = 0.005; 10 x --dt without --pressure)")
    p.add_argument("--drag", type=float, default=default("drag", capability="default_drag"),
                   help="global viscous drag of damped dynamics (>= 0; default the engine's: %(default)s)")
    p.add_argument("--pressure-rtol", type=float, default=default("pressure_rtol"),
                   help="relative pressure tolerance of the compression (default %(default)s)")
    p.add_argument("--initial-packing-fraction", type=float, default=default("initial_packing_fraction"),
                   help="packing fraction of the random placement (default %(default)s)")
    p.add_argument("--compression", choices=("barostat", "search"), default=default("compression"),
                   help="compression to --pressure: barostat (FIRE with the container radius as a degree "
                        "of freedom, one minimisation) or search (root search on the packing fraction); default "
                        "%(default)s; --engine lammps compresses by the search in LAMMPS whatever this says")
    p.add_argument("--first-packing-fraction", type=float, default=default("first_packing_fraction"),
                   help="--compression search: quench the placement straight to this packing fraction, "
                        "just above jamming (0 < value < 1; default %(default)s; 0: steps of the bracket from the "
                        "placement)")
    p.add_argument("--max-iterations", type=int, default=None,
                   help="iteration limit per relaxation (default: method's)")
    p.add_argument("--initial", default=None, metavar="FILE",
                   help="start from this relaxed packing (NPZ: positions, radii, container_radius [, center]; "
                        "or an output; every centre inside the container, no two coincident): grown as is when its "
                        "pressure is within --pressure-rtol of --pressure (or without --pressure), else first "
                        "compressed from it to --pressure")
    p.add_argument("--resume", action="store_true", help="continue from OUT.checkpoint.npz if it exists")
    p.add_argument("--checkpoint-interval", type=float, default=default("checkpoint_interval", protocol=True),
                   help="seconds between checkpoints (default %(default)s)")
    p.add_argument("--progress-interval", type=float, default=default("progress_interval", protocol=True),
                   help="seconds between progress lines on stderr (default %(default)s)")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.set_defaults(run=run, on_interrupt=interrupt_advice)


def interrupt_advice(args: argparse.Namespace) -> str:
    """The rest of the line of an interrupted simulate: the checkpoint to resume from, or that there is none.

    >>> interrupt_advice(argparse.Namespace(out="/nonexistent/run.npz"))
    '; no checkpoint was written yet, so there is nothing to resume: rerun the same command to start again'
    """
    from ..numerics.md.checkpoint import default_checkpoint_path

    checkpoint = default_checkpoint_path(args.out)
    if os.path.exists(checkpoint):
        return f"; checkpoint {checkpoint} kept: rerun with --resume"
    return "; no checkpoint was written yet, so there is nothing to resume: rerun the same command to start again"


def run(args: argparse.Namespace) -> int:
    try:
        return _run(args)
    except ValueError as exc:  # one line, every field the library names written as a flag
        raise ValueError(flagged(str(exc).splitlines()[0] if str(exc) else type(exc).__name__)) from None


def _run(args: argparse.Namespace) -> int:
    from ..numerics.md import protocol
    from ..numerics.md.engines import EngineError, engine_class, kernel_from_environment, mpi_ranks_phrase
    from ..numerics.md.initial import load_initial
    from ..numerics.md.parameters import SimulationParameters
    from ..numerics.md.result import RelaxationError

    args = library_defaults(args)  # the flags not given: the library's defaults for the engine
    growth = growth_options(args, simulate=True)  # the growth flags, checked before anything is read
    check_sphere_radius_flags(args, growth)
    kernel = kernel_from_environment()  # ODDGROWTH_KERNEL, read once here and passed down
    engine = engine_class(args.engine)
    if not engine.available():
        print(f"oddgrowth: error: {engine.missing_extra}", file=sys.stderr)
        return 2
    caps = engine.capabilities
    n = args.N
    if args.initial is not None:
        if not os.path.exists(args.initial):
            raise OSError(f"--initial={args.initial!r} does not exist")
        positions, _radii, _rc, _center = load_initial(args.initial)  # errors name the file
        if n is None:
            n = positions.shape[0]
    if n is None:
        raise ValueError("--N is required (>= 2) unless --initial is given")
    for name in ("progress_interval", "checkpoint_interval"):
        value = getattr(args, name)
        if not (math.isfinite(value) and value >= 0):  # 0: at every opportunity
            raise ValueError(f"{name}={value!r} must be a finite number of seconds >= 0")
    if args.pressure is None and args.initial is None:
        raise ValueError("--pressure is required (> 0) unless --initial is given")
    if args.checkpoint_interval is not None and not args.checkpoint_interval >= 0:
        raise ValueError(f"--checkpoint-interval={args.checkpoint_interval!r} must be >= 0")
    params = SimulationParameters(
        N=n,
        pressure=args.pressure,
        seed=args.seed,
        R=args.R,
        **({} if args.R_ratio is None else {"R_ratio": args.R_ratio}),  # not given: the library's default
        growth=growth,
        f_tol=args.f_tol,
        relax=args.relax,
        growth_exponent=args.growth_exponent,
        wall_convention=args.wall_convention,
        Kn=args.Kn,
        gamma_n=args.gamma_n,
        dt=args.dt,
        fire_dt_max=args.fire_dt_max,
        drag=args.drag,
        pressure_rtol=args.pressure_rtol,
        initial_packing_fraction=args.initial_packing_fraction,
        first_packing_fraction=args.first_packing_fraction or None,
        max_iterations=args.max_iterations,
        engine=args.engine,
        mpi_ranks=args.mpi_ranks,
        compression=args.compression,
    )
    try:
        with _progress_on_stderr(enabled=not args.quiet):
            summary = protocol.simulate(params, args.out, resume=args.resume, initial=args.initial,
                                        checkpoint_interval=args.checkpoint_interval,
                                        progress_interval=args.progress_interval, kernel=kernel)
    except EngineError as exc:  # the LAMMPS engine's LammpsError among them
        print(f"oddgrowth: error: {str(exc).splitlines()[0]}", file=sys.stderr)
        return 2
    except RelaxationError as exc:
        print(f"oddgrowth: error: not converged: {str(exc).splitlines()[0]} ({RESUME_HINT})", file=sys.stderr)
        if args.json:
            print(strict_dumps({"converged": False, "error": str(exc).splitlines()[0], "out": None}))
        return EXIT_NOT_CONVERGED
    summary["converged"] = True
    if args.json:
        print(strict_dumps(summary, sort_keys=True))
    else:
        rows = [
            ("out", summary["out"]),
            ("N", summary["N"]),
            ("r_out (container radius)", f"{summary['r_out']:.6g} (length, the units of the grain radii)"),
            ("R (sphere of the growth)", f"{summary['R']:.6g} (length)") if params.growth is None
            else ("growth field", f"{summary['growth_json']} (lengths as the radii)"),
            ("pressure before / after", f"{summary['pressure_before']:.6g} / {summary['pressure_after']:.6g} "
             "(contact virial, force/length)"),
            ("max |F| before / after", f"{summary['max_force_before']:.3e} / {summary['max_force_after']:.3e} "
             "(force; Kn, mass in the NPZ)"),
            ("relax method", summary["relax_method"]),
            ("engine compress / relax", f"{summary['engine_compress']} / {summary['engine_relax']}"
             + (f" ({mpi_ranks_phrase(summary['mpi_ranks'])})" if caps.max_mpi_ranks > 1 else "")),
            ("compression", summary["compression_method"]),
            ("iterations compress / after", f"{summary['iterations_compress']} / {summary['iterations_after']}"),
            ("area ratio", f"{summary['area_ratio']:.8f} (sum R_after^2 / sum R_before^2)"),
            ("wall time total [s]", f"{summary['wall_time_total']:.1f}"),
        ]
        width = max(len(k) for k, _ in rows)
        for key, value in rows:
            print(f"{key:<{width}}  {value}")
    return 0
