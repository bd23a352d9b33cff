"""Time each derivation step of ``oddgrowth derive`` (cold, fresh interpreter per repetition).

Run: ``python benchmarks/bench_derive.py [--repeats N]``; writes the
``bench_derive`` section of BENCHMARKS.md.  Each repetition runs in a fresh
Python process so that sympy's caches and our ``lru_cache``-d builders start
empty, as they do for a user running ``oddgrowth derive`` once.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _report import machine_line, write_section

CHILD = r"""
import json, time
t0 = time.perf_counter()
from oddgrowth.derivations import report, codegen
out = {"import": time.perf_counter() - t0}
steps = []
for name, derive in report.STEPS.items():
    t = time.perf_counter(); step = derive(); out[name] = time.perf_counter() - t
    steps.append(step)
rep = report.Report(tuple(steps), 0.0)
t = time.perf_counter(); report.to_json(rep); report.errata_markdown(rep)
out["report (json + errata)"] = time.perf_counter() - t
t = time.perf_counter(); codegen.render(); out["codegen render (warm caches)"] = time.perf_counter() - t
out["checks"] = len(rep.checks); out["passed"] = rep.passed
print(json.dumps(out))
"""


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    runs, walls = [], []
    for _ in range(args.repeats):
        out = subprocess.run([sys.executable, "-c", CHILD], capture_output=True, text=True, check=True)
        runs.append(json.loads(out.stdout))
        cli = subprocess.run(
            [sys.executable, "-c", "import time,subprocess,sys; t=time.perf_counter(); "
             "r=subprocess.run([sys.executable,'-m','oddgrowth','derive'],capture_output=True); "
             "print(time.perf_counter()-t, r.returncode)"],
            capture_output=True, text=True, check=True,
        )
        wall, rc = cli.stdout.split()
        walls.append((float(wall), int(rc)))
    keys = [k for k in runs[0] if k not in ("checks", "passed")]
    lines = [
        "## bench_derive: `oddgrowth derive` per derivation step",
        "",
        f"Command: `python benchmarks/bench_derive.py --repeats {args.repeats}` (each repetition a fresh interpreter).",
        machine_line(),
        f"{runs[0]['checks']} checks, all passed: {all(r['passed'] for r in runs)}; budget: whole command < 60 s.",
        "",
        "| step | median s | min s | max s |",
        "|---|---:|---:|---:|",
    ]
    for k in keys:
        vals = [r[k] for r in runs]
        lines.append(f"| {k} | {statistics.median(vals):.2f} | {min(vals):.2f} | {max(vals):.2f} |")
    w = [x for x, _ in walls]
    lines.append(f"| **`oddgrowth derive` wall clock (process start to exit)** | {statistics.median(w):.2f} | "
                 f"{min(w):.2f} | {max(w):.2f} |")
    lines.append("")
    lines.append(f"Exit status of `oddgrowth derive`: {sorted({rc for _, rc in walls})}.")
    text = "\n".join(lines)
    write_section("bench_derive", text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
