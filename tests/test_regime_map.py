"""The regime map (issue 31): its criteria on constructed cases, and the quick mode end to end at CI size.

The end-to-end map runs N = 200 at P = 2, one seed, through the command line: 6 simulations and fits (the size
study at N = 200 is the scan's own run), and the calibrated odd-versus-even test of the run at the linear
strength.  Its tables are checked against the run files directly (an independent computation of the growth
strengths and the collapse), and the library must resume the folder to the same document.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from oddgrowth._json import dumps as strict_dumps
from oddgrowth.analysis.data.linearity import contact_changes, growth_strength, response_collapse
from oddgrowth.experiments.regime_map import regime_map
from oddgrowth.experiments.regime_map.studies import (
    config,
    gaussian_amplitude,
    inclusion_delta,
    probe_specs,
    size_specs,
    sphere_amplitude,
)
from oddgrowth.experiments.regime_map.tables import PROFILE_TOLERANCE, linear_ranges, probe_consistency, size_trends
from oddgrowth.theory.growth import GaussianBump, Inclusion, Sphere

HERE = os.path.dirname(os.path.abspath(__file__))


def run_cli(*args):
    # outside the repository root, so that the installed package (not the source folder) is imported
    return subprocess.run([sys.executable, "-m", "oddgrowth", *args], capture_output=True, text=True, cwd=HERE,
                          timeout=600)

CI_SIZES = {"linear_N": (200,), "seeds": (1,), "pressures": (2.0,), "size_pressures": (2.0,),
            "amplitudes": (0.001, 0.01, 1.0), "R_ratios": (), "growth_exponents": (0.5,), "sizes": (200,)}


# --- the criteria on constructed cases ------------------------------------------------------------------------

def _run(field_json: str, r_out: float, before, after, radii) -> dict:
    return {"positions_before": np.asarray(before, float), "positions_after": np.asarray(after, float),
            "radii_before": np.asarray(radii, float), "radii_after": np.asarray(radii, float),
            "r_out": np.asarray(r_out), "center": np.zeros(2), "growth_json": np.asarray(field_json)}


def _packing(n=400, r_out=10.0, seed=0):
    rng = np.random.default_rng(seed)
    r = r_out * np.sqrt(rng.uniform(0.01, 0.95, n))
    t = rng.uniform(0, 2 * np.pi, n)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def test_a_response_proportional_to_the_strength_collapses_exactly_and_a_nonlinear_one_does_not():
    x = _packing()
    u = -x * (1 - np.hypot(*x.T) ** 2 / 100.0)[:, None] * 0.05  # some radial field, per unit strength
    small = '{"name": "sphere", "R": 60.0, "amplitude": 0.01}'
    large = '{"name": "sphere", "R": 60.0, "amplitude": 1.0}'
    s_small, s_large = (growth_strength(Sphere(60.0, amplitude=a), 10.0) for a in (0.01, 1.0))
    assert s_large / s_small == pytest.approx(100.0, rel=1e-12)
    ref = _run(small, 10.0, x, x + s_small * u, np.full(len(x), 0.5))
    linear = _run(large, 10.0, x, x + s_large * u, np.full(len(x), 0.5))
    out = response_collapse(ref, linear)
    assert out["disk_deviation"] < 1e-10 and out["profile_deviation"] < 1e-10
    # a response 30 % larger per unit strength: off by 0.3 on every measure
    bent = _run(large, 10.0, x, x + 1.3 * s_large * u, np.full(len(x), 0.5))
    out = response_collapse(ref, bent)
    assert out["disk_deviation"] == pytest.approx(0.3, rel=1e-9)
    assert out["profile_deviation"] == pytest.approx(0.3, rel=1e-9)


def test_response_collapse_refuses_two_packings():
    x = _packing()
    f = '{"name": "sphere", "R": 60.0}'
    with pytest.raises(ValueError, match="did not grow one packing"):
        response_collapse(_run(f, 10.0, x, x + 1e-4, np.full(len(x), 0.5)),
                          _run(f, 10.0, x + 1e-9, x + 1e-4, np.full(len(x), 0.5)))


def test_contact_changes_counts_opened_and_formed_contacts():
    before = [[0.0, 0.0], [0.9, 0.0], [5.0, 0.0], [5.9, 0.0]]
    after = [[0.0, 0.0], [1.1, 0.0], [5.0, 0.0], [5.9, 0.0]]  # the first contact opens, the second stays
    out = contact_changes(before, [0.5] * 4, after, [0.5] * 4)
    assert (out["n_before"], out["n_after"], out["opened"], out["formed"]) == (2, 1, 1, 0)
    assert out["changed_fraction"] == 0.5


def test_probe_amplitudes_have_the_requested_strength():
    s, r_out = 7.0e-4, 27.4
    assert growth_strength(Sphere(6.0 * r_out, amplitude=sphere_amplitude(s)), r_out) == pytest.approx(s, rel=2e-3)
    w = 6.85
    assert growth_strength(GaussianBump(gaussian_amplitude(s, w, r_out), w), r_out) == pytest.approx(s, rel=2e-3)
    r_in = 5.48
    assert growth_strength(Inclusion(r_in, inclusion_delta(s, r_in)), r_out) == pytest.approx(s, rel=2e-3)


def _entry(seed, strength, deviation, **extra):
    return {"N": 200, "pressure": 2.0, "seed": seed, "growth_exponent": 0.5, "series": "amplitude",
            "strength": strength, "amplitude": strength / 7e-3, "collapses": deviation <= PROFILE_TOLERANCE,
            "profile_deviation": deviation, "growth_to_overlap": 10 * strength, "pressure_change": -strength,
            "contacts_changed": strength, **extra}


def test_the_linear_range_ends_where_any_seed_fails():
    table = [_entry(1, 1e-4, 0.0), _entry(1, 1e-3, 0.01), _entry(1, 1e-2, 0.3),
             _entry(2, 1e-4, 0.0), _entry(2, 1e-3, 0.2), _entry(2, 1e-2, 0.01)]
    r, = linear_ranges(table)
    assert math.isnan(r["linear_strength"])  # seed 2 fails at the second strength: nothing shown linear
    assert r["first_nonlinear_strength"] == 1e-3
    table[4] = _entry(2, 1e-3, 0.02)
    r, = linear_ranges(table)
    assert r["linear_strength"] == 1e-3 and r["first_nonlinear_strength"] == 1e-2
    assert r["nonlinear_profile_deviation"] == 0.3
    table[2] = _entry(1, 1e-2, 0.04)
    r, = linear_ranges(table)
    assert r["linear_strength"] == 1e-2 and math.isnan(r["first_nonlinear_strength"])


def test_the_linear_range_counts_the_calibrated_models_and_only_at_its_strength():
    """The fits without null replicates never prefer odd; the linear range counts the calibrated verdicts of its
    runs (.calibration), and only when every run there has one."""
    from oddgrowth.experiments.regime_map import calibration

    table = [_entry(s, x, 0.0 if x == 1e-4 else 0.01, name=f"s{s}_{x:g}", model="elastic")
             for s in (1, 2) for x in (1e-4, 1e-3, 1e-2)]
    table[2]["profile_deviation"], table[2]["collapses"] = 0.3, False  # seed 1 fails at 1e-2: linear up to 1e-3
    r, = linear_ranges(table)
    assert r["linear_models"] == {"elastic": 2} and r["models_calibrated"] is False
    at = calibration.at_linear_strength(table, [r])
    assert sorted(e["name"] for e in at) == ["s1_0.001", "s2_0.001"]
    calibration.apply(table, {"s1_0.001": {"model": "odd", "odd_vs_even_p": 0.01}})
    r, = linear_ranges(table)  # one of the two runs there calibrated: the fits' own rule still
    assert r["linear_models"] == {"elastic": 2} and r["models_calibrated"] is False
    calibration.apply(table, {"s1_0.001": {"model": "odd", "odd_vs_even_p": 0.01},
                              "s2_0.001": {"model": "even", "odd_vs_even_p": 0.4}})
    r, = linear_ranges(table)
    assert r["linear_models"] == {"even": 1, "odd": 1} and r["models_calibrated"] is True
    assert [e["calibrated_model"] for e in table if e["strength"] != 1e-3] == [""] * 4


def _probe(seed, probe, kappa, err, theta=0.0, theta_err=math.nan):
    return {"N": 200, "pressure": 2.0, "seed": seed, "probe": probe, "kappa_r_out2": kappa,
            "kappa_r_out2_stderr": err, "theta": theta, "theta_stderr": theta_err, "nu": 0.5, "nu_stderr": 0.1,
            "elastic_nu": 0.5, "elastic_nu_stderr": 0.1, "usable": math.isfinite(err) and 0 <= kappa <= 2000}


def test_probe_consistency_accepts_agreeing_probes_and_rejects_differing_ones():
    same = [_probe(s, p, 10.0 + 0.1 * i, 1.0) for s in (1, 2) for i, p in enumerate(("sphere", "gaussian"))]
    kappa = next(c for c in probe_consistency(same) if c["parameter"] == "kappa_r_out2")
    assert kappa["agree"] is True and kappa["dof"] == 2
    apart = [_probe(s, p, k, 1.0) for s in (1, 2) for p, k in (("sphere", 10.0), ("gaussian", 20.0))]
    kappa = next(c for c in probe_consistency(apart) if c["parameter"] == "kappa_r_out2")
    assert kappa["agree"] is False and kappa["chi2"] == pytest.approx(100.0)
    theta = next(c for c in probe_consistency(apart) if c["parameter"] == "theta")
    assert theta["agree"] is None  # no finite stderr: nothing tested, not "agree"


def test_probe_consistency_leaves_out_fits_past_the_searched_range_and_compares_theta_as_an_angle():
    # a fit that ran to kappa r_out^2 = 1e6 without an error is no measurement: it neither fails nor passes the test
    entries = [_probe(1, "sphere", 10.0, 1.0, theta=3.1, theta_err=0.05),
               _probe(1, "gaussian", 10.5, 1.0, theta=-3.1, theta_err=0.05),  # 0.083 from 3.1 across the branch cut
               _probe(1, "bump", 1e6, math.nan, theta=0.0, theta_err=0.05)]
    out = {c["parameter"]: c for c in probe_consistency(entries)}
    assert out["kappa_r_out2"]["dof"] == 1 and out["kappa_r_out2"]["agree"] is True
    assert out["theta"]["dof"] == 1 and out["theta"]["agree"] is True
    assert out["theta"]["by_probe"]["bump"]["n"] == 0


def test_size_trends_recover_a_power_law():
    rng = np.random.default_rng(3)
    table = [{"N": n, "pressure": 2.0, "screening_length": 3.0 * (1 + 0.01 * rng.standard_normal()),
              "tangential_ratio": 0.5 * (n / 1000) ** -0.5 * (1 + 0.01 * rng.standard_normal())}
             for n in (1000, 2000, 4000, 8000) for _ in range(2)]
    trends = {t["quantity"]: t for t in size_trends(table)}
    assert trends["tangential_ratio"]["slope"] == pytest.approx(-0.5, abs=0.02)
    assert abs(trends["tangential_ratio"]["z_from"]["disorder only"]) < 3
    assert abs(trends["tangential_ratio"]["z_from"]["odd response"]) > 10
    assert trends["screening_length"]["slope"] == pytest.approx(0.0, abs=0.02)
    # a fit past the searched range (no error) is left out of the length, not of the tangential ratio
    table.append({"N": 500, "pressure": 2.0, "screening_length": 0.01, "tangential_ratio": 0.5 * 2**0.5,
                  "usable": False})
    trends = {t["quantity"]: t for t in size_trends(table)}
    assert trends["screening_length"]["n_unusable"] == 1 and trends["screening_length"]["slope"] == pytest.approx(
        0.0, abs=0.02)
    assert trends["tangential_ratio"]["n"] == 9


def test_bad_sizes_are_refused_before_any_run(tmp_path):
    with pytest.raises(ValueError, match=r"sizes: 10 must be in \[50, 60000\]"):
        config("quick", sizes=(10,))
    with pytest.raises(ValueError, match=r"size_pressures: 0\.3 must be among the pressures"):
        config("quick", size_pressures=(0.3,))
    with pytest.raises(ValueError, match=r"amplitudes: 0\.1 must be at least two values"):
        config("quick", amplitudes=(0.1,))
    out = tmp_path / "rm"
    result = run_cli("regime-map", "--out", str(out), "--sizes", "10,200")
    assert result.returncode == 2 and result.stderr.strip().splitlines() == [
        "oddgrowth: error: --sizes: 10 must be in [50, 60000] (disks per packing)"]
    assert not out.exists()


def test_probe_and_size_specs_follow_the_chosen_strength():
    cfg = config("quick", **CI_SIZES)
    s = growth_strength(Sphere(6.0 * 8.6, amplitude=0.01), 8.6)
    probes = [r.name for spec in probe_specs(cfg, {2.0: s}) for r in spec.runs()]
    assert probes[0] == "N200_P2_Rr6_A0.01_a0.5_s1"  # the scan's own run: resumed, not redone
    assert [n.split("_")[2] for n in probes[1:]] == ["gaussian", "gaussian", "inclusion"]
    sizes = [r.name for spec in size_specs(config("quick", **{**CI_SIZES, "sizes": (120, 200)}), {2.0: s})
             for r in spec.runs()]
    assert sizes == ["N120_P2_Rr6_A0.01_a0.5_s1", "N200_P2_Rr6_A0.01_a0.5_s1"]


def test_a_folder_of_other_runs_is_refused_unless_the_caller_extends_it(tmp_path):
    from oddgrowth.experiments.sweeps import SweepSpec
    from oddgrowth.experiments.sweeps.resume import spec_conflict

    earlier = SweepSpec(pressures=(2.0,), seeds=(1,), N=200)
    (tmp_path / "sweep.json").write_text(json.dumps({"specs": [earlier.to_dict()],
                                                     "runs": [{"name": r.name} for r in earlier.runs()]}))
    more_seeds = SweepSpec(pressures=(2.0,), seeds=(1, 2), N=200, amplitudes=(0.01,))  # neither subset nor superset
    assert "holds a finished sweep of another spec" in spec_conflict(str(tmp_path), [more_seeds])
    assert spec_conflict(str(tmp_path), [more_seeds], extend=True) == ""
    assert spec_conflict(str(tmp_path), [earlier]) == ""


# --- the map end to end at CI size --------------------------------------------------------------------------

def _cli_argv(out: str) -> list[str]:
    flags = {"linear_N": "--linear-N", "R_ratios": "--R-ratios"}
    argv = ["regime-map", "--out", out, "--json", "--quiet", "--workers", "2"]
    for k, v in CI_SIZES.items():
        argv += [flags.get(k, f"--{k.replace('_', '-')}"), ",".join(f"{x:g}" for x in v) if v else "none"]
    return argv


@pytest.fixture(scope="module")
def ci_map(tmp_path_factory):
    """The CI-sized map made by the command line (its --json document), then resumed by the library without
    figures (nothing simulated or fitted again): both documents, to compare."""
    out = str(tmp_path_factory.mktemp("regime") / "rm")
    cli = run_cli(*_cli_argv(out))
    assert cli.returncode == 0, cli.stderr
    library = regime_map(out, mode="quick", workers=2, figures=False, **CI_SIZES)
    return out, json.loads(cli.stdout), library


def test_the_map_writes_every_table_and_figure(ci_map):
    out, doc, library = ci_map
    assert library.ok, library.result.failed
    for name in ("linear.csv", "linear_ranges.csv", "probes.csv", "moduli.csv", "size.csv", "regime_map.json",
                 "regime_map.md", "linear.png", "parameters.png", "probes.png", "size.png"):
        assert os.path.getsize(os.path.join(out, name)) > 200, name
    assert doc["runs"]["total"] == 6 and not doc["runs"]["failed"] and doc["runs"]["simulated"] == 6
    assert {e["probe"] for e in doc["probes"]} == {"sphere", "gaussian W=2.17", "gaussian W=4.33",
                                                  "inclusion r_in=1.73"}
    assert [e["N"] for e in doc["size"]] == [200]  # the scan's own run at the linear strength, not redone


def test_the_map_tables_agree_with_the_run_files(ci_map):
    out, doc, _ = ci_map
    lin = {e["name"]: e for e in doc["linear"] if e["series"] == "amplitude"}
    smallest, small, paper = (lin[f"N200_P2_Rr6_{a}a0.5_s1"] for a in ("A0.001_", "A0.01_", ""))
    assert smallest["reference"] == smallest["name"] and smallest["profile_deviation"] == 0.0
    assert small["reference"] == paper["reference"] == smallest["name"]
    # independent: the strength from the field's formula, the deviation of every disk from the run files
    phi = Sphere(6.0 * paper["r_out"]).on_disk(paper["r_out"]).phi(np.linspace(0, paper["r_out"], 20001))
    assert paper["strength"] == pytest.approx(float(np.max(np.abs(phi - 1))), rel=1e-6)
    assert small["strength"] == pytest.approx(0.01 * paper["strength"], rel=1e-9)
    a, b = (np.load(os.path.join(out, "runs", n + ".npz")) for n in (smallest["name"], paper["name"]))
    da = (a["positions_after"] - a["positions_before"]) / smallest["strength"]
    db = (b["positions_after"] - b["positions_before"]) / paper["strength"]
    assert paper["disk_deviation"] == pytest.approx(np.linalg.norm(db - da) / np.linalg.norm(da), rel=1e-9)
    m, = doc["moduli"]
    assert 0 < m["nu"] < 1 and m["B"] > m["G"] > 0
    # the runs at the linear strength (here E = 0.01 collapses) have the calibrated odd-versus-even test, with 99
    # null replicates (p >= 1/100), recorded beside the run's fit; the others have none
    r, = doc["linear_ranges"]
    assert r["linear_strength"] == small["strength"] and r["models_calibrated"] is True
    with open(os.path.join(out, "fits", small["name"] + ".calibrated.json")) as fh:
        record = json.load(fh)
    assert record["document"]["n_null"] == 99 and small["calibrated_model"] == record["document"]["model"]
    assert 0.01 <= small["calibrated_odd_vs_even_p"] <= 1 and paper["calibrated_model"] == ""


def test_the_library_resumes_the_command_lines_folder_to_the_same_document(ci_map):
    _, doc, library = ci_map
    assert library.document["runs"]["simulated"] == 0 and library.document["runs"]["resumed"] == 6
    again = json.loads(strict_dumps(library.document))
    for key in ("linear", "linear_ranges", "probes", "probe_consistency", "moduli", "size", "size_trends"):
        assert json.dumps(doc[key], sort_keys=True) == json.dumps(again[key], sort_keys=True), key
