"""The README and the documentation site show real output: every console session in
``README.md`` and in every ``docs/*.md`` page is re-run here (see ``tests/readme_tour.py``;
``python docs/update_readme.py`` refreshes the outputs)."""

from __future__ import annotations

import doctest
import os
import re
from pathlib import Path

import pytest

from tests.readme_tour import ROOT, Session, compare, run_session, sessions

PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
SESSIONS: list[tuple[Path, Session]] = [
    (page, s) for page in PAGES for s in sessions(page.read_text("utf-8"))]


def test_every_command_has_a_tour() -> None:
    from fsmcheck.cli.main import build_parser

    shown = {c.text.split()[1] for _, s in SESSIONS for c in s.commands
             if c.text.startswith("fsmcheck ")}
    sub = next(a for a in build_parser()._actions if a.dest == "command")
    missing = set(sub.choices) - shown  # type: ignore[arg-type]
    assert not missing, f"commands with no example in the documentation: {sorted(missing)}"


@pytest.mark.parametrize(
    "page, session", SESSIONS,
    ids=[f"{p.relative_to(ROOT)}: {s.title}" for p, s in SESSIONS])
def test_console_output_is_current(page: Path, session: Session) -> None:
    actual = run_session(session)
    for command, out in zip(session.commands, actual, strict=True):
        assert "Traceback" not in "\n".join(out)
        assert compare(command.expected, out), (
            f"{page.relative_to(ROOT)}\n$ {command.text}\nexpected:\n"
            + "\n".join(command.expected) + "\nactual:\n" + "\n".join(out)
            + "\n(run: python docs/update_readme.py)")


def test_readme_shows_the_traffic_light_as_it_is() -> None:
    readme = (ROOT / "README.md").read_text("utf-8")
    assert (ROOT / "specs" / "traffic_light.fsm").read_text("utf-8") in readme


def test_readme_fits_a_first_hour() -> None:
    """The README is what a newcomer's first hour needs; the tours live in docs/."""
    readme = (ROOT / "README.md").read_text("utf-8")
    assert len(readme.splitlines()) < 300
    for name in ("pip install -e . && fsmcheck check specs/",
                 "pip install -e '.[test]' && python -m pytest"):
        assert name in readme


def test_every_page_is_in_the_site_navigation() -> None:
    nav = (ROOT / "mkdocs.yml").read_text("utf-8")
    pages = {p.name for p in (ROOT / "docs").glob("*.md")}
    missing = {p for p in pages if f" {p}" not in nav}
    assert not missing, f"pages missing from mkdocs.yml's nav: {sorted(missing)}"


_PYCON = re.compile(r"^```pycon\n(.*?)^```", re.S | re.M)


def test_python_api_examples_run() -> None:
    """docs/api.md's ``pycon`` blocks, as one doctest run from the repository's root."""
    page = ROOT / "docs" / "api.md"
    text = "\n".join(m.group(1) for m in _PYCON.finditer(page.read_text("utf-8")))
    assert text.count(">>>") > 10
    test = doctest.DocTestParser().get_doctest(text, {}, "docs/api.md", str(page), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS)
    collect = _Lines()
    cwd = os.getcwd()
    os.chdir(ROOT)
    try:
        runner.run(test, out=collect)
    finally:
        os.chdir(cwd)
    assert runner.failures == 0, "".join(collect.lines)


class _Lines:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def __call__(self, text: str) -> None:
        self.lines.append(text)
