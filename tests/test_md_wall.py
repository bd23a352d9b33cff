"""Container wall: curvature conventions and wall force (numerics/md/wall.py)."""

import numpy as np
import pytest

from oddgrowth.numerics.md import forces, hertz, wall

KN = hertz.KN_PAPER


def test_effective_radius_and_wall_conventions():
    rc, r = 75.0, 0.7
    concave = hertz.effective_radius(r, wall.wall_curvature_radius(rc, "concave"))
    lammps = hertz.effective_radius(r, wall.wall_curvature_radius(rc, "lammps"))
    assert concave == pytest.approx(rc * r / (rc - r), rel=1e-15)
    assert lammps == pytest.approx(2 * rc * r / (2 * rc - r), rel=1e-15)
    with pytest.raises(ValueError, match="wall_convention='flat'"):
        wall.wall_curvature_radius(rc, "flat")


def test_wall_force_is_radial_and_damped_like_pairs():
    disks = forces.Disks([0.5, 0.5], container_radius=2.0)
    pos = np.array([[1.52, 0.0], [-1.0, 0.0]])
    f = wall.wall_force(pos, disks)
    r_eff = hertz.effective_radius(0.5, -2.0)
    assert f[0, 0] == pytest.approx(-hertz.hertz_force(0.02, r_eff, KN), rel=1e-12)
    assert f[0, 1] == 0.0 and np.all(f[1] == 0.0)
    vel = np.array([[0.1, 0.0], [0.0, 0.0]])  # moving into the wall: v_n = v . (-x) < 0, more repulsion
    fd = wall.wall_force(pos, disks, vel)
    assert fd[0, 0] == pytest.approx(-hertz.hertz_force(0.02, r_eff, KN, 100.0, 1.0, -0.1), rel=1e-12)
    assert abs(fd[0, 0]) > abs(f[0, 0])
