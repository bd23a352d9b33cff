"""Run parameters and their validation (numerics/md/parameters.py)."""

import json

import pytest

from oddgrowth.numerics.md.parameters import SimulationParameters, check_factors, check_growth
from oddgrowth.theory.growth import GaussianBump, Inclusion, Sphere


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


# --- the growth field (issue 28) -------------------------------------------------------------------------------

def test_the_paper_sphere_is_the_default_and_its_json_is_unchanged():
    """None is the paper's field; the same field given explicitly (as a field, a document, with R) is stored as
    None, so that its parameters_json, checkpoints and resume keys are those of every earlier run."""
    default = SimulationParameters(N=50, pressure=0.3)
    assert default.growth is None and "growth" not in json.loads(default.to_json())
    for given in (Sphere(45.0), {"name": "sphere"}, {"name": "sphere", "amplitude": 1.0}):
        kw = {"R": 45.0} if not isinstance(given, Sphere) else {}
        p = SimulationParameters(N=50, pressure=0.3, growth=given, **kw)
        assert p.growth is None and p.R == 45.0
        assert p.to_json() == SimulationParameters(N=50, pressure=0.3, R=45.0).to_json()
    assert default.growth_field(10.0) == Sphere(60.0, r_out=10.0)  # R = R_ratio r_out
    assert SimulationParameters(N=50, pressure=0.3, R=45.0).growth_field(10.0) == Sphere(45.0, r_out=10.0)
    # a checkpoint of a run from before growth fields: its JSON has no "growth"
    old = json.loads(default.to_json())
    assert SimulationParameters.from_json(json.dumps(old)).resume_key() == default.resume_key()


@pytest.mark.parametrize("field", [Sphere(45.0, amplitude=0.25), {"name": "sphere", "amplitude": -0.5},
                                   GaussianBump(0.01, 3.0), {"name": "gaussian", "amplitude": -0.02, "width": 5},
                                   Inclusion(2.0, 0.02), Inclusion(2.0, 0.02, inner="sliding")])
def test_fields_round_trip_and_enter_the_resume_key(field):
    p = SimulationParameters(N=200, pressure=0.3, growth=field)
    assert isinstance(p.growth, dict) and "R" not in p.growth
    back = SimulationParameters.from_json(p.to_json())
    assert back == p and back.resume_key() == p.resume_key()
    assert p.resume_key()["growth"] == p.growth != SimulationParameters(N=200, pressure=0.3).resume_key()["growth"]
    placed = p.growth_field(8.0)
    assert placed.r_out == 8.0 and placed.name == p.growth["name"]
    if isinstance(field, GaussianBump | Inclusion):
        assert placed == field.on_disk(8.0)
        check_growth(p)


def test_the_scaled_sphere_by_R_ratio_is_checked_at_once_and_by_R_before_the_run():
    p = SimulationParameters(N=200, pressure=0.3, growth={"name": "sphere", "amplitude": 0.25}, R_ratio=4.0)
    assert p.growth_scale_free and p.growth_field(10.0) == Sphere(40.0, amplitude=0.25, r_out=10.0)
    with pytest.raises(ValueError, match=r"amplitude=-300.0 is outside \(-143, 144\), where phi > 0 on the disk"):
        SimulationParameters(N=200, pressure=0.3, growth={"name": "sphere", "amplitude": -300.0})
    q = SimulationParameters(N=200, pressure=0.3, growth=Sphere(5.0, amplitude=0.25))  # R given: the container
    assert q.R == 5.0 and not q.growth_scale_free
    with pytest.raises(ValueError, match=r"growth=sphere \(R 5, amplitude 0.25\) with growth_exponent=0.5: the growth "
                                         r"factors .* within \[7.937, 11.22\], the container radii the compression"):
        check_growth(q)


@pytest.mark.parametrize("kwargs, match", [
    (dict(growth=GaussianBump(0.01, 3.0), R=40.0), r"R=40.0: the gaussian growth field has no sphere radius R"),
    (dict(growth=GaussianBump(0.01, 3.0, r_out=9.0)), r"growth=.* is placed on r_out=9.0: the simulation places"),
    (dict(growth={"name": "bump"}), r"growth='bump' is not one of gaussian, inclusion, sphere"),
    (dict(growth={"name": "gaussian", "amplitude": 0.1}), r"growth='gaussian' needs the parameter width"),
    (dict(growth={"name": "gaussian", "amplitude": 0.0, "width": 1.0}), r"amplitude=0.0 must be non-zero"),
    (dict(growth={"name": "inclusion", "r_in": 1.0, "delta": 0.1, "size": 2}), r"has no parameter size"),
    (dict(growth=Sphere(45.0), R=50.0), r"R=50.0 differs from the growth field's R=45.0"),
    (dict(growth="gaussian"), r"growth='gaussian' must be a GrowthField, a mapping"),
])
def test_bad_growth_fields_are_refused_naming_the_parameter(kwargs, match):
    with pytest.raises((ValueError, TypeError), match=match):
        SimulationParameters(N=200, pressure=0.3, **kwargs)


@pytest.mark.parametrize("field, match", [
    (GaussianBump(4.0, 3.0), r"growth=gaussian \(amplitude 4, width 3\) with growth_exponent=0.5: the growth factors "
                             r"phi\^a span \[.*\] on the disk \(at r_out = .*, within \[.*\], the container radii"),
    (GaussianBump(30.0, 3.0), r"amplitude=30.0 is outside \(.*\), where phi > 0 on the disk \(width=3.0"),
    (Inclusion(40.0, 0.1), r"r_in=40.0 must be < r_out=.* within \[.*\], the container radii the compression"),
    (Inclusion(2.0, 2.5), r"growth=inclusion \(r_in 2, delta 2.5, inner clamped\) with growth_exponent=0.5: .* "
                          r"span \[1, 2.25\]"),
])
def test_a_field_is_checked_on_every_container_the_compression_can_end_in(field, match):
    p = SimulationParameters(N=200, pressure=0.3, growth=field)  # the container is not known yet: no refusal
    with pytest.raises(ValueError, match=match):
        check_growth(p)


def test_a_field_is_checked_in_a_known_container():
    p = SimulationParameters(N=200, pressure=None, growth=Inclusion(6.0, 0.06))
    check_growth(p, r_out=6.5)
    with pytest.raises(ValueError, match=r"r_in=6.0 must be < r_out=5.5 \(at r_out = 5.5, the container radius\)"):
        check_growth(p, r_out=5.5)


def test_the_factors_of_the_disks_are_checked_at_the_grow_step():
    empty = Inclusion(0.5, 0.01, r_out=10.0)
    with pytest.raises(ValueError, match=r"growth=inclusion \(r_in 0.5, delta 0.01, inner clamped\) grows no disk: "
                                         r"every factor phi\^a is 1 \(no disk centre lies within its inner radius "
                                         r"0.5; the nearest is at 1 from the centre\)"):
        check_factors(empty, [1.0, 1.0], 0.5, [[1.0, 0.0], [0.0, 2.0]])
    check_factors(empty, [1.0, 1.0], 0.0)  # a = 0 grows nothing by choice
    with pytest.raises(ValueError, match=r"phi\^a of the disks span \[1, 2.5\]; they must lie within \[1/2, 2\]"):
        check_factors(GaussianBump(1.0, 1.0, r_out=10.0), [1.0, 2.5], 0.5)
