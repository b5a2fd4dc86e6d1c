"""Input sequences as users write them on the command line (docs/cli.md).

``"timeR; timeR isCar; absent; timeG"``: reactions separated by ``;``, present signals
separated by spaces or commas, optionally in braces as fsmcheck prints them
(``{timeR, isCar}``), ``absent`` (or nothing, or ``{}``) for the empty input. An
enumerated signal is written with its value: ``x=a``, or ``x="SYN(V,V,0)"`` when the
value is not a plain word (a quoted value may contain ``;``, ``,`` and spaces).
"""

from __future__ import annotations

import csv
import io
import re
from collections.abc import Sequence
from pathlib import Path

from ..errors import Diagnostic, FsmUsageError, did_you_mean
from ..model.machine import Machine, Symbol
from ..model.signals import (
    conflict,
    groups,
    quoted_value,
    signal_of,
    split,
    symbol_text,
    value_text,
    valued,
    values_of,
)

_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
# One item of a reaction: a name, optionally `=` (or `==`) and a bare or quoted value;
# or a separator.
_ITEM = re.compile(r'\s*(?:(?P<sep>[;,])|(?P<brace>[{}])|(?P<name>[^\s,;="{}]+)'
                   r'(?:\s*==?\s*(?:"(?P<quoted>(?:[^"\\]|\\.)*)"|(?P<bare>[^\s,;"{}]+)))?'
                   r'|(?P<bad>\S))')


def _unescape(text: str) -> str:
    return re.sub(r'\\(["\\])', r"\1", text)


def _split_reactions(text: str, where: str) -> list[list[str]]:
    """The reactions of ``text`` (separated by ``;``), each a list of signal names."""
    if len(re.findall(r'(?<!\\)"', text)) % 2:
        raise FsmUsageError(Diagnostic(f"{where}: a quoted value is not closed (a '\"' "
                                       "is missing)"))
    reactions: list[list[str]] = [[]]
    braces = "none"  # around the current reaction: none, open, closed
    pos = 0
    while pos < len(text):
        m = _ITEM.match(text, pos)
        if m is None:  # only trailing blanks are left
            break
        pos = m.end()
        brace = m.group("brace")
        if brace is not None or (m.group("name") is not None and braces == "closed"):
            # `{timeR, isCar}` as fsmcheck prints a reaction: braces around all of it.
            expected = "{" if braces == "none" and not reactions[-1] else \
                "}" if braces == "open" else None
            if brace is None or brace != expected:
                shown = brace or m.group("name")
                column = m.start("brace" if brace else "name") + 1
                raise FsmUsageError(Diagnostic(
                    f"{where}: unexpected {shown!r} at column {column}",
                    None, "braces go around one reaction: '{timeR, isCar}; {}; timeG'"))
            braces = "open" if brace == "{" else "closed"
        elif m.group("sep") == ";":
            if braces == "open":
                raise FsmUsageError(Diagnostic(f"{where}: a '{{' is not closed before ';'"))
            reactions.append([])
            braces = "none"
        elif m.group("name") is not None:
            name = m.group("name")
            if m.group("quoted") is not None:
                name = valued(name, _unescape(m.group("quoted")))
            elif m.group("bare") is not None:
                name = valued(name, m.group("bare"))
            reactions[-1].append(name)
        elif m.group("bad") is not None:
            raise FsmUsageError(Diagnostic(
                f"{where}: unexpected {m.group('bad')!r} at column {m.start('bad') + 1}"))
    if braces == "open":
        raise FsmUsageError(Diagnostic(f"{where}: a '{{' is not closed"))
    return reactions


def _symbol(names: list[str], where: str) -> Symbol:
    if names == ["absent"]:
        return frozenset()
    for n in names:
        if n == "absent":
            raise FsmUsageError(Diagnostic(f"{where}: 'absent' cannot be combined with "
                                           "present signals"))
        if not _NAME.match(signal_of(n)):
            raise FsmUsageError(Diagnostic(f"{where}: {n!r} is not a signal name"))
    return frozenset(names)


def parse_reaction(text: str, where: str) -> Symbol:
    """One reaction: ``"timeR isCar"``, ``"timeR, isCar"``, ``"absent"`` or ``""``."""
    parts = _split_reactions(text, where)
    if len(parts) > 1:
        raise FsmUsageError(Diagnostic(f"{where}: ';' separates reactions; write one "
                                       "reaction per line"))
    return _symbol(parts[0], where)


def parse_inputs(text: str) -> list[Symbol]:
    """``"a; a b; absent"`` as a list of input symbols.

    >>> [sorted(x) for x in parse_inputs("timeR; timeR isCar; absent; ")]
    [['timeR'], ['isCar', 'timeR'], [], []]
    >>> [sorted(x) for x in parse_inputs("{timeR, isCar}; {}; absent")]
    [['isCar', 'timeR'], [], []]
    >>> [sorted(x) for x in parse_inputs('x=a go; x="SYN(V,V,0); y"')]
    [['go', 'x=a'], ['x=SYN(V,V,0); y']]
    """
    return [_symbol(names, f"--inputs: reaction {i}")
            for i, names in enumerate(_split_reactions(text, "--inputs"))]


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
            if c in ("0", "1", ""):
                if c == "1":
                    present.add(name)
            else:  # the value of an enumerated signal; an empty cell is absent
                present.add(valued(name, c))
        out.append(frozenset(present))
    return out


def validate_inputs(machine: Machine, inputs: Sequence[Symbol]) -> None:
    """Every signal named must be an input of ``machine``, and an enumerated one must
    have one of its values."""
    known = set(machine.inputs)
    enums = groups(machine.inputs)
    for i, x in enumerate(inputs):
        for name in sorted(x - known):
            sig = signal_of(name)
            if sig in enums:
                values = values_of(enums[sig])
                parts = split(name)
                shown = ", ".join(value_text(v) for v in values)
                if parts is None:
                    raise FsmUsageError(Diagnostic(
                        f"reaction {i}: '{sig}' is an enumerated signal; give its value",
                        None, f"write {symbol_text(enums[sig][0])} (its values are {shown})"))
                raise FsmUsageError(Diagnostic(
                    f"reaction {i}: {quoted_value(parts[1])} is not a value of '{sig}'", None,
                    did_you_mean(parts[1], values) or f"its values are {shown}"))
            if name in machine.outputs:
                hint = f"'{name}' is an output of {machine.name}, not an input"
            else:
                hint = did_you_mean(name, machine.inputs) or (
                    f"the inputs of {machine.name} are {', '.join(machine.inputs)}"
                    if machine.inputs else f"{machine.name} has no inputs: use 'absent'")
            raise FsmUsageError(Diagnostic(
                f"reaction {i}: '{name}' is not an input of {machine.name}", None, hint))
        clash = conflict(x)
        if clash is not None:
            raise FsmUsageError(Diagnostic(
                f"reaction {i}: {symbol_text(clash[0])} and {symbol_text(clash[1])} give "
                f"'{signal_of(clash[0])}' two values at once", None,
                "an enumerated signal has one value in a reaction"))
