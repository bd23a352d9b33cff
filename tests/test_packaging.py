"""The install layout: one package, subpackages mapped from the top-level folders, no sympy in numerics."""

from __future__ import annotations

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
    for name in ("theory", "numerics", "derivations", "analysis", "cli", "paper_figs"):
        out = _python(f"import {name}", tmp_path)
        assert out.returncode != 0 and "ModuleNotFoundError" in out.stderr, name


def test_numerics_does_not_import_sympy(tmp_path):
    out = _python("import sys, oddgrowth.numerics, oddgrowth.theory; import oddgrowth; oddgrowth.displacement; "
                  "print('sympy' in sys.modules)", tmp_path)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "False"


def test_lazy_top_level_api(tmp_path):
    out = _python("import sys, oddgrowth; print('scipy' in sys.modules); oddgrowth.solve; "
                  "print('scipy' in sys.modules, sorted(oddgrowth.__all__)[:3])", tmp_path)
    assert out.returncode == 0, out.stderr
    first, second = out.stdout.strip().splitlines()
    assert first == "False" and second.startswith("True")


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
