"""W3C SCXML (a subset) to a flat :class:`Machine`, with SCXML's own run-to-completion
meaning.

The subset (docs/statecharts.md, "SCXML import"): ``scxml``, ``state``, ``parallel``,
``initial``, ``final``, ``history`` (shallow and deep), ``transition`` (``event``,
``cond``, ``target``, ``type``), ``datamodel``/``data`` (booleans and integers),
``onentry``/``onexit`` holding ``assign``, ``raise`` and ``send`` (an event name only).
Everything else (``script``, ``invoke``, ``if``, ``log``, ``send`` with a delay or a
target other than ``#_parent``, ``donedata``, any other attribute...) is refused with
``file:line:col`` and the element named, never ignored. Conditions and values are read
by a small parser of their own (booleans, integers, ``! && || == != === !== < <= > >=
+ - *``, ``In('id')``), never evaluated as code. The XML is read with expat, and a file
with a document type declaration or an entity is refused before anything in it is used.

The meaning follows the W3C algorithm, restricted to the subset: one external event per
reaction (the file's events are the values of one enumerated input ``event``; no event is
the absent input, on which nothing happens), the enabled transitions selected in document
order (an inner state's before its ancestors'), the exit and entry sets with ``onexit``
and ``onentry``, history recorded on exit, and then eventless transitions and raised
events processed to completion inside the same reaction (the macro-step). An event sent
with ``raise`` or ``send`` is an instantaneous signal: an output of that reaction, and an
internal event handled before it ends. A file written by ``fsmcheck export --format
scxml`` (every transition on the event ``react``, conditions on ``_event.data.x``) is read
back with its pure input signals.

The flat machine is built by explicit exploration of (configuration, history, data)
triples, named like hierarchical configurations: ``main.{r1.A, r2.B}``, with the
remembered history ``H(id: a, b)`` and the data ``[x=1]``.
"""

from __future__ import annotations

import itertools
import re
import xml.parsers.expat
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass, field

from ..engine.core import search
from ..engine.limits import Limits
from ..errors import Diagnostic, FsmSyntaxError, Source, Span
from ..model import expr as E
from ..model.machine import Machine, Transition
from ..model.signals import valued

NAMESPACE = "http://www.w3.org/2005/07/scxml"
MAX_STATES = 1_000  # explored (configuration, history, data) triples
MAX_MICROSTEPS = 100  # in one macro-step: more is a livelock
INT_RANGE = (-(2**31), 2**31 - 1)


@dataclass
class Element:
    tag: str
    attrs: dict[str, str]
    line: int
    column: int
    children: list[Element] = field(default_factory=list)
    parent: Element | None = None
    order: int = 0  # document order


class ScxmlError(FsmSyntaxError):
    """A file outside the subset, or not well-formed."""


def _error(source: Source, line: int, column: int, message: str, hint: str | None = None,
           width: int = 1) -> ScxmlError:
    return ScxmlError(Diagnostic(message, Span(source, line, column, line, column + width),
                                 hint))


def _refuse(source: Source, e: Element, what: str, hint: str | None = None) -> ScxmlError:
    return _error(source, e.line, e.column, f"<{e.tag}>: {what}", hint, len(e.tag) + 1)


# -- reading the XML --------------------------------------------------------------------


def read_xml(source: Source) -> Element:
    """The element tree of ``source``, each element with its position; DTDs and
    entities refused."""
    parser = xml.parsers.expat.ParserCreate(namespace_separator=" ")
    stack: list[Element] = []
    root: list[Element] = []
    counter = itertools.count()

    def refuse_dtd(*_args: object) -> None:
        raise _error(source, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1,
                     "a document type declaration is not accepted in SCXML input",
                     "remove the <!DOCTYPE ...>: fsmcheck reads no DTD and no entity")

    def refuse_entity(*_args: object) -> None:
        raise _error(source, parser.CurrentLineNumber, parser.CurrentColumnNumber + 1,
                     "an entity is not accepted in SCXML input")

    def start(name: str, attrs: dict[str, str]) -> None:
        ns, _, tag = name.rpartition(" ")
        e = Element(tag, {k.rpartition(" ")[2]: v for k, v in attrs.items()},
                    parser.CurrentLineNumber, parser.CurrentColumnNumber + 1,
                    parent=stack[-1] if stack else None, order=next(counter))
        if ns and ns != NAMESPACE:
            raise _refuse(source, e, f"element of the namespace '{ns}', not SCXML's")
        if stack:
            stack[-1].children.append(e)
        else:
            root.append(e)
        stack.append(e)

    def end(_name: str) -> None:
        stack.pop()

    parser.StartDoctypeDeclHandler = refuse_dtd
    parser.EntityDeclHandler = refuse_entity
    parser.SkippedEntityHandler = refuse_entity
    parser.ExternalEntityRefHandler = refuse_entity  # type: ignore[assignment]
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(source.text.encode("utf-8"), True)
    except xml.parsers.expat.ExpatError as err:
        raise _error(source, err.lineno, err.offset + 1,
                     f"not well-formed XML: {xml.parsers.expat.ErrorString(err.code)}"
                     ) from None
    if not root or root[0].tag != "scxml":
        where = root[0] if root else Element("?", {}, 1, 1)
        raise _refuse(source, where, "the document element of an SCXML file is <scxml>")
    return root[0]


# -- expressions --------------------------------------------------------------------------

_TOKEN = re.compile(r"\s*(?:(?P<num>\d+)|(?P<name>[A-Za-z_][A-Za-z0-9_.]*)|(?P<str>'[^']*'|"
                    r"\"[^\"]*\")|(?P<op>===|!==|==|!=|<=|>=|&&|\|\||[()!<>+\-*]))")

Value = int | bool
Env = dict[str, Value]


@dataclass(frozen=True)
class Expr:
    """A parsed condition or value: a tree of tuples, evaluated by :func:`evaluate`."""

    tree: tuple[object, ...]
    text: str


class _ExprParser:
    def __init__(self, text: str, fail: ExprFail):
        self.text = text
        self.fail = fail
        self.tokens: list[tuple[str, str]] = []
        pos = 0
        while pos < len(text):
            if text[pos:].strip() == "":
                break
            m = _TOKEN.match(text, pos)
            if m is None or m.end() == pos:
                raise fail(f"cannot read '{text[pos:].strip()[:20]}' in the expression "
                           f"'{text}'")
            kind = m.lastgroup or ""
            self.tokens.append((kind, m.group(kind)))
            pos = m.end()
        self.i = 0

    def peek(self) -> str | None:
        return self.tokens[self.i][1] if self.i < len(self.tokens) else None

    def take(self) -> tuple[str, str]:
        if self.i >= len(self.tokens):
            raise self.fail(f"the expression '{self.text}' ends too early")
        self.i += 1
        return self.tokens[self.i - 1]

    def parse(self) -> tuple[object, ...]:
        tree = self.or_()
        if self.i != len(self.tokens):
            raise self.fail(f"unexpected '{self.peek()}' in the expression '{self.text}'")
        return tree

    def or_(self) -> tuple[object, ...]:
        left = self.and_()
        while self.peek() == "||":
            self.take()
            left = ("or", left, self.and_())
        return left

    def and_(self) -> tuple[object, ...]:
        left = self.cmp()
        while self.peek() == "&&":
            self.take()
            left = ("and", left, self.cmp())
        return left

    def cmp(self) -> tuple[object, ...]:
        left = self.sum()
        if self.peek() in ("==", "!=", "===", "!==", "<", "<=", ">", ">="):
            op = self.take()[1]
            op = {"===": "==", "!==": "!="}.get(op, op)
            left = ("cmp", op, left, self.sum())
        return left

    def sum(self) -> tuple[object, ...]:
        left = self.product()
        while self.peek() in ("+", "-"):
            op = self.take()[1]
            left = ("arith", op, left, self.product())
        return left

    def product(self) -> tuple[object, ...]:
        left = self.unary()
        while self.peek() == "*":
            self.take()
            left = ("arith", "*", left, self.unary())
        return left

    def unary(self) -> tuple[object, ...]:
        if self.peek() == "!":
            self.take()
            return ("not", self.unary())
        if self.peek() == "-":
            self.take()
            return ("arith", "-", ("lit", 0), self.unary())
        return self.atom()

    def atom(self) -> tuple[object, ...]:
        kind, text = self.take()
        if text == "(":
            inner = self.or_()
            if self.take()[1] != ")":
                raise self.fail(f"missing ')' in the expression '{self.text}'")
            return inner
        if kind == "num":
            return ("lit", int(text))
        if kind == "name":
            if text in ("true", "false"):
                return ("lit", text == "true")
            if text == "In" and self.peek() == "(":
                self.take()
                k, arg = self.take()
                if k != "str" or self.take()[1] != ")":
                    raise self.fail(f"In(...) takes a quoted state id in '{self.text}'")
                return ("in", arg[1:-1])
            if text.startswith("_event.data."):
                return ("input", text.removeprefix("_event.data."))
            if "." in text:
                raise self.fail(f"'{text}' is outside the data model of booleans and "
                                "integers")
            return ("var", text)
        raise self.fail(f"unexpected '{text}' in the expression '{self.text}'")


class ExprFail:
    """Makes the error of an expression, located at its element."""

    def __init__(self, source: Source, e: Element, attr: str):
        self.source, self.e, self.attr = source, e, attr

    def __call__(self, message: str) -> ScxmlError:
        if not self.e.attrs.get(self.attr, "").strip():
            message = ("an empty expression is no condition or value (ECMAScript reads it "
                       "as undefined)")
        return _refuse(self.source, self.e, f"{self.attr}: {message}",
                       "conditions and values are booleans and integers with ! && || "
                       "== != < <= > >= + - * and In('id')")


def evaluate(tree: tuple[object, ...], env: Env, active: frozenset[str],
             inputs: frozenset[str]) -> Value:
    kind = tree[0]
    if kind == "lit":
        return tree[1]  # type: ignore[return-value]
    if kind == "var":
        return env[str(tree[1])]
    if kind == "in":
        return tree[1] in active
    if kind == "input":
        return tree[1] in inputs
    if kind == "not":
        return not evaluate(tree[1], env, active, inputs)  # type: ignore[arg-type]
    if kind in ("and", "or"):
        a = bool(evaluate(tree[1], env, active, inputs))  # type: ignore[arg-type]
        if (kind == "and" and not a) or (kind == "or" and a):
            return a
        return bool(evaluate(tree[2], env, active, inputs))  # type: ignore[arg-type]
    left = evaluate(tree[2], env, active, inputs)  # type: ignore[arg-type]
    right = evaluate(tree[3], env, active, inputs)  # type: ignore[arg-type]
    op = tree[1]
    if kind == "cmp":
        return bool({"==": left == right, "!=": left != right, "<": left < right,
                     "<=": left <= right, ">": left > right, ">=": left >= right}[str(op)])
    x, y = int(left), int(right)
    return x + y if op == "+" else x - y if op == "-" else x * y


# -- the chart -----------------------------------------------------------------------------

STATE_TAGS = ("state", "parallel", "final")
_ALLOWED: dict[str, set[str]] = {
    "scxml": {"xmlns", "version", "datamodel", "name", "initial", "binding"},
    "state": {"id", "initial"}, "parallel": {"id"}, "final": {"id"},
    "initial": set(), "history": {"id", "type"},
    "transition": {"event", "cond", "target", "type"},
    "datamodel": set(), "data": {"id", "expr"},
    "onentry": set(), "onexit": set(),
    "assign": {"location", "expr"}, "raise": {"event"}, "send": {"event", "target"},
}
_CHILDREN: dict[str, set[str]] = {
    "scxml": {"state", "parallel", "final", "datamodel"},
    "state": {"state", "parallel", "final", "initial", "history", "transition", "onentry",
              "onexit"},
    "parallel": {"state", "parallel", "history", "transition", "onentry", "onexit"},
    "final": {"onentry", "onexit"},
    "initial": {"transition"}, "history": {"transition"},
    "transition": {"assign", "raise", "send"},
    "datamodel": {"data"}, "data": set(),
    "onentry": {"assign", "raise", "send"}, "onexit": {"assign", "raise", "send"},
    "assign": set(), "raise": set(), "send": set(),
}


@dataclass
class Action:
    kind: str  # "assign" | "raise"
    name: str  # the variable, or the event
    value: Expr | None = None


@dataclass
class ChartTransition:
    source: str
    events: tuple[str, ...]  # empty: eventless
    cond: Expr | None
    targets: tuple[str, ...]
    internal: bool
    actions: list[Action]
    order: int


@dataclass
class Node:
    id: str
    kind: str  # "state" (atomic or compound) | "parallel" | "final" | "history" | "scxml"
    parent: str | None
    children: list[str] = field(default_factory=list)
    initial: tuple[str, ...] = ()  # targets of <initial> or of the initial attribute
    initial_actions: list[Action] = field(default_factory=list)
    transitions: list[ChartTransition] = field(default_factory=list)
    onentry: list[Action] = field(default_factory=list)
    onexit: list[Action] = field(default_factory=list)
    deep: bool = False  # a deep history
    order: int = 0


@dataclass
class Chart:
    name: str
    nodes: dict[str, Node]
    data: list[tuple[str, Expr]]
    react_mode: bool  # fsmcheck's own export: one `react` event, inputs in its data
    data_elements: list[Element]
    events: tuple[str, ...]
    inputs: tuple[str, ...]  # react mode: the input signals
    outputs: tuple[str, ...]
    root: str = "<scxml>"

    def proper_ancestors(self, s: str, stop: str | None = None) -> list[str]:
        out: list[str] = []
        p = self.nodes[s].parent
        while p is not None and p != stop:
            out.append(p)
            p = self.nodes[p].parent
        return out

    def is_descendant(self, s: str, of: str) -> bool:
        return of in self.proper_ancestors(s)

    def is_atomic(self, s: str) -> bool:
        n = self.nodes[s]
        return n.kind == "final" or (n.kind == "state" and not any(
            self.nodes[c].kind in STATE_TAGS for c in n.children))

    def state_children(self, s: str) -> list[str]:
        return [c for c in self.nodes[s].children if self.nodes[c].kind in STATE_TAGS]


class _ChartReader:
    def __init__(self, source: Source, root: Element):
        self.source = source
        self.root = root
        self.nodes: dict[str, Node] = {}
        self.auto = itertools.count()
        self.raised: list[str] = []
        self.events: list[str] = []
        self.uses_inputs = False  # `_event.data.x` is read: fsmcheck's own export
        self.inputs: list[str] = []

    def refuse(self, e: Element, what: str, hint: str | None = None) -> ScxmlError:
        return _refuse(self.source, e, what, hint)

    def check_element(self, e: Element) -> None:
        if e.tag not in _ALLOWED:
            raise self.refuse(e, "this element is outside the SCXML subset fsmcheck reads",
                              "the subset: scxml, state, parallel, initial, final, history, "
                              "transition, datamodel, data, onentry, onexit, assign, raise, "
                              "send (docs/statecharts.md)")
        extra = sorted(set(e.attrs) - _ALLOWED[e.tag])
        if extra:
            raise self.refuse(e, f"the attribute '{extra[0]}' is outside the subset",
                              f"<{e.tag}> may have: " + (", ".join(sorted(_ALLOWED[e.tag]))
                                                        or "no attributes"))
        if e.tag == "scxml" and e.attrs.get("datamodel", "ecmascript") not in (
                "ecmascript", "null"):
            raise self.refuse(e, f"the data model '{e.attrs['datamodel']}' is not read")
        if e.tag == "scxml" and e.attrs.get("binding", "early") != "early":
            raise self.refuse(e, "late data binding is not read")
        if e.tag == "send" and e.attrs.get("target", "#_parent") != "#_parent":
            raise self.refuse(e, f"a send to '{e.attrs['target']}' is outside the subset",
                              "only events sent to #_parent, or raised, are read")
        if e.tag in ("raise", "send") and not e.attrs.get("event"):
            raise self.refuse(e, "an event name is needed")
        for c in e.children:
            if c.tag not in _CHILDREN.get(e.tag, set()):
                self.check_element(c)  # an unknown element is named as such first
                raise self.refuse(c, f"not read inside <{e.tag}>")
            self.check_element(c)

    def read(self) -> Chart:
        root = self.root
        self.check_element(root)
        data: list[tuple[str, Expr]] = []
        for dm in (c for c in root.children if c.tag == "datamodel"):
            for d in dm.children:
                if "id" not in d.attrs or "expr" not in d.attrs:
                    raise self.refuse(d, "a datum needs an id and an initial value (expr)")
                data.append((d.attrs["id"], self.expr(d, "expr")))
        top = Node("<scxml>", "scxml", None, order=-1)
        self.nodes[top.id] = top
        for c in root.children:
            if c.tag in STATE_TAGS:
                top.children.append(self.state(c, top.id))
        if not top.children:
            raise self.refuse(root, "the chart has no state")
        if "initial" in root.attrs:
            top.initial = tuple(root.attrs["initial"].split())
        for n in self.nodes.values():
            for target in (*(x for t in n.transitions for x in t.targets), *n.initial):
                if target not in self.nodes:
                    raise self.refuse(self.element_of(n), f"unknown target '{target}'")
        events = tuple(dict.fromkeys(ev for ev in self.events))
        react = events == ("react",)
        inputs = tuple(dict.fromkeys(self.inputs)) if react else ()
        outputs = tuple(dict.fromkeys(self.raised))
        if not react and self.inputs:
            raise self.refuse(root, "conditions read _event.data, but the events are not "
                              "the single 'react' event of fsmcheck's export")
        elements = [d for dm in root.children if dm.tag == "datamodel" for d in dm.children]
        return Chart(root.attrs.get("name", "scxml"), self.nodes, data, react, elements,
                     events, inputs, outputs)

    def element_of(self, n: Node) -> Element:
        for e in _iter(self.root):
            if e.order == n.order:
                return e
        return self.root

    def expr(self, e: Element, attr: str) -> Expr:
        text = e.attrs[attr]
        tree = _ExprParser(text, ExprFail(self.source, e, attr)).parse()
        for t in _walk_tree(tree):
            if t[0] == "input":
                self.uses_inputs = True
                self.inputs = [*self.inputs, str(t[1])]
        return Expr(tree, text)

    def actions(self, e: Element) -> list[Action]:
        out: list[Action] = []
        for c in e.children:
            if c.tag == "assign":
                if "location" not in c.attrs or "expr" not in c.attrs:
                    raise self.refuse(c, "an assignment needs a location and an expr")
                out.append(Action("assign", c.attrs["location"], self.expr(c, "expr")))
            else:
                self.raised.append(c.attrs["event"])
                out.append(Action("raise", c.attrs["event"]))
        return out

    def state(self, e: Element, parent: str) -> str:
        sid = e.attrs.get("id") or f"_{e.tag}{next(self.auto)}"
        if sid in self.nodes:
            raise self.refuse(e, f"the id '{sid}' is used twice")
        node = Node(sid, e.tag, parent, order=e.order)
        self.nodes[sid] = node
        if "initial" in e.attrs:
            node.initial = tuple(e.attrs["initial"].split())
        for c in e.children:
            if c.tag in STATE_TAGS:
                node.children.append(self.state(c, sid))
            elif c.tag == "history":
                node.children.append(self.history(c, sid))
            elif c.tag == "initial":
                ts = [t for t in c.children if t.tag == "transition"]
                if len(ts) != 1 or "target" not in ts[0].attrs:
                    raise self.refuse(c, "an <initial> holds one transition with a target")
                if node.initial:
                    raise self.refuse(c, "the state has an initial attribute and an "
                                      "<initial> element")
                node.initial = tuple(ts[0].attrs["target"].split())
                node.initial_actions = self.actions(ts[0])
            elif c.tag == "transition":
                node.transitions.append(self.transition(c, sid))
            elif c.tag == "onentry":
                node.onentry.extend(self.actions(c))
            elif c.tag == "onexit":
                node.onexit.extend(self.actions(c))
        return sid

    def history(self, e: Element, parent: str) -> str:
        sid = e.attrs.get("id") or f"_history{next(self.auto)}"
        if sid in self.nodes:
            raise self.refuse(e, f"the id '{sid}' is used twice")
        kind = e.attrs.get("type", "shallow")
        if kind not in ("shallow", "deep"):
            raise self.refuse(e, f"unknown history type '{kind}'")
        ts = [t for t in e.children if t.tag == "transition"]
        if len(ts) != 1 or "target" not in ts[0].attrs:
            raise self.refuse(e, "a <history> holds one default transition with a target")
        node = Node(sid, "history", parent, initial=tuple(ts[0].attrs["target"].split()),
                    initial_actions=self.actions(ts[0]), deep=kind == "deep", order=e.order)
        self.nodes[sid] = node
        return sid

    def transition(self, e: Element, source: str) -> ChartTransition:
        events = tuple(e.attrs.get("event", "").split())
        for ev in events:
            if ev == "*" or ev.endswith(".*") or ev.startswith("done.") or \
                    ev.startswith("error."):
                if not ev.startswith("done.state."):
                    raise self.refuse(e, f"the event descriptor '{ev}' is outside the "
                                      "subset", "name events exactly")
            elif not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", ev):
                raise self.refuse(e, f"the event name '{ev}' is outside the subset",
                                  "event names are identifiers (no dotted prefixes)")
        self.events.extend(ev for ev in events if not ev.startswith("done.state."))
        cond = self.expr(e, "cond") if "cond" in e.attrs else None
        kind = e.attrs.get("type", "external")
        if kind not in ("internal", "external"):
            raise self.refuse(e, f"unknown transition type '{kind}'")
        targets = tuple(e.attrs.get("target", "").split())
        return ChartTransition(source, events, cond, targets, kind == "internal",
                               self.actions(e), e.order)


def _iter(e: Element) -> Iterator[Element]:
    yield e
    for c in e.children:
        yield from _iter(c)


def _walk_tree(t: tuple[object, ...]) -> Iterator[tuple[object, ...]]:
    yield t
    for x in t[1:]:
        if isinstance(x, tuple):
            yield from _walk_tree(x)


def read_chart(source: Source) -> Chart:
    """The chart of an SCXML file, checked against the subset."""
    return _ChartReader(source, read_xml(source)).read()


# -- the interpreter ---------------------------------------------------------------------------

# (active states, history values (history id, recorded states), data values)
Snapshot = tuple[frozenset[str], tuple[tuple[str, frozenset[str]], ...], tuple[Value, ...]]


class _Interpreter:
    def __init__(self, chart: Chart, source: Source):
        self.chart = chart
        self.source = source
        self.names = [d for d, _e in chart.data]
        self.order = {s: n.order for s, n in chart.nodes.items()}

    def fail(self, message: str) -> ScxmlError:
        return ScxmlError(Diagnostic(f"{self.chart.name}: {message}",
                                     Span(self.source, 1, 1, 1, 2)))

    # Configuration arithmetic -------------------------------------------------------

    def doc(self, states: set[str] | frozenset[str]) -> list[str]:
        return sorted(states, key=self.order.__getitem__)

    def run_actions(self, actions: list[Action], env: Env, active: frozenset[str],
                    inputs: frozenset[str], raised: list[str]) -> None:
        for a in actions:
            if a.kind == "raise":
                raised.append(a.name)
                continue
            if a.name not in env:
                raise self.fail(f"assignment to '{a.name}', which is not in the data model")
            assert a.value is not None
            v = evaluate(a.value.tree, env, active, inputs)
            if not isinstance(v, bool) and not INT_RANGE[0] <= v <= INT_RANGE[1]:
                raise self.fail(f"'{a.name}' leaves the 32-bit integers ({a.value.text})")
            env[a.name] = v

    def domain(self, t: ChartTransition) -> str:
        c = self.chart
        if not t.targets:
            return t.source
        if t.internal and c.nodes[t.source].kind == "state" and all(
                c.is_descendant(x, t.source) for x in t.targets):
            return t.source
        for anc in c.proper_ancestors(t.source):
            if c.nodes[anc].kind in ("state", "scxml") and all(
                    c.is_descendant(x, anc) for x in t.targets):
                return anc
        return c.root

    def exit_set(self, t: ChartTransition, active: frozenset[str]) -> set[str]:
        if not t.targets:
            return set()
        d = self.domain(t)
        return {s for s in active if self.chart.is_descendant(s, d)}

    def entry(self, targets: tuple[str, ...], domain: str, history: dict[str, frozenset[str]],
              env: Env, active: frozenset[str], inputs: frozenset[str], raised: list[str],
              default_actions: list[Action]) -> set[str]:
        """The states entered for ``targets`` below ``domain`` (histories resolved)."""
        c = self.chart
        enter: set[str] = set()
        todo = list(targets)
        while todo:
            s = todo.pop()
            n = c.nodes[s]
            if n.kind == "history":
                if s in history:  # deep: the atomic states; shallow: the children
                    todo.extend(history[s])
                    continue
                default_actions.extend(n.initial_actions)
                todo.extend(n.initial)
                continue
            if s in enter:
                continue
            enter.add(s)
            for anc in c.proper_ancestors(s, domain):
                if anc not in enter:
                    enter.add(anc)
                    todo.append(anc)
        # Complete: a compound state entered without a child enters its default; a
        # parallel state enters every region.
        changed = True
        while changed:
            changed = False
            for s in self.doc(enter):
                n = c.nodes[s]
                kids = c.state_children(s)
                if n.kind == "parallel":
                    for k in kids:
                        if k not in enter:
                            enter |= self.entry((k,), s, history, env, active, inputs,
                                                raised, default_actions)
                            changed = True
                elif n.kind == "state" and kids and not any(k in enter for k in kids):
                    default_actions.extend(n.initial_actions)
                    enter |= self.entry(n.initial or (kids[0],), s, history, env, active,
                                        inputs, raised, default_actions)
                    changed = True
        return enter

    # One macro-step -----------------------------------------------------------------

    def enabled(self, active: frozenset[str], event: str | None, env: Env,
                inputs: frozenset[str]) -> list[ChartTransition]:
        c = self.chart
        chosen: list[ChartTransition] = []
        for atom in self.doc({s for s in active if c.is_atomic(s)}):
            for s in [atom, *c.proper_ancestors(atom)]:
                if s == c.root:
                    break
                t = next((t for t in c.nodes[s].transitions
                          if (event in t.events if event is not None else not t.events)
                          and (t.cond is None or evaluate(t.cond.tree, env, active, inputs))),
                         None)
                if t is not None:
                    if t not in chosen:
                        chosen.append(t)
                    break
        # Remove conflicts: a later transition whose exit set meets an earlier one's.
        out: list[ChartTransition] = []
        for t in chosen:
            ex = self.exit_set(t, active) | {t.source}
            if any(ex & (self.exit_set(u, active) | {u.source}) and
                   (self.exit_set(t, active) & self.exit_set(u, active) or
                    t.source in self.exit_set(u, active) or
                    u.source in self.exit_set(t, active)) for u in out):
                continue
            out.append(t)
        return out

    def microstep(self, ts: list[ChartTransition], active: frozenset[str],
                  history: dict[str, frozenset[str]], env: Env, inputs: frozenset[str],
                  raised: list[str]) -> frozenset[str]:
        c = self.chart
        exiting: set[str] = set()
        for t in ts:
            exiting |= self.exit_set(t, active)
        for s in exiting:  # record history
            for h in c.nodes[s].children:
                hn = c.nodes[h]
                if hn.kind != "history":
                    continue
                if hn.deep:
                    history[h] = frozenset(x for x in active if c.is_atomic(x)
                                           and c.is_descendant(x, s))
                else:
                    history[h] = frozenset(x for x in active if c.nodes[x].parent == s)
        for s in reversed(self.doc(exiting)):
            self.run_actions(c.nodes[s].onexit, env, active, inputs, raised)
        now = frozenset(active - exiting)
        for t in ts:
            self.run_actions(t.actions, env, now, inputs, raised)
        entering: set[str] = set()
        extra: list[Action] = []
        for t in ts:
            if t.targets:
                entering |= self.entry(t.targets, self.domain(t), history, env, now, inputs,
                                       raised, extra)
        entering -= now
        for s in self.doc(entering):
            now = now | {s}
            self.run_actions(c.nodes[s].onentry, env, now, inputs, raised)
        self.run_actions(extra, env, now, inputs, raised)
        for s in self.doc(entering):
            n = c.nodes[s]
            if n.kind == "final" and n.parent is not None and n.parent != c.root:
                raised.append(f"done.state.{n.parent}")
                grand = c.nodes[n.parent].parent
                if grand is not None and c.nodes[grand].kind == "parallel" and all(
                        any(c.nodes[x].kind == "final" and x in now for x in
                            c.state_children(r)) for r in c.state_children(grand)):
                    raised.append(f"done.state.{grand}")
        return now

    def macrostep(self, snap: Snapshot, event: str | None, inputs: frozenset[str]
                  ) -> tuple[Snapshot, list[str]]:
        active, hist, values = snap
        history = dict(hist)
        env: Env = dict(zip(self.names, values, strict=True))
        raised: list[str] = []
        internal: deque[str] = deque()
        seen = 0
        if self.halted(active):
            return snap, []
        ts = self.enabled(active, event, env, inputs) if event is not None else []
        while True:
            if ts:
                seen += 1
                if seen > MAX_MICROSTEPS:
                    raise self.fail(f"more than {MAX_MICROSTEPS} micro-steps in one "
                                    "reaction (eventless transitions that never stop)")
                before = len(raised)
                active = self.microstep(ts, active, history, env, inputs, raised)
                internal.extend(raised[before:])
                if self.halted(active):
                    break
            ts = self.enabled(active, None, env, inputs)
            if ts:
                continue
            if not internal:
                break
            ts = self.enabled(active, internal.popleft(), env, inputs)
        outputs = [r for r in raised if not r.startswith("done.state.")]
        return (active, tuple(sorted(history.items())),
                tuple(env[n] for n in self.names)), outputs

    def halted(self, active: frozenset[str]) -> bool:
        c = self.chart
        return any(c.nodes[s].kind == "final" and c.nodes[s].parent == c.root
                   for s in active)

    def start(self) -> Snapshot:
        env: Env = {}
        for name, e in self.chart.data:
            env[name] = evaluate(e.tree, env, frozenset(), frozenset())
        raised: list[str] = []
        c = self.chart
        root = c.nodes[c.root]
        extra: list[Action] = []
        targets = root.initial or (c.state_children(c.root)[0],)
        entering = self.entry(targets, c.root, {}, env, frozenset(), frozenset(), raised,
                              extra)
        active: frozenset[str] = frozenset()
        for s in self.doc(entering):
            active = active | {s}
            self.run_actions(c.nodes[s].onentry, env, active, frozenset(), raised)
        self.run_actions(extra, env, active, frozenset(), raised)
        snap: Snapshot = (active, (), tuple(env[n] for n in self.names))
        # eventless transitions and raised events, to completion (outputs are lost)
        snap2, _out = self.macrostep(snap, None, frozenset())
        return snap2

    # Names -----------------------------------------------------------------------------

    def name(self, snap: Snapshot) -> str:
        active, hist, values = snap
        c = self.chart

        def show(s: str) -> str:
            kids = [k for k in c.state_children(s) if k in active]
            if not kids:
                return s
            if c.nodes[s].kind == "parallel":
                return f"{s}.{{" + ", ".join(show(k) for k in kids) + "}"
            return f"{s}.{show(kids[0])}"

        tops = [k for k in c.state_children(c.root) if k in active]
        text = ", ".join(show(k) for k in tops)
        for h, states in hist:
            text += f" H({h}: {', '.join(self.doc(states))})"
        if self.names:
            text += " [" + ", ".join(f"{n}={str(v).lower() if isinstance(v, bool) else v}"
                                     for n, v in zip(self.names, values, strict=True)) + "]"
        return text


def to_machine(chart: Chart, source: Source, name: str | None = None) -> Machine:
    """The flat machine of ``chart`` (see the module text)."""
    interp = _Interpreter(chart, source)
    if chart.react_mode:
        inputs = chart.inputs
        letters: list[tuple[str | None, frozenset[str], E.Expr]] = []
        for bits in itertools.product((False, True), repeat=len(inputs)):
            present = frozenset(x for x, b in zip(inputs, bits, strict=True) if b)
            cube = E.conj(*(E.Signal(x) if b else E.Not(E.Signal(x))
                            for x, b in zip(inputs, bits, strict=True)))
            letters.append(("react", present, cube))
        machine_inputs = inputs
    else:
        machine_inputs = tuple(valued("event", ev) for ev in chart.events)
        letters = [(ev, frozenset(), E.Signal(valued("event", ev))) for ev in chart.events]
        letters.append((None, frozenset(), E.negate(E.disj(
            *(E.Signal(x) for x in machine_inputs)))))
    outputs = tuple(o for o in chart.outputs if o not in machine_inputs)
    steps = _MacroSteps(interp, letters, frozenset(outputs))
    walk = search(steps, Limits(max_states=MAX_STATES))
    if walk.limit == "max-states":
        raise _unbounded(chart, source, walk.states)
    names = {snap: interp.name(snap) for snap in walk.states}
    transitions = tuple(Transition(names[a], names[b], E.disj(*gs), outs)
                        for (a, b, outs), gs in steps.edges.items())
    return Machine(name or chart.name, machine_inputs, outputs, tuple(names.values()),
                   (names[walk.states[0]],), transitions)


@dataclass
class _MacroSteps:
    """The chart's configurations as the engine's successor provider: from the start,
    one macro-step per letter (an event, or none: the chart stays), in letter order;
    the steps taken are gathered as edges, their letters' guards joined."""

    interp: _Interpreter
    letters: list[tuple[str | None, frozenset[str], E.Expr]]
    outputs: frozenset[str]
    edges: dict[tuple[Snapshot, Snapshot, frozenset[str]], list[E.Expr]] = field(
        default_factory=dict)

    def initial(self) -> list[Snapshot]:
        return [self.interp.start()]

    def successors(self, snap: Snapshot) -> Iterator[tuple[None, Snapshot]]:
        for event, present, guard in self.letters:
            nxt, outs = (self.interp.macrostep(snap, event, present) if event
                         else (snap, []))
            key = (snap, nxt, frozenset(o for o in outs if o in self.outputs))
            self.edges.setdefault(key, []).append(guard)
            yield None, nxt


def _unbounded(chart: Chart, source: Source, seen: list[Snapshot]) -> ScxmlError:
    """The refusal of a chart with too many configurations, at the datum that takes the
    most values (a counter with no bound, usually)."""
    counts = [len({v[2][i] for v in seen}) for i in range(len(chart.data))]
    if not counts:
        return ScxmlError(Diagnostic(f"{chart.name}: more than {MAX_STATES:,} configurations",
                                     Span(source, 1, 1, 1, 2)))
    i = max(range(len(counts)), key=counts.__getitem__)
    return _refuse(source, chart.data_elements[i],
                   f"'{chart.data[i][0]}' takes {counts[i]:,} values in the first "
                   f"{MAX_STATES:,} configurations: the data model is not bounded",
                   "fsmcheck reads charts with finitely many configurations; bound the "
                   "counter (reset it, or test it in a cond)")


def load_scxml(source: Source, name: str | None = None) -> Machine:
    """The flat machine of the SCXML text ``source``.

    Raises
    ------
    ScxmlError
        For a file that is not well-formed, or outside the subset (the element named,
        with its position).
    """
    return to_machine(read_chart(source), source, name)
