"""Pressures, contact numbers, mean contact force (numerics/md/observables.py)."""

import numpy as np
import pytest

from oddgrowth.numerics.md import forces, hertz, neighbors, observables

KN = hertz.KN_PAPER


def test_pressure_of_two_disks_by_hand():
    disks = forces.Disks([0.5, 0.5], container_radius=5.0)
    pos = np.array([[-0.49, 0.0], [0.49, 0.0]])
    nl = neighbors.build(pos, disks.radii)
    p, p_wall = observables.pressures(pos, disks, nl)
    f = hertz.hertz_force(0.02, 0.25, KN)
    assert p == pytest.approx(f * 0.98 / (2 * np.pi * 25.0), rel=1e-13)
    assert p_wall == 0.0
    assert observables.contact_numbers(pos, disks, nl).tolist() == [1, 1]
    assert observables.mean_contact_force(pos, disks, nl) == pytest.approx(f, rel=1e-14)
