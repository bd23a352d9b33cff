"""The chirality test's null refits: the data's own odd search by default (a cheaper one loses replicates' optima),
in one or several processes with the same result."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.fit.chirality import NULL_SEARCH, check_null_search, check_workers
from oddgrowth.analysis.fit.datasets import fit_datasets
from oddgrowth.analysis.fit.fit_profiles import fit_samples
from oddgrowth.analysis.fit.models import MAX_NFEV, N_POLISH

FITS = Path(__file__).resolve().parent / "data" / "fits"


def test_default_null_refits_find_what_a_cheap_search_misses_on_an_md_packing():
    """An MD packing (LAMMPS engine, P = 2): with one branch and 30 evaluations per replicate, some of the first 19
    null replicates' statistics fall more than 1 (chi2) below the default's, never the other way; the default is
    the data's own search, so the statistic of the data and of its replicates are computed alike.

    Which replicates a cheap search gets wrong depends on the replicates: with the sector grid anchored to the data
    (issue 27) md_P2_R6_s1, used here before, loses at most 0.95 in its first 19 (2 of its first 39 lose more than
    1; 4 of 19 with the old lab-frame grid), the LAMMPS packing 2.37 and 3.05 in two of its first 19."""
    assert NULL_SEARCH == (N_POLISH, MAX_NFEV)
    data = read_displacements(str(FITS / "lammps_P2_R6_s1.npz"))
    cheap, default = (fit_datasets([data], null_replicates=19, refits=0, **kw).joint.chirality
                      for kw in ({"null_search": (1, 30)}, {}))
    a, b = np.array(cheap["null_statistics"]), np.array(default["null_statistics"])
    assert a.size == b.size == 19 == default["n_null"]
    assert np.count_nonzero(a < b - 1.0) >= 2 and np.count_nonzero(b < a - 1.0) == 0
    assert default["statistic"] == cheap["statistic"]  # the data's own fit does not depend on the null search
    assert default["p_value"] == pytest.approx((1 + np.count_nonzero(b >= default["statistic"] * (1 - 1e-12))) / 20)


@pytest.mark.parametrize("bad", [(0, 30), (1, 0), (1.5, 30), (True, 30), (1,), (1, 2, 3), "1x30", None])
def test_bad_null_search_is_one_clear_error(bad):
    with pytest.raises(ValueError, match=r"must be \(n_polish, max_nfev\), two integers >= 1"):
        check_null_search(bad)


def test_fit_samples_checks_null_search_for_every_scene_model():
    sample = fit_datasets([read_displacements(str(FITS / "md_P2_R6_s1.npz"))], bins=12, bootstrap=0,
                          null_replicates=0, refits=0).samples[0].as_sample()
    for wall in ("clamped", "sliding"):
        with pytest.raises(ValueError, match="null_search"):
            fit_samples([sample], null_replicates=3, refits=0, wall=wall, null_search=(1, 0))


def test_parallel_null_refits_give_the_same_result_as_serial():
    """Two forked workers refit the replicates: the statistics, in order, and the p-value are identical."""
    data = read_displacements(str(FITS / "md_P0.005_R10_s1.npz"))
    serial, parallel = (fit_datasets([data], null_replicates=9, refits=0, workers=w).joint.chirality
                        for w in (1, min(2, os.cpu_count() or 1)))
    assert parallel["null_statistics"] == serial["null_statistics"] and len(serial["null_statistics"]) == 9
    assert parallel["p_value"] == serial["p_value"]


def test_parallel_refits_of_two_concurrent_fits_do_not_mix():
    """Each call hands its own refit function to its own workers: two calls from two threads at once (as two fits
    in one program would) each get their own results, in order."""
    from concurrent.futures import ThreadPoolExecutor

    from oddgrowth.analysis.fit import chirality

    replicates = [np.full(3, float(k)) for k in range(8)]

    def run(scale):
        return chirality._refit_all(lambda y: (scale * float(y.sum()), 0.0), replicates, 2)

    with ThreadPoolExecutor(2) as pool:
        first, second = pool.map(run, (1.0, -1.0))
    assert first == [(3.0 * k, 0.0) for k in range(8)]
    assert second == [(-3.0 * k, 0.0) for k in range(8)]


#: Run as a script: ``oddgrowth fit`` with 2 workers whose first refit signals the calling process (SIGTERM, or
#: SIGINT to the whole process group, as Ctrl-C does) and then waits to be ended; the workers' pids go to argv[2].
_INTERRUPTED_FIT = """
import os, signal, sys
from oddgrowth import cli
from oddgrowth.analysis.fit import chirality

how, pids = sys.argv[1], sys.argv[2]
plain = chirality._refit_one

def first_refit_interrupts(k):
    with open(pids, "a") as fh:
        fh.write(f"{os.getpid()}\\n")
    if k == 0:
        if how == "SIGTERM":
            os.kill(os.getppid(), signal.SIGTERM)
        else:
            os.killpg(os.getpgid(0), signal.SIGINT)
        signal.pause()  # until the pool ends this worker
    return plain(k)

chirality._refit_one = first_refit_interrupts
sys.exit(cli.main(["fit", sys.argv[3], "--workers", "2", "--null-replicates", "9", "--refits", "0", "--bins", "12",
                   "--plot", "fit.png", "--csv", "fit.csv"]))
"""
#: The rest of the line of an interrupted fit that wrote nothing (cli/fit.py).
NOTHING_WRITTEN = (": nothing was written (a fit keeps no partial results, so there is nothing to resume); "
                   "rerun the same command")


@pytest.mark.parametrize("how, status, word", [("SIGTERM", 143, "terminated"), ("SIGINT", 130, "interrupted")])
def test_interrupting_parallel_refits_is_one_line(tmp_path, how, status, word):
    """SIGTERM to ``fit --workers 2`` printed a traceback per worker (each inherited the command line's SIGTERM
    handler, and the pool's terminate() signals them); Ctrl-C too. Now one line, the exit status of the signal,
    no worker left.  The line says that nothing was written and there is nothing to resume (issue 32: it said just
    ``interrupted``), and nothing was: no ``--plot``/``--csv`` file, no temporary file."""
    driver, pids = tmp_path / "driver.py", tmp_path / "pids"
    driver.write_text(_INTERRUPTED_FIT)
    out = subprocess.run([sys.executable, str(driver), how, str(pids), str(FITS / "md_P0.005_R10_s1.npz")],
                         capture_output=True, text=True, timeout=300, start_new_session=True, cwd=tmp_path)
    assert out.returncode == status and out.stderr == f"oddgrowth: {word}{NOTHING_WRITTEN}\n", out.stderr[-2000:]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["driver.py", "pids"]
    workers = {int(line) for line in pids.read_text().split()}
    assert len(workers) >= 1
    for pid in workers:
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


@pytest.mark.parametrize("bad", [0, -1, 1.0, True, "2", 10**6])
def test_bad_workers_is_one_clear_error(bad):
    with pytest.raises(ValueError, match=r"workers=.* must be an integer in \[1, \d+\]"):
        check_workers(bad)


def test_cli_workers_out_of_range_is_one_line_and_exit_2():
    too_many = str((os.cpu_count() or 1) + 1)
    out = subprocess.run([sys.executable, "-m", "oddgrowth", "fit", str(FITS / "md_P2_R6_s1.npz"), "--workers",
                          too_many], capture_output=True, text=True, timeout=120)
    assert out.returncode == 2 and out.stdout == ""
    assert out.stderr.strip().count("\n") == 0 and "--workers" in out.stderr and "[1," in out.stderr


def test_mirror_image_gets_the_same_calibrated_test_with_the_opposite_theta():
    """MD packing and its mirror image (y -> -y), 19 null replicates each refitted with the default search: theta
    flips sign, the statistic, every replicate's statistic and the p-value are the same (mirror symmetry of the
    test; also checked ad hoc on N = 4000 and N = 15000 packings with 99 replicates)."""
    data = read_displacements(str(FITS / "md_P2_R6_s1.npz"))
    a, b = (fit_datasets([d], null_replicates=19, refits=0).joint for d in (data, data.mirrored()))
    assert b.odd.params["theta"] == pytest.approx(-a.odd.params["theta"], rel=1e-6)
    assert b.chirality["statistic"] == pytest.approx(a.chirality["statistic"], rel=1e-9)
    # 1e-5, not 1e-6: the profiles and replicates of the two are exactly mirror images (checked bit for bit), but
    # with the merged inner bins (issue 32) one replicate's odd refit ends 2e-6 (relative) apart: the optimiser's
    # path in a flat valley amplifies rounding; the p-value, counted from the statistics, is the same
    np.testing.assert_allclose(b.chirality["null_statistics"], a.chirality["null_statistics"], rtol=1e-5, atol=1e-9)
    assert b.chirality["p_value"] == a.chirality["p_value"]


#: Run as a script: ``oddgrowth fit --workers 2`` with SIGTERM raised inside the first fork's parent-side hook,
#: where Python drops an exception (``os.register_at_fork``; logging registers such hooks): the signal arrives
#: exactly while a worker is being forked.
_SIGNAL_DURING_FORK = """
import os, signal, sys
from oddgrowth import cli

fired = []

def after_fork_in_parent():
    if not fired:
        fired.append(True)
        signal.raise_signal(signal.SIGTERM)

os.register_at_fork(after_in_parent=after_fork_in_parent)
sys.exit(cli.main(["fit", sys.argv[1], "--workers", "2", "--null-replicates", "9", "--refits", "0", "--bins", "12"]))
"""


def test_a_signal_during_the_fork_of_a_worker_is_not_lost(tmp_path):
    """A SIGTERM that arrives while a refit worker is forked was dropped ("Exception ignored in ..." from the fork's
    hooks) and the fit ran on to exit 0 (or, with a worker waiting, hung in the pool's clean-up); the forks now
    hold interrupts and deliver them after."""
    driver = tmp_path / "driver.py"
    driver.write_text(_SIGNAL_DURING_FORK)
    out = subprocess.run([sys.executable, str(driver), str(FITS / "md_P0.005_R10_s1.npz")], capture_output=True,
                         text=True, timeout=300, start_new_session=True)
    assert out.returncode == 143 and out.stderr == f"oddgrowth: terminated{NOTHING_WRITTEN}\n", (out.returncode,
                                                                                               out.stderr[-2000:])
