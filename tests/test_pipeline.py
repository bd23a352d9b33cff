"""From data to fit: scene resolution, warnings, serialisation."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.displacement import DisplacementData
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.analysis.fit.datasets import (
    MissingSceneError,
    check_fittable_override,
    fit_datasets,
    growth_of,
    profile_data,
    scene_of,
)
from oddgrowth.analysis.fit.fit_profiles import Sample, fit_samples
from oddgrowth.theory.growth import GaussianBump, Inclusion, Sphere


def test_scene_from_file_or_options_or_error():
    rng = np.random.default_rng(0)
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=500, rng=rng)
    assert scene_of(data)[:2] == (450.0, 75.0)
    assert scene_of(data, R=500.0)[0] == 500.0
    bare = DisplacementData("bare.csv", data.positions_before, data.positions_after)
    with pytest.raises(MissingSceneError, match=r"bare.csv: the file does not give R, r_out, center; pass R, r_out"):
        scene_of(bare)
    with pytest.raises(MissingSceneError) as info:
        scene_of(bare, R=400.0)
    assert info.value.missing == ["r_out", "center"] and "--" not in str(info.value)
    with pytest.raises(ValueError, match="must be > r_out/2"):
        scene_of(data, R=30.0)


def test_ensembles_across_scenes_keep_each_scene():
    """Each sample its own R, r_out, centre; shared nu recovered; no refusal for different scenes."""
    rng = np.random.default_rng(1)
    a = synthetic_particles(kappa=0.0, theta=0.0, nu=0.3, n=6000, rng=rng)
    b = synthetic_particles(kappa=0.0, theta=0.0, nu=0.3, n=6000, rng=rng, R=500.0, r_out=75.04, center=(2.0, 1.0),
                            source="other")
    fit = fit_datasets([a, b], bootstrap=0, null_replicates=0, refits=0)
    doc = fit.to_dict()
    assert [s["R"] for s in doc["samples"]] == [450.0, 500.0] and doc["samples"][1]["r_out"] == 75.04
    assert doc["samples"][1]["center"] == [2.0, 1.0]
    e = fit.joint.elastic
    assert e.params["nu"] == pytest.approx(0.3, abs=4 * e.stderr["nu"])


def test_samples_that_cannot_be_one_material_are_refused():
    """Grain size known for one sample but not another: no common unit for kappa."""
    r = np.linspace(5.0, 70.0, 10)
    ones = np.ones(10)
    with_grain = Sample(r, ones, ones, ones, ones, name="npz", R=450.0, r_out=75.0, grain_diameter=1.1)
    without = Sample(r, ones, ones, ones, ones, name="csv", R=450.0, r_out=75.0)
    with pytest.raises(ValueError, match="cannot be compared as one material: the grain size is known for npz but"):
        fit_samples([with_grain, without], null_replicates=0)


def test_radial_range_default_leaves_out_the_wall_layer():
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=3000, rng=np.random.default_rng(6))
    p = profile_data(data, r_out=75.0, center=(0.0, 0.0), bins=10, bootstrap=0)
    spacing = 75.0 * math.sqrt(math.pi / 3000)  # no radii in synthetic data: the mean grain spacing
    assert p.r_max == pytest.approx(75.0 - spacing) and p.profile.edges[-1, 1] == pytest.approx(p.r_max)
    q = profile_data(data, r_out=75.0, center=(0.0, 0.0), bins=10, bootstrap=0, r_min=20.0, r_max=60.0)
    assert q.profile.edges[0, 0] == 20.0 and q.profile.edges[-1, 1] == 60.0 and q.profile.r.min() >= 20.0
    with pytest.raises(ValueError, match=r"r_min=60.0 must be < r_max=20.0"):
        profile_data(data, r_out=75.0, center=(0.0, 0.0), r_min=60.0, r_max=20.0)
    with pytest.raises(ValueError, match=r"r_max=80.0 must be <= r_out=75.0"):
        profile_data(data, r_out=75.0, center=(0.0, 0.0), r_max=80.0)


def test_particles_outside_are_counted_and_result_serialises():
    rng = np.random.default_rng(2)
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=6000, rng=rng)
    fit = fit_datasets([data], r_out=70.0, bootstrap=50, null_replicates=5)
    doc = json.loads(json.dumps(fit.to_dict()))
    assert any("beyond r_out=70 dropped" in w for w in doc["warnings"])
    for key in ("model", "odd", "elastic", "n_particles", "n_bins", "warnings"):
        assert key in doc
    for name in ("elastic", "even", "odd"):  # the same fields in every model block
        for key in ("params", "stderr", "chi2", "chi2_dof", "aic", "bic", "converged", "warnings", "error_method"):
            assert key in doc[name], (name, key)
    for key in ("kappa", "theta", "kappa_r_out2", "screening_length"):
        assert key in doc["odd"]["params"] and key in doc["odd"]["stderr"]
    assert doc["model"] in ("elastic", "even", "odd") and 0 < doc["chirality"]["p_value"] <= 1
    assert set(doc["elastic"]["stderr"]) == {"nu"} and doc["odd"]["branches"][0]["chi2"] == doc["odd"]["chi2"]
    assert doc["n_particles"] < 6000 and doc["sigma_method"].startswith("sector bootstrap")


def test_bootstrap_errors_never_below_naive():
    data = synthetic_particles(kappa=0.026, theta=0.5, nu=0.35, n=4000, rng=np.random.default_rng(4))
    p = profile_data(data, r_out=75.0, center=(0.0, 0.0), bins=20, bootstrap=100)
    assert np.all(p.sigma_r >= p.profile.se_r) and np.all(p.sigma_theta >= p.profile.se_theta)
    with pytest.raises(ValueError, match="bootstrap=1 must be 0"):
        profile_data(data, r_out=75.0, center=(0.0, 0.0), bootstrap=1)


def test_naive_errors_are_flagged():
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=3000, rng=np.random.default_rng(5))
    fit = fit_datasets([data], bootstrap=0, null_replicates=0)
    assert any("errors are naive" in w for w in fit.warnings)


def _noise_only(rng, n=3000, scale=1e-3, r_out=75.0):
    """Positions uniform in the disk, displaced by pure isotropic noise (no growth response at all)."""
    radius = r_out * np.sqrt(rng.uniform(size=n))
    angle = rng.uniform(0, 2 * np.pi, size=n)
    before = np.column_stack([radius * np.cos(angle), radius * np.sin(angle)])
    return DisplacementData("noise.npz", before, before + rng.normal(scale=scale, size=before.shape),
                            center=(0.0, 0.0), r_out=r_out, R=450.0)


@pytest.mark.parametrize("scale", [1e-3, 7.5e7 / 1e9])
def test_pure_noise_is_flagged_as_no_signal(scale):
    """Five pure-noise realisations: at most one may pass the 3-sigma signal test (each does with probability
    0.0027 if the test is calibrated; two or more of five: 7e-5).  A single realisation cannot decide it: the
    noise of rng seed 3 at scale 0.075 is itself a 3-sigma fluctuation (p = 0.0025 or 0.0032 depending on the
    bootstrap draw)."""
    detected = 0
    for seed in range(5):
        fit = fit_datasets([_noise_only(np.random.default_rng(seed), scale=scale)], bins=12, bootstrap=20, seed=0,
                           null_replicates=0, refits=0)
        doc = fit.to_dict()
        detected += bool(doc["signal"]["detected"])
        if not doc["signal"]["detected"]:
            assert any(w.startswith("no signal:") for w in doc["warnings"]), doc["warnings"]
    assert detected <= 1


def test_a_growth_response_is_detected():
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=-0.1, n=3000, rng=np.random.default_rng(1))
    fit = fit_datasets([data], bins=12, bootstrap=20, seed=0, null_replicates=0, refits=0)
    assert fit.signal["detected"] is True and fit.signal["p_value"] < 1e-6
    assert not any(w.startswith("no signal:") for w in fit.warnings)


def test_readers_counted_losses_reach_the_fit_output():
    rng = np.random.default_rng(2)
    base = synthetic_particles(kappa=0.0, theta=0.0, nu=0.3, n=3000, rng=rng)
    lossy = DisplacementData("tracks.csv", base.positions_before, base.positions_after, center=base.center,
                             r_out=base.r_out, R=base.R, n_unmatched=1000,
                             warnings=("tracks.csv: 1000 unmatched particles left out",))
    doc = fit_datasets([lossy], bins=12, bootstrap=20, seed=0, null_replicates=0, refits=0).to_dict()
    assert "tracks.csv: 1000 unmatched particles left out" in doc["warnings"]
    assert doc["samples"][0]["n_unmatched"] == 1000


def test_displacements_comparable_to_r_out_are_flagged():
    data = _noise_only(np.random.default_rng(4), scale=20.0)
    doc = fit_datasets([data], bins=6, bootstrap=0, seed=0, null_replicates=0, refits=0).to_dict()
    assert any("displacements are not small" in w for w in doc["warnings"]), doc["warnings"]


def test_one_chiral_looking_packing_is_not_called_a_preferred_handedness():
    """A single sample with a tangential response gets the one-packing warning; two mirror-image
    samples (an ensemble) are tested by the sign-flip test instead and do not get it."""
    from oddgrowth.analysis.fit.datasets import ONE_PACKING_CHIRALITY

    data = synthetic_particles(kappa=0.002, theta=0.8, nu=0.3, n=3000, rng=np.random.default_rng(4))
    one = fit_datasets([data], bins=12, bootstrap=20, seed=0, null_replicates=0, refits=0)
    assert one.samples[0].tangential["handedness"] != 0 and ONE_PACKING_CHIRALITY in one.warnings
    flip = np.array([1.0, -1.0])
    mirror = DisplacementData("mirror", data.positions_before * flip, data.positions_after * flip,
                              center=data.center * flip, r_out=data.r_out, R=data.R)
    pair = fit_datasets([data, mirror], bins=12, bootstrap=20, seed=0, null_replicates=0, refits=0,
                        per_sample=False)
    assert ONE_PACKING_CHIRALITY not in pair.warnings and not pair.ensemble["chiral"]
    plain = synthetic_particles(kappa=0.0, theta=0.0, nu=-0.1, n=3000, rng=np.random.default_rng(1))
    achiral = fit_datasets([plain], bins=12, bootstrap=20, seed=0, null_replicates=0, refits=0)
    assert achiral.samples[0].tangential["handedness"] == 0 and not achiral.joint.chirality["chiral"]
    assert ONE_PACKING_CHIRALITY not in achiral.warnings


def test_one_packing_warning_quotes_the_quick_reproduction_it_cites():
    # the warning's evidence (k of n packings with a significant handedness) must match the committed sweep
    import csv
    from pathlib import Path

    from oddgrowth.analysis.fit.datasets import ONE_PACKING_CHIRALITY

    sweep = Path(__file__).resolve().parents[1] / "docs" / "reproduce_quick" / "sweep.csv"
    with sweep.open() as fh:
        rows = [r for r in csv.DictReader(fh) if r["status"] == "ok"]
    hands = [int(r["handedness"]) for r in rows]
    sizes = {r["N"] for r in rows}
    assert len(sizes) == 1
    quoted = (f"{sum(h != 0 for h in hands)} of {len(rows)} N = {sizes.pop()} packings of the quick "
              f"reproduction had a significant handedness, {hands.count(1)} positive and {hands.count(-1)} negative")
    assert quoted in ONE_PACKING_CHIRALITY, quoted


def _turned(data, degrees, shift=(0.0, 0.0), source="copy.npz"):
    """``data`` rotated about its centre by ``degrees`` and translated by ``shift`` (centre included)."""
    a = math.radians(degrees)
    turn = np.array([[math.cos(a), -math.sin(a)], [math.sin(a), math.cos(a)]])
    c, shift = data.center, np.asarray(shift)
    return DisplacementData(source, (data.positions_before - c) @ turn.T + c + shift,
                            (data.positions_after - c) @ turn.T + c + shift, center=c + shift, r_out=data.r_out,
                            R=data.R, meta=dict(data.meta))


def _md():
    from pathlib import Path

    from oddgrowth.analysis.data.readers import read_displacements

    return read_displacements(str(Path(__file__).resolve().parent / "data" / "fits" / "md_P2_R6_s1.npz"))


def _copies():
    """Copies of one packing that a fit must not count as independent packings (name -> dataset)."""
    data = _md()
    order = np.random.default_rng(0).permutation(data.n)
    digits = 8  # as a text export with 8 significant digits

    def rounded(x):
        return np.array([[float(f"{v:.{digits - 1}e}") for v in row] for row in x])

    return data, {
        "the same object": data,
        "renamed": DisplacementData("renamed.npz", data.positions_before, data.positions_after, center=data.center,
                                    r_out=data.r_out, R=data.R),
        "rows reordered": DisplacementData("reordered.csv", data.positions_before[order], data.positions_after[order],
                                           center=data.center, r_out=data.r_out, R=data.R),
        "rotated": _turned(data, 37.0),
        "translated": _turned(data, 0.0, shift=(100.0, -3.5)),
        "written with 8 digits": DisplacementData("text.csv", rounded(data.positions_before),
                                                  rounded(data.positions_after), center=data.center,
                                                  r_out=data.r_out, R=data.R),
    }


@pytest.mark.parametrize("how", ["the same object", "renamed", "rows reordered", "rotated", "translated",
                                 "written with 8 digits"])
def test_the_same_packing_twice_is_refused(how):
    """One packing twice, under any name or frame, is not two independent samples: refused, naming both."""
    data, copies = _copies()
    with pytest.raises(ValueError, match=r"the same packing as .*md_P2_R6_s1.npz .*give each once") as info:
        fit_datasets([data, copies[how]], bootstrap=0, null_replicates=0, refits=0)
    assert "\n" not in str(info.value) and str(info.value).startswith(copies[how].source)


def test_mirror_images_and_other_growths_are_not_the_same_packing():
    """A mirror image is another packing (d_theta and the positions' chirality phase flip), even when its
    displacements have no tangential part at all; so is the same jammed packing grown by another field."""

    from oddgrowth.analysis.fit.datasets import packing_fingerprint

    data = _md()
    print_of = lambda d: packing_fingerprint(d, r_out=d.r_out, center=d.center)  # noqa: E731
    assert not print_of(data.mirrored()).same_packing(print_of(data))
    rel = data.positions_before - data.center
    radial = DisplacementData("radial.npz", data.positions_before, data.positions_before + 1e-3 * rel,
                              center=data.center, r_out=data.r_out, R=data.R)  # d_theta = 0 exactly
    flipped = print_of(radial.mirrored())
    # the sorted radii and displacement components cannot tell these two apart: the positions' phase does
    assert np.max(np.abs(flipped.sorted_columns - print_of(radial).sorted_columns)) < 1e-12
    assert not flipped.same_packing(print_of(radial))
    regrown = DisplacementData("regrown.npz", data.positions_before,
                               data.positions_before + 1.01 * (data.positions_after - data.positions_before),
                               center=data.center, r_out=data.r_out, R=data.R)
    assert not print_of(regrown).same_packing(print_of(data))
    fit = fit_datasets([data, data.mirrored()], bootstrap=0, null_replicates=0, refits=0, per_sample=False)
    assert fit.to_dict()["n_samples"] == 2


# --- growth fields (issue 28) --------------------------------------------------------------------------------

def _with_field(field, n=3000, seed=7):
    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.1, n=n, rng=np.random.default_rng(seed))
    return DisplacementData("run.npz", data.positions_before, data.positions_after, center=data.center,
                            r_out=data.r_out, growth=field)


def test_growth_of_overrides_the_file_field_as_R_does():
    sphere = _with_field(Sphere(450.0))
    assert growth_of(sphere) == Sphere(450.0)
    assert growth_of(sphere, R=500.0) == Sphere(500.0)
    assert growth_of(sphere, growth={"amplitude": 0.5}) == Sphere(450.0, amplitude=0.5)
    assert growth_of(sphere, growth={"name": "inclusion", "r_in": 3.0, "delta": 0.03}) == Inclusion(3.0, 0.03)
    gauss = _with_field(GaussianBump(0.01, 20.0))
    assert growth_of(gauss, growth={"width": 10.0}) == GaussianBump(0.01, 10.0)  # the file's amplitude kept
    assert growth_of(gauss, growth={"name": "gaussian", "width": 10.0}) == GaussianBump(0.01, 10.0)
    assert growth_of(gauss, growth=Inclusion(3.0, 0.03, r_out=75.0)) == Inclusion(3.0, 0.03)  # without its disk
    with pytest.raises(MissingSceneError, match=r"run.npz: the file does not give amplitude") as info:
        growth_of(sphere, growth={"name": "gaussian", "width": 10.0})
    assert info.value.missing == ["amplitude"]
    with pytest.raises(ValueError, match=r"^R=500.0: the gaussian field has no parameter R \(its parameters: "
                                         r"amplitude, width\)"):
        growth_of(gauss, R=500.0)
    with pytest.raises(ValueError, match=r"^width=3.0: the sphere field has no parameter width"):
        growth_of(sphere, growth={"width": 3.0})
    with pytest.raises(ValueError, match=r"^growth='bump' is not one of"):
        growth_of(sphere, growth={"name": "bump"})
    bare = DisplacementData("bare.csv", np.zeros((1, 2)), np.zeros((1, 2)))
    assert growth_of(bare) is None and growth_of(bare, R=450.0) == Sphere(450.0)  # no field: the paper's sphere


@pytest.mark.parametrize("field", [GaussianBump(0.01, 20.0), Sphere(450.0, amplitude=0.25)])
def test_fit_fits_every_field_with_a_body_force(field):
    """Issue 28: a scaled sphere and a Gaussian bump were refused ("not available yet"); each is fitted with its own
    field, which the result records."""
    fit = fit_datasets([_with_field(field)], bootstrap=0, null_replicates=0, refits=0)
    assert fit.joint.scene["growth"] == [field.to_dict()] and fit.samples[0].growth == field
    assert fit.joint.odd.converged and fit.joint.model in ("elastic", "even", "odd")


def test_fit_of_an_inclusion_file_fits_its_amplitude():
    """Issue 28: the inclusion was refused ("fitting the inclusion field: not available yet"); now fitted with delta
    a free amplitude (the elastic model has no nu), the profile starting at r_in."""
    fit = fit_datasets([_with_field(Inclusion(7.5, 0.075))], bootstrap=0, null_replicates=0, refits=0)
    j = fit.joint
    assert j.scene["growth"] == [Inclusion(7.5, 0.075).to_dict()] and "nu" not in j.elastic.params
    assert {"delta", "delta_imposed", "delta_ratio"} <= set(j.odd.params) and j.odd.params["delta_imposed"] == 0.075
    assert fit.samples[0].r_min == 7.5 and j.model in ("elastic", "even", "odd")
    assert "delta" in fit.to_dict()["odd"]["params"]


def test_fit_of_the_paper_sphere_given_as_a_field_is_the_fit_by_R():
    data = _with_field(Sphere(450.0))
    by_field = fit_datasets([data], bootstrap=0, null_replicates=0, refits=0, growth=Sphere(450.0)).to_dict()
    by_R = fit_datasets([data], bootstrap=0, null_replicates=0, refits=0, R=450.0).to_dict()
    assert json.dumps(by_field, sort_keys=True) == json.dumps(by_R, sort_keys=True)


@pytest.mark.parametrize("override, match", [
    ({"name": "sphere", "width": 3.0}, r"^width=3.0: the sphere field has no parameter width$"),
    ({"name": "bump"}, r"^growth='bump' is not one of"),
])
def test_an_unfittable_override_is_refused_before_any_file(override, match):
    with pytest.raises(ValueError, match=match):
        check_fittable_override(override)
    for fine in ({"name": "sphere", "amplitude": 0.5}, {"name": "gaussian", "width": 3.0}, {"amplitude": 0.5}, None,
                 {"name": "inclusion"}):
        check_fittable_override(fine)


def test_an_inclusion_profile_starts_at_its_edge():
    """The inclusion's own disks are not data of the annulus: the default r_min is r_in; a given r_min wins."""
    data = _with_field(Inclusion(7.5, 0.075))
    p = profile_data(data, r_out=75.0, center=(0.0, 0.0), bins=8, bootstrap=0, growth=growth_of(data))
    assert p.r_min == 7.5 and p.profile.edges[0, 0] == 7.5 and p.to_dict()["growth"]["name"] == "inclusion"
    q = profile_data(data, r_out=75.0, center=(0.0, 0.0), bins=8, bootstrap=0, growth=growth_of(data), r_min=0.0)
    assert q.r_min == 0.0
    g = profile_data(_with_field(GaussianBump(0.01, 20.0)), r_out=75.0, center=(0.0, 0.0), bins=8, bootstrap=0,
                     growth=GaussianBump(0.01, 20.0))
    assert g.r_min == 0.0


# --- issue 32: bins from the data, one rule for the verdict -------------------------------------------------

SMALL = Path(__file__).resolve().parent / "data" / "fits" / "md_N500_P2_R6_s1.npz"


def _small():
    from oddgrowth.analysis.data.readers import read_displacements

    return read_displacements(str(SMALL))


def test_a_fit_of_an_n500_packing_uses_all_its_grains_by_default():
    """Issue 32: 50 equal-width bins with < 10 grains dropped left 293 of this packing's 422 grains in the fitted
    range in the fit (28 of 50 bins dropped, no data at r < 5.5 of r_out = 13.6); by default every one is used."""
    data = _small()
    fit = fit_datasets([data], bootstrap=20, null_replicates=0, refits=0)
    s = fit.samples[0]
    rel = data.positions_before - s.center
    r = np.hypot(rel[:, 0], rel[:, 1])
    in_range = int(np.count_nonzero((r >= s.r_min) & (r <= s.r_max)))
    assert int(np.sum(s.profile.count)) == in_range > 400
    assert s.profile.edges[0, 0] == 0.0 and not any("dropped" in w for w in fit.warnings)
    doc = fit.to_dict()
    assert doc["dropped_fraction"] == 0.0 and doc["samples"][0]["n_used"] == in_range
    old = fit_datasets([data], bootstrap=20, null_replicates=0, refits=0, sparse="drop")
    assert old.to_dict()["dropped_fraction"] > 0.25 and any("28 bins with fewer than 10" in w for w in old.warnings)


def test_a_flagged_odd_optimum_is_neither_preferred_nor_chiral(monkeypatch):
    """Issue 32: "preferred model: odd" and "chiral: True" beside "next to a resonance: errors unreliable".  This
    packing's odd optimum (theta = -8e-5 +- 1e-4) sits next to a resonance; its calibrated test gave p = 0.01 with
    99 null replicates (stubbed here at that value, so that the test runs in seconds)."""
    import oddgrowth.analysis.fit.fit_profiles as fitting

    def calibrated(*args, **kwargs):
        return {"statistic": 53.4, "p_value": 0.01, "n_null": 99, "chiral": True, "test": "stub: calibrated, p = 0.01"}

    monkeypatch.setattr(fitting, "chirality_test", calibrated)
    fit = fit_datasets([_small()], bootstrap=20, null_replicates=99, refits=0)
    j = fit.joint
    assert j.model != "odd" and not j.chirality["chiral"] and j.chirality["likelihood_ratio_chiral"]
    assert "resonance" in j.odd.flags and abs(j.odd.params["theta"]) < 1e-3
    assert j.chirality["min_possible_p"] == 0.01
    assert any(w.startswith("chirality not claimed although the likelihood ratio gives p = 0.01") for w in j.warnings)
    assert j.to_dict()["odd"]["flags"] == j.odd.flags


def test_an_uncalibrated_chirality_test_claims_nothing():
    """Issue 32: chiral follows the calibrated test only; with no null replicates the chi2(1) p is reported (here
    tiny, for a strongly odd synthetic response) but neither chirality nor the odd model is claimed."""
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, rng=np.random.default_rng(0))
    j = fit_datasets([data], bootstrap=0, null_replicates=0, refits=0).joint
    assert j.chirality["p_value"] < 1e-6 and j.chirality["likelihood_ratio_chiral"]
    assert not j.chirality["chiral"] and not j.chirality["calibrated"] and j.model != "odd"
    assert j.chirality["min_possible_p"] is None


def test_an_optimum_at_or_beyond_the_searched_range_reports_nan_errors():
    """Issue 32: an out-of-range optimum reports NaN errors, never a number.  With the old bins this packing's odd
    optimum lies beyond kappa r_out^2 = 2000 and its even one at the end of the range."""
    fit = fit_datasets([_small()], bootstrap=20, null_replicates=0, refits=0, sparse="drop")
    flagged = [m for m in (fit.joint.even, fit.joint.odd) if {"beyond_range", "range_end"} & set(m.flags)]
    assert flagged
    for m in flagged:
        assert all(math.isnan(v) for v in m.stderr.values()), m.stderr
        assert m.model != fit.joint.model and "errors not available (NaN)" in " ".join(m.warnings)


def test_per_sample_fits_of_an_ensemble_are_the_single_fits():
    """Issue 32: samples[i].fit.model was "odd" by an uncalibrated test while the single fit of that file said
    otherwise, and a flag of the single fit was missing from the pair's warnings.  Each sample's fit is now its
    single fit with the same options: the same model and parameters, and its warnings raised in the pair's."""

    data = _small()
    kw = dict(bootstrap=20, null_replicates=20, refits=0, null_search=(1, 30))
    pair = fit_datasets([data, data.mirrored()], **kw)
    for k, d in enumerate((data, data.mirrored())):
        alone = fit_datasets([d], **kw).joint
        info = pair.per_sample[k]
        assert info["model"] == alone.model and info["odd"]["flags"] == alone.odd.flags
        assert info["odd"]["params"]["kappa_e"] == pytest.approx(alone.odd.params["kappa_e"], rel=1e-9)
        assert info["chirality"]["p_value"] == alone.chirality["p_value"]
        for w in alone.warnings:
            assert f"sample {d.source} alone: {w}" in pair.warnings
