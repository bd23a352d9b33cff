"""``oddgrowth.experiments.sweep``/``reproduce`` from Python and the ``sweep``/``reproduce`` verbs give the same rows
and claims byte for byte, and those of the reference (tests/data/experiments, made by
tests/data/make_experiments_reference.py; wall times and the output folder normalised).  The reference was first the
command line's before issue 29 (main 88220d8), matched byte for byte at e750e29; it is regenerated when the outputs
change on purpose (its generator says when).  Byte for byte against the reference holds on a machine that rounds as
the one that made it (the generator's ``arithmetic_fingerprint``); elsewhere the comparison keeps to what round-off
cannot change (the generator says what, with the differences measured between two hosts, kept in
tests/data/experiments/other_host).

A tiny sweep (4 runs at N = 100 from 2 packings) and a tiny reproduction (12 runs, 2 seeds, both scenes).
"""

from __future__ import annotations

import copy
import csv
import importlib.util
import io
import json
import math
import os
import re
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("make_experiments_reference",
                                               os.path.join(HERE, "data", "make_experiments_reference.py"))
reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(reference)
#: the outputs of the reference's commands made on another machine (this workplace's earlier host, its CPU not
#: recorded; the reference's: an AMD EPYC, host.json)
OTHER_HOST = os.path.join(reference.HERE, "other_host")


def expected(label: str, names, folder: str = reference.HERE) -> dict:
    texts = {}
    for name in names:
        with open(os.path.join(folder, label, name), encoding="utf-8") as fh:
            texts[name] = fh.read()
    return texts


def same_arithmetic() -> bool:
    """Whether this machine rounds as the one that made the reference."""
    with open(reference.HOST, encoding="utf-8") as fh:
        return json.load(fh)["fingerprint"] == reference.arithmetic_fingerprint()


_NUMBER = re.compile(r"-?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?|nan|-?inf")


def _close(a: str, b: str) -> bool:
    """Texts equal but for numbers within the generator's RTOL (relative; nan equal to nan)."""
    if _NUMBER.split(a) != _NUMBER.split(b):
        return False
    for x, y in zip(map(float, _NUMBER.findall(a)), map(float, _NUMBER.findall(b))):
        if not (x == y or (math.isnan(x) and math.isnan(y)) or abs(x - y) <= reference.RTOL * max(abs(x), abs(y))):
            return False
    return True


def _outline(document: dict) -> dict:
    """A JSON document's keys, the keys of its objects, and for its lists of objects (runs, groups, claims) each
    entry's name (or id, or group), status and keys: what round-off cannot change.  Values, and the lengths of the
    fits' warning lists, follow the data."""
    outline = {}
    for key, value in document.items():
        if isinstance(value, dict):
            outline[key] = sorted(value)
        elif isinstance(value, list) and value and all(isinstance(item, dict) for item in value):
            outline[key] = [(item.get("name", item.get("id", item.get("group"))), item.get("status"), sorted(item))
                            for item in value]
        else:
            outline[key] = None
    return outline


def alike(name: str, got: str, want: str) -> str | None:
    """Why output file ``name`` of another machine is not the reference's beyond round-off (None: it is).  The rows
    name the same runs with the same status and columns; the runs jammed at the generator's TOLERANT_PRESSURE agree
    in every cell to its RTOL (but its RESIDUAL_COLUMNS); JSON documents have the same keys, and the runs, groups
    and claims in them the same names, statuses and keys (:func:`_outline`); claims.md the same lines with the same
    first column (claim ids) and number of cells."""
    if name == "sweep.csv":
        g, w = list(csv.DictReader(io.StringIO(got))), list(csv.DictReader(io.StringIO(want)))
        if not g or not w or list(g[0]) != list(w[0]):
            return "the columns differ"
        if [(r["name"], r["status"]) for r in g] != [(r["name"], r["status"]) for r in w]:
            return "the runs or their statuses differ"
        for rg, rw in zip(g, w):
            if float(rw["pressure"]) == reference.TOLERANT_PRESSURE:
                bad = [k for k in rw if k not in reference.RESIDUAL_COLUMNS and not _close(rg[k], rw[k])]
                if bad:
                    return f"{rw['name']}: {bad[0]} = {rg[bad[0]]!r} against {rw[bad[0]]!r}"
        return None
    if name.endswith(".json"):
        g, w = _outline(json.loads(got)), _outline(json.loads(want))
        bad = [key for key in w if g.get(key, "missing") != w[key]] + [key for key in g if key not in w]
        return f"{bad[0]}: the keys, or the entries' names, statuses or keys differ" if bad else None
    cells = [[(line.split("|")[1:2], line.count("|")) for line in text.splitlines()] for text in (got, want)]
    return None if cells[0] == cells[1] else "the lines, claim ids or table cells differ"


def assert_matches_reference(out: str, label: str, names) -> dict:
    """The normalised outputs ``names`` in ``out`` (returned) are the reference's: byte for byte on a machine that
    rounds as the reference's did, else :func:`alike`."""
    got = reference.normalised_outputs(out, names)
    want = expected(label, names)
    exact = same_arithmetic()
    for name in names:
        if exact:
            assert got[name] == want[name], f"{label}/{name} differs from the reference"
        else:
            assert alike(name, got[name], want[name]) is None, \
                f"{label}/{name}: {alike(name, got[name], want[name])} (another machine's arithmetic)"
    return got


def run_cli(args, out: str) -> None:
    """The verb as a user runs it (the command line in a process of its own)."""
    subprocess.run([sys.executable, "-m", "oddgrowth", *args, "--out", out], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.PIPE)


FIT = {"null_replicates": 3, "refits": 2}


def test_sweep_cli_and_library_give_the_reference_rows(tmp_path):
    """The verb from scratch, then the Python call on the same folder: it resumes the verb's runs and fits (the
    reproduce case below runs the library from scratch) and writes the rows again, which must be the reference's byte
    for byte but for the runs counted as resumed (a fresh library run would repeat the verb's simulations and fits at
    twice the suite's cost).  A fit option the call passes otherwise than the verb changes the fits' cache identity,
    so they are redone and their numbers differ; a spec it builds otherwise names other runs, which are simulated
    anew.  What a resume cannot see, an option of the simulations only (``share_packings``), the comparison of the
    call's spec and keywords with the verb's does."""
    import inspect

    from oddgrowth.cli import build_parser
    from oddgrowth.cli._run_options import run_options
    from oddgrowth.cli.sweep import build_spec
    from oddgrowth.experiments import FitOptions, SweepSpec, sweep

    out = str(tmp_path / "cli")
    run_cli(reference.SWEEP_ARGS, out)
    verb_texts = assert_matches_reference(out, "sweep", reference.SWEEP_FILES)
    for name in reference.SWEEP_FILES:  # the call must write them anew, not leave the verb's
        os.remove(os.path.join(out, name))
    spec, given = SweepSpec(pressures=(2,), seeds=(1, 2), N=100, R_ratios=(4, 6)), \
        {"workers": 2, "fit_options": FitOptions(**FIT)}
    result = sweep(spec, out, **given)
    assert result.ok
    call_texts = reference.normalised_outputs(out, reference.SWEEP_FILES)
    assert call_texts["sweep.csv"] == verb_texts["sweep.csv"]
    # sweep.json lists the runs as skipped (resumed), not simulated: everything else is the verb's
    got, want = json.loads(call_texts["sweep.json"]), json.loads(verb_texts["sweep.json"])
    assert (got.pop("simulated"), got.pop("skipped")) == ([], want.pop("simulated")) and want.pop("skipped") == []
    assert got == want
    # the call is the verb's: the same spec, and its keywords (given or defaults) those the verb passes (but the
    # progress printer, which writes no file)
    args = build_parser().parse_args([*reference.SWEEP_ARGS, "--out", out])
    assert build_spec(args) == spec
    verb = run_options(args).sweep_kwargs()
    call = {name: given.get(name, parameter.default) for name, parameter in inspect.signature(sweep).parameters.items()
            if name in verb}
    assert set(verb) - set(call) == set() and {**verb, "log": None} == {**call, "log": None}


def test_reproduce_library_and_cli_give_the_reference_claims(tmp_path):
    """The Python call from scratch, then the verb on the same folder: it resumes the finished sweeps (their runs and
    fits are the library's; the sweep case above runs the verb from scratch, then the library on its folder) and
    writes the rows and claims again (no figures: tests/test_reproduce.py draws them), which must be the reference's
    byte for byte but for the count of resumed runs (a fresh CLI run would repeat the library's simulations and fits
    at twice the suite's cost)."""
    from oddgrowth.experiments import reproduce

    out = str(tmp_path / "library")
    done = reproduce(out, N=100, seeds=(1, 2), pressures=(2, 0.005), R_ratios=(6,), fit=FIT, workers=2,
                     figures=False)
    assert done.ok and done.claims["relaxer"]["relax"] == "newton"
    call_texts = assert_matches_reference(out, "reproduce", reference.REPRODUCE_FILES)
    for name in reference.REPRODUCE_FILES:  # the verb must write them anew, not leave the library's
        os.remove(os.path.join(out, name))
    run_cli(reference.REPRODUCE_ARGS, out)
    verb_texts = reference.normalised_outputs(out, reference.REPRODUCE_FILES)
    assert (verb_texts["sweep.csv"], verb_texts["claims.md"]) == (call_texts["sweep.csv"], call_texts["claims.md"])
    # claims.json and sweep.json count the runs as resumed, not simulated: everything else is the library's
    got, want = json.loads(verb_texts["claims.json"]), json.loads(call_texts["claims.json"])
    assert got.pop("runs")["resumed"] == want["runs"]["simulated"] and want.pop("runs")["resumed"] == 0
    assert got == want


@pytest.mark.parametrize("label, names", [("sweep", reference.SWEEP_FILES), ("reproduce", reference.REPRODUCE_FILES)])
def test_another_machines_outputs_are_alike_and_a_changed_result_is_not(label, names):
    """The comparison used off the reference's machine: the same commands' outputs from another host (whose P = 0.005
    packings jammed otherwise, with other fits and verdicts) pass it; a P = 2 number changed beyond round-off, a
    status, a claim id, a column or a dropped key do not."""
    other, want = expected(label, names, OTHER_HOST), expected(label, names)
    assert other != want  # the hosts' outputs do differ in bytes
    for name in names:
        assert alike(name, other[name], want[name]) is None, (name, alike(name, other[name], want[name]))
    rows = list(csv.reader(io.StringIO(want["sweep.csv"])))
    header, first = rows[0], rows[1]
    assert float(first[header.index("pressure")]) == reference.TOLERANT_PRESSURE

    def with_cell(column: str, edit) -> str:
        edited = copy.deepcopy(rows)
        edited[1][header.index(column)] = edit(edited[1][header.index(column)])
        buffer = io.StringIO()
        csv.writer(buffer, lineterminator="\n").writerows(edited)
        return buffer.getvalue()

    assert alike("sweep.csv", with_cell("pressure_after", lambda v: repr(float(v) * (1 + 10 * reference.RTOL))),
                 want["sweep.csv"])
    assert alike("sweep.csv", with_cell("pressure_after", lambda v: repr(float(v) * (1 + reference.RTOL / 10))),
                 want["sweep.csv"]) is None
    assert alike("sweep.csv", with_cell("status", lambda v: "failed"), want["sweep.csv"])
    assert alike("sweep.csv", want["sweep.csv"].replace("elastic_nu", "elastic_nu_x", 1), want["sweep.csv"])
    document = json.loads(want["sweep.json"])
    document.pop(next(iter(document)))
    assert alike("sweep.json", json.dumps(document), want["sweep.json"])
    if "claims.md" in want:
        assert alike("claims.md", want["claims.md"].replace("| chirality |", "| handedness |", 1), want["claims.md"])
        claims = json.loads(want["claims.json"])
        claims["claims"][-1]["id"] = "handedness"
        assert alike("claims.json", json.dumps(claims), want["claims.json"])


def test_the_normalisation_keeps_every_other_byte():
    """Only wall times and the folder are rewritten: a changed number elsewhere is seen."""
    text = '{"out": "/x/y", "runs": [{"wall_time": 1.5, "pressure_after": 2.5, "fit_seconds": 3e-05}]}'
    normal = reference.normalise("sweep.json", text, "/x/y")
    assert normal == '{"out": "OUT", "runs": [{"wall_time": null, "pressure_after": 2.5, "fit_seconds": null}]}'
    assert reference.normalise("sweep.json", text.replace("2.5", "2.6"), "/x/y") != normal
    # a path in the folder, wherever it stands (a fit's warning naming its run file)
    warning = '{"fit_warnings": "a | /x/y/runs/r.npz: the growth changes radii", "f": "/x/yz/r.npz"}'
    assert reference.normalise("sweep.json", warning, "/x/y") == \
        '{"fit_warnings": "a | OUT/runs/r.npz: the growth changes radii", "f": "/x/yz/r.npz"}'
    table = 'name,fit_warnings,wall_time\nr,a | /x/y/runs/r.npz: b,1.5\n'
    assert reference.normalise("sweep.csv", table, "/x/y") == 'name,fit_warnings,wall_time\nr,a | OUT/runs/r.npz: b,\n'


#: Disks of the real damped sweep: the fewest of those tried whose fit has bins enough.  The damped relaxation at drag
#: 0 converges at N = 60 and 80 too, but their fits fail: with 6 bins of at least 10 disks each (sparse bins
#: merged), 60 or 80 disks inside r_out leave 3 bins, fewer than the 4 the odd model's 3 parameters need; 90 leave 4.
DAMPED_N = 90


def test_a_damped_drag_0_sweep_runs_for_real_from_python(tmp_path):
    """``sweep`` with the paper's damped dynamics and no drag, real simulate and fit (issue 29's done-when): the run
    is relaxed by damped dynamics, converged by the force test, and fitted."""
    import numpy as np

    from oddgrowth.experiments import sweep
    from oddgrowth.experiments.sweeps import SweepSpec
    from oddgrowth.experiments.sweeps.fits import FitOptions

    out = tmp_path / "damped"
    result = sweep(SweepSpec(pressures=(2,), seeds=(1,), N=DAMPED_N, R_ratios=(6,), relax="damped", drag=0.0), str(out),
                   fit_options=FitOptions(null_replicates=0, refits=0, bins=6))
    assert result.ok and len(result.rows) == 1
    row = result.rows[0]
    assert row["status"] == "ok" and row["model"] in ("elastic", "even", "odd") and row["elastic_nu"] is not None
    with np.load(out / "runs" / f"{row['name']}.npz") as run:
        assert str(run["relax_method"]) == "damped" and float(run["drag"]) == 0.0
        assert bool(run["converged_after"]) and float(run["max_force_after"]) < float(run["f_tol"])
    # the row records the relaxer the file says and the packing's growth-to-overlap ratio (issue 30)
    assert (row["relax_method"], row["drag"]) == ("damped", 0.0) and row["growth_to_overlap"] > 0
