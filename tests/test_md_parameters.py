"""Run parameters and their validation (numerics/md/parameters.py)."""

import pytest

from oddgrowth.numerics.md.parameters import SimulationParameters


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(N=1, pressure=1.0), r"N=1 must be an integer in \[2, 2000000\]"),
        (dict(N=10, pressure=0.0), "pressure=0.0 must be > 0"),
        (dict(N=10, pressure=1.0, f_tol=0.0), "f_tol=0.0 must be > 0"),
        (dict(N=10, pressure=1.0, R_ratio=0.5), "R_ratio=0.5 must be > 0.5"),
        (dict(N=100, pressure=1.0, R=2.0), r"R=2.0 must be > r_out/2"),
        (dict(N=10, pressure=1.0, radius_values=(0.5, 0.0)), "radius_values"),
        (dict(N=10, pressure=1.0, relax="lbfgs"), "relax='lbfgs'"),
    ],
)
def test_bad_parameters(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SimulationParameters(**kwargs)


def test_json_round_trip_and_resume_key():
    p = SimulationParameters(N=50, pressure=0.3, seed=2, R=40.0, max_iterations=7)
    assert SimulationParameters.from_json(p.to_json()) == p
    assert "max_iterations" not in p.resume_key() and p.resume_key()["R"] == 40.0


@pytest.mark.parametrize("seed", [2**63, 10**30, -1])
def test_seed_must_fit_the_output_int64(seed):
    with pytest.raises(ValueError, match=r"seed=-?\d+ must be an integer in \[0, 2\*\*63 - 1 = 9223372036854775807\]"):
        SimulationParameters(N=10, pressure=1.0, seed=seed)
    assert SimulationParameters(N=10, pressure=1.0, seed=2**63 - 1).seed == 2**63 - 1


def test_lowest_pressure_follows_f_tol():
    """The mean contact force (about 1.07 P for the paper's radii) must be at least 100 f_tol."""
    from oddgrowth.numerics.md import fire
    from oddgrowth.numerics.md.parameters import MIN_CONTACT_FORCE_OVER_F_TOL, lowest_pressure

    for f_tol in (1e-6, 1e-9):
        lowest = lowest_pressure(f_tol)
        assert fire.mean_contact_force_estimate(lowest, (0.4, 0.5, 0.6, 0.7)) == pytest.approx(
            MIN_CONTACT_FORCE_OVER_F_TOL * f_tol, rel=1e-12)
        SimulationParameters(N=10, pressure=lowest * (1 + 1e-9), f_tol=f_tol)
        with pytest.raises(ValueError, match=rf"pressure=.* is below what f_tol={f_tol:g} can resolve.*lower f_tol"):
            SimulationParameters(N=10, pressure=lowest * (1 - 1e-9), f_tol=f_tol)
    for pressure in (1e-12, 1e-300):
        with pytest.raises(ValueError, match=r"pressure >= 9.34e-05; for a lower pressure lower f_tol: f_tol="):
            SimulationParameters(N=10, pressure=pressure)
    # every pressure the repository uses is valid at the default f_tol
    for pressure in (0.005, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 60.0):
        SimulationParameters(N=10, pressure=pressure)


@pytest.mark.parametrize("kwargs, match", [
    (dict(growth_exponent=100.0), r"growth_exponent=100.0 with R_ratio=6.0: the growth factors phi\^a span "
                                  r"\[0.498, 2.01\]"),
    (dict(growth_exponent=-1e300), r"span \[10\^\(-3.03e\+297\), 10\^\(3.03e\+297\)\]"),
    (dict(R_ratio=0.51), r"growth_exponent=0.5 with R_ratio=0.51"),
])
def test_growth_factors_are_bounded(kwargs, match):
    with pytest.raises(ValueError, match=match):
        SimulationParameters(N=100, pressure=1.0, **kwargs)
    SimulationParameters(N=100, pressure=1.0, growth_exponent=99.0)  # 1.007^99 < 2
    SimulationParameters(N=100, pressure=1.0, growth_exponent=-99.0)


def test_r_is_checked_against_the_largest_container_the_compression_can_end_in():
    from oddgrowth.numerics.md.parameters import check_growth

    check_growth(SimulationParameters(N=15000, pressure=0.005, R=450.0))
    with pytest.raises(ValueError, match=r"R=40.0 must be > r_out/2 = 48.61 for the largest container"):
        check_growth(SimulationParameters(N=15000, pressure=0.005, R=40.0))
    # in a known container (an initial packing grown as is) the container decides
    params = SimulationParameters(N=15000, pressure=None, R=40.0)
    check_growth(params, r_out=60.0)
    with pytest.raises(ValueError, match=r"R=40.0 must be > r_out/2 = 40 for the container \(r_out = 80\)"):
        check_growth(params, r_out=80.0)


def test_damped_dynamics_step_is_bounded_by_the_stability_limit():
    from oddgrowth.numerics.md import fire

    limit = fire.dt_max_for_pressure(0.5, (0.4, 0.5, 0.6, 0.7), 2000.0)
    SimulationParameters(N=10, pressure=0.5, relax="damped", dt=limit)
    with pytest.raises(ValueError, match=r"dt=0.2 is above the stable step of damped dynamics at pressure=0.5: at "
                                         r"most 0.0378"):
        SimulationParameters(N=10, pressure=0.5, relax="damped", dt=0.2)
    SimulationParameters(N=10, pressure=0.5, relax="fire", dt=0.2)  # FIRE starts at min(dt, its largest step)
    SimulationParameters(N=10, pressure=60.0, relax="damped")  # the default 0.01 at the largest pressure
