"""README.md and docs/: the README is short, every command in it runs as written, links resolve, no history.

* The README is at most :data:`MAX_README_LINES` lines and defines the symbols (``kappa_e``, ``kappa_o``).
* Its "Quick start" has exactly two commands (install and run the demo; install the test extras and run the
  tests), and ``.ci/run`` runs each of them verbatim.
* Every other fenced ``bash`` and ``python`` block of the README runs as written, in order, in one temporary
  folder, with the installed ``oddgrowth`` (whatever a command needs is made by an earlier command of the
  README). A block that needs the user's own files is preceded by :data:`SKIP_MARKER`; there are at most
  :data:`MAX_SKIPPED_COMMANDS` such commands. The files the commands name as outputs (``--out``, ``--plot``,
  ``--csv``) exist afterwards.
* Every relative link of README.md and docs/*.md resolves to a file of the repository (and an ``#anchor`` to a
  heading of a Markdown target).
* The user docs (README.md, docs/*.md but the generated ERRATA.md) hold no development history: no issue
  numbers, commit hashes, dates, "previously", "now".
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import pytest

from oddgrowth.numerics.md import output

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
CI_RUN = ROOT / ".ci" / "run"
#: the README's length limit (the project's rule: the README gets to the point; the rest lives in docs/)
MAX_README_LINES = 200
#: the comment line, right before a fenced block, that excludes the block from being run (it needs the user's files)
SKIP_MARKER = "<!-- readme-test: skip (needs your own files) -->"
#: at most this many commands may be excluded: the README's examples are meant to run as written
MAX_SKIPPED_COMMANDS = 3
#: the heading of the two install commands (run by .ci/run, not here)
QUICK_START = "## Quick start"
#: generated from the derivations (line numbers of the paper's source), not user prose
GENERATED_DOCS = {"ERRATA.md"}
#: development history that user docs must not hold: (pattern, what it is)
HISTORY = [
    (re.compile(r"\bissues?\s*#?\s*\d+", re.IGNORECASE), "an issue number"),
    (re.compile(r"\bissue\s*#", re.IGNORECASE), "an issue reference"),
    (re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*[0-9])[0-9a-f]{7,40}\b"), "a commit-hash-like token"),
    (re.compile(r"\bcommits?\b", re.IGNORECASE), "a commit"),
    (re.compile(r"\b\d{4}-\d{2}-\d{2}\b"), "a date"),
    (re.compile(r"\b(?:previously|wave|this session|earlier versions?|now)\b", re.IGNORECASE), "a history word"),
]


@dataclass(frozen=True)
class Block:
    """One fenced code block of a Markdown file."""

    language: str
    body: str
    line: int  # 1-based line of the opening fence
    section: str  # the last ``## `` heading above it
    skipped: bool  # preceded by SKIP_MARKER


def fenced_blocks(text: str) -> list[Block]:
    """The fenced blocks of ``text``, in order."""
    blocks: list[Block] = []
    lines = text.splitlines()
    section, previous = "", ""
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            language, start, body = line[3:].strip(), i + 1, []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                body.append(lines[i])
                i += 1
            assert i < len(lines), f"unclosed fence at line {start}"
            blocks.append(Block(language, "\n".join(body) + "\n", start, section, previous.strip() == SKIP_MARKER))
        elif line.startswith("## "):
            section = line
        if line.strip():
            previous = line
        i += 1
    return blocks


def commands(block: Block) -> list[str]:
    """The commands of a bash block: its non-comment lines, continuation lines joined."""
    joined = block.body.replace("\\\n", " ")
    return [line for line in joined.splitlines() if line.strip() and not line.lstrip().startswith("#")]


def readme_blocks() -> list[Block]:
    return fenced_blocks(README.read_text())


def user_docs() -> list[Path]:
    return [README, *sorted(p for p in DOCS.glob("*.md") if p.name not in GENERATED_DOCS)]


def test_readme_is_short():
    n = len(README.read_text().splitlines())
    assert n <= MAX_README_LINES, f"README.md has {n} lines, more than {MAX_README_LINES}: move detail to docs/"


def test_readme_defines_the_symbols():
    text = README.read_text()
    for definition in ("kappa_e = kappa cos theta", "kappa_o = kappa sin theta", "lam = (1 + nu)/(1 - nu)",
                       "radius of the container"):
        assert definition in text, definition


def test_quick_start_has_two_commands_and_ci_runs_them_verbatim():
    quick = [b for b in readme_blocks() if b.section == QUICK_START]
    assert [b.language for b in quick] == ["bash", "bash"], "Quick start: exactly two bash blocks"
    lines = [commands(b) for b in quick]
    assert [len(c) for c in lines] == [1, 1], "Quick start: one command per block"
    demo, tests = lines[0][0], lines[1][0]
    assert "pip install . " in demo and demo.endswith("oddgrowth demo"), demo
    assert '".[test' in tests and tests.endswith("pytest"), tests
    ci_lines = [line.strip() for line in CI_RUN.read_text().splitlines() if not line.lstrip().startswith("#")]
    for command in (demo, tests):  # the line may add "|| exit 1" (set -e does not stop inside an && list)
        assert any(line in (command, f"{command} || exit 1") for line in ci_lines), \
            f".ci/run does not run the README's Quick-start command verbatim: {command}"


def test_few_readme_commands_are_excluded_and_only_by_the_marker():
    text = README.read_text()
    skipped = [b for b in readme_blocks() if b.skipped]
    assert text.count(SKIP_MARKER) == len(skipped), "a skip marker must stand right before a fenced block"
    n = sum(len(commands(b)) for b in skipped)
    assert 0 < n <= MAX_SKIPPED_COMMANDS, f"{n} README commands excluded from running (at most {MAX_SKIPPED_COMMANDS})"
    assert all(b.language == "bash" for b in skipped)


def _runnable() -> list[Block]:
    return [b for b in readme_blocks()
            if b.language in ("bash", "python") and not b.skipped and b.section != QUICK_START]


def test_every_readme_command_runs_as_written(tmp_path):
    blocks = _runnable()
    assert sum(b.language == "bash" for b in blocks) >= 3 and any(b.language == "python" for b in blocks)
    env = dict(os.environ, MPLBACKEND="Agg")
    env["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), env.get("PATH", "")])
    outputs: list[str] = []
    for block in blocks:
        if block.language == "bash":
            argv = ["bash", "-euo", "pipefail", "-c", block.body]
            for command in commands(block):
                outputs += re.findall(r"--(?:out|plot|csv)[ =](\S+)", command)
        else:
            argv = [sys.executable, "-c", block.body]
        done = subprocess.run(argv, cwd=tmp_path, env=env, capture_output=True, text=True)
        where = f"README.md line {block.line} ({block.section})"
        assert done.returncode == 0, f"{where} failed ({done.returncode}):\n{block.body}\n{done.stderr[-3000:]}"
        assert "Traceback" not in done.stderr, f"{where}:\n{done.stderr[-3000:]}"
    assert outputs, "the README's examples write no file to check"
    for name in outputs:
        assert (tmp_path / name).exists(), f"README: {name} was not written"


# --- links --------------------------------------------------------------------------------------------------

_LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")


def _prose(text: str) -> str:
    """``text`` without fenced blocks and inline code (links there are not links)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.MULTILINE | re.DOTALL)
    return re.sub(r"`[^`\n]*`", "", text)


def _slug(heading: str) -> str:
    """GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens."""
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def _anchors(path: Path) -> set[str]:
    text = re.sub(r"^```.*?^```", "", path.read_text(), flags=re.MULTILINE | re.DOTALL)
    return {_slug(m.group(1)) for m in re.finditer(r"^#+\s+(.*)$", text, flags=re.MULTILINE)}


def _links(path: Path) -> list[str]:
    return [t for t in _LINK.findall(_prose(path.read_text())) if not re.match(r"[a-z]+:", t)]


@pytest.mark.parametrize("path", user_docs() + [DOCS / name for name in sorted(GENERATED_DOCS)],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(path):
    links = _links(path)
    for link in links:
        target, _, anchor = link.partition("#")
        resolved = (path.parent / target).resolve() if target else path
        assert resolved.is_relative_to(ROOT), f"{path.name}: {link} leaves the repository"
        assert resolved.exists(), f"{path.name}: {link} does not resolve ({resolved})"
        if anchor and resolved.suffix == ".md":
            assert anchor in _anchors(resolved), f"{path.name}: {link}: no heading #{anchor} in {resolved.name}"


def test_the_link_checker_sees_links_and_a_broken_one(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n[ok](page.md#title) [code `x`](page.md) `[not](a link)`\n"
                    "```\n[inside](a block)\n```\n[web](https://example.org)\n[broken](missing.md)\n")
    assert _links(page) == ["page.md#title", "page.md", "missing.md"]
    assert _anchors(page) == {"title"}
    assert _slug("Packings for `simulate --initial`") == "packings-for-simulate---initial"


def test_the_readme_links_every_docs_page():
    linked = {(README.parent / t.partition("#")[0]).resolve() for t in _links(README)}
    index = {(DOCS / t.partition("#")[0]).resolve() for t in _links(DOCS / "README.md")}
    for page in DOCS.glob("*.md"):
        assert page.resolve() in index or page.name == "README.md", f"docs/README.md does not link {page.name}"
    assert (DOCS / "README.md").resolve() in linked


# --- no development history -----------------------------------------------------------------------------------

@pytest.mark.parametrize("path", user_docs(), ids=lambda p: str(p.relative_to(ROOT)))
def test_user_docs_hold_no_development_history(path):
    found = [f"{path.name}:{number}: {what}: {match.group(0)!r}"
             for number, line in enumerate(path.read_text().splitlines(), start=1)
             for pattern, what in HISTORY for match in pattern.finditer(line)]
    assert not found, "\n".join(found)


def test_the_history_patterns_catch_history():
    history = ["fixed in issue 27", "see issue #5", "commit 82705c2", "on 2026-12-17", "before, now faster",
               "the previous wave"]
    for text in history:
        assert any(p.search(text) for p, _ in HISTORY), text
    for text in ("kappa r_out^2 = 1e6", "2.2e-16", "committed outputs", "the 40-digit oracle", "SHA-256"):
        assert not any(p.search(text) for p, _ in HISTORY), text


# --- the formats page ---------------------------------------------------------------------------------------

def test_formats_page_names_every_output_key():
    text = (DOCS / "formats.md").read_text()
    missing = [key for key in output.OUTPUT_KEYS if f"`{key}`" not in text]
    assert not missing, f"docs/formats.md does not describe the output NPZ keys {missing}"

