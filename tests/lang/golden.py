"""Golden diagnostics: the exact stderr of ``fsmcheck check NAME.fsm`` for a bad file.

``tests/data/bad/NAME.fsm`` is compared with ``tests/data/bad/NAME.expected``. The check
runs in-process with ``tests/data/bad`` as the working directory, so the paths in the
messages are the bare file names. ``FSMCHECK_REGEN=1`` rewrites the golden files instead
of comparing (review the diff before committing); nothing is ever written otherwise.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

from fsmcheck.cli.main import main

from ..conftest import DATA

BAD = DATA / "bad"
REGEN = os.environ.get("FSMCHECK_REGEN") == "1"

# FILE:LINE:COL: error: MESSAGE, or FILE: error: MESSAGE for a file-level problem.
HEAD = re.compile(r"^(?P<file>[^\s:]+\.fsm)(:(?P<line>\d+):(?P<col>\d+))?: error: \S")


def check_stderr(name: str, capsys: pytest.CaptureFixture[str],
                 monkeypatch: pytest.MonkeyPatch) -> tuple[int, str]:
    """Exit code and stderr of ``fsmcheck check NAME`` run in ``tests/data/bad``."""
    monkeypatch.chdir(BAD)
    capsys.readouterr()
    code = main(["check", name])
    return code, capsys.readouterr().err


def assert_golden(name: str, actual: str) -> None:
    expected_path = BAD / (Path(name).stem + ".expected")
    if REGEN:
        expected_path.write_text(actual, encoding="utf-8")
        return
    if not expected_path.exists():
        pytest.fail(f"no golden file {expected_path.name}; create it with FSMCHECK_REGEN=1 "
                    "and review it")
    assert actual == expected_path.read_text(encoding="utf-8")


def assert_well_formed(stderr: str) -> None:
    """Every diagnostic starts with FILE[:LINE:COL]: error:, and a positioned one quotes
    its line with a caret under the column."""
    assert "Traceback" not in stderr
    lines = stderr.splitlines()
    heads = [i for i, line in enumerate(lines) if HEAD.match(line)]
    assert heads and heads[0] == 0, stderr
    for i in heads:
        m = HEAD.match(lines[i])
        assert m is not None
        if m.group("line"):
            quoted, caret = lines[i + 1], lines[i + 2]
            col = int(m.group("col"))
            assert quoted.startswith("    ") and caret.strip() and set(caret.strip()) == {"^"}
            # the caret stands under column COL (tabs in the source are shown as 4 spaces)
            prefix = quoted[4:4 + col - 1]
            if "\t" not in prefix:
                assert caret.index("^") == 4 + col - 1, (lines[i], quoted, caret)
