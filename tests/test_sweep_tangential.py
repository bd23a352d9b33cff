"""The model-free tangential amplitude of a run (experiments/sweeps/tangential.py)."""

import numpy as np
import pytest

from oddgrowth.experiments.sweeps.tangential import tangential_amplitude


def test_tangential_amplitude_mirror_and_recovery():
    rng = np.random.default_rng(3)
    x0 = rng.uniform(-10, 10, (6000, 2))
    x0 = x0[np.hypot(*x0.T) < 10]
    r = np.hypot(*x0.T)
    e_theta = np.stack([-x0[:, 1], x0[:, 0]], 1) / r[:, None]
    true = 2e-3
    x1 = x0 + true * (4 * (r / 10) * (1 - r / 10))[:, None] * e_theta + rng.normal(0, 1e-3, x0.shape)
    A, s = tangential_amplitude(x0, x1, [0.0, 0.0], 10.0)
    assert abs(A - true) < 4 * s and 0 < s < 1e-4
    flip = np.array([1.0, -1.0])
    A_m, s_m = tangential_amplitude(x0 * flip, x1 * flip, [0.0, 0.0], 10.0)
    assert A_m == pytest.approx(-A, rel=1e-12) and s_m == pytest.approx(s, rel=1e-9)
