"""The README and the user guide (``docs/``) name only commands, options and files that exist,
quote numbers only from the files they name, hold the FMUs' current variable tables, and build
into HTML with Sphinx without a warning."""
from __future__ import annotations

import argparse
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from hookload.cli import build_parser
from hookload.fmus.interface import markdown_tables

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
PAGES = [ROOT / "README.md", DOCS / "index.md", DOCS / "api.md", *sorted((DOCS / "guide").glob("*.md"))]
"""The pages written by hand; the reports under docs/ are written by the commands and tested with them."""

TRACKED_TOP = {"runner", "fmu_src", "docs", "scenarios", "tests", "benchmarks", "data", ".ci"}
"""The repository's top-level folders: a path in the docs that starts with one must exist."""
OUTPUTS = ("docs/_build/",)
"""Folders under a tracked one that the docs name as an output to write (ignored by git)."""

FENCE = re.compile(r"^```[^\n]*\n(.*?)^```", re.MULTILINE | re.DOTALL)
SPAN = re.compile(r"`([^`\n]+)`")
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")
DIRECTIVE = re.compile(r"^```\{(?:include|literalinclude)\}\s+(\S+)", re.MULTILINE)
PATH = re.compile(r"^\.?[\w.-]+(?:/[\w.*<>-]+)+/?$")
NUMBER = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?)(?:\s?(%)|(x)\b)?")
VERSION = re.compile(r"(?:Python|gcc|fmpy|libcosimpy|pythonfmu|FMI|SSP|WITSML|RP|Wine|qemu-user|glibc|MinGW-w64|section)"
                     r"\s+\d+(?:\.\d+)+|\d+\.\d+\.\d+")


def _page_id(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _split(text: str) -> tuple[str, list[str]]:
    """The page's prose (code blocks and code spans removed) and its code: every line of a fenced
    or indented block and every code span."""
    code = [line for block in FENCE.findall(text) for line in block.splitlines()]
    prose_lines = []
    for line in FENCE.sub("", text).splitlines():
        (code if line.startswith("    ") else prose_lines).append(line)
    prose = "\n".join(prose_lines)
    code += SPAN.findall(prose)
    return SPAN.sub(" ", prose), code


def _subparsers() -> dict[str, argparse.ArgumentParser]:
    parser = build_parser()
    action = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


def _commands(code: list[str]) -> list[str]:
    """Every `hookload ...` in the code, a trailing `# comment` cut."""
    found = []
    for line in code:
        line = line.strip()
        for start in re.finditer(r"(?:^|&& )(hookload \S.*?)(?=\s+#|\s+&&|$)", line):
            found.append(start.group(1).strip())
    return found


def _problems_of_command(command: str, whole_line: bool, commands: dict) -> list[str]:
    words = shlex.split(command)
    name = words[1]
    if name.startswith("-") or name.isupper():   # `hookload --help`, `hookload COMMAND --help`
        return []
    if name not in commands:
        return [f"`{command}`: no subcommand {name!r}"]
    sub = commands[name]
    unknown = [w.split("=")[0] for w in words[2:] if w.startswith("--") and w.split("=")[0] not in
               sub._option_string_actions]
    if unknown:
        return [f"`{command}`: hookload {name} has no option {', '.join(unknown)}"]
    if whole_line:
        try:
            sub.parse_args(words[2:])
        except SystemExit:
            return [f"`{command}`: does not parse (hookload {name} --help)"]
    return []


def test_every_command_the_docs_name_exists_with_its_options():
    commands = _subparsers()
    problems, count = [], 0
    for page in PAGES:
        text = page.read_text()
        blocks = [line for block in FENCE.findall(text) for line in block.splitlines()]
        blocks += [line for line in FENCE.sub("", text).splitlines() if line.startswith("    ")]
        spans = SPAN.findall(FENCE.sub("", text))
        for command in _commands(blocks):
            count += 1
            problems += [f"{_page_id(page)}: {p}" for p in _problems_of_command(command, True, commands)]
        for command in _commands(spans):
            count += 1
            problems += [f"{_page_id(page)}: {p}" for p in _problems_of_command(command, False, commands)]
    assert count > 40, f"only {count} commands found in the docs: the search proves nothing"
    assert not problems, "\n".join(problems)


def _named_files(page: Path) -> tuple[set[Path], list[str]]:
    """The files and folders a page names (links, includes, repository paths in code) and the
    problems: those that do not exist."""
    text = page.read_text()
    _, code = _split(text)
    named, problems = set(), []
    for target in LINK.findall(text) + DIRECTIVE.findall(text):
        if re.match(r"^[a-z]+:", target) or target.startswith("#"):
            continue
        path = (page.parent / target.split("#")[0]).resolve()
        (named.add(path) if path.exists() else problems.append(f"{_page_id(page)}: link {target} does not exist"))
    for token in (word for line in code for word in re.split(r"[\s=,;()\"']+", line)):
        token = token.rstrip(".:")
        if not PATH.match(token) or token.split("/")[0] not in TRACKED_TOP or "<" in token:
            continue
        if token.startswith(OUTPUTS):
            continue
        matches = list(ROOT.glob(token.rstrip("/"))) if "*" in token else [ROOT / token]
        if not matches or not all(m.exists() for m in matches):
            problems.append(f"{_page_id(page)}: {token} does not exist")
        named.update(m for m in matches if m.exists())
    return named, problems


def test_every_file_the_docs_name_exists():
    problems, count = [], 0
    for page in PAGES:
        named, page_problems = _named_files(page)
        count += len(named)
        problems += page_problems
    assert count > 60, f"only {count} files found in the docs: the search proves nothing"
    assert not problems, "\n".join(problems)


def _quoted_numbers(prose: str) -> list[str]:
    """The measured-looking numbers of a page's prose: decimals, percentages and ratios (12.5,
    3 %, 575x); versions of software and standards left out."""
    prose = VERSION.sub(" ", prose)
    numbers = []
    for match in NUMBER.finditer(prose):
        value, percent, times = match.groups()
        if "." in value or percent or times:
            numbers.append(value)
    return numbers


def test_the_numbers_the_docs_quote_are_in_the_files_they_name():
    """A number in a page's prose must appear in one of the files the page names (a report, a
    scenario, a recorded benchmark, the variable tables): the docs quote, they do not recall."""
    problems, count = [], 0
    for page in PAGES:
        prose, _ = _split(page.read_text())
        named, _ = _named_files(page)
        sources = "\n".join(path.read_text(errors="replace") for path in named if path.is_file()
                            and path.stat().st_size < 5_000_000)
        for number in _quoted_numbers(prose):
            count += 1
            if not re.search(rf"(?<![\d.]){re.escape(number)}(?![\d])", sources):
                problems.append(f"{_page_id(page)}: {number} is in none of the files it names")
    assert count > 10, f"only {count} numbers found in the docs: the search proves nothing"
    assert not problems, "\n".join(problems)


def test_a_number_from_memory_is_found_out(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("The batch takes 56.5 s and passes 97 % of its checks (`docs/lab_facts.md`).\n")
    assert _quoted_numbers(_split(page.read_text())[0]) == ["56.5", "97"]
    assert "56.5" not in (DOCS / "lab_facts.md").read_text()


def test_the_fmu_page_holds_the_current_variable_tables():
    included = (DOCS / "guide" / "fmu_variables.txt").read_text()
    assert included == markdown_tables() + "\n", "run `hookload variables > docs/guide/fmu_variables.txt`"
    assert "{include} fmu_variables.txt" in (DOCS / "guide" / "fmus.md").read_text()


def test_the_guide_builds_without_a_warning(tmp_path):
    pytest.importorskip("sphinx")
    pytest.importorskip("myst_parser")
    build = subprocess.run([sys.executable, "-m", "sphinx", "-E", "-q", "-W", "--keep-going", "-b", "html",
                            str(DOCS), str(tmp_path / "html")], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    for page in ("index", "guide/scenarios", "guide/fmus", "api", "validation/README", "field/README"):
        assert (tmp_path / "html" / f"{page}.html").is_file()
    api = (tmp_path / "html" / "api.html").read_text()
    assert "linearize_scenario" in api, "the API reference holds no docstring"
    index = (tmp_path / "html" / "index.html").read_text()
    assert "Run the laboratory batch" in index and "FMI 3.0" in index, "the index page holds the README"
    _look_at_the_guide(tmp_path / "html")


COLUMN = """() => {
  const body = document.querySelector('article, div.body'), style = getComputedStyle(body);
  const column = body.getBoundingClientRect();
  const text = body.clientWidth - parseFloat(style.paddingLeft) - parseFloat(style.paddingRight);
  const past = [];
  for (const element of document.querySelectorAll('article pre, article table, div.body pre, div.body table')) {
    let box = element;   // what is seen of it: the nearest box that scrolls, else the element itself
    while (box.parentElement && !['auto', 'scroll'].includes(getComputedStyle(box).overflowX)) {
      box = box.parentElement;
      if (box.matches('article, div.body')) { box = element; break; }
    }
    if (box.getBoundingClientRect().right > column.right + 12) { past.push(element.textContent.slice(0, 60)); }
    const cut = element.scrollWidth > element.clientWidth && box === element &&
                !['auto', 'scroll'].includes(getComputedStyle(element).overflowX);
    if (cut) { past.push("cut: " + element.textContent.slice(0, 60)); }
  }
  return {width: text, past: past};
}"""
"""In the page: the text column's width, and the code blocks and tables seen past its right edge
or cut at it (wider than their box, which does not scroll)."""


def _look_at_the_guide(html: Path) -> None:
    """The built guide in headless Chromium at 1600 px: a text column of at least 750 px (furo
    gives 810, Alabaster 660), and no code block or table cut or running past it (they scroll);
    screenshots in build/test-artefacts/."""
    import shutil

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("no Chromium on this machine (Debian package chromium; .ci/run installs it)")
    playwright = pytest.importorskip("playwright.sync_api", reason="Playwright is in the test extra")
    artefacts = ROOT / "build" / "test-artefacts"
    artefacts.mkdir(parents=True, exist_ok=True)
    with playwright.sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=chromium, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1600, "height": 1000})
        for name in ("index", "guide/field", "guide/monitor", "field/README"):
            page.goto((html / f"{name}.html").as_uri())
            page.wait_for_load_state("load")
            seen = page.evaluate(COLUMN)
            assert seen["width"] >= 750, f"{name}: the text column is {seen['width']:.0f} px of 1600"
            assert not seen["past"], f"{name}: past the text column: {seen['past']}"
            page.screenshot(path=str(artefacts / f"guide_{name.replace('/', '_')}.png"))
        browser.close()
