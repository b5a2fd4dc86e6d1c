"""Input sequences as users write them on the command line (docs/cli.md).

``"timeR; timeR isCar; absent; timeG"``: reactions separated by ``;``, present signals
separated by spaces or commas, ``absent`` (or nothing) for the empty input.
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence
from pathlib import Path

from ..errors import Diagnostic, FsmUsageError, did_you_mean
from ..model.machine import Machine, Symbol

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


def parse_reaction(text: str, where: str) -> Symbol:
    """One reaction: ``"timeR isCar"``, ``"timeR, isCar"``, ``"absent"`` or ``""``."""
    names = [n for n in re.split(r"[\s,]+", text.strip()) if n]
    if names == ["absent"]:
        return frozenset()
    for n in names:
        if n == "absent":
            raise FsmUsageError(Diagnostic(f"{where}: 'absent' cannot be combined with "
                                           "present signals"))
        if not _NAME.match(n):
            raise FsmUsageError(Diagnostic(f"{where}: {n!r} is not a signal name"))
    return frozenset(names)


def parse_inputs(text: str) -> list[Symbol]:
    """``"a; a b; absent"`` as a list of input symbols.

    >>> [sorted(x) for x in parse_inputs("timeR; timeR isCar; absent; ")]
    [['timeR'], ['isCar', 'timeR'], [], []]
    """
    return [parse_reaction(part, f"--inputs: reaction {i}")
            for i, part in enumerate(text.split(";"))]


def read_inputs_file(path: str) -> list[Symbol]:
    """One reaction per line, or a CSV file with a header of signal names and 0/1 cells."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        msg = err.strerror if isinstance(err, OSError) and err.strerror else str(err)
        raise FsmUsageError(Diagnostic(f"cannot read inputs file: {msg}", None,
                                       path=path)) from None
    if path.endswith(".csv"):
        return _read_csv(text, path)
    out: list[Symbol] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        code = line.split("#", 1)[0]
        if not code.strip() and line.strip().startswith("#"):
            continue
        out.append(parse_reaction(code, f"{path}:{lineno}"))
    return out


def _read_csv(text: str, path: str) -> list[Symbol]:
    rows = list(csv.reader(io.StringIO(text)))
    if not rows:
        return []
    header = [h.strip() for h in rows[0]]
    for h in header:
        if not _NAME.match(h):
            raise FsmUsageError(Diagnostic(f"{path}:1: header cell {h!r} is not a signal name"))
    out: list[Symbol] = []
    for lineno, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise FsmUsageError(Diagnostic(f"{path}:{lineno}: {len(row)} cells, but the "
                                           f"header has {len(header)}"))
        present = set()
        for name, cell in zip(header, row, strict=True):
            c = cell.strip()
            if c not in ("0", "1"):
                raise FsmUsageError(Diagnostic(f"{path}:{lineno}: cell {c!r} for {name} is "
                                               "not 0 or 1"))
            if c == "1":
                present.add(name)
        out.append(frozenset(present))
    return out


def validate_inputs(machine: Machine, inputs: Sequence[Symbol]) -> None:
    """Every signal named must be an input of ``machine``."""
    known = set(machine.inputs)
    for i, x in enumerate(inputs):
        for name in sorted(x - known):
            if name in machine.outputs:
                hint = f"'{name}' is an output of {machine.name}, not an input"
            else:
                hint = did_you_mean(name, machine.inputs) or (
                    f"the inputs of {machine.name} are {', '.join(machine.inputs)}"
                    if machine.inputs else f"{machine.name} has no inputs: use 'absent'")
            raise FsmUsageError(Diagnostic(
                f"reaction {i}: '{name}' is not an input of {machine.name}", None, hint))
