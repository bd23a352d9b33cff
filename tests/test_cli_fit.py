"""``oddgrowth fit`` and ``oddgrowth profile`` end to end: formats, outputs, errors."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.synthetic import synthetic_particles

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "data" / "readers"))
from make_examples import lammps_dump_text, wide_csv_text  # noqa: E402


def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "oddgrowth", *args], capture_output=True, text=True, cwd=HERE,
                          timeout=300)


@pytest.fixture(scope="module")
def odd_npz(tmp_path_factory):
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, rng=np.random.default_rng(0))
    path = tmp_path_factory.mktemp("fit") / "odd.npz"
    np.savez(path, positions_before=data.positions_before, positions_after=data.positions_after,
             center=data.center, r_out=data.r_out, R=data.R)
    return path, data


def test_fit_npz_json_and_plot(odd_npz, tmp_path):
    path, _ = odd_npz
    png = tmp_path / "fit.png"
    out = run_cli("fit", str(path), "--json", "--plot", str(png), "--bootstrap", "50", "--null-replicates", "20")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["model"] == "odd" and doc["chirality"]["p_value"] == 1 / 21 and doc["chirality"]["n_null"] == 20
    o = doc["odd"]
    assert abs(o["kappa"] - 0.026) < 4 * o["stderr"]["kappa"] and abs(o["nu"] - 0.35) < 4 * o["stderr"]["nu"]
    assert {"kappa", "theta", "nu"} <= set(o["stderr"]) and o["converged"] is True
    assert doc["n_particles"] == 15000 and doc["n_bins"] == 50 and isinstance(doc["warnings"], list)
    assert doc["samples"][0]["tangential"]["handedness"] == 1 and {"elastic", "even"} <= set(doc)
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.png"]


def test_fit_drops_the_rattlers_when_asked(odd_npz, capsys):
    """--rattlers drop leaves out the disks with fewer than 3 load-bearing contacts before growth (the committed
    MD packing: 33 of 2000) and says so; a file without radii (the synthetic one) is refused, exit 2."""
    from oddgrowth.cli import main

    md = str(HERE / "data" / "fits" / "md_P2_R6_s1.npz")
    assert main(["fit", md, "--rattlers", "drop", "--json", "--null-replicates", "0", "--bootstrap", "20"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["n_particles"] == 1967
    assert any("33 rattlers (disks with fewer than 3 load-bearing contacts before growth) left out" in w
               for w in doc["warnings"])
    assert main(["fit", str(odd_npz[0]), "--rattlers", "drop", "--null-replicates", "0"]) == 2
    bad = capsys.readouterr()
    assert bad.out == "" and "needs the grains' radii" in bad.err and bad.err.strip().count("\n") == 0


def test_fit_warns_when_the_packing_unjammed_on_growth(tmp_path, capsys):
    """A packing that lost its contacts on growth (damped dynamics at P = 0.005 does this to some: docs/paper_protocol)
    is flagged from the data alone: here the committed MD packing (which stores the radii before growth only) given
    radii after growth 10 % smaller than before (no contact left); with the radii before growth as those after it
    (P = 2 grows radii by under 1 %, the overlaps are about 2 %) the packing keeps its contacts and is not."""
    from oddgrowth.cli import main

    with np.load(HERE / "data" / "fits" / "md_P2_R6_s1.npz", allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    kept, shrunk = tmp_path / "kept.npz", tmp_path / "shrunk.npz"
    np.savez(kept, **arrays, radii_after=arrays["radii_before"])
    np.savez(shrunk, **arrays, radii_after=0.9 * arrays["radii_before"])
    flagged = []
    for path in (kept, shrunk):
        assert main(["fit", str(path), "--json", "--null-replicates", "0", "--bootstrap", "20"]) == 0
        doc = json.loads(capsys.readouterr().out)
        flagged.append([w for w in doc["warnings"] if "unjammed on growth" in w])
    assert flagged[0] == []
    assert len(flagged[1]) == 1 and flagged[1][0].startswith(f"{shrunk}: 100% of the grains are held by fewer than 3")


def test_fit_table_output(odd_npz):
    out = run_cli("fit", str(odd_npz[0]), "--bootstrap", "0", "--null-replicates", "0")
    assert out.returncode == 0, out.stderr
    assert "warning: errors are naive" in out.stdout and "handedness +1" in out.stdout
    # issue 32: an uncalibrated test claims nothing (its p, tiny here, is shown)
    assert "uncalibrated: claims nothing" in out.stdout and "chiral: False" in out.stdout
    assert "preferred model: odd" not in out.stdout


def test_fit_lammps_pair_and_wide_csv_need_the_scene(odd_npz, tmp_path):
    _, data = odd_npz
    ids = np.arange(1, data.n + 1)
    box = [[-80.0, 80.0], [-80.0, 80.0], [-0.5, 0.5]]
    before, after = tmp_path / "before.dump", tmp_path / "after.dump"
    before.write_text(lammps_dump_text([(0, ids, data.positions_before, box)]))
    after.write_text(lammps_dump_text([(100, ids[::-1], data.positions_after[::-1], box)]))
    out = run_cli("fit", str(before), "--after", str(after), "--R", "450", "--r-out", "75", "--json",
                  "--bootstrap", "0", "--null-replicates", "0")
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["chirality"]["likelihood_ratio_chiral"]  # centre from the box: (0, 0)
    csv = tmp_path / "wide.csv"
    csv.write_text(wide_csv_text(data.positions_before, data.positions_after, ids))
    out = run_cli("fit", str(csv), "--R", "450", "--r-out", "75")
    assert out.returncode == 2 and "does not give center; pass --center X,Y" in out.stderr
    out = run_cli("fit", str(csv), "--R", "450", "--r-out", "75", "--center", "0,0", "--json", "--bootstrap", "0",
                  "--null-replicates", "0")
    assert out.returncode == 0 and json.loads(out.stdout)["chirality"]["likelihood_ratio_chiral"]


def test_bin_width(odd_npz):
    doc = json.loads(run_cli("profile", str(odd_npz[0]), "--bin-width", "10", "--json", "--bootstrap", "0").stdout)
    sample = doc["samples"][0]
    edges = sample["edges"]
    assert sample["r_max"] == pytest.approx(75.0 - 75.0 * math.sqrt(math.pi / 15000))  # the wall layer is left out
    assert edges[0] == [0.0, 10.0] and edges[-1] == [70.0, sample["r_max"]] and len(edges) == 8
    doc = json.loads(run_cli("profile", str(odd_npz[0]), "--bin-width", "10", "--r-min", "5", "--r-max", "75",
                             "--json", "--bootstrap", "0").stdout)
    assert doc["samples"][0]["edges"][0] == [5.0, 15.0] and doc["samples"][0]["edges"][-1] == [65.0, 75.0]


def test_profile_csv_and_json(odd_npz, tmp_path):
    target = tmp_path / "profile.csv"
    out = run_cli("profile", str(odd_npz[0]), "--bins", "20", "--csv", str(target))
    assert out.returncode == 0, out.stderr
    rows = target.read_text().splitlines()
    assert rows[0].startswith("sample,r_lo,r_hi,r_mean,count,d_r,se_r,sigma_r") and len(rows) == 21
    doc = json.loads(run_cli("profile", str(odd_npz[0]), "--bins", "10", "--json", "--bootstrap", "0").stdout)
    assert len(doc["samples"][0]["d_r"]) == 10 and doc["samples"][0]["sigma_method"].startswith("naive")


def test_ensemble_fit(tmp_path):
    paths = []
    for i, sign in enumerate((1, 1, 1)):
        d = synthetic_particles(kappa=0.026, theta=sign * math.pi / 6, nu=0.35, rng=np.random.default_rng(20 + i))
        p = tmp_path / f"s{i}.npz"
        np.savez(p, positions_before=d.positions_before, positions_after=d.positions_after, center=d.center,
                 r_out=d.r_out, R=d.R)
        paths.append(str(p))
    doc = json.loads(run_cli("fit", *paths, "--json", "--bootstrap", "0", "--null-replicates", "0").stdout)
    assert doc["n_samples"] == 3 and doc["ensemble"]["n_plus"] == 3
    assert [s["tangential"]["handedness"] for s in doc["samples"]] == [1, 1, 1]
    # three packings cannot establish a handedness: the exact sign-flip test's smallest p is 2/8
    assert doc["ensemble"]["p_value"] == 0.25 and not doc["ensemble"]["chiral"] and doc["model"] != "odd"
    # chirality by magnitude (issue 30): each packing's coherent response, and their combination, beside it
    assert all(s["tangential_magnitude"]["significant"] for s in doc["samples"])
    assert doc["ensemble"]["tangential_magnitude"]["significant"]
    text = run_cli("fit", *paths, "--bootstrap", "0", "--null-replicates", "0", "--refits", "0").stdout
    assert text.count("tangential magnitude T = ") == 3 and "false-positive rate 5%" in text
    assert "ensemble: tangential magnitude X = " in text
    assert "beyond the sector null: True" in text and "liberal on real packings" in text


@pytest.mark.parametrize("args, message", [
    (["missing.npz"], "missing.npz"),
    (["{npz}", "--after", "a.dump", "--after", "b.dump"], "--after given 2 time(s) for 1 INPUT(s)"),
    (["{npz}", "--bins", "0"], "--bins=0 must be an integer in [1, 10000]"),
    (["{npz}", "--bins", "1e9"], "--bins='1e9' must be an integer in [1, 10000]"),
    (["{npz}", "--bootstrap", "1000000000"], "--bootstrap=1000000000 must be an integer in [0, 10000]"),
    (["{npz}", "--bin-width", "1e-12"], "at most 10000 bins"),
    (["{npz}", "--seed", "-1"], "--seed=-1 must be an integer in [0, "),
    (["{npz}", "--bins", "3"], "odd.npz: 3 bins; need at least 4"),
    (["{npz}", "--bins", "10", "--bin-width", "2"], "not allowed with argument"),
    (["{npz}", "--bin-width", "-1"], "--bin-width='-1' must be > 0"),
    (["{npz}", "--bootstrap", "1"], "--bootstrap=1 must be 0"),
    (["{npz}", "--center", "1"], "--center='1' must be two numbers X,Y"),
    (["{npz}", "--R", "-3"], "--R='-3' must be > 0"),
    (["{npz}", "--R", "nan"], "--R='nan' is not finite"),
    (["{npz}", "--R", "30"], "must be > r_out/2"),
    (["{npz}", "--r-out", "0.5"], "bin(s) with >= 10 particles"),
    (["{npz}", "--r-min", "50", "--r-max", "40"], "--r-min=50 must be < --r-max=40"),
    (["{npz}", "--r-min", "80"], "--r-min=80.0 must be < --r-max="),
    (["{npz}", "--r-max", "90"], "--r-max=90.0 must be <= r_out=75.0"),
    (["{npz}", "--r-min", "73", "--bins", "3"], "odd.npz: 3 bins; need at least 4"),
    (["{npz}", "--r-min", "73.9", "--bins", "40"],  # ~6 grains in range: even merged, no bin holds 10
     "bin(s) with >= 10 particles (15000 particles inside r_out=75.0); need at least 2 in [--r-min=73.9"),
    (["{npz}", "--null-replicates", "-1"], "--null-replicates=-1 must be an integer in [0, 10000]"),
    (["{npz}", "--refits", "1e9"], "--refits='1e9' must be an integer in [0, 10000]"),
    # a traceback before (ZeroDivisionError: the model underflowed to 0), and an array of 51 zeros in the message
    (["{npz}", "--R", "1e100"], "odd.npz: R=1e+100 must be at most 1e+08 r_out = 7.5e+09: the growth displacement"),
    (["{npz}", "--r-max", "1e-300"], "odd.npz: [--r-min=0, --r-max=0] is too narrow for 50 bins"),
])
def test_fit_bad_input(odd_npz, tmp_path, args, message, capsys):
    from oddgrowth.cli import main

    args = [a.replace("{npz}", str(odd_npz[0])) for a in args]
    png = tmp_path / "never.png"
    status = main(["fit", *args, "--plot", str(png)])  # in-process: the same main() the command runs
    out = capsys.readouterr()
    assert status == 2, out.out
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in out.err and message in lines[0]
    assert not png.exists() and list(tmp_path.iterdir()) == []


def test_simulate_then_fit_end_to_end(tmp_path):
    """Our MD's output feeds the fitter with no options: R, r_out and the centre come from the file."""
    run = tmp_path / "run.npz"
    out = run_cli("simulate", "--N", "300", "--pressure", "0.05", "--R-ratio", "6", "--seed", "2", "--out", str(run),
                  "--quiet")
    assert out.returncode == 0, out.stderr
    out = run_cli("fit", str(run), "--bins", "8", "--json", "--null-replicates", "5")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    saved = np.load(run)
    assert doc["model"] in ("odd", "even", "elastic") and doc["n_particles"] == 300
    assert doc["samples"][0]["grain_diameter"] == pytest.approx(2 * float(saved["radii_before"].mean()))
    assert "screening_length_grains" in doc["odd"]["params"]
    assert doc["R"] == float(saved["R"]) and doc["r_out"] == float(saved["r_out"])
    assert 4 <= doc["n_bins"] <= 8 and doc["elastic"]["converged"] is True  # sparse central bins drop


def test_fit_scene_model_flags(odd_npz):
    """``--wall`` / ``--source`` choose the scene model; the output names it; a bad choice is one line, exit 2."""
    path, _ = odd_npz
    out = run_cli("fit", str(path), "--json", "--bins", "20", "--bootstrap", "0", "--null-replicates", "0",
                  "--wall", "sliding")
    assert out.returncode == 0, out.stderr
    doc = json.loads(out.stdout)
    assert doc["scene_model"]["wall"] == "sliding" and doc["scene_model"]["source"] == "leading"
    assert "local fits" in doc["scene_model"]["search"]
    plain = run_cli("fit", str(path), "--bins", "20", "--bootstrap", "0", "--null-replicates", "0")
    assert "# scene model: clamped wall, leading growth source" in plain.stdout
    bad = run_cli("fit", str(path), "--source", "approximate")
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1 and "--source" in bad.stderr


# --------------------------------------------------------------------------------------------------
# outputs never replace an input; one packing is never two samples

FITS = HERE / "data" / "fits"


def _main(capsys, *args):
    """``oddgrowth ARGS`` in-process: (status, stdout, the stderr lines)."""
    from oddgrowth.cli import main

    status = main([str(a) for a in args])
    out = capsys.readouterr()
    return status, out.out, out.err.strip().splitlines()


def _alias(tmp_path, original, how, name):
    """A path that names ``original``: itself, another spelling of it, a hard link or a symbolic link."""
    if how == "same path":
        return original
    if how == "other spelling":
        return tmp_path / "." / original.name
    alias = tmp_path / name
    (os.link if how == "hard link" else os.symlink)(original, alias)
    return alias


@pytest.mark.parametrize("how", ["same path", "other spelling", "hard link", "symbolic link"])
def test_profile_csv_never_replaces_its_input(odd_npz, tmp_path, capsys, how):
    """``profile w.csv --csv w.csv`` used to replace the data by its profile (exit 0)."""
    _, data = odd_npz
    wide = tmp_path / "w.csv"
    wide.write_text(wide_csv_text(data.positions_before, data.positions_after, np.arange(data.n)))
    before = wide.read_bytes()
    target = _alias(tmp_path, wide, how, "profile.csv")
    listing = sorted(p.name for p in tmp_path.iterdir())
    status, out, err = _main(capsys, "profile", wide, "--center", "0,0", "--r-out", "75", "--bootstrap", "0",
                             "--csv", target)
    assert status == 2 and len(err) == 1 and err[0].startswith("oddgrowth: error: --csv=") and out == ""
    assert f"is the INPUT {str(wide)!r}; it would be overwritten" in err[0]
    assert wide.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == listing


def test_profile_csv_never_replaces_the_after_dump_or_a_linked_input(odd_npz, tmp_path, capsys):
    """Every file read is protected: the --after dump, and the file an input symlink points to."""
    _, data = odd_npz
    ids = np.arange(1, data.n + 1)
    box = [[-80.0, 80.0], [-80.0, 80.0], [-0.5, 0.5]]
    dumps = {}
    for label, xy in (("before", data.positions_before), ("after", data.positions_after)):
        dumps[label] = tmp_path / f"{label}.dump"
        dumps[label].write_text(lammps_dump_text([(0, ids, xy, box)]))
    saved = {label: path.read_bytes() for label, path in dumps.items()}
    status, _, err = _main(capsys, "profile", dumps["before"], "--after", dumps["after"], "--r-out", "75",
                           "--bootstrap", "0", "--csv", dumps["after"])
    assert status == 2 and len(err) == 1 and f"--csv={str(dumps['after'])!r}: is the --after" in err[0]
    link = tmp_path / "link.dump"
    link.symlink_to(dumps["before"])
    status, _, err = _main(capsys, "profile", link, "--after", dumps["after"], "--r-out", "75", "--bootstrap", "0",
                           "--csv", dumps["before"])
    assert status == 2 and len(err) == 1 and "is the INPUT" in err[0]
    assert {label: path.read_bytes() for label, path in dumps.items()} == saved


@pytest.mark.parametrize("how", ["hard link", "symbolic link"])
def test_fit_plot_never_replaces_an_input(tmp_path, capsys, how):
    """``--plot`` is checked against every INPUT (here the second of two), before any work."""
    first, second = tmp_path / "a.npz", tmp_path / "b.npz"
    for k, path in enumerate((first, second)):
        d = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=3000, rng=np.random.default_rng(40 + k))
        np.savez(path, positions_before=d.positions_before, positions_after=d.positions_after, center=d.center,
                 r_out=d.r_out, R=d.R)
    saved = second.read_bytes()
    target = _alias(tmp_path, second, how, "fit.png")
    status, out, err = _main(capsys, "fit", first, second, "--bootstrap", "0", "--null-replicates", "0",
                             "--refits", "0", "--plot", target)
    assert status == 2 and len(err) == 1 and out == ""
    assert f"--plot={str(target)!r}: is the INPUT 2 {str(second)!r}; it would be overwritten" in err[0]
    assert second.read_bytes() == saved and (os.path.islink(target) or target.read_bytes() == saved)


@pytest.mark.parametrize("flag", ["--csv", "--plot"])
def test_an_empty_output_name_is_refused(odd_npz, capsys, flag):
    """``--csv ''`` printed the rows to stdout and ``--plot ''`` drew nothing, both with exit 0."""
    verb = "profile" if flag == "--csv" else "fit"
    status, out, err = _main(capsys, verb, odd_npz[0], "--bootstrap", "0", flag, "")
    assert status == 2 and err == [f"oddgrowth: error: {flag}: the path is empty"] and out == ""


@pytest.mark.parametrize("copies", ["one name six times", "six names"])
def test_one_packing_is_not_an_ensemble(tmp_path, capsys, copies):
    """``fit a.npz`` x 6 (or six renamed copies) was an ensemble of six "independent" packings: chiral, p = 0.031."""
    source = FITS / "md_P2_R6_s1.npz"
    if copies == "six names":
        paths = []
        for k in range(6):
            paths.append(tmp_path / f"seed{k + 1}.npz")
            shutil.copyfile(source, paths[-1])
    else:
        paths = [source] * 6
    status, out, err = _main(capsys, "fit", *paths, "--json", "--bootstrap", "20", "--null-replicates", "0",
                             "--refits", "0")
    assert status == 2 and len(err) == 1 and out == ""
    assert f"{paths[1]}: the same packing as {paths[0]}" in err[0] and "give each once" in err[0]


@pytest.mark.parametrize("verb", ["fit", "profile"])
def test_a_fifo_input_is_refused_not_waited_on(tmp_path, capsys, verb):
    """``fit some.fifo`` blocked forever waiting for a writer; now one line naming the file, exit 2 (the time limit
    turns a regression into a failure rather than a hang)."""
    from _readers_common import time_limit

    fifo = tmp_path / "some.fifo"
    os.mkfifo(fifo)
    with time_limit():
        status, out, err = _main(capsys, verb, fifo, "--r-out", "75", "--center", "0,0", "--R", "450")
    assert status == 2 and out == "" and err == [f"oddgrowth: error: {fifo}: is a named pipe (FIFO), not a regular "
                                                 "file; oddgrowth reads data only from regular files"]


def test_r_out_within_one_grain_says_why_the_range_is_empty(capsys):
    """The default r_max leaves out one grain diameter: an r_out smaller than that is named as the cause (it
    was reported as "--r-max=-1.1 must be finite and > 0", a value nobody gave)."""
    status, _, err = _main(capsys, "fit", FITS / "md_P2_R6_s1.npz", "--r-out", "0.5", "--bootstrap", "0")
    assert status == 2 and len(err) == 1
    assert "r_out=0.5 is not larger than one mean grain diameter (1.1)" in err[0] and "--r-max=-" not in err[0]


# --- growth fields (issue 28) ------------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def inclusion_npz(tmp_path_factory):
    """An inflated-inclusion file as simulate writes it (R NaN; the field in growth/growth_json)."""
    from oddgrowth.theory.growth import Inclusion

    data = synthetic_particles(kappa=0.0, theta=0.0, nu=0.35, rng=np.random.default_rng(3))
    path = tmp_path_factory.mktemp("inclusion") / "inclusion.npz"
    field = Inclusion(7.5, 0.075)
    np.savez(path, positions_before=data.positions_before, positions_after=data.positions_after,
             center=data.center, r_out=data.r_out, R=np.float64(np.nan), growth=np.str_(field.name),
             growth_json=np.str_(field.to_json()))
    return path


@pytest.mark.parametrize("args, message", [
    (["{npz}", "--growth", "bump"], "--growth='bump' is not one of gaussian, inclusion, sphere"),
    (["{npz}", "--growth", "sphere", "--width", "3"],
     "--width: the sphere field has no width (its flags: --amplitude)"),
    (["{npz}", "--amplitude", "inf"], "--amplitude='inf' is not finite"),
    (["{npz}", "--growth", "gaussian", "--amplitude", "0", "--width", "3"], "--amplitude=0.0 must be non-zero"),
    (["{npz}", "--growth", "gaussian", "--R", "450"], "--R=450: the gaussian field has no sphere radius"),
])
def test_fit_growth_flags_and_fields_it_cannot_fit_yet(odd_npz, inclusion_npz, tmp_path, args, message, capsys):
    """The field flags override the file's; a bad flag is one line, exit 2 (every field is fitted since issue 28)."""
    from oddgrowth.cli import main

    args = [a.replace("{npz}", str(odd_npz[0])).replace("{inclusion}", str(inclusion_npz)) for a in args]
    status = main(["fit", *args, "--bootstrap", "0", "--null-replicates", "0"])
    out = capsys.readouterr()
    lines = out.err.strip().splitlines()
    assert status == 2 and len(lines) == 1 and message in lines[0], out.err
    assert list(tmp_path.iterdir()) == []


def test_fit_fits_an_inclusion_file_and_reports_its_delta(inclusion_npz, capsys):
    """Issue 28: ``fit inclusion.npz`` was refused ("not available yet"); now the table has no elastic nu and a line
    of the fitted delta against the imposed one; --json records it."""
    from oddgrowth.cli import main

    status = main(["fit", str(inclusion_npz), "--bootstrap", "0", "--null-replicates", "0"])
    out = capsys.readouterr()
    assert status == 0, out.err
    assert "delta (effective displacement at r_in, imposed 0.075): elastic " in out.out
    elastic_row = next(line for line in out.out.splitlines() if line.startswith("elastic "))
    assert elastic_row.split()[4] == "-"  # no nu
    status = main(["fit", str(inclusion_npz), "--growth", "inclusion", "--r-in", "7.5", "--delta", "0.1",
                   "--bootstrap", "0", "--null-replicates", "0", "--json"])
    doc = json.loads(capsys.readouterr().out)
    assert status == 0 and doc["odd"]["params"]["delta_imposed"] == 0.1


@pytest.mark.parametrize("args, growth", [
    (["--growth", "gaussian", "--amplitude", "0.1", "--width", "30"],
     {"name": "gaussian", "amplitude": 0.1, "width": 30.0}),
    (["--amplitude", "0.5"], {"name": "sphere", "R": 450.0, "amplitude": 0.5}),
])
def test_fit_fits_the_scaled_sphere_and_the_gaussian_bump(odd_npz, args, growth, capsys):
    """Issue 28: these were refused ("fitting the gaussian field: not available yet"); now fitted, field recorded."""
    from oddgrowth.cli import main

    status = main(["fit", str(odd_npz[0]), *args, "--bootstrap", "0", "--null-replicates", "0", "--json"])
    out = capsys.readouterr()
    assert status == 0, out.err
    doc = json.loads(out.out)
    assert doc["scene_model"]["growth"] == [growth] and doc["model"] in ("elastic", "even", "odd")
    assert math.isfinite(doc["odd"]["params"]["kappa_r_out2"]) and doc["odd"]["converged"]


def test_profile_works_for_every_field_and_starts_an_inclusion_at_its_edge(odd_npz, inclusion_npz, capsys):
    from oddgrowth.cli import main

    assert main(["profile", str(inclusion_npz), "--json", "--bins", "8", "--bootstrap", "0"]) == 0
    sample = json.loads(capsys.readouterr().out)["samples"][0]
    assert sample["r_min"] == 7.5 and sample["edges"][0][0] == 7.5 and sample["growth"]["name"] == "inclusion"
    # the flags override the file's field: the same data read as a Gaussian bump start at 0
    assert main(["profile", str(inclusion_npz), "--json", "--bins", "8", "--bootstrap", "0", "--growth", "gaussian",
                 "--amplitude", "0.01", "--width", "20"]) == 0
    sample = json.loads(capsys.readouterr().out)["samples"][0]
    assert sample["r_min"] == 0.0 and sample["growth"] == {"name": "gaussian", "amplitude": 0.01, "width": 20.0}
    assert main(["profile", str(inclusion_npz), "--json", "--bins", "8", "--bootstrap", "0", "--r-in", "15"]) == 0
    assert json.loads(capsys.readouterr().out)["samples"][0]["r_min"] == 15.0
    assert main(["profile", str(odd_npz[0]), "--json", "--bins", "8", "--bootstrap", "0"]) == 0
    sample = json.loads(capsys.readouterr().out)["samples"][0]
    assert sample["r_min"] == 0.0 and sample["growth"] == {"name": "sphere", "R": 450.0, "amplitude": 1.0}


SMALL = HERE / "data" / "fits" / "md_N500_P2_R6_s1.npz"


def test_fit_table_states_units_signs_p_and_dropped_grains_in_plain_words():
    """Issue 32: the table hid the sign of kappa_e ("0 or pi"), gave p but not the smallest possible p, said nothing
    of the dropped bins, used jargon ("odd-model starts agreeing: 1/13", "+0 / -0 / 0:3"), and a single-sample fit
    said "kappa shared in the samples' common length unit"."""
    out = run_cli("fit", str(SMALL), "--bootstrap", "20", "--null-replicates", "20", "--refits", "0")
    assert out.returncode == 0, out.stderr
    text = out.stdout
    assert "kappa_e = kappa cos theta" in text and "kappa_o = kappa sin theta" in text
    assert "grains dropped: 0 (0%)" in text and "0 or pi" not in text
    assert "smallest possible p with 20 null replicates: 0.048" in text
    assert "odd-model starts agreeing" not in text and "starts reached the best optimum" in text
    assert "shared" not in text and "samples' common" not in text and "input's length unit" in text
    even = next(line for line in text.splitlines() if line.startswith("even "))
    assert even.split()[4] in ("0", "pi")  # theta: the sign of kappa_e, one value


def test_fit_plot_states_model_p_units_with_short_labels(monkeypatch, tmp_path):
    """Issue 32: the plot title had an unclosed parenthesis, labels were full paths, no units, no p; the legend was
    clipped (now saved with bbox_inches="tight")."""
    from matplotlib.figure import Figure

    from oddgrowth.analysis.data.readers import read_displacements
    from oddgrowth.analysis.fit.datasets import fit_datasets
    from oddgrowth.paper_figs.fit_plot import plot_fit

    seen = {}
    original = Figure.savefig

    def capture(self, fh, **kwargs):
        seen["fig"], seen["kwargs"] = self, kwargs
        return original(self, fh, **kwargs)

    monkeypatch.setattr(Figure, "savefig", capture)
    data = read_displacements(str(SMALL))
    fit = fit_datasets([data, data.mirrored()], bootstrap=20, null_replicates=0, refits=0, per_sample=False)
    plot_fit(fit, str(tmp_path / "fit.png"))
    fig = seen["fig"]
    title = fig._suptitle.get_text()
    assert title.count("(") == title.count(")") and "preferred model: " in title and "p = " in title
    assert seen["kwargs"].get("bbox_inches") == "tight"
    labels = fig.legends[0].get_texts()
    assert all("/" not in t.get_text() for t in labels) and any(t.get_text() == "md_N500_P2_R6_s1" for t in labels)
    assert all("unit" in ax.get_xlabel() and "unit" in ax.get_ylabel() for ax in fig.axes)


def test_an_interrupt_after_the_plot_says_what_was_written(odd_npz, tmp_path, monkeypatch, capsys):
    """Issue 32: an interrupted fit said only ``oddgrowth: interrupted``.  Interrupted while its table (``--csv``)
    was written, after the plot: the line names the file written and says there is nothing to resume; the table
    is not left half-written (nor its temporary file)."""
    from oddgrowth.cli import _fit_csv, main

    def interrupted(path, doc):  # Ctrl-C in the middle of the table's write
        from oddgrowth._files import atomic_write

        with atomic_write(path, "w") as fh:
            fh.write("sample,model\n")
            raise KeyboardInterrupt

    monkeypatch.setattr(_fit_csv, "write_fit_csv", interrupted)
    png, table = tmp_path / "fit.png", tmp_path / "fit.csv"
    code = main(["fit", str(odd_npz[0]), "--bootstrap", "0", "--null-replicates", "0", "--refits", "0", "--bins", "12",
                 "--plot", str(png), "--csv", str(table)])
    assert code == 130
    assert capsys.readouterr().err == (f"oddgrowth: interrupted: only {png} written (a fit keeps no partial results, "
                                       "so there is nothing to resume); rerun the same command to write all its "
                                       "outputs\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fit.png"]


def test_an_interrupt_in_the_fit_says_nothing_was_written(odd_npz, tmp_path, monkeypatch, capsys):
    from oddgrowth.analysis.fit import datasets as pipeline
    from oddgrowth.cli import main

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "fit_datasets", interrupted)
    assert main(["fit", str(odd_npz[0]), "--plot", str(tmp_path / "fit.png")]) == 130
    assert capsys.readouterr().err == ("oddgrowth: interrupted: nothing was written (a fit keeps no partial results, "
                                       "so there is nothing to resume); rerun the same command\n")
    assert list(tmp_path.iterdir()) == []
