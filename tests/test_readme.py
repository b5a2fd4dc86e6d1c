"""The README's tour shows real output: every ``$ fsmcheck ...`` block is re-run here.

A block is a fenced code block whose first line is ``$ fsmcheck ...``; the lines after it
are the expected output (stdout and stderr together). A line ``...`` ends the expected
part: what comes before it must match exactly, what comes after is not compared.
"""

from __future__ import annotations

import re
import shlex
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"

_BLOCK = re.compile(r"^```[a-z]*\n(\$ fsmcheck[^\n]*)\n(.*?)^```", re.S | re.M)


def _blocks() -> list[tuple[str, str]]:
    return [(m.group(1)[2:], m.group(2)) for m in _BLOCK.finditer(README.read_text("utf-8"))]


def test_readme_has_a_tour() -> None:
    commands = [c for c, _ in _blocks()]
    assert any(c.startswith("fsmcheck check") for c in commands)
    assert any(c.startswith("fsmcheck run") for c in commands)


@pytest.mark.parametrize(("command", "expected"), _blocks(), ids=lambda v: str(v)[:60])
def test_readme_output_is_current(command: str, expected: str) -> None:
    proc = subprocess.run(shlex.split(command), cwd=ROOT, capture_output=True, text=True,
                          timeout=120)
    actual = proc.stdout + proc.stderr
    assert "Traceback" not in actual
    lines = expected.rstrip("\n").split("\n")
    if "..." in lines:
        prefix = lines[: lines.index("...")]
        assert actual.split("\n")[: len(prefix)] == prefix
    else:
        assert actual.rstrip("\n") == expected.rstrip("\n")
