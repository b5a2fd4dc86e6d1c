"""KISS2 (Berkeley, MCNC/LGSynth91 FSM benchmarks) to :class:`~fsmcheck.model.machine.Machine`.

A KISS2 file lists rows ``INPUT-CUBE PRESENT NEXT OUTPUT-CUBE`` after a header
(``.i`` inputs, ``.o`` outputs, ``.p`` rows, ``.s`` states, ``.r`` reset state, ``.e``
end; ``.ilb`` / ``.ob`` optionally name the inputs and outputs). The reading here:

- Input bit ``k`` is the pure input signal ``in<k>`` (or its ``.ilb`` name); a cube is a
  guard: ``1`` the signal is present, ``0`` it is absent, ``-`` don't care. A cube of
  only ``-`` is ``true``.
- Output bit ``k`` is the pure output signal ``out<k>`` (or its ``.ob`` name): ``1``
  present, ``0`` absent. A ``-`` output bit is *unspecified*. By default
  (``dont_care="absent"``) it reads as absent, the value a synthesis tool may choose and the
  only reading that does not multiply rows; ``dont_care="choice"`` reads it as a
  non-deterministic choice instead (one transition per combination of the unspecified
  bits), which makes the machine the specification of every completion.
- A ``*`` present state is every state (a global row, e.g. a reset); a ``*`` next state is
  unspecified: any state may follow (one transition per state, a non-deterministic choice).
- Input symbols that no row covers in a state stay uncovered: an incompletely specified
  machine is not receptive, and the receptiveness check says where.
- The initial state is ``.r`` if given, else the present state of the first row that
  names one.
- Names that are not ``.fsm`` identifiers (binary state codes such as ``000``) get an
  ``s`` in front (``s000``); the machine is named after the file stem, made a valid
  identifier the same way.

Each transition keeps the line of its row, so witnesses and counterexamples point into
the ``.kiss2`` file.

Examples
--------
>>> m = parse_kiss2(".i 1\\n.o 1\\n.s 2\\n1 a b 1\\n0 a a 0\\n- b a 0\\n", "t.kiss2")
>>> m.name, m.inputs, m.outputs, m.states, m.initial
('t', ('in0',), ('out0',), ('a', 'b'), ('a',))
>>> [t.label for t in m.transitions]
['in0 / out0', '¬in0', 'true']
"""

from __future__ import annotations

import itertools
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from ..errors import Diagnostic, FsmSyntaxError, FsmUsageError, Source, Span, read_source
from ..model import expr as E
from ..model.fsm_text import KEYWORDS, is_identifier
from ..model.machine import Machine, Transition

DontCare = Literal["absent", "choice"]

# A row with more unspecified output bits than this would become more than 1024
# transitions under the "choice" reading; refuse rather than build a huge machine.
MAX_CHOICE_BITS = 10

_CUBE = re.compile(r"[01-]*\Z")


@dataclass(frozen=True, slots=True)
class Kiss2Row:
    """One row as written, with the columns of its four fields (for diagnostics)."""

    line: int
    cube: str
    present: str
    next: str
    outputs: str
    columns: tuple[int, int, int, int]


@dataclass(frozen=True, slots=True)
class Kiss2File:
    """A parsed KISS2 file, before it becomes a machine."""

    source: Source
    n_inputs: int
    n_outputs: int
    reset: str | None
    rows: tuple[Kiss2Row, ...]
    input_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()


def _error(source: Source, line: int, column: int, width: int, message: str,
           hint: str | None = None) -> FsmSyntaxError:
    span = Span(source, line, column, line, column + max(1, width))
    return FsmSyntaxError(Diagnostic(message, span, hint))


def _fields(text: str) -> list[tuple[str, int]]:
    """Whitespace-separated fields with their 1-based columns."""
    return [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", text)]


def read_kiss2(source: Source) -> Kiss2File:
    """Parse KISS2 text; a malformed line is an :class:`FsmSyntaxError` at its line and column.

    Examples
    --------
    >>> k = read_kiss2(Source("x.kiss2", ".i 2\\n.o 1\\n1- s0 s1 1\\n"))
    >>> k.n_inputs, k.rows[0].cube, k.rows[0].columns
    (2, '1-', (1, 4, 7, 10))
    """
    n_inputs: int | None = None
    n_outputs: int | None = None
    reset: str | None = None
    ilb: tuple[str, ...] = ()
    ob: tuple[str, ...] = ()
    rows: list[Kiss2Row] = []
    ended = False
    for lineno, raw in enumerate(source.text.split("\n"), start=1):
        text = raw.split("#", 1)[0]
        fields = _fields(text)
        if not fields:
            continue
        word, col = fields[0]
        if ended:
            raise _error(source, lineno, col, len(word), "text after the end marker '.e'")
        if word.startswith("."):
            args = fields[1:]
            if word in (".i", ".o", ".p", ".s"):
                if len(args) != 1 or not args[0][0].isdigit():
                    where = args[0][1] if args else col + len(word)
                    raise _error(source, lineno, where, len(args[0][0]) if args else 1,
                                 f"'{word}' needs one non-negative integer")
                value = int(args[0][0])
                if word == ".i":
                    if rows:
                        raise _error(source, lineno, col, 2, "'.i' after the first row")
                    n_inputs = value
                elif word == ".o":
                    if rows:
                        raise _error(source, lineno, col, 2, "'.o' after the first row")
                    n_outputs = value
                # `.p` and `.s` are informative: the corpus has files without `.p`, and
                # a `*` row makes the number of names differ from `.s`.
            elif word == ".r":
                if len(args) != 1:
                    raise _error(source, lineno, col, len(word), "'.r' needs one state name")
                reset = args[0][0]
            elif word in (".ilb", ".ob"):
                names = tuple(a for a, _c in args)
                if word == ".ilb":
                    ilb = names
                else:
                    ob = names
            elif word in (".e", ".end"):
                ended = True
            else:
                raise _error(source, lineno, col, len(word), f"unknown KISS2 directive '{word}'",
                             "known: .i .o .p .s .r .ilb .ob .e")
            continue
        if n_inputs is None or n_outputs is None:
            raise _error(source, lineno, col, len(word),
                         "a row before the '.i' and '.o' header lines")
        rows.append(_row(source, lineno, fields, n_inputs, n_outputs))
    if n_inputs is None or n_outputs is None:
        missing = ".i" if n_inputs is None else ".o"
        raise FsmSyntaxError(Diagnostic(f"not a KISS2 file: no '{missing}' line", None,
                                        path=source.path))
    for names, n, what in ((ilb, n_inputs, ".ilb"), (ob, n_outputs, ".ob")):
        if names and len(names) != n:
            raise FsmSyntaxError(Diagnostic(f"'{what}' names {len(names)} signals, "
                                            f"the header declares {n}", None, path=source.path))
    return Kiss2File(source, n_inputs, n_outputs, reset, tuple(rows), ilb, ob)


def _row(source: Source, lineno: int, fields: list[tuple[str, int]], n_inputs: int,
         n_outputs: int) -> Kiss2Row:
    # With no inputs (or outputs) a row may leave that cube out.
    names = ["input cube", "present state", "next state", "output cube"]
    expected = list(names)
    if len(fields) != 4:
        if n_inputs == 0:
            expected.remove("input cube")
        if n_outputs == 0 and len(fields) < len(expected):
            expected.remove("output cube")
    if len(fields) != len(expected):
        last_word, last_col = fields[-1]
        raise _error(source, lineno, last_col, len(last_word),
                     f"a row has {len(fields)} fields, expected 4: "
                     "INPUT-CUBE PRESENT-STATE NEXT-STATE OUTPUT-CUBE")
    got = dict(zip(expected, fields, strict=True))
    cube, c0 = got.get("input cube", ("", fields[0][1]))
    present, c1 = got["present state"]
    nxt, c2 = got["next state"]
    outs, c3 = got.get("output cube", ("", fields[-1][1]))
    for value, col, width, what in ((cube, c0, n_inputs, "input cube"),
                                    (outs, c3, n_outputs, "output cube")):
        if not _CUBE.match(value):
            bad = next(i for i, ch in enumerate(value) if ch not in "01-")
            raise _error(source, lineno, col + bad, 1,
                         f"bad character {value[bad]!r} in the {what}", "use 0, 1 or -")
        if len(value) != width:
            raise _error(source, lineno, col, len(value) or 1,
                         f"the {what} has {len(value)} bits, the header declares {width}")
    return Kiss2Row(lineno, cube, present, nxt, outs, (c0, c1, c2, c3))


def identifier(name: str, prefix: str = "s") -> str:
    """``name`` made an ``.fsm`` identifier: kept if it is one, else ``prefix`` + sanitised.

    >>> identifier("st0"), identifier("0101"), identifier("a-b"), identifier("else")
    ('st0', 's0101', 'a_b', 'else_')
    """
    if is_identifier(name):
        return name
    if name in KEYWORDS:
        return name + "_"
    cleaned = re.sub(r"[^A-Za-z0-9_]", "_", name)
    return cleaned if is_identifier(cleaned) else prefix + cleaned


def machine_name(path: str | os.PathLike[str]) -> str:
    """The machine name for a KISS2 file: its stem, made an identifier.

    >>> machine_name("corpora/kiss2/s1488.kiss2"), machine_name("2bit.kiss2")
    ('s1488', 'm2bit')
    """
    return identifier(Path(path).stem, prefix="m")


def unique_identifiers(names: Sequence[str], taken: set[str], prefix: str,
                       signals: bool = False) -> dict[str, str]:
    """Each name made an identifier (:func:`identifier`) that is not in ``taken`` (a
    ``_2``, ``_3``, ... suffix when it would be); ``taken`` grows with the results.
    With ``signals``, a valued name ``x=a`` (an enumerated signal's value, as fsmcheck's
    export writes it) whose signal is an identifier stays as it is."""
    out: dict[str, str] = {}
    for n in names:
        sig, eq, value = n.partition("=")
        base = n if signals and eq and value and is_identifier(sig) else identifier(n, prefix)
        cand, k = base, 1
        while cand in taken:
            k += 1
            cand = f"{base}_{k}"
        taken.add(cand)
        out[n] = cand
    return out


def to_machine(k: Kiss2File, name: str, dont_care: DontCare = "absent") -> Machine:
    """The machine a parsed KISS2 file describes (see the module docstring for the reading)."""
    if dont_care not in ("absent", "choice"):
        raise FsmUsageError(Diagnostic(f"dont_care must be 'absent' or 'choice', "
                                       f"not {dont_care!r}"))
    taken: set[str] = set()
    in_names = k.input_names or [f"in{i}" for i in range(k.n_inputs)]
    out_names = k.output_names or [f"out{i}" for i in range(k.n_outputs)]
    inputs = list(unique_identifiers(in_names, taken, "i", signals=True).values())
    outputs = list(unique_identifiers(out_names, taken, "o", signals=True).values())
    raw_states: dict[str, None] = {}
    if k.reset is not None:
        raw_states[k.reset] = None
    for r in k.rows:
        for s in (r.present, r.next):
            if s != "*":
                raw_states.setdefault(s)
    if not raw_states:
        raise FsmSyntaxError(Diagnostic("the KISS2 file names no state", None,
                                        path=k.source.path))
    states = unique_identifiers(list(raw_states), set(), "s")
    initial = states[next(iter(raw_states))]
    all_states = list(states.values())
    transitions: list[Transition] = []
    for r in k.rows:
        literals: list[E.Expr] = []
        for bit, sig in zip(r.cube, inputs, strict=True):
            if bit == "1":
                literals.append(E.Signal(sig))
            elif bit == "0":
                literals.append(E.Not(E.Signal(sig)))
        guard = E.conj(*literals)
        fixed = frozenset(o for bit, o in zip(r.outputs, outputs, strict=True) if bit == "1")
        free = [o for bit, o in zip(r.outputs, outputs, strict=True) if bit == "-"]
        if dont_care == "choice" and len(free) > MAX_CHOICE_BITS:
            raise _error(k.source, r.line, r.columns[3], len(r.outputs),
                         f"{len(free)} unspecified output bits would make "
                         f"{2 ** len(free)} alternative transitions",
                         "read '-' output bits as absent instead (the default; --dont-care absent)")
        choices = ([fixed | frozenset(c) for n in range(len(free) + 1)
                    for c in itertools.combinations(free, n)]
                   if dont_care == "choice" else [fixed])
        sources = all_states if r.present == "*" else [states[r.present]]
        targets = all_states if r.next == "*" else [states[r.next]]
        span = Span(k.source, r.line, r.columns[0], r.line,
                    r.columns[3] + max(1, len(r.outputs)))
        for src in sources:
            for dst in targets:
                for out in choices:
                    transitions.append(Transition(src, dst, guard, out, line=r.line,
                                                  span=span))
    return Machine(name, tuple(inputs), tuple(outputs), tuple(all_states), (initial,),
                   tuple(transitions))


def parse_kiss2(text: str, path: str = "<string>", name: str | None = None,
                dont_care: DontCare = "absent") -> Machine:
    """The machine of KISS2 ``text``; named ``name`` or after ``path``'s stem."""
    k = read_kiss2(Source(path, text))
    return to_machine(k, name or machine_name(path), dont_care)


def load_kiss2(path: str | os.PathLike[str], dont_care: DontCare = "absent") -> Machine:
    """The machine of a ``.kiss2`` file (read with the same checks as ``.fsm`` files)."""
    source = read_source(path)
    return to_machine(read_kiss2(source), machine_name(path), dont_care)


__all__ = [
    "MAX_CHOICE_BITS",
    "Kiss2File",
    "Kiss2Row",
    "identifier",
    "load_kiss2",
    "machine_name",
    "parse_kiss2",
    "read_kiss2",
    "to_machine",
]
