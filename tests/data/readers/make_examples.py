"""Write the small example inputs of `oddgrowth.analysis.data.readers`, one per format.

    python tests/data/readers/make_examples.py [OUT_DIR]      # default: this folder

Deterministic (seed below). The writers are plain string formatting, independent of the reader,
and are also used by tests/test_readers.py for round trips; tests/test_readers.py regenerates the
examples and fails if the checked-in files differ.

The scene: 40 disks on a jittered grid in a disk of radius r_out = 10 around (2, -1), displaced by a
smooth radial + tangential field plus noise (the numbers have no physical meaning; they only make
the files look like real data).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

#: Seed of every example (change it and the checked-in files must be regenerated).
SEED = 20240605
#: Particles per example ("a few dozen").
N_PARTICLES = 40
#: Example scene: container radius, sphere radius, growth centre.
R_OUT, R_SPHERE, CENTER = 10.0, 60.0, (2.0, -1.0)
#: Significant digits of the text examples (LAMMPS writes "%g" = 6 by default; we keep more).
DIGITS = 8


def example_scene(rng, n=N_PARTICLES):
    """Positions before/after ([n, 2]), ids, radii before/after for a made-up growth step."""
    radius = R_OUT * np.sqrt(rng.uniform(0.0, 0.9, n))
    angle = rng.uniform(0.0, 2 * np.pi, n)
    before = np.column_stack([CENTER[0] + radius * np.cos(angle), CENTER[1] + radius * np.sin(angle)])
    d_r = 0.05 * radius * (1 - radius / R_OUT)
    d_theta = 0.02 * radius * (1 - radius / R_OUT)
    after = before + np.column_stack([d_r * np.cos(angle) - d_theta * np.sin(angle),
                                      d_r * np.sin(angle) + d_theta * np.cos(angle)])
    after += rng.normal(0.0, 1e-3, after.shape)
    ids = rng.permutation(np.arange(1, 3 * n))[:n]
    radii_before = rng.choice([0.4, 0.5, 0.6, 0.7], n)
    radii_after = radii_before * (1 + 0.01 * rng.uniform(size=n))
    return before, after, ids, radii_before, radii_after


def _number(value, digits):
    return f"{value:.{digits}g}"


def wide_csv_text(before, after, ids=None, *, columns=("id", "x0", "y0", "x1", "y1"), extra=None, digits=DIGITS,
                  delimiter=","):
    """A wide CSV. ``columns`` fixes the order (names are written as given, so case can vary);
    ``extra`` is {name: values} of columns to add at the end."""
    data = {"x0": before[:, 0], "y0": before[:, 1], "x1": after[:, 0], "y1": after[:, 1]}
    if ids is not None:
        data["id"] = ids
    data.update(extra or {})
    names = list(columns) + [name for name in (extra or {}) if name not in columns]
    lines = [delimiter.join(names)]
    for k in range(before.shape[0]):
        fields = []
        for name in names:
            value = data[name.strip().lower()][k]
            fields.append(str(int(value)) if name.strip().lower() in ("id",) else _number(value, digits))
        lines.append(delimiter.join(fields))
    return "\n".join(lines) + "\n"


def lammps_dump_text(snapshots, *, columns=("id", "type", "x", "y", "z"), digits=DIGITS, rng=None):
    """A LAMMPS text dump. ``snapshots``: list of (timestep, ids, positions [n, 2], box [[xlo, xhi], [ylo, yhi],
    [zlo, zhi]]). Columns may include id, type, x y (or xu yu, or xs ys scaled with the box), z, vx.
    With ``rng`` the atom lines of every snapshot are shuffled."""
    out = []
    for timestep, ids, positions, box in snapshots:
        box = np.asarray(box, dtype=float)
        n = len(ids)
        order = np.arange(n) if rng is None else rng.permutation(n)
        values = {"id": np.asarray(ids), "type": 1 + np.asarray(ids) % 4,
                  "z": np.zeros(n), "vx": np.linspace(-1.0, 1.0, n)}
        for name in ("x", "xu"):
            values[name] = positions[:, 0]
        for name in ("y", "yu"):
            values[name] = positions[:, 1]
        values["xs"] = (positions[:, 0] - box[0, 0]) / (box[0, 1] - box[0, 0])
        values["ys"] = (positions[:, 1] - box[1, 0]) / (box[1, 1] - box[1, 0])
        out += ["ITEM: TIMESTEP", str(timestep), "ITEM: NUMBER OF ATOMS", str(n), "ITEM: BOX BOUNDS ff ff pp"]
        out += [f"{_number(lo, 16)} {_number(hi, 16)}" for lo, hi in box]
        out.append("ITEM: ATOMS " + " ".join(columns))
        for k in order:
            out.append(" ".join(str(int(values[c][k])) if c in ("id", "type") else _number(values[c][k], digits)
                                for c in columns))
    return "\n".join(out) + "\n"


def extxyz_text(frames, *, properties=("species", "id", "pos", "radius"), digits=DIGITS, rng=None):
    """An extended-XYZ file. ``frames``: list of (ids, positions [n, 2], radii [n], lattice [3, 3] or None,
    origin [3] or None). ``properties`` in order: species (S:1), id (I:1), pos (R:3, z = 0), radius or diameter
    (R:1), vel (R:2); ``properties=None`` writes plain XYZ (species x y z, no Properties=). With ``rng`` the
    particle lines of every frame are shuffled."""
    kinds = {"species": "S:1", "id": "I:1", "pos": "R:3", "radius": "R:1", "diameter": "R:1", "vel": "R:2"}
    out = []
    for ids, positions, radii, lattice, origin in frames:
        n = len(positions)
        order = np.arange(n) if rng is None else rng.permutation(n)
        comment = []
        if lattice is not None:
            comment.append('Lattice="' + " ".join(_number(v, 16) for v in np.ravel(lattice)) + '"')
        if origin is not None:
            comment.append('Origin="' + " ".join(_number(v, 16) for v in origin) + '"')
        if properties is not None:
            comment.append("Properties=" + ":".join(f"{name}:{kinds[name]}" for name in properties))
        out += [str(n), " ".join(comment) + " Time=0.0"]
        columns = ("species", "pos") if properties is None else properties
        for k in order:
            fields = []
            for name in columns:
                if name == "species":
                    fields.append("A" if ids is None or int(ids[k]) % 2 else "B")
                elif name == "id":
                    fields.append(str(int(ids[k])))
                elif name == "pos":
                    fields += [_number(positions[k, 0], digits), _number(positions[k, 1], digits), "0"]
                elif name in ("radius", "diameter"):
                    fields.append(_number(radii[k] * (2 if name == "diameter" else 1), digits))
                elif name == "vel":
                    fields += ["0.5", "-0.25"]
            out.append(" ".join(fields))
    return "\n".join(out) + "\n"


def tracks_csv_text(frames, *, pandas_index=True, digits=DIGITS):
    """A trackpy-style long CSV: ``frames`` is a list of (frame, particles, positions [n, 2]); columns
    y, x, mass, frame, particle as trackpy writes them, with pandas' unnamed index first."""
    head = (["", ] if pandas_index else []) + ["y", "x", "mass", "frame", "particle"]
    lines = [",".join(head)]
    row = 0
    for frame, particles, positions in frames:
        for particle, (x, y) in zip(particles, positions):
            fields = ([str(row)] if pandas_index else []) + [_number(y, digits), _number(x, digits), "123.5",
                                                            str(frame), str(int(particle))]
            lines.append(",".join(fields))
            row += 1
    return "\n".join(lines) + "\n"


def write_examples(out_dir):
    """Write the examples into ``out_dir``; return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(SEED)
    before, after, ids, radii_before, radii_after = example_scene(rng)
    paths = {}

    paths["npz"] = out_dir / "example.npz"
    np.savez(paths["npz"], positions_before=before, positions_after=after, ids=ids, radii_before=radii_before,
             radii_after=radii_after, center=np.array(CENTER), r_out=np.float64(R_OUT), R=np.float64(R_SPHERE),
             seed=np.int64(SEED), relax_method=np.str_("example"))

    paths["csv"] = out_dir / "example_wide.csv"
    paths["csv"].write_text(wide_csv_text(before, after, ids, columns=("x1", "id", "y1", "x0", "y0"),
                                          extra={"radius": radii_before}))

    # LAMMPS: the before file has two snapshots (the reader takes the last), the after file one,
    # with scaled coordinates in a different box; atom lines shuffled.
    box_before = [[CENTER[0] - 12, CENTER[0] + 12], [CENTER[1] - 12, CENTER[1] + 12], [-0.5, 0.5]]
    box_after = [[CENTER[0] - 11, CENTER[0] + 13], [CENTER[1] - 12.5, CENTER[1] + 12.5], [-0.5, 0.5]]
    early = before + rng.normal(0.0, 0.05, before.shape)
    paths["lammps_before"] = out_dir / "example_before.dump"
    paths["lammps_before"].write_text(lammps_dump_text([(0, ids, early, box_before), (1000, ids, before, box_before)],
                                                       columns=("id", "type", "x", "y", "z"), rng=rng))
    paths["lammps_after"] = out_dir / "example_after.dump"
    paths["lammps_after"].write_text(lammps_dump_text([(5000, ids, after, box_after)],
                                                      columns=("type", "xs", "id", "ys", "z", "vx"), rng=rng))

    # tracking: three frames; a few particles leave the field of view or appear late
    lost = rng.choice(N_PARTICLES, 5, replace=False)
    keep_last = np.setdiff1d(np.arange(N_PARTICLES), lost[:3])
    keep_first = np.setdiff1d(np.arange(N_PARTICLES), lost[3:])
    middle = 0.5 * (before + after)
    paths["tracks"] = out_dir / "example_tracks.csv"
    paths["tracks"].write_text(tracks_csv_text([(0, ids[keep_first], before[keep_first]),
                                                (1, ids, middle),
                                                (2, ids[keep_last], after[keep_last])]))

    # extended XYZ: the two frames of one file (ids, radii and a cell whose centre is the growth centre); the
    # particle lines of each frame shuffled
    lattice = np.diag([24.0, 24.0, 1.0])
    origin = np.array([CENTER[0] - 12, CENTER[1] - 12, -0.5])
    paths["xyz"] = out_dir / "example.extxyz"
    paths["xyz"].write_text(extxyz_text([(ids, before, radii_before, lattice, origin),
                                         (ids, after, radii_after, lattice, origin)], rng=rng))
    return paths


if __name__ == "__main__":
    target = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(__file__).resolve().parent
    for path in write_examples(target).values():
        print(path)
