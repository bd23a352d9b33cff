r"""The whole simulation of paper App. D: place, compress, relax, grow, relax, save.

Phases (each a function of its own module):

1. ``place``    -- :func:`.packing.place_random` (seeded, ``default_rng(seed)``);
2. ``compress`` -- affine compression with root finding on the packing fraction
   (:mod:`.packing`), every evaluation relaxed to ``f_tol``, until the
   contact-virial pressure is within ``pressure_rtol`` of the target;
3. ``grow``     -- :func:`.growth.grow` with ``R = R_ratio * r_out`` (``r_out``
   the container radius after compression) unless ``R`` is given;
4. ``relax``    -- relaxation of the grown packing to ``f_tol``;
5. ``save``     -- the NPZ of :data:`OUTPUT_KEYS`, written atomically.

With ``initial=`` (an NPZ holding ``positions``, ``radii``,
``container_radius`` [, ``center``], or an output of this module, whose
``positions_before``, ``radii_before``, ``r_out``, ``center`` are used) steps
1-2 are replaced by a relaxation of the given packing under this engine's
force law (zero iterations if it is already within ``f_tol``).

**Checkpoints.**  Every ``checkpoint_interval`` seconds of wall time and at
every phase boundary the complete state is written (atomically) to the
checkpoint file: phase, compression history, the last relaxed packing and
the relaxer's full state including its neighbour list.  Every step is a
deterministic function of that state (no random numbers after placement, and
the neighbour list fixes the order of every force sum), so a run resumed
from any checkpoint ends bitwise identical to an uninterrupted run.  The
checkpoint is removed after the output is written.

A relaxation that hits its iteration limit raises
:class:`~oddgrowth.numerics.md.relax.RelaxationError`; nothing is saved as
relaxed (the checkpoint stays, so the run can be resumed with a larger limit).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from ...theory import validate
from . import forces, growth, neighbors, packing, relax
from .relax import RelaxationError

__all__ = ["FORMAT_VERSION", "OUTPUT_KEYS", "SimulationParameters", "simulate", "load_initial", "write_npz_atomic",
           "default_checkpoint_path"]

FORMAT_VERSION = 1
#: Keys of the output NPZ (documented in docs/md_readme_section.md).
OUTPUT_KEYS = (
    "format_version", "positions_before", "positions_after", "radii_before", "radii_after", "center", "r_out",
    "R", "c", "growth_exponent", "growth_factors", "area_ratio", "wall_convention", "Kn", "gamma_n", "mass",
    "pressure_target", "pressure_before", "pressure_after", "wall_pressure_before", "wall_pressure_after",
    "packing_fraction_before", "packing_fraction_after", "max_force_before", "max_force_after",
    "converged_before", "converged_after", "relax_method", "iterations_compress", "iterations_before",
    "iterations_after", "compression_evaluations", "compress_phis", "compress_pressures",
    "wall_time_place", "wall_time_compress", "wall_time_grow", "wall_time_relax", "wall_time_total",
    "seed", "N", "f_tol", "R_ratio", "dt", "drag", "skin", "pressure_rtol", "initial_packing_fraction",
    "bracket_step", "radius_values", "max_iterations", "initial_file", "r_out_nominal", "parameters_json",
)
#: Default relaxation method: the fastest to a converged growth response in BENCHMARKS.md.
DEFAULT_METHOD = "newton"


@dataclass(frozen=True)
class SimulationParameters:
    """Everything that determines a run (validated once).

    ``R`` (sphere radius of the growth field) wins over ``R_ratio`` (``R / r_out``
    with ``r_out`` the container radius at growth; paper 450/75 = 6).
    ``max_iterations`` is per relaxation (None: the method's default).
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
    Kn: float = forces.KN_PAPER
    gamma_n: float = forces.GAMMA_N_PAPER
    mass: float = 1.0
    dt: float = 0.01
    drag: float = 0.0
    skin: float = neighbors.DEFAULT_SKIN
    pressure_rtol: float = 1e-2
    initial_packing_fraction: float = packing.DEFAULT_INITIAL_PACKING_FRACTION
    bracket_step: float = 0.02
    max_iterations: int | None = None
    max_compression_steps: int = 200
    radius_values: tuple = packing.PAPER_RADII

    def __post_init__(self):
        if isinstance(self.N, bool) or int(self.N) != self.N or self.N < 2:
            raise ValueError(f"N={self.N!r} must be an integer >= 2")
        object.__setattr__(self, "N", int(self.N))
        if self.pressure is not None:
            validate.positive("pressure", self.pressure)
        if isinstance(self.seed, bool) or int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed={self.seed!r} must be an integer >= 0")
        if self.R is not None:
            R = validate.positive("R", self.R)
            r_nom = packing.nominal_r_out(self.N)
            if not R > r_nom / 2:
                raise ValueError(f"R={R!r} must be > r_out/2 (r_out ~ {r_nom:.4g} for N={self.N})")
        elif not validate.real_scalar("R_ratio", self.R_ratio) > 0.5:
            raise ValueError(f"R_ratio={self.R_ratio!r} must be > 0.5 (R > r_out/2)")
        relax.check_f_tol(self.f_tol)
        if self.relax not in relax.METHODS:
            raise ValueError(f"relax={self.relax!r} is not one of {list(relax.METHODS)}")
        validate.real_scalar("growth_exponent", self.growth_exponent)
        if self.wall_convention not in forces.WALL_CONVENTIONS:
            raise ValueError(f"wall_convention={self.wall_convention!r} is not one of {sorted(forces.WALL_CONVENTIONS)}")
        validate.positive("Kn", self.Kn)
        validate.non_negative("gamma_n", self.gamma_n)
        validate.positive("mass", self.mass)
        validate.positive("dt", self.dt)
        validate.non_negative("drag", self.drag)
        validate.positive("skin", self.skin)
        validate.open_interval("pressure_rtol", self.pressure_rtol, 0.0, 1.0)
        validate.open_interval("initial_packing_fraction", self.initial_packing_fraction, 0.0, 0.6)
        validate.open_interval("bracket_step", self.bracket_step, 0.0, 0.5)
        if self.max_iterations is not None:
            relax.check_max_iterations(self.max_iterations)
        values = tuple(float(v) for v in np.atleast_1d(self.radius_values))
        if not values or not all(math.isfinite(v) and v > 0 for v in values):
            raise ValueError(f"radius_values={list(values)!r} must all be finite and > 0")
        object.__setattr__(self, "radius_values", values)

    def to_json(self) -> str:
        return json.dumps(asdict(self), sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "SimulationParameters":
        data = json.loads(text)
        data["radius_values"] = tuple(data["radius_values"])
        return cls(**{f.name: data[f.name] for f in fields(cls) if f.name in data})

    def resume_key(self) -> dict:
        """The parameters a checkpoint must share with a resumed run (not the iteration limit)."""
        d = asdict(self)
        d.pop("max_iterations")
        return d


# ---------------------------------------------------------------- files


def write_npz_atomic(path, arrays: dict) -> None:
    """``np.savez`` to a temporary file in the same folder, fsync, then ``os.replace``."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    # os.open with mode 0o666 (not mkstemp's 0o600) so that the file gets the user's umask.
    tmp = os.path.join(folder, f".{os.path.basename(path)}.{os.getpid()}.{os.urandom(4).hex()}.npz.tmp")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def default_checkpoint_path(out) -> str:
    return os.fspath(out) + ".checkpoint.npz"


def load_initial(path):
    """Read a relaxed packing: ``(positions [n,2], radii [n], container_radius, center [2])``.

    Accepts ``positions``, ``radii``, ``container_radius`` (optional ``center``,
    default the origin) or an output of :func:`simulate` (``positions_before``,
    ``radii_before``, ``r_out``, ``center``).
    """
    with np.load(path, allow_pickle=False) as f:
        keys = set(f.files)
        if {"positions", "radii", "container_radius"} <= keys:
            positions, radii, rc = f["positions"], f["radii"], f["container_radius"]
        elif {"positions_before", "radii_before", "r_out"} <= keys:
            positions, radii, rc = f["positions_before"], f["radii_before"], f["r_out"]
        else:
            raise ValueError(f"initial={os.fspath(path)!r} lacks the keys positions, radii, container_radius "
                             f"(or positions_before, radii_before, r_out); it has {sorted(keys)}")
        center = np.array(f["center"], dtype=float) if "center" in keys else np.zeros(2)
    positions = np.array(positions, dtype=float)
    radii = np.array(radii, dtype=float)
    rc = float(np.asarray(rc))
    if positions.ndim != 2 or positions.shape[1] != 2 or radii.shape != (positions.shape[0],):
        raise ValueError(f"initial={os.fspath(path)!r}: positions {positions.shape} and radii {radii.shape} "
                         "must be [n, 2] and [n]")
    if center.shape != (2,):
        raise ValueError(f"initial={os.fspath(path)!r}: center has shape {center.shape}, expected (2,)")
    return positions, radii, rc, center


# ---------------------------------------------------------------- the run


@dataclass
class _Context:
    """Mutable bookkeeping of one run (never global)."""

    params: SimulationParameters
    phase: str = "place"
    positions: np.ndarray | None = None  # last relaxed packing (centred frame)
    radii: np.ndarray | None = None
    container_radius: float = float("nan")
    center: np.ndarray = field(default_factory=lambda: np.zeros(2))
    current_phi: float = float("nan")
    compression: packing.CompressionState | None = None
    relax_state: object = None
    iterations_compress: int = 0
    iterations_before: int = 0
    before: dict = field(default_factory=dict)
    wall_times: dict = field(default_factory=lambda: {"place": 0.0, "compress": 0.0, "grow": 0.0, "relax": 0.0})
    initial_file: str = ""

    def to_arrays(self) -> dict:
        out = {
            "ckpt_parameters_json": np.str_(self.params.to_json()),
            "ckpt_phase": np.str_(self.phase),
            "ckpt_positions": self.positions,
            "ckpt_radii": self.radii,
            "ckpt_container_radius": np.float64(self.container_radius),
            "ckpt_center": self.center,
            "ckpt_current_phi": np.float64(self.current_phi),
            "ckpt_iterations_compress": np.int64(self.iterations_compress),
            "ckpt_iterations_before": np.int64(self.iterations_before),
            "ckpt_wall_times_json": np.str_(json.dumps(self.wall_times)),
            "ckpt_before_json": np.str_(json.dumps({k: v for k, v in self.before.items() if np.ndim(v) == 0})),
            "ckpt_initial_file": np.str_(self.initial_file),
        }
        for k, v in self.before.items():
            if np.ndim(v) > 0:
                out["ckpt_before_" + k] = v
        if self.compression is not None:
            out.update(self.compression.to_arrays())
            out["compress_target"] = np.float64(self.compression.target)
        if self.relax_state is not None:
            out.update(self.relax_state.to_arrays())
        return out

    @classmethod
    def from_arrays(cls, a, params: SimulationParameters) -> "_Context":
        ctx = cls(params)
        ctx.phase = str(a["ckpt_phase"])
        ctx.positions = np.array(a["ckpt_positions"], dtype=float)
        ctx.radii = np.array(a["ckpt_radii"], dtype=float)
        ctx.container_radius = float(a["ckpt_container_radius"])
        ctx.center = np.array(a["ckpt_center"], dtype=float)
        ctx.current_phi = float(a["ckpt_current_phi"])
        ctx.iterations_compress = int(a["ckpt_iterations_compress"])
        ctx.iterations_before = int(a["ckpt_iterations_before"])
        ctx.wall_times = json.loads(str(a["ckpt_wall_times_json"]))
        ctx.before = json.loads(str(a["ckpt_before_json"]))
        ctx.initial_file = str(a["ckpt_initial_file"])
        for k in a.files:
            if k.startswith("ckpt_before_") and k != "ckpt_before_json":
                ctx.before[k[len("ckpt_before_"):]] = np.array(a[k])
        if "compress_phis" in a.files:
            ctx.compression = packing.CompressionState(
                float(a["compress_target"]), params.pressure_rtol, params.bracket_step,
                [float(x) for x in a["compress_phis"]], [float(x) for x in a["compress_pressures"]])
        if "relax_kind" in a.files:
            ctx.relax_state = relax.state_from_arrays(a)
        return ctx


class _Clock:
    """Checkpoint and progress timing (monotonic wall clock)."""

    def __init__(self, checkpoint_interval, progress_interval):
        self.checkpoint_interval = checkpoint_interval
        self.progress_interval = progress_interval
        now = time.monotonic()
        self.last_checkpoint = now
        self.last_progress = now


def _disks(ctx: _Context, radii=None) -> forces.Disks:
    p = ctx.params
    return forces.Disks(ctx.radii if radii is None else radii, ctx.container_radius, p.Kn, p.gamma_n, p.mass,
                        p.wall_convention)


def _relax(ctx, disks, positions, label, clock, save, log):
    """Relax with the run's method, resuming ``ctx.relax_state`` if set; checkpoints via ``save``."""
    p = ctx.params
    t0 = time.monotonic()

    def callback(state):
        ctx.relax_state = state
        now = time.monotonic()
        if clock.checkpoint_interval is not None and now - clock.last_checkpoint >= clock.checkpoint_interval:
            save()
            clock.last_checkpoint = time.monotonic()
        if log is not None and now - clock.progress_interval >= clock.last_progress:
            clock.last_progress = now
            p_now, _pw = forces.pressures(state.positions, disks, state.nlist)
            fmax = forces.max_particle_force(state.forces)
            rate = state.iteration / max(now - t0, 1e-9)
            log(f"{label}: iteration {state.iteration}, max|F| {fmax:.3e} (target {p.f_tol:.1e}), "
                f"P {p_now:.4g}, {rate:.0f} it/s")

    result = relax.run(p.relax, positions, disks, p.f_tol, p.max_iterations, state=ctx.relax_state,
                       callback=callback, dt=p.dt, drag=p.drag, skin=p.skin)
    ctx.relax_state = result.state
    if not result.converged:
        save()
        raise RelaxationError(
            f"{label}: relaxation ({p.relax}) did not converge in {result.iterations} iterations "
            f"(max|F| = {result.max_force:.3e} >= f_tol = {p.f_tol:.1e}); checkpoint kept, rerun with "
            "--resume and a larger --max-iterations", result)
    ctx.relax_state = None
    return result


def simulate(params: SimulationParameters, out, *, resume: bool = False, initial=None, checkpoint=None,
             checkpoint_interval: float | None = 60.0, progress_interval: float = 10.0, log=None) -> dict:
    """Run the protocol and write ``out`` (NPZ); return a summary dict (JSON-serialisable).

    Parameters
    ----------
    params : SimulationParameters
    out : path
    resume : bool
        Continue from ``checkpoint`` if it exists (else start afresh).
    initial : path, optional
        Relaxed packing to grow (skips placement and compression).
    checkpoint : path, optional
        Default ``out + ".checkpoint.npz"``.
    checkpoint_interval : float or None
        Seconds of wall time between checkpoints (None: only at phase boundaries).
    progress_interval : float
        Seconds between progress lines to ``log`` (a callable taking a str; None: silent).

    Raises
    ------
    RelaxationError
        A relaxation hit ``max_iterations``.
    """
    out = os.fspath(out)
    checkpoint = default_checkpoint_path(out) if checkpoint is None else os.fspath(checkpoint)
    out_dir = os.path.dirname(os.path.abspath(out))
    if not os.path.isdir(out_dir):
        raise OSError(f"out={out!r}: folder {out_dir!r} does not exist")
    clock = _Clock(checkpoint_interval, progress_interval)
    ctx = None
    if resume and os.path.exists(checkpoint):
        with np.load(checkpoint, allow_pickle=False) as a:
            saved = SimulationParameters.from_json(str(a["ckpt_parameters_json"]))
            if saved.resume_key() != params.resume_key():
                diff = sorted(k for k, v in params.resume_key().items() if saved.resume_key()[k] != v)
                raise ValueError(f"checkpoint {checkpoint!r} was written with different parameters ({', '.join(diff)})")
            ctx = _Context.from_arrays(a, params)
        if log:
            log(f"resuming from {checkpoint} (phase {ctx.phase})")
    elif resume and log:
        log(f"no checkpoint {checkpoint}; starting afresh")
    if ctx is None:
        ctx = _Context(params)

    def save():
        write_npz_atomic(checkpoint, ctx.to_arrays())

    def timed(phase, t0):
        ctx.wall_times[phase] += time.monotonic() - t0

    p = params
    if initial is None and p.pressure is None:
        raise ValueError("pressure=None: a target pressure (> 0) is required unless initial is given")
    if ctx.phase == "place":
        t0 = time.monotonic()
        if initial is not None:
            positions, radii, rc, center = load_initial(initial)
            if positions.shape[0] != p.N:
                raise ValueError(f"N={p.N} differs from the {positions.shape[0]} disks in initial={os.fspath(initial)!r}")
            ctx.positions, ctx.radii, ctx.container_radius = positions - center, radii, rc
            ctx.center, ctx.initial_file = center, os.fspath(initial)
            _disks(ctx)  # validates radii and container
            ctx.phase = "initial_relax"
        else:
            ctx.radii = packing.radii_cycle(p.N, p.radius_values)
            rng = np.random.default_rng(p.seed)
            ctx.positions, ctx.container_radius = packing.place_random(ctx.radii, p.initial_packing_fraction, rng)
            ctx.compression = packing.CompressionState(p.pressure, p.pressure_rtol, p.bracket_step)
            ctx.current_phi = float(np.sum(ctx.radii**2) / ctx.container_radius**2)
            ctx.phase = "compress"
        timed("place", t0)
        if log:
            log(f"placed {p.N} disks in a container of radius {ctx.container_radius:.4g}")
        save()

    if ctx.phase == "initial_relax":
        t0 = time.monotonic()
        disks = _disks(ctx)
        res = _relax(ctx, disks, ctx.positions, "initial packing", clock, save, log)
        ctx.positions = res.positions
        ctx.iterations_before = res.iterations
        _finish_before(ctx, disks, res)
        timed("compress", t0)
        save()

    if ctx.phase == "compress":
        t0 = time.monotonic()
        comp = ctx.compression
        while True:
            disks = _disks(ctx)
            if ctx.relax_state is None:  # a new evaluation: rescale the last relaxed packing
                start, disks = packing.rescale(ctx.positions, disks, ctx.current_phi)
            else:
                disks = disks.with_container_radius(packing.container_radius_for(ctx.radii, ctx.current_phi))
                start = None
            res = _relax(ctx, disks, start, f"compress phi={ctx.current_phi:.5f}", clock, save, log)
            ctx.iterations_compress += res.iterations
            ctx.positions, ctx.container_radius = res.positions, disks.container_radius
            pressure, _pw = forces.pressures(res.positions, disks, res.state.nlist)
            comp.record(ctx.current_phi, pressure)
            if log:
                log(f"compress: phi {ctx.current_phi:.5f} -> P {pressure:.5g} (target {p.pressure:g}), "
                    f"{res.iterations} iterations")
            if comp.converged():
                ctx.iterations_before = res.iterations
                _finish_before(ctx, disks, res)
                break
            if len(comp.phis) >= p.max_compression_steps:
                save()
                raise RelaxationError(f"compression did not reach P={p.pressure:g} within rtol {p.pressure_rtol:g} "
                                      f"in {len(comp.phis)} steps (last P={pressure:.5g})")
            ctx.current_phi = packing.next_packing_fraction(comp)
            if not 0 < ctx.current_phi < 1:
                raise RelaxationError(f"compression asked for packing fraction {ctx.current_phi:.4g} outside (0, 1)")
            save()
        timed("compress", t0)
        save()

    if ctx.phase == "grow":
        t0 = time.monotonic()
        r_out = ctx.container_radius
        R = p.R if p.R is not None else p.R_ratio * r_out
        g = growth.grow(ctx.positions, ctx.radii, R, r_out, p.growth_exponent)
        ctx.before.update(R=float(R), c=g.c, area_ratio=g.area_ratio, growth_factors=g.factors,
                          radii_after=g.radii)
        ctx.phase = "relax"
        timed("grow", t0)
        if log:
            log(f"grow: R {R:.5g}, r_out {r_out:.5g}, c {g.c:.6f}, area ratio {g.area_ratio:.6f}")
        save()

    if ctx.phase == "relax":
        t0 = time.monotonic()
        disks = _disks(ctx, ctx.before["radii_after"])
        res = _relax(ctx, disks, ctx.positions, "relax after growth", clock, save, log)
        timed("relax", t0)
        pressure, p_wall = forces.pressures(res.positions, disks, res.state.nlist)
        arrays = _output(ctx, disks, res, pressure, p_wall)
        write_npz_atomic(out, arrays)
        if os.path.exists(checkpoint):
            os.unlink(checkpoint)
        summary = {k: (v.item() if isinstance(v, np.generic) or (isinstance(v, np.ndarray) and v.ndim == 0) else None)
                   for k, v in arrays.items()}
        summary = {k: v for k, v in summary.items() if v is not None and k != "parameters_json"}
        summary["out"] = out
        return summary
    raise RuntimeError(f"unknown phase {ctx.phase!r} in checkpoint")


def _finish_before(ctx, disks, res):
    pressure, p_wall = forces.pressures(res.positions, disks, res.state.nlist)
    ctx.before = {
        "positions_before": res.positions.copy(),
        "pressure_before": pressure,
        "wall_pressure_before": p_wall,
        "max_force_before": res.max_force,
        "converged_before": bool(res.converged),
        "packing_fraction_before": disks.packing_fraction(),
    }
    ctx.phase = "grow"


def _output(ctx, disks, res, pressure, p_wall) -> dict:
    p = ctx.params
    b = ctx.before
    comp = ctx.compression
    wt = ctx.wall_times
    return {
        "format_version": np.int64(FORMAT_VERSION),
        "positions_before": b["positions_before"] + ctx.center,
        "positions_after": res.positions + ctx.center,
        "radii_before": ctx.radii,
        "radii_after": b["radii_after"],
        "center": ctx.center,
        "r_out": np.float64(ctx.container_radius),
        "R": np.float64(b["R"]),
        "c": np.float64(b["c"]),
        "growth_exponent": np.float64(p.growth_exponent),
        "growth_factors": b["growth_factors"],
        "area_ratio": np.float64(b["area_ratio"]),
        "wall_convention": np.str_(p.wall_convention),
        "Kn": np.float64(p.Kn),
        "gamma_n": np.float64(p.gamma_n),
        "mass": np.float64(p.mass),
        "pressure_target": np.float64(np.nan if p.pressure is None else p.pressure),
        "pressure_before": np.float64(b["pressure_before"]),
        "pressure_after": np.float64(pressure),
        "wall_pressure_before": np.float64(b["wall_pressure_before"]),
        "wall_pressure_after": np.float64(p_wall),
        "packing_fraction_before": np.float64(b["packing_fraction_before"]),
        "packing_fraction_after": np.float64(disks.packing_fraction()),
        "max_force_before": np.float64(b["max_force_before"]),
        "max_force_after": np.float64(res.max_force),
        "converged_before": np.bool_(b["converged_before"]),
        "converged_after": np.bool_(res.converged),
        "relax_method": np.str_(p.relax),
        "iterations_compress": np.int64(ctx.iterations_compress),
        "iterations_before": np.int64(ctx.iterations_before),
        "iterations_after": np.int64(res.iterations),
        "compression_evaluations": np.int64(0 if comp is None else len(comp.phis)),
        "compress_phis": np.array([] if comp is None else comp.phis, dtype=float),
        "compress_pressures": np.array([] if comp is None else comp.pressures, dtype=float),
        "wall_time_place": np.float64(wt["place"]),
        "wall_time_compress": np.float64(wt["compress"]),
        "wall_time_grow": np.float64(wt["grow"]),
        "wall_time_relax": np.float64(wt["relax"]),
        "wall_time_total": np.float64(sum(wt.values())),
        "seed": np.int64(p.seed),
        "N": np.int64(p.N),
        "f_tol": np.float64(p.f_tol),
        "R_ratio": np.float64(np.nan if p.R is not None else p.R_ratio),
        "dt": np.float64(p.dt),
        "drag": np.float64(p.drag),
        "skin": np.float64(p.skin),
        "pressure_rtol": np.float64(p.pressure_rtol),
        "initial_packing_fraction": np.float64(p.initial_packing_fraction),
        "bracket_step": np.float64(p.bracket_step),
        "radius_values": np.array(p.radius_values, dtype=float),
        "max_iterations": np.int64(-1 if p.max_iterations is None else p.max_iterations),
        "initial_file": np.str_(ctx.initial_file),
        "r_out_nominal": np.float64(packing.nominal_r_out(p.N)),
        "parameters_json": np.str_(p.to_json()),
    }


def stderr_log(message: str) -> None:
    print(f"oddgrowth simulate: {message}", file=sys.stderr, flush=True)
