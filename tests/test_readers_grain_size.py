"""Grain sizes from the files (analysis/data/readers): ``radius``/``diameter`` columns of dumps, CSVs, tracks.

With a grain size the fit states the screening length in grain diameters and leaves out one grain diameter
at the wall (``r_max = r_out - d``); without one the table must not claim grain diameters.
"""

from __future__ import annotations

import contextlib
import io
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from oddgrowth.analysis.data.readers import read_displacements
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.analysis.fit.datasets import profile_data
from oddgrowth.cli import main

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "data" / "readers"))
from make_examples import lammps_dump_text, wide_csv_text  # noqa: E402

BOX = [[-10, 10], [-10, 10], [-0.5, 0.5]]


def _scene(n=30, seed=1):
    rng = np.random.default_rng(seed)
    before = rng.uniform(-8, 8, (n, 2))
    after = before + rng.normal(0, 1e-2, (n, 2))
    ids = rng.permutation(np.arange(1, 2 * n))[:n]
    radii = rng.choice([0.4, 0.5, 0.6], n)
    return before, after, ids, radii


def _dump(path, ids, positions, radii, column):
    text = lammps_dump_text([(0, ids, positions, BOX)], columns=("id", "x", "y"))
    if column is not None:  # append the grain-size column to every atom line
        lines = text.splitlines()
        k = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS"))
        lines[k] += f" {column}"
        by_id = dict(zip(ids.tolist(), (radii * (2 if column == "diameter" else 1)).tolist()))
        for i in range(k + 1, len(lines)):
            lines[i] += f" {by_id[int(lines[i].split()[0])]!r}"
        text = "\n".join(lines) + "\n"
    path.write_text(text)
    return path


@pytest.mark.parametrize("column", ["radius", "diameter"])
def test_lammps_radius_or_diameter_column_gives_the_radii_sorted_by_id(tmp_path, column):
    before, after, ids, radii = _scene()
    data = read_displacements(_dump(tmp_path / "a.dump", ids, before, radii, column),
                              after=_dump(tmp_path / "b.dump", ids, after, radii * 1.01, column))
    order = np.argsort(ids)
    np.testing.assert_allclose(data.meta["radii_before"], radii[order], rtol=1e-15)
    np.testing.assert_allclose(data.meta["radii_after"], radii[order] * 1.01, rtol=1e-15)


def test_lammps_without_a_size_column_has_no_radii(tmp_path):
    before, after, ids, radii = _scene()
    data = read_displacements(_dump(tmp_path / "a.dump", ids, before, radii, None),
                              after=_dump(tmp_path / "b.dump", ids, after, radii, None))
    assert "radii_before" not in data.meta and "radii_after" not in data.meta


@pytest.mark.parametrize("bad", [0.0, -0.5, math.nan, math.inf])
def test_a_bad_grain_size_is_refused_naming_the_column(tmp_path, bad):
    before, after, ids, radii = _scene()
    radii = radii.copy()
    radii[3] = bad
    with pytest.raises(ValueError, match=r"column radius .*holds .*grain sizes must be finite, > 0"):
        read_displacements(_dump(tmp_path / "a.dump", ids, before, radii, "radius"),
                           after=_dump(tmp_path / "b.dump", ids, after, np.abs(radii), "radius"))
    path = tmp_path / "w.csv"
    path.write_text(wide_csv_text(before, after, ids, extra={"diameter": 2 * radii}))
    with pytest.raises(ValueError, match=r"w.csv: column diameter holds .* \(first at row 3\); grain sizes must be"):
        read_displacements(path)


@pytest.mark.parametrize("columns, before_factor, after_key", [
    ({"radius": 1.0}, 1.0, None),
    ({"diameter": 2.0}, 1.0, None),
    ({"radius0": 1.0, "radius1": 1.02}, 1.0, 1.02),
    ({"diameter0": 2.0, "diameter1": 2.04}, 1.0, 1.02),
])
def test_wide_csv_size_columns(tmp_path, columns, before_factor, after_key):
    before, after, ids, radii = _scene()
    path = tmp_path / "w.csv"
    path.write_text(wide_csv_text(before, after, ids, extra={name: radii * f for name, f in columns.items()}))
    data = read_displacements(path)
    np.testing.assert_allclose(data.meta["radii_before"], radii * before_factor, rtol=1e-7)
    if after_key is None:
        assert "radii_after" not in data.meta
    else:
        np.testing.assert_allclose(data.meta["radii_after"], radii * after_key, rtol=1e-7)


def test_wide_csv_without_a_size_column_has_no_radii(tmp_path):
    before, after, ids, _ = _scene()
    path = tmp_path / "w.csv"
    path.write_text(wide_csv_text(before, after, ids))
    assert set(read_displacements(path).meta) == {"format"}


def test_tracks_radius_column_gives_each_frames_radii(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("frame,particle,x,y,radius\n0,2,0,0,0.5\n0,1,1,0,0.4\n0,3,5,5,0.7\n1,1,1.1,0,0.41\n1,2,0,0.1,0.51\n")
    data = read_displacements(path)
    assert data.ids.tolist() == [1, 2]
    assert data.meta["radii_before"].tolist() == [0.4, 0.5] and data.meta["radii_after"].tolist() == [0.41, 0.51]
    path.write_text("frame,particle,x,y\n0,2,0,0\n0,1,1,0\n1,1,1.1,0\n1,2,0,0.1\n")
    assert "radii_before" not in read_displacements(path).meta


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    """A synthetic packing as wide CSVs with and without a grain-size column (N = 2000, grain radius 0.5)."""
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=2000, rng=np.random.default_rng(3))
    folder = tmp_path_factory.mktemp("grains")
    with_size, without = folder / "with.csv", folder / "without.csv"
    columns = ("x0", "y0", "x1", "y1")
    with_size.write_text(wide_csv_text(data.positions_before, data.positions_after, columns=columns,
                                       extra={"radius": np.full(data.n, 0.5)}, digits=17))
    without.write_text(wide_csv_text(data.positions_before, data.positions_after, columns=columns, digits=17))
    return data, with_size, without


def test_the_radii_set_the_grain_diameter_and_the_wall_layer(synthetic):
    data, with_size, without = synthetic
    sized = profile_data(read_displacements(with_size), r_out=data.r_out, center=data.center, bootstrap=0)
    plain = profile_data(read_displacements(without), r_out=data.r_out, center=data.center, bootstrap=0)
    assert sized.grain_diameter == 1.0 and sized.r_max == pytest.approx(data.r_out - 1.0)
    spacing = data.r_out * math.sqrt(math.pi / data.n)  # the fallback: the mean grain spacing
    assert plain.grain_diameter is None and plain.r_max == pytest.approx(data.r_out - spacing)


def _fit_table(path, data) -> str:
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        code = main(["fit", str(path), "--R", str(data.R), "--r-out", str(data.r_out), "--center",
                     f"{data.center[0]},{data.center[1]}", "--bootstrap", "0", "--null-replicates", "0",
                     "--refits", "0"])
    assert code == 0
    return buffer.getvalue()


def test_the_fit_table_says_grain_diameters_only_when_the_file_gives_grain_sizes(synthetic):
    data, with_size, without = synthetic
    sized = _fit_table(with_size, data)
    assert "(d = grain diameters, from the file's grain radii)" in sized
    assert "kappa in grain units" in sized and " d " in sized.split("preferred model")[0]
    plain = _fit_table(without, data)
    assert "grain diameters" not in plain
    assert "in the input's length unit: the file gives no grain radii (a radius or diameter column)" in plain
