"""``oddgrowth reproduce`` (cli/reproduce.py) end to end at a tiny size (N = 200, one seed), and its arguments.

The verdict rules themselves are tested on constructed inputs in test_claims.py; here the command
must run the four sweeps, judge every claim from the rows it wrote, and write its nine figures.
"""

import contextlib
import io
import json
import os

import numpy as np
import pytest

from oddgrowth.cli import main
from oddgrowth.experiments.claims import CLAIM_IDS, evaluate_claims
from oddgrowth.experiments.reproduction import (
    FIGURE_FILES,
    MODES,
    QUICK_NULL_REPLICATES,
    experiment,
    figure_inputs,
    fit_options,
)
from oddgrowth.numerics.md import lammps_engine

PNG = b"\x89PNG\r\n\x1a\n"
#: Tiny and fast: 200 disks, naive errors, uncalibrated chirality test, no refits (see test_sweep.py).
TINY = ["--N", "200", "--seeds", "1", "--bins", "6", "--bootstrap", "0", "--fit-args=--null-replicates 0 --refits 0"]


@pytest.fixture(scope="module")
def reproduced(tmp_path_factory):
    out = tmp_path_factory.mktemp("repro") / "out"
    buffer = io.StringIO()  # a module fixture cannot use capsys
    with contextlib.redirect_stdout(buffer):
        code = main(["reproduce", *TINY, "--workers", str(min(2, os.cpu_count() or 1)), "--out", str(out), "--json",
                     "--quiet"])
    return out, code, json.loads(buffer.getvalue())


def test_claims_json_shape_and_files(reproduced):
    out, code, doc = reproduced
    assert code == 0, doc["runs"]["failed"]
    assert [c["id"] for c in doc["claims"]] == list(CLAIM_IDS)
    for claim in doc["claims"]:
        assert set(claim) == {"id", "paper", "measured", "verdict", "evidence"}
        assert claim["verdict"] in ("reproduced", "refuted", "inconclusive")
        assert claim["paper"] == CLAIM_IDS[claim["id"]]
    # one packing per scene: no ensemble interval, so no claim can be decided but the chirality, judged by the
    # magnitude test of the one packing's own tangential profile (issue 30; its p: the test below)
    assert {c["verdict"] for c in doc["claims"] if c["id"] != "chirality"} == {"inconclusive"}
    assert [o["growth_exponent"] for o in doc["other_growth_exponents"]] == [0.25]
    assert (doc["mode"], doc["N"], doc["seeds"]) == ("quick", 200, [1])
    assert doc["pressures"] == [2.0, 0.005] and doc["R_ratios"] == [4.0, 6.0, 10.0]  # the series judged
    assert doc["figures"] == [str(out / name) for name in FIGURE_FILES]
    assert all((out / name).read_bytes()[:8] == PNG for name in FIGURE_FILES)
    with open(out / "claims.json") as fh:
        assert json.load(fh) == doc


def test_the_referee_figures_draw_what_the_rows_hold(reproduced):
    """Issue 30: Figs. 6, 7, 9 and 10 come from the reproduction's own rows and profiles: nu under both exponents,
    one point per run with its growth-to-overlap ratio, the same packing at a = 1/2 and a = 1/4 (the latter x 2) at
    each paper scene, and the paper's own fitted parameters drawn over its scenes' data."""
    from oddgrowth.paper_figs.fig1 import PAPER_SCENES

    out, _, _ = reproduced
    with open(out / "sweep.json") as fh:
        rows = json.load(fh)["runs"]
    inputs = figure_inputs(rows, str(out), (1,))
    half, quarter = inputs["fig6"]["0.5"], inputs["fig6"]["0.25"]
    assert sorted(g["x"] for g in half) == sorted(g["x"] for g in quarter) == [0.005, 2.0]
    for groups, a in ((half, 0.5), (quarter, 0.25)):
        for g in groups:
            (row,) = [r for r in rows if r["name"] in g["runs"]]
            assert row["growth_exponent"] == a and g["elastic_nu"]["mean"] == pytest.approx(row["elastic_nu"])
    paper = [r for r in rows if r["growth"] == "sphere"]  # the uniform null's runs are no part of the figures
    assert len(inputs["fig7"]) == len(paper) == 6 and len(rows) == 8
    assert {(p["pressure"], p["growth_exponent"], p["growth_to_overlap"]) for p in inputs["fig7"]} == \
        {(r["pressure"], r["growth_exponent"], r["growth_to_overlap"]) for r in paper}
    assert [p["title"] for p in inputs["fig9"]] == ["one packing, P = 2, seed 1", "one packing, P = 0.005, seed 1"]
    for panel in inputs["fig9"]:
        half_curve, quarter_curve = panel["curves"]
        assert (half_curve.get("scale", 1.0), quarter_curve["scale"]) == (1.0, 2.0)
        assert half_curve["label"].startswith("a = 0.5") and quarter_curve["label"].startswith("a = 0.25")
    for panel, (label, kappa, theta, nu) in zip(inputs["fig10"], PAPER_SCENES):
        (curve,) = panel["curves"]
        assert {k: curve["model"][k] for k in ("kappa", "theta", "nu")} == {"kappa": kappa, "theta": theta, "nu": nu}
        assert curve["model"]["label"] == f"paper: {label}"
    table = (out / "claims.md").read_text()
    assert all(f"| {cid} |" in table for cid in CLAIM_IDS)


def test_claims_follow_from_the_written_rows(reproduced):
    out, _, doc = reproduced
    with open(out / "sweep.json") as fh:
        sweep = json.load(fh)
    names = sorted(r["name"] for r in sweep["runs"])
    # 2 pressures at R/r_out = 6, R/r_out = 4 and 10 at P = 0.005, 2 pressures at a = 1/4, and P = 0.005 grown
    # uniformly at a = 1/2 and 1/4 (the chirality's null): 8 runs of one seed
    assert len(names) == 8 and all(r["status"] == "ok" and r["error"] == "" for r in sweep["runs"])
    assert sum(1 for r in sweep["runs"] if r["initial_from"]) == 6  # only 2 jammed packings were made
    uniform = [r for r in sweep["runs"] if r["growth"] == "uniform"]
    assert [r["model"] for r in uniform] == ["none", "none"] and all(r["tangential_magnitude_statistic"] >= 0
                                                                    for r in uniform)
    again = [c.to_dict() for c in evaluate_claims(sweep["runs"], sweep["groups"])]
    assert again == doc["claims"]


def test_rows_and_claims_record_the_magnitude_test_the_linear_regime_and_both_exponents(reproduced):
    """Issue 30 in the rows and claims of a real tiny reproduction: each row holds the fit's magnitude test of its
    tangential profile, the growth-to-overlap ratio of its packing and its relaxer; ``claims.json`` has every claim
    under both growth exponents with its context, the chirality judged by magnitude with its p-value."""
    from oddgrowth._json import dumps as strict_dumps
    from oddgrowth.analysis.data.linearity import growth_to_overlap_of_run
    from oddgrowth.experiments.claims import evaluate_claims_by_exponent

    out, code, doc = reproduced
    assert code == 0
    with open(out / "sweep.json") as fh:
        sweep = json.load(fh)
    for row in sweep["runs"]:
        with np.load(out / row["run_file"]) as run:
            ratio = growth_to_overlap_of_run(run)
            assert row["relax_method"] == str(run["relax_method"]) == doc["relaxer"]["relax"] == "newton"
            assert row["drag"] == float(run["drag"]) == doc["relaxer"]["drag"]
        assert row["growth_to_overlap"] == ratio["ratio_max"] > row["growth_to_overlap_rms"] == ratio["ratio_rms"] > 0
        assert 0 < row["tangential_magnitude_p"] <= 1 and 0 <= row["tangential_magnitude_statistic"] <= 8
    by_exponent = doc["by_exponent"]
    assert list(by_exponent) == ["0.5", "0.25"]
    assert [by_exponent[k]["label"] for k in by_exponent] == ["printed PDE (a = 1/2)", "authors' script (a = 1/4)"]
    for key, judged in by_exponent.items():
        assert [c["id"] for c in judged["claims"]] == list(CLAIM_IDS)
        ratios = [r["growth_to_overlap"] for r in sweep["runs"]
                  if r["growth_exponent"] == float(key) and r["pressure"] == 0.005 and r["R_ratio"] == 6.0]
        chirality = judged["claims"][-1]
        assert chirality["id"] == "chirality" and chirality["relaxer"] == ["newton"]
        assert chirality["growth_to_overlap"]["mean"] == pytest.approx(np.mean(ratios))
        assert chirality["linear_regime"] is bool(max(ratios) < 1.0)
        # by magnitude: the packing's statistic against the uniformly grown one's (Mann-Whitney; one against one
        # cannot reject), its own sign-flip p reported beside it
        row_p = [r["tangential_magnitude_p"] for r in sweep["runs"]
                 if r["growth_exponent"] == float(key) and r["pressure"] == 0.005 and r["R_ratio"] == 6.0]
        details = chirality["details"]
        assert details["test"] == "tangential magnitude" and details["calibrated"] and details["n_null"] == 1
        assert details["sign_flip_p"] == pytest.approx(row_p[0]) and details["p_value"] >= 0.5
        assert "sector sign-flip test" in chirality["evidence"] and "uniformly grown" in chirality["evidence"]
        assert chirality["verdict"] == "inconclusive"
    # the main exponent's claims are those of ``claims``, with their context
    assert [{k: c[k] for k in doc["claims"][0]} for c in by_exponent["0.5"]["claims"]] == doc["claims"]
    assert by_exponent == json.loads(strict_dumps(evaluate_claims_by_exponent(
        sweep["runs"], sweep["groups"], exponents=(0.5, 0.25))))
    table = (out / "claims.md").read_text()
    assert table.splitlines()[0].startswith("| claim | printed PDE (a = 1/2) | authors' script (a = 1/4) | relaxer |")
    assert "Growth exponent a = 0.25: authors' script (a = 1/4) (same rules)" in table


def test_second_run_resumes_everything(reproduced, capsys):
    out, _, first = reproduced
    code = main(["reproduce", *TINY, "--out", str(out), "--quiet", "--no-figures"])
    text = capsys.readouterr().out
    assert code == 0 and "runs: 8 (0 failed)" in text and "figures: none (--no-figures)" in text
    with open(out / "claims.json") as fh:
        doc = json.load(fh)
    assert doc["runs"]["simulated"] == 0 and doc["runs"]["resumed"] == 8 and doc["claims"] == first["claims"]
    assert doc["figures"] == [] and all((out / name).exists() for name in FIGURE_FILES)  # the first run's stay


def test_modes_hold_the_papers_scenes():
    for mode in MODES:
        pressure, curvature, exponent, null = experiment(mode)
        assert {2.0, 0.005} <= set(pressure.pressures) and pressure.R_ratios == (6.0,)
        assert null.pressures == (0.005,) and null.growths == ("uniform",) and null.growth_exponents == (0.5, 0.25)
        assert null.seeds == pressure.seeds and null.N == pressure.N
        assert curvature.pressures == (0.005,) and 6.0 in curvature.R_ratios and len(curvature.R_ratios) >= 3
        assert exponent.growth_exponents == (0.25,) and pressure.growth_exponents == (0.5,)
    assert experiment("quick")[0].N == 2000 and len(experiment("quick")[0].seeds) == 3
    assert experiment("full")[0].N == 15000


def test_pressure_and_curvature_overrides_reach_the_three_series():
    pressure, curvature, exponent, _ = experiment("full", pressures=(2.0, 0.005), R_ratios=(6.0, 10.0))
    assert pressure.pressures == exponent.pressures == (2.0, 0.005) and curvature.pressures == (0.005,)
    assert curvature.R_ratios == (6.0, 10.0) and pressure.R_ratios == exponent.R_ratios == (6.0,)
    assert pressure.N == 15000 and pressure.seeds == (1, 2, 3, 4, 5, 6)


def test_full_mode_has_enough_seeds_for_the_chirality_test_to_reject():
    from oddgrowth.analysis.fit.chirality import ALPHA
    from oddgrowth.analysis.fit.handedness import ensemble_test

    seeds = experiment("full")[0].seeds
    # every packing with the same handedness: the most extreme data, the smallest p the exact test can give
    assert ensemble_test([1.0 + 0.01 * k for k in range(len(seeds))], [1] * len(seeds))["p_value"] < ALPHA


@pytest.mark.parametrize("argv, match", [
    (["--quick", "--full"], "not allowed with argument"),
    (["--N", "5"], "--N=5 must be an integer in"),
    (["--seeds", "1,1"], "--seeds: [1, 1] has repeated values"),
    (["--pressures", "0.2,0.005"], "--pressures=0.2,0.005 must include 2 and 0.005 (the paper's two scenes)"),
    (["--pressures", "2,0.005,2"], "--pressures: [2.0, 0.005, 2.0] has repeated values"),
    (["--pressures", "2,0.005,x"], "--pressures"),
    (["--R-ratios", "4,10"], "--R-ratios=4,10 must include 6 (the paper's R/r_out)"),
    (["--workers", "0"], "--workers=0 must be an integer in"),
    (["--np", "2"], "--np=2 is the number of MPI ranks of the LAMMPS engine: give --engine lammps with it"),
    (["--engine", "lammps", "--np", "65"], "--np=65 must be an integer in [1, 64]"),
    (["--engine", "lammps", "--np", "2", "--workers", "3"], "--workers=3 x --np=2 = 6 processes exceed the 4 cores"),
    # every run as simulate checks it, the fits' options as fit checks them: before any folder is made
    (["--pressures", "2,0.005,1e5"], "--pressures: run N2000_P100000_Rr6_a0.5_s1: pressure=100000.0 must be <= 0.03 "
     "Kn = 60"),
    (["--fit-args=--bogus-flag"], "--fit-args='--bogus-flag': unrecognized arguments: --bogus-flag"),
    (["--bins", "100000"], "--bins=100000 must be an integer in [1, 10000]"),
])
def test_bad_arguments_one_line_exit_2(tmp_path, capsys, monkeypatch, argv, match):
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    code = main(["reproduce", *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and match in err
    assert not (tmp_path / "o").exists()


def test_engine_and_np_reach_every_simulate_command(tmp_path, subprocess_recorder, capsys):
    code = main(["reproduce", "--N", "200", "--seeds", "1", "--engine", "lammps", "--np", "2", "--out",
                 str(tmp_path / "out"), "--json", "--quiet", "--no-figures"])
    doc = json.loads(capsys.readouterr().out)
    calls = subprocess_recorder()
    assert code == 1 and len(doc["runs"]["failed"]) == 8  # the stand-in runs nothing: every run fails
    assert len(calls) == 8 and all(argv[:3] == ["-m", "oddgrowth", "simulate"] for argv in calls)
    assert all(argv[argv.index("--engine") + 1] == "lammps" and argv[argv.index("--np") + 1] == "2"
               for argv in calls)
    assert (doc["engine"], doc["mpi_ranks"]) == ("lammps", 2)
    assert {c["verdict"] for c in doc["claims"]} == {"inconclusive"}


def test_default_workers_leave_room_for_the_mpi_ranks(monkeypatch):
    from oddgrowth.cli import build_parser
    from oddgrowth.cli._run_options import run_options

    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    parser = build_parser()

    def workers(cores, *argv):
        monkeypatch.setattr(os, "cpu_count", lambda: cores)
        return run_options(parser.parse_args(["reproduce", "--out", "o", *argv]), default_workers=None).workers

    assert workers(2) == 2 and workers(1) == 1 and workers(8) == 2
    assert workers(2, "--engine", "lammps", "--np", "2") == 1 and workers(8, "--engine", "lammps", "--np", "4") == 2


def test_quick_fits_use_fewer_null_replicates_that_can_still_reject_and_the_user_wins():
    from oddgrowth.analysis.fit.chirality import ALPHA
    from oddgrowth.cli import build_parser
    from oddgrowth.cli._run_options import check_fit_arguments

    parser = build_parser()

    def replicates(mode, *user):  # the library's FitOptions of the mode, under --fit-args
        return fit_options(mode, check_fit_arguments(user)).null_replicates

    assert replicates("quick") == QUICK_NULL_REPLICATES and 1 / (1 + QUICK_NULL_REPLICATES) < ALPHA
    assert replicates("quick", "--null-replicates", "99") == 99  # given, even at fit's default: the user's
    assert replicates("full") == parser.parse_args(["fit", "x.npz"]).null_replicates  # fit's own default


def test_a_claims_or_figure_file_that_cannot_be_written_is_refused_before_the_sweeps(tmp_path, capsys,
                                                                                    subprocess_recorder):
    out = tmp_path / "out"
    (out / "claims.md").mkdir(parents=True)
    code = main(["reproduce", "--N", "200", "--seeds", "1", "--out", str(out), "--quiet"])
    err = capsys.readouterr().err
    assert code == 2 and err == f"oddgrowth: error: --out='{out / 'claims.md'}': is a directory; give a file name\n"
    assert subprocess_recorder() == [] and sorted(p.name for p in out.iterdir()) == ["claims.md"]


@pytest.fixture
def fake_runs(tmp_path, monkeypatch):
    """The sweeps' subprocesses replaced by tests/_sweep_fakes.py (run files at once, empty fit documents)."""
    import sys

    from _sweep_fakes import fake_interpreter

    python, env, calls = fake_interpreter(tmp_path)
    monkeypatch.setattr(sys, "executable", python)
    for key in ("ODDGROWTH_TEST_ARGV", "FAKE_FIT"):
        monkeypatch.setenv(key, env[key])
    return calls


def test_an_interrupt_while_the_figures_are_drawn_says_the_sweeps_are_kept(tmp_path, monkeypatch, capsys, fake_runs):
    """Issue 32: Ctrl-C after the sweeps (figures, claims) printed only ``oddgrowth: interrupted``.  Now the line
    says that the sweeps are complete and the same command makes the rest; the figure being written is not left
    half-written (nor its temporary file), no lock file stays; the rerun redoes no simulation."""
    import matplotlib.figure

    drawn = []
    real_savefig = matplotlib.figure.Figure.savefig

    def interrupted_in_the_second(self, fh, **kwargs):
        drawn.append(fh.name)
        if len(drawn) == 2:  # fig2.png: part of its bytes, then Ctrl-C
            fh.write(PNG)
            raise KeyboardInterrupt
        return real_savefig(self, fh, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", interrupted_in_the_second)
    out = tmp_path / "out"
    assert main(["reproduce", *TINY, "--out", str(out), "--quiet"]) == 130
    assert capsys.readouterr().err == (f"oddgrowth: interrupted: the sweeps are complete (kept in {out}) but not "
                                       "every figure and claims file was written; rerun the same command to make "
                                       "them (the sweeps are not redone)\n")
    assert sorted(p.name for p in out.iterdir()) == ["fig1.png", "fits", "logs", "runs", "sweep.csv", "sweep.json"]
    simulations = len(fake_runs("simulate"))
    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", real_savefig)
    main(["reproduce", *TINY, "--out", str(out), "--quiet"])  # (the empty fit documents are failed rows: exit 1)
    assert len(fake_runs("simulate")) == simulations
    assert {*FIGURE_FILES, "claims.json", "claims.md"} <= {p.name for p in out.iterdir()}


def test_an_interrupt_before_the_sweeps_says_nothing_was_done(tmp_path, monkeypatch, capsys, fake_runs):
    import oddgrowth.experiments.reproduction as reproduction

    def interrupted(out):
        raise KeyboardInterrupt

    monkeypatch.setattr(reproduction, "check_outputs", interrupted)
    assert main(["reproduce", *TINY, "--out", str(tmp_path / "out"), "--quiet"]) == 130
    assert capsys.readouterr().err == ("oddgrowth: interrupted: before the sweep started, nothing was simulated or "
                                       "fitted; rerun the same command to run it\n")
    assert fake_runs() == [] and not (tmp_path / "out").exists()


def test_reproduce_records_the_relaxer_in_claims_json(tmp_path, capsys, fake_runs):
    """Issue 29: ``reproduce --relax damped --drag 0.1`` runs every simulation with that relaxer and ``claims.json``
    records the relaxer every option as simulate used it (the others at simulate's defaults)."""
    from oddgrowth.numerics.md.parameters import SimulationParameters

    out = tmp_path / "out"
    main(["reproduce", *TINY, "--relax", "damped", "--drag", "0.1", "--out", str(out), "--quiet", "--no-figures"])
    calls = fake_runs("simulate")
    assert len(calls) == 8
    assert all(a[a.index("--relax") + 1] == "damped" and a[a.index("--drag") + 1] == "0.1" for a in calls)
    with open(out / "claims.json") as fh:
        doc = json.load(fh)
    library = SimulationParameters(N=200, pressure=2.0)
    assert doc["relaxer"] == {"relax": "damped", "drag": 0.1, "dt": library.dt, "gamma_n": library.gamma_n,
                              "f_tol": library.f_tol, "compression": library.compression}
    with open(out / "sweep.json") as fh:
        assert all(s["relax"] == "damped" and s["drag"] == 0.1 for s in json.load(fh)["specs"])


def test_reproduce_without_relaxer_options_records_simulates_defaults(tmp_path, capsys, fake_runs):
    from oddgrowth.numerics.md.parameters import SimulationParameters

    out = tmp_path / "out"
    main(["reproduce", *TINY, "--out", str(out), "--quiet"])
    assert all("--relax" not in a and "--drag" not in a for a in fake_runs("simulate"))
    with open(out / "claims.json") as fh:
        doc = json.load(fh)
    library = SimulationParameters(N=200, pressure=2.0)
    assert doc["relaxer"] == {k: getattr(library, k) for k in ("relax", "drag", "dt", "gamma_n", "f_tol",
                                                                "compression")}


def test_a_bad_relaxer_option_is_one_line_exit_2_before_anything(tmp_path, capsys):
    code = main(["reproduce", "--relax", "damped", "--drag", "-1", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "--drag: run " in err and "--drag=-1.0 must be >= 0" in err
    assert not (tmp_path / "o").exists()
