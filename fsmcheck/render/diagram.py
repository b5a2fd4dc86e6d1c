"""State diagrams as DOT, and DOT laid out as SVG, PNG or PDF.

This is the one module that talks to Graphviz. The ``graphviz`` Python package writes
the DOT text (its quoting rules, plus :func:`graphviz.escape`, keep names such as
``a"b`` or ``<x>`` literal); a Graphviz program lays it out: the system's ``dot`` when
there is one, else ``graphviz-pure`` (a pip-installable port of ``dot`` that writes SVG
and PNG, the same bytes on every platform).

Conventions of the diagrams (the seed's figures): left-to-right layout; an arrow from a
point into each initial state; edge labels ``guard / outputs`` in the seed's notation
(``timeR ∧ isCar / sigG``, ``else / sigR``); parallel transitions between the same two
states merged into one edge with one line per transition; a state without outgoing
transitions drawn with a double border (explained in the title).

Examples
--------
>>> from fsmcheck.lang.loader import load_text
>>> m = load_text('''machine T {
...   input go
...   output on
...   initial idle
...   idle -> busy when go / on
...   idle -> idle else
... }''').machine("T")
>>> dot = machine_dot(m)
>>> 'idle -> busy [label="go / on"]' in dot, "idle -> idle [label=else]" in dot
(True, True)
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ..engine.limits import Limits, current_limits, limit_text
from ..engine.model import StateSpace
from ..engine.search import Search, explore
from ..errors import Diagnostic, FsmUsageError, visible
from ..model.expr import to_text
from ..model.machine import Machine, Transition
from ..model.signals import count_symbols
from ..model.trace import Trace

#: Output formats a Graphviz program is needed for (``dot`` is written directly).
RENDERED_FORMATS = ("svg", "png", "pdf")

_FONT = "Helvetica,Arial,sans-serif"
_HIGHLIGHT = "#1f6feb"
_HIGHLIGHT_FILL = "#dbeafe"
_DIM = "gray55"
def _gv() -> Any:
    """The ``graphviz`` package, imported on first use: it pulls in urllib and http,
    which every other command would otherwise pay for at start-up."""
    import graphviz

    return graphviz


_INSTALL_HINT = ("install Graphviz (Debian/Ubuntu: 'apt-get install graphviz'; macOS: "
                 "'brew install graphviz') or the pip fallback 'pip install graphviz-pure'; "
                 ".dot output needs no renderer")


# -- generic graphs to DOT ----------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class DotNode:
    """A node: its DOT id, the lines of its label, other attributes (already plain text)."""

    id: str
    lines: tuple[str, ...]
    attrs: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True, slots=True)
class DotEdge:
    """An edge ``tail -> head`` with a label of one or more lines."""

    tail: str
    head: str
    lines: tuple[str, ...] = ()
    attrs: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True, slots=True)
class DotCluster:
    """A box drawn around part of a graph (Graphviz's ``cluster_`` subgraphs): its title
    lines, its nodes and edges, default node attributes, and clusters nested in it.
    With ``box=False`` it is drawn as nothing: a subgraph that only groups its nodes
    (with ``rank=max``, say)."""

    id: str
    title: tuple[str, ...]
    nodes: tuple[DotNode, ...] = ()
    edges: tuple[DotEdge, ...] = ()
    clusters: tuple[DotCluster, ...] = ()
    attrs: tuple[tuple[str, str], ...] = ()
    node_attrs: tuple[tuple[str, str], ...] = ()
    box: bool = True


def graph_dot(name: str, nodes: Sequence[DotNode], edges: Sequence[DotEdge], *,
              title: Sequence[str] = (), graph_attrs: Iterable[tuple[str, str]] = (),
              node_attrs: Iterable[tuple[str, str]] = (),
              clusters: Sequence[DotCluster] = ()) -> str:
    """DOT text for a directed graph; every name and label is escaped here.

    Labels are plain text: backslashes, quotes and ``<...>`` are shown as written, and a
    label of several lines is left-justified. ``clusters`` are drawn as boxes (their
    subgraphs are called ``cluster_ID``); an edge may join nodes of different clusters.

    >>> dot = graph_dot("g", [DotNode("<x>", ("<x>",))], [DotEdge("<x>", "<x>", ('a"b',))])
    >>> print(dot.splitlines()[-2].strip())
    "<x>" -> "<x>" [label="a\\"b"]
    """
    g = _gv().Digraph(_escape(name))
    gattrs = {"fontname": _FONT, "rankdir": "LR", **dict(graph_attrs)}
    if title:
        gattrs.update(label=_label(title, justify=False), labelloc="t", labeljust="c",
                      fontsize="14")
    g.attr("graph", **gattrs)
    g.attr("node", fontname=_FONT, **dict(node_attrs))
    g.attr("edge", fontname=_FONT, fontsize="11")
    for c in clusters:
        _add_cluster(g, c)
    _add_elements(g, nodes, edges)
    source: str = g.source
    return source


def _add_cluster(g: Any, cluster: DotCluster) -> None:
    with g.subgraph(name=_escape(f"cluster_{cluster.id}" if cluster.box else cluster.id)
                    ) as sub:
        title = {"label": _label(cluster.title)} if cluster.title else {}
        sub.attr("graph", **title, **dict(cluster.attrs))
        if cluster.node_attrs:
            sub.attr("node", **dict(cluster.node_attrs))
        for inner in cluster.clusters:
            _add_cluster(sub, inner)
        _add_elements(sub, cluster.nodes, cluster.edges)


def _add_elements(g: Any, nodes: Iterable[DotNode], edges: Iterable[DotEdge]) -> None:
    for n in nodes:
        g.node(_escape(n.id), label=_label(n.lines), **_plain(n.attrs))
    for e in edges:
        attrs = _plain(e.attrs)
        if e.lines:
            attrs["label"] = _label(e.lines)
        g.edge(_escape(e.tail), _escape(e.head), **attrs)


def _label(lines: Sequence[str], justify: bool = True) -> str:
    if len(lines) == 1:
        one: str = _escape(lines[0])  # a NoHtml str: str() would drop the mark
        return one
    escaped = [_escape(line) for line in lines]
    # Each line escaped on its own, then joined with DOT's own line breaks (``\\l`` ends
    # a left-justified line); nohtml keeps the whole from being read as an HTML label
    # should it start with '<'.
    text = "".join(e + "\\l" for e in escaped) if justify else "\\n".join(escaped)
    joined: str = _gv().nohtml(text)
    return joined


def _escape(text: str) -> str:
    """A name or label line for DOT: control characters written ``\\uXXXX`` (they
    would make the SVG malformed XML), then graphviz's escape of backslashes and
    ``<...>`` (so that the escape shows as written)."""
    escaped: str = _gv().escape(visible(text))
    return escaped


def _plain(attrs: Iterable[tuple[str, str]]) -> dict[str, str]:
    return {k: _escape(v) if k in ("tooltip", "xlabel") else v for k, v in attrs}


# -- state diagrams -----------------------------------------------------------------------


def transition_text(t: Transition) -> str:
    """The edge label of one transition: ``guard / outputs`` and its ``do`` part."""
    if not t.assignments:
        return t.label
    do = ", ".join(f"{a.name} := {to_text(a.expr, style='seed')}" for a in t.assignments)
    return f"{t.label} do {do}"


def machine_dot(machine: Machine, highlight: Trace | None = None) -> str:
    """The state diagram of ``machine`` as DOT text.

    Parameters
    ----------
    machine
        The machine to draw.
    highlight
        A trace of ``machine`` (as printed by ``fsmcheck run --format json``): its states
        and the transitions it takes are emphasised, each taken transition labelled with
        the step numbers (0-based, as in ``run``'s table) at which it is taken.

    Raises
    ------
    FsmUsageError
        When ``highlight`` is not a trace of ``machine``.
    """
    d = state_diagram(machine, highlight)
    return graph_dot(machine.name, d.nodes, d.edges, title=d.title,
                     graph_attrs=[("nodesep", "0.35"), ("ranksep", "0.5")],
                     node_attrs=d.node_attrs)


@dataclass(frozen=True, slots=True)
class StateDiagram:
    """The parts of a state diagram: nodes (states, and a point per initial state),
    edges, title lines (the name first) and the node attributes of its states."""

    nodes: tuple[DotNode, ...]
    edges: tuple[DotEdge, ...]
    title: tuple[str, ...]
    node_attrs: tuple[tuple[str, str], ...]


def state_diagram(machine: Machine, highlight: Trace | None = None) -> StateDiagram:
    """What :func:`machine_dot` draws, before it becomes DOT text (state ids are the
    states' names; the initial points are ``_init``, ``_init1``, ...)."""
    taken: dict[int, list[int]] = {}
    visited: set[str] = set()
    if highlight is not None:
        taken, visited = _taken(machine, highlight)

    ids = {s: s for s in machine.states}
    # Circles, as the seed draws states, while the names are short; long names (a
    # system's tuples of member states) would make huge circles: rounded boxes then.
    short = all(len(lines) == 1 and len(lines[0]) <= 8
                for lines in map(state_lines, machine.states))
    nodes: list[DotNode] = []
    sinks = [s for s in machine.states if not machine.transitions_from(s)]
    for s in machine.states:
        attrs: list[tuple[str, str]] = []
        if s in sinks:
            attrs += [("peripheries", "2"), ("tooltip", f"{s}: no outgoing transitions")]
        if highlight is not None:
            attrs += ([("color", _HIGHLIGHT), ("penwidth", "2"),
                       ("style", "filled" if short else "filled,rounded"),
                       ("fillcolor", _HIGHLIGHT_FILL)] if s in visited
                      else [("color", _DIM), ("fontcolor", _DIM)])
        nodes.append(DotNode(ids[s], state_lines(s), tuple(attrs)))

    edges: list[DotEdge] = []
    for k, s0 in enumerate(machine.initial):
        point = _fresh_id(f"_init{k}" if k else "_init", set(machine.states))
        nodes.append(DotNode(point, ("",), (("shape", "point"), ("width", "0.1"))))
        edges.append(DotEdge(point, ids[s0], (), (("tooltip", f"initial state {s0}"),)))

    groups: dict[tuple[str, str], list[int]] = {}
    for i, t in enumerate(machine.transitions):
        groups.setdefault((t.source, t.target), []).append(i)
    for (src, dst), members in groups.items():
        lines = []
        for i in members:
            text = transition_text(machine.transitions[i])
            if i in taken:
                steps = taken[i]
                text += f" [step{'s' if len(steps) > 1 else ''} {', '.join(map(str, steps))}]"
            lines.append(text)
        attrs = []
        if highlight is not None:
            attrs = ([("color", _HIGHLIGHT), ("penwidth", "2.2"), ("fontcolor", _HIGHLIGHT)]
                     if any(i in taken for i in members)
                     else [("color", _DIM), ("fontcolor", _DIM)])
        edges.append(DotEdge(ids[src], ids[dst], tuple(lines), tuple(attrs)))

    title = [machine.name]
    if machine.variables:
        title.append(", ".join(
            f"{v.name} : {'bool' if v.is_bool else f'{v.low}..{v.high}'} = "
            f"{str(v.initial).lower()}" for v in machine.variables))
    if machine.stutter:
        title.append("stutter: on absent every state stays and emits absent")
    if sinks:
        title.append("double border: no outgoing transitions")
    if highlight is not None:
        n = len(highlight.steps)
        title.append(f"highlighted: a trace of {n} step{'' if n == 1 else 's'}, "
                     f"final state {highlight.final}")
    shape = [("shape", "circle"), ("margin", "0.04")] if short else [
        ("shape", "box"), ("style", "rounded"), ("margin", "0.1,0.05")]
    return StateDiagram(tuple(nodes), tuple(edges), tuple(title), tuple(shape))


def state_lines(state: str) -> tuple[str, ...]:
    """A state's label: its name, or for a system's state one line per member."""
    parts = getattr(state, "parts", None)  # model.machine.ProductState
    if parts:
        return tuple(f"{member}.{s}" for member, s in parts)
    return (state,)


@dataclass(frozen=True, slots=True)
class ReachableDiagram:
    """The reachable state graph as DOT, its number of states, and whether it was cut.

    ``limit`` says what cut it (``max-states``, ``timeout``, ``max-memory``; None when
    it is complete) and ``search`` is the engine's exploration it draws (its statistics).
    """

    dot: str
    states: int
    truncated: bool
    limit: str | None = None
    search: Search | None = None


def reachable_dot(machine: Machine, max_states: int = 500,
                  limits: Limits | None = None) -> ReachableDiagram:
    """The states reachable from the initial ones, with variables' values, as DOT.

    Where :func:`machine_dot` draws the modes and the transitions as written, this draws
    what a run can meet: one node per reachable (mode, valuation), one edge per
    transition that some input symbol takes there (labelled ``guard / outputs``; just
    ``/ outputs`` when every input symbol takes it, as for a machine without inputs such
    as a closed system). A system driven by a counter (Exercise 5) becomes the cycle it
    runs through.

    The engine explores the states breadth first (:func:`~fsmcheck.engine.search.explore`,
    node ``r{i}`` is its state number ``i``) under ``limits`` (the current ones by
    default) with ``max_states`` as the state limit: the first ``max_states`` states
    are drawn, with every reaction among them.
    """
    base = limits if limits is not None else current_limits()
    space = StateSpace(machine)
    search = explore(space, replace(base, max_states=max_states), stop_on_violation=False)
    # Every initial state is drawn, even beyond max_states.
    codes = list(search.states[:max(max_states, len(dict.fromkeys(space.initial())))])
    number = {c: k for k, c in enumerate(codes)}
    index = {t: i for i, t in enumerate(machine.transitions)}
    # (source, target) -> transition index (-1: stuttering) -> input symbols taking it
    taken: dict[tuple[int, int], dict[int, int]] = {}
    cut = False  # some reaction leads beyond the states drawn
    for k, code in enumerate(codes):
        for e in space.edges(code):
            if e.target is None:
                continue  # an illegal reaction: the run blocks there
            j = number.get(e.target)
            if j is None:
                cut = True
                continue
            r = e.choice[0]
            assert r is not None
            t = -1 if r.stutter else index[r.transition]
            by_transition = taken.setdefault((k, j), {})
            by_transition[t] = by_transition.get(t, 0) + space.symbol_count(e.care, e.value)
    nodes = []
    for k, code in enumerate(codes):
        mode, vals = space.show(code)
        lines = list(state_lines(mode))
        if vals:
            lines.append(", ".join(f"{n.rsplit('.', 1)[-1]}={str(v).lower()}"
                                   for n, v in vals))
        nodes.append(DotNode(f"r{k}", tuple(lines)))
    edges = []
    for k, code in enumerate(dict.fromkeys(space.initial())):
        point = f"_init{k}"
        nodes.append(DotNode(point, ("",), (("shape", "point"), ("width", "0.1"))))
        edges.append(DotEdge(point, f"r{number[code]}"))
    every = count_symbols(machine.inputs)
    for (src, dst), by_transition in taken.items():
        lines = []
        for t, covered in by_transition.items():
            if t < 0:
                lines.append("absent / (stutter)")
                continue
            tr = machine.transitions[t]
            outs = ", ".join(sorted(tr.outputs))
            if not machine.inputs or covered == every:
                lines.append(f"/ {outs}" if outs else "/ absent")
            else:
                lines.append(tr.label)
        edges.append(DotEdge(f"r{src}", f"r{dst}", tuple(dict.fromkeys(lines))))
    # Explored to the end, or to max_states with nothing beyond: complete.
    limit = search.limit if search.limit not in (None, "max-states") else \
        "max-states" if cut else None
    how = "" if limit is None else f" (cut at {max_states})" if limit == "max-states" \
        else f" (stopped at {limit_text(limit, base)})"
    title = [f"{machine.name}: reachable states",
             f"{len(codes)} state{'' if len(codes) == 1 else 's'}{how}"]
    dot = graph_dot(machine.name, nodes, edges, title=title,
                    graph_attrs=[("nodesep", "0.3"), ("ranksep", "0.45")],
                    node_attrs=[("shape", "box"), ("style", "rounded"),
                                ("margin", "0.1,0.05")])
    return ReachableDiagram(dot, len(codes), limit is not None, limit, search)


def _fresh_id(base: str, taken: set[str]) -> str:
    while base in taken:
        base = "_" + base
    return base


def _taken(machine: Machine, trace: Trace) -> tuple[dict[int, list[int]], set[str]]:
    """Which transition (by index) each step of ``trace`` takes, and the states visited."""
    from ..analyses.simulate import is_trace, reactions

    trace = _in_declaration_order(machine, trace)
    unknown = [s for s in trace.states if s not in machine.states]
    if unknown:
        raise FsmUsageError(Diagnostic(
            f"the trace visits '{unknown[0]}', which is not a state of {machine.name}"))
    reason = is_trace(machine, trace)
    if reason is not None:
        raise FsmUsageError(Diagnostic(f"not a trace of {machine.name}: {reason}"))
    index = {t: i for i, t in enumerate(machine.transitions)}
    taken: dict[int, list[int]] = {}
    for k, step in enumerate(trace.steps):
        target = trace.steps[k + 1].state if k + 1 < len(trace.steps) else trace.final
        for r in reactions(machine, step.state, step.input, step.vars):
            if r.target == target and r.output == step.output and r.transition is not None:
                taken.setdefault(index[r.transition], []).append(k)
                break
    return taken, set(trace.states)


def _in_declaration_order(machine: Machine, trace: Trace) -> Trace:
    # Trace.from_json sorts variables by name; the simulator keeps declaration order.
    order = [v.name for v in machine.variables]
    if not order:
        return trace

    def fix(vals: tuple[tuple[str, int | bool], ...]) -> tuple[tuple[str, int | bool], ...]:
        d = dict(vals)
        return tuple((n, d[n]) for n in order if n in d) if d else vals

    return replace(trace, steps=tuple(replace(s, vars=fix(s.vars)) for s in trace.steps),
                   final_vars=fix(trace.final_vars))


# -- laying DOT out -------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Renderer:
    """A Graphviz program that lays DOT out, and the formats it writes."""

    name: str
    program: str
    formats: tuple[str, ...]


def find_renderer(prefer: str | None = None) -> Renderer | None:
    """The Graphviz program to use, or None when there is none.

    ``$FSMCHECK_DOT`` names one explicitly. Otherwise the system's ``dot`` is used, else
    ``graphviz-pure`` (on ``PATH`` or beside the running Python). ``prefer`` (``"dot"`` or
    ``"graphviz-pure"``) is tried first: figures committed to the repository are drawn by
    ``graphviz-pure`` because it writes the same bytes everywhere.
    """
    explicit = os.environ.get("FSMCHECK_DOT")
    if explicit:
        found = shutil.which(explicit)
        return _renderer(found) if found else None
    names = ["dot", "graphviz-pure"]
    if prefer in names:
        names.remove(prefer)
        names.insert(0, prefer)
    for name in names:
        found = shutil.which(name) or _beside_python(name)
        if found:
            return _renderer(found)
    return None


def _beside_python(name: str) -> str | None:
    # pip puts graphviz-pure in the environment's bin/, which is not on PATH when the
    # environment is not activated (``venv/bin/fsmcheck ...``).
    for folder in {Path(sys.executable).parent, Path(sys.argv[0]).resolve().parent}:
        candidate = folder / name
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return str(candidate)
    return None


def _renderer(program: str) -> Renderer:
    if "graphviz-pure" in Path(program).name:
        return Renderer("graphviz-pure", program, ("svg", "png"))
    return Renderer("dot", program, RENDERED_FORMATS)


def missing_renderer_message(fmt: str) -> Diagnostic:
    """What to say when no Graphviz program can write ``fmt``."""
    explicit = os.environ.get("FSMCHECK_DOT")
    where = f" ($FSMCHECK_DOT names '{explicit}', which was not found)" if explicit else ""
    return Diagnostic(f"writing .{fmt} needs Graphviz's 'dot' program, and none was "
                      f"found{where}", None, _INSTALL_HINT)


def render_dot(source: str, fmt: str, renderer: Renderer | None = None) -> bytes:
    """DOT text laid out as ``fmt`` (``svg``, ``png`` or ``pdf``).

    SVG output has Graphviz's version comment removed so that the text depends only on
    the drawing.

    Raises
    ------
    FsmUsageError
        When no Graphviz program is installed (the message says how to install one), or
        the one installed cannot write ``fmt`` or fails.
    """
    if fmt not in RENDERED_FORMATS:
        raise ValueError(f"not a rendered format: {fmt!r}")
    renderer = renderer or find_renderer()
    if renderer is None:
        raise FsmUsageError(missing_renderer_message(fmt))
    if fmt not in renderer.formats:
        raise FsmUsageError(Diagnostic(
            f"{renderer.name} cannot write .{fmt} (it writes {', '.join(renderer.formats)})",
            None, "install Graphviz for PDF output: 'apt-get install graphviz'"))
    if renderer.name == "graphviz-pure" and fmt == "png":
        # Its bundled fonts have no ∧ or ∨ (a PNG would show empty boxes): write the
        # guards in the .fsm language's own notation instead.
        source = source.translate(_ASCII_LOGIC)
    try:
        done = subprocess.run([renderer.program, f"-T{fmt}"], input=source.encode("utf-8"),
                              capture_output=True, timeout=300, check=False)
    except (OSError, subprocess.TimeoutExpired) as err:
        raise FsmUsageError(Diagnostic(f"{renderer.name} could not be run: {err}")) from None
    if done.returncode != 0:
        why = done.stderr.decode("utf-8", "replace").strip().splitlines()
        raise FsmUsageError(Diagnostic(
            f"{renderer.name} failed (exit {done.returncode})"
            + (f": {why[0]}" if why else "")))
    if fmt == "svg":
        return _GENERATED_BY.sub(b"", done.stdout)
    return done.stdout


_ASCII_LOGIC = str.maketrans({"∧": "&&", "∨": "||", "¬": "!"})
_GENERATED_BY = re.compile(rb"<!-- Generated by graphviz.*?-->\n", re.DOTALL)
