"""``oddgrowth profile``: the angle-averaged displacement profile of particle data, for every growth field.

The bins span ``[r_min, r_max]``; ``r_min`` defaults to the inner edge of the growth field's domain: 0, or an
inclusion's ``r_in`` (its own disks are the inflated inclusion, not data of the annulus).
"""

from __future__ import annotations

import csv

from .._json import dumps as strict_dumps
from ._data import add_input_arguments, check_output, flags_for_fields, parse_scene_options, read_inputs


def add_parser(subparsers):
    p = subparsers.add_parser("profile", help="radial bins of d_r, d_theta with naive and bootstrap errors")
    add_input_arguments(p)
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print one JSON object")
    out.add_argument("--csv", default=None, metavar="OUT", help="write the bins as CSV")
    p.set_defaults(run=run)
    return p


COLUMNS = ("sample", "r_lo", "r_hi", "r_mean", "count", "d_r", "se_r", "sigma_r", "d_theta", "se_theta", "sigma_theta")


def _write_rows(fh, profiles) -> None:
    writer = csv.writer(fh, lineterminator="\n")
    writer.writerow(COLUMNS)
    for p in profiles:
        q = p.profile
        for k in range(q.n_bins):
            writer.writerow([p.source, repr(float(q.edges[k, 0])), repr(float(q.edges[k, 1])), repr(float(q.r[k])),
                             int(q.count[k]), repr(float(q.d_r[k])), repr(float(q.se_r[k])), repr(float(p.sigma_r[k])),
                             repr(float(q.d_theta[k])), repr(float(q.se_theta[k])), repr(float(p.sigma_theta[k]))])


def run(args) -> int:
    import sys

    from .._files import atomic_write
    from ..analysis.fit.datasets import growth_of, profile_data, scene_of

    scene = parse_scene_options(args)
    if args.csv is not None:  # an empty --csv is refused, not taken for "print to stdout"
        check_output(args, args.csv, "--csv")
    profiles = []
    with flags_for_fields():
        for i, data in enumerate(read_inputs(args)):
            _, r0, c0 = scene_of(data, R=scene.R, r_out=scene.r_out, center=scene.center, need_R=False)
            growth = growth_of(data, growth=scene.growth, R=scene.R)  # an inclusion's profile starts at r_in
            profiles.append(profile_data(data, r_out=r0, center=c0, bins=scene.bins, bootstrap=scene.bootstrap,
                                         seed=args.seed + i, r_min=scene.r_min, r_max=scene.r_max, growth=growth))
    if args.json:
        print(strict_dumps({"samples": [p.to_dict() for p in profiles]}))
        return 0
    if args.csv is not None:
        with atomic_write(args.csv, "w") as fh:
            _write_rows(fh, profiles)
        print(f"wrote {args.csv} ({sum(p.profile.n_bins for p in profiles)} bins)")
    else:
        _write_rows(sys.stdout, profiles)
    return 0
