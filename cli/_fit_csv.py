"""``oddgrowth fit --csv FILE``: the fitted parameters as a flat table, one row per sample and model.

Made from the fit's JSON document (:meth:`oddgrowth.analysis.fit.datasets.DataFit.to_dict`), so the table and
``--json`` never disagree.  Rows: the fit of the data given (``sample`` is the file, or ``joint`` for several
samples fitted together) for each model ``elastic``, ``even``, ``odd``; for several samples, then each sample's own
fit (its brief: parameters, errors, chi2/dof, convergence).  Columns :data:`COLUMNS`; ``preferred`` is true on the
row of the fit's preferred model; ``p_odd_vs_even`` is the chirality test's p-value (the same on a fit's three rows);
``flags`` the model's warnings joined by `` | ``.  A cell that does not apply is empty; a non-finite number
(an undetermined error) is written ``nan`` or ``inf``, as :mod:`numpy` and pandas read them back.
The file is written atomically (:func:`oddgrowth._files.atomic_write`), after it was checked before the fit.
"""

from __future__ import annotations

import csv
import io
import math

__all__ = ["COLUMNS", "MODELS", "PARAMETERS", "fit_rows", "write_fit_csv"]

#: The models of a fit, in the table's order.
MODELS = ("elastic", "even", "odd")
#: Parameters with an error column ``<name>_err`` (the fitter's names; ``kappa_grain`` is kappa d^2, d the mean grain
#: diameter, present when the file gives grain sizes; ``kappa_r_out2`` is kappa r_out^2 of the first sample).
PARAMETERS = ("kappa_r_out2", "kappa_grain", "kappa", "kappa_e", "kappa_o", "theta", "nu", "screening_length",
              "screening_length_grains")
#: Every column, in order.
COLUMNS = ("sample", "model", "preferred", *(c for p in PARAMETERS for c in (p, f"{p}_err")),
           "chi2", "dof", "chi2_dof", "aic", "bic", "p_odd_vs_even", "converged", "flags")


def _cell(value) -> str:
    """A cell: empty for None, ``repr`` for floats (``nan``, ``inf`` for the non-finite), ``true``/``false``."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ("nan" if math.isnan(value) else ("inf" if value > 0 else
                                                                                         "-inf"))
    return str(value)


def _row(sample: str, name: str, block: dict, preferred: str | None, p_value) -> dict:
    params, stderr = block.get("params", {}), block.get("stderr", {})
    row = {"sample": sample, "model": name, "preferred": name == preferred if preferred else None}
    for p in PARAMETERS:
        row[p], row[f"{p}_err"] = params.get(p), stderr.get(p)
    for key in ("chi2", "dof", "chi2_dof", "aic", "bic", "converged"):
        row[key] = block.get(key)
    row["p_odd_vs_even"] = p_value
    row["flags"] = " | ".join(str(w) for w in block.get("warnings", []))
    return row


def fit_rows(doc: dict) -> list[dict]:
    """The table's rows (dicts keyed by :data:`COLUMNS`) of a fit document."""
    samples = doc.get("samples", [])
    joint = samples[0]["source"] if len(samples) == 1 else "joint"
    p_value = (doc.get("chirality") or {}).get("p_value")
    rows = [_row(joint, name, doc[name], doc.get("model"), p_value) for name in MODELS if name in doc]
    for sample in samples if len(samples) > 1 else []:
        brief = sample.get("fit")
        if brief:
            rows += [_row(sample["source"], name, brief[name], brief.get("model"), None)
                     for name in MODELS if name in brief]
    return rows


def write_fit_csv(path: str, doc: dict) -> int:
    """Write the table of ``doc`` to ``path`` atomically; the number of rows."""
    from .._files import atomic_write

    rows = fit_rows(doc)
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in rows:
        writer.writerow([_cell(row.get(c)) for c in COLUMNS])
    with atomic_write(path, "w") as fh:
        fh.write(buffer.getvalue())
    return len(rows)
