"""The paper's experiment and analysis as a library call: four sweeps, figures and a verdict on every claim.

:func:`reproduce` runs four sweeps into ``out`` (resumable, :func:`~oddgrowth.experiments.sweep`): a pressure series at
R/r_out = 6, a curvature series at P = 0.005, the pressure series again with growth exponent a = 1/4 (the printed PDE
grows radii by phi^(1/2), the authors' public inflation script by phi^(1/4)) and the P = 0.005 packings grown uniformly
(the chirality's null: no material responds to uniform growth, so the packings' tangential responses there are their
disorder's); then writes the paper's Figs. 1-5, the referee's Figs. 6, 7, 9 and 10 (:data:`FIGURE_FILES`),
``claims.json`` and ``claims.md``. The sizes are a mode's (:data:`MODES`: ``quick``, the default, and ``full``, the
paper's), each overridable; the claims are judged at a = 1/2 (simulate's default) and the same rules at a = 1/4 are
reported beside them (``claims``, ``other_growth_exponents``). ``claims.json`` records the relaxer every run simulated
with (:func:`relaxer_record`) and, under ``by_exponent`` (keyed ``"0.5"`` and ``"0.25"``:
:func:`~oddgrowth.experiments.claims.evaluate_claims_by_exponent`), each exponent's claims with their label ("printed
PDE (a = 1/2)", "authors' script (a = 1/4)") and context: the relaxer, the growth-to-overlap ratio of the runs
(``growth_to_overlap``), whether they are in the linear regime (``linear_regime``) and, for the chirality judged by
magnitude against the uniformly grown packings, its p-value (``details``). ``oddgrowth reproduce`` parses its flags into
this call and prints the claims.

Everything that can be checked is checked before any folder is made, as in a sweep (every run's simulation
parameters, the fits' options, ``out`` and the figures and claims files it will hold, and that ``out`` holds no
finished sweep of other runs).

Examples
--------
>>> [spec.pressures for spec in experiment("full", pressures=(2.0, 0.005))]
[(2.0, 0.005), (0.005,), (2.0, 0.005), (0.005,)]
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._json import dump as strict_dump
from .._json import nan_for_null
from .sweeps.fits import FitOptions
from .sweeps.rows import SweepResult
from .sweeps.runner import DEFAULT_PROGRESS_INTERVAL
from .sweeps.spec import RELAXER_FIELDS, SweepSpec

__all__ = ["CLAIMS_FILES", "DEFAULT_PARALLEL_WORKERS", "FIGURE_FILES", "HIGH_PRESSURE", "LOW_PRESSURE",
           "MAIN_GROWTH_EXPONENT", "MODES", "MODE_FIT_OPTIONS", "OTHER_GROWTH_EXPONENTS", "QUICK_NULL_REPLICATES",
           "REFERENCE_R_RATIO", "Reproduction", "check_outputs", "claims_markdown", "default_workers", "experiment",
           "figure_inputs", "fit_options", "relaxer_record", "reproduce"]

#: Null replicates calibrating the fits' odd-versus-even test in the quick mode.  A Monte Carlo p-value
#: ``(1 + k)/(1 + B)`` is valid for any ``B``; ``B`` sets its floor, here ``1/40 = 0.025``, half the test's
#: level 0.05, so the test can still reject (``B = 19`` could not: its floor is 0.05).  The full mode keeps
#: fit's default (99: floor 0.01).  The test decides only a row's preferred ``model``, no claim's verdict
#: (those use the fitted parameters, the model-free handedness and the ensemble sign-flip test).
QUICK_NULL_REPLICATES = 39
#: The experiment's sizes.  Both modes contain the paper's two representative pressures and R/r_out = 6.  The full
#: mode's 6 seeds are the fewest with which the chirality test can reject at 5 % (its smallest p is 2^(1 - n):
#: 0.0625 for 5 seeds, 0.031 for 6; :mod:`oddgrowth.analysis.fit.handedness`); the quick mode's 3 can only refute.
MODES = {
    "quick": {"N": 2000, "seeds": (1, 2, 3), "pressures": (2.0, 0.005), "R_ratios": (4.0, 6.0, 10.0)},
    "full": {"N": 15000, "seeds": (1, 2, 3, 4, 5, 6), "pressures": (2.0, 0.2, 0.02, 0.005),
             "R_ratios": (4.0, 6.0, 8.0, 10.0)},
}
#: The fit options of every fit of a mode (:class:`~oddgrowth.experiments.sweeps.fits.FitOptions` fields), under
#: the caller's (which win).
MODE_FIT_OPTIONS: dict[str, dict[str, Any]] = {"quick": {"null_replicates": QUICK_NULL_REPLICATES}, "full": {}}
#: The paper's representative scenes: P = 2 (quasi-elastic) and P = 0.005 (odd), R_curv/r_out = 450/75.
HIGH_PRESSURE, LOW_PRESSURE, REFERENCE_R_RATIO = 2.0, 0.005, 6.0
#: Growth exponent of the claims (phi is an area factor: radii by phi^(1/2)) and the alternative reading.
MAIN_GROWTH_EXPONENT, OTHER_GROWTH_EXPONENTS = 0.5, (0.25,)
#: The chirality claim's null of real packings: the low-pressure scene's packings grown uniformly
#: (:class:`~oddgrowth.theory.growth.Uniform`, no material responds coherently) by the paper field's largest
#: ``|phi - 1|`` at R/r_out = 6 (0.006993, at the wall), its own sweep (:func:`experiment`).
UNIFORM_NULL_AMPLITUDE = 0.006993
#: The files :func:`reproduce` writes at the top of its folder after the sweeps (checked before them).
#: Figs. 1-5 are the paper's; Figs. 6, 7, 9 and 10 the referee's (:func:`figure_inputs`).  Fig. 8, one packing
#: relaxed by newton and by damped dynamics, needs two relaxers, which one call does not run
#: (``benchmarks/referee_figures.py --relaxers`` draws it from two folders).
FIGURE_FILES = ("fig1.png", "fig2.png", "fig3.png", "fig4.png", "fig5.png", "fig6.png", "fig7.png", "fig9.png",
                "fig10.png")
CLAIMS_FILES = ("claims.json", "claims.md")
#: Simulations at a time when not given (the cores of a laptop), at most cores / ``mpi_ranks``.
DEFAULT_PARALLEL_WORKERS = 2


def default_workers(mpi_ranks: int = 1, cores: int | None = None) -> int:
    """:data:`DEFAULT_PARALLEL_WORKERS`, at most ``cores // mpi_ranks`` (at least 1)."""
    cores = cores or os.cpu_count() or 1
    return max(1, min(DEFAULT_PARALLEL_WORKERS, cores // mpi_ranks))


def experiment(mode: str = "quick", *, N: int | None = None, seeds: tuple | None = None, engine: str | None = None,
               pressures: tuple | None = None, R_ratios: tuple | None = None,
               relaxer: dict | None = None) -> list[SweepSpec]:
    """The four :class:`~oddgrowth.experiments.sweeps.SweepSpec` of a mode: pressure, curvature, growth exponent
    and the chirality's null (the low-pressure packings grown uniformly, :data:`UNIFORM_NULL_AMPLITUDE`, under both
    exponents; they start from the same jammed packings as the other runs of their seeds).

    ``N``, ``seeds``, ``pressures`` and ``R_ratios`` override the mode's; the pressures must contain the
    paper's two scenes and the curvatures its R/r_out (Figs. 2-5 and the claims are about them).  ``relaxer``:
    simulate's relaxer options of every run (:data:`~oddgrowth.experiments.sweeps.spec.RELAXER_FIELDS`; none: its
    defaults).

    >>> experiment("full", pressures=(0.2, 0.005))
    Traceback (most recent call last):
    ...
    ValueError: pressures=0.2,0.005 must include 2 and 0.005 (the paper's two scenes)
    """
    if mode not in MODES:
        raise ValueError(f"mode={mode!r} must be one of {', '.join(MODES)}")
    cfg: dict[str, Any] = dict(MODES[mode])
    if N is not None:
        cfg["N"] = N
    if seeds is not None:
        cfg["seeds"] = seeds
    if pressures is not None:
        if not {HIGH_PRESSURE, LOW_PRESSURE} <= set(pressures):
            raise ValueError(f"pressures={','.join(f'{x:g}' for x in pressures)} must include {HIGH_PRESSURE:g} "
                             f"and {LOW_PRESSURE:g} (the paper's two scenes)")
        cfg["pressures"] = pressures
    if R_ratios is not None:
        if REFERENCE_R_RATIO not in R_ratios:
            raise ValueError(f"R_ratios={','.join(f'{x:g}' for x in R_ratios)} must include "
                             f"{REFERENCE_R_RATIO:g} (the paper's R/r_out)")
        cfg["R_ratios"] = R_ratios
    common = {"seeds": cfg["seeds"], "N": cfg["N"], "engine": engine, **(relaxer or {})}
    return [SweepSpec(pressures=cfg["pressures"], R_ratios=(REFERENCE_R_RATIO,),
                      growth_exponents=(MAIN_GROWTH_EXPONENT,), **common),
            SweepSpec(pressures=(LOW_PRESSURE,), R_ratios=cfg["R_ratios"], growth_exponents=(MAIN_GROWTH_EXPONENT,),
                      **common),
            SweepSpec(pressures=cfg["pressures"], R_ratios=(REFERENCE_R_RATIO,),
                      growth_exponents=OTHER_GROWTH_EXPONENTS, **common),
            SweepSpec(pressures=(LOW_PRESSURE,), growths=("uniform",), amplitudes=(UNIFORM_NULL_AMPLITUDE,),
                      growth_exponents=(MAIN_GROWTH_EXPONENT, *OTHER_GROWTH_EXPONENTS), **common)]


def fit_options(mode: str = "quick", given: dict | None = None) -> FitOptions:
    """The options of every fit of ``mode``: the mode's (:data:`MODE_FIT_OPTIONS`), then ``given`` (which win).

    >>> options = fit_options("quick", {"refits": 0})
    >>> options.null_replicates, options.refits
    (39, 0)
    """
    return FitOptions(**{**MODE_FIT_OPTIONS[mode], **(given or {})})


def _profile_entry(row: dict, out: str, label: str, *, model: bool = True) -> dict | None:
    try:
        with open(os.path.join(out, row["profile_file"]), encoding="utf-8") as fh:
            doc = json.load(fh)
        if not (isinstance(doc, dict) and doc.get("ok")):
            return None
        s = doc["document"]["samples"][0]
        # null (a non-finite number of the strict document) back to NaN, as the figures drew it before
        entry = {"label": label, **{k: nan_for_null(s[k]) for k in ("r", "d_r", "sigma_r", "d_theta",
                                                                     "sigma_theta")}}
    except (OSError, ValueError, KeyError, IndexError, TypeError):  # no usable profile: the figure leaves it out
        return None
    if model and row.get("odd_kappa") is not None:
        entry["model"] = {"kappa": row["odd_kappa"], "theta": row["odd_theta"], "nu": row["odd_nu"], "R": row["R"],
                          "r_out": row["r_out"]}
    entry["elastic_nu"] = row.get("elastic_nu")
    return entry


def figure_inputs(rows: list[dict], out: str, seeds: tuple) -> dict:
    """What Figs. 2-7, 9 and 10 draw, chosen from the sweep's rows (one representative seed for profiles).

    Figs. 2-5 are the paper's at a = 1/2.  The referee's: Fig. 6 the elastic nu against P under both exponents
    (ensemble intervals at R/r_out = 6); Fig. 7 the pressure change on growth against the growth-to-overlap ratio of
    every row; Fig. 9 the same packing (the first seed with both) grown with a = 1/2 and a = 1/4, the latter x 2, at
    the paper's two scenes; Fig. 10 the paper's fitted curves (:data:`~oddgrowth.paper_figs.fig1.PAPER_SCENES`) over
    the data of its two scenes (a = 1/2)."""
    from .claims import QUANTITIES, group_intervals, paper_field_rows, select

    a = MAIN_GROWTH_EXPONENT
    rows = paper_field_rows(rows)  # the figures are of the paper's field (not of the chirality's uniform null)

    def representative(**where):
        for seed in seeds:
            found = select(rows, seed=seed, growth_exponent=a, **where)
            if found:
                return found[0]
        return None

    def entries(rows_, label):
        return [e for e in (_profile_entry(r, out, label(r)) for r in rows_ if r) if e]

    by_pressure = [representative(pressure=p, R_ratio=REFERENCE_R_RATIO)
                   for p in sorted({float(r["pressure"]) for r in rows}, reverse=True)]
    by_curvature = [representative(pressure=LOW_PRESSURE, R_ratio=q)
                    for q in sorted({float(r["R_ratio"]) for r in rows})]
    fig2 = entries([representative(pressure=p, R_ratio=REFERENCE_R_RATIO) for p in (HIGH_PRESSURE, LOW_PRESSURE)],
                   lambda r: f"P = {r['pressure']:g}, R/r_out = {r['R_ratio']:g}, seed {r['seed']}")
    fig3_p = entries(by_pressure, lambda r: f"P = {r['pressure']:g}")
    fig3_c = entries(by_curvature, lambda r: f"R/r_out = {r['R_ratio']:g}")

    def series(by, x_of, **where):
        groups = group_intervals(rows, by, QUANTITIES, growth_exponent=a, **where)
        out_ = []
        for g in groups:
            members = [r for r in rows if r.get("name") in g["runs"]]
            g = {**g, "x": x_of(g, members),
                 "points": {q: [fn(r) for r in members] for q, fn in QUANTITIES.items()}}
            out_.append(g)
        return out_

    fig4 = series("R_ratio", lambda g, m: g["R_ratio"] * sum(r["r_out"] for r in m) / len(m), pressure=LOW_PRESSURE)
    fig5 = series("pressure", lambda g, m: g["pressure"], R_ratio=REFERENCE_R_RATIO)
    fig6 = {str(e): [{**g, "x": g["pressure"]} for g in group_intervals(rows, "pressure", QUANTITIES,
                                                                        growth_exponent=e, R_ratio=REFERENCE_R_RATIO)]
            for e in (MAIN_GROWTH_EXPONENT, *OTHER_GROWTH_EXPONENTS)}
    fig7 = [{k: r.get(k) for k in ("growth_to_overlap", "pressure_change", "pressure", "growth_exponent")}
            for r in rows if r.get("growth_to_overlap") is not None and r.get("pressure_change") is not None]
    return {"fig2": fig2, "fig3": (fig3_p, fig3_c), "fig4": fig4, "fig5": fig5, "fig6": fig6, "fig7": fig7,
            "fig9": _exponent_panels(rows, out, seeds), "fig10": _paper_curve_panels(rows, out, seeds)}


def _describe(row: dict) -> str:
    relax = str(row.get("relax_method") or "")
    drag = row.get("drag")
    if relax == "damped" and drag is not None:
        relax += f" drag {float(drag):g}"
    return f"a = {float(row['growth_exponent']):g}" + (f", {relax}" if relax else "")


def _exponent_panels(rows: list[dict], out: str, seeds: tuple) -> list[dict]:
    """Fig. 9: per paper scene, the first seed's runs at a = 1/2 and a = 1/4 (x 2) of one packing."""
    from .claims import select

    panels = []
    quarter = OTHER_GROWTH_EXPONENTS[0]
    for pressure in (HIGH_PRESSURE, LOW_PRESSURE):
        for seed in seeds:
            where = {"seed": seed, "pressure": pressure, "R_ratio": REFERENCE_R_RATIO}
            half_rows = select(rows, growth_exponent=MAIN_GROWTH_EXPONENT, **where)
            quarter_rows = select(rows, growth_exponent=quarter, **where)
            if not (half_rows and quarter_rows):
                continue
            half = _profile_entry(half_rows[0], out, _describe(half_rows[0]), model=False)
            other = _profile_entry(quarter_rows[0], out, _describe(quarter_rows[0]), model=False)
            if half and other:
                panels.append({"title": f"one packing, P = {pressure:g}, seed {seed}",
                               "curves": [half, {**other, "scale": 1.0 / quarter * MAIN_GROWTH_EXPONENT}]})
                break
    return panels


def _paper_curve_panels(rows: list[dict], out: str, seeds: tuple) -> list[dict]:
    """Fig. 10: the paper's fitted curves over the first seed's run of each of its two scenes (a = 1/2)."""
    from ..paper_figs.fig1 import PAPER_SCENES
    from .claims import select

    panels = []
    for pressure, (label, kappa, theta, nu) in zip((HIGH_PRESSURE, LOW_PRESSURE), PAPER_SCENES):
        for seed in seeds:
            found = select(rows, seed=seed, pressure=pressure, R_ratio=REFERENCE_R_RATIO,
                           growth_exponent=MAIN_GROWTH_EXPONENT)
            entry = _profile_entry(found[0], out, _describe(found[0]), model=False) if found else None
            if entry:
                entry["model"] = {"kappa": kappa, "theta": theta, "nu": nu, "R": found[0]["R"],
                                  "r_out": found[0]["r_out"], "label": f"paper: {label}"}
                panels.append({"title": f"P = {pressure:g}, seed {seed}", "curves": [entry]})
                break
    return panels


def _cell(text) -> str:
    return str(text).replace("|", "/")


def _context_cells(claim: dict) -> list[str]:
    """The relaxer, growth-to-overlap ratio and linear-regime cells of one claim of ``by_exponent``."""
    relaxer = ", ".join(claim.get("relaxer") or []) or "not recorded"
    ratio = claim.get("growth_to_overlap")
    ratio_text = f"{ratio['mean']:.3g}" if isinstance(ratio, dict) and ratio.get("mean") is not None else "-"
    regime = claim.get("linear_regime")
    linear = "not recorded" if regime is None else ("yes" if regime else "no")
    return [relaxer, ratio_text, linear]


def claims_markdown(doc: dict) -> str:
    """The claims as Markdown: with ``by_exponent``, first one table of the verdicts under each growth exponent
    with its label (:func:`~oddgrowth.experiments.claims.exponent_label`: "printed PDE (a = 1/2)", "authors' script
    (a = 1/4)"), the relaxer and the linear regime; then each exponent's claims in full."""
    from .claims import exponent_label

    by_exponent = doc.get("by_exponent") or {}
    lines: list[str] = []
    if by_exponent:
        keys = list(by_exponent)
        first = by_exponent[keys[0]]["claims"]
        lines += ["| claim | " + " | ".join(by_exponent[k]["label"] for k in keys)
                  + " | relaxer | growth / overlap (largest change, mean over runs) | linear regime? |",
                  "|---|" + "---|" * (len(keys) + 3)]
        for i, c in enumerate(first):
            verdicts = [f"**{by_exponent[k]['claims'][i]['verdict']}**" for k in keys]
            lines.append("| " + " | ".join(_cell(x) for x in [c["id"], *verdicts, *_context_cells(c)]) + " |")
        lines.append("")
    lines += [f"Growth exponent a = {doc['growth_exponent']:g}: {exponent_label(doc['growth_exponent'])}", "",
              "| claim | paper | measured (mean [95 % interval]) | verdict | evidence |", "|---|---|---|---|---|"]
    for c in doc["claims"]:
        cells = [c["id"], c["paper"], c["measured"], f"**{c['verdict']}**", c["evidence"]]
        lines.append("| " + " | ".join(_cell(x) for x in cells) + " |")
    for other in doc.get("other_growth_exponents", []):
        a = other["growth_exponent"]
        lines += ["", f"Growth exponent a = {a:g}: {exponent_label(a)} (same rules)", "",
                  "| claim | measured | verdict |", "|---|---|---|"]
        for c in other["claims"]:
            lines.append(f"| {c['id']} | {_cell(c['measured'])} | **{c['verdict']}** |")
    return "\n".join(lines) + "\n"


def relaxer_record(spec: SweepSpec) -> dict:
    """The relaxer every run of ``spec`` simulated with, each option's value as simulate used it (given, or its
    default for the engine), for ``claims.json``.

    >>> relaxer_record(SweepSpec(pressures=(2,), seeds=(1,), N=100, relax="damped", drag=0))["drag"]
    0.0
    """
    params = spec.runs()[0].simulation_parameters()
    return {name: getattr(params, name) for name in RELAXER_FIELDS}


def check_outputs(out: str) -> None:
    """Refuse, before the sweeps, a folder whose figure or claims files could not be written afterwards
    (``ValueError`` naming ``out``)."""
    from ._outputs import check_outputs as check

    check(out, (*FIGURE_FILES, *CLAIMS_FILES))


@dataclass
class Reproduction:
    """What :func:`reproduce` made: ``claims`` (the document of ``claims.json``), the sweeps' ``result`` and the
    paths of the ``figures``."""

    claims: dict
    result: SweepResult
    figures: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Every run simulated and fitted (and every ensemble fitted)."""
        return self.result.ok


def write_figures(out: str, inputs: dict, R_ratios) -> list[str]:
    """Figs. 1-7, 9 and 10 into ``out`` (:data:`FIGURE_FILES`) from :func:`figure_inputs`; their paths."""
    from ..paper_figs import convention, fig1, fig2, fig3, fig4, fig5, linearity, overlays

    path = dict(zip(FIGURE_FILES, (os.path.join(out, name) for name in FIGURE_FILES)))
    quarter = OTHER_GROWTH_EXPONENTS[0]
    return [fig1.plot(path["fig1.png"], R_ratios=R_ratios),
            fig2.plot(path["fig2.png"], inputs["fig2"]),
            fig3.plot(path["fig3.png"], *inputs["fig3"]),
            fig4.plot(path["fig4.png"], inputs["fig4"], pressure=LOW_PRESSURE),
            fig5.plot(path["fig5.png"], inputs["fig5"], R_ratio=REFERENCE_R_RATIO),
            convention.plot(path["fig6.png"], inputs["fig6"][str(MAIN_GROWTH_EXPONENT)], inputs["fig6"][str(quarter)],
                            R_ratio=REFERENCE_R_RATIO),
            linearity.plot(path["fig7.png"], inputs["fig7"]),
            overlays.plot(path["fig9.png"], inputs["fig9"],
                          title="d(a = 1/2) against 2 d(a = 1/4) on the same packing (linear response: equal)"),
            overlays.plot(path["fig10.png"], inputs["fig10"],
                          title="the paper's fitted curves over the data of its scenes")]


def reproduce(out: str, *, mode: str = "quick", N: int | None = None, seeds: Sequence[int] | None = None,
              pressures: Sequence[float] | None = None, R_ratios: Sequence[float] | None = None,
              engine: str | None = None, relaxer: dict | None = None, workers: int | None = None,
              mpi_ranks: int = 1, share_packings: bool = True, chain_pressures: bool = False,
              bins: int | None = None, bootstrap: int | None = None, fit: dict | None = None, refit: bool = False,
              log: Callable[[str], None] | None = None, progress_interval: float = DEFAULT_PROGRESS_INTERVAL,
              before_sweeps: Callable[[], None] | None = None, after_sweeps: Callable[[], None] | None = None,
              figures: bool = True) -> Reproduction:
    """Run (or resume) the paper's experiment in folder ``out``; write its figures, ``claims.json`` and ``claims.md``.

    Parameters
    ----------
    out : str
        Output folder (created if missing; its parent must exist); the same call again resumes it.
    mode : {"quick", "full"}
        The sizes (:data:`MODES`); ``N``, ``seeds``, ``pressures``, ``R_ratios`` override them (:func:`experiment`).
    engine, relaxer : optional
        The MD engine and simulate's relaxer options of every run (:class:`~oddgrowth.experiments.sweeps.SweepSpec`
        fields ``relax``, ``drag``, ``dt``, ``gamma_n``, ``f_tol``, ``compression``; none: simulate's defaults).
    workers : int, optional
        Simulations at a time (default :func:`default_workers`).
    mpi_ranks, share_packings, chain_pressures, bins, bootstrap, refit, log, progress_interval
        As :func:`~oddgrowth.experiments.sweep`.
    fit : dict, optional
        :class:`~oddgrowth.experiments.sweeps.fits.FitOptions` fields of every fit, over the mode's
        (:func:`fit_options`).
    figures : bool
        Draw Figs. 1-7, 9 and 10 into ``out`` (:func:`write_figures`); False: none (``figures`` is empty).
    before_sweeps : callable, optional
        Called once every argument and ``out`` are checked, just before the sweeps start (until then nothing was
        simulated or fitted: the command line's interrupt message changes there).
    after_sweeps : callable, optional
        Called once the sweeps are done, before the figures and claims are made (the command line's interrupt
        message changes there).

    Returns
    -------
    Reproduction

    Raises
    ------
    ValueError
        Before any work, naming the argument (as the sweep's, and a figure or claims file that could not be
        written afterwards).
    """
    from .._files import atomic_write
    from .claims import evaluate_claims, evaluate_claims_by_exponent
    from .sweeps.runner import run_sweep

    specs = experiment(mode, N=N, seeds=None if seeds is None else tuple(seeds), engine=engine,
                       pressures=None if pressures is None else tuple(pressures),
                       R_ratios=None if R_ratios is None else tuple(R_ratios), relaxer=relaxer)
    options = fit_options(mode, fit)
    workers = default_workers(mpi_ranks) if workers is None else workers
    check_outputs(out)
    if before_sweeps is not None:
        before_sweeps()
    result = run_sweep(specs, out, workers=workers, mpi_ranks=mpi_ranks, share_packings=share_packings,
                       chain_pressures=chain_pressures, bins=bins, bootstrap=bootstrap, fit_options=options,
                       refit=refit, log=log, progress_interval=progress_interval)
    if after_sweeps is not None:
        after_sweeps()
    rows = result.rows
    kw = {"high_pressure": HIGH_PRESSURE, "low_pressure": LOW_PRESSURE, "R_ratio": REFERENCE_R_RATIO}
    claims = evaluate_claims(rows, result.groups, growth_exponent=MAIN_GROWTH_EXPONENT, **kw)
    doc = {"claims": [c.to_dict() for c in claims], "growth_exponent": MAIN_GROWTH_EXPONENT, "mode": mode,
           "N": specs[0].N, "seeds": list(specs[0].seeds), "pressures": list(specs[0].pressures),
           "R_ratios": list(specs[1].R_ratios), "out": out,
           "engine": engine or "", "mpi_ranks": mpi_ranks, "relaxer": relaxer_record(specs[0]),
           "other_growth_exponents": [{"growth_exponent": a,
                                       "claims": [c.to_dict() for c in evaluate_claims(rows, result.groups,
                                                                                       growth_exponent=a, **kw)]}
                                      for a in OTHER_GROWTH_EXPONENTS],
           "runs": {"total": len(rows), "simulated": len(result.simulated), "resumed": len(result.skipped),
                    "failed": result.failed, "failed_groups": result.failed_groups},
           "by_exponent": evaluate_claims_by_exponent(rows, result.groups,
                                                      exponents=(MAIN_GROWTH_EXPONENT, *OTHER_GROWTH_EXPONENTS), **kw)}
    drawn = write_figures(out, figure_inputs(rows, out, specs[0].seeds), specs[1].R_ratios) if figures else []
    doc["figures"] = drawn
    with atomic_write(os.path.join(out, CLAIMS_FILES[0]), "w") as fh:
        strict_dump(doc, fh, indent=1)
        fh.write("\n")
    with atomic_write(os.path.join(out, CLAIMS_FILES[1]), "w") as fh:
        fh.write(claims_markdown(doc))
    return Reproduction(doc, result, drawn)
