"""Hertz contact law: force, energy, stiffness, explicit pair sum (numerics/md/hertz.py)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from oddgrowth.numerics.md import hertz

KN = hertz.KN_PAPER


def test_hertz_force_values_and_no_contact():
    assert hertz.hertz_force(0.01, 0.25, 2000.0) == pytest.approx(1.0, rel=1e-15)
    assert hertz.hertz_force(-0.1, 0.25, 2000.0) == 0.0
    # Separating (v_n > 0) lowers the repulsion by sqrt(R delta) gamma m v_n (LAMMPS sign).
    f = hertz.hertz_force(0.01, 0.25, 2000.0, gamma_n=100.0, m_eff=0.5, v_n=0.2)
    assert f == pytest.approx(np.sqrt(0.0025) * (20.0 - 10.0), rel=1e-14)


@settings(max_examples=50, deadline=None)
@given(delta=st.floats(1e-5, 0.2), r_eff=st.floats(0.1, 1.0))
def test_force_is_minus_energy_derivative(delta, r_eff):
    # U(delta) with r = Rsum - delta: F = dU/d(delta) = -dU/dr.  Central difference, relative
    # step 1e-5: truncation ~ (h/delta)^2 U''' ~ 1e-10, round-off ~ eps/1e-5 ~ 1e-11; tolerance 1e-7.
    h = 1e-5 * delta
    numeric = (hertz.hertz_energy(delta + h, r_eff, KN) - hertz.hertz_energy(delta - h, r_eff, KN)) / (2 * h)
    assert hertz.hertz_force(delta, r_eff, KN) == pytest.approx(numeric, rel=1e-7)
    numeric_k = (hertz.hertz_force(delta + h, r_eff, KN) - hertz.hertz_force(delta - h, r_eff, KN)) / (2 * h)
    assert hertz.hertz_stiffness(delta, r_eff, KN) == pytest.approx(numeric_k, rel=1e-7)
