"""Mealy machines, Moore machines and DFAs written in Graphviz DOT, read as machines.

The automata-learning community (the Radboud Automata Wiki, AALpy, LearnLib) writes its
models in one DOT dialect::

    digraph g {
        __start0 [label="" shape="none"];
        __start0 -> s0;
        s0 [shape="circle" label="s0"];
        s0 -> s1 [label="a / B"];
    }

This module has a small DOT reader of its own (:func:`read_dot`: identifiers, numerals,
quoted strings with escapes and ``+`` concatenation, HTML strings, attribute lists with
``,`` / ``;`` / space separators, edge chains, ``node`` / ``edge`` / ``graph`` defaults,
subgraphs, ports, ``//``, ``/* */`` and ``#`` comments), and reads the graph as a machine
(:func:`to_machine`). Every error is a diagnostic at ``file:line:col``.

The reading
-----------
- The **initial state** is the target of the edge from the invisible ``__start0`` node
  (any node named ``__start`` + digits; several such edges give several initial states).
  A file without one is an error: the dialect has no other way to say it.
- **States** are the nodes other than the start nodes, in the order the file first
  names them. A DOT id that is an ``.fsm`` identifier is the state's name; another
  (``"0"``, ``"q-1"``, a keyword) becomes a readable identifier (``s0``, ``q_1``,
  ``else_``), distinct from every other name; :attr:`DotMachine.state_ids` maps back.
  A node's ``label`` is not its name (ASML files label ``s0`` as ``"0"``).
- **Mealy** (an edge label ``input / output``): the input letter is the value of the
  enumerated input signal ``i``, the output letter that of the output ``o``: the edge is
  the transition ``src -> dst when i == input / o = output``, in the model the pure signals
  ``i=input`` and ``o=output`` (:mod:`fsmcheck.model.signals`). The label splits at
  ``" / "`` when the label has it, else at ``"/"``; letters keep every other character
  (``|Pds(StateVideoOn)|``, ``SYN(V,V,0)``); a label with two separators is ambiguous and
  an error. An ONFSM's several edges for one (state, input) are several transitions, so
  the machine is non-deterministic; a partial machine lacks transitions, so it is not
  receptive.
- **Moore** (plain edge labels, outputs in the node labels ``"{ A | 0 }"``, ``"s0|1"``,
  or a label that is only the output, ``"N"``): the output belongs to the state, and a
  reaction emits the output of the state it enters (AALpy's ``step``). The initial
  state's own output is the output of the empty word, which no reaction emits:
  :attr:`DotMachine.initial_output` keeps it.
- **DFA** (plain edge labels, accepting states drawn ``shape=doublecircle``): a reaction
  emits the pure output ``accept`` when it enters an accepting state, so a word is in the
  language exactly when its last reaction emits ``accept``; whether the empty word is
  accepted is :attr:`DotMachine.initial_output` (``"accept"`` or None). A file whose edge
  labels are mixed (AALpy's visibly pushdown ``arithmetics.dot``: ``"1"``, ``"( /
  push(()"``) is read as a DFA over its whole labels.
- Every machine has ``stutter`` set (the Lee–Varaiya convention: on the absent input the
  machine stays and emits absent), so that an input-complete machine is receptive.
- Each transition keeps its edge's line and span, so witnesses point into the ``.dot``
  file. The machine is named after the file stem, made an identifier.

Quoted strings: ``\\"`` is a quote, ``\\\\`` a backslash, ``\\n`` / ``\\l`` / ``\\r`` a
line break, a backslash before a line break continues the line; other escapes (``\\N``)
stay as written.

Examples
--------
>>> m = parse_dot('digraph g { __start0 -> s0; s0 -> s1 [label="a / X"];'
...               ' s1 -> s0 [label="a/Y"] }', "toy.dot")
>>> m.name, m.inputs, m.outputs, m.states, m.initial, m.stutter
('toy', ('i=a',), ('o=X', 'o=Y'), ('s0', 's1'), ('s0',), True)
>>> [(t.source, t.target, t.guard, sorted(t.outputs)) for t in m.transitions]
[('s0', 's1', Signal(name='i=a'), ['o=X']), ('s1', 's0', Signal(name='i=a'), ['o=Y'])]
"""

from __future__ import annotations

import bisect
import dataclasses
import itertools
import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Literal

from ..errors import (
    Diagnostic,
    FsmSyntaxError,
    FsmUsageError,
    Source,
    Span,
    first_control,
    read_source,
)
from ..model import expr as E
from ..model.fsm_text import is_identifier
from ..model.machine import Machine, Transition
from ..model.signals import valued
from .kiss2 import machine_name, unique_identifiers

Kind = Literal["auto", "mealy", "moore", "dfa"]
KINDS: tuple[str, ...] = ("auto", "mealy", "moore", "dfa")

INPUT = "i"
OUTPUT = "o"
ACCEPT = "accept"

_START = re.compile(r"__start[0-9]*\Z")

# -- tokens ------------------------------------------------------------------------------------

# Whitespace and comments, then one token; the token's kind is the name of its group.
_TOKEN = re.compile(r"""
    (?:[ \t\r\n\f\v\ufeff]+ | //[^\n]* | /\*.*?\*/ | ^\#[^\n]*)*
    (?:
        (?P<str>"(?:[^"\\]|\\.)*")
      | (?P<id>[A-Za-z_\x80-\U0010ffff][A-Za-z0-9_\x80-\U0010ffff]*)
      | (?P<num>-?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?))
      | (?P<op>->|--|[{}\[\];,=:+])
      | (?P<html><)
      | (?P<end>\Z)
    )""", re.X | re.S | re.M)

_ESCAPE = re.compile(r"\\(\r?\n|.)", re.S)
_UNESCAPED = {'"': '"', "\\": "\\", "n": "\n", "l": "\n", "r": "\n"}

# A token: (kind, text as written, start offset, end offset); kind is one of
# "str", "id", "num", "html", "op", "end".
Token = tuple[str, str, int, int]

_KEYWORDS = frozenset({"strict", "graph", "digraph", "subgraph", "node", "edge"})


def unescape(raw: str) -> str:
    """The text of a DOT quoted string, without its quotes (see the module docstring).

    >>> unescape(r'"a \\"b\\" \\\\ c\\nd\\N"')
    'a "b" \\\\ c\\nd\\\\N'
    """
    body = raw[1:-1]
    if "\\" not in body:
        return body

    def one(m: re.Match[str]) -> str:
        ch = m.group(1)
        if ch in ("\n", "\r\n"):
            return ""
        return _UNESCAPED.get(ch, m.group(0))

    return _ESCAPE.sub(one, body)


class _Positions:
    """Offsets to 1-based (line, column)."""

    def __init__(self, source: Source):
        self.source = source
        self.starts = [0] + [m.end() for m in re.finditer("\n", source.text)]

    def at(self, offset: int) -> tuple[int, int]:
        k = bisect.bisect_right(self.starts, offset) - 1
        return k + 1, offset - self.starts[k] + 1

    def span(self, start: int, end: int) -> Span:
        line, col = self.at(start)
        end_line, end_col = self.at(max(start + 1, end))
        return Span(self.source, line, col, end_line, end_col)


def _error(pos: _Positions, start: int, end: int, message: str,
           hint: str | None = None) -> FsmSyntaxError:
    return FsmSyntaxError(Diagnostic(message, pos.span(start, end), hint))


def tokenize(source: Source) -> list[Token]:
    """The tokens of DOT text, ending with an ``end`` token; a character that starts no
    token, an unterminated string or comment is an :class:`FsmSyntaxError`."""
    text = source.text
    out: list[Token] = []
    append = out.append
    pos = 0
    match = _TOKEN.match
    positions: _Positions | None = None
    while True:
        m = match(text, pos)
        if m is None:
            # the skip part always matches; the token part failed at the first non-blank
            start = _skip_end(text, pos)
            positions = positions or _Positions(source)
            raise _bad_character(positions, text, start)
        kind = m.lastgroup
        assert kind is not None
        start = m.start(kind)
        if kind == "html":
            end = _html_end(text, start)
            if end < 0:
                positions = positions or _Positions(source)
                raise _error(positions, start, start + 1, "unterminated HTML string '<...>'",
                             "an HTML label ends with the '>' matching its '<'")
            append(("html", text[start:end], start, end))
            pos = end
            continue
        end = m.end()
        append((kind, m.group(kind), start, end))
        if kind == "end":
            return out
        pos = end


def _skip_end(text: str, pos: int) -> int:
    m = re.compile(r"(?:[ \t\r\n\f\v\ufeff]+|//[^\n]*|/\*.*?\*/|^\#[^\n]*)*",
                   re.S | re.M).match(text, pos)
    return m.end() if m else pos


def _bad_character(pos: _Positions, text: str, start: int) -> FsmSyntaxError:
    if text.startswith("/*", start):
        return _error(pos, start, start + 2, "unterminated comment '/*'",
                      "a comment ends with '*/'")
    if text.startswith('"', start):
        return _error(pos, start, start + 1, "unterminated string: no closing '\"'")
    ch = text[start]
    return _error(pos, start, start + 1, f"unexpected character {ch!r}",
                  "DOT names are letters, digits and '_', numerals, or quoted strings")


def _html_end(text: str, start: int) -> int:
    depth = 0
    for k in range(start, len(text)):
        ch = text[k]
        if ch == "<":
            depth += 1
        elif ch == ">":
            depth -= 1
            if depth == 0:
                return k + 1
    return -1


# -- the graph ---------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class DotNode:
    """A node: its id, its attributes (all statements about it merged), where first named."""

    id: str
    attrs: Mapping[str, str]
    span: Span


@dataclass(frozen=True, slots=True)
class DotEdge:
    """An edge ``source -> target [attrs]``, with the span of the edge and of its label."""

    source: str
    target: str
    attrs: Mapping[str, str]
    span: Span
    label_span: Span | None = None

    @property
    def line(self) -> int:
        return self.span.line


@dataclass(frozen=True, slots=True)
class DotGraph:
    """A parsed DOT file: nodes in the order first named, edges in file order."""

    source: Source
    name: str | None
    directed: bool
    strict: bool
    nodes: Mapping[str, DotNode]
    edges: tuple[DotEdge, ...]
    attrs: Mapping[str, str] = field(default_factory=dict)
    span: Span | None = None


@dataclass
class _Scope:
    node: dict[str, str]
    edge: dict[str, str]


class _Parser:
    """Recursive descent over the tokens. ``kinds[k]`` is a token's kind, an operator's
    kind being its text, so that the hot tests are one list index and one comparison."""

    def __init__(self, source: Source, tokens: list[Token]):
        self.source = source
        # more end tokens: a look-ahead (up to 8 tokens, the fast path) never overruns
        self.tokens = [*tokens, *[tokens[-1]] * 9]
        self.kinds = [t[0] if t[0] != "op" else t[1] for t in self.tokens]
        self.k = 0
        self.pos = _Positions(source)
        self.nodes: dict[str, dict[str, str]] = {}
        self.node_spans: dict[str, tuple[int, int]] = {}
        self.edges: list[DotEdge] = []
        self.graph_attrs: dict[str, str] = {}

    def is_keyword(self, word: str, ahead: int = 0) -> bool:
        t = self.tokens[self.k + ahead]
        return t[0] == "id" and t[1].lower() == word

    def fail(self, message: str, hint: str | None = None) -> FsmSyntaxError:
        t = self.tokens[self.k]
        if t[0] == "end":
            return _error(self.pos, max(0, t[2] - 1), t[2],
                          message + ", found the end of the file", hint)
        return _error(self.pos, t[2], t[3], f"{message}, found {t[1]!r}", hint)

    def expect(self, op: str, what: str) -> Token:
        if self.kinds[self.k] != op:
            raise self.fail(f"expected {what}")
        self.k += 1
        return self.tokens[self.k - 1]

    def is_id(self, ahead: int = 0) -> bool:
        t = self.tokens[self.k + ahead]
        return t[0] in ("str", "num", "html") or (t[0] == "id"
                                                  and t[1].lower() not in _KEYWORDS)

    def ident(self, what: str) -> tuple[str, int, int]:
        """An ID (identifier, numeral, quoted string, possibly ``+``-joined, or HTML)."""
        t = self.tokens[self.k]
        kind = t[0]
        if kind == "str":
            self.k += 1
            text = unescape(t[1]) if "\\" in t[1] else t[1][1:-1]
            end = t[3]
            while self.kinds[self.k] == "+" and self.kinds[self.k + 1] == "str":
                nxt = self.tokens[self.k + 1]
                text += unescape(nxt[1])
                end = nxt[3]
                self.k += 2
            return text, t[2], end
        if kind == "id":
            if t[1].lower() in _KEYWORDS:
                raise self.fail(f"expected {what}", hint=f"'{t[1]}' is a DOT keyword: quote it")
            self.k += 1
            return t[1], t[2], t[3]
        if kind == "num":
            self.k += 1
            return t[1], t[2], t[3]
        if kind == "html":
            self.k += 1
            return t[1][1:-1], t[2], t[3]
        raise self.fail(f"expected {what}")

    # grammar
    def graph(self) -> DotGraph:
        first = self.tokens[0]
        strict = False
        if self.is_keyword("strict"):
            strict = True
            self.k += 1
        if self.is_keyword("graph"):
            t = self.tokens[self.k]
            raise _error(self.pos, t[2], t[3], "an undirected graph is not a state machine",
                         "write 'digraph' and '->' edges")
        if not self.is_keyword("digraph"):
            raise self.fail("expected 'digraph'", hint="a DOT file starts with 'digraph NAME {'")
        self.k += 1
        name: str | None = None
        if self.is_id():
            name = self.ident("the graph's name")[0]
        self.expect("{", "'{' to open the graph")
        self.stmt_list(_Scope({}, {}), top=True)
        close = self.expect("}", "'}' to close the graph")
        if self.kinds[self.k] != "end":
            raise self.fail("text after the graph's closing '}'",
                            hint="fsmcheck reads one graph per file")
        nodes = {n: DotNode(n, attrs, self.pos.span(*self.node_spans[n]))
                 for n, attrs in self.nodes.items()}
        return DotGraph(self.source, name, True, strict, nodes, tuple(self.edges),
                        self.graph_attrs, self.pos.span(first[2], close[3]))

    def stmt_list(self, scope: _Scope, top: bool = False) -> list[str]:
        """Statements up to the closing '}' (not consumed); the nodes they name."""
        named: dict[str, None] = {}
        kinds = self.kinds
        while True:
            k = self.k
            kind = kinds[k]
            if kind == "}" or kind == "end":
                return list(named)
            if (kinds[k + 1] == "->" and kinds[k + 3] == "[" and kinds[k + 5] == "="
                    and kinds[k + 7] == "]" and kinds[k + 8] != "["):
                self.simple_edge(scope, named)  # the common case, A -> B [label="..."]
            else:
                self.stmt(scope, named, top)
            if kinds[self.k] == ";":
                self.k += 1

    def simple_edge(self, scope: _Scope, named: dict[str, None]) -> None:
        """``A -> B [KEY = VALUE]``, one edge with one attribute (most edges of the
        corpora): the tokens are read in place, with the checks of the general path."""
        k = self.k
        src, s0, e0 = self.ident("a node, an edge or an attribute")
        self.k += 1
        dst, s1, e1 = self.ident("a node")
        self.k += 1
        key = self.ident("an attribute name or ']'")[0]
        self.k += 1
        value, vs, ve = self.ident(f"a value for '{key}'")
        self.k += 1  # ']'
        for node, start, end in ((src, s0, e0), (dst, s1, e1)):
            if node not in self.nodes:
                self.nodes[node] = dict(scope.node)
                self.node_spans[node] = (start, end)
            named[node] = None
        attrs = dict(scope.edge) if scope.edge else {}
        attrs[key] = value
        pos = self.pos
        span = pos.span(self.tokens[k][2], self.tokens[self.k - 1][3])
        label_span = pos.span(vs, ve) if key == "label" else None
        self.edges.append(DotEdge(src, dst, attrs, span, label_span))

    def stmt(self, scope: _Scope, named: dict[str, None], top: bool) -> None:
        kinds = self.kinds
        t = self.tokens[self.k]
        if t[0] == "id" and kinds[self.k + 1] == "[" and t[1].lower() in ("graph", "node",
                                                                         "edge"):
            self.k += 1
            attrs, _spans = self.attr_lists()
            which = t[1].lower()
            if which == "node":
                scope.node.update(attrs)
            elif which == "edge":
                scope.edge.update(attrs)
            elif top:
                self.graph_attrs.update(attrs)
            return
        if kinds[self.k + 1] == "=" and self.is_id():
            key = self.ident("an attribute name")[0]
            self.k += 1
            value = self.ident("an attribute value")[0]
            if top:
                self.graph_attrs[key] = value
            return
        lhs, start, is_subgraph = self.endpoint(scope)
        for n in lhs:
            named[n] = None
        kind = kinds[self.k]
        if kind == "->" or kind == "--":
            self.edge_stmt(scope, lhs, start, named)
        elif kind == "[" and not is_subgraph:  # a node statement with attributes
            attrs, _spans = self.attr_lists()
            self.nodes[lhs[0]].update(attrs)

    def endpoint(self, scope: _Scope) -> tuple[list[str], int, bool]:
        """A node id (port ignored) or a subgraph: the nodes, the start offset, and
        whether it was a subgraph."""
        t = self.tokens[self.k]
        if self.kinds[self.k] == "{" or self.is_keyword("subgraph"):
            if self.is_keyword("subgraph"):
                self.k += 1
                if self.is_id():
                    self.ident("the subgraph's name")
            self.expect("{", "'{' to open the subgraph")
            inner = self.stmt_list(_Scope(dict(scope.node), dict(scope.edge)))
            self.expect("}", "'}' to close the subgraph")
            return inner, t[2], True
        node, start, end = self.ident("a node, an edge or an attribute")
        if self.kinds[self.k] == ":":  # a port, perhaps a compass point: the same node
            self.k += 1
            self.ident("a port name")
            if self.kinds[self.k] == ":":
                self.k += 1
                self.ident("a compass point")
        if node not in self.nodes:
            self.nodes[node] = dict(scope.node)
            self.node_spans[node] = (start, end)
        return [node], start, False

    def edge_stmt(self, scope: _Scope, lhs: list[str], start: int,
                  named: dict[str, None]) -> None:
        chain = [lhs]
        kinds = self.kinds
        while kinds[self.k] == "->" or kinds[self.k] == "--":
            op = self.tokens[self.k]
            if op[1] == "--":
                raise _error(self.pos, op[2], op[3], "'--' is an undirected edge",
                             "a digraph's edges are written '->'")
            self.k += 1
            nodes, _s, _sub = self.endpoint(scope)
            for n in nodes:
                named[n] = None
            chain.append(nodes)
        attrs = dict(scope.edge) if scope.edge else {}
        label_at: tuple[int, int] | None = None
        if kinds[self.k] == "[":
            more, spans = self.attr_lists()
            attrs.update(more)
            label_at = spans.get("label")
        end = self.tokens[self.k - 1][3]
        span = self.pos.span(start, end)
        label_span = self.pos.span(*label_at) if label_at else None
        for a, b in itertools.pairwise(chain):
            for src in a:
                for dst in b:
                    self.edges.append(DotEdge(src, dst, attrs, span, label_span))

    def attr_lists(self) -> tuple[dict[str, str], dict[str, tuple[int, int]]]:
        attrs: dict[str, str] = {}
        spans: dict[str, tuple[int, int]] = {}
        kinds = self.kinds
        while kinds[self.k] == "[":
            self.k += 1
            while kinds[self.k] != "]":
                key, ks, ke = self.ident("an attribute name or ']'")
                if kinds[self.k] == "=":
                    self.k += 1
                    value, vs, ve = self.ident(f"a value for '{key}'")
                else:
                    value, vs, ve = "true", ks, ke
                attrs[key] = value
                spans[key] = (vs, ve)
                if kinds[self.k] == "," or kinds[self.k] == ";":
                    self.k += 1
            self.k += 1
        return attrs, spans


def read_dot(source: Source) -> DotGraph:
    """Parse DOT text into a :class:`DotGraph`; malformed text is an
    :class:`FsmSyntaxError` at its line and column.

    >>> g = read_dot(Source("x.dot", 'digraph { a -> b -> "c d" [label=x]; a [shape=box] }'))
    >>> list(g.nodes), [(e.source, e.target, e.attrs["label"]) for e in g.edges]
    (['a', 'b', 'c d'], [('a', 'b', 'x'), ('b', 'c d', 'x')])
    >>> g.nodes["a"].attrs
    {'shape': 'box'}
    """
    return _Parser(source, tokenize(source)).graph()


# -- the machine -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class DotMachine:
    """A machine read from DOT, with what the machine itself does not say.

    ``kind`` is how the file was read; ``state_ids`` maps each state to its DOT node id;
    ``initial_output`` is, for a Moore machine, the output of the initial state (the
    output of the empty word) and, for a DFA, ``"accept"`` when the initial state is
    accepting (None otherwise, and for Mealy machines).
    """

    machine: Machine
    kind: Literal["mealy", "moore", "dfa"]
    state_ids: Mapping[str, str]
    initial_output: str | None = None


def _state_names(ids: Sequence[str]) -> dict[str, str]:
    """DOT id -> state name: an identifier is kept; the others become identifiers that
    clash with no kept id and with each other."""
    kept = {n: n for n in ids if is_identifier(n)}
    renamed = unique_identifiers([n for n in ids if n not in kept], set(kept), "s")
    return {n: kept.get(n) or renamed[n] for n in ids}


def split_label(label: str) -> tuple[str, str] | None:
    """``(input, output)`` of a Mealy label, or None when it has no ``/``.

    Raises ValueError when the separator is ambiguous.

    >>> split_label("a / B"), split_label("SIGNDATA/OK"), split_label("( / push(()")
    (('a', 'B'), ('SIGNDATA', 'OK'), ('(', 'push(()'))
    >>> split_label("coin") is None
    True
    """
    sep = " / " if " / " in label else "/"
    count = label.count(sep)
    if count == 0:
        return None
    if count > 1:
        raise ValueError(f"the label {label!r} has {count} separators {sep!r}: "
                         "input and output cannot be told apart")
    a, _s, b = label.partition(sep)
    return a.strip(), b.strip()


def _moore_output(label: str) -> str:
    """The output in a Moore node label: ``{ A | 0 }`` and ``A|0`` give ``0``,
    a label without ``|`` is the output itself."""
    text = label.strip()
    if text.startswith("{") and text.endswith("}"):
        text = text[1:-1]
    if "|" in text:
        return text.split("|")[-1].strip()
    return text.strip()


def _detect(graph: DotGraph, edges: Sequence[DotEdge], states: Sequence[str]
            ) -> Literal["mealy", "moore", "dfa"]:
    labels = [e.attrs.get("label") for e in edges]
    split = [lb is not None and "/" in lb for lb in labels]
    if edges and all(split):
        return "mealy"
    shapes = [graph.nodes[s].attrs.get("shape", "").lower() for s in states]
    node_labels = [graph.nodes[s].attrs.get("label") for s in states]
    if any(split):
        if "doublecircle" in shapes:
            return "dfa"
        first = next(e for e, sp in zip(edges, split, strict=True) if not sp)
        what = " has no label" if "label" not in first.attrs else "'s label has no '/'"
        raise _label_error(first, f"the edge{what}: expected 'input / output' (other edges "
                                  "of the file have one)")
    if any(lb is not None and "|" in lb for lb in node_labels):
        return "moore"
    if "doublecircle" in shapes:
        return "dfa"
    if states and all(lb is not None and lb != s for lb, s in zip(node_labels, states,
                                                                   strict=True)):
        return "moore"
    return "dfa"


_ONE_LINE = "a letter is a value of a signal: one line of printable text"


def _unprintable(letter: str) -> str | None:
    """What makes ``letter`` unusable as a value, said without echoing it: a line break
    (``\\n`` in a label is one) or another control character, which no output of
    fsmcheck could show as written and no .fsm file could hold."""
    k = first_control(letter)
    if k is None:
        return None
    if letter[k] == "\n":
        return "holds a line break"
    return f"holds the control character U+{ord(letter[k]):04X}"


def _label_error(e: DotEdge, message: str, hint: str | None = None) -> FsmSyntaxError:
    return FsmSyntaxError(Diagnostic(message, e.label_span or e.span, hint))


def to_machine(graph: DotGraph, name: str, kind: Kind = "auto") -> DotMachine:
    """The machine a parsed DOT graph describes (see the module docstring)."""
    if kind not in KINDS:
        raise FsmUsageError(Diagnostic(f"kind must be one of {', '.join(KINDS)}, "
                                       f"not {kind!r}"))
    path = graph.source.path
    starts = {n for n in graph.nodes if _START.match(n)}
    initial_ids: list[str] = []
    edges: list[DotEdge] = []
    for e in graph.edges:
        if e.source in starts:
            if e.target in starts:
                raise FsmSyntaxError(Diagnostic("an edge between two start nodes", e.span))
            if e.target not in initial_ids:
                initial_ids.append(e.target)
        elif e.target in starts:
            raise FsmSyntaxError(Diagnostic(f"an edge into the start node '{e.target}'",
                                            e.span, "the start node only points at the "
                                                    "initial state"))
        else:
            edges.append(e)
    state_ids = [n for n in graph.nodes if n not in starts]
    if not state_ids:
        raise FsmSyntaxError(Diagnostic("the graph has no state", graph.span, path=path))
    if not initial_ids:
        raise FsmSyntaxError(Diagnostic(
            "no initial state: the graph has no edge from a '__start0' node", graph.span,
            "mark the initial state with '__start0 [shape=none, label=\"\"]; "
            "__start0 -> STATE;'"))
    names = _state_names(state_ids)
    read = _detect(graph, edges, state_ids) if kind == "auto" else kind
    inputs: dict[str, None] = {}
    outputs: dict[str, None] = {}
    transitions: list[Transition] = []
    initial_output: str | None = None
    state_out: dict[str, str] = {}
    if read == "moore":
        for s in state_ids:
            label = graph.nodes[s].attrs.get("label")
            if label is None:
                raise FsmSyntaxError(Diagnostic(
                    f"state '{s}' has no label: a Moore machine's node label holds the "
                    "state's output", graph.nodes[s].span, 'write s [label="{ s | OUTPUT }"]'))
            state_out[s] = _moore_output(label)
            bad = _unprintable(state_out[s])
            if bad:
                raise FsmSyntaxError(Diagnostic(f"state '{s}''s output {bad}",
                                                graph.nodes[s].span, _ONE_LINE))
        initial_output = state_out[initial_ids[0]]
    accepting = {s for s in state_ids
                 if graph.nodes[s].attrs.get("shape", "").lower() == "doublecircle"}
    if read == "dfa":
        outputs[ACCEPT] = None
        initial_output = ACCEPT if initial_ids[0] in accepting else None
    for e in edges:
        label = e.attrs.get("label")
        if label is None:
            raise _label_error(e, "the edge has no label: expected "
                               + ("'input / output'" if read == "mealy" else "an input letter"))
        if read == "mealy":
            try:
                parts = split_label(label)
            except ValueError as err:
                raise _label_error(e, str(err),
                                   "separate input and output by ' / ' once") from None
            if parts is None:
                raise _label_error(e, "the edge's label has no '/': expected "
                                      "'input / output'")
            letter, out = parts
        else:
            letter = label.strip()
            out = ""
        if not letter:
            raise _label_error(e, "the edge's label has an empty input letter")
        bad = _unprintable(letter) or _unprintable(out)
        if bad:
            raise _label_error(e, f"the edge's label {bad}", _ONE_LINE)
        sig = valued(INPUT, letter)
        inputs.setdefault(sig)
        emitted: frozenset[str]
        if read == "mealy":
            if not out:
                raise _label_error(e, "the edge's label has an empty output letter")
            emitted = frozenset({valued(OUTPUT, out)})
        elif read == "moore":
            emitted = frozenset({valued(OUTPUT, state_out[e.target])})
        else:
            emitted = frozenset({ACCEPT}) if e.target in accepting else frozenset()
        outputs.update(dict.fromkeys(sorted(emitted)))
        transitions.append(Transition(names[e.source], names[e.target], E.Signal(sig),
                                      emitted, line=e.line, span=e.span))
    if read == "moore":
        # every state's output is a value of o, reached or not (the initial one included)
        for s in state_ids:
            outputs.setdefault(valued(OUTPUT, state_out[s]))
    machine = Machine(name, tuple(inputs), tuple(outputs), tuple(names[s] for s in state_ids),
                      tuple(names[s] for s in initial_ids), tuple(transitions), stutter=True,
                      span=graph.span)
    return DotMachine(machine, read, {names[s]: s for s in state_ids}, initial_output)


def parse_dot(text: str, path: str = "<string>", name: str | None = None,
              kind: Kind = "auto") -> Machine:
    """The machine of DOT ``text``; named ``name`` or after ``path``'s stem."""
    graph = read_dot(Source(path, text))
    return to_machine(graph, name or machine_name(path), kind).machine


def read_dot_machine(path: str | os.PathLike[str], kind: Kind = "auto") -> DotMachine:
    """A ``.dot`` file (read with the same checks as ``.fsm`` files) as a
    :class:`DotMachine`."""
    return to_machine(read_dot(read_source(path)), machine_name(path), kind)


def load_dot(path: str | os.PathLike[str], kind: Kind = "auto") -> Machine:
    """The machine of a ``.dot`` file."""
    return read_dot_machine(path, kind).machine


def common_alphabet(*machines: Machine) -> tuple[Machine, ...]:
    """The machines over one alphabet: each declares every input and output letter of
    all of them (in the order first seen), so that refinement and equivalence compare
    their behaviors rather than stop at their types. No transition is added: a letter a
    machine has no edge for blocks it (it is not receptive to that letter).

    >>> a = parse_dot('digraph { __start0 -> p; p -> p [label="x/0"] }', "a.dot")
    >>> b = parse_dot('digraph { __start0 -> p; p -> p [label="y/1"] }', "b.dot")
    >>> [m.inputs + m.outputs for m in common_alphabet(a, b)]
    [('i=x', 'i=y', 'o=0', 'o=1'), ('i=x', 'i=y', 'o=0', 'o=1')]
    """
    inputs = tuple(dict.fromkeys(n for m in machines for n in m.inputs))
    outputs = tuple(dict.fromkeys(n for m in machines for n in m.outputs))
    return tuple(dataclasses.replace(m, inputs=inputs, outputs=outputs) for m in machines)


__all__ = [
    "ACCEPT",
    "INPUT",
    "KINDS",
    "OUTPUT",
    "DotEdge",
    "DotGraph",
    "DotMachine",
    "DotNode",
    "common_alphabet",
    "load_dot",
    "parse_dot",
    "read_dot",
    "read_dot_machine",
    "split_label",
    "to_machine",
    "tokenize",
    "unescape",
]
