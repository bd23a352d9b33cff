"""``oddgrowth.experiments.sweep``/``reproduce`` from Python and the ``sweep``/``reproduce`` verbs give the reference
rows and claims byte for byte (tests/data/experiments, made by tests/data/make_experiments_reference.py; wall times
and the output folder normalised).  The reference was first the command line's before issue 29 (main 88220d8),
matched byte for byte at e750e29; it is regenerated when the outputs change on purpose (its generator says when).

A tiny sweep (4 runs at N = 100 from 2 packings) and a tiny reproduction (8 runs, 2 seeds, both scenes).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("make_experiments_reference",
                                               os.path.join(HERE, "data", "make_experiments_reference.py"))
reference = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(reference)


def expected(label: str, names) -> dict:
    texts = {}
    for name in names:
        with open(os.path.join(reference.HERE, label, name), encoding="utf-8") as fh:
            texts[name] = fh.read()
    return texts


def assert_same(out: str, label: str, names) -> None:
    got = reference.normalised_outputs(out, names)
    want = expected(label, names)
    for name in names:
        assert got[name] == want[name], f"{label}/{name} differs from the reference"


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
    assert_same(out, "sweep", reference.SWEEP_FILES)
    for name in reference.SWEEP_FILES:  # the call must write them anew, not leave the verb's
        os.remove(os.path.join(out, name))
    spec, given = SweepSpec(pressures=(2,), seeds=(1, 2), N=100, R_ratios=(4, 6)), \
        {"workers": 2, "fit_options": FitOptions(**FIT)}
    result = sweep(spec, out, **given)
    assert result.ok
    assert_same(out, "sweep", ("sweep.csv",))
    # sweep.json lists the runs as skipped (resumed), not simulated: everything else is the reference's
    got, want = reference.normalised_outputs(out, ("sweep.json",))["sweep.json"], \
        expected("sweep", ("sweep.json",))["sweep.json"]
    got, want = json.loads(got), json.loads(want)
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
    assert_same(out, "reproduce", reference.REPRODUCE_FILES)
    for name in reference.REPRODUCE_FILES:  # the verb must write them anew, not leave the library's
        os.remove(os.path.join(out, name))
    run_cli(reference.REPRODUCE_ARGS, out)
    assert_same(out, "reproduce", ("sweep.csv", "claims.md"))
    # claims.json and sweep.json count the runs as resumed, not simulated: everything else is the reference's
    got, want = reference.normalised_outputs(out, ("claims.json",))["claims.json"], \
        expected("reproduce", ("claims.json",))["claims.json"]
    got, want = json.loads(got), json.loads(want)
    assert got.pop("runs")["resumed"] == want["runs"]["simulated"] and want.pop("runs")["resumed"] == 0
    assert got == want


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
