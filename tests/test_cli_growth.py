"""The growth-field options of simulate, fit and profile (cli/_growth.py)."""

from dataclasses import fields

import pytest

from oddgrowth.cli import build_parser
from oddgrowth.cli._growth import PARAMETER_FLAGS, SPHERE_RADIUS, growth_options
from oddgrowth.experiments.sweeps.spec import PARAMETER_LISTS
from oddgrowth.theory.growth import FIELDS


def test_every_parameter_of_every_registered_field_has_a_flag():
    """A new field with a new parameter cannot be forgotten on the command line; the flag is the parameter's name
    with dashes (what a sweep writes in simulate's command line), and every numeric one has a sweep list."""
    for cls in FIELDS.values():
        for f in fields(cls):
            if f.name in ("r_out", SPHERE_RADIUS):
                continue
            assert f.name in PARAMETER_FLAGS, (cls.__name__, f.name)
            assert PARAMETER_FLAGS[f.name][0] == "--" + f.name.replace("_", "-")
            assert f.name in PARAMETER_LISTS or f.name == "inner"  # the inclusion's edge condition: the fit's


def _args(verb, *argv):
    parser = build_parser()
    return parser.parse_args([verb, *argv, *(["--out", "x.npz", "--N", "10"] if verb == "simulate" else ["a.npz"])])


def test_what_was_given_is_all_a_document_holds():
    assert growth_options(_args("fit")) is None
    assert growth_options(_args("fit", "--amplitude", "0.5")) == {"amplitude": 0.5}  # the file's field's
    assert growth_options(_args("profile", "--growth", "inclusion", "--inner", "sliding")) == \
        {"name": "inclusion", "inner": "sliding"}  # r_in, delta: from the file's inclusion
    assert growth_options(_args("simulate"), simulate=True) is None
    assert growth_options(_args("simulate", "--amplitude", "0.25"), simulate=True) == \
        {"name": "sphere", "amplitude": 0.25}
    assert growth_options(_args("simulate", "--growth", "gaussian", "--amplitude", "1e-3", "--width", "4"),
                          simulate=True) == {"name": "gaussian", "amplitude": 0.001, "width": 4.0}


@pytest.mark.parametrize("verb, argv, match", [
    ("fit", ["--growth", "x"], r"--growth='x' is not one of gaussian, inclusion, sphere"),
    ("fit", ["--growth", "gaussian", "--r-in", "2"], r"--r-in: the gaussian field has no r_in \(its flags: "
                                                    r"--amplitude, --width\)"),
    ("fit", ["--growth", "inclusion", "--r-in", "2", "--delta", "-3"], r"delta=-3.0 must be non-zero and > -r_in"),
    ("profile", ["--width", "x"], r"--width='x' is not a number"),
    ("simulate", ["--growth", "inclusion"], r"--r-in, --delta are required with --growth inclusion"),
    ("simulate", ["--inner", "clamped"], r"--inner: the tangential condition at the inclusion's edge"),
])
def test_bad_growth_options_name_the_flag(verb, argv, match):
    with pytest.raises(ValueError, match=match):
        growth_options(_args(verb, *argv), simulate=verb == "simulate")
