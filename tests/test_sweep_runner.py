"""The sweep runner (experiments/sweeps/runner.py) end to end on tiny packings, and ``oddgrowth sweep`` resuming it.

One real sweep of two specs (N = 200, one pressure; two seeds at R/r_out = 6, and seed 1 again at
R/r_out = 4 from the same jammed packing) is run once for the module; the resume test then removes
one run and leaves a stale temporary file behind.  The command line's resume is checked on the same
folder (a second sweep would double the cost).  How the runner builds simulate's command line
(engine, MPI ranks, shared packings) is checked with a stand-in interpreter that runs no MD.
"""

import csv
import json
import os
import shutil
import sys

import numpy as np
import pytest
from _sweep_fakes import JOB_AS_ARGV, fake_interpreter

from oddgrowth.cli import main
from oddgrowth.experiments.sweeps import (
    CSV_FIELDS,
    FitOptions,
    SweepSpec,
    fit_summary,
    run_sweep,
    tangential_amplitude,
)
from oddgrowth.experiments.sweeps.worker import worker_argv
from oddgrowth.numerics.md import lammps_engine

#: Tiny but fittable: 200 disks in 6 radial bins (inside the fitter's wall cut) leave 5 bins of >= 10 disks.
TINY = {"N": 200, "pressures": (0.5,)}
SPECS = (SweepSpec(seeds=(1, 2), R_ratios=(6.0,), **TINY), SweepSpec(seeds=(1,), R_ratios=(4.0,), **TINY))
#: Fast fits: naive errors, the chirality test uncalibrated, no bootstrap refits near a resonance.
FIT_ARGS = FitOptions(null_replicates=0, refits=0)
FIT_OPTIONS = {"bins": 6, "bootstrap": 0, "fit_options": FIT_ARGS}
WORKERS = min(2, os.cpu_count() or 1)
NAMES = ["N200_P0.5_Rr6_a0.5_s1", "N200_P0.5_Rr6_a0.5_s2", "N200_P0.5_Rr4_a0.5_s1"]


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "out"
    lines = []
    result = run_sweep(SPECS, str(out), workers=WORKERS, log=lines.append, **FIT_OPTIONS)
    return out, result, lines


def test_rows_match_the_run_files_and_the_fits(sweep):
    out, result, lines = sweep
    assert [r["name"] for r in result.rows] == NAMES
    assert result.failed == [] and sorted(result.simulated) == sorted(r["name"] for r in result.rows)
    for row in result.rows:
        assert row["status"] == "ok" and row["error"] == "", row["error"]
        with np.load(out / row["run_file"]) as a:
            assert row["pressure_before"] == float(a["pressure_before"])
            assert row["pressure_after"] == float(a["pressure_after"])
            assert row["packing_fraction_before"] == float(a["packing_fraction_before"])
            assert row["R"] == pytest.approx(row["R_ratio"] * float(a["r_out"]), rel=1e-12)
            A, s = tangential_amplitude(a["positions_before"], a["positions_after"], a["center"], float(a["r_out"]))
            # the row says what the file was made with: simulate's default engine, on one process
            assert (row["engine"], row["mpi_ranks"]) == (str(a["engine"]), int(a["mpi_ranks"])) == ("numpy", 1)
        with open(out / row["fit_file"]) as fh:
            fit = fit_summary(json.load(fh)["document"])
        assert row["odd_nu"] == fit["odd"]["params"]["nu"] and row["elastic_nu"] == fit["elastic"]["params"]["nu"]
        assert row["model"] == fit["model"]
        assert row["fit_seconds"] > 0  # the fit's wall time, for benchmarks/bench_reproduce.py
        if fit["tangential"][0] is None:  # until the fitter reports its own model-free amplitude
            assert (row["tangential_amplitude"], row["tangential_stderr"]) == (A, s)
        assert row["pressure_change"] == pytest.approx((row["pressure_after"] - row["pressure_before"])
                                                       / row["pressure_before"], rel=1e-12)
    # the R/r_out = 4 run started from the jammed packing of the R/r_out = 6 run of its seed
    first, second, shared = result.rows
    assert shared["initial_from"] == first["name"] and first["initial_from"] == second["initial_from"] == ""
    assert shared["packing_fraction_before"] == first["packing_fraction_before"]
    assert first["packing_fraction_before"] != second["packing_fraction_before"]
    assert any("ETA" in line for line in lines)
    # one ensemble fit per group of at least two seeds
    assert [g["group"] for g in result.groups] == ["N200_P0.5_Rr6_a0.5", "N200_P0.5_Rr4_a0.5"]
    ensemble, single = result.groups
    assert ensemble["runs"] == NAMES[:2] and ensemble["ok"], ensemble.get("error")
    assert ensemble["ensemble"]["n_plus"] + ensemble["ensemble"]["n_minus"] + ensemble["ensemble"]["n_zero"] == 2
    assert single["runs"] == NAMES[2:] and "ensemble" not in single


def test_csv_and_json_hold_the_same_rows(sweep):
    out, result, _ = sweep
    with open(out / "sweep.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert tuple(table[0]) == CSV_FIELDS and len(table) == len(result.rows)
    with open(out / "sweep.json") as fh:
        doc = json.load(fh)
    assert doc["format"] == "oddgrowth-sweep" and doc["specs"][0]["pressures"] == [0.5]
    for line, row, stored in zip(table, result.rows, doc["runs"]):
        assert stored == json.loads(json.dumps(row))
        for key in ("pressure_before", "odd_nu", "tangential_amplitude"):
            assert float(line[key]) == row[key]  # repr round-trips floats exactly
    assert not [f for f in os.listdir(out) if f.endswith(".tmp")]


def test_resume_after_an_interruption(sweep):
    out, first, _ = sweep
    runs = out / "runs"
    victim = runs / (first.rows[2]["name"] + ".npz")
    kept = runs / (first.rows[0]["name"] + ".npz")
    kept_mtime = kept.stat().st_mtime_ns
    victim.unlink()  # killed before it was written ...
    stale = runs / f".{victim.name}.12345.deadbeef.tmp"
    stale.write_bytes(b"PK\x03\x04 half a zip")  # ... with the temporary file of the dead writer left behind
    lines = []
    again = run_sweep(SPECS, str(out), workers=WORKERS, log=lines.append, **FIT_OPTIONS)
    assert again.skipped == NAMES[:2] and again.simulated == [NAMES[2]]
    assert kept.stat().st_mtime_ns == kept_mtime and not stale.exists()
    assert any("stale temporary" in line for line in lines)
    assert again.rows[:2] == first.rows[:2]  # untouched runs: identical rows, fits read from their cache
    redone, before = again.rows[2], first.rows[2]
    assert redone["pressure_after"] == before["pressure_after"]  # deterministic: the same physics again
    assert redone["odd_nu"] == before["odd_nu"]


def test_runner_argument_errors(tmp_path):
    spec = SweepSpec(pressures=(1.0,), seeds=(1,), N=200)
    with pytest.raises(ValueError, match="workers=0"):
        run_sweep(spec, str(tmp_path / "o"), workers=0)
    with pytest.raises(ValueError, match=r"workers=.* cores"):
        run_sweep(spec, str(tmp_path / "o"), workers=(os.cpu_count() or 1) + 1)
    with pytest.raises(ValueError, match="does not exist"):
        run_sweep(spec, str(tmp_path / "no" / "such"))
    (tmp_path / "file").write_text("x")
    with pytest.raises(ValueError, match="not a folder"):
        run_sweep(spec, str(tmp_path / "file"))


def _cli(out, *argv):
    return main(["sweep", "--pressures", "0.5", "--N", "200", "--bins", "6", "--bootstrap", "0",
                 "--fit-args=--null-replicates 0 --refits 0", "--out", str(out), "--quiet", *argv])


def test_cli_resumes_a_finished_sweep_and_prints_json(sweep, tmp_path, capsys):
    # the command line spans one grid; the module's sweep is two specs, so its R/r_out = 6 runs and their
    # records are copied (mtimes kept: the fits stay cached) into a folder of their own
    out, result, _ = sweep
    copy = tmp_path / "copy"
    for sub in ("runs", "fits"):
        (copy / sub).mkdir(parents=True)
    for name in NAMES[:2]:
        shutil.copy2(out / "runs" / f"{name}.npz", copy / "runs")
        for kind in ("fit", "profile"):
            shutil.copy2(out / "fits" / f"{name}.{kind}.json", copy / "fits")
    shutil.copy2(out / "fits" / "N200_P0.5_Rr6_a0.5.ensemble.json", copy / "fits")
    code = _cli(copy, "--seeds", "1,2", "--R-ratios", "6", "--json")
    captured = capsys.readouterr()
    assert code == 0 and captured.err == ""
    doc = json.loads(captured.out)
    assert doc["simulated"] == [] and doc["skipped"] == NAMES[:2] and doc["failed"] == doc["failed_groups"] == []
    assert doc["runs"] == json.loads(json.dumps(result.rows[:2]))  # fits read from their cache
    assert _cli(copy, "--seeds", "1,2", "--R-ratios", "6") == 0  # the same spec again: a resume, as often as asked
    assert "0 simulated, 2 resumed, 0 failed" in capsys.readouterr().out


def _tree(folder):
    return {str(p.relative_to(folder)): (p.read_bytes() if p.is_file() else None) for p in sorted(folder.rglob("*"))}


@pytest.mark.parametrize("argv, differs", [
    (["--seeds", "1,2", "--R-ratios", "6"], "R_ratios [4.0, 6.0] there, [6.0] here"),
    (["--seeds", "1,2,3", "--R-ratios", "6,4"], "seeds [1, 2] there, [1, 2, 3] here"),
    (["--seeds", "1", "--R-ratios", "6", "--N", "300"], "N [200] there, [300] here; seeds [1, 2] there, [1] here"),
])
def test_a_sweep_of_another_spec_is_refused_in_a_finished_sweeps_folder(sweep, capsys, argv, differs):
    # a folder holds one sweep: another grid is refused before any work (not merged, not written over)
    out = sweep[0]
    before = _tree(out)
    code = _cli(out, *argv)
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert err.startswith(f"oddgrowth: error: --out={str(out)!r}: holds a finished sweep of another spec ({differs}")
    assert "give another folder, or its spec to resume it" in err
    assert _tree(out) == before  # sweep.csv, sweep.json, every run, fit and log as they were


#: A stand-in for the interpreter of the worker processes: records its arguments and its job document (one JSON
#: object a line: ``{"argv": ..., "job": ...}``), runs nothing, fails (exit 3).
RECORDER = """#!{python}
import json, os, sys
job = json.load(sys.stdin)
with open(os.environ["ODDGROWTH_TEST_ARGV"], "a") as fh:
    fh.write(json.dumps({{"argv": sys.argv[1:], "job": job}}) + "\\n")
sys.exit(3)
"""


def test_engine_and_mpi_ranks_reach_every_simulate_command(tmp_path, monkeypatch):
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    monkeypatch.setattr(os, "cpu_count", lambda: 4)
    recorder = tmp_path / "python"
    recorder.write_text(RECORDER.format(python=sys.executable))
    recorder.chmod(0o755)
    record = tmp_path / "argv.jsonl"
    spec = SweepSpec(pressures=(0.5,), seeds=(1,), R_ratios=(6.0, 4.0), N=200, engine="lammps")
    result = run_sweep(spec, str(tmp_path / "out"), workers=2, mpi_ranks=2, python=str(recorder),
                       env={**os.environ, "ODDGROWTH_TEST_ARGV": str(record)}, log=lambda line: None)
    calls = [json.loads(line) for line in record.read_text().splitlines()]
    # the first run is jammed here; the second was to start from its packing, and runs in full after it failed
    assert [c["argv"] for c in calls] == [worker_argv("")[1:]] * 2  # the library's worker, not the command line
    for call in calls:
        job = call["job"]
        parameters = json.loads(job["parameters"])
        assert job["kind"] == "simulate" and job["initial"] is None
        assert parameters["engine"] == "lammps" and parameters["mpi_ranks"] == 2
    assert result.failed == [r.name for r in spec.runs()]
    assert [(r["status"], r["engine"], r["mpi_ranks"]) for r in result.rows] == [("failed", "lammps", 2)] * 2
    with open(tmp_path / "out" / "sweep.csv", newline="") as fh:
        assert [(line["engine"], line["mpi_ranks"]) for line in csv.DictReader(fh)] == [("lammps", "2")] * 2


def test_resources_are_checked_before_the_folder_is_made(tmp_path, monkeypatch):
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    monkeypatch.setattr(os, "cpu_count", lambda: 2)
    spec = SweepSpec(pressures=(0.5,), seeds=(1,), N=200, engine="lammps")
    with pytest.raises(ValueError, match="workers=2 x mpi_ranks=2 = 4 processes exceed the 2 cores"):
        run_sweep(spec, str(tmp_path / "out"), workers=2, mpi_ranks=2)
    with pytest.raises(ValueError, match="mpi_ranks=2: only engine='lammps'"):
        run_sweep(SweepSpec(pressures=(0.5,), seeds=(1,), N=200), str(tmp_path / "out"), mpi_ranks=2)
    assert not (tmp_path / "out").exists()



#: A stand-in simulate: writes a complete run file (random disks, no MD) at the pressure of its ``--initial``
#: packing (``RECOMPRESS=0``: a simulate that grows a given packing as it is) or at ``--pressure`` (``=1``);
#: records the command line its job document stands for (:mod:`_sweep_fakes`); a fit prints an empty fit document.
FAKE_SIMULATE = """#!{python}
import json, os, sys
job = json.load(sys.stdin)
""" + JOB_AS_ARGV + """
argv = job_as_argv(job)
with open(os.environ["ODDGROWTH_TEST_ARGV"], "a") as fh:
    fh.write(json.dumps(argv) + "\\n")
if argv[0] != "simulate":  # a fit: an empty fit document (no models fitted)
    print("{{}}")
    sys.exit(0)
import numpy as np
opt = {{argv[i]: argv[i + 1] for i in range(1, len(argv) - 1) if argv[i].startswith("--")}}
pressure = float(opt["--pressure"])
if "--initial" in opt and os.environ["RECOMPRESS"] == "0":
    with np.load(opt["--initial"]) as a:
        pressure = float(a["pressure_before"])
x = np.random.default_rng(int(opt["--seed"])).uniform(-7, 7, (400, 2))
np.savez(opt["--out"], positions_before=x, positions_after=x * 1.001, converged_before=True,
         converged_after=True, N=int(opt["--N"]), seed=int(opt["--seed"]), pressure_target=float(opt["--pressure"]),
         R_ratio=float(opt["--R-ratio"]), growth_exponent=float(opt["--growth-exponent"]), r_out=10.0,
         R=60.0, center=np.zeros(2), pressure_before=pressure, pressure_after=pressure,
         initial_file=opt.get("--initial", ""))
"""


@pytest.mark.parametrize("recompress", [True, False])
def test_pressure_chain_recompresses_each_seed_from_the_next_lower_pressure(tmp_path, recompress):
    fake = tmp_path / "python"
    fake.write_text(FAKE_SIMULATE.format(python=sys.executable))
    fake.chmod(0o755)
    record = tmp_path / "argv.jsonl"
    spec = SweepSpec(pressures=(2.0, 0.005, 0.2), seeds=(1,), R_ratios=(6.0, 4.0), N=200)
    result = run_sweep(spec, str(tmp_path / "out"), chain_pressures=True, python=str(fake), log=lambda line: None,
                       bins=6, bootstrap=0,
                       env={**os.environ, "ODDGROWTH_TEST_ARGV": str(record), "RECOMPRESS": str(int(recompress))})
    calls = [json.loads(line) for line in record.read_text().splitlines()]
    started = {os.path.basename(c[c.index("--out") + 1])[:-4]:
               os.path.basename(c[c.index("--initial") + 1])[:-4] if "--initial" in c else ""
               for c in calls if c[0] == "simulate"}
    # jammed from scratch only at the lowest pressure; each higher pressure from the next lower; R/r_out = 4
    # from the same pressure's packing
    assert started == {"N200_P0.005_Rr6_a0.5_s1": "", "N200_P0.2_Rr6_a0.5_s1": "N200_P0.005_Rr6_a0.5_s1",
                       "N200_P2_Rr6_a0.5_s1": "N200_P0.2_Rr6_a0.5_s1",
                       "N200_P0.005_Rr4_a0.5_s1": "N200_P0.005_Rr6_a0.5_s1",
                       "N200_P0.2_Rr4_a0.5_s1": "N200_P0.2_Rr6_a0.5_s1", "N200_P2_Rr4_a0.5_s1": "N200_P2_Rr6_a0.5_s1"}
    failed = {r["name"]: r["error"] for r in result.rows if r["status"] == "failed"}
    if recompress:
        assert failed == {}
    else:  # every run at a pressure above the lowest holds the lowest pressure's packing: refused, saying why
        assert sorted(failed) == sorted(n for n in started if "P0.005" not in n)
        assert all("is not the target" in e and "--initial packing to its --pressure" in e for e in failed.values())


def _fake_sweep(tmp_path, **kwargs):
    """Two seeds (one group) with the stand-in interpreter (:mod:`_sweep_fakes`): ``(result, lines, calls)``."""
    python, env, calls = fake_interpreter(tmp_path)
    lines: list[str] = []
    spec = SweepSpec(pressures=(0.5,), seeds=(1, 2), N=100)
    result = run_sweep(spec, str(tmp_path / "out"), python=python, env=env, log=lines.append, bins=6, bootstrap=0,
                       **kwargs)
    return result, lines, calls


def _flip_bytes(path, member, count=4):
    """Flip ``count`` bytes inside the data of ``member`` of the ZIP archive ``path`` (its CRC no longer matches)."""
    import zipfile

    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo(member)
    with open(path, "r+b") as fh:
        fh.seek(info.header_offset + 26)
        name_length, extra_length = np.frombuffer(fh.read(4), dtype="<u2")
        start = info.header_offset + 30 + int(name_length) + int(extra_length) + info.file_size // 2
        fh.seek(start)
        data = bytearray(fh.read(count))
        fh.seek(start)
        fh.write(bytes(b ^ 0xFF for b in data))


def test_a_damaged_run_file_is_simulated_again_saying_so(tmp_path):
    first, _, calls = _fake_sweep(tmp_path)
    assert first.failed == [] and len(calls("simulate")) == 2
    name = first.rows[1]["name"]
    damaged = tmp_path / "out" / "runs" / f"{name}.npz"
    _flip_bytes(damaged, "positions_after.npy")
    again, lines, calls = _fake_sweep(tmp_path)  # no BadZipFile: the resume check tests every member's CRC
    assert f"sweep: runs/{name}.npz is damaged (member 'positions_after.npy' fails its CRC check): " \
           "simulating it again" in lines
    assert again.skipped == [first.rows[0]["name"]] and again.simulated == [name] and again.ok
    assert [c[c.index("--out") + 1] for c in calls("simulate")[2:]] == [str(damaged)]
    assert [_without_time(r) for r in again.rows] == [_without_time(r) for r in first.rows]  # written anew


def _without_time(row):
    return {k: v for k, v in row.items() if k != "fit_seconds"}


@pytest.mark.parametrize("record, problem", [
    (lambda ident: [1, 2], "a JSON list, not an object"),
    (lambda ident: "fit", "a JSON str, not an object"),
    # objects made from the very same inputs (so the old cache check trusted them), missing what a record has
    (lambda ident: {"identity": ident}, "an object without ok"),
    (lambda ident: {"identity": ident, "ok": True}, "ok without a document object"),
    (lambda ident: {"identity": ident, "ok": True, "document": [1]}, "ok without a document object"),
    (lambda ident: {"identity": ident, "ok": False}, "a failure without an error message"),
])
def test_a_cached_fit_of_another_form_is_refitted_saying_so(tmp_path, record, problem):
    first, _, calls = _fake_sweep(tmp_path)
    name = first.rows[0]["name"]
    cached = tmp_path / "out" / "fits" / f"{name}.fit.json"
    cached.write_text(json.dumps(record(json.loads(cached.read_text())["identity"])))
    fits_before = len(calls("fit"))
    again, lines, calls = _fake_sweep(tmp_path)  # no AttributeError, KeyError: a record of another form is stale
    assert f"sweep: fits/{name}.fit.json is not a record of this sweep ({problem}): fitting again" in lines, lines
    assert [c[1] for c in calls("fit")[fits_before:]] == [str(tmp_path / "out" / "runs" / f"{name}.npz")]
    assert again.ok and [_without_time(r) for r in again.rows] == [_without_time(r) for r in first.rows]


def test_an_unreadable_cached_fit_is_refitted_saying_so(tmp_path):
    first, _, _ = _fake_sweep(tmp_path)
    name = first.rows[0]["name"]
    (tmp_path / "out" / "fits" / f"{name}.fit.json").write_text("{")
    again, lines, _ = _fake_sweep(tmp_path)
    assert f"sweep: fits/{name}.fit.json is not a record of this sweep (unreadable (JSONDecodeError: Expecting " \
           "property name enclosed in double quotes: line 1 column 2 (char 1))): fitting again" in lines, lines
    assert again.ok


def test_runs_of_other_growth_fields_share_the_jammed_packing_and_carry_their_field(tmp_path):
    """Runs that differ only in the growth field or its amplitude start from one jammed packing (``--initial``),
    as runs differing in R/r_out do; their rows carry the field (``growth``, ``growth_params``, empty R_ratio)."""
    python, env, calls = fake_interpreter(tmp_path)
    spec = SweepSpec(pressures=(0.5,), seeds=(1,), N=100, growths=("sphere", "gaussian", "inclusion"),
                     amplitudes=(0.25, 1.0), widths=(3.0,), r_ins=(2.0,), deltas=(0.02,))
    result = run_sweep(spec, str(tmp_path / "out"), python=python, env=env, log=lambda line: None, bins=6,
                       bootstrap=0)
    names = [r["name"] for r in result.rows]
    assert names == ["N100_P0.5_Rr6_A0.25_a0.5_s1", "N100_P0.5_Rr6_a0.5_s1", "N100_P0.5_gaussian_A0.25_W3_a0.5_s1",
                     "N100_P0.5_gaussian_A1_W3_a0.5_s1", "N100_P0.5_inclusion_rin2_D0.02_a0.5_s1"]
    started = {os.path.basename(c[c.index("--out") + 1])[:-4]: c for c in calls("simulate")}
    source = [n for n, c in started.items() if "--initial" not in c]
    assert source == [names[0]]  # one jammed packing for all five
    assert all(os.path.basename(c[c.index("--initial") + 1]) == names[0] + ".npz"
               for n, c in started.items() if n != names[0])
    rows = {r["name"]: r for r in result.rows}
    assert (rows[names[0]]["growth"], json.loads(rows[names[0]]["growth_params"])) == \
        ("sphere", {"R": 60.0, "amplitude": 0.25})
    assert (rows[names[3]]["growth"], json.loads(rows[names[3]]["growth_params"])) == \
        ("gaussian", {"amplitude": 1.0, "width": 3.0})
    assert rows[names[3]]["R_ratio"] is None and rows[names[3]]["R"] is None
    assert json.loads(rows[names[4]]["growth_params"]) == {"delta": 0.02, "inner": "clamped", "r_in": 2.0}
    groups = {g["group"]: g for g in result.groups}
    assert groups["N100_P0.5_gaussian_A1_W3_a0.5"]["growth_params"] == {"amplitude": 1.0, "width": 3.0}
    with open(tmp_path / "out" / "sweep.csv") as fh:
        header = next(csv.reader(fh))
    assert header[header.index("growth_exponent") + 1: header.index("growth_exponent") + 3] == \
        ["growth", "growth_params"]
