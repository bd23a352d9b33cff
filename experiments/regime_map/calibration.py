r"""The calibrated odd-versus-even verdict of the regime map's linear-range runs.

The map fits every run without null replicates (its tables compare fitted parameters; the replicates are most of
a fit's cost).  Without them the fit never prefers the odd model (:mod:`oddgrowth.analysis.fit.verdict`: an
uncalibrated likelihood ratio claims nothing), so a count of preferred models over those fits could not find odd
screening.  The runs at each pressure's linear strength, where the theory is meant to hold, are therefore fitted
again with the fit's default calibration (:data:`CALIBRATED_REPLICATES` sector-bootstrap replicates under the
even null, each refitted): their ``calibrated_model`` and ``calibrated_odd_vs_even_p`` go into the linear table,
and the linear ranges count those models.

Each such fit is cached in ``fits/<name>.calibrated.json`` with the identity of its run file and options, like
the sweep's own fits, so a resumed map does not redo it.
"""

from __future__ import annotations

import os
from collections.abc import Callable

from ..._files import atomic_write
from ..._json import dump as strict_dump
from ...analysis.fit.chirality import N_NULL
from ..sweeps import FitOptions
from ..sweeps.fits import fit_document
from ..sweeps.resume import file_identity, read_cache
from .tables import at_strength

__all__ = ["CALIBRATED_REPLICATES", "apply", "at_linear_strength", "calibrate", "calibrated_options"]

#: Null replicates of the calibrated refits: the fit's default (``oddgrowth fit``'s ``--null-replicates``).
CALIBRATED_REPLICATES = N_NULL


def at_linear_strength(table: list[dict], ranges: list[dict]) -> list[dict]:
    """The amplitude-series entries of ``table`` at their range's ``linear_strength`` (none where a pressure has
    no linear range: NaN, or None in ``regime_map.json``)."""
    return [e for rng in ranges
            for e in at_strength([e for e in table if e["series"] == "amplitude" and e["N"] == rng["N"]
                                  and e["pressure"] == rng["pressure"]
                                  and e["growth_exponent"] == rng["growth_exponent"]], rng["linear_strength"])]


def calibrated_options(options: FitOptions, workers: int) -> FitOptions:
    """``options`` with the calibration's null replicates, refitted on ``workers`` processes (the result does not
    depend on them)."""
    return FitOptions(**{**options.to_dict(), "null_replicates": CALIBRATED_REPLICATES,
                         "workers": max(1, min(workers, os.cpu_count() or 1))})


def calibrate(out: str, entries: list[dict], options: FitOptions, *,
              log: Callable[[str], None] | None = None) -> dict[str, dict]:
    """The calibrated verdict of each of ``entries`` (run ``out/runs/<name>.npz``, fitted with ``options``):
    ``{name: {"model", "odd_vs_even_p", "n_null", "min_possible_p"}}``, from the cache where it is current."""
    say = log or (lambda _line: None)
    fits_dir = os.path.join(out, "fits")
    # the worker count changes nothing in a fit (FitOptions): a map resumed with other workers keeps its fits
    ident_options = {k: v for k, v in options.changed().items() if k != "workers"}
    verdicts = {}
    names = sorted({e["name"] for e in entries})
    for k, name in enumerate(names):
        path = os.path.join(out, "runs", f"{name}.npz")
        ident = {"input": file_identity(path), "options": ident_options}
        target = os.path.join(fits_dir, f"{name}.calibrated.json")
        record, problem = read_cache(target, ident)
        if problem:
            say(f"regime-map: {os.path.relpath(target, out)} is not a record of this map ({problem}): fitting again")
        if record is None:
            say(f"regime-map: calibrated fit {k + 1}/{len(names)}: {name} ({options.null_replicates} null "
                "replicates)")
            doc = fit_document([path], options)
            chirality = doc["chirality"]
            record = {"identity": ident, "ok": True,
                      "document": {"model": doc["model"], "odd_vs_even_p": chirality["p_value"],
                                   "n_null": chirality["n_null"], "min_possible_p": chirality["min_possible_p"],
                                   "chirality": chirality}}
            with atomic_write(target, "w") as fh:
                strict_dump(record, fh, indent=1)
                fh.write("\n")
        d = record["document"]
        verdicts[name] = {k: d[k] for k in ("model", "odd_vs_even_p", "n_null", "min_possible_p")}
    return verdicts


def apply(table: list[dict], verdicts: dict[str, dict]) -> None:
    """Write each verdict into its entries of ``table`` (``calibrated_model``, ``calibrated_odd_vs_even_p``;
    empty and NaN for the entries not calibrated)."""
    for e in table:
        v = verdicts.get(e["name"])
        e["calibrated_model"] = v["model"] if v else ""
        e["calibrated_odd_vs_even_p"] = float(v["odd_vs_even_p"]) if v else float("nan")
