"""Options shared by ``oddgrowth fit`` and ``oddgrowth profile``: inputs, scene, growth field, binning, errors.

The growth field is the file's (NPZ ``growth_json``; the paper's sphere of radius ``R`` for a file that gives only
``R``); the flags override it, as ``--R`` overrides the file's ``R``: ``--growth NAME`` another field (its
parameters not given are the file's when the file's field has that name, else the field's defaults), and each
parameter flag (``--amplitude``, ``--width``, ``--r-in``, ``--delta``, ``--inner``; ``--R``) that parameter of the
field (:func:`oddgrowth.analysis.fit.datasets.growth_of`).
"""

from __future__ import annotations

import contextlib
import re
from typing import NamedTuple

from ..analysis.defaults import MAX_BINS, MAX_BOOTSTRAP, MAX_SEED
from . import parse_float, parse_int
from ._growth import PARAMETER_FLAGS, add_growth_arguments, growth_options

#: Library field name -> the flag that sets it (the library names fields; the command line maps them).
FIELD_FLAGS = {"R": "--R", "r_out": "--r-out", "center": "--center X,Y", "r_min": "--r-min", "r_max": "--r-max",
               **{name: flag for name, (flag, _help) in PARAMETER_FLAGS.items()}}


class BinWidth(float):
    """A bin width (length), as opposed to a bin count; resolved to edges once ``r_out`` is known."""

    def edges(self, r_min: float, r_max: float):
        import numpy as np

        n_float = np.ceil((r_max - r_min) / self - 1e-12)
        if not n_float <= MAX_BINS:
            raise ValueError(f"--bin-width={float(self)!r} gives {n_float:.3g} bins on [{r_min:g}, {r_max:g}]; "
                             f"at most {MAX_BINS} bins (a width >= {(r_max - r_min) / MAX_BINS:.3g})")
        n = max(int(n_float), 1)
        return np.append(r_min + np.arange(n) * float(self), r_max)


def add_input_arguments(p):
    from ..analysis.defaults import DEFAULT_BINS, DEFAULT_BOOTSTRAP, MIN_BIN_COUNT

    p.add_argument("inputs", nargs="+", metavar="INPUT",
                   help="NPZ, wide CSV (x0,y0,x1,y1), tracking CSV (frame,particle,x,y), or the LAMMPS dump, "
                        "extended XYZ (.xyz, .extxyz) or HOOMD GSD (.gsd; pip install 'oddgrowth[gsd]') file of the "
                        "state before growth")
    p.add_argument("--after", action="append", default=None, metavar="FILE",
                   help="LAMMPS dump, XYZ or GSD file after growth, one per INPUT in order")
    p.add_argument("--frame", type=int, default=None,
                   help="with --after: the snapshot index in each LAMMPS, XYZ or GSD file (default: the last)")
    p.add_argument("--frames", default=None, metavar="A,B",
                   help="the two frames of a tracking CSV (its frame values), or snapshot indices of one LAMMPS, XYZ "
                        "or GSD file (an XYZ or GSD file of two frames: default 0,1)")
    p.add_argument("--R", type=str, default=None, help="sphere radius of the growth field (default: from the file)")
    add_growth_arguments(p)
    p.add_argument("--r-out", dest="r_out", type=str, default=None,
                   help="container radius: the radius of the disk the grains fill (default: from the file)")
    p.add_argument("--center", default=None, metavar="X,Y", help="growth centre (default: from the file)")
    p.add_argument("--r-min", dest="r_min", type=str, default=None,
                   help="inner end of the fitted radial range (default 0)")
    p.add_argument("--r-max", dest="r_max", type=str, default=None,
                   help="outer end of the fitted radial range (default r_out minus one mean grain diameter: "
                        "the grains touching the wall are left out)")
    binning = p.add_mutually_exclusive_group()
    binning.add_argument("--bins", type=str, default=str(DEFAULT_BINS),
                         help=f"number of equal-width radial bins on [r_min, r_max] (default {DEFAULT_BINS}); a bin "
                              f"of fewer than {MIN_BIN_COUNT} grains is merged with its outer neighbours, so every "
                              "grain is used")
    binning.add_argument("--bin-width", dest="bin_width", type=str, default=None,
                         help="radial bin width instead of a count (bins [r_min, r_min + W), ... up to r_max)")
    p.add_argument("--bootstrap", type=str, default=str(DEFAULT_BOOTSTRAP),
                   help=f"sector-bootstrap replicates for the errors; 0 = naive errors (default {DEFAULT_BOOTSTRAP})")
    p.add_argument("--seed", type=str, default="0", help="seed of the bootstrap, an integer >= 0 (default 0)")


def _integer(flag, text, minimum):
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"--{flag}={text!r} is not an integer") from None
    if value < minimum:
        raise ValueError(f"--{flag}={value} must be >= {minimum}")
    return value


class Scene(NamedTuple):
    """The parsed scene, binning and error options (library keyword names)."""

    R: float | None
    r_out: float | None
    center: list | None
    bins: object
    bootstrap: int
    r_min: float | None
    r_max: float | None
    growth: dict | None = None  # the growth flags: growth_of's override of each file's field


def parse_scene_options(args) -> Scene:
    R = None if args.R is None else parse_float("R", args.R, positive=True)
    r_out = None if args.r_out is None else parse_float("r-out", args.r_out, positive=True)
    center = None
    if args.center is not None:
        parts = args.center.split(",")
        if len(parts) != 2:
            raise ValueError(f"--center={args.center!r} must be two numbers X,Y")
        center = [parse_float("center", x) for x in parts]
    bins: int | BinWidth = parse_int("bins", args.bins, minimum=1, maximum=MAX_BINS)
    if getattr(args, "bin_width", None) is not None:
        bins = BinWidth(parse_float("bin-width", args.bin_width, positive=True))
    bootstrap = parse_int("bootstrap", args.bootstrap, minimum=0, maximum=MAX_BOOTSTRAP)
    if bootstrap == 1:
        raise ValueError("--bootstrap=1 must be 0 (naive errors) or >= 2")
    r_min = None if args.r_min is None else parse_float("r-min", args.r_min)
    r_max = None if args.r_max is None else parse_float("r-max", args.r_max, positive=True)
    if r_min is not None and r_min < 0:
        raise ValueError(f"--r-min={args.r_min!r} must be >= 0")
    if r_min is not None and r_max is not None and not r_min < r_max:
        raise ValueError(f"--r-min={args.r_min} must be < --r-max={args.r_max}")
    args.seed = parse_int("seed", str(args.seed), minimum=0, maximum=MAX_SEED)
    growth = growth_options(args)
    if growth is not None and R is not None and "name" in growth:  # --R with --growth: the named field's R
        from dataclasses import fields

        from ..theory.growth import FIELDS

        if "R" not in {f.name for f in fields(FIELDS[growth["name"]])}:
            raise ValueError(f"--R={args.R}: the {growth['name']} field has no sphere radius (--R gives the sphere's)")
    return Scene(R, r_out, center, bins, bootstrap, r_min, r_max, growth)


def input_files(args) -> dict:
    """Every file the command reads, by how an error names it: ``{"INPUT": path}`` (``"INPUT 2"``, ... for
    several) and ``{"--after": path}`` likewise; what an output must never be (``check_output_target(protect=)``).

    ``--frames`` and ``--frame`` pick snapshots of these files, so they name no file of their own.
    """
    named = {}
    for flag, paths in (("INPUT", args.inputs), ("--after", args.after or [])):
        for k, path in enumerate(paths):
            named[flag if len(paths) == 1 else f"{flag} {k + 1}"] = path
    return named


def check_output(args, path, flag: str, suffixes=None) -> str:
    """``path`` (the value of output option ``flag``) checked before any work: a new or regular file in an existing
    folder, of one of ``suffixes``, and none of the command's inputs (same path, hard or symbolic link)."""
    from .._files import check_output_target

    return check_output_target(path, what=flag, suffixes=suffixes, protect=input_files(args))


#: The readers' argument names, as the command line's flags: ``(pattern, replacement)`` applied in order to the
#: problem part of a reader's message (after the file name, which is never rewritten).
READER_FLAGS = (
    (re.compile(r"\(after=FILE\)"), "(--after FILE)"),
    (re.compile(r"\bframes=\(A, B\)"), "--frames A,B"),
    (re.compile(r"\bframes=\((-?\d+), (-?\d+)\)"), r"--frames \1,\2"),
    (re.compile(r"\bframes\[0\]=(-?\d+)"), r"the first value of --frames, \1,"),
    (re.compile(r"\bframes\[1\]=(-?\d+)"), r"the second value of --frames, \1,"),
    (re.compile(r"\bframe=(-?\d+)"), r"--frame \1"),
    (re.compile(r"\bgive frame= or frames="), "give --frame or --frames"),
    (re.compile(r"\b(after|frames|frame)= "), r"--\1 "),
)


def reader_message(exc: ValueError) -> str:
    """A reader's one-line message with its argument names worded as the flags (:data:`READER_FLAGS`):
    ``run.dump: ... (after=FILE), or frames=(A, B) ...`` -> ``run.dump: ... (--after FILE), or --frames A,B ...``."""
    problem, source = getattr(exc, "problem", None), getattr(exc, "source", "")
    if not isinstance(problem, str) or not source:
        return str(exc)
    for pattern, replacement in READER_FLAGS:
        problem = pattern.sub(replacement, problem)
    return f"{source}: {problem}"


def read_inputs(args):
    """The datasets named on the command line (errors name the file, and its options as the flags)."""
    from ..analysis.data.readers import read_displacements

    if args.after is not None and len(args.after) != len(args.inputs):
        raise ValueError(f"--after given {len(args.after)} time(s) for {len(args.inputs)} INPUT(s); give one per INPUT")
    frames = None
    if args.frames is not None:
        parts = args.frames.split(",")
        if len(parts) != 2:
            raise ValueError(f"--frames={args.frames!r} must be two frame numbers A,B")
        frames = tuple(_integer("frames", x, -(10**12)) for x in parts)
    out = []
    for i, path in enumerate(args.inputs):
        after = args.after[i] if args.after else None
        try:
            out.append(read_displacements(path, after=after, frame=args.frame, frames=frames))
        except ValueError as exc:
            raise ValueError(reader_message(exc)) from None
    return out


@contextlib.contextmanager
def flags_for_fields():
    """Re-raise the library's "the file does not give <fields>" as the flags that give them."""
    from ..analysis.fit.datasets import MissingSceneError

    try:
        yield
    except MissingSceneError as exc:
        flags = ", ".join(FIELD_FLAGS.get(m, m) for m in exc.missing)
        raise ValueError(f"{exc.source}: the file does not give {', '.join(exc.missing)}; pass {flags}") from None
    except ValueError as exc:
        # "r_min=5.0 must be < r_max=4.0" -> "--r-min=5.0 must be < --r-max=4.0" (radial-range fields only:
        # other fields in messages may be values read from a file, not options)
        text = re.sub(r"\b(r_min|r_max)=", lambda m: FIELD_FLAGS[m.group(1)] + "=", str(exc))
        raise ValueError(text) from None
