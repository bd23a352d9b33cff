"""Stand-ins for the interpreter of a sweep's subprocesses (tests/test_sweep*.py, tests/test_reproduce.py).

:data:`FAKE_INTERPRETER` is an executable script the sweep runs as ``python -m oddgrowth VERB ...``: it
records its arguments (one JSON list a line in ``$ODDGROWTH_TEST_ARGV``) and, for ``simulate``, writes a
complete run file of random disks at once (no MD; the file's parameters are those of its command line; with
``--growth`` it records the field as simulate does, without it it has no growth keys, as an older simulate's), for
``fit`` runs the real fit (``$FAKE_FIT=real``), prints a real fit document made beforehand (``$FAKE_FIT=canned``:
``$FAKE_FIT_DOCS/fit<number of inputs>.json``), blocks in an ensemble fit after a partial output
(``$FAKE_FIT=block``: it says so in ``$MARKER_DIR/fit.blocked`` and waits for a signal) or prints an empty fit
document.  :func:`fake_interpreter`
writes it into a folder and returns it with a reader of the recorded calls.
"""

from __future__ import annotations

import json
import os
import sys

#: The job document a sweep's worker gets on stdin (experiments/sweeps/worker.py), read back as the ``oddgrowth VERB``
#: command line it stands for (what a sweep ran before issue 29), so that the fakes and the tests read its options.
JOB_AS_ARGV = """
def job_as_argv(doc):
    if doc["kind"] == "fit":
        return ["fit", *doc["inputs"], "--json"]
    from dataclasses import fields
    from oddgrowth.experiments.sweeps.spec import RELAXER_FIELDS, RELAXER_FLAGS, simulate_defaults
    from oddgrowth.theory.growth import FIELDS
    p = json.loads(doc["parameters"])
    argv = ["simulate", "--N", str(p["N"]), "--pressure", repr(float(p["pressure"])), "--seed", str(p["seed"])]
    growth = dict(p.get("growth") or {{}})
    if not growth or "R" in {{f.name for f in fields(FIELDS[growth["name"]])}}:
        argv += ["--R-ratio", repr(float(p["R_ratio"]))]
    if growth:
        name = growth.pop("name")
        argv += ["--growth", name]
        defaults = {{f.name: f.default for f in fields(FIELDS[name])}}
        for key, value in growth.items():
            if key != "R" and value != defaults.get(key):
                argv += ["--" + key.replace("_", "-"), repr(float(value)) if isinstance(value, float) else str(value)]
    argv += ["--growth-exponent", repr(float(p["growth_exponent"])), "--out", doc["out"], "--resume"]
    engine = p.get("engine", "numpy")
    if engine != "numpy":
        argv += ["--engine", engine, "--np", str(p.get("mpi_ranks", 1))]
    defaults = simulate_defaults(engine)
    for key in RELAXER_FIELDS:
        if p.get(key, defaults[key]) != defaults[key]:
            value = p[key]
            argv += [RELAXER_FLAGS[key], repr(float(value)) if isinstance(value, float) else str(value)]
    if doc.get("initial") is not None:
        argv += ["--initial", doc["initial"]]
    return argv
"""

FAKE_INTERPRETER = """#!{python}
import json, os, sys
job = json.load(sys.stdin)
""" + JOB_AS_ARGV + """
argv = job_as_argv(job)
with open(os.environ["ODDGROWTH_TEST_ARGV"], "a") as fh:
    fh.write(json.dumps(argv) + "\\n")
if argv[0] == "fit":
    mode = os.environ.get("FAKE_FIT")
    inputs = [a for a in argv[1:] if a.endswith(".npz")]
    if mode == "real":
        from oddgrowth.experiments.sweeps.worker import run_job
        sys.exit(run_job(job))
    if mode == "canned":  # a real fit document made beforehand, by the number of inputs (fit1.json, fit2.json, ...)
        with open(os.path.join(os.environ["FAKE_FIT_DOCS"], f"fit{{len(inputs)}}.json")) as fh:
            sys.stdout.write(fh.read())
        sys.exit(0)
    if mode == "block" and len(inputs) > 1:  # an ensemble fit: a partial output, then wait to be stopped
        sys.stdout.write('{{"samples": [')
        sys.stdout.flush()
        marker = os.path.join(os.environ["MARKER_DIR"], "fit")
        with open(marker + ".tmp", "w") as fh:
            json.dump({{"pid": os.getpid(), "inputs": inputs}}, fh)
        os.replace(marker + ".tmp", marker + ".blocked")
        import signal
        while True:
            signal.pause()
    print("{{}}")
    sys.exit(0)
import numpy as np
opt = {{argv[i]: argv[i + 1] for i in range(1, len(argv) - 1) if argv[i].startswith("--")}}
n, seed, r_out = int(opt["--N"]), int(opt["--seed"]), 10.0
rng = np.random.default_rng(seed)
r, t = r_out * np.sqrt(rng.uniform(0, 1, n)), rng.uniform(0, 2 * np.pi, n)
before = np.stack([r * np.cos(t), r * np.sin(t)], 1)
after = before + rng.normal(0, 1e-3, before.shape)
ratio = float(opt.get("--R-ratio", "nan"))
growth = {{}}
if "--growth" in opt:  # a field given: recorded as simulate records it (without --growth: a file of an older simulate)
    from oddgrowth.theory.growth import field_from_dict
    doc = {{"name": opt["--growth"], **{{k[2:].replace("-", "_"): float(v) for k, v in opt.items()
                                       if k in ("--amplitude", "--width", "--r-in", "--delta")}}}}
    if doc["name"] == "sphere":
        doc["R"] = ratio * r_out
    field = field_from_dict(doc)
    growth = {{"growth": np.str_(field.name), "growth_json": np.str_(field.to_json())}}
np.savez(opt["--out"], positions_before=before, positions_after=after, converged_before=True, converged_after=True,
         N=n, seed=seed, pressure_target=float(opt["--pressure"]), R_ratio=ratio,
         growth_exponent=float(opt["--growth-exponent"]), r_out=r_out, R=ratio * r_out,
         center=np.zeros(2), radii_before=np.full(n, 0.5), radii_after=np.full(n, 0.51),
         pressure_before=float(opt["--pressure"]), pressure_after=float(opt["--pressure"]), **growth)
"""


def fake_interpreter(folder, *, real_fit: bool = False, fit: str | None = None):
    """``(python, env, calls)``: the stand-in interpreter in ``folder``, the environment it needs, and a
    function giving the argument lists it recorded so far (``calls(verb)``: those of one verb).

    ``fit`` is the fits' ``$FAKE_FIT`` (``"real"``, ``"canned"``, ``"block"``; default ``"real"`` with
    ``real_fit``, else ``"empty"``); ``canned`` and ``block`` need more of the environment (see the module)."""
    python = os.path.join(folder, "python")
    with open(python, "w") as fh:
        fh.write(FAKE_INTERPRETER.format(python=sys.executable))
    os.chmod(python, 0o755)
    record = os.path.join(folder, "argv.jsonl")
    env = {**os.environ, "ODDGROWTH_TEST_ARGV": record, "FAKE_FIT": fit or ("real" if real_fit else "empty")}

    def calls(verb: str | None = None) -> list[list[str]]:
        if not os.path.exists(record):
            return []
        with open(record) as fh:
            argvs = [json.loads(line) for line in fh]
        return [a for a in argvs if verb is None or a[0] == verb]

    return python, env, calls


#: A simulate child that stops right after its first checkpoint and waits for a signal, so it cannot finish
#: before the test signals the sweep.  It tells the test by ``$MARKER_DIR/child.checkpointed`` (JSON: its pid
#: and checkpoint) and, once signalled, records in ``child.signalled`` whether its parent was still alive then
#: (stopped by the sweep) or not (the kernel's parent-death signal); then it ends as simulate does on SIGTERM.
BLOCKING_CHILD = """#!{python}
import json, os, signal, sys
parent = os.getppid()
job = json.load(sys.stdin)
if job["kind"] == "simulate":
    from oddgrowth.numerics.md import protocol
    real_save, first = protocol.save_checkpoint, [True]


    def save_then_wait(path, run):
        real_save(path, run)
        if not first:  # the checkpoint written on the way out
            return
        first.clear()
        marker = os.path.join(os.environ["MARKER_DIR"], "child")
        with open(marker + ".tmp", "w") as fh:
            json.dump({{"pid": os.getpid(), "checkpoint": os.path.abspath(path)}}, fh)
        os.replace(marker + ".tmp", marker + ".checkpointed")
        try:
            while True:
                signal.pause()
        finally:
            with open(marker + ".signalled", "w") as fh:
                json.dump({{"parent_alive": os.getppid() == parent}}, fh)

    protocol.save_checkpoint = save_then_wait
from oddgrowth.experiments.sweeps.worker import run_job, _terminated
signal.signal(signal.SIGTERM, _terminated)
sys.exit(run_job(job))
"""

#: Runs ``oddgrowth ARGS`` in this process with :data:`BLOCKING_CHILD` (``$BLOCKING_CHILD``) as the interpreter of
#: its subprocesses.
SWEEP_DRIVER = """import os, sys
sys.executable = os.environ["BLOCKING_CHILD"]
from oddgrowth.cli import main
sys.exit(main(sys.argv[1:]))
"""


def blocking_sweep(folder):
    """``(driver, env)``: a script running ``oddgrowth`` whose simulate children block after their first
    checkpoint (:data:`BLOCKING_CHILD`), and the environment it needs; markers go to ``folder``."""
    child = os.path.join(folder, "blocking-python")
    with open(child, "w") as fh:
        fh.write(BLOCKING_CHILD.format(python=sys.executable))
    os.chmod(child, 0o755)
    driver = os.path.join(folder, "driver.py")
    with open(driver, "w") as fh:
        fh.write(SWEEP_DRIVER)
    return driver, {**os.environ, "BLOCKING_CHILD": child, "MARKER_DIR": os.fspath(folder)}
