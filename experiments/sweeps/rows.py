"""The rows of a sweep: one per run (what simulate wrote, what fit found), the groups, ``sweep.csv`` and ``sweep.json``.

A row (:func:`make_row`) has every key of :data:`CSV_FIELDS`: the run's parameters (its growth field: ``growth``,
the field's name, and ``growth_params``, its parameters as JSON, as the run file records them, with the sphere's
``R``; for a failed run, as the sweep asked; ``R_ratio`` is empty for a field without a sphere radius), the engine and
MPI ranks the run file says it was made with, pressure and packing fraction before and after growth,
the fitted models (:func:`fit_summary` reads ``oddgrowth fit --json`` in either of its formats) and the
model-free tangential amplitude (the fit's own when it reports one, else the sweep's
:func:`~oddgrowth.experiments.sweeps.tangential.tangential_amplitude`; ``tangential_source`` says which), and, at
the end (issue 30), the fit's magnitude test of the run's tangential profile (``tangential_magnitude_p`` and
``_statistic``: ``samples[0].tangential_magnitude``, :mod:`oddgrowth.analysis.fit.tangential`), the
growth-to-overlap ratio of the packing before growth (``growth_to_overlap``: the largest imposed radius change over
the mean contact overlap, ``growth_to_overlap_rms`` the rms one;
:func:`~oddgrowth.analysis.data.linearity.growth_to_overlap_of_run`; empty when the file cannot give it) and the
relaxer the run file records (``relax_method``, ``drag``), and whether the packing unjammed on growth
(``unjammed_after``, :func:`oddgrowth.numerics.md.output.unjammed`; empty for a file written before it existed).
The rows of ``sweep.json`` also carry ``run_file``, ``fit_file``, ``profile_file`` (relative to the
folder) and ``fit_seconds`` (the wall time of the run's fit, as the runner measured it).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..._files import atomic_write
from ..._json import dump as strict_dump
from ..._json import nan_for_null
from .resume import npz_scalar
from .spec import RunSpec, SweepSpec
from .tangential import handedness_of_amplitude, tangential_amplitude

__all__ = ["CSV_FIELDS", "SweepResult", "fit_summary", "load_sweep", "make_row", "run_values", "run_values_scalars",
           "write_outputs"]

#: Columns of ``sweep.csv`` (every row of ``sweep.json`` has these keys and a few structured ones).
CSV_FIELDS = (
    "name", "status", "error", "N", "pressure", "seed", "R_ratio", "growth_exponent", "growth", "growth_params",
    "engine",
    "mpi_ranks", "initial_from", "r_out", "R", "pressure_before", "pressure_after", "pressure_change",
    "packing_fraction_before", "packing_fraction_after", "area_ratio", "max_force_after", "wall_time",
    "model", "odd_kappa", "odd_kappa_stderr", "odd_theta", "odd_theta_stderr", "odd_nu", "odd_nu_stderr",
    "odd_kappa_r_out2", "odd_chi2_dof", "odd_converged", "even_kappa", "even_kappa_e", "even_nu", "even_chi2_dof",
    "elastic_nu", "elastic_nu_stderr", "elastic_chi2_dof", "tangential_amplitude", "tangential_stderr",
    "handedness", "tangential_source", "odd_vs_even_p", "dropped_fraction", "fit_warnings",
    # issue 30, appended (the columns above keep their order): the fit's magnitude test of the tangential profile,
    # the growth-to-overlap ratio of the packing before growth, and the relaxer the run file records
    "tangential_magnitude_p", "tangential_magnitude_statistic", "growth_to_overlap", "growth_to_overlap_rms",
    "relax_method", "drag",
    # whether the packing lost its contacts on growth (the run file's unjammed_after; empty for a file without it)
    "unjammed_after",
)


def _numbers(mapping) -> dict:
    """The numeric entries of ``mapping`` (nothing when it is not an object); ``null``, a non-finite number of a
    strict document (:mod:`oddgrowth._json`), as NaN, as the documents written before held it."""
    if not isinstance(mapping, dict):
        return {}
    return {k: nan_for_null(v) for k, v in mapping.items()
            if v is None or (isinstance(v, (int, float)) and not isinstance(v, bool))}


def _number(mapping: dict, key: str):
    """``mapping[key]``, a number: ``null`` as NaN (:func:`_numbers`); ``None`` when the key is missing."""
    return nan_for_null(mapping[key]) if key in mapping else None


def _strings(value) -> list[str]:
    """The warning texts of ``value``: its items as strings when it is a list, else none."""
    return [str(w) for w in value] if isinstance(value, list) else []


def _block(doc: dict, name: str) -> dict | None:
    block = doc.get(name)
    if not isinstance(block, dict):
        return None
    return {"params": _numbers(block.get("params", block)), "stderr": _numbers(block.get("stderr", {})),
            "chi2_dof": _number(block, "chi2_dof"), "converged": block.get("converged"),
            "warnings": _strings(block.get("warnings", []))}


def fit_summary(doc: dict) -> dict:
    """What a sweep needs from an ``oddgrowth fit --json`` document, in either of its formats.

    Reads the blocks ``elastic``, ``odd`` and (newer format) ``even``; ``samples[i].tangential`` (and
    ``samples[i].tangential_magnitude``: its ``p_value`` and ``statistic``, issue 30) and ``chirality`` (newer:
    the odd-versus-even test of the joint fit); ``ensemble`` (``chiral``/``p_value`` newer,
    ``supports_nonzero_theta``/``sign_test_p`` older; the older ensemble's signs are those of the fitted
    ``kappa_o``, so they are marked ``"model-based"``).  Missing pieces are ``None``.

    Examples
    --------
    >>> old = {"model": "odd", "odd": {"params": {"kappa": 0.02, "theta": 0.5, "nu": 0.3},
    ...        "stderr": {"kappa": 0.01, "theta": 0.1, "nu": 0.1}}, "elastic": {"params": {"nu": 0.2}},
    ...        "r_out": 27.0, "samples": [{"source": "a.npz"}]}
    >>> s = fit_summary(old)
    >>> s["model"], s["odd"]["params"]["nu"], s["even"], s["tangential"]
    ('odd', 0.3, None, [None])
    """
    if not isinstance(doc, dict):
        raise TypeError(f"a fit document is a JSON object, not a {type(doc).__name__}")
    samples = doc.get("samples")
    samples = samples if isinstance(samples, list) else []
    tangential, magnitude = [], []
    for sample in samples:
        t = sample.get("tangential") if isinstance(sample, dict) else None
        tangential.append({"amplitude": _number(t, "amplitude"), "stderr": _number(t, "stderr"),
                           "handedness": t.get("handedness")} if isinstance(t, dict) else None)
        m = sample.get("tangential_magnitude") if isinstance(sample, dict) else None
        magnitude.append({"p_value": _number(m, "p_value"), "statistic": _number(m, "statistic")}
                         if isinstance(m, dict) and m else None)
    ensemble = doc.get("ensemble")
    ens = None
    if isinstance(ensemble, dict):
        if "p_value" in ensemble or "chiral" in ensemble:
            ens = {"chiral": ensemble.get("chiral"), "p_value": _number(ensemble, "p_value"),
                   "test": ensemble.get("test"), "n_plus": ensemble.get("n_plus"),
                   "n_minus": ensemble.get("n_minus"), "n_zero": ensemble.get("n_zero"),
                   "basis": "model-free"}
        else:
            ens = {"chiral": ensemble.get("supports_nonzero_theta"), "p_value": ensemble.get("sign_test_p"),
                   "test": "sign test on sign(kappa_o)", "n_plus": ensemble.get("n_positive"),
                   "n_minus": ensemble.get("n_negative"), "n_zero": ensemble.get("n_unsigned"),
                   "basis": "model-based"}
    chirality = doc.get("chirality")
    odd_vs_even = ({"p_value": _number(chirality, "p_value"), "chiral": chirality.get("chiral"),
                    "test": chirality.get("test")} if isinstance(chirality, dict) else None)
    dropped = doc.get("dropped_fraction")  # a fraction, or None (missing, null, not a number)
    if not isinstance(dropped, (int, float)) or isinstance(dropped, bool):
        dropped = None
    return {"model": doc.get("model"), "dropped_fraction": dropped,
            "elastic": _block(doc, "elastic"), "even": _block(doc, "even"),
            "odd": _block(doc, "odd"), "r_out": _number(doc, "r_out"), "R": _number(doc, "R"),
            "warnings": _strings(doc.get("warnings", [])), "tangential": tangential,
            "tangential_magnitude": magnitude, "ensemble": ens, "odd_vs_even": odd_vs_even}


@dataclass
class SweepResult:
    """What :func:`run_sweep` did and found.  ``rows``: one dict per run (keys :data:`CSV_FIELDS` + more).

    ``failed`` names the runs whose row failed (simulate or fit), ``failed_groups`` the ensembles whose
    fit failed; :attr:`ok` is True when neither has any.
    """

    specs: tuple[SweepSpec, ...]
    out: str
    rows: list[dict]
    groups: list[dict]
    simulated: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    failed: list[str] = field(default_factory=list)
    failed_groups: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """Every run simulated and fitted, every ensemble fitted."""
        return not self.failed and not self.failed_groups

    def summary(self) -> str:
        """``"3 simulated, 0 resumed, 2 failed (2 in the fit), 1 ensemble fit failed"``: what happened.

        >>> row = {"name": "a", "status": "failed", "error": "fit failed: too few bins"}
        >>> SweepResult((), "o", [row], [], simulated=["a"], failed=["a"], failed_groups=["g"]).summary()
        '1 simulated, 0 resumed, 1 failed (1 in the fit), 1 ensemble fit failed'
        """
        in_fit = sum(1 for r in self.rows if r.get("name") in self.failed
                     and str(r.get("error", "")).startswith("fit failed"))
        text = f"{len(self.simulated)} simulated, {len(self.skipped)} resumed, {len(self.failed)} failed"
        if in_fit:
            text += f" ({in_fit} in the fit)"
        if self.failed_groups:
            text += f", {len(self.failed_groups)} ensemble fit{'s' if len(self.failed_groups) > 1 else ''} failed"
        return text

    def to_dict(self) -> dict:
        return {"format": "oddgrowth-sweep", "version": 1, "specs": [s.to_dict() for s in self.specs], "out": self.out,
                "simulated": self.simulated, "skipped": self.skipped, "failed": self.failed,
                "failed_groups": self.failed_groups, "runs": self.rows, "groups": self.groups}


def run_values_scalars(path: str, keys) -> dict:
    """The scalars ``keys`` of the run file ``path`` (a missing key is ``None``)."""
    with np.load(path, allow_pickle=False) as a:
        return {k: npz_scalar(a, k) for k in keys}


def run_values(path: str) -> dict:
    """What a row takes from the run file ``path`` (scalars by NPZ key) and its jackknife tangential amplitude."""
    with np.load(path, allow_pickle=False) as a:
        v = {k: npz_scalar(a, k) for k in ("r_out", "R", "pressure_before", "pressure_after",
                                            "packing_fraction_before", "packing_fraction_after", "area_ratio",
                                            "max_force_after", "wall_time_total", "initial_file", "engine",
                                            "mpi_ranks", "growth_json")}
        v.update({k: npz_scalar(a, k) for k in ("relax_method", "drag", "unjammed_after")})
        center = np.asarray(a["center"], dtype=float) if "center" in a.files else np.zeros(2)
        amplitude, stderr = tangential_amplitude(a["positions_before"], a["positions_after"], center,
                                                 float(v["r_out"]))
        v["growth_to_overlap"] = _growth_to_overlap(a)
    v["jackknife_amplitude"], v["jackknife_stderr"] = amplitude, stderr
    return v


def _growth_to_overlap(arrays) -> dict | None:
    """:func:`~oddgrowth.analysis.data.linearity.growth_to_overlap_of_run` of a run file's arrays; ``None`` when the
    file cannot give it (an older file without the radii before growth, a packing without contacts)."""
    from ...analysis.data.linearity import growth_to_overlap_of_run

    try:
        return growth_to_overlap_of_run(arrays)
    except (KeyError, ValueError, TypeError):
        return None


def make_row(run: RunSpec, status: str, error: str, initial_from: str, values: dict | None, fit: dict | None,
             *, mpi_ranks: int | None = None) -> dict:
    """The row of ``run``: ``values`` from :func:`run_values` (``None`` for a failed run), ``fit`` from
    :func:`fit_summary` (``None`` when the fit failed).

    ``engine`` and ``mpi_ranks`` are what the run file says it was made with (a run resumed from an
    older sweep may differ from this sweep's request); without a file (a failed run), the request:
    ``run.engine`` (``""`` for simulate's default) and ``mpi_ranks``.
    """
    row: dict[str, Any] = dict.fromkeys(CSV_FIELDS)
    row.update(name=run.name, status=status, error=error, N=run.N, pressure=run.pressure, seed=run.seed,
               R_ratio=run.R_ratio, growth_exponent=run.growth_exponent, engine=run.engine or "",
               mpi_ranks=mpi_ranks, initial_from=initial_from, growth=run.growth_name,
               growth_params=json.dumps({k: v for k, v in (run.growth_document or {}).items() if k != "name"},
                                        sort_keys=True))
    if values:
        recorded = values.get("growth_json")
        if recorded:  # the field as the run grew it (with the sphere's R); a file without it: the paper's sphere
            doc = json.loads(str(recorded))
            row["growth"] = doc.pop("name")
            row["growth_params"] = json.dumps(doc, sort_keys=True)
        elif values.get("R") is not None:
            from ...theory.growth import field_from_dict

            row["growth_params"] = json.dumps(field_from_dict({"name": "sphere", "R": values["R"]}).params(),
                                              sort_keys=True)
        if values.get("engine") is not None:
            row["engine"] = str(values["engine"])
        if values.get("mpi_ranks") is not None:
            row["mpi_ranks"] = int(values["mpi_ranks"])
        initial = values.get("initial_file")
        if initial:  # what the file says it started from (a run resumed from an older sweep may differ)
            row["initial_from"] = os.path.splitext(os.path.basename(str(initial)))[0]
        for key in ("r_out", "R", "pressure_before", "pressure_after", "packing_fraction_before",
                    "packing_fraction_after", "area_ratio", "max_force_after"):
            row[key] = values.get(key)
        if isinstance(row["R"], float) and math.isnan(row["R"]):  # a field without a sphere radius
            row["R"] = None
        row["wall_time"] = values.get("wall_time_total")
        pb, pa = values.get("pressure_before"), values.get("pressure_after")
        if pb and pa is not None:
            row["pressure_change"] = (pa - pb) / pb
        ratio = values.get("growth_to_overlap")
        if ratio:
            row["growth_to_overlap"], row["growth_to_overlap_rms"] = ratio["ratio_max"], ratio["ratio_rms"]
        if values.get("relax_method") is not None:
            row["relax_method"] = str(values["relax_method"])
        if values.get("drag") is not None:
            row["drag"] = float(values["drag"])
        if values.get("unjammed_after") is not None:
            row["unjammed_after"] = bool(values["unjammed_after"])
        row["tangential_amplitude"] = values["jackknife_amplitude"]
        row["tangential_stderr"] = values["jackknife_stderr"]
        row["tangential_source"] = "sweep: sector-jackknife projection on 4x(1-x)"
    if fit:
        row["model"] = fit["model"]
        odd, even, el = fit["odd"], fit["even"], fit["elastic"]
        if odd:
            p, s = odd["params"], odd["stderr"]
            row.update(odd_kappa=p.get("kappa"), odd_kappa_stderr=s.get("kappa"), odd_theta=p.get("theta"),
                       odd_theta_stderr=s.get("theta"), odd_nu=p.get("nu"), odd_nu_stderr=s.get("nu"),
                       odd_chi2_dof=odd["chi2_dof"], odd_converged=odd["converged"])
            r_out = fit.get("r_out") or row["r_out"]
            if p.get("kappa") is not None and r_out:
                row["odd_kappa_r_out2"] = p["kappa"] * r_out**2
        if even:
            p = even["params"]
            kappa = p.get("kappa", p.get("kappa_e"))
            row.update(even_kappa=kappa, even_kappa_e=p.get("kappa_e"), even_nu=p.get("nu"),
                       even_chi2_dof=even["chi2_dof"])
        if el:
            row.update(elastic_nu=el["params"].get("nu"), elastic_nu_stderr=el["stderr"].get("nu"),
                       elastic_chi2_dof=el["chi2_dof"])
        row["dropped_fraction"] = fit.get("dropped_fraction")
        if fit.get("odd_vs_even"):
            row["odd_vs_even_p"] = fit["odd_vs_even"]["p_value"]
        t = fit["tangential"][0] if fit["tangential"] else None
        if t and t.get("amplitude") is not None:
            row.update(tangential_amplitude=t["amplitude"], tangential_stderr=t["stderr"],
                       tangential_source="fit: samples[0].tangential")
            if t.get("handedness") is not None:
                row["handedness"] = int(t["handedness"])
        m = fit.get("tangential_magnitude", [None])
        m = m[0] if m else None
        if m:
            row.update(tangential_magnitude_p=m["p_value"], tangential_magnitude_statistic=m["statistic"])
        warnings = list(fit["warnings"])
        for block in (odd, even, el):
            if block:
                warnings += [w for w in block["warnings"] if w not in warnings]
        row["fit_warnings"] = " | ".join(warnings)
    if row["handedness"] is None and row["tangential_amplitude"] is not None:
        row["handedness"] = handedness_of_amplitude(row["tangential_amplitude"], row["tangential_stderr"])
    return row


def write_outputs(result: SweepResult) -> None:
    """Write ``sweep.csv`` and ``sweep.json`` of ``result`` into its folder (each atomically)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(CSV_FIELDS)
    for row in result.rows:
        writer.writerow(["" if row.get(k) is None else (repr(row[k]) if isinstance(row[k], float) else row[k])
                         for k in CSV_FIELDS])
    with atomic_write(os.path.join(result.out, "sweep.csv"), "w") as fh:
        fh.write(buffer.getvalue())
    with atomic_write(os.path.join(result.out, "sweep.json"), "w") as fh:
        strict_dump(result.to_dict(), fh, indent=1)
        fh.write("\n")


def load_sweep(out: str) -> dict:
    """The ``sweep.json`` document of a finished sweep in folder ``out``."""
    path = os.path.join(os.fspath(out), "sweep.json")
    with open(path, encoding="utf-8") as fh:
        return json.load(fh)
