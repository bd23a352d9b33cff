"""The install layout: one package, subpackages mapped from the top-level folders, no sympy in numerics."""

from __future__ import annotations

import json
import subprocess
import sys


def _python(code, tmp_path):
    # run from an empty folder so that the source tree is not on sys.path: only the install counts
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, timeout=60)


def test_subpackages_import_from_the_install(tmp_path):
    out = _python("import oddgrowth.theory, oddgrowth.numerics, oddgrowth.derivations, oddgrowth.paper_figs; "
                  "import oddgrowth.numerics.md; print(oddgrowth.numerics.__name__)", tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "oddgrowth.numerics"


def test_folders_are_not_installed_as_top_level_modules(tmp_path):
    for name in ("theory", "numerics", "derivations", "analysis", "experiments", "cli", "paper_figs"):
        out = _python(f"import {name}", tmp_path)
        assert out.returncode != 0 and "ModuleNotFoundError" in out.stderr, name


def test_numerics_does_not_import_sympy(tmp_path):
    out = _python("import sys, oddgrowth.numerics, oddgrowth.theory; import oddgrowth; oddgrowth.displacement; "
                  "print('sympy' in sys.modules)", tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_lazy_top_level_api(tmp_path):
    out = _python("import sys, oddgrowth; print('oddgrowth.numerics' in sys.modules); oddgrowth.solve; "
                  "print('oddgrowth.numerics' in sys.modules, 'scipy' in sys.modules); oddgrowth.solve([1.0], "
                  "kappa=0.026, theta=0.5, nu=0.35, R=450.0, r_out=75.0); print('scipy.special' in sys.modules)",
                  tmp_path)
    assert out.returncode == 0, out.stderr
    # the name loads the solver, the first call scipy.special (what a call needs, when it needs it)
    assert out.stdout.split() == ["False", "True", "False", "True"]


#: Modules that ``import oddgrowth, oddgrowth.numerics`` must not load: the heavy dependencies, and what
#: ``scipy.special`` drags in (numpy.testing -> unittest, importlib.metadata -> email, zipfile, csv; subprocess;
#: numpy.random -> secrets -> hashlib): together more than numpy's own import time.
NOT_AT_IMPORT = ("scipy", "scipy.special", "sympy", "mpmath", "matplotlib", "numba", "numpy.testing",
                 "numpy.random", "unittest", "importlib.metadata", "email", "subprocess", "hashlib", "zipfile",
                 "oddgrowth.analysis", "oddgrowth.cli", "oddgrowth.derivations", "oddgrowth.paper_figs")
#: what it may load beyond ``import numpy``: the standard library's small pieces the model and the solver use
#: (``__future__``: every module's ``from __future__ import annotations``; numpy 2.4 no longer imports it)
BEYOND_NUMPY = ("__future__", "cmath", "copy", "dataclasses", "numpy.polynomial")


def _loaded(code, tmp_path):
    import json

    out = _python(code + "; import json, sys; print(json.dumps(sorted(sys.modules)))", tmp_path)
    assert out.returncode == 0, out.stderr
    return set(json.loads(out.stdout.splitlines()[-1]))


def test_import_loads_no_heavy_module(tmp_path):
    """A regression guard without timing: the modules behind the import cost are not loaded at import."""
    loaded = _loaded("import oddgrowth, oddgrowth.numerics, oddgrowth.theory", tmp_path)
    assert not loaded & set(NOT_AT_IMPORT), sorted(loaded & set(NOT_AT_IMPORT))
    numpy_alone = _loaded("import numpy", tmp_path) - {"json", "json.decoder", "json.scanner", "json.encoder"}
    extra = {m for m in loaded - numpy_alone if not m.startswith("oddgrowth") and not m.startswith("json")}
    assert all(m.split(".")[0] in BEYOND_NUMPY or m.startswith(BEYOND_NUMPY) for m in extra), sorted(extra)


#: What printing a verb's help may load.  ``simulate --help`` prints the library's own defaults (``dt``, ``f_tol``, the
#: engines' relaxers...: read from ``SimulationParameters`` and the engines' capabilities, never retyped in the CLI),
#: and those live in the MD modules, which need numpy; nothing needs scipy or sympy to print any help.
HELP_MAY_LOAD = {"simulate": {"numpy"}}


def test_help_imports_no_numpy(tmp_path):
    """``oddgrowth --help`` (and every verb's) builds the parser only: no numpy, no scipy (but see HELP_MAY_LOAD)."""
    for argv in (["--help"], ["solve", "--help"], ["fit", "--help"], ["simulate", "--help"]):
        code = ("import atexit, sys; atexit.register(lambda: print(sorted(m for m in ('numpy', 'scipy', 'sympy') "
                f"if m in sys.modules))); from oddgrowth.cli import main; main({argv!r})")
        out = _python(code, tmp_path)
        assert out.returncode == 0 and "usage: oddgrowth" in out.stdout, out.stderr
        loaded = set(json.loads(out.stdout.strip().splitlines()[-1].replace("'", '"')))
        assert loaded <= HELP_MAY_LOAD.get(argv[0], set()), (argv, sorted(loaded))


def test_simulate_help_shows_the_librarys_defaults(tmp_path):
    """Why ``simulate --help`` may load numpy: it prints the values of the library (here ``dt`` and ``f_tol``)."""
    from oddgrowth.numerics.md.parameters import SimulationParameters

    out = _python("from oddgrowth.cli import main; main(['simulate', '--help'])", tmp_path)
    assert out.returncode == 0, out.stderr
    text = " ".join(out.stdout.split())
    assert f"{SimulationParameters.dt:g}" in text and f"{SimulationParameters.f_tol:g}" in text


def test_public_names_are_the_lazy_exports():
    import oddgrowth

    assert sorted(oddgrowth.__all__) == sorted(oddgrowth._EXPORTS)
    for name in oddgrowth.__all__:
        assert getattr(oddgrowth, name) is not None


def test_no_folder_in_the_repository_root_shadows_the_package():
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    assert not (root / "oddgrowth").exists()
    out = subprocess.run([sys.executable, "-c", "import oddgrowth.theory, oddgrowth.cli; print('ok')"],
                         capture_output=True, text=True, cwd=root, timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == "ok", out.stderr


def test_every_source_package_is_declared_in_pyproject():
    """An undeclared subpackage is silently missing from a regular (non-editable) install."""
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    text = (root / "pyproject.toml").read_text()  # (tomllib is 3.11+; the project supports 3.10)
    packages = re.findall(r'^    "(oddgrowth[\w.]*)",$', text.split("packages = [", 1)[1].split("]", 1)[0], re.M)
    block = text.split("[tool.setuptools.package-dir]", 1)[1].split("\n[", 1)[0]
    declared = dict(re.findall(r'^"(oddgrowth[\w.]*)" = "([\w/]+)"$', block, re.M))
    assert packages and sorted(declared) == sorted(packages)
    folders = {str(p.parent.relative_to(root)) for p in root.glob("**/__init__.py")
               if not {".venv", ".venv-editable", "build", "tests", "benchmarks", "notebooks"} & set(p.parts)
               and not any(part.startswith(".") for part in p.relative_to(root).parts)}
    assert folders == set(declared.values())
