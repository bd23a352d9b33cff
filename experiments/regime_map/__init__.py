"""The regime map: when is the granular response to growth the linear, probe-independent, material one the paper
fits, and how does it scale with system size (issue 31).

:func:`regime_map` runs four studies (:mod:`.studies`) into one folder and tabulates them (:mod:`.tables`):

1. **Linear response**: the scaled sphere over amplitudes at R/r_out = 6 and the paper's sphere over R/r_out, on
   one jammed packing per pressure and seed; the response per unit growth strength ``d / max|phi - 1|`` collapses
   while it is linear.  The linear range per pressure is the largest strength whose every seed collapses; the
   runs there get the calibrated odd-versus-even test (:mod:`.calibration`).
2. **Probe independence**: the same packings grown by the sphere, a Gaussian bump (two widths) and an inflated
   inclusion at that strength: do the fitted ``(kappa, theta, nu)`` agree?
3. **Independent moduli**: each packing's bulk and shear moduli and ``nu = (B - G)/(B + G)`` from its own
   Hessian, beside the fitted elastic ``nu`` (both exponents).
4. **System size**: the sphere at that strength over ``N``: the fitted screening length in grain diameters and
   the tangential response against ``N``, with the slopes dipole screening and disorder alone predict.

Outputs in ``out``: the sweep's files (``runs/``, ``fits/``, ``sweep.csv``, ``sweep.json``), ``linear.csv``,
``linear_ranges.csv``, ``probes.csv``, ``moduli.csv``, ``size.csv``, ``regime_map.json`` (every table and
verdict), ``regime_map.md`` and the figures ``linear.png``, ``parameters.png``, ``probes.png``, ``size.png``.
The same call again resumes (every finished run and fit is kept).

Example (a CI-sized map, about a minute)::

    from oddgrowth.experiments.regime_map import regime_map
    result = regime_map("rm", mode="quick", linear_N=(200,), seeds=(1,), pressures=(2,), size_pressures=(2,),
                        amplitudes=(0.01, 1), R_ratios=(), growth_exponents=(0.5,), sizes=(120, 200))
    print(result.document["linear_ranges"])
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..._files import atomic_write
from ..._json import dump as strict_dump
from ..reproduction import default_workers
from ..sweeps import DEFAULT_PROGRESS_INTERVAL, FitOptions, SweepResult
from .studies import MODES, REFERENCE_R_RATIO, Config, config, linear_specs, probe_specs, size_specs
from .tables import (
    linear_ranges,
    linear_table,
    moduli_table,
    probe_consistency,
    probe_strengths,
    probe_table,
    size_table,
    size_trends,
)

__all__ = ["MODES", "OUTPUT_FILES", "RegimeMap", "config", "regime_map"]

#: The tables and documents :func:`regime_map` writes at the top of its folder (checked before any run).
TABLE_FILES = ("linear.csv", "linear_ranges.csv", "probes.csv", "moduli.csv", "size.csv")
DOCUMENT_FILES = ("regime_map.json", "regime_map.md")
FIGURE_FILES = ("linear.png", "parameters.png", "probes.png", "size.png")
OUTPUT_FILES = (*TABLE_FILES, *DOCUMENT_FILES, *FIGURE_FILES)
#: The fit options of the regime map under the caller's (which win): no null replicates of the odd-versus-even
#: test, which none of its tables uses (the probes compare fitted parameters, the size study the tangential
#: magnitude); they are most of a fit's cost (N = 2000: 7.2 s a fit with the default 99, 2.2 s without).
FIT_DEFAULTS = {"null_replicates": 0}


@dataclass
class RegimeMap:
    """What :func:`regime_map` made: ``document`` (that of ``regime_map.json``), the sweep's ``result`` and the
    paths of the ``figures``."""

    document: dict
    result: SweepResult
    figures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Every run simulated and fitted."""
        return not self.result.failed


def _write_csv(path: str, table: list[dict]) -> None:
    keys: list[str] = []
    for e in table:
        keys += [k for k, v in e.items() if k not in keys and not isinstance(v, (dict, list))]
    with atomic_write(path, "w") as fh:
        writer = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore", lineterminator="\n")
        writer.writeheader()
        for e in table:
            writer.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in e.items() if k in keys})


def _names(specs) -> set[str]:
    return {r.name for spec in specs for r in spec.runs()}


def check_outputs(out: str) -> None:
    """Refuse, before any run, a folder whose tables, documents or figures could not be written afterwards."""
    from .._outputs import check_outputs as check

    check(out, OUTPUT_FILES)


def regime_map(out: str, *, mode: str = "quick", linear_N: Sequence[int] | None = None,
               seeds: Sequence[int] | None = None, pressures: Sequence[float] | None = None,
               amplitudes: Sequence[float] | None = None, R_ratios: Sequence[float] | None = None,
               growth_exponents: Sequence[float] | None = None, sizes: Sequence[int] | None = None,
               size_pressures: Sequence[float] | None = None, engine: str | None = None,
               relaxer: dict | None = None, workers: int | None = None, mpi_ranks: int = 1,
               share_packings: bool = True, chain_pressures: bool = False, bins: int | None = None,
               bootstrap: int | None = None, fit: dict | None = None, refit: bool = False, figures: bool = True,
               log: Callable[[str], None] | None = None, progress_interval: float = DEFAULT_PROGRESS_INTERVAL,
               before_sweeps: Callable[[], None] | None = None) -> RegimeMap:
    """Run (or resume) the regime map in folder ``out`` (module docstring); write its tables, documents, figures.

    Parameters
    ----------
    out : str
        Output folder (created if missing; its parent must exist); the same call again resumes it.
    mode : {"quick", "full"}
        The sizes (:data:`~.studies.MODES`); the list arguments override them (:func:`~.studies.config`).
    engine, relaxer, mpi_ranks
        The MD engine, simulate's relaxer options and the MPI ranks of every run (as
        :func:`~oddgrowth.experiments.sweep`).
    workers : int, optional
        Simulations at a time (default :func:`~oddgrowth.experiments.reproduction.default_workers`: 2, at most the
        cores / ``mpi_ranks``).
    share_packings, chain_pressures, bins, bootstrap, refit, log, progress_interval
        As :func:`~oddgrowth.experiments.sweep` (``share_packings=False`` jams every run's packing anew: the
        numpy engine makes the same packing from the same seed, bitwise, at the cost of a compression per run).
    fit : dict, optional
        :class:`~oddgrowth.experiments.sweeps.fits.FitOptions` fields of every fit, over :data:`FIT_DEFAULTS`.
    figures : bool
        Draw the figures (:mod:`.figures`).
    before_sweeps : callable, optional
        Called once every argument and ``out`` are checked, just before the first sweep.

    Raises
    ------
    ValueError
        Before any work, naming the argument (a bad size list, an output file that could not be written).
    """
    from ..sweeps.runner import run_sweep

    cfg: Config = config(mode, engine=engine, relaxer=relaxer, linear_N=linear_N, seeds=seeds, pressures=pressures,
                         amplitudes=amplitudes, R_ratios=R_ratios, growth_exponents=growth_exponents, sizes=sizes,
                         size_pressures=size_pressures)
    linear = linear_specs(cfg)
    # the probe and size specs depend on the linear scan's result; built now at the scan's largest strength, so
    # that their sizes, fields and relaxer are checked before any run (a bad --sizes fails here, not after stage 1)
    from ...analysis.data.linearity import growth_strength
    from ...theory.growth import Sphere

    largest = growth_strength(Sphere(REFERENCE_R_RATIO, amplitude=max(cfg.amplitudes)), 1.0)
    probe_specs(cfg, dict.fromkeys(cfg.pressures, largest))
    size_specs(cfg, dict.fromkeys(cfg.pressures, largest))
    check_outputs(out)
    if workers is None:
        workers = default_workers(mpi_ranks)
    options = FitOptions(**{**FIT_DEFAULTS, **(fit or {})})
    kw: dict[str, Any] = {"workers": workers, "mpi_ranks": mpi_ranks, "fit_options": options,
                          "progress_interval": progress_interval, "log": log, "extend": True,
                          "share_packings": share_packings, "chain_pressures": chain_pressures, "bins": bins,
                          "bootstrap": bootstrap, "refit": refit, "ensembles": False}
    say = log or (lambda _line: None)

    if before_sweeps is not None:
        before_sweeps()
    say(f"regime-map: stage 1 of 2, the linear-response scan ({len(_names(linear))} runs)")
    first = run_sweep(linear, out, **kw)
    lin_table = linear_table([r for r in first.rows if r["name"] in _names(linear)], out)
    ranges = linear_ranges(lin_table)
    strengths = probe_strengths(ranges, cfg.pressures)
    if any(math.isnan(s["strength"]) for s in strengths.values()):
        raise RuntimeError(f"the linear scan gave no usable run at some pressure ({strengths}): see {out}/sweep.csv")
    chosen = {p: s["strength"] for p, s in strengths.items()}
    probes, size = probe_specs(cfg, chosen), size_specs(cfg, chosen)
    every = [*linear, *probes, *size]
    say(f"regime-map: stage 2 of 2, probes and sizes ({len(_names(every) - _names(linear))} more runs)")
    result = run_sweep(every, out, **kw)
    rows = result.rows
    simulated = set(first.simulated) | set(result.simulated)
    probe_names, size_names = _names(probes), _names(size)
    # the linear table and ranges are stage 1's (stage 2 resumed those runs and fits), unless stage 2 redid a run
    # that had failed in stage 1
    linear_rows = [r for r in rows if r["name"] in _names(linear)]
    if {r["name"]: r["status"] for r in linear_rows} != {r["name"]: r["status"] for r in first.rows
                                                            if r["name"] in _names(linear)}:
        lin_table = linear_table(linear_rows, out)
        ranges = linear_ranges(lin_table)
    # the calibrated odd-versus-even verdict of the linear-range runs (the map's own fits have no null replicates)
    from . import calibration

    entries = calibration.at_linear_strength(lin_table, ranges)
    if options.null_replicates == 0:
        say(f"regime-map: the calibrated odd-versus-even test of the {len(entries)} linear-range fits "
            f"({calibration.CALIBRATED_REPLICATES} null replicates each)")
        verdicts = calibration.calibrate(out, entries, calibration.calibrated_options(options, workers * mpi_ranks),
                                         log=log)
    else:  # the caller's fits are calibrated already
        verdicts = {e["name"]: {"model": e["model"], "odd_vs_even_p": e["odd_vs_even_p"]} for e in entries}
    calibration.apply(lin_table, verdicts)
    ranges = linear_ranges(lin_table)
    pr_table = probe_table([r for r in rows if r["name"] in probe_names], out)
    consistency = probe_consistency(pr_table)
    mod_table = moduli_table(linear_rows, out, lin_table, strengths)
    sz_table = size_table([r for r in rows if r["name"] in size_names], out)
    trends = size_trends(sz_table)
    doc = {"config": cfg.to_dict(), "out": out, "linear": lin_table, "linear_ranges": ranges,
           "probe_strengths": {f"{p:g}": s for p, s in strengths.items()}, "probes": pr_table,
           "probe_consistency": consistency, "moduli": mod_table, "size": sz_table, "size_trends": trends,
           # both stages: a run the first stage simulated is "resumed" by the second, but this call made it
           "runs": {"total": len(rows), "simulated": len(simulated), "resumed": len(set(result.skipped) - simulated),
                    "failed": result.failed}}
    for name, table in zip(TABLE_FILES, (lin_table, ranges, pr_table, mod_table, sz_table), strict=True):
        _write_csv(os.path.join(out, name), table)
    drawn = []
    if figures:
        from .figures import draw

        drawn = draw(out, doc)
    doc["figures"] = [os.path.basename(p) for p in drawn]
    from .report import markdown

    with atomic_write(os.path.join(out, DOCUMENT_FILES[0]), "w") as fh:
        strict_dump(doc, fh, indent=1)
        fh.write("\n")
    with atomic_write(os.path.join(out, DOCUMENT_FILES[1]), "w") as fh:
        fh.write(markdown(doc))
    return RegimeMap(doc, result, drawn)
