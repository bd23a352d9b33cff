"""``oddgrowth profile``: the angle-averaged displacement profile of particle data."""

from __future__ import annotations

import csv
import io
import json
import os
import tempfile

from ._data import add_input_arguments, check_output_path, parse_scene_options, read_inputs


def add_parser(subparsers):
    p = subparsers.add_parser("profile", help="radial bins of d_r, d_theta with naive and bootstrap errors")
    add_input_arguments(p)
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true", help="print one JSON object")
    out.add_argument("--csv", default=None, metavar="OUT", help="write the bins as CSV")
    p.set_defaults(run=run)
    return p


COLUMNS = ("sample", "r_lo", "r_hi", "r_mean", "count", "d_r", "se_r", "sigma_r", "d_theta", "se_theta", "sigma_theta")


def run(args) -> int:
    from ..analysis.pipeline import profile_data, scene_of

    _R, r_out, center, bins, bootstrap = parse_scene_options(args)
    if args.csv:
        check_output_path(args.csv, "--csv")
    profiles = []
    for i, data in enumerate(read_inputs(args)):
        _, r0, c0 = scene_of(data, R=_R, r_out=r_out, center=center, need_R=False)
        profiles.append(profile_data(data, r_out=r0, center=c0, bins=bins, bootstrap=bootstrap, seed=args.seed + i))
    if args.json:
        print(json.dumps({"samples": [p.to_dict() for p in profiles]}))
        return 0
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(COLUMNS)
    for p in profiles:
        q = p.profile
        for k in range(q.n_bins):
            writer.writerow([p.source, repr(float(q.edges[k, 0])), repr(float(q.edges[k, 1])), repr(float(q.r[k])),
                             int(q.count[k]), repr(float(q.d_r[k])), repr(float(q.se_r[k])), repr(float(p.sigma_r[k])),
                             repr(float(q.d_theta[k])), repr(float(q.se_theta[k])), repr(float(p.sigma_theta[k]))])
    if args.csv:
        directory = os.path.dirname(os.path.abspath(args.csv))
        fd, tmp = tempfile.mkstemp(dir=directory, prefix=".oddgrowth-", suffix=".csv")
        with os.fdopen(fd, "w") as fh:
            fh.write(buffer.getvalue())
        os.chmod(tmp, 0o644)
        os.replace(tmp, args.csv)
        print(f"wrote {args.csv} ({sum(p.profile.n_bins for p in profiles)} bins)")
    else:
        print(buffer.getvalue(), end="")
    return 0
