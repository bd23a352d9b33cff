"""``oddgrowth solve --growth sphere|gaussian|inclusion``: today's output unchanged without the flags, the field
recorded with them, every bad value one line naming the flag (exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from oddgrowth import cli
from oddgrowth.cli._growth import growth_from_args
from oddgrowth.numerics.bessel_solution import solve
from oddgrowth.theory.growth import GaussianBump, Inclusion, Sphere

SCENE = ["solve", "--kappa", "0.026", "--theta", "0.5236", "--nu", "0.35", "--r-out", "75"]
ELASTIC = ["solve", "--kappa", "0", "--theta", "0.5", "--nu", "-0.1", "--R", "450", "--r-out", "75", "--n", "4"]
#: what the command printed before the growth flags existed (commit ef47827), byte for byte; an elastic scene (pure
#: polynomial arithmetic: the same digits on every machine)
BEFORE_JSON = ('{"r": [0.0, 25.0, 50.0, 75.0], "d_r": [0.0, 0.034722222222222224, 0.043402777777777776, 0.0], '
               '"d_theta": [0.0, 0.0, 0.0, 0.0], "regime": "elastic", "condition": 1.0, "params": {"kappa": 0.0, '
               '"theta": 0.5, "nu": -0.1, "R": 450.0, "r_out": 75.0}, "wall": "clamped", "source": "leading", '
               '"evaluator": "closed form", "error_bound": 1.4210854715202004e-14}\n')
BEFORE_TABLE = (
    "# kappa=0.0 /length^2 (kappa r_out^2 = 0)  theta=0.5 rad  nu=-0.1  R=450.0  r_out=75.0  (lengths in the input's "
    "units)\n"
    "# wall=sliding source=leading evaluator=closed form error_bound=2.2e-14 (relative to max|d|)\n"
    "# regime=elastic condition=1.55 (float64 error floor = condition x 2.2e-16)\n"
    "    r [length]             d_r [length]         d_theta [length]\n"
    "             0   0.0000000000000000e+00   0.0000000000000000e+00\n"
    "            25   3.4722222222222224e-02  -7.1133136698410208e-03\n"
    "            50   4.3402777777777776e-02  -1.4226627339682042e-02\n"
    "            75   0.0000000000000000e+00  -2.1339941009523064e-02\n")
KEYS = ["r", "d_r", "d_theta", "regime", "condition", "params", "wall", "source", "evaluator", "error_bound"]


def _run(capsys, *args):
    code = cli.main(list(args))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_without_the_growth_flags_the_output_is_what_it_was(capsys):
    code, out, err = _run(capsys, *ELASTIC, "--json")
    assert code == 0 and out == BEFORE_JSON, err
    code, out, err = _run(capsys, *ELASTIC, "--wall", "sliding")
    assert code == 0 and out == BEFORE_TABLE, err
    code, out, _ = _run(capsys, *SCENE, "--R", "450", "--n", "5", "--json")
    doc = json.loads(out)
    assert code == 0 and list(doc) == KEYS
    ref = solve(doc["r"], kappa=0.026, theta=0.5236, nu=0.35, R=450.0, r_out=75.0)
    np.testing.assert_array_equal(doc["d_theta"], ref.d_theta)


def test_gaussian_json_records_the_field_and_matches_the_library(capsys):
    code, out, err = _run(capsys, *SCENE, "--growth", "gaussian", "--amplitude", "0.01", "--width", "20", "--n", "9",
                          "--wall", "sliding", "--json")
    assert code == 0, err
    doc = json.loads(out)
    assert list(doc) == [*KEYS[:6], "growth", *KEYS[6:]]
    assert doc["growth"] == {"name": "gaussian", "amplitude": 0.01, "width": 20.0}
    assert doc["params"] == {"kappa": 0.026, "theta": 0.5236, "nu": 0.35, "r_out": 75.0}
    assert doc["source"] == "exact" and doc["evaluator"].startswith("spectral")
    ref = solve(doc["r"], kappa=0.026, theta=0.5236, nu=0.35, r_out=75.0, growth=GaussianBump(0.01, 20.0),
                wall="sliding")
    np.testing.assert_array_equal(doc["d_r"], ref.d_r)
    np.testing.assert_array_equal(doc["d_theta"], ref.d_theta)
    assert doc["error_bound"] == ref.error_bound


def test_scaled_sphere_is_amplitude_times_the_default_and_says_so(capsys):
    _, plain, _ = _run(capsys, *SCENE, "--R", "450", "--n", "5", "--json")
    code, out, err = _run(capsys, *SCENE, "--R", "450", "--n", "5", "--growth", "sphere", "--amplitude", "0.5",
                          "--json")
    assert code == 0, err
    plain, scaled = json.loads(plain), json.loads(out)
    assert scaled["growth"] == {"name": "sphere", "R": 450.0, "amplitude": 0.5}
    assert scaled["params"] == plain["params"]  # with R, as today
    np.testing.assert_array_equal(scaled["d_r"], 0.5 * np.array(plain["d_r"]))
    # --amplitude alone means the sphere (the default field); --growth sphere alone is the paper's field, recorded
    _, alone, _ = _run(capsys, *SCENE, "--R", "450", "--n", "5", "--amplitude", "0.5", "--json")
    assert json.loads(alone) == scaled
    _, paper, _ = _run(capsys, *SCENE, "--R", "450", "--n", "5", "--growth", "sphere", "--json")
    paper = json.loads(paper)
    assert paper.pop("growth") == {"name": "sphere", "R": 450.0, "amplitude": 1.0} and paper == plain


def test_table_names_the_field(capsys):
    code, out, err = _run(capsys, *SCENE, "--growth", "gaussian", "--amplitude", "-0.02", "--width", "7.5", "--n", "3")
    assert code == 0, err
    first = out.splitlines()[0]
    assert "growth=gaussian(amplitude=-0.02, width=7.5)  r_out=75.0" in first and "R=" not in first
    assert "source=exact evaluator=spectral" in out.splitlines()[1]


@pytest.mark.parametrize("extra, message", [
    (["--growth", "gaussian", "--width", "20"], '--amplitude is required with --growth gaussian'),
    (["--growth", "gaussian", "--amplitude", "0.01"], '--width is required with --growth gaussian'),
    (["--growth", "gaussian", "--amplitude", "0.01", "--width", "20", "--R", "450"],
     "the gaussian field has no sphere radius"),
    (["--R", "450", "--width", "20"], '--width: the sphere field has no width'),
    (["--R", "450", "--delta", "1"], '--delta: the sphere field has no delta'),
    (["--growth", "gaussian", "--amplitude", "0.01", "--width", "20", "--inner", "sliding"],
     '--inner: the gaussian field has no inner'),
    (["--growth", "gaussian", "--amplitude", "0", "--width", "20"], "--amplitude=0.0 must be non-zero"),
    (["--growth", "gaussian", "--amplitude", "-5", "--width", "20"],
     "--amplitude=-5.0 is outside (-1.16563, 7.08152), where phi > 0 on the disk"),
    (["--growth", "gaussian", "--amplitude", "0.01", "--width", "-1"], "--width=-1.0 must be > 0"),
    (["--growth", "gaussian", "--amplitude", "0.01", "--width", "wide"], "--width='wide' is not a number"),
    (["--growth", "gaussian", "--amplitude", "nan", "--width", "20"], "--amplitude='nan' is not finite"),
    (["--growth", "gaussian", "--amplitude", "0.01", "--width", "20", "--source", "leading"],
     "--source='leading': the growth field gaussian(amplitude=0.01, width=20) has no closed-form leading part"),
    (["--growth", "gaussian", "--amplitude", "0.01", "--width", "0.2"], "is not resolved by the spectral solver"),
    (["--growth", "sphere", "--amplitude", "0.5"], "--growth sphere needs --R"),
    (["--growth", "sphere", "--R", "450", "--amplitude", "-200"], "--amplitude=-200.0 is outside (-143, 144)"),
    (["--growth", "sphere", "--R", "30", "--amplitude", "0.5"], "--R=30.0 must be > r_out/2 = 37.5"),
    ([], "--R is required"),
    (["--growth", "inclusion", "--r-in", "5"], '--delta is required with --growth inclusion'),
    (["--growth", "inclusion", "--delta", "0.1"], '--r-in is required with --growth inclusion'),
    (["--growth", "inclusion", "--r-in", "80", "--delta", "0.1"], "--r-in=80.0 must be < r_out=75.0"),
    (["--growth", "inclusion", "--r-in", "-1", "--delta", "0.1"], "--r-in=-1.0 must be > 0"),
    (["--growth", "inclusion", "--r-in", "5", "--delta", "0"], "--delta=0.0 must be non-zero and > -r_in = -5.0"),
    (["--growth", "inclusion", "--r-in", "5", "--delta", "-6"], "--delta=-6.0 must be non-zero and > -r_in = -5.0"),
    (["--growth", "inclusion", "--r-in", "5", "--delta", "0.1", "--r", "1,10"],
     "r=1.0 is outside [r_in, r_out] = [5.0, 75.0]"),
    (["--growth", "inclusion", "--r-in", "5", "--delta", "0.1", "--inner", "glued"],
     "--inner='glued' is not one of clamped, sliding"),
    (["--growth", "torus"], "--growth='torus' is not one of gaussian, inclusion, sphere"),
])
def test_bad_values_are_one_line_naming_the_flag_exit_2(capsys, extra, message):
    code, out, err = _run(capsys, *SCENE, *extra)
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err
    assert message in lines[0], lines[0]


def test_inclusion_flags_build_the_field():
    """The flags parse into ``Inclusion(r_in, delta, inner)`` (its solve is the inclusion evaluator's, tested there)."""
    parser = cli.build_parser()
    args = parser.parse_args([*SCENE, "--growth", "inclusion", "--r-in", "5", "--delta", "0.1"])
    assert growth_from_args(args) == Inclusion(5.0, 0.1, inner="clamped")
    args = parser.parse_args([*SCENE, "--growth", "inclusion", "--r-in", "5", "--delta", "-0.1", "--inner", "sliding"])
    assert growth_from_args(args) == Inclusion(5.0, -0.1, inner="sliding")
    args = parser.parse_args([*SCENE, "--R", "450", "--amplitude", "2"])
    assert growth_from_args(args) == Sphere(450.0, amplitude=2.0)


def test_help_lists_the_growth_flags(capsys):
    with pytest.raises(SystemExit):
        cli.main(["solve", "--help"])
    out = capsys.readouterr().out
    for flag in ("--growth NAME", "sphere", "gaussian", "inclusion", "--amplitude", "--width", "--r-in", "--delta",
                 "--inner"):
        assert flag in out


def test_beyond_the_spectral_resolution_is_one_line_exit_2(capsys):
    """The exact source beyond the spectral solver's resolution (Re(omega) r_out > 1100) used to end in a traceback
    (its SpectralResolutionError, an ArithmeticError, was taken for a bug)."""
    code, out, err = _run(capsys, "solve", "--kappa", "250", "--theta", "0", "--nu", "0.35", "--R", "450", "--r-out",
                          "75", "--source", "exact")
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "Re(omega) r_out = 1186 > 1100" in err and "use the leading source" in err
