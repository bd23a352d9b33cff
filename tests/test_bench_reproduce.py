"""The series tables of ``benchmarks/bench_reproduce.py --tabulate-only`` (REPRODUCTION.md quotes them)."""

import importlib.util
import math
import pathlib
import sys

import pytest
from scipy import stats

BENCH = pathlib.Path(__file__).resolve().parents[1] / "benchmarks"


@pytest.fixture(scope="module")
def bench():
    sys.path.insert(0, str(BENCH))  # bench_reproduce imports its sibling _report
    try:
        spec = importlib.util.spec_from_file_location("bench_reproduce", BENCH / "bench_reproduce.py")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        yield module
    finally:
        sys.path.remove(str(BENCH))


def _row(pressure, seed, kappa, handedness):
    return {"status": "ok", "name": f"P{pressure}_s{seed}", "pressure": pressure, "R_ratio": 6.0, "seed": seed,
            "growth_exponent": 0.5, "odd_kappa": kappa, "odd_theta": -0.1, "odd_nu": 0.3, "elastic_nu": 0.2,
            "pressure_change": -0.01, "tangential_amplitude": 0.001 * handedness, "model": "odd",
            "handedness": handedness}


def test_series_table_holds_the_t_interval_the_counts_and_the_ensemble_p(bench):
    kappas = [0.01, 0.02, 0.04]
    runs = [_row(2.0, s, k, h) for s, k, h in zip((1, 2, 3), kappas, (1, 0, 1))]
    runs += [_row(0.005, s, 0.1, 0) for s in (1, 2, 3)]
    groups = [{"pressure": 2.0, "R_ratio": 6.0, "growth_exponent": 0.5, "ensemble": {"p_value": 0.25}}]
    lines = bench.series_tables(runs, groups)
    row = next(line for line in lines if line.startswith("| 2 |"))
    cells = [c.strip() for c in row.strip("|").split("|")]
    mean = sum(kappas) / 3
    half = stats.t.ppf(0.975, 2) * math.sqrt(sum((k - mean) ** 2 for k in kappas) / 2 / 3)  # independent of ours
    assert cells[:3] == ["2", "3", f"{mean:.3g} [{mean - half:.3g}, {mean + half:.3g}]"]
    assert cells[-3:] == ["odd: 3", "0: 1, 1: 2", "0.25"]
    low = next(line for line in lines if line.startswith("| 0.005 |"))
    assert low.rstrip().endswith("| - |")  # no ensemble fit recorded for that group
    assert not any(line.startswith("Series over R_ratio") for line in lines)  # one curvature only: no series
