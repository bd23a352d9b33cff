"""Argument checks (theory/validate.py), and every public entry that takes numbers refusing what is not a number.

``np.asarray(x, dtype=float)`` misreads much of what it accepts: complex numbers lose their imaginary part (a
warning at most), booleans become 0/1, structured records read as zeros, numeric strings are parsed, a masked
array's mask is dropped.  The public API refuses all of these with a ``TypeError`` naming the argument and what
is allowed; integers and floats of any width keep working, with unchanged results.
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import oddgrowth
from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.fit.datasets import fit_datasets, profile_data
from oddgrowth.theory import validate
from oddgrowth.theory.growth import dphi_dr, phi_sphere_leading

PARAMS = dict(kappa=0.026, theta=math.pi / 6, nu=0.35, R=450.0, r_out=75.0)

#: dtypes that must be refused: each is misread by a float conversion (or is not a number at all)
BAD_DTYPES = [np.dtype(d) for d in ("complex64", "complex128", "bool", "<U3", "S3", "object", "datetime64[D]",
                                    "timedelta64[s]")]
BAD_DTYPES += [np.dtype([("a", float)]), np.dtype([("x", float), ("y", int)])]
#: dtypes that must keep working
REAL_DTYPES = [np.dtype(d) for d in ("int8", "int16", "int32", "int64", "uint8", "uint16", "uint64", "float16",
                                     "float32", "float64")]


def _bad_array(dtype: np.dtype, shape=(3,)) -> np.ndarray:
    """An array of ``dtype`` whose values a float conversion would read as radii inside the disk (0 ... 30)."""
    if dtype.fields is not None:
        return np.zeros(shape, dtype=dtype)
    if dtype.kind == "c":
        return np.full(shape, 30 + 5j, dtype=dtype)
    if dtype.kind in "US":
        return np.full(shape, "30", dtype=dtype)
    if dtype.kind == "M":
        return np.full(shape, "1970-01-20", dtype=dtype)
    if dtype.kind == "m":
        return np.full(shape, 30, dtype=dtype)
    return np.ones(shape, dtype=dtype)


def _described(dtype: np.dtype) -> str:
    """How the message names ``dtype``, as a regular expression."""
    if dtype.fields is not None:
        return "structured dtype"
    return re.escape({"U": "str", "S": "bytes", "O": "object", "b": "bool"}.get(dtype.kind, dtype.name))


# --- the checks themselves ------------------------------------------------------------------------------------


@given(dtype=st.sampled_from(REAL_DTYPES), shape=hnp.array_shapes(min_dims=0, max_dims=3, max_side=4))
def test_real_array_keeps_integers_and_floats_of_any_width(dtype, shape):
    values = np.arange(int(np.prod(shape)), dtype=dtype).reshape(shape)
    out = validate.real_array("r", values)
    assert out.dtype == np.float64 and out.shape == shape
    np.testing.assert_array_equal(out, values.astype(float))
    floats = np.arange(3.0)
    assert validate.real_array("r", floats) is floats  # no copy of what is already float64


@given(dtype=st.sampled_from(BAD_DTYPES), shape=hnp.array_shapes(min_dims=0, max_dims=2, max_side=3))
def test_real_array_refuses_every_other_dtype(dtype, shape):
    with pytest.raises(TypeError, match=rf"^r must be real numbers \(int or float\), got {_described(dtype)}"):
        validate.real_array("r", _bad_array(dtype, shape))


@pytest.mark.parametrize("value, got", [
    (30 + 5j, "complex128"),
    ("30", "str"),
    (b"30", "bytes"),
    (True, "bool"),
    (np.True_, "bool"),
    ([True, False], "bool"),
    (["30", "40"], "str"),
    ([30.0, None], "object"),
    ([True, 30.0], "a list holding booleans"),  # numpy alone reads this as [1.0, 30.0]
    ([[1.0, 2.0], [3.0, False]], "a list holding booleans"),
    (np.ma.array([30.0, 1.0], mask=[False, True]), r"a masked array \(its mask would be ignored\)"),
    (np.ma.array([30.0, 1.0]), r"a masked array"),  # refused even with nothing masked: the type says it may be
])
def test_real_array_refuses_scalars_lists_and_masked_arrays(value, got):
    with pytest.raises(TypeError, match=rf"^r must be real numbers \(int or float\), got {got}"):
        validate.real_array("r", value)


def test_ragged_lists_name_the_argument():
    with pytest.raises(ValueError, match=r"^r is not an array of numbers"):
        validate.real_array("r", [[1.0, 2.0], [3.0]])


@pytest.mark.parametrize("value, got", [(True, "bool"), (np.False_, "bool"), (1 + 0j, "complex"), ("1", "str"),
                                        (np.array(1.0), "ndarray"), ([1.0], "list"), (None, "NoneType")])
def test_real_scalar_names_what_is_allowed(value, got):
    with pytest.raises(TypeError, match=rf"is not a real number: it must be an int or a float, got {got}$"):
        validate.real_scalar("kappa", value)


def test_real_scalar_keeps_numpy_and_python_numbers():
    for value in (2, 2.5, np.float32(2.5), np.int8(2), np.uint64(2), np.float64(2.5)):
        assert validate.real_scalar("kappa", value) == float(value)
    assert validate.real_scalar("R", math.inf, finite=False) == math.inf
    with pytest.raises(ValueError, match="is not finite"):
        validate.real_scalar("R", math.inf)


def test_messages_quote_arrays_in_one_line():
    masked = np.ma.array(np.zeros((2, 2)), mask=True)
    with pytest.raises(TypeError) as info:
        validate.real_scalar("kappa", masked)
    assert "\n" not in str(info.value) and "<MaskedArray of shape (2, 2), dtype float64>" in str(info.value)
    with pytest.raises(ValueError) as info:
        oddgrowth.Scene.from_params(**PARAMS).grid(masked)
    assert "\n" not in str(info.value) and str(info.value).startswith("n=<MaskedArray of shape (2, 2)")
    assert validate.value_repr(list(range(1000))).endswith("...") and len(validate.value_repr(list(range(1000)))) == 80


# --- the public entries ----------------------------------------------------------------------------------------

#: every public function of radii: (name, call)
RADIUS_ENTRIES = [
    ("displacement", lambda r: oddgrowth.displacement(r, **PARAMS)),
    ("solve", lambda r: oddgrowth.solve(r, **PARAMS)),
    ("solve sliding", lambda r: oddgrowth.solve(r, **PARAMS, wall="sliding")),
    ("solve exact", lambda r: oddgrowth.solve(r, **PARAMS, source="exact")),
    ("solve scene", lambda r: oddgrowth.solve(r, scene=oddgrowth.Scene.from_params(**PARAMS))),
    ("paper_formula", lambda r: oddgrowth.paper_formula(r, **PARAMS)),
    ("phi_sphere", lambda r: oddgrowth.phi_sphere(r, 450.0, 75.0)),
    ("phi_sphere_leading", lambda r: phi_sphere_leading(r, 450.0, 75.0)),
    ("dphi_dr", lambda r: dphi_dr(r, 450.0, 75.0)),
    ("SphereGrowth.phi", lambda r: oddgrowth.SphereGrowth(R=450.0, r_out=75.0).phi(r)),
    ("SphereGrowth.dphi_dr", lambda r: oddgrowth.SphereGrowth(R=450.0, r_out=75.0).dphi_dr(r, order="leading")),
]


@pytest.mark.parametrize("entry", [call for _, call in RADIUS_ENTRIES], ids=[name for name, _ in RADIUS_ENTRIES])
@given(dtype=st.sampled_from(BAD_DTYPES), shape=hnp.array_shapes(min_dims=0, max_dims=2, max_side=3))
def test_every_function_of_radii_refuses_what_is_not_a_number(entry, dtype, shape):
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy warning (ComplexWarning) on the way: refused first
        with pytest.raises(TypeError, match=rf"^r must be real numbers \(int or float\), got {_described(dtype)}"):
            entry(_bad_array(dtype, shape))


@pytest.mark.parametrize("entry", [call for _, call in RADIUS_ENTRIES], ids=[name for name, _ in RADIUS_ENTRIES])
def test_every_function_of_radii_refuses_complex_lists_masked_and_booleans(entry):
    for value in (np.array([30 + 5j]), 30 + 5j, [True, 30.0], True, np.ma.array([30.0, 1e9], mask=[False, True])):
        with pytest.raises(TypeError, match=r"^r must be real numbers \(int or float\), got "):
            entry(value)


@pytest.mark.parametrize("entry", [call for _, call in RADIUS_ENTRIES], ids=[name for name, _ in RADIUS_ENTRIES])
@given(dtype=st.sampled_from(REAL_DTYPES))
def test_every_function_of_radii_gives_the_float64_result_for_any_real_dtype(entry, dtype):
    radii = np.array([0, 10, 37, 75])  # exact in every listed dtype
    expected = _arrays(entry(radii.astype(float)))
    for given_radii in (radii.astype(dtype), [0, 10, 37, 75], [0.0, 10, 37, 75.0]):
        for a, b in zip(_arrays(entry(given_radii)), expected):
            np.testing.assert_array_equal(a, b)


def _arrays(result):
    if isinstance(result, np.ndarray):
        return [result]
    if isinstance(result, tuple):
        return list(result)
    return [result.r, result.d_r, result.d_theta]


@pytest.mark.parametrize("name", ["kappa", "theta", "nu", "R", "r_out"])
@pytest.mark.parametrize("value, got", [(True, "bool"), (np.True_, "bool"), (0.5 + 0j, "complex"),
                                        (np.array([0.5]), "ndarray"), ("0.5", "str")])
def test_scene_parameters_refuse_booleans_and_non_numbers(name, value, got):
    message = rf"^{name}=.* is not a real number: it must be an int or a float, got {got}$"
    with pytest.raises(TypeError, match=message):
        oddgrowth.Scene.from_params(**{**PARAMS, name: value})
    with pytest.raises(TypeError, match=message):
        oddgrowth.displacement([1.0], **{**PARAMS, name: value})
    with pytest.raises(TypeError, match=message):
        oddgrowth.paper_formula([1.0], **{**PARAMS, name: value})


def test_dataclass_fields_and_tol_refuse_booleans():
    with pytest.raises(TypeError, match=r"^nu=True is not a real number: it must be an int or a float, got bool$"):
        oddgrowth.Material(nu=True)
    with pytest.raises(TypeError, match=r"^R=np.True_ is not a real number"):
        oddgrowth.SphereGrowth(R=np.True_, r_out=1.0)
    with pytest.raises(TypeError, match=r"^tol=True is not a real number"):
        oddgrowth.solve([1.0], **PARAMS, tol=True)


def test_scene_keeps_numpy_scalars():
    scene = oddgrowth.Scene.from_params(kappa=np.float32(0.026), theta=np.float64(0.5), nu=np.float16(0.25),
                                        R=np.int64(450), r_out=np.uint16(75))
    assert scene.params() == dict(kappa=float(np.float32(0.026)), theta=0.5, nu=0.25, R=450.0, r_out=75.0)
    assert all(type(v) is float for v in scene.params().values())


# --- data in: particle data, synthetic data, profiles and fits --------------------------------------------------

SYNTHETIC = dict(kappa=0.026, theta=0.5, nu=0.35, n=50)


@pytest.mark.parametrize("field", ["positions_before", "positions_after"])
@given(dtype=st.sampled_from(BAD_DTYPES))
def test_particle_data_refuses_coordinates_that_are_not_numbers(field, dtype):
    arrays = {"positions_before": np.zeros((3, 2)), "positions_after": np.zeros((3, 2))}
    arrays[field] = _bad_array(dtype, (3, 2))
    with pytest.raises(TypeError, match=rf"^run.npz: {field} must be real numbers \(int or float\), got "
                                         rf"{_described(dtype)}"):
        DisplacementData("run.npz", arrays["positions_before"], arrays["positions_after"])


def test_particle_data_refuses_masked_positions_a_complex_center_and_boolean_radii():
    zeros = np.zeros((3, 2))
    with pytest.raises(TypeError, match=r"^run.npz: positions_after must be real numbers .* got a masked array"):
        DisplacementData("run.npz", zeros, np.ma.array(zeros, mask=True))
    with pytest.raises(TypeError, match=r"^run.npz: center must be real numbers \(int or float\), got complex128"):
        DisplacementData("run.npz", zeros, zeros, center=[1 + 1j, 0.0])
    for name in ("r_out", "R"):
        with pytest.raises(TypeError, match=rf"^run.npz: {name}=True is not a real number"):
            DisplacementData("run.npz", zeros, zeros, **{name: True})
    data = DisplacementData("run.npz", np.zeros((3, 2), dtype=np.float32), zeros.astype(int), center=[0, 0], r_out=2)
    assert data.positions_before.dtype == np.float64 and data.center.tolist() == [0.0, 0.0] and data.r_out == 2.0


def test_synthetic_data_refuses_booleans_and_non_numbers():
    rng = np.random.default_rng(0)
    with pytest.raises(TypeError, match=r"^center must be real numbers \(int or float\), got bool"):
        oddgrowth.synthetic_particles(**SYNTHETIC, rng=rng, center=[True, False])
    with pytest.raises(TypeError, match=r"^center must be real numbers .* got a masked array"):
        oddgrowth.synthetic_particles(**SYNTHETIC, rng=rng, center=np.ma.array([0.0, 0.0], mask=[0, 1]))
    for name in ("noise_fraction", "swirl", "wall_slip"):
        with pytest.raises(TypeError, match=rf"^{name}=True is not a real number"):
            oddgrowth.synthetic_particles(**SYNTHETIC, rng=rng, **{name: True})
    with pytest.raises(TypeError, match=r"^n=True must be an integer, got bool"):
        oddgrowth.synthetic_particles(**{**SYNTHETIC, "n": True}, rng=rng)
    a = oddgrowth.synthetic_particles(**SYNTHETIC, rng=np.random.default_rng(1), center=(1, 2))
    b = oddgrowth.synthetic_particles(**SYNTHETIC, rng=np.random.default_rng(1), center=(1.0, 2.0))
    np.testing.assert_array_equal(a.positions_after, b.positions_after)


@pytest.fixture(scope="module")
def particles():
    return oddgrowth.synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=3000, rng=np.random.default_rng(0))


@pytest.mark.parametrize("name", ["r_out", "r_min", "r_max", "R"])
def test_profile_refuses_boolean_and_complex_radii(particles, name):
    for value, got in ((True, "bool"), (70 + 0j, "complex")):
        kwargs = dict(r_out=75.0, center=(0.0, 0.0), bootstrap=0)
        kwargs[name] = value
        with pytest.raises(TypeError, match=rf"^{name}=.* is not a real number: it must be an int or a float, "
                                            rf"got {got}$"):
            profile_data(particles, **kwargs)


def test_profile_and_fit_refuse_centers_and_edges_that_are_not_numbers(particles):
    for center, got in (([True, False], "bool"), ([1j, 0.0], "complex128"), (np.ma.array([0.0, 0.0]), "a masked")):
        with pytest.raises(TypeError, match=rf"^center must be real numbers \(int or float\), got {got}"):
            profile_data(particles, r_out=75.0, center=center, bootstrap=0)
        with pytest.raises(TypeError, match=rf"^center must be real numbers \(int or float\), got {got}"):
            fit_datasets([particles], R=450.0, r_out=75.0, center=center, bootstrap=0)
    with pytest.raises(TypeError, match=r"^r_out=True is not a real number"):
        fit_datasets([particles], R=450.0, r_out=True, center=(0.0, 0.0), bootstrap=0)
    with pytest.raises(TypeError, match=r"^bins must be real numbers \(int or float\), got complex128"):
        profile_data(particles, r_out=75.0, center=(0, 0), bootstrap=0, bins=[0.0, 30.0, 60 + 0j])
    ints = profile_data(particles, r_out=75, center=(0, 0), bootstrap=0, bins=[0, 30, 60])
    floats = profile_data(particles, r_out=75.0, center=(0.0, 0.0), bootstrap=0, bins=[0.0, 30.0, 60.0])
    np.testing.assert_array_equal(ints.profile.d_r, floats.profile.d_r)
