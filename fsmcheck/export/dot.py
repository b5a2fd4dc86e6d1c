"""A machine as Graphviz DOT text, in the automata-learning dialect that
:mod:`fsmcheck.importers.dot` reads back (and AALpy, LearnLib and the Automata Wiki use).

The shared state-diagram renderer (``fsmcheck render``) is the richer view; this writer
is the plain, dependency-free one, written without the graphviz package. It writes, in
order of preference:

1. **A Mealy machine** -- one enumerated input signal, one enumerated output signal,
   every transition ``when x == a / y = b`` (what :mod:`fsmcheck.importers.dot` makes of a
   Mealy ``.dot`` file): an edge ``"s" -> "t" [label="a / b"]`` per transition.
2. **A DFA** -- one enumerated input, the one output ``accept`` emitted exactly by the
   reactions into some states (what the importer makes of a DFA file): those states
   drawn ``shape=doublecircle``, an edge labelled with its letter per transition.
3. **Any other machine without variables** whose inputs have at most
   :data:`MAX_LETTERS` input symbols: the same dialect over the *symbols*: a letter is
   an input symbol in the seed's notation (``{timeR, isCar}``), an output letter the
   output symbol (``{sigG}``, or ``absent``), one edge per (state, symbol, reaction), so
   ``else`` guards, don't cares and non-determinism are spelled out. Under ``stutter``
   the absent symbol is left out (the reading stutters on it again); without it, it
   is the letter ``absent``.
4. Otherwise (variables, or too many symbols), a drawing: labels ``guard / outputs`` in
   the seed's notation, which no Mealy reader takes back as the same machine.

The start edge ``__start0 -> s`` marks each initial state, and every state is declared
(in order), so the states, their order, the initial states, the transitions and their
order survive a round trip :func:`to_dot` then :func:`~fsmcheck.importers.dot.parse_dot`.
What the dialect cannot say: the signals come back named ``i`` and ``o``, their values in
the order edges first use them, and values no edge uses are gone; a machine without
``stutter`` comes back with it (the dialect's convention), so forms 1 and 2 need
``stutter``; whether a DFA accepts the empty word (the initial state drawn doublecircle
with no accepting edge into it) is not a reaction, and is written only when an edge
enters the initial state accepting.

Examples
--------
>>> from fsmcheck.model.expr import Signal
>>> from fsmcheck.model.machine import Machine
>>> m = Machine.build("T", inputs=["go"], outputs=["on"], initial=["idle"],
...     transitions=[("idle", "busy", Signal("go"), ["on"]), ("busy", "idle", None, [])])
>>> print(to_dot(m), end="")
digraph "T" {
    "idle" [shape=circle];
    "busy" [shape=circle];
    __start0 [label="", shape=none];
    __start0 -> "idle";
    "idle" -> "busy" [label="{go} / {on}"];
    "busy" -> "idle" [label="absent / absent"];
    "busy" -> "idle" [label="{go} / absent"];
}
"""

from __future__ import annotations

from collections.abc import Iterator

from ..model import expr as E
from ..model.machine import Machine
from ..model.signals import count_symbols, groups, is_valued, split, symbols
from ..model.trace import format_symbol

MAX_LETTERS = 256


def quote(text: str) -> str:
    """A DOT double-quoted string."""
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _round_trips(a: str, b: str) -> bool:
    """Whether the label ``a / b`` splits back into ``a`` and ``b``."""
    from ..importers.dot import split_label

    if not a or not b or a != a.strip() or b != b.strip() or "\n" in a + b:
        return False
    try:
        return split_label(f"{a} / {b}") == (a, b)
    except ValueError:
        return False


def mealy_labels(machine: Machine) -> list[str] | None:
    """The label ``in / out`` of each transition when ``machine`` is a Mealy machine over
    one enumerated input and one enumerated output (form 1 above), else None.

    >>> from fsmcheck.importers.dot import parse_dot
    >>> mealy_labels(parse_dot('digraph { __start0 -> p; p -> p [label="a / SYN(0)"] }'))
    ['a / SYN(0)']
    """
    ins, outs = groups(machine.inputs), groups(machine.outputs)
    if (machine.variables or not machine.stutter or len(ins) != 1 or len(outs) != 1
            or not all(map(is_valued, machine.inputs + machine.outputs))):
        return None
    labels: list[str] = []
    for t in machine.transitions:
        if (t.is_else or t.assignments or not isinstance(t.guard, E.Signal)
                or len(t.outputs) != 1):
            return None
        a, b = split(t.guard.name), split(next(iter(t.outputs)))
        assert a is not None and b is not None
        if not _round_trips(a[1], b[1]):
            return None
        labels.append(f"{a[1]} / {b[1]}")
    return labels


def dfa_labels(machine: Machine) -> tuple[list[str], set[str]] | None:
    """For a DFA as :mod:`fsmcheck.importers.dot` reads one (one enumerated input, the
    one output ``accept``, emitted exactly by the reactions into accepting states): the
    letter of each transition and the accepting states; else None.

    >>> from fsmcheck.importers.dot import parse_dot
    >>> dfa_labels(parse_dot('digraph { __start0 -> p; q [shape=doublecircle];'
    ...                      ' p -> q [label=a]; q -> p [label=b] }'))
    (['a', 'b'], {'q'})
    """
    from ..importers.dot import ACCEPT

    ins = groups(machine.inputs)
    if (machine.variables or not machine.stutter or len(ins) != 1
            or not all(map(is_valued, machine.inputs)) or machine.outputs != (ACCEPT,)):
        return None
    letters: list[str] = []
    into: dict[str, set[bool]] = {}
    for t in machine.transitions:
        if t.is_else or t.assignments or not isinstance(t.guard, E.Signal):
            return None
        a = split(t.guard.name)
        assert a is not None
        if not a[1] or a[1] != a[1].strip() or "\n" in a[1]:
            return None
        letters.append(a[1])
        into.setdefault(t.target, set()).add(ACCEPT in t.outputs)
    if any(len(v) > 1 for v in into.values()):
        return None  # a state entered both accepting and not: not a DFA's reading
    accepting = {s for s, v in into.items() if True in v}
    with_slash = [x for x in letters if "/" in x]
    # a label with '/' reads as 'input / output' unless the file is a DFA over whole
    # labels: some label without '/' and some accepting state (importers/dot.py)
    if with_slash and (len(with_slash) == len(letters) or not accepting):
        return None
    return letters, accepting


def _symbol_edges(machine: Machine) -> list[tuple[str, str, str]] | None:
    """Form 2: ``(source, target, label)`` per state, input symbol and reaction."""
    from ..analyses.simulate import possible_updates

    if machine.variables or count_symbols(machine.inputs) > MAX_LETTERS:
        return None
    letters = [x for x in symbols(machine.inputs) if x or not machine.stutter]
    edges: list[tuple[str, str, str]] = []
    for s in machine.states:
        for x in letters:
            a = format_symbol(x, machine.inputs)
            seen = sorted(possible_updates(machine, s, x),
                          key=lambda r: (machine.states.index(r[0]), sorted(r[1])))
            for target, y in seen:
                b = format_symbol(y, machine.outputs)
                if not _round_trips(a, b):
                    return None
                edges.append((s, target, f"{a} / {b}"))
    return edges


def _lines(machine: Machine, edges: list[tuple[str, str, str]],
           accepting: set[str] | None = None) -> Iterator[str]:
    yield f"digraph {quote(machine.name)} {{"
    for s in machine.states:
        shape = "doublecircle" if accepting and s in accepting else "circle"
        yield f"    {quote(s)} [shape={shape}];"
    for k, s in enumerate(machine.initial):
        yield f'    __start{k} [label="", shape=none];'
        yield f"    __start{k} -> {quote(s)};"
    for src, dst, label in edges:
        yield f"    {quote(src)} -> {quote(dst)} [label={quote(label)}];"
    yield "}"


def to_dot(machine: Machine) -> str:
    """``machine`` as a DOT digraph (see the module docstring for the three forms)."""
    labels = mealy_labels(machine)
    accepting: set[str] | None = None
    if labels is None:
        dfa = dfa_labels(machine)
        if dfa is not None:
            labels, accepting = dfa
    edges: list[tuple[str, str, str]] | None
    if labels is not None:
        edges = [(t.source, t.target, lb) for t, lb in zip(machine.transitions, labels,
                                                            strict=True)]
    else:
        edges = _symbol_edges(machine)
    if edges is None:
        edges = [(t.source, t.target, t.label) for t in machine.transitions]
    return "\n".join(_lines(machine, edges, accepting)) + "\n"


__all__ = ["MAX_LETTERS", "dfa_labels", "mealy_labels", "quote", "to_dot"]
