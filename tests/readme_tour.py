"""Console sessions in Markdown, re-run: the README shows real output.

A session is a fenced code block whose first line starts with ``$ ``. Each ``$ COMMAND``
line (continued by trailing backslashes) is run by one bash process per block, in order,
so ``$ echo $?`` shows the exit code of the command before it; the lines up to the next
``$ `` are that command's expected output (stdout and stderr together, in order). A line
``...`` ends the compared part of an output. Commands run in a scratch directory where
the repository's files are linked, so files they write
land there, not in the repository (every top-level entry of the repository is linked
there, the directories holding specs are copied, and ``../shared`` is the shared folder
beside the clone, as in CI). Durations
such as ``1.49s`` are not compared, nor progress lines (``fsmcheck: exploring: ...``) when
the page shows none: they appear once a search has run a second, sooner on a busy machine.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
# Spec files import each other by relative paths, and imports read only inside the
# directory tree they are checked from (README, Reliability): the directories that hold
# specs are real directories of the scratch copy, not links out of it.
_COPIED = ("specs", "examples", "tests")
_FENCE = re.compile(r"^(```[a-z]*\n)(\$ .*?)^```", re.S | re.M)
_MARK = "\x1eFSMCHECK-README-END\x1e"


@dataclass(frozen=True)
class Command:
    text: str  # as written, continuation lines included
    expected: list[str]


@dataclass(frozen=True)
class Session:
    start: int  # offsets of the block's body in the Markdown text
    end: int
    fence: str
    commands: list[Command]

    @property
    def title(self) -> str:
        return self.commands[0].text.split("\n")[0][:70]


def sessions(markdown: str) -> list[Session]:
    out = []
    for m in _FENCE.finditer(markdown):
        commands: list[Command] = []
        lines = m.group(2).rstrip("\n").split("\n")
        i = 0
        while i < len(lines):
            cmd = [lines[i][2:]]
            while cmd[-1].endswith("\\") and i + 1 < len(lines):
                i += 1
                cmd.append(lines[i])
            i += 1
            expected = []
            while i < len(lines) and not lines[i].startswith("$ "):
                expected.append(lines[i])
                i += 1
            commands.append(Command("\n".join(cmd), expected))
        out.append(Session(m.start(2), m.end(2), m.group(1), commands))
    return out


def _session_env() -> dict[str, str]:
    # As a person's terminal: 80 columns, and not "CI" (pytest stops shortening its
    # summary lines when CI is set, which would change the output shown).
    env = {k: v for k, v in os.environ.items() if k not in ("CI", "BUILD_NUMBER")}
    env["COLUMNS"] = "80"
    # this checkout's code, even when another checkout is installed in editable mode
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    return env


def run_session(session: Session) -> list[list[str]]:
    """The actual output of each command of ``session``."""
    script = ["exec 2>&1"]
    for c in session.commands:
        script.append(c.text)
        script.append(f'__rc=$?; printf "%s\\n" "{_MARK}"; (exit $__rc)')
    with tempfile.TemporaryDirectory(prefix="fsmcheck-readme-") as tmp:
        work = Path(tmp) / "work"
        work.mkdir()
        for entry in ROOT.iterdir():
            if entry.name in _COPIED:
                shutil.copytree(entry, work / entry.name,
                                ignore=shutil.ignore_patterns("__pycache__", ".pytest_cache"))
            elif entry.name != ".git":
                os.symlink(entry, work / entry.name)
        if (ROOT.parent / "shared").exists():  # ../shared/corpora, as beside the clone
            os.symlink(ROOT.parent / "shared", Path(tmp) / "shared")
        proc = subprocess.run(["bash", "-c", "\n".join(script)], cwd=work, text=True,
                              stdout=subprocess.PIPE, stdin=subprocess.DEVNULL, timeout=600,
                              env=_session_env())
    chunks = proc.stdout.split(_MARK + "\n")
    return [chunk.rstrip("\n").split("\n") if chunk.strip() else [] for chunk in chunks][
        : len(session.commands)]


_DURATION = re.compile(r"\b\d+\.\d+ ?s\b")


def _normal(lines: list[str]) -> list[str]:
    # Durations ("30 passed in 1.49s", "0.01 s") differ from run to run; nothing else
    # may.
    return [_DURATION.sub("T", line) for line in lines]


_PROGRESS = ("fsmcheck: exploring: ", "fsmcheck: working: ")


def compare(expected: list[str], actual: list[str]) -> bool:
    expected, actual = _normal(expected), _normal(actual)
    if not any(line.startswith(_PROGRESS) for line in expected):
        # progress is reported once a search has run a second: on a busy machine a
        # search the page shows without it may take that long
        actual = [line for line in actual if not line.startswith(_PROGRESS)]
    if "..." in expected:
        prefix = expected[: expected.index("...")]
        return actual[: len(prefix)] == prefix
    return actual == expected


def refreshed(markdown: str) -> str:
    """``markdown`` with every session's outputs replaced by the real ones."""
    pieces = []
    last = 0
    for s in sessions(markdown):
        actual = run_session(s)
        body = []
        for c, out in zip(s.commands, actual, strict=True):
            body.append("$ " + c.text)
            if not any(line.startswith(_PROGRESS) for line in c.expected):
                out = [line for line in out if not line.startswith(_PROGRESS)]
            if "..." in c.expected:
                out = [*out[: c.expected.index("...")], "..."]
            body.extend(out)
        pieces.append(markdown[last: s.start])
        pieces.append("\n".join(body) + "\n")
        last = s.end
    pieces.append(markdown[last:])
    return "".join(pieces)
