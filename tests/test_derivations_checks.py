"""The check recorder itself: a check that should fail does fail."""

import mpmath
import pytest
import sympy as sp

from oddgrowth.derivations.checks import NUMERIC_DPS, Erratum, Step, random_points, run_step

x = sp.Symbol("x")


def test_symbolic_zero_passes_and_fails():
    step = Step("t")
    assert step.symbolic_zero("zero", lambda: (x + 1) ** 2 - x**2 - 2 * x - 1, reduce=sp.expand)
    assert not step.symbolic_zero("nonzero", lambda: x + 1)
    assert [c.passed for c in step.checks] == [True, False]
    assert "residual" in step.checks[1].detail


def test_exception_is_a_failed_check_not_a_crash():
    step = Step("t")
    assert not step.symbolic_zero("boom", lambda: 1 / sp.Integer(0) + sp.Symbol("y").foo)
    assert step.checks[0].passed is False and "AttributeError" in step.checks[0].detail


def test_numeric_close_uses_working_precision():
    step = Step("t")
    pts = random_points(3, {"a": (0.1, 1.0)}, seed=0)
    # 1e-35 relative difference: invisible in double precision, visible at NUMERIC_DPS digits
    assert step.numeric_close("equal", lambda a: mpmath.exp(a), lambda a: mpmath.e**a, pts)
    assert not step.numeric_close("differ", lambda a: a, lambda a: a * (1 + mpmath.mpf(10) ** -25), pts)
    assert step.numeric_close("differ, expected", lambda a: a, lambda a: 2 * a, pts, expect_equal=False)
    assert NUMERIC_DPS >= 40


def test_random_points_are_seeded():
    assert random_points(2, {"a": (0, 1)}, seed=3) == random_points(2, {"a": (0, 1)}, seed=3)
    assert random_points(2, {"a": (0, 1)}, seed=3) != random_points(2, {"a": (0, 1)}, seed=4)


def test_run_step_records_a_crash():
    def body(step):
        raise RuntimeError("derivation broke")

    step = run_step("broken", body)
    assert not step.checks[0].passed and "derivation broke" in step.checks[0].detail


def test_erratum_kind_is_validated():
    with pytest.raises(ValueError, match="kind='typo'"):
        Erratum(line=1, paper="p", correct="c", evidence="e", kind="typo", anchor="a")
