"""Re-run every ``$ fsmcheck ...`` block of README.md and write its real output in.

A block whose expected output contains a line ``...`` keeps that many lines before it.
tests/test_readme.py checks that the README is current; run this after a change in
output, then read the diff.
"""

from __future__ import annotations

import re
import shlex
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
BLOCK = re.compile(r"^(```[a-z]*\n)(\$ fsmcheck[^\n]*)\n(.*?)^```", re.S | re.M)


def refresh(match: re.Match[str]) -> str:
    fence, command, expected = match.group(1), match.group(2), match.group(3)
    proc = subprocess.run(shlex.split(command[2:]), cwd=ROOT, capture_output=True,
                          text=True, timeout=300)
    actual = (proc.stdout + proc.stderr).rstrip("\n").split("\n")
    lines = expected.rstrip("\n").split("\n")
    if "..." in lines:
        actual = [*actual[: lines.index("...")], "..."]
    return f"{fence}{command}\n" + "\n".join(actual) + "\n```"


def main() -> None:
    text = README.read_text("utf-8")
    README.write_text(BLOCK.sub(refresh, text), "utf-8")


if __name__ == "__main__":
    main()
