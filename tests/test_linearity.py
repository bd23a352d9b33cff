"""growth_to_overlap (analysis/data/linearity.py) on constructed packings whose overlaps are known (issue 30)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.linearity import (
    LINEAR_GROWTH_TO_OVERLAP,
    contact_overlaps,
    growth_to_overlap,
    growth_to_overlap_of_run,
    rattlers,
    response_collapse,
)
from oddgrowth.theory.growth import Sphere

FITS = Path(__file__).resolve().parent / "data" / "fits"


def _square_lattice(k: int, radius: float, overlap: float):
    """``k x k`` disks of ``radius`` on a square lattice of spacing ``2 radius - overlap``, centred on the origin:
    ``2 k (k - 1)`` contacts, each of ``overlap`` (the diagonals are ``sqrt(2)`` spacings apart: no contact)."""
    spacing = 2 * radius - overlap
    axis = (np.arange(k) - (k - 1) / 2) * spacing
    x, y = np.meshgrid(axis, axis)
    return np.stack([x.ravel(), y.ravel()], axis=1), np.full(k * k, radius)


def _phi_sphere(r, R, r_out):
    """The paper's area factor ``4 c^2 / (c^2 + (r/R)^2)^2``, ``c^2 = 4 - (r_out/R)^2`` (written out here)."""
    c2 = 4.0 - (r_out / R) ** 2
    return 4.0 * c2 / (c2 + (r / R) ** 2) ** 2


def test_a_lattice_of_known_overlaps():
    k, radius, overlap = 9, 0.5, 0.004
    positions, radii = _square_lattice(k, radius, overlap)
    r_out = 20.0  # far from every disk: no wall contact
    found = contact_overlaps(positions, radii, r_out)
    assert found.size == 2 * k * (k - 1)
    np.testing.assert_allclose(found, overlap, rtol=1e-9)
    R = 6 * r_out
    for a in (0.5, 0.25):
        out = growth_to_overlap(positions, radii, r_out, Sphere(R), a)
        change = np.abs(_phi_sphere(np.hypot(*positions.T), R, r_out) ** a - 1) * radii
        assert out["mean_overlap"] == pytest.approx(overlap, rel=1e-9)
        assert out["ratio_max"] == pytest.approx(change.max() / overlap, rel=1e-9)
        assert out["ratio_rms"] == pytest.approx(math.sqrt(np.mean(change**2)) / overlap, rel=1e-9)
        assert out["linear"] == (out["ratio_max"] < LINEAR_GROWTH_TO_OVERLAP)
    # halving the exponent halves the imposed change to first order in phi - 1
    half = growth_to_overlap(positions, radii, r_out, Sphere(R), 0.25)["ratio_max"]
    assert half == pytest.approx(growth_to_overlap(positions, radii, r_out, Sphere(R), 0.5)["ratio_max"] / 2, rel=0.01)


def test_wall_contacts_count_when_asked():
    positions, radii = np.array([[0.0, 0.0], [0.99, 0.0]]), np.array([0.5, 0.5])
    # the pair overlaps by 0.01, the second disk the wall at 1.45 by 0.04
    np.testing.assert_allclose(np.sort(contact_overlaps(positions, radii, 1.45)), [0.01, 0.04], atol=1e-12)
    np.testing.assert_allclose(contact_overlaps(positions, radii, 1.45, include_wall=False), [0.01], atol=1e-12)


def test_a_packing_without_contacts_or_with_bad_input_is_refused():
    positions, radii = _square_lattice(3, 0.5, -0.1)  # gaps
    with pytest.raises(ValueError, match="no contacts"):
        growth_to_overlap(positions, radii, 20.0, Sphere(120.0), 0.5)
    with pytest.raises(ValueError, match=r"radii \(2,\) must be"):
        contact_overlaps(positions, radii[:2], 20.0)
    with pytest.raises(TypeError, match="not a GrowthField"):
        growth_to_overlap(positions, radii, 20.0, "sphere", 0.5)


def test_the_committed_packings():
    """Neither committed packing's growth is below the linear-regime bound: md_P2 (P = 2) changes radii by 0.18
    mean overlaps (its response is not linear: docs/regime_map), md_P0.005 (P = 0.005) by several."""
    with np.load(FITS / "md_P2_R6_s1.npz") as a:
        high = growth_to_overlap_of_run({**a, "growth_exponent": 0.5})
    with np.load(FITS / "md_P0.005_R6_s1.npz") as a:
        low = growth_to_overlap_of_run({**a, "growth_exponent": 0.5})
    assert not high["linear"] and not low["linear"] and low["ratio_max"] > 10 * high["ratio_max"]
    assert high["ratio_max"] == pytest.approx(0.18, abs=0.02)


def test_the_profile_measures_the_growth_to_overlap_from_the_files_radii_and_the_fit_warns_beyond_linear():
    """A data file with the radii before and after growth: the profile reports the measured ratio (the imposed
    change over the mean disk-disk overlap, computed here independently by brute force), and a fit of a growth
    larger than the overlaps warns that the response is beyond the linear regime."""
    from pathlib import Path

    from oddgrowth.analysis.data.displacement import DisplacementData
    from oddgrowth.analysis.fit.datasets import fit_datasets, profile_data

    with np.load(Path(__file__).parent / "data" / "fits" / "md_N500_P2_R6_s1.npz") as run:
        x0, x1, r0 = run["positions_before"], run["positions_after"], run["radii_before"]
        center, r_out, R = run["center"], float(run["r_out"]), float(run["R"])
    d = np.hypot(*(x0[:, None, :] - x0[None, :, :]).transpose(2, 0, 1))
    overlap = (r0[:, None] + r0[None, :] - d)[np.triu_indices(r0.size, 1)]
    mean = overlap[overlap > 0].mean()
    for scale, linear in ((0.01, True), (5.0, False)):
        r1 = r0 + scale * mean * np.linspace(0.0, 1.0, r0.size)  # the largest change: scale mean overlaps
        data = DisplacementData(source="grown", positions_before=x0, positions_after=x1, center=center, r_out=r_out,
                                R=R, meta={"radii_before": r0, "radii_after": r1})
        g = profile_data(data, r_out=r_out, center=center, bootstrap=0).growth_to_overlap
        assert g["ratio_max"] == pytest.approx(scale, rel=1e-9) and g["linear"] is linear
        if not linear:
            fit = fit_datasets([data], bootstrap=0, null_replicates=0, refits=0)
            assert any("mean contact overlaps" in w and "linear theory" in w for w in fit.warnings)
            assert fit.to_dict()["samples"][0]["growth_to_overlap"]["ratio_max"] == pytest.approx(scale, rel=1e-9)


def _hexagon_and_strays():
    """A compressed hexagon of 7 disks (spacing 0.99, radii 0.5: the centre has 6 contacts, each ring disk 3), a
    disk touching one ring disk only, a disk touching it (2 contacts, both with the first stray: removed after
    it) and a free disk."""
    ring = [[0.99 * math.cos(k * math.pi / 3), 0.99 * math.sin(k * math.pi / 3)] for k in range(6)]
    x = np.array([[0.0, 0.0], *ring, [1.98, 0.0], [2.97, 0.0], [0.0, -2.6]])
    return x, np.full(len(x), 0.5)


def test_rattlers_are_the_disks_not_held_by_three_load_bearing_contacts():
    x, r = _hexagon_and_strays()
    assert rattlers(x, r, 20.0).tolist() == [False] * 7 + [True] * 3
    # a disk touching the wall is never a rattler (the wall holds it): the chain's end at the container
    assert rattlers(x, r, 3.47).tolist() == [False] * 7 + [True, False, True]
    with pytest.raises(ValueError, match="must be"):
        rattlers(x[:, :1], r, 20.0)


def test_response_collapse_without_rattlers_ignores_a_coasting_rattler():
    """Damped dynamics lets a rattler coast (the stop bounds forces, not speeds): a rattler moved far changes the
    per-disk and profile deviations, not those without rattlers.  A compressed triangular lattice (spacing 0.99,
    radii 0.5) whose centre disk is replaced by a small free one (radius 0.3)."""
    i, j = np.meshgrid(np.arange(-8, 9), np.arange(-8, 9))
    x = np.c_[0.99 * (i + j / 2).ravel(), 0.99 * (math.sqrt(3) / 2 * j).ravel()]
    x = x[np.hypot(x[:, 0], x[:, 1]) < 6.0]
    r = np.full(len(x), 0.5)
    centre = int(np.argmin(np.hypot(x[:, 0], x[:, 1])))
    r[centre] = 0.3
    assert rattlers(x, r, 7.0)[centre]
    field = '{"name": "sphere", "R": 60.0, "amplitude": 1.0}'
    base = {"positions_before": x, "radii_before": r, "radii_after": r, "r_out": np.asarray(7.0),
            "center": np.zeros(2), "growth_json": np.asarray(field)}
    d = 1e-4 * x  # the same uniform dilation of every disk in both runs
    coast = d.copy()
    coast[centre] = [0.05, 0.0]  # the free disk coasted far (500x the response of its neighbours)
    ref, other = {**base, "positions_after": x + d}, {**base, "positions_after": x + coast}
    assert response_collapse(ref, other, bins=4)["disk_deviation"] > 1
    held = response_collapse(ref, other, bins=4, without_rattlers=True)
    assert held["disk_deviation"] == 0.0 and held["profile_deviation"] == 0.0
