"""Every teaching notebook in ``notebooks/`` runs top to bottom in a fresh kernel of the installed package.

The notebooks are stored as jupytext percent-format ``.py`` files (diffable, no outputs in git). Each test
converts one of them with jupytext and executes it with nbclient in a new ``python3`` kernel started from
*this* interpreter (jupyter_client replaces the kernel spec's ``python`` by ``sys.executable``; a check cell
appended here confirms it and that the kernel imports the same ``oddgrowth`` as the tests). The working
directory of the kernel is a temporary folder (holding a copy of ``notebooks/data/``, the stored inputs), so
whatever a notebook writes stays there.

A test fails on any cell error (nbclient raises ``CellExecutionError`` with the traceback), on a notebook that
draws no figure (each must show at least one PNG), on a notebook left with stored outputs, and on one that leaves
files in the temporary folder once its kernel has exited (the kernel's ``TMPDIR`` is a folder of the test's own).
A notebook also runs as a plain script (``python notebooks/03_fitting.py``) from any directory: it finds its
stored inputs next to itself, not in the working directory.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import ipykernel  # noqa: F401  (the kernel the notebooks run in; part of the test extra)
import jupytext
import nbclient
import nbformat
import pytest

import oddgrowth

NOTEBOOK_DIR = Path(__file__).resolve().parent.parent / "notebooks"
NOTEBOOKS = sorted(NOTEBOOK_DIR.glob("[0-9][0-9]_*.py"))
#: seconds a single cell may take before the test fails (the slowest cell, an MD run, takes well under a minute)
CELL_TIMEOUT = 300
#: marker printed by the appended check cell
_MARKER = "NOTEBOOK-KERNEL-CHECK "

_CHECK_CELL = f"""\
import json as _json, sys as _sys
import oddgrowth as _og
print({_MARKER!r} + _json.dumps([_sys.executable, _og.__file__]))
"""


def _execute(path: Path, workdir: Path, tmpdir: Path):
    # the kernel runs in ``workdir``; notebooks read their inputs from ``data/`` next to them, as in Jupyter
    if (NOTEBOOK_DIR / "data").is_dir():
        shutil.copytree(NOTEBOOK_DIR / "data", workdir / "data")
    nb = jupytext.read(path)
    nb.cells.append(nbformat.v4.new_code_cell(_CHECK_CELL))
    client = nbclient.NotebookClient(
        nb, timeout=CELL_TIMEOUT, kernel_name="python3", resources={"metadata": {"path": str(workdir)}}
    )
    # figures go inline as PNG outputs: a backend forced by the environment (MPLBACKEND=Agg in CI) would hide them
    env = {key: value for key, value in os.environ.items() if key != "MPLBACKEND"}
    env["TMPDIR"] = str(tmpdir)  # whatever the notebook puts in the temporary folder must be gone at the end
    client.execute(env=env)
    return nb


def _outputs(nb, output_type=None):
    for cell in nb.cells:
        for out in cell.get("outputs", []):
            if output_type is None or out.get("output_type") == output_type:
                yield out


def test_there_are_at_least_four_notebooks():
    names = [p.name for p in NOTEBOOKS]
    for prefix in ("01_derivation", "02_solver", "03_fitting", "04_simulation"):
        assert any(n.startswith(prefix) for n in names), (prefix, names)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs_top_to_bottom(path, tmp_path):
    source = jupytext.read(path)
    assert not any(cell.get("outputs") for cell in source.cells if cell.cell_type == "code"), "outputs stored in git"
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    work = tmp_path / "work"
    work.mkdir()
    nb = _execute(path, work, tmpdir)
    assert sorted(p.name for p in tmpdir.iterdir()) == [], "the notebook left files in the temporary folder"
    # the kernel is this interpreter and imports the installed package the tests use
    lines = [line for out in _outputs(nb, "stream") for line in out.get("text", "").splitlines()]
    checks = [json.loads(line[len(_MARKER):]) for line in lines if line.startswith(_MARKER)]
    assert checks == [[sys.executable, oddgrowth.__file__]]
    # every notebook draws its figures
    images = [out for out in _outputs(nb) if "image/png" in out.get("data", {})]
    assert images, f"{path.name} drew no figure"


def test_the_fitting_notebook_finds_its_data_when_run_as_a_script_from_elsewhere(tmp_path):
    """``python notebooks/03_fitting.py`` from the repository root (or anywhere) reads ``notebooks/data/``.

    Only the opening cells run (up to the packing read back from its run): they are where the stored input is
    found; the rest is the nbclient test above. A missing input is a clear error, not an opaque
    ``CalledProcessError``.
    """
    path = NOTEBOOK_DIR / "03_fitting.py"
    cells = [cell.source for cell in jupytext.read(path).cells if cell.cell_type == "code"]
    upto = next(i for i, code in enumerate(cells) if "read_displacements" in code)
    code = "\n\n".join(cells[: upto + 1]) + "\nprint('READ', data.n)\n"
    runner = f"import matplotlib\nmatplotlib.use('Agg')\nexec(compile({code!r}, {str(path)!r}, 'exec'), " \
             f"{{'__file__': {str(path)!r}, '__name__': '__main__'}})\n"
    tmpdir = tmp_path / "tmp"
    tmpdir.mkdir()
    done = subprocess.run([sys.executable, "-c", runner], cwd=tmp_path, capture_output=True, text=True,
                          env={**os.environ, "TMPDIR": str(tmpdir)})
    assert done.returncode == 0, done.stderr
    assert "READ 600" in done.stdout
    assert list(tmpdir.iterdir()) == []  # the run's folder is removed at exit
