"""Evaluation in blocks (numerics/blocks.py): the same solution as one call, with bounded work arrays."""

from __future__ import annotations

import gc
import math
import tracemalloc

import numpy as np
import pytest

import oddgrowth
from oddgrowth.numerics import blocks
from oddgrowth.numerics.result import ROUNDING_FACTOR
from oddgrowth.theory.material import double_root_theta

EPS = float(np.finfo(float).eps)
BASE = dict(nu=0.35, R=450.0, r_out=75.0)
#: one scene per branch of both walls (kappa r_out^2 = 0.56 ... 2800)
SCENES = {
    "elastic": dict(kappa=0.0, theta=0.3),
    "series": dict(kappa=1e-4, theta=0.5),
    "bessel, real pair": dict(kappa=0.026, theta=math.pi / 6),
    "bessel, complex pair": dict(kappa=0.026, theta=2.5),
    "bessel, large kappa": dict(kappa=0.5, theta=-2.9),
    "confluent": dict(kappa=0.026, theta=double_root_theta(0.35) + 1e-9),
}
MODELS = {"clamped": {}, "sliding": {"wall": "sliding"}, "exact source": {"source": "exact"},
          "sliding, exact source": {"wall": "sliding", "source": "exact"}, "tol": {"tol": 1e-6}}
#: a small block, so that a small input takes several blocks and a ragged last one
SMALL_BLOCK = 1000


def _solve(monkeypatch, block, r, **kwargs):
    monkeypatch.setattr(blocks, "BLOCK_SIZE", block)
    return oddgrowth.solve(r, **kwargs)


@pytest.mark.parametrize("model", list(MODELS))
@pytest.mark.parametrize("scene", list(SCENES))
def test_blocks_give_the_solution_of_one_call(monkeypatch, scene, model):
    kwargs = {**SCENES[scene], **BASE, **MODELS[model]}
    r = np.linspace(0.0, 75.0, 3 * SMALL_BLOCK + 7)
    one = _solve(monkeypatch, 10**9, r, **kwargs)
    split = _solve(monkeypatch, SMALL_BLOCK, r, **kwargs)
    assert split.r is one.r or np.array_equal(split.r, one.r)
    # the description of the field: equal, also where it is a maximum over all radii (the confluent branch's
    # input condition, the exact source's error bound)
    assert (split.regime, split.wall, split.source, split.evaluator, split.omega_sq) == \
           (one.regime, one.wall, one.source, one.evaluator, one.omega_sq)
    assert split.condition == one.condition and split.error_bound == one.error_bound
    if one.regime != "series":
        np.testing.assert_array_equal(split.d_r, one.d_r)
        np.testing.assert_array_equal(split.d_theta, one.d_theta)
    else:  # BLAS orders the series' sums by a row's position: a few values move by an ulp, within the bound
        scale = max(np.max(np.abs(one.d_r)), np.max(np.abs(one.d_theta)))
        for a, b in ((split.d_r, one.d_r), (split.d_theta, one.d_theta)):
            assert np.max(np.abs(a - b)) <= 4 * EPS * scale <= one.error_bound * scale
            assert np.count_nonzero(a != b) <= 0.01 * r.size


def test_blocks_keep_the_shape_and_every_element(monkeypatch):
    kwargs = {**SCENES["bessel, complex pair"], **BASE}
    r = np.linspace(0.0, 75.0, 60 * 70).reshape(60, 70)
    one = _solve(monkeypatch, 10**9, r, **kwargs)
    split = _solve(monkeypatch, SMALL_BLOCK, r, **kwargs)
    assert split.d_r.shape == split.d_theta.shape == (60, 70) and split.r is r
    np.testing.assert_array_equal(split.d_r, one.d_r)
    np.testing.assert_array_equal(split.d_theta, one.d_theta)
    transposed = _solve(monkeypatch, SMALL_BLOCK, r.T, **kwargs)  # a non-contiguous input
    np.testing.assert_array_equal(transposed.d_r, one.d_r.T)


def test_small_inputs_are_one_call(monkeypatch):
    calls = []
    evaluate = blocks.in_blocks

    def counting(*args):
        calls.append(args[1].size)
        return evaluate(*args)

    monkeypatch.setattr(blocks, "in_blocks", counting)
    oddgrowth.solve(np.linspace(0, 75, blocks.BLOCK_SIZE), **SCENES["series"], **BASE)
    oddgrowth.solve(np.linspace(0, 75, blocks.BLOCK_SIZE), **SCENES["series"], **BASE, wall="sliding")
    assert calls == []
    oddgrowth.solve(np.linspace(0, 75, blocks.BLOCK_SIZE + 1), **SCENES["series"], **BASE)
    assert calls == [blocks.BLOCK_SIZE + 1]


def test_a_resonance_is_raised_from_the_first_block(monkeypatch):
    monkeypatch.setattr(blocks, "BLOCK_SIZE", 10)
    with pytest.raises(oddgrowth.ResonanceError, match="resonance"):
        oddgrowth.solve(np.linspace(0, 75, 1000), kappa=0.002610128114155359, theta=0.0, **BASE)


def test_empty_input(monkeypatch):
    sol = _solve(monkeypatch, SMALL_BLOCK, np.array([]), **SCENES["series"], **BASE)
    assert sol.d_r.shape == (0,) and sol.regime == "series"


#: radii of the memory checks: well above a block, small enough to be quick (about a second each)
N_MEMORY = 1_000_000
#: allowance for one block's work arrays (the series' ~400 bytes per radius of BLOCK_SIZE radii is 26 MB) and the
#: evaluator's constant tables
BLOCK_ALLOWANCE = 48e6


@pytest.mark.parametrize("scene, model", [("series", "clamped"), ("series", "sliding"),
                                          ("bessel, complex pair", "clamped"), ("bessel, real pair", "exact source"),
                                          ("bessel, complex pair", "sliding")])
def test_peak_memory_is_the_output_plus_one_block(scene, model):
    """numpy's allocations (traced by tracemalloc) at 1e6 radii: two output arrays plus one block's work.

    Before the blocks the series branch held ~400 bytes per radius at once (4 GB at 1e7 radii).
    """
    r = np.linspace(0.0, 75.0, N_MEMORY)
    gc.collect()
    tracemalloc.start()
    try:
        sol = oddgrowth.solve(r, **SCENES[scene], **BASE, **MODELS[model])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert sol.d_r.size == N_MEMORY
    assert peak <= 2 * 8 * N_MEMORY + BLOCK_ALLOWANCE, f"{peak / 1e6:.0f} MB"


@pytest.mark.parametrize("wall", ["clamped", "sliding"])
def test_large_grids_are_not_kept_in_the_series_cache(wall):
    """The series coefficients of a large grid (24 per radius) are not cached: nothing stays behind the call."""
    r = np.linspace(0.0, 75.0, 200_000)
    oddgrowth.solve(r[:10], **SCENES["series"], **BASE, wall=wall)  # constant tables built
    gc.collect()
    tracemalloc.start()
    try:
        sol = oddgrowth.solve(r, **SCENES["series"], **BASE, wall=wall)
        del sol
        gc.collect()
        kept = tracemalloc.get_traced_memory()[0]
    finally:
        tracemalloc.stop()
    assert kept < 1e6, f"{kept / 1e6:.1f} MB kept"  # before: 200000 x 24 x 8 bytes = 38 MB in the cache


def test_the_error_bound_is_the_rounding_bound_of_the_condition(monkeypatch):
    kwargs = {**SCENES["confluent"], **BASE}
    split = _solve(monkeypatch, SMALL_BLOCK, np.linspace(0.0, 75.0, 2500), **kwargs)
    assert split.regime == "confluent" and split.condition > 1.0
    assert split.error_bound == ROUNDING_FACTOR * split.condition * EPS
