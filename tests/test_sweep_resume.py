"""What a resumed sweep counts as done, what it reuses, its spec and lock (experiments/sweeps/resume.py)."""

import json
import os
import zipfile

import numpy as np
import pytest

from oddgrowth.experiments.sweeps.resume import (
    cached_document,
    file_identity,
    folder_lock,
    read_cache,
    read_document,
    run_is_complete,
    run_status,
    spec_conflict,
)
from oddgrowth.experiments.sweeps.spec import RunSpec, SweepSpec


def test_partial_or_foreign_files_never_count(tmp_path):
    broken = tmp_path / "run.npz"
    broken.write_bytes(b"PK\x03\x04 truncated")
    assert run_is_complete(str(broken)) is False
    np.savez(broken, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(False))
    assert run_is_complete(str(broken)) is False  # the growth relaxation did not finish
    np.savez(broken, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(True), N=np.int64(3), seed=np.int64(7))
    assert run_is_complete(str(broken)) is True
    with pytest.raises(ValueError, match="seed=7"):
        run_is_complete(str(broken), RunSpec(N=3, pressure=1.0, seed=1, R_ratio=6.0, growth_exponent=0.5))


def test_a_complete_file_of_another_engine_is_refused(tmp_path):
    path = tmp_path / "run.npz"
    np.savez(path, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(True), engine=np.str_("numpy"))
    run = RunSpec(N=3, pressure=1.0, seed=1, R_ratio=6.0, growth_exponent=0.5, engine="lammps")
    with pytest.raises(ValueError, match="engine='numpy', not 'lammps'"):
        run_is_complete(str(path), run)


def test_one_sweep_per_folder(tmp_path):
    lock = tmp_path / ".sweep.lock"
    with folder_lock(str(lock)), pytest.raises(ValueError, match="in use by another sweep"), folder_lock(str(lock)):
        pass
    with folder_lock(str(lock)):  # released: free again
        pass


def test_the_lock_file_is_removed_on_release_even_after_an_interrupt(tmp_path):
    """Issue 32: ``.sweep.lock`` stayed in the folder after every sweep, interrupted or not."""
    lock = tmp_path / ".sweep.lock"
    with pytest.raises(KeyboardInterrupt), folder_lock(str(lock)):
        assert lock.exists()
        raise KeyboardInterrupt
    assert not lock.exists()


def test_a_lock_file_removed_while_it_was_being_taken_is_taken_anew(tmp_path, monkeypatch):
    """The releasing sweep removes the lock file while another has just opened it (and then locks a file with no
    name): the other must not go on holding that file, it opens the lock's path again."""
    from oddgrowth.experiments.sweeps import resume as sweep_resume

    lock = tmp_path / ".sweep.lock"
    opened = []
    real_open = sweep_resume._open_lock

    def open_then_released(path):
        fh = real_open(path)
        if not opened:  # the first open: the holder releases it now, removing the file
            os.unlink(path)
        opened.append(os.fstat(fh.fileno()).st_ino)
        return fh

    monkeypatch.setattr(sweep_resume, "_open_lock", open_then_released)
    with folder_lock(str(lock)):
        assert len(opened) == 2 and lock.stat().st_ino == opened[1]
        with pytest.raises(ValueError, match="in use by another sweep"), folder_lock(str(lock)):
            pass
    assert not lock.exists()


def test_a_cached_fit_is_valid_only_for_its_inputs(tmp_path):
    data = tmp_path / "run.npz"
    data.write_bytes(b"one")
    ident = {"input": file_identity(str(data)), "options": ["--bins", "6"]}
    fit = tmp_path / "run.fit.json"
    fit.write_text(json.dumps({"identity": ident, "ok": True, "document": {}}))
    assert cached_document(str(fit), ident)["ok"] is True
    assert cached_document(str(fit), {**ident, "options": ["--bins", "7"]}) is None
    data.write_bytes(b"two, longer")  # the run file changed (size): its fit is stale
    assert cached_document(str(fit), {"input": file_identity(str(data)), "options": ["--bins", "6"]}) is None


def _complete_run(path, **extra):
    np.savez(path, positions_before=np.zeros((300, 2)), positions_after=np.ones((300, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(True), **extra)


def test_a_damaged_archive_is_not_complete_and_says_why(tmp_path):
    path = tmp_path / "run.npz"
    _complete_run(path)
    assert run_status(str(path)) == (True, "")
    with zipfile.ZipFile(path) as archive:
        info = archive.getinfo("positions_after.npy")
    data = bytearray(path.read_bytes())
    middle = info.header_offset + 30 + len(info.filename) + len(info.extra) + info.file_size // 2
    data[middle:middle + 4] = bytes(b ^ 0xFF for b in data[middle:middle + 4])
    path.write_bytes(bytes(data))
    assert run_status(str(path)) == (False, "damaged (member 'positions_after.npy' fails its CRC check)")
    path.write_bytes(bytes(data[: len(data) // 2]))  # truncated: no central directory
    assert run_status(str(path)) == (False, "damaged (BadZipFile: File is not a zip file)")
    np.savez(path, positions_before=np.zeros((3, 2)), converged_before=np.bool_(True))
    assert run_status(str(path)) == (False, "not a finished simulate output (no positions_after, converged_after)")
    np.savez(path, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(False))
    assert run_status(str(path)) == (False, "unfinished (the growth relaxation did not converge)")


def test_a_cached_record_of_another_form_is_stale_and_says_why(tmp_path):
    path = tmp_path / "run.fit.json"
    ident = {"input": {"size": 1, "mtime_ns": 2}, "options": []}
    assert read_cache(str(path), ident) == (None, "")  # no record yet: nothing to say
    for content, problem in (("[]", "a JSON list, not an object"), ("3", "a JSON int, not an object"),
                             ('{"ok": false}', "an object without identity"),
                             ('{"identity": 1, "ok": false}', "a failure without an error message")):
        path.write_text(content)
        assert read_cache(str(path), ident) == (None, problem)
        assert read_document(str(path)) == {"ok": False, "error": f"{path}: {problem}"}
    path.write_text(json.dumps({"identity": {**ident, "options": ["--bins", "7"]}, "ok": False, "error": "x"}))
    assert read_cache(str(path), ident) == (None, "")  # made from other inputs: the ordinary stale cache


def _finished(out, specs):
    out.mkdir(exist_ok=True)
    doc = {"specs": [s.to_dict() for s in specs], "runs": [{"name": r.name} for s in specs for r in s.runs()]}
    (out / "sweep.json").write_text(json.dumps(doc))


def test_a_folder_holds_one_sweep(tmp_path):
    out = tmp_path / "out"
    earlier = SweepSpec(pressures=(2.0, 0.005), seeds=(1, 2), N=200)
    assert spec_conflict(str(out), [earlier]) == ""  # nothing there yet
    _finished(out, [earlier])
    assert spec_conflict(str(out), [SweepSpec(pressures=(0.005, 2.0), seeds=(2, 1), N=200)]) == ""  # same runs
    # the same runs as two specs (the way reproduce gives them) resume it too
    halves = [SweepSpec(pressures=(2.0,), seeds=(1, 2), N=200), SweepSpec(pressures=(0.005,), seeds=(1, 2), N=200)]
    assert spec_conflict(str(out), halves) == ""
    assert spec_conflict(str(out), [SweepSpec(pressures=(2.0,), seeds=(1, 2), N=200)]) == (
        "holds a finished sweep of another spec (pressures [0.005, 2.0] there, [2.0] here); give another folder, "
        "or its spec to resume it")
    # the same lists, other combinations: the runs differ
    grid = [SweepSpec(pressures=(2.0,), seeds=(1,), N=200), SweepSpec(pressures=(0.005,), seeds=(2,), N=200),
            SweepSpec(pressures=(2.0, 0.005), seeds=(1, 2), R_ratios=(4.0,), N=200)]
    _finished(out, grid[:2])
    assert "(2 runs there, 4 here (0 not in this spec, 2 new))" in spec_conflict(
        str(out), [SweepSpec(pressures=(2.0, 0.005), seeds=(1, 2), N=200)])
    (out / "sweep.json").write_text("[1, 2]")
    assert spec_conflict(str(out), [earlier]).startswith("its sweep.json is not a readable sweep document (TypeError")


# --- growth fields (issue 28) -----------------------------------------------------------------------------------

#: the sweep.json of a sweep made before growth fields existed (its specs, its runs), as that code wrote it
OLD_SWEEP_JSON = {
    "format": "oddgrowth-sweep", "version": 1,
    "specs": [{"pressures": [2.0, 0.005], "seeds": [1], "R_ratios": [4.0, 6.0], "growth_exponents": [0.5],
               "N": 100, "engine": None}],
    "out": "old", "simulated": [], "skipped": [], "failed": [], "failed_groups": [],
    "runs": [{"name": f"N100_P{p}_Rr{q}_a0.5_s1", "status": "ok"} for p in ("2", "0.005") for q in ("4", "6")],
    "groups": [],
}


def _old_run_file(path, pressure, ratio):
    """A finished run file of a simulate from before growth fields: no ``growth``/``growth_json`` keys."""
    rng = np.random.default_rng(1)
    r, t = 10.0 * np.sqrt(rng.uniform(0, 1, 100)), rng.uniform(0, 2 * np.pi, 100)
    before = np.stack([r * np.cos(t), r * np.sin(t)], 1)
    np.savez(path, positions_before=before, positions_after=before + rng.normal(0, 1e-3, before.shape),
             center=np.zeros(2), pressure_before=np.float64(pressure), pressure_after=np.float64(pressure),
             converged_before=np.bool_(True), converged_after=np.bool_(True), N=np.int64(100), seed=np.int64(1),
             pressure_target=np.float64(pressure), R_ratio=np.float64(ratio), growth_exponent=np.float64(0.5),
             R=np.float64(ratio * 10.0), r_out=np.float64(10.0), engine=np.str_("numpy"))


def test_a_sweep_folder_of_before_growth_fields_resumes_unchanged(tmp_path):
    """Its spec (the same lists, read back by today's code) names the same runs: no conflict; its run files (no
    growth keys: the paper's sphere) are complete runs of those names; the whole sweep resumes without a simulate."""
    from _sweep_fakes import fake_interpreter

    from oddgrowth.experiments.sweeps import run_sweep

    out = tmp_path / "old"
    (out / "runs").mkdir(parents=True)
    (out / "sweep.json").write_text(json.dumps(OLD_SWEEP_JSON))
    spec = SweepSpec(**{k: tuple(v) if isinstance(v, list) else v for k, v in OLD_SWEEP_JSON["specs"][0].items()})
    assert [r.name for r in spec.runs()] == [r["name"] for r in OLD_SWEEP_JSON["runs"]]
    assert spec.to_dict() == OLD_SWEEP_JSON["specs"][0]
    assert spec_conflict(str(out), [spec]) == ""
    for run in spec.runs():
        path = out / "runs" / f"{run.name}.npz"
        _old_run_file(path, run.pressure, run.R_ratio)
        assert run_status(str(path), run) == (True, "")
    python, env, calls = fake_interpreter(tmp_path)
    lines: list[str] = []
    result = run_sweep(spec, str(out), python=python, env=env, log=lines.append, bins=6, bootstrap=0)
    assert calls("simulate") == [] and result.skipped == [r["name"] for r in OLD_SWEEP_JSON["runs"]]
    assert "sweep: 4 of 4 runs already complete (resumed)" in lines
    assert all(r["status"] == "ok" for r in result.rows), [r["error"] for r in result.rows]
    assert {(r["growth"], r["growth_params"]) for r in result.rows} == {
        ("sphere", json.dumps({"R": 40.0, "amplitude": 1.0}, sort_keys=True)),
        ("sphere", json.dumps({"R": 60.0, "amplitude": 1.0}, sort_keys=True))}


def test_a_run_file_of_another_growth_field_is_refused(tmp_path):
    from oddgrowth.theory.growth import GaussianBump

    path = tmp_path / "run.npz"
    _old_run_file(path, 2.0, 6.0)  # the paper's sphere
    scaled = RunSpec(N=100, pressure=2.0, seed=1, R_ratio=6.0, growth_exponent=0.5,
                     growth=(("amplitude", 0.25), ("name", "sphere")))
    with pytest.raises(ValueError, match=r"holds a run of the growth field \{'name': 'sphere', 'amplitude': 1.0\}, "
                                         r"not \{'amplitude': 0.25, 'name': 'sphere'\}"):
        run_status(str(path), scaled)
    field = GaussianBump(0.01, 3.0)
    np.savez(path, positions_before=np.zeros((3, 2)), positions_after=np.zeros((3, 2)),
             converged_before=np.bool_(True), converged_after=np.bool_(True), N=np.int64(100), seed=np.int64(1),
             pressure_target=np.float64(2.0), R_ratio=np.float64(np.nan), growth_exponent=np.float64(0.5),
             growth=np.str_("gaussian"), growth_json=np.str_(field.to_json()))
    gauss = RunSpec(N=100, pressure=2.0, seed=1, R_ratio=None, growth_exponent=0.5,
                    growth=tuple(sorted(field.to_dict().items())))
    assert run_status(str(path), gauss) == (True, "")
    other = RunSpec(N=100, pressure=2.0, seed=1, R_ratio=None, growth_exponent=0.5,
                    growth=tuple(sorted(GaussianBump(0.02, 3.0).to_dict().items())))
    with pytest.raises(ValueError, match=r"holds a run of the growth field .*'amplitude': 0.01"):
        run_status(str(path), other)
