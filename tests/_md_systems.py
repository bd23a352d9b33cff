"""Shared MD test systems (imported by the tests/test_md_*.py files)."""

import numpy as np

from oddgrowth.numerics.md import forces, neighbors


def overlapping_cluster(n=12, seed=0, rc=3.2):
    """Disks squeezed into a small container: many pair and wall overlaps."""
    rng = np.random.default_rng(seed)
    radii = rng.choice([0.4, 0.5, 0.6, 0.7], size=n)
    rho = (rc - 0.3) * np.sqrt(rng.random(n))
    ang = 2 * np.pi * rng.random(n)
    pos = np.column_stack((rho * np.cos(ang), rho * np.sin(ang)))
    return pos, forces.Disks(radii, rc)


def energy_of(pos, disks):
    return forces.elastic_energy(pos, disks, neighbors.build(pos, disks.radii, skin=1.0))
