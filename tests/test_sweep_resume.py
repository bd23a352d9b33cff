"""What a resumed sweep counts as done, and the folder lock (analysis/sweep_resume.py)."""

import json

import numpy as np
import pytest

from oddgrowth.analysis.sweep_resume import cached_document, file_identity, folder_lock, run_is_complete
from oddgrowth.analysis.sweep_spec import RunSpec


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


def test_a_cached_fit_is_valid_only_for_its_inputs(tmp_path):
    data = tmp_path / "run.npz"
    data.write_bytes(b"one")
    ident = {"input": file_identity(str(data)), "options": ["--bins", "6"]}
    fit = tmp_path / "run.fit.json"
    fit.write_text(json.dumps({"identity": ident, "ok": True}))
    assert cached_document(str(fit), ident)["ok"] is True
    assert cached_document(str(fit), {**ident, "options": ["--bins", "7"]}) is None
    data.write_bytes(b"two, longer")  # the run file changed (size): its fit is stale
    assert cached_document(str(fit), {"input": file_identity(str(data)), "options": ["--bins", "6"]}) is None
