"""`oddgrowth derive`: JSON format, exit status, errata line numbers, docs/ERRATA.md freshness."""

import json
from pathlib import Path

import pytest
import sympy as sp

from oddgrowth import cli
from oddgrowth.derivations import checks, report

SEED = Path(__file__).resolve().parents[2] / "shared" / "seed" / report.SEED_NAME


@pytest.fixture(scope="module")
def full_report():
    return report.run_all()


def test_all_checks_pass_and_results_present(full_report):
    failed = [(c.name, c.detail) for c in full_report.checks if not c.passed]
    assert not failed
    assert full_report.passed
    assert set(report.REQUIRED_RESULTS) <= set(full_report.results)


def test_json_format(full_report):
    data = json.loads(json.dumps(report.to_json(full_report)))
    assert set(data) == {"checks", "errata", "results"}
    for c in data["checks"]:
        assert set(c) == {"name", "passed", "method", "seconds"} and c["method"] in ("symbolic", "numeric")
    for e in data["errata"]:
        assert set(e) == {"line", "paper", "correct", "evidence", "kind"} and e["kind"] in ("error", "ambiguity")
        assert isinstance(e["line"], int)
    names = {s.name for s in [sp.Symbol(n) for n in report.ALLOWED_SYMBOLS]}
    for key, text in data["results"].items():
        expr = eval(text, vars(sp))  # srepr round trip
        assert {s.name for s in expr.free_symbols} <= names, key
    assert eval(data["results"]["curvature"], vars(sp)) == sp.Symbol("R", positive=True) ** -2


def test_results_outside_allowed_symbols_are_refused(full_report):
    bad = report.Report((*full_report.steps, checks.Step("extra", results={"x": sp.Symbol("zeta")})), 0.0)
    with pytest.raises(ValueError, match="zeta"):
        report.to_json(bad)


@pytest.mark.skipif(not SEED.exists(), reason=f"paper source {SEED} not present (line numbers cannot be checked)")
def test_errata_anchors_stand_on_their_lines(full_report):
    lines = SEED.read_text().splitlines()
    for e in full_report.errata:
        assert e.anchor in lines[e.line - 1], (e.line, e.anchor)


def test_expected_errata_found(full_report):
    by_line = {e.line: e.kind for e in full_report.errata}
    for line, kind in {
        97: "ambiguity",
        105: "error",
        288: "ambiguity",
        351: "error",
        206: "error",
        317: "error",
        318: "error",
        325: "error",
        331: "error",
        338: "ambiguity",
        377: "error",
        402: "ambiguity",
        323: "ambiguity",  # the boundary condition (sliding wall, issue 10)
    }.items():
        assert by_line.get(line) == kind, line


def test_errata_markdown_is_up_to_date(full_report):
    checked_in = Path(__file__).resolve().parents[1] / "docs" / "ERRATA.md"
    assert checked_in.read_text() == report.errata_markdown(full_report), "run `oddgrowth derive --write-errata`"


def test_cli_json(capsys, full_report, monkeypatch):
    monkeypatch.setattr(report, "run_all", lambda: full_report)
    assert cli.main(["derive", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert len(data["checks"]) == len(full_report.checks)


def test_cli_table_and_failing_exit_status(capsys, full_report, monkeypatch):
    monkeypatch.setattr(report, "run_all", lambda: full_report)
    assert cli.main(["derive"]) == 0
    out = capsys.readouterr().out
    assert "checks passed" in out and "line 377" in out
    broken = checks.Step("broken")
    broken.symbolic_zero("deliberately wrong", lambda: sp.Integer(1))
    monkeypatch.setattr(report, "run_all", lambda: report.Report((*full_report.steps, broken), 0.0))
    assert cli.main(["derive"]) == 1
    assert "FAILED" in capsys.readouterr().out


def test_write_errata_to_a_given_path(tmp_path, full_report, monkeypatch):
    monkeypatch.setattr(report, "run_all", lambda: full_report)
    target = tmp_path / "E.md"
    assert cli.main(["derive", "--json", "--write-errata", str(target)]) == 0
    assert target.read_text() == report.errata_markdown(full_report)


def test_write_errata_default_is_the_checkout_of_the_working_directory(tmp_path, full_report, monkeypatch):
    monkeypatch.setattr(report, "run_all", lambda: full_report)
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "oddgrowth"\n')
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path / "sub")
    assert cli.main(["derive", "--json", "--write-errata"]) == 0
    assert (tmp_path / "docs" / "ERRATA.md").read_text() == report.errata_markdown(full_report)


def test_write_errata_outside_a_checkout_is_an_error(tmp_path, full_report, monkeypatch, capsys):
    monkeypatch.setattr(report, "run_all", lambda: full_report)
    (tmp_path / "pyproject.toml").write_text('[project]\nname = "something-else"\n')
    monkeypatch.chdir(tmp_path)
    assert cli.main(["derive", "--json", "--write-errata"]) == 2
    assert "not inside an oddgrowth repository checkout" in capsys.readouterr().err
    assert not (tmp_path / "docs").exists()
