"""The extended-XYZ reader (analysis/data/readers/xyz.py): two frames or two files, ids or order, radii, centre.

Issue 32: extended XYZ (ASE, OVITO, LAMMPS ``dump xyz``) was refused ("unrecognised format").  Every file here is
written by :func:`make_examples.extxyz_text` (plain string formatting, independent of the reader).
"""

from __future__ import annotations

import gzip
import json
import math

import numpy as np
import pytest
from _readers_common import DATA, TEXT_RTOL, by_id, examples, expect_error, scene

from oddgrowth.analysis.data.readers import MAX_PARTICLES, read_displacements, read_xyz
from oddgrowth.analysis.data.synthetic import synthetic_particles
from oddgrowth.cli import main

LATTICE = np.diag([60.0, 80.0, 1.0])
ORIGIN = np.array([-30.0, -45.0, -0.5])


def _radii(n, seed=0):
    return np.random.default_rng(seed).choice([0.4, 0.5, 0.6], n)


def _write(path, frames, **kwargs):
    path.write_text(examples.extxyz_text(frames, **kwargs))
    return path


def test_the_example_reads_as_the_npz_of_the_same_scene():
    npz = read_displacements(DATA / "example.npz")
    xyz = read_displacements(DATA / "example.extxyz")
    order = np.argsort(npz.ids)
    assert xyz.meta["format"] == "xyz" and xyz.meta["matched_by"] == "id"
    assert (xyz.meta["frame_before"], xyz.meta["frame_after"], xyz.meta["frames_before"]) == (0, 1, 2)
    np.testing.assert_array_equal(xyz.ids, npz.ids[order])
    np.testing.assert_allclose(xyz.positions_before, npz.positions_before[order], rtol=TEXT_RTOL)
    np.testing.assert_allclose(xyz.positions_after, npz.positions_after[order], rtol=TEXT_RTOL)
    np.testing.assert_allclose(xyz.meta["radii_before"], npz.meta["radii_before"][order], rtol=TEXT_RTOL)
    np.testing.assert_allclose(xyz.meta["radii_after"], npz.meta["radii_after"][order], rtol=TEXT_RTOL)
    np.testing.assert_allclose(xyz.center, examples.CENTER, rtol=1e-15)  # Origin + (a + b + c)/2 of the cell


def test_a_reference_file_and_a_deformed_one_take_the_last_frame_of_each(tmp_path):
    rng, before, after, ids = scene(1)
    radii = _radii(len(ids))
    early = before + 1.0
    first = _write(tmp_path / "ref.xyz", [(ids, early, radii, LATTICE, ORIGIN), (ids, before, radii, LATTICE, ORIGIN)],
                   rng=rng)
    second = _write(tmp_path / "def.xyz", [(ids, after, radii * 1.01, LATTICE, None)], rng=rng)
    data = read_displacements(first, after=second)
    assert data.source == f"{first} + {second}"
    np.testing.assert_allclose(data.positions_before, by_id(ids, before), rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.positions_after, by_id(ids, after), rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.center, [0.0, -5.0])  # the before file's cell
    np.testing.assert_allclose(read_displacements(first, after=second, frame=0).positions_before,
                               by_id(ids, early), rtol=TEXT_RTOL)
    np.testing.assert_allclose(read_displacements(first, after=second, frames=(0, -1)).positions_before,
                               by_id(ids, early), rtol=TEXT_RTOL)


def test_without_ids_the_particles_are_matched_by_order_and_plain_xyz_is_read(tmp_path):
    _, before, after, _ = scene(2)
    path = _write(tmp_path / "plain.xyz", [(None, before, None, None, None), (None, after, None, None, None)],
                  properties=None)  # plain XYZ: species x y z, no Properties=, no cell
    data = read_displacements(path)
    assert data.ids is None and data.center is None and data.meta["matched_by"] == "order"
    assert "radii_before" not in data.meta
    np.testing.assert_allclose(data.positions_before, before, rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.positions_after, after, rtol=TEXT_RTOL)


@pytest.mark.parametrize("column, factor", [("radius", 1.0), ("diameter", 2.0)])
def test_a_radius_or_diameter_property_gives_the_radii(tmp_path, column, factor):
    rng, before, after, ids = scene(3)
    radii = _radii(len(ids))
    properties = ("species", "pos", "id", "vel", column)
    path = _write(tmp_path / "run.extxyz", [(ids, before, radii, None, None), (ids, after, radii * 1.02, None, None)],
                  properties=properties, rng=rng)
    data = read_displacements(path)
    np.testing.assert_allclose(data.meta["radii_before"], by_id(ids, radii), rtol=TEXT_RTOL)
    np.testing.assert_allclose(data.meta["radii_after"], by_id(ids, radii * 1.02), rtol=TEXT_RTOL)


def test_the_format_is_recognised_by_suffix_or_by_its_properties_line(tmp_path):
    text = (DATA / "example.extxyz").read_text()
    for name in ("a.xyz", "a.extxyz", "a.txt"):  # .txt: the count line and Properties= tell it
        (tmp_path / name).write_text(text)
        assert read_displacements(tmp_path / name).meta["format"] == "xyz"
    (tmp_path / "a.xyz.gz").write_bytes(gzip.compress(text.encode()))
    assert read_displacements(tmp_path / "a.xyz.gz").n == examples.N_PARTICLES


def _frames(n_frames, n=4, ids=True):
    rng = np.random.default_rng(7)
    return [(np.arange(1, n + 1) if ids else None, rng.uniform(-3, 3, (n, 2)), np.full(n, 0.5), None, None)
            for _ in range(n_frames)]


HEAD = "2\nProperties=species:S:1:id:I:1:pos:R:3\n"


@pytest.mark.parametrize("text, kwargs, match", [
    ("x\nProperties=pos:R:2\n", {}, r"line 1: particle count 'x' is not an integer"),
    (f"{MAX_PARTICLES + 1}\nProperties=pos:R:2\n", {}, r"line 1: particle count 100000001 is outside 0 \.\.\. "),
    ("2\n", {}, r"line 1: the file ends after the particle count"),
    (HEAD + "A 1 0 0 0\nA 2 1 1 0\n" + HEAD + "A 1 0 0 0\n", {}, r"frame 1 is truncated: 2 particles announced"),
    (HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {}, r"the file has 1 frame: give frames=\(A, B\)"),
    (HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {"frames": (0, 3)}, r"frames\[1\]=3 is out of range: the file has 1 frame "),
    (HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {"frame": 0}, r"frame= picks the frame of each of two files"),
    (HEAD + "A 1 nan 0 0\nA 2 1 1 0\n" + HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {}, r"line 3: position nan 0\.0 is NaN"),
    (HEAD + "A 1 1e101 0 0\nA 2 1 1 0\n" + HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {}, r"line 3: position 1e\+101 0 is "),
    (HEAD + "A 1 abc 0 0\nA 2 1 1 0\n" + HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {}, r"line 3: column pos x value 'abc'"),
    (HEAD + "A 1 0 0 0\nA 1 1 1 0\n" + HEAD + "A 1 0 0 0\nA 2 1 1 0\n", {}, r"frame 0: duplicate particle id 1"),
    (HEAD + "A 1 0 0 0\nA 2 1 1 0\n" + HEAD + "A 1 0 0 0\nA 3 1 1 0\n", {},
     r"particle ids do not match: 2 unmatched \(1 only before, 1 only after\)"),
    (HEAD + "A 1 0 0 0\nA 2 1 1 0\n2\nProperties=species:S:1:pos:R:3\nA 0 0 0\nA 1 1 0\n", {},
     r"only the frame before growth has an id property"),
    ("2\nProperties=species:S:1:pos:R:3\nA 0 0 0\nA 1 1 0\n1\nProperties=species:S:1:pos:R:3\nA 0 0 0\n", {},
     r"different particle counts \(2 before, 1 after\); without an id property the particles are matched by"),
    ("1\nProperties=species:S:1:vel:R:3\nA 0 0 0\n1\nProperties=species:S:1:vel:R:3\nA 0 0 0\n", {},
     r"line 2: Properties='species:S:1:vel:R:3' has no positions"),
    ("1\nProperties=species:S:1:pos\nA 0 0 0\n1\nProperties=pos:R:3\nA 0 0 0\n", {},
     r"line 2: Properties='species:S:1:pos' is not a list of name:type:count"),
    ("1\nProperties=pos:X:3\n0 0 0\n1\nProperties=pos:R:3\n0 0 0\n", {}, r"Properties entry 'pos:X:3' must be"),
    ("1\nProperties=pos:I:3\n0 0 0\n1\nProperties=pos:R:3\n0 0 0\n", {}, r"must be real with 2 or 3 columns"),
    ('1\nLattice="1 0 0" Properties=pos:R:2\n0 0\n1\nProperties=pos:R:2\n0 0\n', {},
     r"""line 2: Lattice='1 0 0' must be 9 numbers"""),
    ('1\nLattice="1 0 0 0 1 0 0 0 inf" Properties=pos:R:2\n0 0\n1\nProperties=pos:R:2\n0 0\n', {},
     r"Lattice=.* must be finite"),
    ("1\nProperties=pos:R:2:radius:R:1\n0 0 0\n1\nProperties=pos:R:2\n0 0\n", {},
     r"frame 0: property radius .* holds 0\.0 \(first at row 0\); grain sizes must be finite, > 0"),
])
def test_bad_files_fail_with_one_line_naming_the_file(tmp_path, text, kwargs, match):
    path = tmp_path / "bad.xyz"
    path.write_text(text)
    expect_error(match, path, read_xyz, path, **kwargs)
    expect_error(match, path, read_displacements, path, **kwargs)


def test_more_than_two_frames_need_frames_and_the_command_line_says_so_in_flags(tmp_path, capsys):
    path = _write(tmp_path / "run.xyz", _frames(3))
    expect_error(r"the file has 3 frames: give frames=\(A, B\)", path, read_displacements, path)
    third = read_displacements(path, frames=(0, 2)).positions_after
    np.testing.assert_allclose(third, _frames(3)[2][1], rtol=TEXT_RTOL)
    assert main(["profile", str(path), "--json", "--bootstrap", "0", "--r-out", "5", "--center", "0,0"]) == 2
    assert capsys.readouterr().err == (f"oddgrowth: error: {path}: the file has 3 frames: give --frames A,B (the "
                                       "frames before and after growth), or the after-growth file too (--after FILE)\n")


def test_fit_and_profile_read_it_and_state_grain_diameters(tmp_path, capsys):
    """A synthetic packing (N = 2000, grain radius 0.5) as the two frames of one file, with a cell centred on it."""
    data = synthetic_particles(kappa=0.026, theta=math.pi / 6, nu=0.35, n=2000, rng=np.random.default_rng(3))
    side = 2.5 * data.r_out
    origin = np.array([data.center[0] - side / 2, data.center[1] - side / 2, -0.5])
    cell = np.diag([side, side, 1.0])
    radii = np.full(data.n, 0.5)
    path = _write(tmp_path / "run.extxyz", [(None, data.positions_before, radii, cell, origin),
                                            (None, data.positions_after, radii, cell, origin)],
                  properties=("species", "pos", "radius"), digits=17)
    read = read_displacements(path)
    np.testing.assert_allclose(read.center, data.center, rtol=1e-12)
    assert main(["profile", str(path), "--json", "--bootstrap", "0", "--r-out", str(data.r_out)]) == 0
    assert json.loads(capsys.readouterr().out)["samples"][0]["n_particles"] == data.n
    assert main(["fit", str(path), "--R", str(data.R), "--r-out", str(data.r_out), "--bootstrap", "0",
                 "--null-replicates", "0", "--refits", "0"]) == 0
    assert "(d = grain diameters, from the file's grain radii)" in capsys.readouterr().out
