"""check: files that fail to load are in the JSON (``errors``), and a run with no check
line exits 4 in every format (issue 14 item 9, docs/cli.md)."""

from __future__ import annotations

import json
import xml.dom.minidom
from pathlib import Path

import pytest

from .console import fsmcheck

GOOD = "machine M {\n input a\n initial s\n s -> s when a\n s -> s else\n" \
       " check deterministic\n}\n"
NO_CHECKS = "machine N {\n initial s\n s -> s\n}\n"
SYNTAX = "machine B {\n initial s\n s -> \n}\n"  # 3:7: missing target
SEMANTIC = "machine C {\n initial s\n s -> t when nope\n s -> s when alsonope\n}\n"


@pytest.fixture
def specs(tmp_path: Path) -> Path:
    for name, text in [("good", GOOD), ("nochecks", NO_CHECKS), ("syntax", SYNTAX),
                       ("semantic", SEMANTIC)]:
        (tmp_path / f"{name}.fsm").write_text(text)
    return tmp_path


def test_json_lists_every_error_with_its_position(specs: Path) -> None:
    proc = fsmcheck("check", "--format", "json", "good.fsm", "syntax.fsm", "semantic.fsm",
                    "missing.fsm", cwd=specs)
    assert proc.returncode == 2
    data = json.loads(proc.stdout)
    assert data["summary"] == {"holds": 1, "fails": 0, "unknown": 0}
    assert [r["file"] for r in data["results"]] == ["good.fsm"]
    errors = [(e["file"], e["line"], e["col"], e["message"]) for e in data["errors"]]
    assert errors == [
        ("missing.fsm", None, None, "no such file or directory"),
        ("syntax.fsm", 3, 7, "missing target state after '->'"),
        ("semantic.fsm", 3, 14, "undeclared signal 'nope' in C"),
        ("semantic.fsm", 4, 14, "undeclared signal 'alsonope' in C"),
    ]
    assert all(set(e) <= {"file", "line", "col", "message", "hint"} for e in data["errors"])


def test_json_errors_is_empty_when_everything_loads(specs: Path) -> None:
    proc = fsmcheck("check", "--format", "json", "good.fsm", cwd=specs)
    assert proc.returncode == 0 and json.loads(proc.stdout)["errors"] == []


@pytest.mark.parametrize("fmt", ["text", "json", "junit", "sarif", "github"])
def test_no_check_line_exits_4_in_every_format(specs: Path, fmt: str) -> None:
    proc = fsmcheck("check", "--format", fmt, "nochecks.fsm", cwd=specs)
    assert proc.returncode == 4
    assert proc.stderr == ("fsmcheck: no checks found in nochecks.fsm: nothing was checked "
                           "(a spec's checks are its 'check' lines)\n")
    if fmt == "json":
        assert json.loads(proc.stdout) == {"results": [], "errors": [],
                                           "summary": {"holds": 0, "fails": 0, "unknown": 0}}
    elif fmt == "junit":
        doc = xml.dom.minidom.parseString(proc.stdout)
        assert doc.documentElement.getAttribute("tests") == "0"
    elif fmt == "sarif":
        assert json.loads(proc.stdout)["runs"][0]["results"] == []
    elif fmt == "text":
        assert proc.stdout == "0 checks: 0 hold, 0 fail, 0 unknown\n"


def test_a_file_without_checks_beside_checked_ones_is_fine(specs: Path) -> None:
    proc = fsmcheck("check", "good.fsm", "nochecks.fsm", cwd=specs)
    assert proc.returncode == 0
    assert proc.stdout.splitlines()[-1] == "1 check: 1 hold, 0 fail, 0 unknown"


def test_an_error_outranks_nothing_checked(specs: Path) -> None:
    proc = fsmcheck("check", "nochecks.fsm", "syntax.fsm", cwd=specs)
    assert proc.returncode == 2 and "no checks found" not in proc.stderr


def test_a_directory_without_check_lines_exits_4(tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "x.fsm").write_text(NO_CHECKS)
    proc = fsmcheck("check", "a", cwd=tmp_path)
    assert proc.returncode == 4 and "no checks found in a/x.fsm" in proc.stderr


pytest_plugins = ["pytester"]


def test_the_pytest_plugin_collects_nothing_from_a_spec_without_checks(
        pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", nochecks=NO_CHECKS)
    assert pytester.runpytest("--fsm").ret == pytest.ExitCode.NO_TESTS_COLLECTED


def test_the_pytest_plugin_reports_an_empty_spec_as_an_error(
        pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", empty="# nothing here yet\n")
    result = pytester.runpytest("--fsm")
    assert result.ret == pytest.ExitCode.INTERRUPTED  # a collection error
    result.stdout.fnmatch_lines(["*empty.fsm: error: the file defines no machine or system*"])
