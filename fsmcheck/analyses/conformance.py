"""Conformance of a recorded log: could the specification have produced it?

A log is a sequence of reactions (input symbol, output symbol) recorded from a real
implementation. It conforms to a specification when, starting from the initial states,
some run of the specification reacts to each input with the recorded output. The set of
states the specification can be in is tracked reaction by reaction (a subset simulation,
on the fly: :class:`.configurations.Configurations`): the log fails at the first reaction
that no possible state can match.

Logs stream: one reaction is read, checked and dropped at a time, and the memory used is
bounded by the specification (its state sets and a bounded memo of their moves), not by
the length of the log. Machines with variables are tracked as (state, valuation)
pairs.

Two formats (``read_log`` tells them apart by the first non-blank character):

- CSV: a header row of signal names (the specification's inputs and outputs, in any
  order), then one row per reaction with 0/1 cells.
- JSON lines: one object per line, ``{"input": ["timeR"], "output": ["sigR"]}``.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> tl = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> log = [(frozenset({"timeR"}), frozenset({"sigR"})),
...        (frozenset({"timeR", "isCar"}), frozenset({"sigG"})),
...        (frozenset(), frozenset({"sigY"}))]
>>> r = check_conformance(tl, log)
>>> r.holds, r.failing_index, r.states_before
(False, 2, ('green',))
"""

from __future__ import annotations

import csv
import json
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO

from ..errors import Diagnostic, FsmUsageError, did_you_mean, json_too_deep
from ..model.machine import Machine, Symbol
from ..model.trace import format_symbol
from ..results import Status
from .configurations import Configuration, Configurations

LogReaction = tuple[Symbol, Symbol]
LogEntry = tuple[Symbol, Symbol, int]  # with the line of the log file it was read from

# Distinct lines of a JSON-lines log are parsed once each; the cache is emptied when it
# reaches this size, so that a long log with many distinct lines stays in bounded memory.
CACHE_SIZE = 4096


@dataclass(frozen=True, slots=True)
class ConformanceResult:
    """The verdict on one log.

    On failure, ``failing_index`` is the 0-based index of the first reaction no state can
    match, ``failing_line`` its line in the log file (when read from one),
    ``reaction`` the reaction itself, and ``states_before`` the specification's possible
    states just before it.
    """

    status: Status
    message: str
    reactions: int
    final_states: tuple[str, ...] = ()
    failing_index: int | None = None
    failing_line: int | None = None
    reaction: LogReaction | None = None
    states_before: tuple[str, ...] = ()

    @property
    def holds(self) -> bool:
        return self.status == "holds"


def _describe(configs: Iterable[Configuration]) -> tuple[str, ...]:
    out = []
    for state, vals in sorted(configs):
        if vals:
            state += " with " + ", ".join(f"{k}={str(v).lower()}" for k, v in vals)
        out.append(state)
    return tuple(out)


def check_conformance(spec: Machine, log: Iterable[LogReaction | LogEntry]
                      ) -> ConformanceResult:
    """Whether ``spec`` can produce the reactions of ``log``, in order.

    ``log`` yields ``(input, output)`` pairs, or ``(input, output, line)`` triples when
    the reactions come from a file (as :func:`read_log` yields them). It is consumed
    once, lazily.
    """
    track = Configurations(spec)
    current = track.start
    count = 0
    for item in log:
        x, y = item[0], item[1]
        line = item[2] if len(item) == 3 else None
        nxt = track.after(current, x, y)
        if not nxt:
            before = _describe(current)
            where = f" (line {line})" if line is not None else ""
            message = (f"the log does not conform to {spec.name}: reaction {count}{where}, "
                       f"input {format_symbol(x, spec.inputs)} with output "
                       f"{format_symbol(y, spec.outputs)}, cannot be produced by any state "
                       f"of {spec.name} possible before it: {{{', '.join(before)}}}")
            return ConformanceResult("fails", message, count, (), count, line, (x, y), before)
        current = nxt
        count += 1
    final = _describe(current)
    return ConformanceResult(
        "holds", f"the log conforms to {spec.name}: {count} reaction{'s' if count != 1 else ''}"
        f", possible states at the end: {{{', '.join(final)}}}", count, final)


# -- reading logs ----------------------------------------------------------------------------


def _bad(path: str, line: int, message: str, hint: str | None = None) -> FsmUsageError:
    return FsmUsageError(Diagnostic(f"{path}:{line}: {message}", None, hint))


def _check_names(spec: Machine, names: Iterable[str], kind: str, path: str, line: int
                 ) -> frozenset[str]:
    allowed = spec.inputs if kind == "input" else spec.outputs
    out = frozenset(names)
    for n in sorted(out - set(allowed)):
        other = spec.outputs if kind == "input" else spec.inputs
        hint = (f"'{n}' is an {'output' if kind == 'input' else 'input'} of {spec.name}"
                if n in other else did_you_mean(n, allowed))
        raise _bad(path, line, f"'{n}' is not an {kind} of {spec.name}", hint)
    return out


def _read_csv(spec: Machine, f: IO[str], path: str, ignore: frozenset[str], skipped: int
              ) -> Iterator[LogEntry]:
    rows = csv.reader(f)
    header: list[str] | None = None
    ins, outs = set(spec.inputs), set(spec.outputs)
    roles: list[str] = []
    for lineno, row in enumerate(rows, start=skipped + 1):
        if not any(c.strip() for c in row):
            continue
        if header is None:
            header = [c.strip() for c in row]
            for name in header:
                if name in ignore:
                    roles.append("ignore")
                elif name in ins:
                    roles.append("input")
                elif name in outs:
                    roles.append("output")
                else:
                    raise _bad(path, lineno, f"column '{name}' is not a signal of {spec.name}",
                               did_you_mean(name, [*spec.inputs, *spec.outputs]) or
                               "use --ignore to skip columns that are not signals")
            missing = [s for s in (*spec.inputs, *spec.outputs) if s not in header]
            if missing:
                raise _bad(path, lineno, f"no column for signal '{missing[0]}' of {spec.name}",
                           "a log needs one 0/1 column per input and output signal")
            continue
        if len(row) != len(header):
            raise _bad(path, lineno, f"{len(row)} cells, but the header has {len(header)}")
        x: list[str] = []
        y: list[str] = []
        for name, role, cell in zip(header, roles, row, strict=True):
            if role == "ignore":
                continue
            c = cell.strip()
            if c == "1":
                (x if role == "input" else y).append(name)
            elif c != "0":
                raise _bad(path, lineno, f"cell {c!r} for {name} is not 0 or 1")
        yield frozenset(x), frozenset(y), lineno


def _read_jsonl(spec: Machine, f: IO[str], path: str, skipped: int) -> Iterator[LogEntry]:
    # Recorded logs repeat the same few lines; parsing each distinct line once (in a
    # bounded cache) makes reading several times faster.
    seen: dict[str, LogReaction] = {}
    for lineno, text in enumerate(f, start=skipped + 1):
        hit = seen.get(text)
        if hit is not None:
            yield hit[0], hit[1], lineno
            continue
        if not text.strip():
            continue
        try:
            obj = json.loads(text)
        except json.JSONDecodeError as err:
            raise _bad(path, lineno, f"not JSON: {err.msg}") from None
        except RecursionError:
            raise json_too_deep(text, path, lineno) from None
        if not isinstance(obj, dict):
            raise _bad(path, lineno, 'expected an object {"input": [...], "output": [...]}')
        parts: list[frozenset[str]] = []
        for kind in ("input", "output"):
            v = obj.get(kind, [])
            if not isinstance(v, list) or not all(isinstance(n, str) for n in v):
                raise _bad(path, lineno, f"'{kind}' must be a list of signal names")
            parts.append(_check_names(spec, v, kind, path, lineno))
        if len(seen) >= CACHE_SIZE:
            seen.clear()
        seen[text] = (parts[0], parts[1])
        yield parts[0], parts[1], lineno


def read_log(spec: Machine, path: str, ignore: Iterable[str] = ()
             ) -> Iterator[LogEntry]:
    """The reactions of a log file, one at a time, each with its line number.

    Raises
    ------
    FsmUsageError
        Unreadable file, or a malformed line (``path:line: ...``), when it is reached.
    """
    try:
        f = Path(path).open(encoding="utf-8", newline="")  # noqa: SIM115 (closed below)
    except OSError as err:
        raise FsmUsageError(Diagnostic(f"cannot read log: {err.strerror}", None,
                                       path=path)) from None
    with f:
        try:
            # Leading blank lines are skipped here, and counted for the line numbers.
            first, skipped = "", -1
            while not first:
                pos = f.tell()
                line = f.readline()
                if not line:
                    return
                first, skipped = line.strip(), skipped + 1
            f.seek(pos)
            if first.startswith("{"):
                yield from _read_jsonl(spec, f, path, skipped)
            else:
                yield from _read_csv(spec, f, path, frozenset(ignore), skipped)
        except UnicodeDecodeError:
            raise FsmUsageError(Diagnostic("the log is not UTF-8 text", None,
                                           path=path)) from None


__all__ = ["ConformanceResult", "LogEntry", "LogReaction", "check_conformance", "read_log"]
