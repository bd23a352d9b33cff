"""The output NPZ of a run: its keys, how they are built, and the atomic writer.

Keys (:data:`OUTPUT_KEYS`; lengths in disk-radius units, ``Kn = 2000``):

- ``format_version`` (int): :data:`FORMAT_VERSION`.
- ``positions_before``, ``positions_after`` ``[N, 2]``: relaxed centres before and after growth,
  in the caller's frame (``center`` added); ``radii_before``, ``radii_after`` ``[N]``.
- ``center`` ``[2]``, ``r_out`` (container radius at growth), ``r_out_nominal`` (``75 sqrt(N/15000)``).
- Growth: ``growth`` (the field's name, :data:`~oddgrowth.theory.growth.FIELDS`: ``sphere``, ``gaussian``,
  ``inclusion``), ``growth_json`` (the field as grown: its name and parameters, e.g.
  ``{"R": 161.7, "amplitude": 1.0, "name": "sphere"}``, :func:`~oddgrowth.theory.growth.field_from_json`; its
  disk is ``r_out``), ``R`` (the sphere's radius; NaN for a field without one), ``c`` (the sphere's
  ``sqrt(4 - (r_out/R)^2)``; NaN for a field without one), ``growth_exponent``, ``growth_factors`` ``[N]``,
  ``area_ratio`` (``sum R'^2 / sum R^2``), ``R_ratio`` (NaN when ``R`` was given or the field has no ``R``).
  Every run records ``growth`` and ``growth_json``, the paper's sphere included; a file without them (written
  before growth fields existed) is the paper's sphere of radius ``R``.
- Force law: ``wall_convention``, ``Kn``, ``gamma_n``, ``mass``.
- State: ``pressure_target`` (NaN with an initial file and no pressure), ``pressure_before``, ``pressure_after``
  (contact virial), ``wall_pressure_before``, ``wall_pressure_after``,
  ``packing_fraction_before``, ``packing_fraction_after``, ``max_force_before``, ``max_force_after``
  (``max_i |F_i|``), ``converged_before``, ``converged_after``; ``unjammed_after`` (:func:`unjammed`: the pressure
  after growth is below the lowest one ``f_tol`` resolves, :func:`.parameters.lowest_pressure` of the grown radii:
  the packing lost its contacts on growth, and its displacements are a rearrangement, not an elastic response).
- Engine: ``engine`` (``numpy`` or ``lammps``), ``mpi_ranks`` (MPI ranks of the LAMMPS engine, 1 for numpy);
  the engine that ran each phase: ``engine_compress`` (the one that jammed the packing: the engine itself when it
  compresses, :attr:`~.engines.Capabilities.compresses`, or relaxed the initial file; ``numpy`` for an engine whose
  compression runs in the numpy barostat), ``engine_relax`` (the relaxation after growth: the engine);
  ``compression_method``, the compression that jammed the packing (:func:`compression_method`: ``"barostat"``,
  ``"barostat, then search"`` when the barostat ended outside ``pressure_rtol`` and the root search finished,
  ``"search"``, ``"<engine> search"`` for an engine that compresses by itself, ``"none"`` for an initial file
  relaxed as it is); ``parameters_json``'s ``compression`` is what was asked for.
- Work: ``relax_method``, ``iterations_compress``, ``iterations_before``, ``iterations_after``,
  ``compression_evaluations``, ``compress_phis``, ``compress_pressures``, ``compress_iterations`` and
  ``compress_tight`` (the root search: packing fraction, relaxed pressure, relaxation iterations of
  every evaluation, and whether it was relaxed to ``f_tol`` or only loosely), ``initial_compressed``
  (True when an initial file at another pressure was compressed to ``pressure_target``),
  ``wall_time_place``, ``wall_time_compress``, ``wall_time_grow``, ``wall_time_relax``,
  ``wall_time_total`` (seconds, summed over resumes; an interrupted phase counts up to its last checkpoint).
- Parameters: ``seed``, ``N``, ``f_tol``, ``dt``, ``fire_dt_max`` (FIRE's largest step, from the pressure
  unless given; NaN for the LAMMPS engine, which runs no FIRE), ``drag``, ``skin``, ``pressure_rtol``,
  ``initial_packing_fraction``, ``bracket_step``, ``first_packing_fraction`` (NaN: none),
  ``radius_values``, ``max_iterations`` (-1: the method's default), ``initial_file`` (empty without
  one), ``parameters_json`` (all of them).
"""

from __future__ import annotations

import json
import math
import os
from typing import TYPE_CHECKING

import numpy as np

from ..._files import atomic_write
from . import packing
from .engines import Engine, engine_class
from .parameters import lowest_pressure

if TYPE_CHECKING:
    from .forces import Disks
    from .result import RelaxResult
    from .run_state import RunState

__all__ = ["FORMAT_VERSION", "OUTPUT_KEYS", "compression_method", "output_arrays", "summary", "unjammed",
           "write_npz_atomic"]

FORMAT_VERSION = 1
#: Keys of the output NPZ (documented in the module docstring).
OUTPUT_KEYS = (
    "format_version", "positions_before", "positions_after", "radii_before", "radii_after", "center", "r_out",
    "R", "c", "growth_exponent", "growth_factors", "area_ratio", "wall_convention", "Kn", "gamma_n", "mass",
    "pressure_target", "pressure_before", "pressure_after", "wall_pressure_before", "wall_pressure_after",
    "packing_fraction_before", "packing_fraction_after", "max_force_before", "max_force_after",
    "converged_before", "converged_after", "unjammed_after", "relax_method", "iterations_compress", "iterations_before",
    "iterations_after", "compression_evaluations", "compress_phis", "compress_pressures",
    "compress_iterations", "compress_tight", "initial_compressed",
    "wall_time_place", "wall_time_compress", "wall_time_grow", "wall_time_relax", "wall_time_total",
    "seed", "N", "f_tol", "R_ratio", "dt", "fire_dt_max", "drag", "skin", "pressure_rtol", "initial_packing_fraction",
    "bracket_step", "first_packing_fraction", "radius_values", "max_iterations", "initial_file", "r_out_nominal",
    "parameters_json", "engine", "mpi_ranks", "growth", "growth_json", "engine_compress", "engine_relax",
    "compression_method",
)


def write_npz_atomic(path, arrays: dict) -> None:
    """``np.savez`` through :func:`oddgrowth._files.atomic_write` (temporary file, fsync, rename).

    Examples
    --------
    >>> import os, tempfile
    >>> path = os.path.join(tempfile.mkdtemp(), "a.npz")
    >>> write_npz_atomic(path, {"x": np.arange(3)})
    >>> np.load(path)["x"].tolist()
    [0, 1, 2]
    """
    with atomic_write(os.fspath(path), "wb") as fh:
        np.savez(fh, **arrays)


def output_arrays(run: RunState, disks: Disks, res: RelaxResult, pressure: float, p_wall: float) -> dict:
    """The arrays of :data:`OUTPUT_KEYS` for a finished run (``disks``, ``res``: after growth)."""
    p = run.params
    b = run.before
    comp = run.compression
    wt = run.wall_times
    # the field as grown (a checkpoint written before growth fields existed: the paper's sphere of radius R)
    growth_json = b.get("growth_json") or json.dumps({"name": "sphere", "R": float(b["R"]), "amplitude": 1.0},
                                                     sort_keys=True)
    scale_free = p.R is None and not math.isnan(float(b["R"]))  # R = R_ratio r_out
    return {
        "format_version": np.int64(FORMAT_VERSION),
        "positions_before": b["positions_before"] + run.center,
        "positions_after": res.positions + run.center,
        "radii_before": run.radii,
        "radii_after": b["radii_after"],
        "center": run.center,
        "r_out": np.float64(run.container_radius),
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
        "unjammed_after": np.bool_(unjammed(pressure, p.f_tol, b["radii_after"])),
        "relax_method": np.str_(p.relax),
        "iterations_compress": np.int64(run.iterations_compress),
        "iterations_before": np.int64(run.iterations_before),
        "iterations_after": np.int64(res.iterations),
        "compression_evaluations": np.int64(0 if comp is None else len(comp.phis)),
        "compress_phis": np.array([] if comp is None else comp.phis, dtype=float),
        "compress_pressures": np.array([] if comp is None else comp.pressures, dtype=float),
        "compress_iterations": np.array([] if comp is None else comp.iterations, dtype=np.int64),
        "compress_tight": np.array([] if comp is None else comp.tight, dtype=bool),
        "initial_compressed": np.bool_(bool(run.initial_file) and comp is not None),
        "wall_time_place": np.float64(wt["place"]),
        "wall_time_compress": np.float64(wt["compress"]),
        "wall_time_grow": np.float64(wt["grow"]),
        "wall_time_relax": np.float64(wt["relax"]),
        "wall_time_total": np.float64(sum(wt.values())),
        "seed": np.int64(p.seed),
        "N": np.int64(p.N),
        "f_tol": np.float64(p.f_tol),
        "R_ratio": np.float64(p.R_ratio if scale_free else np.nan),
        "dt": np.float64(p.dt),
        "fire_dt_max": np.float64(p.fire_parameters().dt_max if engine_class(p.engine).capabilities.fire_step
                                  else np.nan),
        "drag": np.float64(p.drag),
        "skin": np.float64(p.skin),
        "pressure_rtol": np.float64(p.pressure_rtol),
        "initial_packing_fraction": np.float64(p.initial_packing_fraction),
        "bracket_step": np.float64(p.bracket_step),
        "first_packing_fraction": np.float64(np.nan if p.first_packing_fraction is None
                                             else p.first_packing_fraction),
        "radius_values": np.array(p.radius_values, dtype=float),
        "max_iterations": np.int64(-1 if p.max_iterations is None else p.max_iterations),
        "initial_file": np.str_(run.initial_file),
        "r_out_nominal": np.float64(packing.nominal_r_out(p.N)),
        "parameters_json": np.str_(p.to_json()),
        "engine": np.str_(p.engine),
        "mpi_ranks": np.int64(p.mpi_ranks),
        "growth": np.str_(json.loads(growth_json)["name"]),
        "growth_json": np.str_(growth_json),
        "engine_compress": np.str_(p.engine if engine_class(p.engine).capabilities.compresses or comp is None
                                   else "numpy"),
        "engine_relax": np.str_(p.engine),
        "compression_method": np.str_(compression_method(p, comp)),
    }


def unjammed(pressure: float, f_tol: float, radii) -> bool:
    """True when ``pressure`` is below the lowest pressure ``f_tol`` resolves for ``radii``
    (:func:`.parameters.lowest_pressure`: a mean contact force under 100 ``f_tol``): a packing "relaxed" to
    ``max|F| < f_tol`` at such a pressure has lost its contact network rather than balanced it.

    Examples
    --------
    >>> unjammed(3e-9, 1e-6, [0.4, 0.5, 0.6, 0.7]), unjammed(0.004, 1e-6, [0.4, 0.5, 0.6, 0.7])
    (True, False)
    """
    return bool(pressure < lowest_pressure(f_tol, np.asarray(radii, dtype=float)))


def compression_method(params, comp) -> str:
    """The compression that ran (the output's ``compression_method``), from the parameters and the compression
    history ``comp`` (None: an initial file relaxed as it is).

    The barostat (:func:`.compression.barostat_compress`) records one evaluation; more mean the root search went on
    from its packing.

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from oddgrowth.numerics.md.parameters import SimulationParameters
    >>> p = SimulationParameters(N=100, pressure=0.5)
    >>> [compression_method(p, c) for c in (None, SimpleNamespace(phis=[0.84]), SimpleNamespace(phis=[0.84, 0.85]))]
    ['none', 'barostat', 'barostat, then search']
    """
    if comp is None:
        return "none"
    if engine_class(params.engine).compress is not Engine.compress:  # the engine jams by itself (LAMMPS)
        return f"{params.engine} search"
    if params.compression == "barostat":
        return "barostat" if len(comp.phis) <= 1 else "barostat, then search"
    return "search"


def summary(arrays: dict) -> dict:
    """The scalar entries of an output (JSON-serialisable), without ``parameters_json``.

    Examples
    --------
    >>> summary({"N": np.int64(3), "positions_after": np.zeros((3, 2)), "parameters_json": np.str_("{}")})
    {'N': 3}
    """
    out = {}
    for key, value in arrays.items():
        if key == "parameters_json":
            continue
        if isinstance(value, np.generic) or (isinstance(value, np.ndarray) and value.ndim == 0):
            out[key] = value.item()
    return out
