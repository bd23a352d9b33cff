"""The grid of a sweep (analysis/sweep_spec.py): validation, run names, simulate's command line, resources."""

import pytest

from oddgrowth.analysis.sweep_spec import MAX_N, RunSpec, SweepSpec, check_run_resources
from oddgrowth.numerics.md import lammps_engine


@pytest.mark.parametrize("kwargs, match", [
    ({"pressures": (), "seeds": (1,)}, "pressures: the list is empty"),
    ({"pressures": (1.0, -2.0), "seeds": (1,)}, "pressures: -2.0 must be finite and > 0"),
    ({"pressures": (1.0, 1.0), "seeds": (1,)}, "pressures: .* repeated"),
    ({"pressures": (1.0,), "seeds": (-1,)}, "seeds: -1 must be an integer >= 0"),
    ({"pressures": (1.0,), "seeds": (1,), "R_ratios": (0.5,)}, "R_ratios: 0.5 must be finite and > 0.5"),
    ({"pressures": (1.0,), "seeds": (1,), "N": 10}, "N=10 must be an integer in"),
    ({"pressures": (1.0,), "seeds": (1,), "N": MAX_N + 1}, "N=.* must be an integer in"),
    ({"pressures": (1.0,), "seeds": (1,), "engine": "gromacs"}, "engine='gromacs'"),
    ({"pressures": tuple(range(1, 65)), "seeds": tuple(range(9))}, "runs; at most"),
    ({"pressures": tuple(range(1, 66)), "seeds": (1,)}, "pressures: 65 values; at most 64"),
])
def test_spec_errors_name_the_field(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SweepSpec(**kwargs)


def _value(argv, flag):
    return argv[argv.index(flag) + 1]


def test_simulate_argv_states_the_engine_and_its_mpi_ranks():
    lammps = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.25, engine="lammps")
    argv = lammps.simulate_argv("out.npz", initial="src.npz", mpi_ranks=3, options=("--drag", "0.3"))
    assert argv[0] == "simulate" and _value(argv, "--engine") == "lammps" and _value(argv, "--np") == "3"
    assert _value(argv, "--initial") == "src.npz" and _value(argv, "--growth-exponent") == "0.25"
    assert argv[-2:] == ["--drag", "0.3"]
    assert _value(lammps.simulate_argv("out.npz"), "--np") == "1"  # stated even at the default of 1 rank
    numpy_run = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5, engine="numpy")
    default = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5)
    assert "--np" not in numpy_run.simulate_argv("o.npz") and "--engine" not in default.simulate_argv("o.npz")
    for run in (numpy_run, default):
        with pytest.raises(ValueError, match="mpi_ranks=2: only engine='lammps'"):
            run.simulate_argv("o.npz", mpi_ranks=2)


def test_mpi_ranks_are_not_part_of_a_runs_name():
    run = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5, engine="lammps")
    assert run.name == "N200_P0.5_Rr6_a0.5_s1_lammps" and run.group == "N200_P0.5_Rr6_a0.5_lammps"


@pytest.mark.parametrize("engines, workers, ranks, match", [
    ([None], 1, 2, "mpi_ranks=2: only engine='lammps'"),
    (["numpy", "lammps"], 1, 2, "mpi_ranks=2: only engine='lammps'.*engine='numpy'"),
    (["lammps"], 1, 0, r"mpi_ranks=0 must be an integer in \[1, 64\]"),
    (["lammps"], 1, 65, r"mpi_ranks=65 must be an integer in \[1, 64\]"),
    (["lammps"], 1, 1.5, "mpi_ranks=1.5 must be an integer"),
    (["lammps"], 1, True, "mpi_ranks=True must be an integer"),
    (["lammps"], 3, 2, "workers=3 x mpi_ranks=2 = 6 processes exceed the 4 cores"),
    (["lammps"], 0, 1, r"workers=0 must be an integer in \[1, 4\]"),
    ([None], 5, 1, r"workers=5 must be an integer in \[1, 4\]"),
])
def test_resources_are_checked_naming_the_field(monkeypatch, engines, workers, ranks, match):
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    with pytest.raises(ValueError, match=match):
        check_run_resources(engines, workers=workers, mpi_ranks=ranks, cores=4)


def test_resources_within_the_cores_pass(monkeypatch):
    monkeypatch.setattr(lammps_engine, "available", lambda: True)
    assert check_run_resources(["lammps"], workers=2, mpi_ranks=2, cores=4) == (2, 2)
    assert check_run_resources([None, "numpy"], workers=4, cores=4) == (4, 1)


def test_a_missing_lammps_extra_is_refused_before_any_run(monkeypatch):
    monkeypatch.setattr(lammps_engine, "available", lambda: False)
    with pytest.raises(ValueError, match=r"engine='lammps': .*oddgrowth\[lammps\]"):
        check_run_resources(["lammps"], workers=1, cores=4)
    assert check_run_resources(["numpy"], workers=1, cores=4) == (1, 1)  # only the LAMMPS engine needs it


def test_a_runs_simulation_parameters_are_simulates():
    from oddgrowth.numerics.md.parameters import LAMMPS_DRAG

    run = RunSpec(N=200, pressure=0.5, seed=3, R_ratio=4.0, growth_exponent=0.25)
    p = run.simulation_parameters()
    assert (p.N, p.pressure, p.seed, p.R_ratio, p.growth_exponent, p.engine, p.relax) == \
        (200, 0.5, 3, 4.0, 0.25, "numpy", "newton")
    lammps = RunSpec(N=200, pressure=0.5, seed=3, R_ratio=4.0, growth_exponent=0.25, engine="lammps")
    q = lammps.simulation_parameters(mpi_ranks=2)  # simulate --engine lammps: damped, LAMMPS's wall, its drag
    assert (q.engine, q.relax, q.wall_convention, q.drag, q.mpi_ranks) == ("lammps", "damped", "lammps", LAMMPS_DRAG, 2)


@pytest.mark.parametrize("kwargs, match", [
    ({"pressures": (2.0, 61.0), "seeds": (1,)}, r"^pressures: run N2000_P61_Rr6_a0.5_s1: pressure=61.0 must be <= "),
    ({"pressures": (1e5,), "seeds": (1,), "engine": "lammps"}, r"^pressures: run N2000_P100000_Rr6_a0.5_s1_lammps: "),
])
def test_a_spec_is_refused_where_simulate_would_refuse_one_of_its_runs(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SweepSpec(**kwargs)
