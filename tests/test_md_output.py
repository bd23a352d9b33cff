"""Output NPZ keys and the atomic writer (numerics/md/output.py)."""

import os

import numpy as np
import pytest

from oddgrowth.numerics.md import output


def test_atomic_write_leaves_no_partial_file(tmp_path):
    target = tmp_path / "a.npz"
    output.write_npz_atomic(target, {"x": np.arange(3)})

    class Boom:
        def __array__(self, *args, **kwargs):
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        output.write_npz_atomic(target, {"x": Boom()})
    with np.load(target) as f:
        assert f["x"].tolist() == [0, 1, 2]  # the old file is intact
    assert sorted(os.listdir(tmp_path)) == ["a.npz"]


def _finished_run(before_extra, pressure=0.5):
    """A finished run's state, as output_arrays sees it (a RunState; stand-ins for the disks and the relaxation)."""
    from types import SimpleNamespace

    from oddgrowth.numerics.md.checkpoint import RunState
    from oddgrowth.numerics.md.parameters import SimulationParameters

    run = RunState(SimulationParameters(N=3, pressure=0.5))
    run.radii, run.container_radius = np.full(3, 0.5), 2.0
    run.before = {"positions_before": np.zeros((3, 2)), "pressure_before": 0.5, "wall_pressure_before": 0.5,
                  "max_force_before": 1e-7, "converged_before": True, "packing_fraction_before": 0.2,
                  "area_ratio": 1.0, "growth_factors": np.ones(3), "radii_after": np.full(3, 0.5), **before_extra}
    disks = SimpleNamespace(packing_fraction=lambda: 0.2)
    res = SimpleNamespace(positions=np.zeros((3, 2)), max_force=1e-7, converged=True, iterations=3)
    return output.output_arrays(run, disks, res, pressure, 0.5)


def test_the_growth_field_is_recorded_and_a_run_from_an_older_checkpoint_is_the_paper_sphere():
    """Every output has ``growth`` and ``growth_json``; a run resumed from a checkpoint written before growth fields
    existed (its grow step recorded R and c only) records the paper's sphere of that R."""
    import json

    old = _finished_run({"R": 12.0, "c": 1.99})
    assert set(old) == set(output.OUTPUT_KEYS)
    assert str(old["growth"]) == "sphere"
    assert json.loads(str(old["growth_json"])) == {"name": "sphere", "R": 12.0, "amplitude": 1.0}
    assert float(old["R_ratio"]) == 6.0
    gauss = _finished_run({"R": float("nan"), "c": float("nan"),
                           "growth_json": '{"amplitude": 0.01, "name": "gaussian", "width": 1.0}'})
    assert str(gauss["growth"]) == "gaussian" and np.isnan(gauss["R"]) and np.isnan(gauss["R_ratio"])


def test_a_run_that_lost_its_contacts_is_flagged_unjammed():
    """``unjammed_after``: the pressure after growth below what f_tol = 1e-6 resolves for the run's radii (9.3e-5 for
    the paper's radii; radii 0.5 here: about 1e-4); a packing at half its target pressure is not."""
    flags = {p: bool(_finished_run({"R": 12.0, "c": 1.99}, pressure=p)["unjammed_after"]) for p in (3e-9, 2e-5, 0.25)}
    assert flags == {3e-9: True, 2e-5: True, 0.25: False}
    from oddgrowth.numerics.md.parameters import lowest_pressure

    bound = lowest_pressure(1e-6, [0.55] * 4)
    assert output.unjammed(0.99 * bound, 1e-6, [0.55] * 4) and not output.unjammed(1.01 * bound, 1e-6, [0.55] * 4)
