"""``oddgrowth derive``: run every symbolic derivation and check of the paper (issue 3).

Prints one row per check (name, method, verdict, seconds) and the errata;
``--json`` prints one JSON object ``{"checks", "errata", "results"}``;
``--write-errata [PATH]`` also regenerates ``docs/ERRATA.md`` of the repository checkout containing the
working directory (or writes PATH).  Exit status
1 if any check fails.
"""

from __future__ import annotations

import os
import sys

from .._json import dumps as strict_dumps


def add_parser(subparsers):
    p = subparsers.add_parser("derive", help="run the sympy derivations and checks; report errata",
                              description=__doc__.splitlines()[0])
    p.add_argument("--json", action="store_true", help="print one JSON object on stdout")
    p.add_argument(
        "--write-errata", nargs="?", const="", default=None, metavar="PATH",
        help="also write the errata as Markdown (default: docs/ERRATA.md of the repository checkout)",
    )
    p.set_defaults(run=run)
    return p


def run(args) -> int:
    from .._files import check_output_target
    from ..derivations import report as rep
    from ..derivations.checkout import errata_path, repository_root

    target = None
    if args.write_errata is not None:  # checked before the derivations run (they take seconds)
        if args.write_errata:
            target = args.write_errata
        else:  # the checkout's docs/ERRATA.md; docs/ is made if the checkout has none yet
            target = str(errata_path(repository_root()))
            os.makedirs(os.path.dirname(target), exist_ok=True)
        check_output_target(target, what="--write-errata", suffixes=(".md",))
    result = rep.run_all()
    if target is not None:
        path = rep.write_errata(result, target)
        print(f"wrote {path}", file=sys.stderr)
    if args.json:
        print(strict_dumps(rep.to_json(result), indent=1))
    else:
        print(rep.render_table(result))
    return 0 if result.passed else 1
