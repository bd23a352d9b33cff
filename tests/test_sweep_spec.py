"""The grid of a sweep (experiments/sweeps/spec.py): validation, run names, the simulation parameters of its runs
(what its worker simulates), resources."""

import pytest

from oddgrowth.experiments.sweeps.spec import MAX_N, RunSpec, SweepSpec, check_run_resources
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


def _simulated(run, **kwargs):
    """The worker's document of ``run`` and the parameters it simulates."""
    from oddgrowth.experiments.sweeps.runner import simulate_document
    from oddgrowth.numerics.md.parameters import SimulationParameters

    doc = simulate_document(run, "o.npz", **kwargs)
    return doc, SimulationParameters.from_json(doc["parameters"])


def _parameters_of_argv(argv):
    """The parameters ``oddgrowth simulate`` builds from ``argv`` (what a sweep's run was before issue 29)."""
    from oddgrowth.cli import build_parser
    from oddgrowth.cli._growth import growth_options
    from oddgrowth.cli.simulate import library_defaults
    from oddgrowth.numerics.md.parameters import SimulationParameters

    args = library_defaults(build_parser().parse_args(argv))
    ratio = {} if args.R_ratio is None else {"R_ratio": args.R_ratio}
    return SimulationParameters(N=args.N, pressure=args.pressure, seed=args.seed,
                                growth=growth_options(args, simulate=True), growth_exponent=args.growth_exponent,
                                relax=args.relax, drag=args.drag, dt=args.dt, gamma_n=args.gamma_n, f_tol=args.f_tol,
                                compression=args.compression, engine=args.engine,
                                wall_convention=args.wall_convention, mpi_ranks=args.mpi_ranks, **ratio)


def test_a_runs_worker_document_states_the_engine_and_its_mpi_ranks():
    lammps = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.25, engine="lammps")
    doc, p = _simulated(lammps, initial="src.npz", mpi_ranks=3)
    assert doc["kind"] == "simulate" and doc["initial"] == "src.npz" and doc["out"] == "o.npz"
    assert (p.engine, p.mpi_ranks, p.growth_exponent) == ("lammps", 3, 0.25)
    assert _simulated(lammps)[1].mpi_ranks == 1
    numpy_run = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5, engine="numpy")
    default = RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.5)
    assert _simulated(numpy_run)[1] == _simulated(default)[1]
    for run in (numpy_run, default):
        with pytest.raises(ValueError, match="mpi_ranks=2"):
            _simulated(run, mpi_ranks=2)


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


# --- growth fields (issue 28) -----------------------------------------------------------------------------------

def test_growth_fields_and_their_lists_make_the_runs():
    spec = SweepSpec(pressures=(2.0,), seeds=(1,), N=200, R_ratios=(4.0, 6.0), growths=("sphere", "gaussian"),
                     amplitudes=(0.25, 1.0), widths=(2.0, 3.0))
    runs = spec.runs()
    assert [r.name for r in runs] == [
        "N200_P2_Rr4_A0.25_a0.5_s1", "N200_P2_Rr4_a0.5_s1", "N200_P2_Rr6_A0.25_a0.5_s1", "N200_P2_Rr6_a0.5_s1",
        "N200_P2_gaussian_A0.25_W2_a0.5_s1", "N200_P2_gaussian_A0.25_W3_a0.5_s1", "N200_P2_gaussian_A1_W2_a0.5_s1",
        "N200_P2_gaussian_A1_W3_a0.5_s1"]
    # the paper's sphere: the run of every earlier sweep; the others carry their field
    paper = runs[1]
    assert paper == RunSpec(N=200, pressure=2.0, seed=1, R_ratio=4.0, growth_exponent=0.5)
    assert paper.growth_document is None and paper.simulation_parameters().growth is None
    assert runs[0].simulation_parameters().growth == {"name": "sphere", "amplitude": 0.25}
    assert runs[-1].R_ratio is None and runs[-1].growth_name == "gaussian"
    assert runs[-1].simulation_parameters().growth == {"name": "gaussian", "amplitude": 1.0, "width": 3.0}
    # one jammed packing per pressure and seed, whatever the field
    assert len({r.packing_key for r in runs}) == 1
    assert [r.group for r in runs[:2]] == ["N200_P2_Rr4_A0.25_a0.5", "N200_P2_Rr4_a0.5"]


def test_the_inclusion_runs_and_their_parameters():
    spec = SweepSpec(pressures=(0.5,), seeds=(3,), N=200, growths=("inclusion",), r_ins=(1.0, 2.0), deltas=(0.01,))
    run = spec.runs()[1]
    assert run.name == "N200_P0.5_inclusion_rin2_D0.01_a0.5_s3"
    p = _simulated(run)[1]
    assert (p.growth["name"], p.growth["r_in"], p.growth["delta"]) == ("inclusion", 2.0, 0.01)
    scaled = SweepSpec(pressures=(0.5,), seeds=(3,), N=200, amplitudes=(0.25,)).runs()[0]
    p = _simulated(scaled)[1]
    assert (p.R_ratio, p.growth["name"], p.growth["amplitude"]) == (6.0, "sphere", 0.25)
    paper = _simulated(SweepSpec(pressures=(0.5,), seeds=(3,), N=200).runs()[0])[1]
    assert paper.growth is None


def test_a_runs_parameters_are_those_simulate_builds_from_its_earlier_command_line():
    """Each run simulates what ``oddgrowth simulate`` made of the command line a sweep wrote before issue 29."""
    earlier = [
        (RunSpec(N=200, pressure=0.5, seed=3, R_ratio=6.0, growth_exponent=0.5),
         ["simulate", "--N", "200", "--pressure", "0.5", "--seed", "3", "--R-ratio", "6.0", "--growth-exponent",
          "0.5", "--out", "o.npz", "--resume", "--progress-interval", "30"]),
        (RunSpec(N=200, pressure=0.5, seed=1, R_ratio=6.0, growth_exponent=0.25, engine="lammps"),
         ["simulate", "--N", "200", "--pressure", "0.5", "--seed", "1", "--R-ratio", "6.0", "--growth-exponent",
          "0.25", "--out", "o.npz", "--resume", "--progress-interval", "30", "--engine", "lammps", "--np", "1"]),
    ]
    for run, argv in earlier:
        assert _simulated(run)[1] == _parameters_of_argv(argv)


def test_a_sphere_sweep_document_is_that_of_every_earlier_sweep():
    doc = SweepSpec(pressures=(2.0, 0.005), seeds=(1, 2), R_ratios=(4.0, 6.0)).to_dict()
    assert doc == {"pressures": [2.0, 0.005], "seeds": [1, 2], "R_ratios": [4.0, 6.0], "growth_exponents": [0.5],
                   "N": 2000, "engine": None}
    doc = SweepSpec(pressures=(2.0,), seeds=(1,), growths=("gaussian",), amplitudes=(0.1,), widths=(3.0,)).to_dict()
    assert doc["growths"] == ["gaussian"] and doc["amplitudes"] == [0.1] and "r_ins" not in doc


@pytest.mark.parametrize("kwargs, match", [
    ({"growths": ("bump",)}, r"growths: 'bump' is not one of gaussian, inclusion, sphere"),
    ({"growths": ("sphere", "sphere")}, r"growths: .* repeated"),
    ({"growths": "sphere"}, r"growths: 'sphere' must be a list of field names"),
    ({"widths": (3.0,)}, r"widths: no field of growths \(sphere\) has the parameter width"),
    ({"growths": ("gaussian",), "amplitudes": (0.1,)}, r"widths: growths has 'gaussian', which needs width values"),
    ({"growths": ("inclusion",), "r_ins": (1.0,)}, r"deltas: growths has 'inclusion', which needs delta values"),
    ({"growths": ("gaussian",), "amplitudes": (0.1,), "widths": (3.0,), "R_ratios": (4.0,)},
     r"R_ratios: no field of growths \(gaussian\) has a sphere radius"),
    ({"amplitudes": (0.1, float("nan"))}, r"amplitudes: nan must be finite"),
    ({"amplitudes": (0.0,)}, r"amplitudes: growth 'sphere': amplitude=0.0 must be non-zero"),
    ({"growths": ("gaussian",), "amplitudes": (4.0,), "widths": (3.0,)},
     r"growths: run N200_P0.5_gaussian_A4_W3_a0.5_s1: growth=gaussian \(amplitude 4, width 3\) with "
     r"growth_exponent=0.5: the growth factors"),
    ({"growths": ("gaussian",), "amplitudes": (5.0,), "widths": (3.0,)},
     r"amplitudes: run N200_P0.5_gaussian_A5_W3_a0.5_s1: amplitude=5.0 is outside \(.*\), where phi > 0 on the disk"),
    ({"growths": ("inclusion",), "r_ins": (30.0,), "deltas": (0.1,)},
     r"r_ins: run N200_P0.5_inclusion_rin30_D0.1_a0.5_s1: r_in=30.0 must be < r_out="),
    ({"growths": ("inclusion",), "r_ins": (2.0,), "deltas": (-3.0,)},
     r"deltas: growth 'inclusion': delta=-3.0 must be non-zero and > -r_in"),
])
def test_growth_lists_are_checked_naming_them(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        SweepSpec(pressures=(0.5,), seeds=(1,), N=200, **kwargs)


# -- the relaxer options of simulate (issue 29) --

#: A spec of every kind of run (the paper's sphere, a scaled one, a Gaussian bump) and its document, names and first
#: command lines as the code before the relaxer options wrote them (commit 63b758c): without the options nothing
#: of a sweep's folder changes.
_EARLIER_SPEC = {"pressures": (2, 0.005), "seeds": (1, 2), "N": 100, "growths": ("sphere", "gaussian"),
                 "amplitudes": (0.25, 1), "widths": (15,)}
_EARLIER_DOCUMENT = ('{"pressures": [2.0, 0.005], "seeds": [1, 2], "R_ratios": [6.0], "growth_exponents": [0.5], '
                     '"N": 100, "engine": null, "growths": ["sphere", "gaussian"], "amplitudes": [0.25, 1.0], '
                     '"widths": [15.0]}')
_EARLIER_NAMES = ["N100_P2_Rr6_A0.25_a0.5_s1", "N100_P2_Rr6_A0.25_a0.5_s2", "N100_P2_Rr6_a0.5_s1",
                  "N100_P2_Rr6_a0.5_s2", "N100_P2_gaussian_A0.25_W15_a0.5_s1", "N100_P2_gaussian_A0.25_W15_a0.5_s2",
                  "N100_P2_gaussian_A1_W15_a0.5_s1", "N100_P2_gaussian_A1_W15_a0.5_s2",
                  "N100_P0.005_Rr6_A0.25_a0.5_s1", "N100_P0.005_Rr6_A0.25_a0.5_s2", "N100_P0.005_Rr6_a0.5_s1",
                  "N100_P0.005_Rr6_a0.5_s2", "N100_P0.005_gaussian_A0.25_W15_a0.5_s1",
                  "N100_P0.005_gaussian_A0.25_W15_a0.5_s2", "N100_P0.005_gaussian_A1_W15_a0.5_s1",
                  "N100_P0.005_gaussian_A1_W15_a0.5_s2"]
_EARLIER_ARGV = [
    ["simulate", "--N", "100", "--pressure", "2.0", "--seed", "1", "--R-ratio", "6.0", "--growth", "sphere",
     "--amplitude", "0.25", "--growth-exponent", "0.5", "--out", "o.npz", "--resume", "--progress-interval", "30"],
    ["simulate", "--N", "100", "--pressure", "2.0", "--seed", "2", "--R-ratio", "6.0", "--growth", "sphere",
     "--amplitude", "0.25", "--growth-exponent", "0.5", "--out", "o.npz", "--resume", "--progress-interval", "30"],
    ["simulate", "--N", "100", "--pressure", "2.0", "--seed", "1", "--R-ratio", "6.0", "--growth-exponent", "0.5",
     "--out", "o.npz", "--resume", "--progress-interval", "30"]]


@pytest.mark.parametrize("relaxer", [{}, {"relax": "newton", "drag": 0, "dt": 0.01, "gamma_n": 100,
                                          "f_tol": 1e-6, "compression": "barostat"}])
def test_a_spec_without_relaxer_options_serialises_exactly_as_before(relaxer):
    """Not given, or given at simulate's defaults (the same runs): the spec's document (byte for byte as JSON), its
    run names and the parameters simulate made of its command lines are those of the code before the options
    existed."""
    import json

    spec = SweepSpec(**_EARLIER_SPEC, **relaxer)
    assert json.dumps(spec.to_dict()) == _EARLIER_DOCUMENT
    assert [r.name for r in spec.runs()] == _EARLIER_NAMES
    assert [_simulated(r)[1] for r in spec.runs()[:3]] == [_parameters_of_argv(argv) for argv in _EARLIER_ARGV]
    assert all(r.relaxer == () for r in spec.runs())


def test_relaxer_options_name_the_runs_reach_simulate_and_the_document():
    spec = SweepSpec(pressures=(2.0,), seeds=(1,), N=100, relax="damped", drag=0.1, dt=0.005, gamma_n=50,
                     f_tol=1e-7, compression="search")
    run, = spec.runs()
    assert run.name == "N100_P2_Rr6_a0.5_s1_damped_drag0.1_dt0.005_gn50_ftol1e-07_search"
    assert run.group == "N100_P2_Rr6_a0.5_damped_drag0.1_dt0.005_gn50_ftol1e-07_search"
    q = _simulated(run, initial="src.npz")[1]
    assert (q.relax, q.drag, q.dt, q.gamma_n, q.f_tol, q.compression) == ("damped", 0.1, 0.005, 50.0, 1e-7, "search")
    doc = spec.to_dict()
    assert (doc["relax"], doc["drag"], doc["dt"], doc["gamma_n"], doc["f_tol"], doc["compression"]) == \
        ("damped", 0.1, 0.005, 50.0, 1e-7, "search")
    p = run.simulation_parameters()
    assert (p.relax, p.drag, p.dt, p.gamma_n, p.f_tol, p.compression) == ("damped", 0.1, 0.005, 50.0, 1e-7, "search")
    other = SweepSpec(pressures=(2.0,), seeds=(1,), N=100).runs()[0]
    assert run.packing_key != other.packing_key  # the relaxer jams the packing too: never shared across relaxers


def test_the_papers_damped_dynamics_with_drag_0_on_each_engine():
    """``--relax damped --drag 0``: on the numpy engine drag 0 is simulate's default (not restated); on the LAMMPS
    engine, whose default drag is 0.3, it is stated (and damped is its default relaxer)."""
    numpy_run, = SweepSpec(pressures=(2.0,), seeds=(1,), N=100, relax="damped", drag=0).runs()
    assert numpy_run.name.endswith("_s1_damped") and dict(numpy_run.relaxer) == {"relax": "damped"}
    assert numpy_run.simulation_parameters().drag == 0.0
    lammps_run, = SweepSpec(pressures=(2.0,), seeds=(1,), N=100, engine="lammps", relax="damped", drag=0).runs()
    assert lammps_run.name.endswith("_s1_lammps_drag0") and dict(lammps_run.relaxer) == {"drag": 0.0}
    assert _simulated(lammps_run)[1].drag == 0.0
    assert (lammps_run.simulation_parameters().relax, lammps_run.simulation_parameters().drag) == ("damped", 0.0)


@pytest.mark.parametrize("kwargs, match", [
    ({"drag": -1}, r"drag: run N100_P2_Rr6_a0.5_s1_drag-1: drag=-1.0 must be >= 0"),
    ({"relax": "bogus"}, r"relax: run .*: relax='bogus' is not one of \['damped', 'fire', 'newton'\]"),
    ({"relax": "damped", "dt": 5.0}, r"dt: run .*: dt=5.0 is above the stable step of damped dynamics"),
    ({"engine": "lammps", "relax": "fire"}, r"relax: run .*: relax='fire': the LAMMPS engine relaxes by damped"),
    ({"gamma_n": -1.0}, r"gamma_n: run .*: gamma_n=-1.0 must be >= 0"),
    ({"dt": 0.0}, r"dt: run .*: dt=0.0 must be > 0"),
    ({"f_tol": 0.1}, r"pressures: run .*: pressure=2.0 is below what f_tol=0.1 can resolve"),
    ({"compression": "squeeze"}, r"compression: run .*: compression='squeeze' is not one of"),
    ({"drag": "a"}, r"drag='a' is not a number"),
    ({"relax": 1}, r"relax=1 must be a name"),
])
def test_relaxer_options_are_checked_as_simulate_checks_them(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        SweepSpec(pressures=(2.0,), seeds=(1,), N=100, **kwargs)



def test_the_command_lines_relaxer_flags_are_the_specs_and_simulates():
    """cli/_run_options.py restates the relaxer flags (so that its parser imports no numpy): they must be the
    spec's, and each a flag of simulate whose destination is the field of the same name."""
    import argparse

    from oddgrowth.cli import build_parser
    from oddgrowth.cli._run_options import RELAXER_OPTIONS
    from oddgrowth.experiments.sweeps.spec import RELAXER_FIELDS, RELAXER_FLAGS

    assert RELAXER_OPTIONS == RELAXER_FLAGS and tuple(RELAXER_FLAGS) == RELAXER_FIELDS
    parser = build_parser()
    verbs = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices
    for verb in ("simulate", "sweep", "reproduce"):
        dest = {flag: a.dest for a in verbs[verb]._actions for flag in a.option_strings}
        assert all(dest[flag] == name for name, flag in RELAXER_FLAGS.items()), verb
